#!/usr/bin/env bash
# Kernel benchmarks (bench_kernels: contacts, neighbour build, integrator block, gravity) as Markdown tables of
# medians over REPS repetitions: real time and CPU time per call (ms), CPU time per step, and particle-steps/s
# from the CPU time. On a loaded machine the real time also counts other jobs' turns on the core; the
# CPU time of a 1-thread row is what the code costs. 2-thread rows: CPU time is the main thread's only.
#
# Usage: benchmarks/run_kernels.sh [--reps R] [--filter REGEX] [--min-time S] [--json FILE]
set -euo pipefail

here="$(cd "$(dirname "$0")/.." && pwd)"
reps=3
filter='Contacts|Neighbour|Block'
min_time=0.3
json=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --reps) reps="$2"; shift 2 ;;
    --filter) filter="$2"; shift 2 ;;
    --min-time) min_time="$2"; shift 2 ;;
    --json) json="$2"; shift 2 ;;
    -h|--help) sed -n 2,7p "$0"; exit 0 ;;
    *) echo "unknown argument: $1" >&2; exit 2 ;;
  esac
done
bench="$here/build/benchmarks/bench_kernels"
[[ -x "$bench" ]] || { echo "build it first: cmake --build build --target bench_kernels" >&2; exit 1; }
out="${json:-$(mktemp /tmp/bench_kernels.XXXXXX.json)}"
"$bench" --benchmark_filter="$filter" --benchmark_repetitions="$reps" --benchmark_min_time="$min_time" \
  --benchmark_report_aggregates_only=true --benchmark_out="$out" --benchmark_out_format=json > /dev/null

/usr/bin/python3 - "$out" <<'PY'
import json, re, sys
doc = json.load(open(sys.argv[1]))
ctx = doc["context"]
print(f"bench_kernels, {ctx.get('num_cpus')} CPUs at {ctx.get('mhz_per_cpu')} MHz, load average "
      f"{', '.join(f'{x:.1f}' for x in ctx.get('load_avg', []))}; medians of {doc['benchmarks'][0].get('repetitions', 1)}")
print("| benchmark | N | threads | real ms | CPU ms | CPU ms/step | Mpart-steps/s (CPU) | extra |")
print("|---|---|---|---|---|---|---|---|")
skip = {"name", "run_name", "run_type", "repetitions", "repetition_index", "threads", "aggregate_name",
        "aggregate_unit", "iterations", "real_time", "cpu_time", "time_unit", "family_index",
        "per_family_instance_index", "particle-steps/s", "builds/s"}
for b in doc["benchmarks"]:
    if b.get("aggregate_name") != "median":
        continue
    m = re.match(r"BM_(\w+)/(\d+)(?:/(\d+))?", b["run_name"])
    name, n = m.group(1), int(m.group(2))
    threads = m.group(3) or "1"
    scale = {"ms": 1.0, "us": 1e-3, "ns": 1e-6, "s": 1e3}[b["time_unit"]]
    real, cpu = b["real_time"] * scale, b["cpu_time"] * scale
    steps = 10 if name.startswith("Block") else 1
    per_step = cpu / steps if not name.startswith(("Neighbour", "GravityTree", "GravityDirect")) else None
    rate = f"{n * steps / (cpu * 1e-3) / 1e6:.2f}" if per_step is not None else ""
    extra = ", ".join(f"{k}={v:.3g}" for k, v in b.items() if k not in skip and isinstance(v, (int, float)))
    print(f"| {name} | {n} | {threads} | {real:.3f} | {cpu:.3f} | "
          f"{'' if per_step is None else f'{per_step:.4f}'} | {rate} | {extra} |")
PY
