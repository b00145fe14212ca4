"""Usage: /usr/bin/python3 scripts/outcome_history.py --db DB --campaign NAME [--times 3 5 8] [--plot OUT.png]

The largest remnant against time for a campaign whose runs recorded an outcome history (scene key
`outcome_every_tdyn`, result.json `outcome.history`): per group (N_t, v_imp, P_spin) the mean M_LR/M_tot over
the replicas at the given times (t_dyn from t = 0; the last record at or before each), with its standard
error; the spin effect per pile (no spin minus P_spin, the same replica: same pile) with its mean and
standard error; and, for head-on designs with two or more speeds per group, K at each time by the study's line
estimator (the line through the replica means of M_LR/M_tot against v_imp, v* where it crosses 0.5,
Q* = 0.5 mu v*^2 / M_tot, K = (1 - Q*(P) / Q*(no spin)) / (omega / omega_crit)^2), with a 95% bootstrap
interval over piles (a pile's runs resampled together) and K(t) - K(first time) paired on the same
resamples. docs/measurements.md, section 4e."""
import argparse
import json
import math
import os
import random
import sys
from collections import defaultdict

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import rubble  # noqa: E402


def value_at(history, t):
    """M_LR/M_tot of the last record at or before t (t_dyn); None if the run has none that early."""
    best = None
    for tt, m in zip(history["t_tdyn"], history["M_LR_over_M_tot"]):
        if tt <= t + 1e-9:
            best = m
    return best


def mean_se(xs):
    n = len(xs)
    if n == 0:
        return float("nan"), float("nan"), 0
    mu = sum(xs) / n
    se = math.sqrt(sum((x - mu) ** 2 for x in xs) / (n - 1) / n) if n > 1 else float("nan")
    return mu, se, n


def group_values(histories, t):
    """M_LR/M_tot at t of every run of a group (replica -> history) that has a record that early."""
    return [m for m in (value_at(h, t) for h in histories.values()) if m is not None]


def spin_diffs(still, spun, pairs, t):
    """Per pile (replica in `pairs`), M_LR/M_tot without spin minus with, at t, where both have a record."""
    out = []
    for k in pairs:
        a, b = value_at(still[k], t), value_at(spun[k], t)
        if a is not None and b is not None:
            out.append(a - b)
    return out


def line_qstar(points, mu, m_tot):
    """Q* (J/kg) of the least-squares line of M_LR/M_tot against v_imp through (v, mean) points."""
    n = len(points)
    mv = sum(v for v, _ in points) / n
    mm = sum(m for _, m in points) / n
    sxx = sum((v - mv) ** 2 for v, _ in points)
    slope = sum((v - mv) * (m - mm) for v, m in points) / sxx
    v_star = mv + (0.5 - mm) / slope
    return 0.5 * mu * v_star ** 2 / m_tot


def k_at(groups, bodies, n_t, p, reps, t):
    q = {}
    for spin in (math.inf, p):
        speeds = sorted(v for (nt, v, pp) in groups if nt == n_t and pp == spin)
        pts = [(v, sum(value_at(groups[(n_t, v, spin)][r], t) for r in reps) / len(reps)) for v in speeds]
        q[spin] = line_qstar(pts, bodies["mu"], bodies["m_tot"])
    return (1.0 - q[p] / q[math.inf]) / bodies["w2"][(n_t, p)]


def k_table(groups, bodies, times, draws=2000, seed=1):
    rng = random.Random(seed)
    for (n_t, p) in sorted(bodies["w2"]):
        speeds_still = {v for (nt, v, pp) in groups if nt == n_t and pp == math.inf}
        speeds_spun = {v for (nt, v, pp) in groups if nt == n_t and pp == p}
        if len(speeds_still) < 2 or speeds_still != speeds_spun:
            continue
        keys = [(n_t, v, s) for v in speeds_still for s in (math.inf, p)]
        reps = sorted(set.intersection(*(set(groups[k]) for k in keys)))
        if any(value_at(groups[k][r], times[0]) is None for k in keys for r in reps):
            continue
        print(f"\nK by the line estimator, N_t {n_t}, P {p:g} h ((omega/omega_crit)^2 = {bodies['w2'][(n_t, p)]:.3f}), "
              f"{len(reps)} piles, speeds {sorted(speeds_still)}:\n")
        print(f"| t (t_dyn) | K | 95% over piles | K(t) - K({times[0]:g}), paired |")
        print("|---|---|---|---|")
        samples = [[rng.choice(reps) for _ in reps] for _ in range(draws)]
        base = [k_at(groups, bodies, n_t, p, s, times[0]) for s in samples]
        for t in times:
            k = k_at(groups, bodies, n_t, p, reps, t)
            boot = [k_at(groups, bodies, n_t, p, s, t) for s in samples]
            diff = sorted(b - b0 for b, b0 in zip(boot, base))
            boot.sort()
            lo, hi = int(0.025 * draws), int(0.975 * draws) - 1
            print(f"| {t:g} | {k:.3f} | [{boot[lo]:.3f}, {boot[hi]:.3f}] | {k - k_at(groups, bodies, n_t, p, reps, times[0]):+.3f} "
                  f"[{diff[lo]:+.3f}, {diff[hi]:+.3f}] |")


def load(db, campaign):
    """The campaign's runs with an outcome history, through the reader package (python/rubble)."""
    frame = rubble.results_frame(db, campaign, all_columns=True)
    runs, bodies = [], {"w2": {}}
    for row in frame.itertuples():
        result = json.loads(row.result_json)
        history = result["outcome"].get("history")
        if history:
            spin = float(row.P_spin_h)  # inf without spin (results_frame)
            runs.append({"N_t": int(row.N_t), "v": float(row.v_imp_mps), "P": spin, "replica": int(row.replica),
                         "h": history})
            b = result["bodies"]
            bodies["mu"] = b["M_p_kg"] * b["M_t_kg"] / (b["M_p_kg"] + b["M_t_kg"])
            bodies["m_tot"] = b["M_p_kg"] + b["M_t_kg"]
            if spin != math.inf:
                bodies["w2"][(int(row.N_t), spin)] = (b["omega_rad_s"] / b["omega_crit_rad_s"]) ** 2
    return runs, bodies


def groups_of(runs):
    """(N_t, v, P) -> replica -> history."""
    groups = defaultdict(dict)
    for r in runs:
        groups[(r["N_t"], r["v"], r["P"])][r["replica"]] = r["h"]
    return groups


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[1])
    ap.add_argument("--db", required=True)
    ap.add_argument("--campaign", required=True)
    ap.add_argument("--times", type=float, nargs="+", default=[3.0, 5.0, 8.0])
    ap.add_argument("--plot", help="PNG: group means against time, and the spin effect")
    a = ap.parse_args()
    runs, bodies = load(a.db, a.campaign)
    if not runs:
        sys.exit(f"{a.db}: no runs of campaign '{a.campaign}' with an outcome history")

    groups = groups_of(runs)
    print(f"{len(runs)} runs with a history, campaign {a.campaign}\n")
    head = " | ".join(f"t = {t:g} t_dyn" for t in a.times)
    print(f"| N_t | v_imp | P_spin (h) | replicas | {head} |")
    print("|---" * (4 + len(a.times)) + "|")
    for key in sorted(groups):
        cells = []
        for t in a.times:
            mu, se, n = mean_se(group_values(groups[key], t))
            cells.append(f"{mu:.3f} +- {se:.3f}")
        print(f"| {key[0]} | {key[1]:g} | {key[2]:g} | {len(groups[key])} | " + " | ".join(cells) + " |")

    print("\nSpin effect per pile, M_LR/M_tot(no spin) - M_LR/M_tot(P), same replica:\n")
    print(f"| N_t | v_imp | P_spin (h) | pairs | {head} | change {a.times[0]:g} -> {a.times[-1]:g} |")
    print("|---" * (5 + len(a.times)) + "|")
    effects = {}
    for (n_t, v, p) in sorted(groups):
        if p == math.inf or (n_t, v, math.inf) not in groups:
            continue
        still, spun = groups[(n_t, v, math.inf)], groups[(n_t, v, p)]
        pairs = sorted(set(still) & set(spun))
        cells, series = [], []
        for t in a.times:
            d = spin_diffs(still, spun, pairs, t)
            mu, se, _ = mean_se(d)
            cells.append(f"{mu:.3f} +- {se:.3f}")
            series.append(d)
        change = [x1 - x0 for x0, x1 in zip(series[0], series[-1])] if len(series[0]) == len(series[-1]) else []
        mu, se, _ = mean_se(change)
        print(f"| {n_t} | {v:g} | {p:g} | {len(pairs)} | " + " | ".join(cells) + f" | {mu:+.3f} +- {se:.3f} |")
        effects[(n_t, v, p)] = (still, spun, pairs)
    k_table(groups, bodies, a.times)

    if a.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
        grid = [0.25 * k for k in range(0, 1 + int(4 * max(a.times)))]
        for key in sorted(groups):
            pts = []
            for t in grid:
                mu, se, n = mean_se(group_values(groups[key], t))
                if n == len(groups[key]):
                    pts.append((t, mu, se))
            if not pts:
                continue
            t, mu, se = zip(*pts)
            label = f"v {key[1]:g} m/s, " + ("no spin" if key[2] == math.inf else f"P {key[2]:g} h")
            line = ax1.plot(t, mu, label=label, ls="-" if key[2] == math.inf else "--")[0]
            ax1.fill_between(t, [m - s for m, s in zip(mu, se)], [m + s for m, s in zip(mu, se)],
                             color=line.get_color(), alpha=0.2)
        ax1.set_xlabel("t (t_dyn)")
        ax1.set_ylabel("M_LR / M_tot (mean +- s.e. over piles)")
        ax1.legend(fontsize=8)
        for (n_t, v, p), (still, spun, pairs) in sorted(effects.items()):
            pts = []
            for t in grid:
                d = spin_diffs(still, spun, pairs, t)
                if len(d) == len(pairs) and d:
                    mu, se, _ = mean_se(d)
                    pts.append((t, mu, se))
            if pts:
                t, mu, se = zip(*pts)
                ax2.errorbar(t, mu, yerr=se, capsize=2, label=f"v {v:g} m/s, P {p:g} h")
        ax2.axvline(3.0, color="grey", lw=0.8, ls=":")
        ax2.set_xlabel("t (t_dyn)")
        ax2.set_ylabel("spin effect: no spin - spinning (same pile)")
        ax2.legend(fontsize=8)
        fig.suptitle(f"{a.campaign}: the largest remnant against time")
        fig.tight_layout()
        fig.savefig(a.plot, dpi=110)
        print(f"\nwrote {a.plot}")


if __name__ == "__main__":
    main()
