// Runs the `rubble` binary under test (RUBBLE_BINARY) for the solver's CLI tests: exit code and the output
// (stdout and stderr together).
#pragma once

#include <array>
#include <cstdio>
#include <string>
#include <sys/wait.h>

namespace rubble::test {

struct CliRun {
  int code = -1;
  std::string output;
};

inline CliRun rubble(const std::string& args) {
  const std::string cmd = std::string(RUBBLE_BINARY) + " " + args + " 2>&1";
  CliRun r;
  FILE* pipe = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), pipe)) r.output += buf.data();
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

} // namespace rubble::test
