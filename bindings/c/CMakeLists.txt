# strand_c: the C API (include/strand.h) as a shared library. The engine is
# linked privately and only the strand_* functions are exported.
file(GLOB STRAND_C_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(strand_c SHARED ${STRAND_C_SOURCES})
target_include_directories(strand_c PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(strand_c PRIVATE strand_engine strand_warnings)
target_compile_definitions(strand_c PRIVATE STRAND_C_BUILDING
  STRAND_C_VERSION="${PROJECT_VERSION}"
  STRAND_C_VERSION_MAJOR=${PROJECT_VERSION_MAJOR}
  STRAND_C_VERSION_MINOR=${PROJECT_VERSION_MINOR}
  STRAND_C_VERSION_PATCH=${PROJECT_VERSION_PATCH})
set_target_properties(strand_c PROPERTIES
  C_VISIBILITY_PRESET hidden
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  # The static engine's symbols stay inside the library.
  LINK_OPTIONS "LINKER:--exclude-libs,ALL")
# The engine is linked into this shared library, so it must be position
# independent (a no-op once the engine is a shared library itself).
set_property(TARGET strand_engine PROPERTY POSITION_INDEPENDENT_CODE ON)
