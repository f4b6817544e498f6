// libFuzzer target: strand::fuzz::runFloatTiff (fuzz_readers.hpp).
#include "fuzz/fuzz_readers.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  strand::io::setMaxImagePixels(strand::fuzz::kFuzzMaxImagePixels);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  strand::fuzz::runFloatTiff(data, size);
  return 0;
}
