#!/usr/bin/python3
"""Far-debris retirement (docs/performance.md, "Retiring escaped debris"): one row per run folder.

Usage: benchmarks/retirement_summary.py RUN_DIR...   (folders written by `rubble solve --out`)

Columns: M_LR/M_tot, particles retired, when the first was retired (t_dyn), neighbour-list builds, the
direct-gravity pair work relative to no retirement (sum over steps of N_active^2 / N^2, from the event log in
result.json: exact and independent of the machine's load), the phases' wall times and the energy drift.
"""
import json
import os
import sys


def row(run_dir):
    j = json.load(open(os.path.join(run_dir, "result.json")))
    n = j["bodies"]["N_t"] + j["bodies"]["N_p"]
    num = j["numerics"]
    ret = num.get("retirement", {"retired": 0, "event_step": [], "event_count": []})
    steps = num["steps"]
    work, active, last = 0.0, n, 0
    for step, count in zip(ret["event_step"], ret["event_count"]):
        work += (step - last) * active * active
        last, active = step, active - count
    work += (steps - last) * active * active
    first = ret["event_step"][0] * num["dt_s"] / j["bodies"]["t_dyn_s"] if ret["event_step"] else float("nan")
    ph = j["timing"]["phases_s"]
    return (os.path.basename(os.path.normpath(run_dir)), j["outcome"]["M_LR_over_M_tot"], ret["retired"], first,
            num["neighbour_builds"], work / (steps * n * n), ph["gravity"], ph["neighbours"], ph["contacts"],
            j["timing"]["wall_s"], j["diagnostics"]["energy_drift_rel"])


def main(dirs):
    if not dirs:
        sys.exit(__doc__)
    print(f"{'run':12} {'M_LR/M':>7} {'retired':>7} {'first_tdyn':>10} {'nb_builds':>9} {'pair_work':>9} "
          f"{'grav_s':>7} {'neigh_s':>7} {'cont_s':>7} {'wall_s':>7} {'dE':>8}")
    for d in dirs:
        r = row(d)
        print(f"{r[0]:12} {r[1]:7.4f} {r[2]:7d} {r[3]:10.3f} {r[4]:9d} {r[5]:9.3f} {r[6]:7.1f} {r[7]:7.1f} "
              f"{r[8]:7.1f} {r[9]:7.1f} {r[10]:8.1e}")


if __name__ == "__main__":
    main(sys.argv[1:])
