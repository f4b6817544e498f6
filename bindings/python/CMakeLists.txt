# The Python module `strand` (pybind11, NumPy). It is built into
# build/python/strand/ (the package's __init__.py next to the _strand
# extension), so `PYTHONPATH=build/python` imports it from the build tree.
# Without pybind11 (Debian's pybind11-dev) it is left out, with a note.

# Debian's /usr/bin/python3 (with python3-numpy, python3-skimage and
# python3-pytest), not whichever python3 comes first on PATH: the module is
# tied to the interpreter it is built for.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the strand module is built for")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3 COMPONENTS Interpreter Development.Module)
if(Python_FOUND)
  find_package(pybind11 CONFIG)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "Python module not built: needs Python 3 development files and pybind11 (pybind11-dev)")
  return()
endif()

file(GLOB STRAND_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no LTO (GCC 12 reports false -Wstringop-overflow at the LTO link) and no strip.
pybind11_add_module(strand_python NO_EXTRAS ${STRAND_PYTHON_SOURCES})
target_include_directories(strand_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(strand_python PRIVATE strand_engine strand_geometry strand_io strand_warnings)
set(STRAND_PYTHON_BUILD_DIR ${CMAKE_BINARY_DIR}/python)
set_target_properties(strand_python PROPERTIES
  OUTPUT_NAME _strand
  LIBRARY_OUTPUT_DIRECTORY ${STRAND_PYTHON_BUILD_DIR}/strand
  # Installed in <prefix>/lib/python3/dist-packages/strand/: the engine's
  # shared libraries are three levels up in <prefix>/lib.
  INSTALL_RPATH "$ORIGIN/../../.."
  BUILD_RPATH_USE_ORIGIN ON)

file(GLOB STRAND_PYTHON_PACKAGE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/strand/*.py)
foreach(py IN LISTS STRAND_PYTHON_PACKAGE)
  get_filename_component(name ${py} NAME)
  configure_file(${py} ${STRAND_PYTHON_BUILD_DIR}/strand/${name} COPYONLY)
endforeach()

# import strand with PYTHONPATH=<prefix>/lib/python3/dist-packages (Debian's
# own layout for modules of every python3 version; docs/embedding.md, "Python").
include(GNUInstallDirs)
set(STRAND_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages/strand)
install(TARGETS strand_python LIBRARY DESTINATION ${STRAND_PYTHON_INSTALL_DIR} COMPONENT python)
install(FILES ${STRAND_PYTHON_PACKAGE} DESTINATION ${STRAND_PYTHON_INSTALL_DIR} COMPONENT python)
