# The host side: one static library per domain folder, each with its own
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
