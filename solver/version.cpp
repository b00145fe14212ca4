#include "solver/version.hpp"

namespace rubble {
const char* code_version() {
  return RUBBLE_GIT_VERSION;
}
} // namespace rubble
