// libFuzzer target: strand::fuzz::runFlo (fuzz_readers.hpp).
#include "fuzz/fuzz_readers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  strand::fuzz::runFlo(data, size);
  return 0;
}
