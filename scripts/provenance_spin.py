"""Usage: /usr/bin/python3 scripts/provenance_spin.py --db DB --campaign NAME [--where "scene_slip_reset_b = 0"]
                                                     [--spin 3] [--kind lon|lat]

Where the spin effect takes its mass from (docs/measurements.md section 7): for each impact speed, the fraction
of the target's mass from each longitude (or |latitude|) bin that ends in the largest remnant, without spin and
at P = --spin hours, paired pile by pile (the same replica is the same pile), and the spin's change relative to
no spin, (f_spin - f_still) / f_still, as the mean over pairs with its standard error. Longitude 0 faces the
incoming projectile and grows toward +y, the prograde side (method.md section 5): bins above 0 are prograde,
below 0 retrograde. The study's Fig. 3b (Ballouz et al. 2014, section 3.1): relative to no spin the retrograde
troughs at 30-60 deg keep ~20-50% more and the prograde ones ~35-85% less. --where adds an SQL condition on
the view campaign_results (docs/database.md), e.g. to pick one contact law of a campaign with several."""
import argparse
import math
import sqlite3
import sys
from collections import defaultdict


def fractions(con, campaign, where, kind):
    """{(v, P, replica): {bin: (lo, hi, f)}} for the campaign's done cases."""
    sql = (
        "SELECT r.scene_v_imp_mps, r.scene_P_spin_h, r.scene_replica, p.bin, p.lo_deg, p.hi_deg, p.mass_kg, "
        "p.mass_in_LR_kg FROM campaign_results r JOIN provenance p ON p.case_id = r.case_id "
        "WHERE r.campaign = ? AND p.kind = ?" + (f" AND ({where})" if where else "")
    )
    out = defaultdict(dict)
    for v, P, rep, b, lo, hi, m, m_lr in con.execute(sql, (campaign, kind)):
        out[(float(v), str(P), int(rep))][int(b)] = (lo, hi, m_lr / m if m > 0 else float("nan"))
    return out


def mean_se(xs):
    xs = [x for x in xs if math.isfinite(x)]
    if not xs:
        return float("nan"), float("nan"), 0
    m = sum(xs) / len(xs)
    if len(xs) < 2:
        return m, float("nan"), len(xs)
    var = sum((x - m) ** 2 for x in xs) / (len(xs) - 1)
    return m, math.sqrt(var / len(xs)), len(xs)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[1])
    ap.add_argument("--db", required=True)
    ap.add_argument("--campaign", required=True)
    ap.add_argument("--where", default="")
    ap.add_argument("--spin", type=float, default=3.0, help="spin period, hours")
    ap.add_argument("--kind", default="lon", choices=["lon", "lat"])
    args = ap.parse_args()
    con = sqlite3.connect(f"file:{args.db}?mode=ro", uri=True)
    f = fractions(con, args.campaign, args.where, args.kind)
    spin = f"{args.spin:g}" if args.spin != int(args.spin) else f"{args.spin:.1f}"
    speeds = sorted({v for v, _, _ in f})
    if not speeds:
        print(f"no done cases with provenance in campaign '{args.campaign}'", file=sys.stderr)
        return 1
    print(f"campaign {args.campaign}{' where ' + args.where if args.where else ''}: fraction of each {args.kind} "
          f"bin's mass in the largest remnant, no spin against P = {args.spin:g} h, paired by pile")
    for v in speeds:
        reps = sorted(r for vv, P, r in f if vv == v and P == "inf" and (v, spin, r) in f)
        if not reps:
            continue
        bins = sorted(f[(v, "inf", reps[0])])
        print(f"\nv_imp = {v:g} m/s, {len(reps)} pile pairs")
        print("| bin (deg) | f no spin | f spin | (f_spin - f_still) / f_still |")
        print("|---|---|---|---|")
        for b in bins:
            lo, hi, _ = f[(v, "inf", reps[0])][b]
            still = [f[(v, "inf", r)][b][2] for r in reps]
            spun = [f[(v, spin, r)][b][2] for r in reps]
            rel = [(s - t) / t if t > 0 else float("nan") for s, t in zip(spun, still)]
            ms, _, _ = mean_se(still)
            mp, _, _ = mean_se(spun)
            mr, se, n = mean_se(rel)
            print(f"| {lo:+.0f} .. {hi:+.0f} | {ms:.3f} | {mp:.3f} | {mr:+.2f} +- {se:.2f} (n {n}) |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
