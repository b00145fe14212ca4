"""Bar chart of the side-by-side with LAMMPS: particle-steps per second of both codes per mode and N, with the
wall-time ratio (LAMMPS wall / ours) written over each pair.
Usage: benchmarks/lammps_compare.sh | tee lammps.md; /usr/bin/python3 benchmarks/plot_lammps.py lammps.md OUT.png
Reads the Markdown table the script prints (the rows whose first cell names a mode)."""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

header, rows = None, []
mode = ""
for line in open(sys.argv[1]):
    if not line.startswith("|"):
        continue
    cells = [c.strip() for c in line.strip().strip("|").split("|")]
    if cells[0] == "mode":
        header = cells
        continue
    if header is None or set(cells[0]) <= set("-") and cells[0].startswith("-"):
        continue
    if cells[0]:
        mode = cells[0]
    elif cells[2] == "(runs)":
        continue
    row = dict(zip(header, cells))
    row["mode"] = mode
    rows.append(row)
if not rows:
    raise SystemExit("plot_lammps.py: no table rows in " + sys.argv[1])


def col(row, *names):
    for n in names:
        if n in row:
            return float(row[n])
    raise KeyError(names)


fig, ax = plt.subplots(figsize=(7, 4.2))
labels = [f"{r['mode']}\nN = {r['N']}" for r in rows]
ours = [col(r, "rubble Mpart-steps/s (CPU)") for r in rows]
theirs = [col(r, "LAMMPS Mpart-steps/s (CPU)") for r in rows]
x = range(len(rows))
ax.bar([i - 0.2 for i in x], ours, 0.4, label="rubble")
ax.bar([i + 0.2 for i in x], theirs, 0.4, label="LAMMPS (gran/hooke/history)")
for i, r in enumerate(rows):
    ax.annotate(f"x{col(r, 'speedup wall'):.2f}", (i, max(ours[i], theirs[i])), ha="center",
                xytext=(0, 3), textcoords="offset points", fontsize=8)
ax.set_xticks(list(x))
ax.set_xticklabels(labels, fontsize=8)
ax.set_ylabel("million particle-steps per second (CPU time, 1 thread)")
ax.set_title("contacts only, same pack, law, k_n, dt and steps; xR = LAMMPS wall / rubble wall", fontsize=8)
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=120)
print(f"wrote {sys.argv[2]}")
