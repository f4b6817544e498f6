# cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -DVERSION=... [-DLIBDIR=lib] [-DCXX=...]
#       -P cmake/install_and_consume_examples.cmake
#
# The InstallAndConsumeExamples test: installs the build into
# WORK_DIR/prefix, then configures, builds and runs each examples/ consumer
# against that prefix alone, as a user of the installed tree would. Every
# program runs without LD_LIBRARY_PATH, so the RPATHs are tested too. Any
# failing step fails the test with the command that failed.
cmake_minimum_required(VERSION 3.25)
foreach(var BUILD_DIR SOURCE_DIR WORK_DIR VERSION)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "install_and_consume_examples: -D${var}=... is required")
  endif()
endforeach()
if(NOT CXX)
  set(CXX c++)
endif()
if(NOT LIBDIR)
  set(LIBDIR lib)
endif()

set(prefix ${WORK_DIR}/prefix)
set(examples ${SOURCE_DIR}/examples)

# step(<name> COMMAND ...): runs the command with LD_LIBRARY_PATH unset;
# the output goes to the test log, and a non-zero exit ends the test.
function(step name)
  cmake_parse_arguments(ARG "" "OUTPUT_VARIABLE" "COMMAND" ${ARGN})
  message(STATUS "[${name}] ${ARG_COMMAND}")
  execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=LD_LIBRARY_PATH ${ARG_COMMAND}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message("${out}${err}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "[${name}] failed (${rc}): ${ARG_COMMAND}")
  endif()
  if(ARG_OUTPUT_VARIABLE)
    set(${ARG_OUTPUT_VARIABLE} "${out}" PARENT_SCOPE)
  endif()
endfunction()

file(REMOVE_RECURSE ${WORK_DIR})
step(install COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

# The installed tool finds lib/ through $ORIGIN.
step(tool COMMAND ${prefix}/bin/strand --version OUTPUT_VARIABLE tool_version)
if(NOT tool_version STREQUAL "strand ${VERSION}\n")
  message(FATAL_ERROR "[tool] installed strand --version printed '${tool_version}', expected 'strand ${VERSION}'")
endif()

# No private engine header in the installed tree: the public headers include
# only strand/*, the standard library and the named third-party headers.
file(GLOB_RECURSE headers ${prefix}/include/strand/*.hpp)
foreach(header IN LISTS headers)
  file(STRINGS ${header} includes REGEX "^#include \"")
  foreach(line IN LISTS includes)
    if(NOT line MATCHES "^#include \"strand/")
      message(FATAL_ERROR "[headers] ${header} includes a non-public header: ${line}")
    endif()
    string(REGEX REPLACE "^#include \"([^\"]+)\".*" "\\1" included "${line}")
    if(NOT EXISTS ${prefix}/include/${included})
      message(FATAL_ERROR "[headers] ${header} includes ${included}, which is not installed")
    endif()
  endforeach()
endforeach()

foreach(example cpp-find-package cpp-host cpp-interop)
  step(${example}-configure
       COMMAND ${CMAKE_COMMAND} -S ${examples}/${example} -B ${WORK_DIR}/${example} -DCMAKE_BUILD_TYPE=Release
               -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_PREFIX_PATH=${prefix})
  step(${example}-build COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/${example})
endforeach()
step(cpp-find-package-run COMMAND ${WORK_DIR}/cpp-find-package/frangi_line)
step(cpp-host-run COMMAND ${WORK_DIR}/cpp-host/frangi_file ${WORK_DIR}/cpp-host/line.png --write-test-picture)
# PoCL as the tests run it (tests/support/test_main.cpp): two threads, its
# kernel cache inside the build tree.
step(cpp-interop-run
     COMMAND ${CMAKE_COMMAND} -E env POCL_MAX_PTHREAD_COUNT=2 POCL_CACHE_DIR=${BUILD_DIR}/pocl-cache
             ${WORK_DIR}/cpp-interop/interop)

# Strand::engine brings no GPU loader into the consumer's link.
find_program(READELF readelf)
if(READELF)
  step(engine-needed COMMAND ${READELF} -d ${WORK_DIR}/cpp-find-package/frangi_line OUTPUT_VARIABLE needed)
  if(needed MATCHES "libvulkan|libOpenCL|libtbb")
    message(FATAL_ERROR "[engine-needed] a Strand::engine consumer links a private dependency:\n${needed}")
  endif()
endif()

file(MAKE_DIRECTORY ${WORK_DIR}/cpp-pkg-config)
step(cpp-pkg-config-build
     COMMAND ${CMAKE_COMMAND} -E env PKG_CONFIG_PATH=${prefix}/${LIBDIR}/pkgconfig
             make -C ${examples}/cpp-pkg-config BUILD=${WORK_DIR}/cpp-pkg-config CXX=${CXX})
step(cpp-pkg-config-run COMMAND ${WORK_DIR}/cpp-pkg-config/version_check)

# The C API: find_package(Strand) + Strand::c, and pkg-config strand-c.
step(c-configure
     COMMAND ${CMAKE_COMMAND} -S ${examples}/c -B ${WORK_DIR}/c -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix})
step(c-build COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/c)
step(c-run COMMAND ${WORK_DIR}/c/strand_c_example)
file(MAKE_DIRECTORY ${WORK_DIR}/c-pkg-config)
step(c-pkg-config-build
     COMMAND ${CMAKE_COMMAND} -E env PKG_CONFIG_PATH=${prefix}/${LIBDIR}/pkgconfig
             make -C ${examples}/c BUILD=${WORK_DIR}/c-pkg-config)
step(c-pkg-config-run COMMAND ${WORK_DIR}/c-pkg-config/strand_c_example)

# The GStreamer plugin, when it was built: gst-inspect-1.0 finds it in the
# prefix alone (its own registry file, so no home folder is needed) and
# loads it, which needs its RPATH to the prefix's libstrand_engine.
find_program(GST_INSPECT gst-inspect-1.0)
file(GLOB gst_plugin ${prefix}/${LIBDIR}/gstreamer-1.0/libgststrand.so)
if(gst_plugin AND GST_INSPECT)
  step(gstreamer-inspect
       COMMAND ${CMAKE_COMMAND} -E env GST_PLUGIN_PATH=${prefix}/${LIBDIR}/gstreamer-1.0
               GST_PLUGIN_SYSTEM_PATH_1_0= GST_REGISTRY_1_0=${WORK_DIR}/gst-registry.bin
               ${GST_INSPECT} strandfrangi OUTPUT_VARIABLE inspect)
  if(NOT inspect MATCHES "sigmas")
    message(FATAL_ERROR "[gstreamer-inspect] the installed strandfrangi lists no 'sigmas' property")
  endif()
endif()
