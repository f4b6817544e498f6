// The version in one place: project(VERSION) in CMakeLists.txt reaches the
// generated strand/version.hpp macros and the library's strand::version()
// (STRAND_TEST_VERSION is PROJECT_VERSION, handed over by tests/CMakeLists).
#include <gtest/gtest.h>

#include <string>

#include "strand/version.hpp"

TEST(Version, LibraryReportsTheProjectVersion) {
  EXPECT_EQ(std::string(strand::version()), STRAND_TEST_VERSION);
}

TEST(Version, HeaderMacrosMatchTheLibrary) {
  EXPECT_EQ(std::string(STRAND_VERSION_STRING), strand::version());
  const std::string composed = std::to_string(STRAND_VERSION_MAJOR) + "." +
                               std::to_string(STRAND_VERSION_MINOR) + "." +
                               std::to_string(STRAND_VERSION_PATCH);
  EXPECT_EQ(composed, STRAND_VERSION_STRING);
}
