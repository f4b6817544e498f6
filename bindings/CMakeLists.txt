# Bindings of the engine for embedding, one line each.

# GStreamer plugin (libgststrand.so); skipped without the GStreamer dev packages.
include(${CMAKE_CURRENT_SOURCE_DIR}/gstreamer/find_gstreamer.cmake)
if(STRAND_GSTREAMER_FOUND)
  add_subdirectory(gstreamer)
endif()
