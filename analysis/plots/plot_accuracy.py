"""Error against cost of the accuracy study, one panel per reference scene, log axes, Pareto front marked.
Usage: plot_accuracy.py accuracy.csv OUT.png
Error |Delta M_LR/M_tot| against CPU seconds; the reference (error 0) is drawn on the lower edge, the noise
floor (seed scatter) as a dashed line, the 0.02 goal of the fast preset as a dotted one."""
import argparse
import math

import plot_common as pc

ap = argparse.ArgumentParser()
ap.add_argument("csv")
ap.add_argument("png")
args = ap.parse_args()

rows = pc.rows_read(args.csv)
if not rows:
    raise SystemExit("plot_accuracy.py: no rows in " + args.csv)
scenes = []
for r in rows:
    if r["scene"] not in scenes:
        scenes.append(r["scene"])

MARKERS = {"reference": "*", "seed": "o", "N_t": "s", "steps_per_contact": "^", "x_max_frac": "v",
           "theta": "D", "gravity_every": "P", "early_stop": "X", "preset": "h", "several": "<"}
COLOURS = {k: f"C{i}" for i, k in enumerate(MARKERS)}
FLOOR = 1e-4  # errors below this (the reference's 0) are drawn on this line

ncol = 2 if len(scenes) > 1 else 1
labels = []  # (axes, rows to label), placed once the axes are final
nrow = math.ceil(len(scenes) / ncol)
fig, axes = pc.plt.subplots(nrow, ncol, figsize=(6.2 * ncol, 4.6 * nrow), squeeze=False, dpi=120)
for ax, scene in zip(axes.flat, scenes):
    sel = [r for r in rows if r["scene"] == scene]
    for knob in MARKERS:
        pts = [r for r in sel if r["knob"] == knob]
        if pts:
            ax.scatter([r["cost_s"] for r in pts], [max(r["error"], FLOOR) for r in pts],
                       marker=MARKERS[knob], color=COLOURS[knob], s=60 if knob == "reference" else 30,
                       label=knob, zorder=3)
    labels.append((ax, [r for r in sel if r["knob"] not in ("reference", "seed") and r["seed"] == 1]))
    front = sorted((r for r in sel if r["pareto"] == 1), key=lambda r: r["cost_s"])
    if front:
        xs, ys = [], []
        for r in front:
            y = max(r["error"], FLOOR)
            if ys:
                xs.append(r["cost_s"])
                ys.append(ys[-1])
            xs.append(r["cost_s"])
            ys.append(y)
        ax.plot(xs, ys, "-", color="k", lw=1, alpha=0.6, label="Pareto front", zorder=2)
    noise = sel[0]["noise_floor"]
    if noise > 0:
        ax.axhline(noise, ls="--", color="grey", lw=1, label="noise floor (seed scatter)")
    ax.axhline(0.02, ls=":", color="red", lw=1, label="0.02 (fast goal)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_ylim(FLOOR * 0.7, 1.0)
    ax.set_xlabel("cost: CPU time without pile building (s)")
    ax.set_ylabel("|Delta M_LR / M_tot| against the reference")
    ax.set_title(scene + (f"   (noise floor {noise:.3f})" if noise > 0 else ""), fontsize=9)
for ax in list(axes.flat)[len(scenes):]:
    ax.set_visible(False)
# One legend for all panels, below them, so it covers no points.
handles, names = {}, []
for ax in axes.flat:
    for h, n in zip(*ax.get_legend_handles_labels()):
        if n not in handles:
            handles[n] = h
            names.append(n)
fig.tight_layout(rect=(0, 0.07 if nrow > 1 else 0.12, 1, 1))
fig.legend([handles[n] for n in names], names, loc="lower center", ncol=7, fontsize=7, frameon=False)


def place_labels(ax, rows):
    """Value labels beside their points, each moved to the first nearby spot that overlaps no earlier label
    and no marker (display coordinates; a label is ~4 px per character at fontsize 6)."""
    fig.canvas.draw()
    to_px = ax.transData.transform
    points = [to_px((r["cost_s"], max(r["error"], FLOOR))) for r in ax_rows[ax]]
    taken = []
    for r in rows:
        v = r["value"]
        text = f"{v:g}" if isinstance(v, float) else str(v).replace("fast + x_max_frac=", "fast x")
        x, y = to_px((r["cost_s"], max(r["error"], FLOOR)))
        w, h = 4.2 * len(text) + 2, 8
        for dx, dy in ((4, 2), (4, -10), (-w - 4, 2), (-w - 4, -10), (4, 10), (-w / 2, 8), (-w / 2, -16),
                       (4, -20), (4, 20)):
            box = (x + dx, y + dy, x + dx + w, y + dy + h)
            if not any(box[0] < b[2] and b[0] < box[2] and box[1] < b[3] and b[1] < box[3] for b in taken) and \
                    not any(box[0] - 3 < px < box[2] + 3 and box[1] - 3 < py < box[3] + 3 for px, py in points):
                break
        taken.append(box)
        ax.annotate(text, (r["cost_s"], max(r["error"], FLOOR)), fontsize=6, xytext=(dx, dy),
                    textcoords="offset pixels", color="0.25")


ax_rows = {ax: [r for r in rows if r["scene"] == scene] for ax, scene in zip(axes.flat, scenes)}
for ax, sel_rows in labels:
    place_labels(ax, sel_rows)
pc.save(fig, args.png, tight=False)  # the layout above leaves room for the legend
