#!/usr/bin/env bash
# Whole-run timing of the reference scene (campaigns/scenes/headon.yaml: N_t = 1000, 3 t_dyn): runs
# `rubble solve` REPS times and prints wall time, phase times (from result.json "timing") and particle-steps/s,
# then the medians. Piles come from $RUBBLE_PILE_CACHE (default /tmp/piles-bench); the first run builds them,
# so its "pile" phase is the build and later runs read the cache.
#
# Usage: benchmarks/run_scene_timing.sh [--reps R] [--threads T] [--rubble PATH] [--set key=value ...]
set -euo pipefail

here="$(cd "$(dirname "$0")/.." && pwd)"
reps=1
threads=0
rubble="$here/build/cli/rubble"
sets=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --reps) reps="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --rubble) rubble="$2"; shift 2 ;;
    --set) sets+=(--set "$2"); shift 2 ;;
    -h|--help) sed -n 2,8p "$0"; exit 0 ;;
    *) echo "unknown argument: $1" >&2; exit 2 ;;
  esac
done
[[ -x "$rubble" ]] || rubble="$(command -v rubble || true)"
[[ -x "$rubble" ]] || { echo "rubble not found: build it (cmake --build build --target rubble)" >&2; exit 1; }
export RUBBLE_PILE_CACHE="${RUBBLE_PILE_CACHE:-/tmp/piles-bench}"

work="$(mktemp -d /tmp/scene-timing.XXXXXX)"
trap 'rm -rf "$work"' EXIT
for ((k = 1; k <= reps; ++k)); do
  "$rubble" solve "$here/campaigns/scenes/headon.yaml" --out "$work/run$k" --threads "$threads" --quiet \
    "${sets[@]}" > "$work/run$k.stdout"
done

/usr/bin/python3 - "$work" "$reps" <<'PY'
import json, statistics, sys
work, reps = sys.argv[1], int(sys.argv[2])
cols = ["wall_s", "pile", "setup", "neighbours", "contacts", "gravity", "integrate", "outcome", "output"]
rows = []
for k in range(1, reps + 1):
    r = json.load(open(f"{work}/run{k}/result.json"))
    t = r["timing"]
    row = {"wall_s": t["wall_s"], **t["phases_s"], "Mps": t["particle_steps_per_s"] / 1e6,
           "steps": r["numerics"]["steps"], "threads": t["threads"],
           "M_LR": r["outcome"]["M_LR_over_M_tot"], "N": r["bodies"]["N_t"] + r["bodies"]["N_p"]}
    rows.append(row)
print(f"reference scene headon.yaml: N = {rows[0]['N']}, {rows[0]['steps']} steps, threads = {rows[0]['threads']}")
head = ["run"] + cols + ["ms/step", "Mpart-steps/s", "M_LR/M_tot"]
print("| " + " | ".join(head) + " |")
print("|" + "---|" * len(head))
def line(name, row):
    step_ms = 1e3 * (row["neighbours"] + row["contacts"] + row["gravity"] + row["integrate"]) / row["steps"]
    vals = [f"{row[c]:.2f}" for c in cols] + [f"{step_ms:.3f}", f"{row['Mps']:.2f}", f"{row['M_LR']:.4f}"]
    print("| " + " | ".join([name] + vals) + " |")
for k, row in enumerate(rows, 1):
    line(str(k), row)
if reps > 1:
    med = {c: statistics.median(r[c] for r in rows) for c in rows[0] if isinstance(rows[0][c], (int, float))}
    line("median", med)
PY
