// Safe writes (docs/reliability.md): an output is written to a temporary file
// in the target's folder, flushed, fsync'ed and checked, then renamed over
// the target, so a reader sees the old file or the whole new one, never a
// torn or truncated one; on any failure the temporary is removed and what
// existed before is unchanged.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace strand::io {

// One output file being written. The writer writes the whole file at
// tempPath() (a fresh, empty file ".STEM.XXXXXX.EXT" next to the target, so a
// library that picks its format by extension still can); commit() syncs it
// and renames it over the target. Destroyed uncommitted, it removes the
// temporary and leaves the target as it was.
//
// A symlink at `path` is followed: the file it names is replaced and the link
// kept. A target that exists and is not a regular file (a device such as
// /dev/stdout or /dev/full, a FIFO) cannot be replaced by rename: tempPath()
// is then the target itself and commit() only checks.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::string& path() const { return path_; }
  const std::string& tempPath() const { return temp_; }
  // fsync and close the temporary (a deferred write error shows here), then
  // rename it over the target. Throws Io naming path().
  void sync();
  void rename();
  void commit() {
    sync();
    rename();
  }

 private:
  std::string path_, target_, temp_;
  int fd_ = -1;
  bool direct_ = false, synced_ = false, done_ = false;
};

// While an OutputGroup is alive on this thread, writeFileAtomically writes
// and syncs each file but keeps its rename for commit(), so a command with
// several outputs replaces none of them unless all were written. Destroyed
// uncommitted (an error), it removes every temporary.
class OutputGroup {
 public:
  OutputGroup();
  ~OutputGroup();
  OutputGroup(const OutputGroup&) = delete;
  OutputGroup& operator=(const OutputGroup&) = delete;

  void add(std::unique_ptr<AtomicFile> file) { files_.push_back(std::move(file)); }
  // Renames every staged file over its target, in the order written.
  void commit();

 private:
  std::vector<std::unique_ptr<AtomicFile>> files_;
  OutputGroup* outer_;
};

// Calls `writer(tempPath)` to write the whole file, then commits it (or, in an
// OutputGroup, stages it). The writer throws on failure; any exception removes
// the temporary and propagates, with the temporary's name replaced by `path`.
void writeFileAtomically(const std::string& path, const std::function<void(const std::string&)>& writer);

// The same for bytes already in memory: every write and the close are checked
// (a full disk shows only there).
void writeFileAtomically(const std::string& path, const void* bytes, std::size_t size);

}  // namespace strand::io
