# The `strand` command line: one file per command under commands/, options
# parsed with CLI11. A library so that the tests drive the same code as the
# command line; the bench programs use its CLI11 glue (strand/cli/app.hpp).
file(GLOB command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
add_library(strand_cli STATIC ${CMAKE_CURRENT_SOURCE_DIR}/app.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cli.cpp
                              ${CMAKE_CURRENT_SOURCE_DIR}/options.cpp ${CMAKE_CURRENT_SOURCE_DIR}/progress.cpp
                              ${CMAKE_CURRENT_SOURCE_DIR}/flow_pairs.cpp
                              ${CMAKE_CURRENT_SOURCE_DIR}/value_stats.cpp ${command_sources})
target_include_directories(strand_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(strand_cli
  PUBLIC strand_engine strand_io CLI11::CLI11
  PRIVATE strand_warnings strand_geometry strand_motion strand_tracking strand_eval
          opencv_imgcodecs opencv_imgproc)

add_executable(strand ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(strand PRIVATE strand_cli strand_warnings)
set_target_properties(strand PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# Installed next to the libraries: bin/strand finds lib/ through its RPATH.
file(RELATIVE_PATH strand_bin_to_lib ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR})
set_target_properties(strand PROPERTIES INSTALL_RPATH "$ORIGIN/${strand_bin_to_lib}")
install(TARGETS strand RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
