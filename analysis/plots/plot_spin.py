"""Q*_rot/Q*_norot against (omega/omega_crit)^2 for both estimators, with the fitted 1 - K x.
Usage: plot_spin.py DATA.csv OUT.png --K-vline K --K-law K"""
import argparse
import math

import plot_common as pc

ap = argparse.ArgumentParser()
ap.add_argument("csv")
ap.add_argument("png")
ap.add_argument("--K-vline", type=float, required=True)
ap.add_argument("--K-law", type=float, required=True)
args = ap.parse_args()

rows = pc.rows_read(args.csv)
fig, ax = pc.plt.subplots(figsize=(6, 4.5))
xmax = max([r["omega_ratio_sq"] for r in rows] + [0.1]) * 1.1
for est, colour, K, offset in (("vline", "C0", args.K_vline, -0.004), ("law", "C1", args.K_law, 0.004)):
    name = "line (study)" if est == "vline" else "universal law"
    for period, prow in pc.by_period(rows):
        for fitted in (1, 0):
            sel = [r for r in prow if r["in_K_fit"] == fitted]
            if not sel:
                continue
            ax.errorbar([r["omega_ratio_sq"] + offset for r in sel], [r[f"ratio_{est}"] for r in sel],
                        yerr=[0 if math.isnan(r[f"ratio_{est}_err"]) else r[f"ratio_{est}_err"] for r in sel],
                        fmt=pc.marker(period), color=colour, mfc=colour if fitted else "none",
                        label=f"{name}, {pc.period_label(period)}" + ("" if fitted else " (b=0, delta != 90)"))
    if not math.isnan(K):
        ax.plot([0, xmax], [1, 1 - K * xmax], "-", color=colour, label=f"{name}: 1 - {K:.4f} x")
ax.set_xlabel("(omega / omega_crit)^2 (dimensionless)")
ax.set_ylabel("Q*_rot / Q*_norot")
ax.legend(fontsize=7)
pc.save(fig, args.png)
