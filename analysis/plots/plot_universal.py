"""Every group on the universal law M_LR/M_tot = 1 - 0.5 Q_R/Q*_RD: colour per geometry, marker per spin period.
Usage: plot_universal.py DATA.csv OUT.png [--xlabel L] [--ylabel L]"""
import argparse

import plot_common as pc

ap = argparse.ArgumentParser()
ap.add_argument("csv")
ap.add_argument("png")
ap.add_argument("--xlabel", default="Q_R / Q*_RD")
ap.add_argument("--ylabel", default="M_LR / M_tot")
args = ap.parse_args()

rows = pc.rows_read(args.csv)
geoms = sorted({(r["b"], r["delta_deg"]) for r in rows})
fig, ax = pc.plt.subplots(figsize=(6.5, 5))
for gi, (b, delta) in enumerate(geoms):
    for period, prow in pc.by_period([r for r in rows if (r["b"], r["delta_deg"]) == (b, delta)]):
        ax.plot([r["x"] for r in prow], [r["y"] for r in prow], pc.marker(period), color=f"C{gi % 10}",
                linestyle="none", label=f"b = {b:g}, delta = {delta:g}, {pc.period_label(period)}")
xmax = max([r["x"] for r in rows] + [2.0])
ax.plot([0, xmax], [1, 1 - 0.5 * xmax], "k-", linewidth=1, label="1 - 0.5 x")
ax.set_xlabel(args.xlabel + " (dimensionless)")
ax.set_ylabel(args.ylabel)
ax.legend(fontsize=6, ncol=2)
pc.save(fig, args.png)
