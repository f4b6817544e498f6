# pytest files of the Python module, one ctest each: python_<file stem>.
# Run by Debian's /usr/bin/python3 (the interpreter the module is built for,
# with python3-pytest, python3-numpy and python3-skimage), importing the
# module from the build tree, with the driver settings of
# tests/support/test_main.cpp (lavapipe and PoCL on the CI machine's two
# cores, PoCL's kernel cache inside the build tree).
file(GLOB STRAND_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(test IN LISTS STRAND_PYTHON_TESTS)
  get_filename_component(name ${test} NAME_WE)
  # -p no:cacheprovider and PYTHONPYCACHEPREFIX: no .pytest_cache or
  # __pycache__ in the source tree.
  add_test(NAME python_${name}
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python_${name} PROPERTIES
    TIMEOUT 600
    LABELS "python"
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;LP_NUM_THREADS=2;POCL_MAX_PTHREAD_COUNT=2;POCL_CACHE_DIR=${CMAKE_BINARY_DIR}/pocl-cache;POCL_KERNEL_CACHE=1;PYTHONPYCACHEPREFIX=${CMAKE_BINARY_DIR}/pycache")
endforeach()

# The installed package imports with the documented PYTHONPATH
# (docs/embedding.md, "Python"): install the build into a folder of the build
# tree (the module and the shared libraries it links), then import it from there, with the source and build trees off the path.
set(STRAND_PYTHON_TEST_PREFIX ${CMAKE_BINARY_DIR}/python-install-test)
add_test(NAME python_install
         COMMAND ${CMAKE_COMMAND} -E env --unset=PYTHONPATH
                 sh -c "${CMAKE_COMMAND} --install '${CMAKE_BINARY_DIR}' --prefix '${STRAND_PYTHON_TEST_PREFIX}' >/dev/null && cd / && PYTHONPATH='${STRAND_PYTHON_TEST_PREFIX}/${CMAKE_INSTALL_LIBDIR}/python3/dist-packages' ${Python_EXECUTABLE} -c \"import strand, numpy; assert strand.__file__.startswith('${STRAND_PYTHON_TEST_PREFIX}'), strand.__file__; print(strand.__version__, strand.frangi(numpy.ones((96, 128), numpy.uint8))['vesselness'].shape)\"")
set_tests_properties(python_install PROPERTIES LABELS "python" TIMEOUT 120
                     ENVIRONMENT "PYTHONPYCACHEPREFIX=${CMAKE_BINARY_DIR}/pycache")
