#!/usr/bin/env bash
# The main job: set up, run the embedded default campaign (campaigns/quick.yaml), print its outcomes and the
# fitted Q*_RD per group, K and c*, and write the figures.
# Usage: scripts/run.sh [OUT_DIR]   (default: out/quick; the results database is OUT_DIR/results.sqlite)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$here/out/quick}
"$here/scripts/setup.sh" "$here/build" >/dev/null
rubble="$here/build/cli/rubble"
mkdir -p "$out"
export RUBBLE_PILE_CACHE=${RUBBLE_PILE_CACHE:-$here/out/piles}
"$rubble" run "$here/campaigns/quick.yaml" --db "$out/results.sqlite" --jobs 2 --threads-per-job 1
"$rubble" results --db "$out/results.sqlite" --campaign quick
"$rubble" analyze --db "$out/results.sqlite" --campaign quick --out "$out/analysis"
"$rubble" report --db "$out/results.sqlite" --campaign quick --out "$out/report" >/dev/null
echo "report: $out/report/report.html (rubble show --db $out/results.sqlite --case CASE_ID for one run)"
