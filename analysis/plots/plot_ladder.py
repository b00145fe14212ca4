"""Resolution ladder: Q*_RD of each head-on equatorial spin and K against N_t^(-1/3) (particle radius over
R_t, up to a constant), each rung with its bootstrap 95% interval, and the weighted fit
value = limit + slope N_t^(-1/3) extrapolated to N_t = inf (x = 0) with its interval. Drawn by
`rubble analyze` from ladder.csv (analysis/ladder.cpp, ladder_to_csv).
Usage: plot_ladder.py DATA.csv OUT.png [--title TITLE]"""
import argparse
import math

import plot_common as pc

ap = argparse.ArgumentParser()
ap.add_argument("csv")
ap.add_argument("png")
ap.add_argument("--title", default="")
args = ap.parse_args()

rows = pc.rows_read(args.csv)
panels = [("qstar_law", "Q*_RD (J/kg), universal law"), ("qstar_vline", "Q*_RD (J/kg), line (study)"),
          ("K", "K (spin coefficient)")]
panels = [(q, t) for q, t in panels if any(r["quantity"].startswith(q) for r in rows)]
fig, axes = pc.plt.subplots(1, len(panels), figsize=(4.6 * len(panels), 4.2), squeeze=False)


def finite(x):
    return isinstance(x, float) and math.isfinite(x)


for ax, (prefix, title) in zip(axes[0], panels):
    sel = [r for r in rows if r["quantity"].startswith(prefix)]
    series = {}
    for r in sel:
        # P_spin_h is NaN for K (NaN != NaN: key on its text).
        series.setdefault((r["quantity"], str(r["P_spin_h"])), []).append(r)
    xmax = 0.0
    span = []  # the rungs' intervals and the limits: the y range (a limit's interval may run far off it)
    for i, ((quantity, _), srows) in enumerate(sorted(series.items(), key=lambda kv: str(kv[0]))):
        period = srows[0]["P_spin_h"]
        # Q* series: the spin's colour (as in every figure); K's two estimators: C0 and C1.
        colour = f"C{i}" if prefix == "K" else pc.period_colour(period)
        if prefix == "K":
            label, mk = ("universal law" if quantity.endswith("law") else "line (study)"), "o"
        else:
            label, mk = pc.period_label(period), pc.marker(period)
        offset = 0.002 * (i - 0.5)  # keep overlapping error bars apart
        rungs = [r for r in srows if r["kind"] == "rung" and finite(r["value"])]
        xs = [r["x"] + offset for r in rungs]
        xmax = max([xmax] + xs)
        lo = [r["value"] - r["ci_lo"] if finite(r["ci_lo"]) else 0 for r in rungs]
        hi = [r["ci_hi"] - r["value"] if finite(r["ci_hi"]) else 0 for r in rungs]
        ax.errorbar(xs, [r["value"] for r in rungs], yerr=[lo, hi], fmt=mk, color=colour, capsize=3,
                    label=label)
        span += [r["value"] - d for r, d in zip(rungs, lo)] + [r["value"] + d for r, d in zip(rungs, hi)]
        for r in rungs:
            ax.annotate(f"{r['N_t']:g}", (r["x"] + offset, r["value"]), textcoords="offset points",
                        xytext=(4, 4), fontsize=7, color=colour)
        lim = [r for r in srows if r["kind"] == "limit"]
        if lim and finite(lim[0]["limit"]) and finite(lim[0]["slope"]):
            c, a = lim[0]["limit"], lim[0]["slope"]
            x_end = max(r["x"] for r in rungs) if rungs else 0.1
            ax.plot([0, x_end], [c, c + a * x_end], "--", color=colour, lw=1)
            span.append(c)
            if finite(lim[0]["limit_lo"]):
                lo_c, hi_c = lim[0]["limit_lo"], lim[0]["limit_hi"]
                ax.errorbar([offset], [c], yerr=[[c - lo_c], [hi_c - c]], fmt="*", color=colour, ms=10, capsize=4,
                            label=f"{label}: N_t = inf, {c:.3g} [{lo_c:.3g}, {hi_c:.3g}]")
    ax.set_xlim(-0.01, xmax * 1.15 + 0.01)
    if span:
        lo_y, hi_y = min(span), max(span)
        pad = 0.35 * (hi_y - lo_y) + 1e-9
        ax.set_ylim(lo_y - pad, hi_y + pad)  # a wider limit interval runs off the axes (its numbers: legend)
    ax.set_xlabel("N_t^(-1/3) (particle radius / R_t, up to a constant)")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7)
if args.title:
    fig.suptitle(args.title, fontsize=10)
pc.save(fig, args.png)
