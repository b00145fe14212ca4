// Output folders checked before any work: a path that cannot be a folder, and a run's own file names taken
// by folders (cli/commands.hpp).
#include "cli/commands.hpp"

#include <fmt/format.h>
#include <stdexcept>

namespace rubble::cli {

void out_dir_check(const std::string& option, const std::filesystem::path& dir) {
  std::error_code ec;
  // The first part of the path that exists decides: a file there (the folder itself or one on its way) means
  // the folder can never be made.
  for (auto p = std::filesystem::absolute(dir, ec); !p.empty(); p = p.parent_path()) {
    // A symlink loop (or a link to nowhere on the way): exists() says no, and making the folder fails deep
    // in std::filesystem; said here with the option.
    if (std::filesystem::is_symlink(std::filesystem::symlink_status(p, ec)) &&
        !std::filesystem::exists(p, ec))
      throw std::runtime_error(
          fmt::format("{} {}: {} is a symbolic link to nowhere ({}): give another {}", option, dir.string(),
                      p.string(), ec ? ec.message() : std::string("its target does not exist"), option));
    if (std::filesystem::exists(p, ec)) {
      if (!std::filesystem::is_directory(p, ec))
        throw std::runtime_error(
            fmt::format("{} {}: {} is a file, not a folder: give another {} (or move the "
                        "file away)",
                        option, dir.string(), p.string(), option));
      break;
    }
    if (p == p.parent_path()) break;
  }
}

void solve_out_dir_check(const std::filesystem::path& dir) {
  out_dir_check("--out", dir);
  // The run writes DIR/checkpoint.bin and removes it when done: a folder of that name would fail the finished
  // run at its very end (and, with --resume, be taken for a checkpoint that is not there).
  const auto checkpoint = dir / "checkpoint.bin";
  std::error_code ec;
  if (std::filesystem::is_directory(checkpoint, ec))
    throw std::runtime_error(
        fmt::format("{}: is a directory, not a checkpoint: the run writes its checkpoint "
                    "under that name; remove or rename the directory, or give another "
                    "--out",
                    checkpoint.string()));
}

} // namespace rubble::cli
