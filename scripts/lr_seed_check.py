"""Usage: python3 scripts/lr_seed_check.py DB_STEM.cases   (run folders of a campaign, each with result.json
and final.h5). docs/measurements.md, sections 3a and 4b: the solver's largest remnant (docs/outcome.md; physics
version 1: seed = heaviest touching clump, ties by lowest index) against the LR grown by the same bound test
from the densest particle and its 10 nearest neighbours; lists the runs where they differ by more than 0.05 in
M_LR/M_tot. The check keeps all 11 seed grains by force, so in a nearly dispersed end state its answer can be
its own seed (e.g. 11 of 137 grains = 0.080) where the solver's core seed lets 10 of them leave."""
import glob, json, os, sys

import h5py
import numpy as np

G = 6.674e-11
rows = []
os.chdir(sys.argv[1])
for case in sorted(glob.glob("*/")):
    case = case.rstrip("/")
    try:
        res = json.load(open(case + "/result.json"))
        f = h5py.File(case + "/final.h5", "r")
    except Exception:
        continue
    x = f["position"][:]; v = f["velocity"][:]; m = f["mass"][:]; r = f["radius"][:]; inLR = f["in_LR"][:].astype(bool)
    d = np.linalg.norm(x[:, None, :] - x[None, :, :], axis=2)
    c = np.argmin(np.sort(d, axis=1)[:, 10])
    seed = np.zeros(len(m), bool); seed[np.argsort(d[c])[:11]] = True
    mem = seed.copy()
    for _ in range(100):
        M = m[mem].sum(); P = (m[mem, None] * x[mem]).sum(0); Q = (m[mem, None] * v[mem]).sum(0)
        # each particle against the others of the remnant
        Mo = M - m * mem; X = (P - (m * mem)[:, None] * x) / Mo[:, None]; V = (Q - (m * mem)[:, None] * v) / Mo[:, None]
        dist = np.linalg.norm(x - X, axis=1); vv = np.sum((v - V) ** 2, axis=1)
        new = (0.5 * vv * dist <= G * (m + Mo)) | seed
        if (new == mem).all(): break
        mem = new
    sc = res["scene"]
    rows.append((sc.get("N_t"), sc.get("v_imp_mps"), sc.get("P_spin_h"), sc.get("replica", 0), sc.get("t_end_tdyn"),
                 res["outcome"]["M_LR_over_M_tot"], m[mem].sum() / m.sum(), int(inLR.sum()), int(mem.sum()), case))
big = [r for r in rows if abs(r[6] - r[5]) > 0.05]
print(f"{len(rows)} runs; {len(big)} where the densest-seed LR differs from the solver's by > 0.05 in M_LR/M_tot:")
for r in sorted(big, key=lambda r: (r[0], r[1])):
    print("N_t %s v %s P %s rep %s t_end %s: solver %.3f, densest seed %.3f (%d vs %d particles) %s" % r)
