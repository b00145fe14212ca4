#include "solver/io/atomic_file.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <stdexcept>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

namespace rubble {
bool errno_means_full(int err) {
  return err == ENOSPC || err == EDQUOT || err == EFBIG;
}

const char* output_full_advice(int err) {
  return err == EFBIG ? " (file size limit, ulimit -f: raise it, then run again)"
                      : " (disk full: free space, then run again)";
}

bool output_full_said(const std::string& text) {
  return text.find(output_full_advice(EFBIG)) != std::string::npos ||
         text.find(output_full_advice(ENOSPC)) != std::string::npos;
}

namespace {

constexpr const char* kTempInfix = ".tmp."; // a temporary of TARGET is ".TARGET.tmp." + 6 mkstemp characters

[[noreturn]] void file_fail(const std::filesystem::path& path, const std::string& what, int err) {
  const std::string text = path.string() + ": " + what + ": " + std::strerror(err);
  if (errno_means_full(err)) throw OutputFull(text + output_full_advice(err));
  throw std::runtime_error(text);
}

std::filesystem::path file_directory(const std::filesystem::path& path) {
  const auto dir = path.parent_path();
  return dir.empty() ? std::filesystem::path(".") : dir;
}

// mkstemp in path's directory; the leading dot keeps temporaries out of casual listings and globs.
int file_create_temp(const std::filesystem::path& path, std::filesystem::path& temp) {
  // Built piecewise: `"." + string` trips a GCC 12 -Wrestrict false positive.
  std::string leaf = ".";
  leaf += path.filename().string();
  leaf += kTempInfix;
  leaf += "XXXXXX";
  const std::string name = (file_directory(path) / leaf).string();
  std::vector<char> buf(name.begin(), name.end());
  buf.push_back('\0');
  const int fd = ::mkstemp(buf.data());
  if (fd < 0) file_fail(path, "cannot create a temporary file in " + file_directory(path).string(), errno);
  temp = std::filesystem::path(buf.data());
  return fd;
}

// mkstemp makes 0600 files; results are meant to be shared, so keep an existing file's mode or use 0644.
void file_set_mode(int fd, const std::filesystem::path& target) {
  struct stat st {};
  const mode_t mode = ::stat(target.c_str(), &st) == 0 ? (st.st_mode & 07777) : 0644;
  (void)::fchmod(fd, mode);
}

// Without the directory fsync a power loss after rename can leave the old directory entry.
void file_sync_directory(const std::filesystem::path& target) {
  const int dfd = ::open(file_directory(target).c_str(), O_RDONLY | O_DIRECTORY);
  if (dfd < 0) return; // the rename itself succeeded; durability of the entry is best effort here
  (void)::fsync(dfd);
  ::close(dfd);
}

void file_write_all(int fd, std::string_view contents, const std::filesystem::path& path) {
  const char* p = contents.data();
  std::size_t left = contents.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      file_fail(path, "write failed", errno);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
}

} // namespace

void file_write_atomic(const std::filesystem::path& path, std::string_view contents) {
  std::filesystem::path temp;
  int fd = file_create_temp(path, temp);
  try {
    file_set_mode(fd, path);
    file_write_all(fd, contents, path);
    if (::fsync(fd) != 0) file_fail(path, "fsync failed", errno);
    const int rc = ::close(fd);
    fd = -1;
    if (rc != 0) file_fail(path, "close failed", errno);
    if (::rename(temp.c_str(), path.c_str()) != 0) file_fail(path, "rename failed", errno);
  } catch (...) {
    if (fd >= 0) ::close(fd);
    ::unlink(temp.c_str());
    throw;
  }
  file_sync_directory(path);
}

AtomicPath::AtomicPath(std::filesystem::path target) : target_(std::move(target)) {
  const int fd = file_create_temp(target_, temp_);
  file_set_mode(fd, target_);
  ::close(fd);
}

AtomicPath::~AtomicPath() {
  if (!committed_ && !temp_.empty()) ::unlink(temp_.c_str());
}

void AtomicPath::commit() {
  if (committed_ || temp_.empty())
    throw std::runtime_error(target_.string() + ": AtomicPath::commit called after commit or failure");
  try {
    const int fd = ::open(temp_.c_str(), O_RDWR);
    if (fd < 0) file_fail(target_, "cannot reopen temporary file " + temp_.string(), errno);
    const int sync_rc = ::fsync(fd);
    const int sync_err = errno;
    ::close(fd);
    if (sync_rc != 0) file_fail(target_, "fsync failed", sync_err);
    if (::rename(temp_.c_str(), target_.c_str()) != 0) file_fail(target_, "rename failed", errno);
  } catch (...) {
    ::unlink(temp_.c_str());
    temp_.clear(); // nothing left for the destructor to remove
    throw;
  }
  committed_ = true;
  file_sync_directory(target_);
}

void atomic_temps_remove(const std::filesystem::path& dir) {
  std::error_code ec;
  const std::string infix = kTempInfix;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    const auto at = name.rfind(infix);
    if (name.size() > 1 && name[0] == '.' && at != std::string::npos && at > 1 &&
        name.size() == at + infix.size() + 6)
      std::filesystem::remove(e.path(), ec);
  }
}

} // namespace rubble
