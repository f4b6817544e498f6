# gst-check (GstHarness) tests of strandfrangi and strandflow, and runs of
# gst-launch-1.0 / gst-inspect-1.0 against the plugin in the build tree.
pkg_check_modules(GST_CHECK IMPORTED_TARGET gstreamer-check-1.0)
if(NOT GST_CHECK_FOUND)
  message(STATUS "GStreamer plugin tests not built: gstreamer-check-1.0 not found")
  return()
endif()
find_package(GTest REQUIRED)
include(GoogleTest)
find_program(STRAND_GST_LAUNCH gst-launch-1.0)
find_program(STRAND_GST_INSPECT gst-inspect-1.0)

add_executable(gstreamer_plugin_test ${CMAKE_CURRENT_SOURCE_DIR}/gstreamer_plugin_test.cpp
                                     ${CMAKE_CURRENT_SOURCE_DIR}/gst_test_frames.cpp
                                     ${CMAKE_CURRENT_SOURCE_DIR}/gst_test_main.cpp)
target_link_libraries(gstreamer_plugin_test PRIVATE strand_test_support PkgConfig::GST_CHECK PkgConfig::GST
                                                    strand_warnings)
target_compile_options(gstreamer_plugin_test PRIVATE -Wno-pedantic)
target_compile_definitions(gstreamer_plugin_test PRIVATE
  STRAND_TEST_CACHE_DIR="${CMAKE_BINARY_DIR}/pocl-cache"
  STRAND_GST_PLUGIN_DIR="${STRAND_GST_PLUGIN_DIR}"
  STRAND_GST_REGISTRY="${STRAND_GST_PLUGIN_DIR}/registry.bin"
  STRAND_GST_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/gst-test-tmp"
  STRAND_GST_LAUNCH="$<IF:$<BOOL:${STRAND_GST_LAUNCH}>,${STRAND_GST_LAUNCH},>"
  STRAND_GST_INSPECT="$<IF:$<BOOL:${STRAND_GST_INSPECT}>,${STRAND_GST_INSPECT},>")
add_dependencies(gstreamer_plugin_test gststrand)
gtest_discover_tests(gstreamer_plugin_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS "gstreamer")
