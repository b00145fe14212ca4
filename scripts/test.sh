#!/usr/bin/env bash
# Set up (packages, configure, build) and run the default test suite.
# Usage: scripts/test.sh [extra ctest arguments, e.g. -L hard]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
"$here/scripts/setup.sh" "$here/build"
ctest --test-dir "$here/build" --output-on-failure -j "$(nproc)" --timeout 600 "$@"
