// Atomic file replacement: a reader sees either the old file or the complete new one, never a partial
// write (a crashed run, a full disk or a killed sweep worker must not leave a truncated result behind).
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace rubble {

// An output could not be written because the disk, the quota or the file size limit is full (ENOSPC, EDQUOT,
// EFBIG): retrying will not help until space is freed, so a run stops at once (exit 1, an I/O error) and a
// sweep stops starting cases. what() names the file and ends with output_full_advice(errno), which
// output_full_said finds in a solver's error line.
struct OutputFull : std::runtime_error {
  using std::runtime_error::runtime_error;
};
bool errno_means_full(int err);
// " (disk full: ...)" or " (file size limit, ...)": what to do about it.
const char* output_full_advice(int err);
// The text holds an OutputFull's advice (the runner's test of a failed solve's error line).
bool output_full_said(const std::string& text);

// Write contents to a temporary file in path's directory, fsync it, rename it over path and fsync the
// directory. On any failure the temporary file is removed, an existing file at path is left untouched, and
// std::runtime_error is thrown naming path and the system's reason (strerror).
void file_write_atomic(const std::filesystem::path& path, std::string_view contents);

// For writers that create the file themselves (HDF5): reserves a unique temporary path next to the target;
// the writer writes temp(), then commit() fsyncs and renames it onto target(). If commit() was not reached
// (exception, early return) the destructor removes the temporary file.
// Removes the temporaries that file_write_atomic and AtomicPath leave in dir when their process is killed
// (SIGKILL: no destructor runs), for every target. Only for a folder one writer owns (a run's output).
void atomic_temps_remove(const std::filesystem::path& dir);

class AtomicPath {
public:
  // Throws std::runtime_error if no temporary file can be created in target's directory.
  explicit AtomicPath(std::filesystem::path target);
  ~AtomicPath();
  AtomicPath(const AtomicPath&) = delete;
  AtomicPath& operator=(const AtomicPath&) = delete;

  const std::filesystem::path& temp() const { return temp_; }
  const std::filesystem::path& target() const { return target_; }
  bool committed() const { return committed_; }

  // fsync the temporary file, rename it onto target, fsync the directory. Throws std::runtime_error (and
  // removes the temporary file) on failure. Calling it twice is an error.
  void commit();

private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  bool committed_ = false;
};

} // namespace rubble
