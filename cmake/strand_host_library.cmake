# strand_host_library(<domain> [PUBLIC deps...] [PRIVATE deps...]) defines the
# static library strand_<domain> from host/<domain>/*.cpp, with
# host/<domain>/include as its public include folder.
function(strand_host_library domain)
  cmake_parse_arguments(ARG "" "" "PUBLIC;PRIVATE" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  add_library(strand_${domain} STATIC ${sources})
  add_library(strand::${domain} ALIAS strand_${domain})
  target_include_directories(strand_${domain} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(strand_${domain} PUBLIC ${ARG_PUBLIC} PRIVATE strand_warnings ${ARG_PRIVATE})
endfunction()
