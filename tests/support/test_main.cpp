// main() of every test binary. Pins the CPU drivers to the CI machine's two
// cores and keeps PoCL's kernel cache in the build tree, before any driver
// is loaded; values already in the environment win.
#include <gtest/gtest.h>

#include <cstdlib>

int main(int argc, char** argv) {
  setenv("LP_NUM_THREADS", "2", 0);
  setenv("POCL_MAX_PTHREAD_COUNT", "2", 0);
  setenv("POCL_CACHE_DIR", STRAND_TEST_CACHE_DIR, 0);
  setenv("POCL_KERNEL_CACHE", "1", 0);
  setenv("STRAND_BINARY", STRAND_BINARY_PATH, 0);
  setenv("STRAND_SOURCE_DIR", STRAND_SOURCE_PATH, 0);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
