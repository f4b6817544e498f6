# Host layer: image I/O, CLI commands. strand_host is a library so the tests
# can drive the same code as the command line.
file(GLOB STRAND_HOST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lib/*.cpp)
add_library(strand_host STATIC ${STRAND_HOST_SOURCES})
target_include_directories(strand_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(strand_host PUBLIC strand_engine Eigen3::Eigen PRIVATE strand_warnings TIFF::TIFF)

add_executable(strand ${CMAKE_CURRENT_SOURCE_DIR}/cli/main.cpp)
target_link_libraries(strand PRIVATE strand_host strand_warnings)
set_target_properties(strand PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
