# strand_install_library(<target> <ExportName> [HEADERS_DIR <dir>])
#
# Makes <target> part of the installed Strand package as Strand::<ExportName>
# (lib/cmake/Strand/StrandTargets.cmake, found by find_package(Strand)):
#   - a SHARED library gets VERSION ${PROJECT_VERSION} and the SONAME
#     version STRAND_SOVERSION (0.<minor> while the major version is 0, since
#     every 0.x release may break the ABI), and an install RPATH of $ORIGIN so
#     that the Strand libraries next to it are found wherever the tree lands;
#   - its include directories inside the source or build tree are wrapped in
#     $<BUILD_INTERFACE:...> (plain paths are fine in the caller's
#     target_include_directories), and consumers of the installed target get
#     <prefix>/include instead;
#   - the library goes to lib/ (CMAKE_INSTALL_LIBDIR), and with HEADERS_DIR
#     every *.h / *.hpp under <dir> goes to include/ keeping its relative
#     path (HEADERS_DIR engine/include installs include/strand/*.hpp).
# An INTERFACE library (Strand::host) is exported as it is. Call it after
# the target's target_include_directories, whose paths it rewrites.
#
# Use it for a SHARED (or INTERFACE) library: a STATIC one would export its
# PRIVATE links such as strand_warnings, which are not installed. Example,
# for the C API:
#   strand_install_library(strand_c c HEADERS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/include)
# makes Strand::c; add "c" to the components in cmake/StrandConfig.cmake.in
# only if it needs dependencies of its own.
include_guard(GLOBAL)
include(GNUInstallDirs)

if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(STRAND_SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
else()
  set(STRAND_SOVERSION ${PROJECT_VERSION_MAJOR})
endif()

function(strand_install_library target export_name)
  cmake_parse_arguments(ARG "" "HEADERS_DIR" "" ${ARGN})
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "strand_install_library(${target}): unknown arguments ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  get_target_property(type ${target} TYPE)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
  if(type STREQUAL "SHARED_LIBRARY")
    set_target_properties(${target} PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${STRAND_SOVERSION}
                                               INSTALL_RPATH "$ORIGIN")
  endif()

  get_target_property(dirs ${target} INTERFACE_INCLUDE_DIRECTORIES)
  if(dirs)
    set(wrapped "")
    foreach(dir IN LISTS dirs)
      cmake_path(IS_PREFIX PROJECT_SOURCE_DIR "${dir}" in_source)
      cmake_path(IS_PREFIX PROJECT_BINARY_DIR "${dir}" in_build)
      if(NOT dir MATCHES "^\\$<" AND (in_source OR in_build))
        list(APPEND wrapped "$<BUILD_INTERFACE:${dir}>")
      else()
        list(APPEND wrapped "${dir}")
      endif()
    endforeach()
    set_property(TARGET ${target} PROPERTY INTERFACE_INCLUDE_DIRECTORIES "${wrapped}")
  endif()

  install(TARGETS ${target} EXPORT StrandTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  if(ARG_HEADERS_DIR)
    install(DIRECTORY ${ARG_HEADERS_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
            FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
  endif()
endfunction()
