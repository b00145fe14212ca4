"""Shared look of the rubble figures: one marker per spin period, Agg backend (no display needed)."""
import csv
import math
import os
import sys
import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# Groups without a value (a fit with no answer) are NaN on purpose and drawn as gaps; numpy's reductions over
# them would print "All-NaN slice" / "Mean of empty slice" into every analyze.
warnings.filterwarnings("ignore", message="All-NaN", category=RuntimeWarning)
warnings.filterwarnings("ignore", message="Mean of empty slice", category=RuntimeWarning)

_MARKERS = {math.inf: "o", 6.0: "s", 4.5: "^", 3.0: "D"}
_EXTRA = ["v", "P", "X", "*", "<", ">", "h"]


def marker(period_h):
    """The marker of a spin period (h); inf = no spin."""
    if period_h not in _MARKERS:
        _MARKERS[period_h] = _EXTRA[(len(_MARKERS) - 4) % len(_EXTRA)]
    return _MARKERS[period_h]


_COLOURS = {math.inf: "C0", 6.0: "C1", 4.5: "C2", 3.0: "C3"}


def period_colour(period_h):
    """The colour of a spin period (h), the same in every figure; inf = no spin."""
    if period_h not in _COLOURS:
        _COLOURS[period_h] = f"C{4 + (len(_COLOURS) - 4) % 6}"
    return _COLOURS[period_h]


def period_label(period_h):
    return "no spin" if math.isinf(period_h) else f"P = {period_h:g} h"


def rows_read(path):
    """The CSV as a list of dicts with floats where the field is numeric."""
    out = []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            conv = {}
            for k, v in row.items():
                try:
                    conv[k] = float(v)
                except ValueError:
                    conv[k] = v
            out.append(conv)
    return out


def by_period(rows):
    """Rows grouped by P_spin_h, finite periods longest first, no spin first of all."""
    groups = {}
    for r in rows:
        groups.setdefault(r["P_spin_h"], []).append(r)
    return sorted(groups.items(), key=lambda kv: -kv[0])


def savefig_atomic(fig, target, **kwargs):
    """fig.savefig(target) under a temporary name beside it, then renamed into place, so a full disk leaves no
    half-written figure: one line on stderr naming the file and the reason, exit 1 (no traceback)."""
    folder, name = os.path.split(target)
    temp = os.path.join(folder, f".{name}.tmp")
    try:
        fig.savefig(temp, format=os.path.splitext(target)[1][1:] or "png", **kwargs)
        os.replace(temp, target)
    except OSError as e:
        try:
            os.remove(temp)
        except OSError:
            pass
        full = e.errno in (28, 27, 122)  # ENOSPC, EFBIG, EDQUOT
        sys.stderr.write(f"error: {target}: {e.strerror or e}" +
                         (" (disk full or a file size limit: free space, then run again)" if full else "") + "\n")
        sys.exit(1)


def save(fig, path, tight=True):
    """PATH (PNG, 200 dpi: sharp on a page and a screen), and beside it the same figure as PDF and SVG (vector:
    for papers and slides), each by savefig_atomic. tight=False keeps a layout the caller set."""
    if tight:
        fig.tight_layout()
    stem = path[:-4] if path.lower().endswith(".png") else path
    savefig_atomic(fig, path, dpi=200)
    for ext in ("pdf", "svg"):
        savefig_atomic(fig, f"{stem}.{ext}")
    plt.close(fig)
