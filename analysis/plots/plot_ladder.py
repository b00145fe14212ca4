"""Resolution ladder: Q*_RD per head-on equatorial group and K against N_t, from one `rubble analyze`
summary.json per rung, with their bootstrap 95% intervals and a weighted fit in particle size,
Q*(N) = Q*_inf + a N^(-1/3) (r ~ N^(-1/3) at fixed R_t). Writes OUT.png, OUT.csv and OUT.md.
Usage: plot_ladder.py OUT_STEM N1:SUMMARY1.json N2:SUMMARY2.json ... [--estimator law|vline]"""
import argparse
import json
import math

import plot_common as pc

ap = argparse.ArgumentParser()
ap.add_argument("out")
ap.add_argument("rungs", nargs="+")
ap.add_argument("--estimator", default="law", choices=["law", "vline"])
args = ap.parse_args()
est = args.estimator


def half(ci):
    return None if ci is None else 0.5 * (ci[1] - ci[0])


rows = []  # (what, N, value, lo, hi)
for rung in args.rungs:
    n, path = rung.split(":", 1)
    n = int(n)
    s = json.load(open(path))
    for g in s["groups"]:
        if abs(g["b"]) > 1e-6 or abs(g["delta_deg"] - 90) > 1e-6:
            continue
        q = g[f"qstar_{est}"]
        P = "inf" if g["P_spin_h"] is None else f"{g['P_spin_h']:g}"
        ci = q.get("ci95") or [math.nan, math.nan]
        rows.append((f"Q*_RD P={P} (J/kg)", n, q["value"], ci[0], ci[1]))
    K = s["spin"][f"K_{est}"]
    if K["value"] is not None:
        ci = K.get("ci95") or [math.nan, math.nan]
        rows.append(("K", n, K["value"], ci[0], ci[1]))


def fit(points):
    """Weighted least squares y = c + a x, x = N^(-1/3), weights 1/halfwidth^2; c and its stderr."""
    pts = [(n ** (-1 / 3), v, 0.5 * (hi - lo)) for n, v, lo, hi in points
           if v is not None and not math.isnan(lo) and hi > lo]
    if len(pts) < 2:
        return None
    w = [1 / (h / 1.96) ** 2 for _, _, h in pts]
    W = sum(w)
    xb = sum(wi * x for wi, (x, _, _) in zip(w, pts)) / W
    yb = sum(wi * y for wi, (_, y, _) in zip(w, pts)) / W
    sxx = sum(wi * (x - xb) ** 2 for wi, (x, _, _) in zip(w, pts))
    a = sum(wi * (x - xb) * (y - yb) for wi, (x, y, _) in zip(w, pts)) / sxx
    c = yb - a * xb
    var_c = 1 / W + xb ** 2 / sxx
    chi2 = sum(wi * (y - c - a * x) ** 2 for wi, (x, y, _) in zip(w, pts))
    return c, math.sqrt(var_c), a, chi2, len(pts)


whats = sorted({r[0] for r in rows})
fig, axes = pc.plt.subplots(1, len(whats), figsize=(4.2 * len(whats), 4))
if len(whats) == 1:
    axes = [axes]
md = [f"| quantity ({est}) | N_t | value | 95% interval |", "|---|---|---|---|"]
csv = ["quantity,N_t,value,ci_lo,ci_hi"]
for ax, what in zip(axes, whats):
    pts = sorted((r[1], r[2], r[3], r[4]) for r in rows if r[0] == what)
    for n, v, lo, hi in pts:
        md.append(f"| {what} | {n} | {v:.4g} | [{lo:.4g}, {hi:.4g}] |")
        csv.append(f"{what},{n},{v},{lo},{hi}")
    xs = [n ** (-1 / 3) for n, _, _, _ in pts]
    ax.errorbar(xs, [v for _, v, _, _ in pts],
                yerr=[[v - lo for _, v, lo, _ in pts], [hi - v for _, v, _, hi in pts]], fmt="o", capsize=3)
    f = fit(pts)
    if f:
        c, sc, a, chi2, m = f
        ax.plot([0] + xs, [c] + [c + a * x for x in xs], "--", color="grey",
                label=f"fit: {c:.3g} +- {sc:.2g} at N = inf")
        md.append(f"| {what} | inf (extrapolated, {m} rungs, chi2 {chi2:.2f}) | {c:.4g} | +- {1.96 * sc:.2g} |")
        csv.append(f"{what},inf,{c},{c - 1.96 * sc},{c + 1.96 * sc}")
        ax.legend(fontsize=8)
    ax.set_xlabel("N_t^(-1/3) (particle radius / R_t, up to a constant)")
    ax.set_title(what, fontsize=10)
    ax.set_xlim(left=0)
pc.save(fig, args.out + ".png")
open(args.out + ".md", "w").write("\n".join(md) + "\n")
open(args.out + ".csv", "w").write("\n".join(csv) + "\n")
print("\n".join(md))
