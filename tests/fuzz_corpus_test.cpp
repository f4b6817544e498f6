// The committed fuzz corpora (tests/fuzz/corpus/<target>/: the seeds and
// every regression input of a crash the fuzzers found) replayed through the
// fuzz targets' own code (fuzz/fuzz_readers.hpp) in the ordinary build: each
// input is read, or refused with a bad-input Error (exit 2), never another
// exception or an internal fault.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "fuzz/fuzz_readers.hpp"

namespace {

namespace fs = std::filesystem;

// support/test_main.cpp sets STRAND_SOURCE_DIR to the source tree.
fs::path corpusFolder(const char* target) {
  const char* source = std::getenv("STRAND_SOURCE_DIR");
  return fs::path(source ? source : ".") / "tests" / "fuzz" / "corpus" / target;
}

std::vector<std::uint8_t> bytesOf(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class FuzzCorpus : public ::testing::TestWithParam<strand::fuzz::Target> {};

TEST_P(FuzzCorpus, EveryInputIsReadOrRefusedAsBadInput) {
  const strand::fuzz::Target target = GetParam();
  strand::io::setMaxImagePixels(strand::fuzz::kFuzzMaxImagePixels);
  // An internal-fault Error becomes an exception this test reports.
  strand::fuzz::onInternalError = [](const strand::Error& e) { throw std::logic_error(e.what()); };
  const fs::path folder = corpusFolder(target.name);
  ASSERT_TRUE(fs::is_directory(folder)) << folder;
  int inputs = 0;
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::vector<std::uint8_t> bytes = bytesOf(entry.path());
    try {
      target.run(bytes.data(), bytes.size());
    } catch (const std::exception& e) {
      ADD_FAILURE() << entry.path() << ": " << e.what();
    }
    ++inputs;
  }
  EXPECT_GT(inputs, 0) << folder << " holds no seeds";
  strand::io::setMaxImagePixels(strand::io::kDefaultMaxImagePixels);
}

// Found by fuzz_calibration (corpus/calibration/regression-*): OpenCV
// allocates a matrix's declared rows x cols before reading its data, so a
// 2 KB rig file with a broken `rows` asked for 64 GiB (ASan: out of memory;
// without it a transient allocation or an exit 1). Now refused from the
// declared size.
TEST(FuzzFindings, AHugeDeclaredMatrixIsRefusedBeforeOpenCvAllocatesIt) {
  const fs::path path =
      fs::temp_directory_path() / ("strand-huge-matrix-" + std::to_string(::getpid()) + ".yml");
  {
    std::ofstream out(path);
    out << "%YAML:1.0\n---\nimage_width: 32\nimage_height: 24\n"
           "K: !!opencv-matrix\n   rows: 100000\n   cols: 100000\n   dt: d\n   data: [ 1., 0., 0. ]\n"
           "D: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n";
  }
  try {
    strand::geometry::readCamera(path.string());
    ADD_FAILURE() << "read a 100000x100000 camera matrix";
  } catch (const strand::Error& e) {
    EXPECT_EQ(e.code(), strand::ErrorCode::Io);
    EXPECT_NE(std::string(e.what()).find("field 'K': rows = 100000, not in 1..16"), std::string::npos)
        << e.what();
  }
  fs::remove(path);
}

// Found by fuzz_calibration: an XML file with NUL bytes inside made
// OpenCV's XML parser dereference a null pointer (SIGSEGV, exit 139). Now
// refused before parsing.
TEST(FuzzFindings, AnXmlFileWithNulBytesIsRefusedNotASegfault) {
  const fs::path path = corpusFolder("calibration") / "regression-xml-with-nul-bytes.xml";
  try {
    strand::geometry::readCamera(path.string());
    ADD_FAILURE() << "read " << path;
  } catch (const strand::Error& e) {
    EXPECT_EQ(e.code(), strand::ErrorCode::Io);
    EXPECT_NE(std::string(e.what()).find("NUL byte at offset 14"), std::string::npos) << e.what();
  }
}

std::string targetName(const ::testing::TestParamInfo<strand::fuzz::Target>& target) {
  return target.param.name;
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzCorpus, ::testing::ValuesIn(strand::fuzz::kTargets), targetName);

}  // namespace
