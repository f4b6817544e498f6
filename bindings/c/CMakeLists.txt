# strand_c: the C API (include/strand.h) as a shared library. The engine is
# linked privately and only the strand_* functions are exported.
file(GLOB STRAND_C_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(strand_c SHARED ${STRAND_C_SOURCES})
target_include_directories(strand_c PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(strand_c PRIVATE strand_engine strand_warnings)
target_compile_definitions(strand_c PRIVATE STRAND_C_BUILDING)
set_target_properties(strand_c PROPERTIES
  C_VISIBILITY_PRESET hidden
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
# Strand::c in the installed package (SONAME, RPATH, include/strand.h).
strand_install_library(strand_c c HEADERS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/include)
