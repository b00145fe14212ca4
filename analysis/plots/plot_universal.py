"""Every group on the universal law M_LR/M_tot = 1 - 0.5 Q_R/Q*_RD. Colour family per geometry (b, delta), shade
and marker per spin period, so each of the study's 23 groups has its own look; the legend sits outside the axes.
Usage: plot_universal.py DATA.csv OUT.png [--xlabel L] [--ylabel L]"""
import argparse

import numpy as np

import plot_common as pc

ap = argparse.ArgumentParser()
ap.add_argument("csv")
ap.add_argument("png")
ap.add_argument("--xlabel", default="Q_R / Q*_RD")
ap.add_argument("--ylabel", default="M_LR / M_tot")
args = ap.parse_args()

FAMILIES = ["Blues", "Oranges", "Greens", "Reds", "Purples", "Greys", "PuRd", "YlOrBr", "BuGn"]
rows = pc.rows_read(args.csv)
geoms = sorted({(r["b"], r["delta_deg"]) for r in rows}, key=lambda g: (abs(g[0]), g[0], -g[1]))
n_groups = len({(r["b"], r["delta_deg"], r["P_spin_h"]) for r in rows})
fig, ax = pc.plt.subplots(figsize=(9.5 if n_groups > 8 else 8, 5.2))
for gi, (b, delta) in enumerate(geoms):
    cmap = pc.plt.get_cmap(FAMILIES[gi % len(FAMILIES)])
    periods = pc.by_period([r for r in rows if (r["b"], r["delta_deg"]) == (b, delta)])
    shades = np.linspace(0.9, 0.45, max(len(periods), 1))  # no spin darkest, fastest spin lightest
    for (period, prow), shade in zip(periods, shades):
        ax.plot([r["x"] for r in prow], [r["y"] for r in prow], pc.marker(period), color=cmap(shade),
                markeredgecolor="k", markeredgewidth=0.3, linestyle="none", markersize=5,
                label=f"b = {b:g}, delta = {delta:g}, {pc.period_label(period)}")
xmax = max([r["x"] for r in rows] + [2.0])
ax.plot([0, xmax], [1, 1 - 0.5 * xmax], "k-", linewidth=1, label="1 - 0.5 x")
ax.axhline(0.5, color="grey", linewidth=0.5)
ax.set_xlabel(args.xlabel + " (dimensionless)")
ax.set_ylabel(args.ylabel)
ax.set_xlim(0, xmax * 1.02)
ax.legend(fontsize=6 if n_groups > 12 else 7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False,
          ncol=2 if n_groups > 16 else 1)
pc.save(fig, args.png)
