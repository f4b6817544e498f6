# The sanitizer trees' test binaries (make sanitize, make tsan;
# docs/reliability.md, "Sanitizers"): the tests that need only the engine,
# built against the engine alone, so that a sanitizer tree compiles the
# engine and these files, not the host libraries and the command line the
# other test binaries link (the host's readers are fuzzed, tests/fuzz).
# The C API test, against strand_c, runs too.
if(STRAND_SANITIZE_THREAD)
  set(kind TSan)
  # The concurrency tests: pipelines on several threads, and the C API's.
  set(san_tests pipeline_threads_test pipeline_test)
  set(san_env "TSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/tsan.supp:halt_on_error=1:second_deadlock_stack=1")
else()
  set(kind ASan)
  set(san_tests pipeline_threads_test pipeline_test image_view_test frangi_params_test optical_flow_params_test
                directional_blur_test vulkan_backend_test opencl_backend_test embedding_device_frames_test)
  set(san_env "ASAN_OPTIONS=detect_leaks=1:suppressions=${CMAKE_CURRENT_SOURCE_DIR}/asan.supp"
              "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0"
              "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:suppressions=${CMAKE_CURRENT_SOURCE_DIR}/ubsan.supp")
endif()
set(tests_dir ${PROJECT_SOURCE_DIR}/tests)

add_library(strand_san_support STATIC ${tests_dir}/support/test_support.cpp ${tests_dir}/support/test_main.cpp
                                      ${PROJECT_SOURCE_DIR}/host/eval/synthetic_lines.cpp)
# Header-only parts of the host: the tolerances, the synthetic lines' header.
target_include_directories(strand_san_support PUBLIC ${tests_dir} ${PROJECT_SOURCE_DIR}/engine
                                                     ${PROJECT_SOURCE_DIR}/host/eval/include)
target_link_libraries(strand_san_support PUBLIC strand_engine GTest::gtest Vulkan::Vulkan OpenCL::OpenCL
                                         PRIVATE strand_warnings)
target_compile_definitions(strand_san_support PRIVATE
  STRAND_TEST_CACHE_DIR="${CMAKE_BINARY_DIR}/pocl-cache"
  STRAND_BINARY_PATH="${CMAKE_BINARY_DIR}/strand-not-built"
  STRAND_SOURCE_PATH="${PROJECT_SOURCE_DIR}")

# clang links a C program with UBSan's C runtime only; the engine's C++
# checks (vptr, function types) need the C++ one: link it as C++.
set_target_properties(c_api_test PROPERTIES LINKER_LANGUAGE CXX)
set(san_targets c_api_test)
foreach(name IN LISTS san_tests)
  add_executable(san_${name} ${tests_dir}/${name}.cpp)
  target_link_libraries(san_${name} PRIVATE strand_san_support strand_warnings)
  gtest_discover_tests(san_${name} TEST_PREFIX "${kind}." DISCOVERY_TIMEOUT 120
                       PROPERTIES TIMEOUT 600 LABELS sanitized ENVIRONMENT "${san_env}")
  list(APPEND san_targets san_${name})
endforeach()
add_test(NAME ${kind}.CApi COMMAND c_api_test)
set_tests_properties(${kind}.CApi PROPERTIES TIMEOUT 600 LABELS sanitized ENVIRONMENT
  "LP_NUM_THREADS=2;POCL_MAX_PTHREAD_COUNT=2;POCL_CACHE_DIR=${CMAKE_BINARY_DIR}/pocl-cache;POCL_KERNEL_CACHE=1;${san_env}")
add_custom_target(strand_sanitized_tests DEPENDS ${san_targets})
