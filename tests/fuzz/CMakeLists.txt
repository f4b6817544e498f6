# libFuzzer targets (docs/reliability.md, "Fuzzing"), a project of its own:
#   cmake -S tests/fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++
# (make fuzz and make test do this). Each fuzz_<name>.cpp is one target;
# corpus/<name>/ holds its seeds, <name>.dict its dictionary. The readers'
# source files are compiled here with ASan, UBSan and libFuzzer's coverage,
# only those the targets need (not the engine's backends, not the host
# libraries' other files), so the tree builds in a minute or two.
cmake_minimum_required(VERSION 3.25)
project(strand_fuzz LANGUAGES CXX)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "tests/fuzz needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
# Seconds per target of the short run in make test.
set(STRAND_FUZZ_TEST_SECONDS 10 CACHE STRING "libFuzzer seconds per target in the test suite")

find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(TIFF REQUIRED)
find_package(nlohmann_json 3.2 REQUIRED)

set(root ${CMAKE_CURRENT_SOURCE_DIR}/../..)
set(sanitize -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
# The readers and what they call. A reader moved to another file shows here
# as a link error naming it.
add_library(strand_fuzz_readers STATIC
  ${root}/engine/core/error.cpp ${root}/engine/core/image.cpp ${root}/engine/core/flow_colour.cpp
  ${root}/host/io/atomic_file.cpp ${root}/host/io/checked_file.cpp ${root}/host/io/convert.cpp
  ${root}/host/io/flo_io.cpp ${root}/host/io/float_tiff.cpp ${root}/host/io/image_header.cpp
  ${root}/host/io/image_io.cpp ${root}/host/io/json.cpp ${root}/host/io/json_lines.cpp
  ${root}/host/io/library_messages.cpp
  ${root}/host/geometry/camera_model.cpp ${root}/host/geometry/mirror.cpp ${root}/host/geometry/rig_io.cpp
  ${root}/host/geometry/triangulation.cpp ${root}/host/tracking/needle_line.cpp
  ${root}/host/tracking/needle_kinematics.cpp ${root}/host/tracking/needle_kinematics_io.cpp
  ${root}/host/eval/needle_eval.cpp)
target_include_directories(strand_fuzz_readers PUBLIC
  ${root}/engine/include ${root}/host/io/include ${root}/host/geometry/include ${root}/host/tracking/include
  ${root}/host/eval/include)
target_compile_options(strand_fuzz_readers PRIVATE ${sanitize} -fsanitize=fuzzer-no-link)
target_link_libraries(strand_fuzz_readers PUBLIC ${OpenCV_LIBS} Eigen3::Eigen TIFF::TIFF nlohmann_json::nlohmann_json)

file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
enable_testing()
foreach(src IN LISTS fuzz_sources)
  get_filename_component(target ${src} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" name ${target})
  add_executable(${target} ${src})
  target_compile_options(${target} PRIVATE ${sanitize} -fsanitize=fuzzer -Wall -Wextra -Wpedantic -Wshadow -Werror)
  target_link_options(${target} PRIVATE ${sanitize} -fsanitize=fuzzer)
  target_include_directories(${target} PRIVATE ${root}/tests)
  target_link_libraries(${target} PRIVATE strand_fuzz_readers)
  add_test(NAME Fuzz.${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-fuzzer $<TARGET_FILE:${target}> ${STRAND_FUZZ_TEST_SECONDS}
                   ${CMAKE_CURRENT_BINARY_DIR}/work)
  set_tests_properties(Fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 600)
endforeach()
