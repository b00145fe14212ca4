"""The paired comparison (`rubble compare`): top, M_LR/M_tot against v_imp for both sides (A filled and solid,
B open and dashed; one colour per spin period, the same as every other figure), each point the mean of its
paired runs with the replicas' sd; bottom, the paired difference B - A with its 95% band (1.96 standard
errors of the paired mean). Usage: plot_compare.py DATA.csv OUT.png [--title T]"""
import argparse
import math

import plot_common as pc

ap = argparse.ArgumentParser()
ap.add_argument("csv")
ap.add_argument("png")
ap.add_argument("--title", default="")
args = ap.parse_args()

rows = pc.rows_read(args.csv)
geometries = sorted({(r["b"], r["delta_deg"]) for r in rows})
fig, (top, bottom) = pc.plt.subplots(2, 1, figsize=(6.5, 7), sharex=True, gridspec_kw={"height_ratios": [3, 2]})


def zero_if_nan(x):
    return 0 if math.isnan(x) else x


for (b, delta) in geometries:
    in_geometry = [r for r in rows if (r["b"], r["delta_deg"]) == (b, delta)]
    geometry = "" if len(geometries) == 1 else f" b={b:g} delta={delta:g}"
    for period, points in pc.by_period(in_geometry):
        points.sort(key=lambda r: r["v_imp_mps"])
        colour = pc.period_colour(period)
        v = [p["v_imp_mps"] for p in points]
        label = pc.period_label(period) + geometry
        top.errorbar(v, [p["mean_a"] for p in points], yerr=[zero_if_nan(p["sd_a"]) for p in points],
                     fmt=pc.marker(period) + "-", color=colour, capsize=3, label=label + " A")
        top.errorbar(v, [p["mean_b"] for p in points], yerr=[zero_if_nan(p["sd_b"]) for p in points],
                     fmt=pc.marker(period) + "--", color=colour, capsize=3, markerfacecolor="none",
                     label=label + " B")
        bottom.errorbar(v, [p["d_mean"] for p in points], yerr=[1.96 * zero_if_nan(p["d_se"]) for p in points],
                        fmt=pc.marker(period) + "-", color=colour, capsize=3, label=label)
top.axhline(0.5, color="grey", linewidth=0.5)
top.set_ylabel("M_LR / M_tot (mean of pairs +- sd)")
top.legend(fontsize=8)
top.set_title(args.title, fontsize=9)
bottom.axhline(0.0, color="grey", linewidth=0.5)
bottom.set_xlabel("impact speed v_imp (m/s)")
bottom.set_ylabel("B - A (paired mean, 95%)")
pc.save(fig, args.png)
