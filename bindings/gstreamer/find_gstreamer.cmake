# Sets STRAND_GSTREAMER_FOUND when GStreamer 1.x core, base and video (and
# pkg-config) are present. Debian: libgstreamer1.0-dev,
# libgstreamer-plugins-base1.0-dev (scripts/install-deps).
set(STRAND_GSTREAMER_FOUND OFF)
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(GST IMPORTED_TARGET gstreamer-1.0 gstreamer-base-1.0 gstreamer-video-1.0)
endif()
if(GST_FOUND)
  set(STRAND_GSTREAMER_FOUND ON)
else()
  # Said once, though bench/ and bindings/ both include this file.
  get_property(said GLOBAL PROPERTY STRAND_GSTREAMER_ABSENT_SAID)
  if(NOT said)
    message(STATUS "GStreamer plugin not built: gstreamer-1.0, gstreamer-base-1.0 or gstreamer-video-1.0 not found")
    set_property(GLOBAL PROPERTY STRAND_GSTREAMER_ABSENT_SAID TRUE)
  endif()
endif()
