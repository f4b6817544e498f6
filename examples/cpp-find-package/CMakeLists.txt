# A program that uses an installed Strand through its CMake package:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<strand prefix> && cmake --build build && ./build/frangi_line
cmake_minimum_required(VERSION 3.25)
project(strand_find_package_example LANGUAGES CXX)

find_package(Strand 0.1 REQUIRED COMPONENTS engine)

add_executable(frangi_line main.cpp)
target_compile_features(frangi_line PRIVATE cxx_std_20)
target_link_libraries(frangi_line PRIVATE Strand::engine)
