#!/usr/bin/python3
"""How much of a run's gravity far-flung debris costs: an estimate from a finished run's snapshots.

For each snapshot, counts the particles that have escaped for good by a conservative test (farther than
R x R_t from the system's centre of mass, receding from it, and unbound from the whole system's mass taken
as a point at its centre), and the direct-sum gravity cost of the rest relative to all N (N_active^2 / N^2).
This is the gain that retiring such particles from gravity and the contact search would bring (issue 9's
"far-flung debris pays nothing"); the solver does not retire them yet.

Usage: benchmarks/debris_escape_estimate.py RUN_DIR [--radii 3 5 10]
(RUN_DIR holds snapshots.h5 and result.json from `rubble solve`; Debian's python3-h5py and python3-numpy.)
"""
import argparse
import json
import pathlib

import h5py
import numpy as np

G = 6.674e-11  # m^3 kg^-1 s^-2, as in the solver


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir", type=pathlib.Path)
    ap.add_argument("--radii", type=float, nargs="+", default=[3.0, 5.0, 10.0],
                    help="distances from the centre of mass, in target radii")
    args = ap.parse_args()
    result = json.loads((args.run_dir / "result.json").read_text())
    r_t = float(result["scene"]["R_t_m"])  # result.json always records it
    with h5py.File(args.run_dir / "snapshots.h5", "r") as f:
        m = f["mass"][:]
        total = m.sum()
        n = m.size
        names = sorted(k for k in f if k.startswith("snapshot_"))
        print(f"{args.run_dir}: N = {n}, R_t = {r_t:g} m, {len(names)} snapshots")
        print("snapshot  t_s        " + "  ".join(f"escaped@{r:g}Rt (cost)" for r in args.radii))
        gain = {r: [] for r in args.radii}
        for name in names:
            g = f[name]
            x, v = g["position"][:], g["velocity"][:]
            xc = (m[:, None] * x).sum(0) / total
            vc = (m[:, None] * v).sum(0) / total
            d, u = x - xc, v - vc
            r = np.linalg.norm(d, axis=1)
            unbound = 0.5 * (u * u).sum(1) > G * total / np.maximum(r, 1e-30)
            receding = (d * u).sum(1) > 0.0
            cells = []
            for radius in args.radii:
                k = int(((r > radius * r_t) & unbound & receding).sum())
                cost = ((n - k) / n) ** 2
                gain[radius].append(cost)
                cells.append(f"{k:5d} ({cost:4.2f})        ")
            print(f"{name[-6:]}    {g.attrs.get('time_s', float('nan')):9.1f}  " + "  ".join(cells))
    for radius in args.radii:
        print(f"mean direct-gravity cost over the snapshots, retiring beyond {radius:g} R_t: "
              f"{np.mean(gain[radius]):.2f} of today's")


if __name__ == "__main__":
    main()
