#!/usr/bin/python3
"""Finished runs as the cost model sees them (sweep/cost_model.hpp), as CSV: the fixture of the held-back test
(tests/sweep/data/cost_runs.csv) and the data behind docs/sweep.md's cost-model figures.

    /usr/bin/python3 benchmarks/cost_runs.py --db A.sqlite --db B.sqlite --result DIR/result.json > runs.csv

Each database row is what Store::cost_samples reads (the same SQL); each --result is a `rubble solve` output
(its scene and timing). Columns: source, particles, particle_steps (planned), gravity_every, early_stop,
steps_fraction (taken / planned), core_s ((wall - pile building) x threads), threads.
"""
import argparse
import csv
import json
import math
import sqlite3
import sys

SQL = """
SELECT r.N_t + r.N_p, c.cost_particle_steps, COALESCE(r.gravity_every, 1),
       COALESCE(json_extract(c.scene_json, '$.early_stop'), 0),
       (r.steps - COALESCE(json_extract(r.result_json, '$.timing.resumed_from_step'), 0)) * r.dt_s / r.t_end_s,
       (a.wall_s - COALESCE(r.phase_pile_s, 0)) * a.threads, a.threads
FROM attempts a JOIN cases c ON c.case_id = a.case_id JOIN results r ON r.case_id = a.case_id
WHERE a.status = 'ok' AND a.threads > 0 AND c.cost_particle_steps > 0 AND r.t_end_s > 0 AND r.dt_s > 0
"""


def from_result(path):
    with open(path) as f:
        r = json.load(f)
    n = r["bodies"]["N_t"] + r["bodies"]["N_p"]
    num, t = r["numerics"], r["timing"]
    planned = math.ceil(num["t_end_s"] / num["dt_s"])
    taken = num["steps"] - t.get("resumed_from_step", 0)
    core = (t["wall_s"] - t["phases_s"].get("pile", 0.0)) * t["threads"]
    return [n, n * planned, num["gravity_every"], int(bool(r["scene"].get("early_stop"))), taken / planned,
            core, t["threads"]]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--db", action="append", default=[], help="results database (repeatable)")
    ap.add_argument("--result", action="append", default=[], help="a solve's result.json (repeatable)")
    ap.add_argument("--label", action="append", default=[], help="source label per --db then --result")
    args = ap.parse_args()
    sources = args.db + args.result
    labels = args.label + sources[len(args.label):]
    out = csv.writer(sys.stdout, lineterminator="\n")
    out.writerow(["source", "particles", "particle_steps", "gravity_every", "early_stop", "steps_fraction",
                  "core_s", "threads"])
    for i, db in enumerate(args.db):
        con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
        for row in con.execute(SQL):
            out.writerow([labels[i]] + [f"{x:.6g}" if isinstance(x, float) else x for x in row])
    for j, path in enumerate(args.result):
        row = from_result(path)
        out.writerow([labels[len(args.db) + j]] + [f"{x:.6g}" if isinstance(x, float) else x for x in row])


if __name__ == "__main__":
    main()
