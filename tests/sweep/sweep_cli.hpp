// What the end-to-end sweep tests share: a scratch folder per test, and running the `rubble` binary.
#pragma once

#include "sweep/store.hpp"

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <iterator>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace rubble::test {

namespace fs = std::filesystem;

// A scratch folder named after the test suite, `name` and the process id (two checkouts' suites can run at
// once), removed with its contents at the end, even if a test made it read-only.
struct Sandbox {
  fs::path dir;
  explicit Sandbox(const std::string& name) {
    const char* suite = ::testing::UnitTest::GetInstance()->current_test_suite()->name();
    dir = fs::temp_directory_path() /
          ("rubble_test_" + std::string(suite) + "_" + name + "_" + std::to_string(getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Sandbox() {
    fs::permissions(dir, fs::perms::owner_all, fs::perm_options::add);
    fs::remove_all(dir);
  }
  fs::path db() const { return dir / "r.sqlite"; }
  fs::path write(const std::string& file, const std::string& text) const {
    std::ofstream(dir / file, std::ios::binary) << text;
    return dir / file;
  }
};

inline std::string quote(const std::string& s) {
  return "'" + s + "'";
}

// Runs `rubble ARGS` through the shell; returns the exit code, output captured in `out`. Each call has its
// own log file: tests run two at once from threads (a shared one mixed their outputs).
inline int rubble_cli(const std::string& args, std::string* out = nullptr, const std::string& env = "") {
  static std::atomic<int> calls{0};
  const auto log = fs::temp_directory_path() /
                   ("rubble_test_out_" + std::to_string(getpid()) + "_" + std::to_string(++calls));
  const std::string cmd =
      env + " " + quote(RUBBLE_BINARY) + " " + args + " > " + quote(log.string()) + " 2>&1";
  const int rc = std::system(cmd.c_str());
  if (out) {
    std::ifstream in(log);
    out->assign(std::istreambuf_iterator<char>(in), {});
  }
  fs::remove(log);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// The first column of the first row of a query, as an integer.
inline int count(const rubble::sweep::Store& s, const std::string& sql) {
  return std::stoi(s.query(sql).rows.at(0).at(0).value_or("0"));
}

} // namespace rubble::test
