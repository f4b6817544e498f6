#include "strand/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "strand/error.hpp"

namespace strand::io {
namespace {

namespace fs = std::filesystem;

thread_local OutputGroup* tCurrentGroup = nullptr;

std::string lastError() {
  return std::strerror(errno);
}

// The file a write to `path` lands in: a symlink (or a chain of them) is
// followed, so replacing the target keeps the link.
fs::path resolveTarget(const std::string& path) {
  fs::path p(path);
  std::error_code ec;
  for (int hops = 0; hops < 40 && fs::is_symlink(fs::symlink_status(p, ec)); ++hops) {
    const fs::path link = fs::read_symlink(p, ec);
    if (ec) break;
    p = link.is_absolute() ? link : p.parent_path() / link;
  }
  require(!fs::is_symlink(fs::symlink_status(p, ec)), ErrorCode::Io, path,
          "too many levels of symbolic links");
  return p;
}

fs::path folderOf(const fs::path& target) {
  return target.has_parent_path() ? target.parent_path() : fs::path(".");
}

// mkstemp creates 0600; give the file the mode the old one had, or the mode
// a plain create would (0666 less the umask).
void setMode(int fd, const fs::path& target) {
  struct stat st {};
  mode_t mode = 0;
  if (::stat(target.c_str(), &st) == 0) {
    mode = st.st_mode & 07777;
  } else {
    const mode_t mask = ::umask(0);
    ::umask(mask);
    mode = 0666 & ~mask;
  }
  (void)::fchmod(fd, mode);
}

void syncFolder(const fs::path& target) {
  const int fd = ::open(folderOf(target).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;  // best effort: the rename itself has happened
  (void)::fsync(fd);
  ::close(fd);
}

// Writes all of `bytes` to `fd`, retrying short writes.
void writeAll(int fd, const void* bytes, std::size_t size, const std::string& path) {
  const auto* p = static_cast<const char*>(bytes);
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    require(n > 0, ErrorCode::Io, path, "write failed: " + lastError() + " (disk full?)");
    p += n;
    size -= static_cast<std::size_t>(n);
  }
}

}  // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  require(!path_.empty(), ErrorCode::InvalidArgument, "output", "empty output path");
  const fs::path target = resolveTarget(path_);
  target_ = target.string();
  std::error_code ec;
  const fs::file_status st = fs::status(target, ec);
  require(!fs::is_directory(st), ErrorCode::Io, path_, "is a directory, not a file");
  if (!ec && fs::exists(st) && !fs::is_regular_file(st)) {
    direct_ = true;
    temp_ = path_;
    return;
  }
  const std::string ext = target.extension().string();
  const std::string name = (folderOf(target) / ("." + target.stem().string() + ".XXXXXX" + ext)).string();
  std::vector<char> templ(name.begin(), name.end());
  templ.push_back('\0');
  fd_ = ::mkstemps(templ.data(), static_cast<int>(ext.size()));
  require(fd_ >= 0, ErrorCode::Io, path_,
          "cannot open for writing: cannot create a temporary file in " + folderOf(target).string() + ": " +
              lastError() + " (check the directory exists and is writable)");
  temp_.assign(templ.data());
  setMode(fd_, target);
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!direct_ && !done_) ::unlink(temp_.c_str());
}

void AtomicFile::sync() {
  if (direct_ || synced_) return;
  // fsync through our descriptor covers what the writer wrote through its own.
  require(::fsync(fd_) == 0, ErrorCode::Io, path_, "write failed at sync: " + lastError() + " (disk full?)");
  const int fd = fd_;
  fd_ = -1;
  require(::close(fd) == 0, ErrorCode::Io, path_, "write failed at close: " + lastError() + " (disk full?)");
  synced_ = true;
}

void AtomicFile::rename() {
  if (direct_ || done_) return;
  sync();
  require(::rename(temp_.c_str(), target_.c_str()) == 0, ErrorCode::Io, path_,
          "cannot replace the file: " + lastError());
  done_ = true;
  syncFolder(target_);
}

OutputGroup::OutputGroup() : outer_(tCurrentGroup) {
  tCurrentGroup = this;
}

OutputGroup::~OutputGroup() {
  tCurrentGroup = outer_;
}

void OutputGroup::commit() {
  tCurrentGroup = outer_;
  for (auto& f : files_) f->rename();
  files_.clear();
}

void writeFileAtomically(const std::string& path, const std::function<void(const std::string&)>& writer) {
  auto file = std::make_unique<AtomicFile>(path);
  const std::string& temp = file->tempPath();
  try {
    writer(temp);
  } catch (const Error& e) {
    // Name the target, not the hidden temporary.
    std::string what = e.what();
    for (auto at = what.find(temp); at != std::string::npos && temp != path; at = what.find(temp))
      what.replace(at, temp.size(), path);
    const std::string context = e.context() == temp ? path : e.context();
    if (what.rfind(context + ": ", 0) == 0) what = what.substr(context.size() + 2);
    throw Error(e.code(), context, what);
  }
  file->sync();
  if (tCurrentGroup) {
    tCurrentGroup->add(std::move(file));
  } else {
    file->rename();
  }
}

void writeFileAtomically(const std::string& path, const void* bytes, std::size_t size) {
  writeFileAtomically(path, [&](const std::string& file) {
    const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    require(fd >= 0, ErrorCode::Io, path,
            "cannot open for writing: " + lastError() + " (check the directory exists and is writable)");
    try {
      writeAll(fd, bytes, size, path);
    } catch (...) {
      ::close(fd);
      throw;
    }
    require(::close(fd) == 0, ErrorCode::Io, path, "write failed: " + lastError() + " (disk full?)");
  });
}

}  // namespace strand::io
