# The GStreamer plugin libgststrand.so: strandfrangi and strandflow, built
# into ${CMAKE_BINARY_DIR}/gstreamer so that
#   GST_PLUGIN_PATH=build/gstreamer gst-inspect-1.0 strandfrangi
# finds it. It links the engine alone (no OpenCV, no host/ library).

include(${CMAKE_CURRENT_SOURCE_DIR}/find_gstreamer.cmake)
if(NOT STRAND_GSTREAMER_FOUND)
  return()
endif()



set(STRAND_GST_PLUGIN_DIR ${CMAKE_BINARY_DIR}/gstreamer)
add_library(gststrand MODULE
  ${CMAKE_CURRENT_SOURCE_DIR}/plugin.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/strand_frangi_element.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/strand_flow_element.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/frame_stream.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/sink_events.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/property_enums.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/settings_parse.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/video_formats.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/vesselness_overlay.cpp)
target_include_directories(gststrand PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gststrand PRIVATE strand_engine PkgConfig::GST strand_warnings)
target_compile_definitions(gststrand PRIVATE PACKAGE="strand"
                                             GST_PACKAGE_NAME="Strand" GST_PACKAGE_ORIGIN="Strand")
# GLib's G_DEFINE_TYPE and friends cast function pointers in ways
# -Wpedantic flags in C++; the rest of the warnings stay fatal.
target_compile_options(gststrand PRIVATE -Wno-pedantic -fvisibility=hidden)
set_target_properties(gststrand PROPERTIES PREFIX "lib" LIBRARY_OUTPUT_DIRECTORY ${STRAND_GST_PLUGIN_DIR}
                                           CXX_VISIBILITY_PRESET hidden)

# Installed where GStreamer looks for plugins under the prefix
# (GST_PLUGIN_PATH=<prefix>/lib/gstreamer-1.0); it finds libstrand_engine one
# folder up.
set_target_properties(gststrand PROPERTIES INSTALL_RPATH "$ORIGIN/..")
install(TARGETS gststrand LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/gstreamer-1.0)

if(STRAND_BUILD_TESTS)
  add_subdirectory(tests)
endif()
