// main() of the GStreamer plugin tests: the environment of tests/support/
// test_main.cpp (lavapipe and PoCL on two cores, PoCL's cache in the build
// tree), plus GST_PLUGIN_PATH at the plugin in the build tree and a
// registry inside the build tree, so no home-directory registry is needed.
// gst-launch-1.0 / gst-inspect-1.0 run by the tests inherit it.
#include <gst/gst.h>
#include <gtest/gtest.h>

#include <cstdlib>

int main(int argc, char** argv) {
  setenv("LP_NUM_THREADS", "2", 0);
  setenv("POCL_MAX_PTHREAD_COUNT", "2", 0);
  setenv("POCL_CACHE_DIR", STRAND_TEST_CACHE_DIR, 0);
  setenv("POCL_KERNEL_CACHE", "1", 0);
  setenv("GST_PLUGIN_PATH", STRAND_GST_PLUGIN_DIR, 1);
  setenv("GST_REGISTRY", STRAND_GST_REGISTRY, 1);
  gst_init(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
