#!/usr/bin/python3
"""A first look at a campaign from Python: the study's Figure 2 (M_LR/M_tot against impact speed, one curve per
spin period, head-on equatorial impacts), the Q*_RD table with its intervals, and one run's snapshots.

    /usr/bin/python3 examples/figure2_and_table.py out/quick/results.sqlite quick [CASE_DIR] [--out DIR]

The database is `rubble run`'s; the table needs `rubble analyze --db DB --campaign NAME --out DIR` once (it
stores the fits the table reads). CASE_DIR is any solve's folder (out/headon, or DB stem.cases/<case_id>/).
Needs PYTHONPATH=python (or the installed package) and Debian's python3-matplotlib, -pandas, -h5py.
"""
import argparse
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import rubble  # noqa: E402


def figure2(df, out_png):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    head_on = df[(df["b"].abs() < 1e-9) & ((df["delta_deg"] - 90).abs() < 1e-9)]
    if head_on.empty:
        print("no head-on equatorial runs: no Figure 2")
        return
    fig, ax = plt.subplots(figsize=(5, 3.6))
    for period, g in sorted(head_on.groupby("P_spin_h"), key=lambda kv: -kv[0]):
        # Replicas at one speed: their mean and standard deviation.
        stats = g.groupby("v_imp_mps")["M_LR_over_M_tot"].agg(["mean", "std", "count"]).reset_index()
        label = "no spin" if math.isinf(period) else f"P = {period:g} h"
        ax.errorbar(stats["v_imp_mps"], stats["mean"], yerr=stats["std"].fillna(0), marker="o", capsize=2,
                    label=label)
    ax.axhline(0.5, color="grey", lw=0.8, ls="--")
    ax.set_xlabel("impact speed v_imp (m/s)")
    ax.set_ylabel("M_LR / M_tot")
    ax.set_title("head-on, equatorial (the study's Figure 2)")
    ax.legend(frameon=False)
    fig.tight_layout()
    fig.savefig(out_png, dpi=150)
    print(f"figure 2: {out_png} ({len(head_on)} runs)")


def qstar_table(db, campaign):
    try:
        fits = rubble.load_summary(db, campaign)
    except LookupError as e:  # never analysed: say how
        print(f"no Q*_RD table: {e}")
        return
    q = fits[fits["estimator"].isin(["qstar_vline", "qstar_law"])]
    print("Q*_RD (J/kg), value [95% interval], per group:")
    for _, r in q.sort_values(["b", "delta_deg", "P_spin_h", "estimator"]).iterrows():
        spin = "no spin" if math.isinf(r["P_spin_h"]) else f"P = {r['P_spin_h']:g} h"
        print(f"  b={r['b']:g} delta={r['delta_deg']:g} {spin:>9}  {r['estimator']:<11} {r['value']:.3f} "
              f"[{r['ci_lo']:.3f}, {r['ci_hi']:.3f}]  ({int(r['n_runs'])} runs)")
    for est in ("K_vline", "K_law"):
        k = fits[fits["estimator"] == est]
        if not k.empty:
            r = k.iloc[0]
            print(f"  {est}: {r['value']:.3f} [{r['ci_lo']:.3f}, {r['ci_hi']:.3f}]")


def snapshots(case_dir):
    r = rubble.load_result(case_dir)
    p = r["particles"]
    n_lr = int((p["in_LR"] == 1).sum())
    print(f"{case_dir}: M_LR/M_tot = {r['outcome']['M_LR_over_M_tot']:.4f}, {n_lr} of {len(p['mass'])} "
          "particles in the largest remnant")
    try:
        s = rubble.load_snapshots(case_dir)
    except FileNotFoundError as e:
        print(f"  {e}")
        return
    last = s[-1]
    print(f"  {len(s)} snapshot frames, t = {s.times_s[0]:.0f} to {s.times_s[-1]:.0f} s; last frame's mean speed "
          f"{float((last['velocity'] ** 2).sum(axis=1).mean() ** 0.5):.3g} m/s")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("db")
    ap.add_argument("campaign")
    ap.add_argument("case_dir", nargs="?")
    ap.add_argument("--out", default=".", help="folder for figure2.png")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    df = rubble.results_frame(a.db, a.campaign)
    print(f"campaign {a.campaign}: {len(df)} finished runs")
    figure2(df, os.path.join(a.out, "figure2.png"))
    qstar_table(a.db, a.campaign)
    if a.case_dir:
        snapshots(a.case_dir)


if __name__ == "__main__":
    main()
