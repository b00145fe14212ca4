"""Kernel cost per particle against N (one thread, CPU time) and the speed-up from 1 to 2 threads (wall time),
from bench_kernels' Google Benchmark JSON (medians of repetitions).
Usage: /usr/bin/python3 benchmarks/plot_kernels.py BENCH.json OUT.png
  BENCH.json: benchmarks/run_kernels.sh --filter 'Contacts|Neighbour|Block|Gravity' --json BENCH.json
Per particle: per step for the contact kernels and the integrator blocks (a block is 10 steps), per call for
the neighbour build and the gravity kernels. Contacts should be flat in N (linear cost), the tree walk grow
like log N, direct summation like N."""
import json
import math
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

doc = json.load(open(sys.argv[1]))
scale = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}
data = {}  # (kernel, N, threads) -> (cpu ns, real ns)
for b in doc["benchmarks"]:
    if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
        continue
    m = re.match(r"BM_(\w+)/(\d+)(?:/(\d+))?", b.get("run_name", b["name"]))
    if not m:
        continue
    kernel, n, threads = m.group(1), int(m.group(2)), int(m.group(3) or 1)
    if kernel == "GravityTreeWalkTheta":
        continue  # a theta scan at one N, not a size scan
    s = scale[b["time_unit"]]
    data[(kernel, n, threads)] = (b["cpu_time"] * s, b["real_time"] * s)

LABELS = {
    "ContactsTangential": "contacts, friction (per step)",
    "ContactsNormalOnly": "contacts, normal only (per step)",
    "ContactsTangentialRandomOrder": "contacts, friction, random order (per step)",
    "NeighbourBuild": "neighbour build (per build)",
    "BlockGravityOff": "full step, no gravity",
    "BlockGravityEvery10": "full step, gravity every 10",
    "GravityTreeBuild": "tree build (per call)",
    "GravityTreeWalk": "tree walk, theta 0.5 (per call)",
    "GravityDirect": "direct summation (per call)",
}
fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 4.8))
for i, (kernel, label) in enumerate(LABELS.items()):
    pts = sorted((n, v[0]) for (k, n, t), v in data.items() if k == kernel and t == 1)
    if not pts:
        continue
    steps = 10 if kernel.startswith("Block") else 1
    ax.plot([n for n, _ in pts], [c / (n * steps) for n, c in pts], "o-", color=f"C{i}", label=label)
    sp = sorted((n, data[(kernel, n, 1)][1] / data[(kernel, n, 2)][1])
                for (k, n, t) in data if k == kernel and t == 2 and (kernel, n, 1) in data)
    if sp:
        ax2.plot([n for n, _ in sp], [s for _, s in sp], "o-", color=f"C{i}", label=label)
ax.set_xscale("log")
ax.set_yscale("log")
ax.set_xlabel("particles N")
ax.set_ylabel("CPU time per particle (ns), 1 thread")
ax.set_title("cost per particle (flat = linear in N)", fontsize=9)
ax.legend(fontsize=7)
ax2.axhline(1, color="grey", lw=1)
ax2.axhline(2, color="grey", lw=1, ls=":")
ax2.set_xscale("log")
ax2.set_xlabel("particles N")
ax2.set_ylabel("wall time 1 thread / 2 threads")
ctx = doc.get("context", {})
load = ", ".join(f"{x:.1f}" for x in ctx.get("load_avg", []))
ax2.set_title(f"speed-up from 1 to 2 threads (load average {load} at start)", fontsize=9)
ax2.legend(fontsize=7)
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=120)
print(f"wrote {sys.argv[2]}")
