"""Recipe 2 of the oblique analysis: each oblique group's own Q*_RD over the head-on one of the same spin,
both estimators, with the bootstrap 95% intervals, and the geometric-mean law ratio with its interval.
Usage: plot_oblique_qstar.py DATA.csv OUT.png --mean RATIO LO HI [--title T]"""
import argparse
import math

import plot_common as pc

ap = argparse.ArgumentParser()
ap.add_argument("csv")
ap.add_argument("png")
ap.add_argument("--mean", type=float, nargs=3, default=[math.nan] * 3)
ap.add_argument("--title", default="")
args = ap.parse_args()


def err(rows, est):
    lo, hi = [], []
    for r in rows:
        v, a, b = r[f"ratio_{est}"], r[f"ratio_{est}_lo"], r[f"ratio_{est}_hi"]
        ok = not any(math.isnan(x) for x in (v, a, b))
        lo.append(max(0.0, v - a) if ok else 0.0)
        hi.append(max(0.0, b - v) if ok else 0.0)
    return [lo, hi]


rows = pc.rows_read(args.csv)
fig, ax = pc.plt.subplots(figsize=(6, 4.5))
for est, colour, offset in (("vline", "C0", -0.02), ("law", "C1", 0.02)):
    name = "line (study)" if est == "vline" else "universal law"
    for period, prow in pc.by_period(rows):
        ax.errorbar([r["b"] + offset for r in prow], [r[f"ratio_{est}"] for r in prow], yerr=err(prow, est),
                    fmt=pc.marker(period), color=colour, capsize=3,
                    label=f"{name}, {pc.period_label(period)}")
mean, lo, hi = args.mean
if not math.isnan(mean):
    ax.axhline(mean, color="C1", linestyle="--", linewidth=1, label=f"law, geometric mean {mean:.3f}")
    if not (math.isnan(lo) or math.isnan(hi)):
        ax.axhspan(lo, hi, color="C1", alpha=0.15, label=f"95% [{lo:.3f}, {hi:.3f}]")
ax.axhline(1.0, color="k", linewidth=0.8)
ax.set_xlim(-1, 1)
ax.set_xlabel("impact parameter b")
ax.set_ylabel("Q*_RD (oblique group) / Q*_RD (head-on, same spin)")
ax.set_title(args.title, fontsize=9)
ax.legend(fontsize=7)
pc.save(fig, args.png)
