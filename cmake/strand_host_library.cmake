# strand_host_library(<domain> [INTERNAL] [PUBLIC deps...] [PRIVATE deps...])
# defines the library strand_<domain> (alias strand::<domain>) from
# host/<domain>/*.cpp, with host/<domain>/include as its public include
# folder. It is a shared library installed as Strand::<domain>, headers
# included; INTERNAL makes it a static library that is not installed (eval,
# linked only into the tool, the tests and bench/).
function(strand_host_library domain)
  cmake_parse_arguments(ARG "INTERNAL" "" "PUBLIC;PRIVATE" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(ARG_INTERNAL)
    add_library(strand_${domain} STATIC ${sources})
  else()
    add_library(strand_${domain} SHARED ${sources})
  endif()
  add_library(strand::${domain} ALIAS strand_${domain})
  target_include_directories(strand_${domain} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(strand_${domain} PUBLIC ${ARG_PUBLIC} PRIVATE strand_warnings ${ARG_PRIVATE})
  if(NOT ARG_INTERNAL)
    strand_install_library(strand_${domain} ${domain} HEADERS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/include)
  endif()
endfunction()
