# The `strand` command line: one file per command under commands/, options
# parsed with CLI11. A library so that the tests drive the same code as the
# command line; the bench programs use its CLI11 glue (strand/cli/app.hpp).
file(GLOB command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
add_library(strand_cli STATIC ${CMAKE_CURRENT_SOURCE_DIR}/app.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cli.cpp
                              ${CMAKE_CURRENT_SOURCE_DIR}/options.cpp ${CMAKE_CURRENT_SOURCE_DIR}/progress.cpp
                              ${CMAKE_CURRENT_SOURCE_DIR}/flow_pairs.cpp
                              ${CMAKE_CURRENT_SOURCE_DIR}/value_stats.cpp ${command_sources})
target_include_directories(strand_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# strand --version; a definition on the one file that prints it, so a version
# bump rebuilds one file and nothing is generated in the source tree.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/cli.cpp PROPERTIES
  COMPILE_DEFINITIONS STRAND_VERSION="${PROJECT_VERSION}")
target_link_libraries(strand_cli
  PUBLIC strand_engine strand_io CLI11::CLI11
  PRIVATE strand_warnings strand_geometry strand_motion strand_tracking strand_eval
          opencv_imgcodecs opencv_imgproc)

add_executable(strand ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(strand PRIVATE strand_cli strand_warnings)
set_target_properties(strand PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
