"""The chi^2 map over (alpha, A) with the free and the constrained minimum and the alpha >= alpha_geom bound;
the minima's bootstrap 95% intervals as error bars and the valley chi^2 <= LEVEL (chi^2_min + 5.99 s^2) as a
contour.
Usage: plot_chi2.py DATA.csv OUT.png --alpha-geom X --free ALPHA A --constrained ALPHA A [--title T]
       [--free-ci ALO AHI ALO AHI] [--constrained-ci ALO AHI ALO AHI] [--level CHI2]"""
import argparse
import math

import numpy as np

import plot_common as pc

ap = argparse.ArgumentParser()
ap.add_argument("csv")
ap.add_argument("png")
ap.add_argument("--alpha-geom", type=float, required=True)
ap.add_argument("--free", type=float, nargs=2, required=True)
ap.add_argument("--constrained", type=float, nargs=2, required=True)
ap.add_argument("--title", default="")
ap.add_argument("--free-ci", type=float, nargs=4, default=[math.nan] * 4)
ap.add_argument("--constrained-ci", type=float, nargs=4, default=[math.nan] * 4)
ap.add_argument("--level", type=float, default=math.nan)
args = ap.parse_args()

rows = pc.rows_read(args.csv)
alphas = sorted({r["alpha"] for r in rows})
As = sorted({r["A"] for r in rows})
grid = np.full((len(As), len(alphas)), np.nan)
ia = {a: i for i, a in enumerate(alphas)}
iA = {a: i for i, a in enumerate(As)}
for r in rows:
    grid[iA[r["A"]], ia[r["alpha"]]] = r["chi2"]
fig, ax = pc.plt.subplots(figsize=(6, 5))
floor = max(np.nanmin(grid), 1e-300)
im = ax.pcolormesh(alphas, As, np.log10(np.maximum(grid, floor)), shading="nearest", cmap="viridis")
fig.colorbar(im, ax=ax, label="log10 chi^2")
ax.axvline(args.alpha_geom, color="w", linestyle="--", label=f"alpha_geom = {args.alpha_geom:.3f}")
if math.isfinite(args.level) and np.nanmin(grid) <= args.level <= np.nanmax(grid):
    ax.contour(alphas, As, grid, levels=[args.level], colors="orange", linewidths=1.2)
    ax.plot([], [], color="orange", label="valley: chi^2_min + 5.99 s^2")


def minimum_draw(best, ci, style, colour, name):
    if any(math.isnan(x) for x in best):
        return
    label = f"{name} ({best[0]:.3f}, {best[1]:.3f})"
    if not any(math.isnan(x) for x in ci):
        xerr = [[max(0.0, best[0] - ci[0])], [max(0.0, ci[1] - best[0])]]
        yerr = [[max(0.0, best[1] - ci[2])], [max(0.0, ci[3] - best[1])]]
        ax.errorbar([best[0]], [best[1]], xerr=xerr, yerr=yerr, fmt=style, color=colour, markersize=10,
                    capsize=3, label=label + " ± 95%")
    else:
        ax.plot(*best, style, color=colour, markersize=12, label=label)


minimum_draw(args.free, args.free_ci, "+", "r", "free")
minimum_draw(args.constrained, args.constrained_ci, "x", "w", "constrained")
ax.set_xlabel("alpha: interacting projectile fraction")
ax.set_ylabel("A: interacting target fraction")
ax.set_title(args.title)
ax.legend(fontsize=8, loc="lower left")
pc.save(fig, args.png)
