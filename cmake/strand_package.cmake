# What `cmake --install build --prefix P` writes besides the libraries and
# headers (cmake/strand_install_library.cmake) and bin/strand: the CMake
# package (lib/cmake/Strand), the pkg-config files (lib/pkgconfig) and the
# docs (share/doc/strand). Everything generated lands in build/package/.
include(CMakePackageConfigHelpers)

set(STRAND_PACKAGE_DIR ${CMAKE_BINARY_DIR}/package)
set(STRAND_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/Strand)

install(EXPORT StrandTargets NAMESPACE Strand:: DESTINATION ${STRAND_CMAKE_INSTALL_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/StrandConfig.cmake.in
                              ${STRAND_PACKAGE_DIR}/StrandConfig.cmake
                              INSTALL_DESTINATION ${STRAND_CMAKE_INSTALL_DIR})
# 0.x: a new minor version may break the API, as the SONAME says.
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(strand_compatibility SameMinorVersion)
else()
  set(strand_compatibility SameMajorVersion)
endif()
write_basic_package_version_file(${STRAND_PACKAGE_DIR}/StrandConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY ${strand_compatibility})
install(FILES ${STRAND_PACKAGE_DIR}/StrandConfig.cmake ${STRAND_PACKAGE_DIR}/StrandConfigVersion.cmake
        DESTINATION ${STRAND_CMAKE_INSTALL_DIR})

# The .pc files locate the prefix from their own folder (${pcfiledir}), so
# the tree works wherever --prefix puts it.
set(strand_pc_dir ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
file(RELATIVE_PATH STRAND_PC_TO_PREFIX /prefix/${strand_pc_dir} /prefix)
string(REGEX REPLACE "/$" "" STRAND_PC_TO_PREFIX "${STRAND_PC_TO_PREFIX}")
# The engine's public compile definitions (the OpenCL header version of
# strand/opencl_interop.hpp), the same for pkg-config users.
get_target_property(strand_engine_defines strand_engine INTERFACE_COMPILE_DEFINITIONS)
list(TRANSFORM strand_engine_defines PREPEND -D)
list(JOIN strand_engine_defines " " STRAND_PC_DEFINES)
configure_file(${PROJECT_SOURCE_DIR}/cmake/strand.pc.in ${STRAND_PACKAGE_DIR}/strand.pc @ONLY)
configure_file(${PROJECT_SOURCE_DIR}/cmake/strand-host.pc.in ${STRAND_PACKAGE_DIR}/strand-host.pc @ONLY)
configure_file(${PROJECT_SOURCE_DIR}/cmake/strand-c.pc.in ${STRAND_PACKAGE_DIR}/strand-c.pc @ONLY)
install(FILES ${STRAND_PACKAGE_DIR}/strand.pc ${STRAND_PACKAGE_DIR}/strand-host.pc ${STRAND_PACKAGE_DIR}/strand-c.pc
        DESTINATION ${strand_pc_dir})

install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
