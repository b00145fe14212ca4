"""Usage: /usr/bin/python3 scripts/escape_origin.py --db DB --campaign NAME [--where SQL] [--spin 3]
                                                    [--after 0.1 0.25 0.5 1]
       /usr/bin/python3 scripts/escape_origin.py --case DIR [DIR ...] [--after ...]   (one line per case)

Where the mass that escapes comes from and when its fate is set (docs/measurements.md section 7g), from each
case's snapshot series (snapshots.h5) and final state (final.h5, whose in_LR marks the largest remnant). For
every done case of the campaign (narrowed by --where, an SQL condition on the view campaign_results):
- t_c, the first contact: the first frame where a target and a projectile particle touch (centres closer than
  1.01 times the sum of their radii, the outcome's clump rule; so t_c is known to one frame interval);
- unbound(dt): the mass fraction of the whole system with positive energy in the system's centre-of-mass
  frame, 0.5 v^2 + phi > 0 with phi summed over every other particle (point masses), at the frame nearest
  t_c + dt t_dyn, for each dt of --after; against escaped = 1 - M_LR/M_tot at the end: unbound(dt) ~ escaped
  means the fate is set ballistically at launch, escaped > unbound means bound material fails to gather;
- returned(dt) and lost_bound(dt): mass fractions unbound at dt that end in the LR, and bound at dt that do not;
- by depth: the fraction of each shell's target mass (initial r / R_t in [0, 0.5, 0.75, 0.9, 1.0+]) in the LR;
- L_esc: the z angular momentum (about the system's centre of mass) that the escaping target material carried
  at t = 0, over the target's whole initial z angular momentum (spinning cases only; the spin axis is z).
Printed per (v_imp, spin) as means over the replicas, then the spin's effect (no spin minus P = --spin) paired
by replica (the same pile), mean +- standard error."""
import argparse
import math
import os
import sqlite3
import sys
from collections import defaultdict

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import rubble  # noqa: E402

G = 6.67430e-11
SHELLS = [0.0, 0.5, 0.75, 0.9, 10.0]


def cases(db, campaign, where):
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    sql = ("SELECT case_id, scene_v_imp_mps, scene_P_spin_h, scene_replica FROM campaign_results WHERE campaign = ?"
           + (f" AND ({where})" if where else ""))
    root = os.path.splitext(os.path.abspath(db))[0] + ".cases"
    return [(os.path.join(root, cid), float(v), float(P) if P not in (None, "inf") else math.inf, int(rep))
            for cid, v, P, rep in con.execute(sql, (campaign,))]


def specific_energy(pos, vel, mass):
    """0.5 v^2 + phi per particle (J/kg), phi from every other particle as a point mass."""
    d = np.linalg.norm(pos[:, None, :] - pos[None, :, :], axis=2)
    np.fill_diagonal(d, np.inf)
    phi = -G * (mass[None, :] / d).sum(axis=1)
    return 0.5 * (vel ** 2).sum(axis=1) + phi


def contact_frame(snaps, radius, body):
    t, p = body == 0, body == 1
    for k in range(len(snaps)):
        x = snaps[k]["position"]
        d = np.linalg.norm(x[t][:, None, :] - x[p][None, :, :], axis=2)
        if (d < 1.01 * (radius[t][:, None] + radius[p][None, :])).any():
            return k
    return None


def analyse(case_dir, after):
    res = rubble.load_result(case_dir)
    snaps = rubble.load_snapshots(case_dir)
    mass, body, radius = snaps.mass, snaps.body, res["particles"]["radius"]
    in_lr = res["particles"]["in_LR"].astype(bool)
    if not np.array_equal(res["particles"]["origin"], snaps.origin):
        raise SystemExit(f"{case_dir}: final.h5 and snapshots.h5 order the particles differently")
    t_dyn = res["bodies"]["t_dyn_s"]
    first = snaps[0]
    M = mass.sum()
    com_x = (mass[:, None] * first["position"]).sum(0) / M
    com_v = (mass[:, None] * first["velocity"]).sum(0) / M
    k_c = contact_frame(snaps, radius, body)
    out = {"escaped": 1.0 - res["outcome"]["M_LR_over_M_tot"]}
    if k_c is None:
        return out
    t_c = snaps.times_s[k_c]
    for dt in after:
        k = int(np.argmin([abs(t - (t_c + dt * t_dyn)) for t in snaps.times_s]))
        f = snaps[k]
        e = specific_energy(f["position"], f["velocity"] - com_v, mass)
        unbound = e > 0
        out[f"unbound_{dt:g}"] = mass[unbound].sum() / M
        out[f"returned_{dt:g}"] = mass[unbound & in_lr].sum() / M
        out[f"lost_bound_{dt:g}"] = mass[~unbound & ~in_lr].sum() / M
    tgt = body == 0
    xt = first["position"][tgt]
    mt = mass[tgt]
    ct = (mt[:, None] * xt).sum(0) / mt.sum()
    r = np.linalg.norm(xt - ct, axis=1) / res["bodies"]["R_t_m"]
    for lo, hi in zip(SHELLS[:-1], SHELLS[1:]):
        s = (r >= lo) & (r < hi)
        out[f"shell_{lo:g}"] = mt[s & in_lr[tgt]].sum() / mt[s].sum() if s.any() else float("nan")
    xr = first["position"][tgt] - com_x
    vr = first["velocity"][tgt] - com_v
    lz = mt * (xr[:, 0] * vr[:, 1] - xr[:, 1] * vr[:, 0])
    # the target's own rotation: its particles' z angular momentum about its own centre, in its own frame
    vt = (mt[:, None] * first["velocity"][tgt]).sum(0) / mt.sum()
    xs, vs = xt - ct, first["velocity"][tgt] - vt
    lz_spin = mt * (xs[:, 0] * vs[:, 1] - xs[:, 1] * vs[:, 0])
    if abs(lz_spin.sum()) > 0 and res["scene"].get("P_spin_h") not in (None, "inf"):
        out["L_esc"] = lz_spin[~in_lr[tgt]].sum() / lz_spin.sum()
    return out


def mean_se(xs):
    xs = [x for x in xs if x is not None and math.isfinite(x)]
    if not xs:
        return float("nan"), float("nan")
    m = sum(xs) / len(xs)
    se = math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1) / len(xs)) if len(xs) > 1 else float("nan")
    return m, se


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[1])
    ap.add_argument("--db")
    ap.add_argument("--campaign")
    ap.add_argument("--case", nargs="+", help="case folders instead of a campaign")
    ap.add_argument("--where", default="")
    ap.add_argument("--spin", type=float, default=3.0)
    ap.add_argument("--after", type=float, nargs="+", default=[0.1, 0.25, 0.5, 1.0],
                    help="times after the first contact, in t_dyn")
    args = ap.parse_args()
    if args.case:
        for d in args.case:
            vals = analyse(d, args.after)
            print(d + ": " + ", ".join(f"{k} {vals[k]:.4f}" for k in sorted(vals)))
        return 0
    if not (args.db and args.campaign):
        ap.error("give --db and --campaign, or --case")
    found = cases(args.db, args.campaign, args.where)
    if not found:
        print(f"no done cases in campaign '{args.campaign}'" + (f" where {args.where}" if args.where else ""),
              file=sys.stderr)
        return 1
    table = defaultdict(dict)  # (v, P) -> replica -> values
    for d, v, P, rep in found:
        if os.path.exists(os.path.join(d, "snapshots.h5")):
            table[(v, P)][rep] = analyse(d, args.after)
    keys = sorted({k for per in table.values() for vals in per.values() for k in vals})
    print(f"campaign {args.campaign}{' where ' + args.where if args.where else ''}: mass fractions of the "
          f"system (shells: of the target shell's mass; L_esc: of the target's spin angular momentum)")
    for (v, P), per in sorted(table.items()):
        cells = ", ".join(f"{k} {mean_se([x.get(k) for x in per.values()])[0]:.3f}" for k in keys)
        print(f"v={v:g} P={'inf' if math.isinf(P) else f'{P:g}'} ({len(per)} runs): {cells}")
    print(f"the spin's effect, no spin minus P = {args.spin:g} h, paired by replica (mean +- se):")
    for v in sorted({v for v, _ in table}):
        still, spun = table.get((v, math.inf), {}), table.get((v, args.spin), {})
        reps = sorted(set(still) & set(spun))
        if not reps:
            continue
        cells = []
        for k in keys:
            if k == "L_esc":
                continue
            m, se = mean_se([still[r].get(k, float("nan")) - spun[r].get(k, float("nan")) for r in reps])
            cells.append(f"{k} {m:+.3f}+-{se:.3f}")
        print(f"v={v:g} ({len(reps)} pairs): " + ", ".join(cells))
    return 0


if __name__ == "__main__":
    sys.exit(main())
