"""M_LR/M_tot against v_imp, one marker per spin period, with each group's regression line (the study's
estimator) and universal-law fit; with replicas, each grid point's mean with error bars (sample standard
deviation of its replicas) over the faint single runs. Usage: plot_outcomes.py DATA.csv OUT.png [--title T]"""
import argparse
import math

import plot_common as pc

ap = argparse.ArgumentParser()
ap.add_argument("csv")
ap.add_argument("png")
ap.add_argument("--title", default="")
args = ap.parse_args()

fig, ax = pc.plt.subplots(figsize=(6, 4.5))
for period, rows in pc.by_period(pc.rows_read(args.csv)):
    colour = pc.period_colour(period)
    v = [r["v_imp_mps"] for r in rows]
    replicas = any(r.get("point_n", 1) >= 2 for r in rows)
    ax.plot(v, [r["M_LR_over_M_tot"] for r in rows], pc.marker(period), color=colour, linestyle="none",
            alpha=0.3 if replicas else 1.0, label=None if replicas else pc.period_label(period))
    if replicas:
        points = sorted({(r["v_imp_mps"], r["point_mean"], r["point_sd"], r["point_n"]) for r in rows})
        ax.errorbar([p[0] for p in points], [p[1] for p in points],
                    yerr=[0 if math.isnan(p[2]) else p[2] for p in points], fmt=pc.marker(period),
                    color=colour, capsize=3, label=pc.period_label(period) + " (replica mean +- sd)")
    ax.plot(v, [r["line_fit"] for r in rows], "-", color=colour, linewidth=1)
    ax.plot(v, [r["law_fit"] for r in rows], ":", color=colour, linewidth=1)
ax.axhline(0.5, color="grey", linewidth=0.5)
ax.set_xlabel("impact speed v_imp (m/s)")
ax.set_ylabel("M_LR / M_tot")
ax.set_title(args.title + "\n(solid: linear regression, dotted: universal-law fit)", fontsize=10)
ax.legend()
pc.save(fig, args.png)
