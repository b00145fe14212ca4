"""Fraction of each original target bin held by the largest remnant, by longitude and by |latitude|, one marker
per spin period. Usage: plot_provenance.py DATA.csv OUT.png [--title T]"""
import argparse

import plot_common as pc

ap = argparse.ArgumentParser()
ap.add_argument("csv")
ap.add_argument("png")
ap.add_argument("--title", default="")
args = ap.parse_args()

rows = pc.rows_read(args.csv)
fig, axes = pc.plt.subplots(1, 2, figsize=(10, 4.2))
for ax, kind, xlabel in ((axes[0], "lon", "original longitude (deg)"), (axes[1], "lat", "original |latitude| (deg)")):
    for period, prow in pc.by_period([r for r in rows if r["kind"] == kind]):
        centres = [0.5 * (r["bin_lo_deg"] + r["bin_hi_deg"]) for r in prow]
        ax.plot(centres, [r["fraction_held"] for r in prow], pc.marker(period) + "-", color=pc.period_colour(period),
                label=f"{pc.period_label(period)}, v = {prow[0]['v_imp_mps']:g} m/s")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("mass fraction of the bin in the LR")
    ax.set_ylim(-0.02, 1.02)
    ax.legend(fontsize=8)
fig.suptitle(args.title, fontsize=10)
pc.save(fig, args.png)
