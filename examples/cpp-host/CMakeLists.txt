# A program that uses the host libraries (strand::io) of an installed Strand:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<strand prefix> && cmake --build build
#   ./build/frangi_file picture.png
cmake_minimum_required(VERSION 3.25)
project(strand_host_example LANGUAGES CXX)

find_package(Strand 0.1 REQUIRED COMPONENTS engine host)

add_executable(frangi_file main.cpp)
target_compile_features(frangi_file PRIVATE cxx_std_20)
target_link_libraries(frangi_file PRIVATE Strand::host)
