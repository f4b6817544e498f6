# A program that hands its own OpenCL context and queue to Strand
# (strand/opencl_interop.hpp), and builds against strand/vulkan_interop.hpp:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<strand prefix> && cmake --build build && ./build/interop
cmake_minimum_required(VERSION 3.25)
project(strand_interop_example LANGUAGES CXX)

# The interop components find the OpenCL and Vulkan headers these need.
find_package(Strand 0.1 REQUIRED COMPONENTS engine opencl_interop vulkan_interop)

add_executable(interop main.cpp)
target_compile_features(interop PRIVATE cxx_std_20)
target_link_libraries(interop PRIVATE Strand::opencl_interop Strand::vulkan_interop)
