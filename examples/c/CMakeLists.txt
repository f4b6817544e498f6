# A C program that uses an installed Strand through its CMake package:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<strand prefix> && cmake --build build && ./build/strand_c_example
# With pkg-config instead, see Makefile.
cmake_minimum_required(VERSION 3.25)
project(strand_c_example LANGUAGES C)

find_package(Strand 0.1 REQUIRED)

add_executable(strand_c_example main.c)
set_target_properties(strand_c_example PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_link_libraries(strand_c_example PRIVATE Strand::c)
