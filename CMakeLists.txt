cmake_minimum_required(VERSION 3.25)
project(strand VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(STRAND_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# ThreadSanitizer: the concurrency tests only (tests/sanitizers/, docs/reliability.md).
option(STRAND_SANITIZE_THREAD "Build with ThreadSanitizer" OFF)
option(STRAND_BUILD_TESTS "Build the GoogleTest suite" ON)
option(STRAND_BUILD_BENCH "Build the Google Benchmark programs" ON)

find_package(Threads REQUIRED)
find_package(Vulkan REQUIRED COMPONENTS glslangValidator)
find_package(OpenCL REQUIRED)
# calib3d (+ features2d for its blob detector): stereo and mirror calibration;
# video: the .flo writer (cv::writeOpticalFlow); videoio: video files and
# cameras as frame sources (FFmpeg backend).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d video videoio)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(TIFF REQUIRED)
# Boost.Graph (header-only): the exact min-cut of the motion segmentation.
find_package(Boost 1.74 REQUIRED)
# nlohmann-json (header-only): every JSON the project writes or reads.
find_package(nlohmann_json 3.2 REQUIRED)
# CLI11 (header-only): the option parsing and --help of strand and bench/.
find_package(CLI11 REQUIRED)
# oneTBB: the thread pool of the cpu optical flow (engine/cpu/optical_flow.cpp).
find_package(TBB REQUIRED)

# Warnings are errors for Strand's own targets.
add_library(strand_warnings INTERFACE)
target_compile_options(strand_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Werror)
# GCC 12 reports false -Wrestrict positives inside std::string's operator+
# (GCC bug 105329); keep every other warning fatal.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(strand_warnings INTERFACE -Wno-restrict)
endif()
if(STRAND_SANITIZE)
  target_compile_options(strand_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                   -fno-sanitize-recover=undefined)
  target_link_options(strand_warnings INTERFACE -fsanitize=address,undefined)
endif()

if(STRAND_SANITIZE_THREAD)
  target_compile_options(strand_warnings INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(strand_warnings INTERFACE -fsanitize=thread)
endif()

set(STRAND_GENERATED_DIR ${CMAKE_BINARY_DIR}/generated)

# Shared libraries and install rules (docs/embedding.md): the build tree runs
# through its build RPATHs, an installed tree through $ORIGIN.
include(GNUInstallDirs)
include(${PROJECT_SOURCE_DIR}/cmake/strand_install_library.cmake)

# Before any add_subdirectory: bindings/ registers tests of its own.
if(STRAND_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(engine)
add_subdirectory(host)
# The C API (and its C test program), Python and GStreamer bindings.
enable_language(C)
add_subdirectory(bindings)
include(${PROJECT_SOURCE_DIR}/cmake/strand_package.cmake)
if(STRAND_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(STRAND_BUILD_TESTS)
  add_subdirectory(tests)
endif()
