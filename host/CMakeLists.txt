# The host side: one library per domain folder, each with its own
# include folder (include/strand/<domain>/) and namespace (strand::<domain>).
# Dependencies run one way and only through target links, so a header of a
# domain that a target does not link is not on its include path:
#
#   engine <- io <- geometry <- tracking <- cli
#               \-- motion -----------------/
#   eval (accuracy, synthetic scenes, bench helpers) <- cli, tests, bench
include(${PROJECT_SOURCE_DIR}/cmake/strand_host_library.cmake)

add_subdirectory(io)
add_subdirectory(geometry)
add_subdirectory(motion)
add_subdirectory(tracking)
add_subdirectory(eval)
add_subdirectory(cli)

# io, geometry, motion and tracking are shared libraries that embedders use
# (eval and cli are static, internal); Strand::host is all four at once.
add_library(strand_host INTERFACE)
target_link_libraries(strand_host INTERFACE strand_io strand_geometry strand_motion strand_tracking)
strand_install_library(strand_host host)
