#include "solver/core/version.hpp"

#include "solver/git_version.hpp" // generated (solver/CMakeLists.txt)

namespace rubble {
const char* code_version() {
  return RUBBLE_GIT_VERSION;
}
const char* release_version() {
  return RUBBLE_RELEASE_VERSION;
}
} // namespace rubble
