// Helpers shared by the hard-case and bad-input tests: run the real `rubble` binary as a child process
// (RUBBLE_BINARY), capture its output, read what it wrote.
#pragma once

#include "solver/io/hdf5_io.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace hard {

namespace fs = std::filesystem;

inline std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// A fresh directory under /tmp, unique per test and process.
inline fs::path sandbox_make(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / fmt::format("rubble_hard_{}_{}", name, getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

inline std::string file_read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

inline void file_write(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

// Cached piles shared by all hard tests (building a 250-particle pile takes seconds; reading it, ms).
inline fs::path pile_cache_dir() {
  if (const char* env = std::getenv("RUBBLE_PILE_CACHE"); env && *env) return env;
  return fs::temp_directory_path() / "rubble-hard-piles";
}

struct CliRun {
  int rc = -1;
  std::string log; // stdout + stderr
};

// Runs `[prefix] rubble ARGS` through the shell (prefix: environment or `ulimit`), output captured.
inline CliRun rubble_cli(const std::string& args, const fs::path& log_file, const std::string& prefix = "") {
  const std::string cmd =
      prefix + " " + quote(RUBBLE_BINARY) + " " + args + " > " + quote(log_file.string()) + " 2>&1";
  const int status = std::system(("/bin/sh -c " + quote(cmd)).c_str());
  CliRun r;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.log = file_read(log_file);
  return r;
}

struct SolveRun {
  int rc = -1;
  std::string log;
  fs::path out;
  nlohmann::json result; // null unless rc == 0
};

// `rubble solve EMPTY_SCENE --set k=v ... --threads T --out DIR/out`. Every key not given keeps its
// default (docs/scene.md); the pile cache is pinned so the tests share built piles.
inline SolveRun solve_cli(const fs::path& dir, const std::vector<std::string>& sets, int threads = 1,
                          const std::string& prefix = "", const std::string& out_name = "out") {
  const fs::path scene = dir / "scene.yaml";
  if (!fs::exists(scene)) file_write(scene, "# every key from --set\n");
  std::string args = "solve " + quote(scene.string());
  bool has_cache = false;
  for (const auto& s : sets) {
    args += " --set " + quote(s);
    has_cache = has_cache || s.rfind("pile_cache=", 0) == 0;
  }
  if (!has_cache) args += " --set " + quote("pile_cache=" + pile_cache_dir().string());
  SolveRun r;
  r.out = dir / out_name;
  args += fmt::format(" --threads {} --out {}", threads, quote(r.out.string()));
  const CliRun c = rubble_cli(args, dir / (out_name + ".log"), prefix);
  r.rc = c.rc;
  r.log = c.log;
  if (r.rc == 0) r.result = nlohmann::json::parse(file_read(r.out / "result.json"));
  return r;
}

// Every number in the document is finite. nlohmann::json writes NaN and inf as null, so a null is a
// non-finite value unless the schema allows it (docs/result.md: LR_spin_period_h and a fragment's
// spin_period_h null = not rotating; the scene's k_n and dt_s null = auto,
// pile_file null = no body from a file). Strings ("inf" for no spin) are
// not numbers.
inline void json_nonfinite_collect(const nlohmann::json& j, const std::string& path,
                                   std::vector<std::string>& bad) {
  auto ends_with = [&](const std::string& tail) {
    return path.size() >= tail.size() && path.compare(path.size() - tail.size(), tail.size(), tail) == 0;
  };
  const bool fragment_spin =
      path.find(".outcome.fragments[") != std::string::npos && ends_with(".spin_period_h");
  if (j.is_null() && !ends_with(".LR_spin_period_h") && !fragment_spin && !ends_with(".scene.k_n") &&
      !ends_with(".scene.dt_s") && !ends_with(".scene.pile_file"))
    bad.push_back(path + " (null)");
  else if (j.is_object())
    for (const auto& [k, v] : j.items()) json_nonfinite_collect(v, path + "." + k, bad);
  else if (j.is_array())
    for (std::size_t i = 0; i < j.size(); ++i)
      json_nonfinite_collect(j[i], fmt::format("{}[{}]", path, i), bad);
  else if (j.is_number_float() && !std::isfinite(j.get<double>()))
    bad.push_back(path);
}

} // namespace hard
