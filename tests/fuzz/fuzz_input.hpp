// What every fuzz target shares. Strand's readers take a path (they check
// the file type and size before reading), so each input is written to one
// file per process and the reader is given its name.
//
// The contract checked: a reader returns, or throws a strand::Error whose
// code means bad input (InvalidArgument, InvalidImage, Io: exit 2 on the
// command line). Any other exception escapes LLVMFuzzerTestOneInput and
// aborts, and an Error that claims an internal fault traps: both are
// crashes for libFuzzer, as are the sanitizers' reports.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "strand/error.hpp"

namespace strand::fuzz {

// One file, $TMPDIR (or /tmp)/strand-fuzz-PID<extension>, rewritten with
// each input; the extension picks the format where the reader goes by it
// (FileStorage). Removed when libFuzzer exits normally; a crash leaves it.
class InputFile {
 public:
  explicit InputFile(const char* extension) {
    const char* dir = std::getenv("TMPDIR");
    path_ = std::string(dir && *dir ? dir : "/tmp") + "/strand-fuzz-" + std::to_string(getpid()) + extension;
  }
  ~InputFile() { std::remove(path_.c_str()); }
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  const std::string& write(const std::uint8_t* data, std::size_t size) const {
    std::FILE* f = std::fopen(path_.c_str(), "wb");
    if (!f || (size > 0 && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
      std::perror(path_.c_str());
      std::abort();  // the harness, not the reader, failed
    }
    return path_;
  }

 private:
  std::string path_;
};

inline bool isBadInput(const Error& e) {
  return e.code() == ErrorCode::InvalidArgument || e.code() == ErrorCode::InvalidImage ||
         e.code() == ErrorCode::Io;
}

// What an Error that is not bad input does: the fuzzers abort (a crash for
// libFuzzer); fuzz_corpus_test rethrows it as a test failure.
inline void (*onInternalError)(const Error&) = [](const Error& e) {
  std::fprintf(stderr, "strand fuzz: a reader reported an internal fault: %s\n", e.what());
  std::abort();
};

// Runs `read`; a bad-input Error is the expected answer to most inputs.
template <class Read>
void expectReadOrBadInput(Read&& read) {
  try {
    read();
  } catch (const Error& e) {
    if (!isBadInput(e)) onInternalError(e);
  }
}

}  // namespace strand::fuzz
