"""The chi^2 map over (alpha, A) with the free and the constrained minimum and the alpha >= alpha_geom bound.
Usage: plot_chi2.py DATA.csv OUT.png --alpha-geom X --free ALPHA A --constrained ALPHA A [--title T]"""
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
if not any(math.isnan(x) for x in args.free):
    ax.plot(*args.free, "r+", markersize=14, label=f"free ({args.free[0]:.3f}, {args.free[1]:.3f})")
if not any(math.isnan(x) for x in args.constrained):
    ax.plot(*args.constrained, "wx", markersize=10,
            label=f"constrained ({args.constrained[0]:.3f}, {args.constrained[1]:.3f})")
ax.set_xlabel("alpha: interacting projectile fraction")
ax.set_ylabel("A: interacting target fraction")
ax.set_title(args.title)
ax.legend(fontsize=8, loc="lower left")
pc.save(fig, args.png)
