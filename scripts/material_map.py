"""Usage: /usr/bin/python3 scripts/material_map.py spin-limits --db DB [--campaign C] --out DIR [--N_t 200]
                                              [--seeds 1,2,...] [--rubble build/cli/rubble] [P_h ...]
       /usr/bin/python3 scripts/material_map.py map --db DB [--campaign C] --spin-limits DIR --out DIR

The material map (docs/materials.md): K, c* and Q*_RD of each material of a campaign (its settings, as
`rubble analyze` stored them in the database's fits table) beside the bulk friction angle and spin limit of
that material's built pile (scripts/spin_limit.py, run once per setting with the setting's keys).

spin-limits: for every setting of the analysed campaign and every pile seed, the pile alone relaxed while
spinning at each period (default 2.75 3 3.25 3.5 4 5 6 h), into DIR/<setting>-s<seed>.json (spin_limit.py's
rows and bracket). Solver runs already there are reused, so adding periods or seeds runs only the new ones.
map: joins the two into DIR/material_map.json and .md and draws DIR/material_map.png (K and Q*_RD without
spin against the friction angle); DIR/built_piles.json and .md list the runs' target piles' measured packing,
bulk density and radii per pile family (size distribution, collapse friction and law, count). A setting's angle is each pile's bracket; the map shows their envelope
(lowest lower bound to highest upper bound) and the median of the piles' bracket midpoints."""
import argparse
import glob
import json
import math
import os
import re
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "python"))
sys.path.insert(0, os.path.join(HERE, "..", "analysis", "plots"))

import rubble  # noqa: E402

DEFAULT_PERIODS = [2.75, 3.0, 3.25, 3.5, 4.0, 5.0, 6.0]


def settings_of(db, campaign):
    """The analysed settings: [(setting text as in the fits table, label, keys)] in the order the fits list
    them."""
    fits = rubble.load_summary(db, campaign)
    out = []
    for text in dict.fromkeys(fits["setting"]):
        keys = json.loads(text)
        out.append((text, setting_label(keys), keys))
    return fits, out


def setting_label(keys):
    """A file-name-safe label of a setting's keys: mu_s0.2, size_dist-uniform-2, slip_reset_b1-normal_clamptrue."""
    parts = []
    for k in sorted(keys):
        v = keys[k]
        if isinstance(v, dict):
            text = "-".join(str(v[f]) for f in ("kind", "r_max_over_r_min", "slope", "sigma") if f in v)
        else:
            text = json.dumps(v)
        parts.append(f"{k}{text}")
    label = "_".join(parts) or "all"
    return "".join(ch if ch.isalnum() or ch in ".-_" else "" for ch in label)


# The study's material: a setting's short name lists only the keys it sets away from these.
STUDY = {"mu_s": 0.5, "mu_r": 0.0, "slip_reset_b": 0.0, "normal_clamp": False, "size_dist": {"kind": "equal"},
         "pile_collapse_law": "scene", "spring_rotation": True}


def short_label(keys):
    """A legend's name of a setting: its keys away from the study's material, or "the study's"."""
    parts = []
    for k in sorted(keys):
        v = keys[k]
        if k in STUDY and v == STUDY[k]:
            continue
        if isinstance(v, dict):
            v = " ".join(f"{x:g}" if isinstance(x, float) else str(x) for x in v.values())
        parts.append(f"{k} {str(v).lower() if isinstance(v, bool) else v}")
    return ", ".join(parts) or "the study's"


def scene_sets(keys):
    """The setting as `--set key=value` items (a mapping in YAML flow style)."""
    items = []
    for k, v in sorted(keys.items()):
        if isinstance(v, dict):
            items.append(f"{k}={{" + ", ".join(f"{f}: {x}" for f, x in v.items()) + "}")
        elif isinstance(v, bool):
            items.append(f"{k}={'true' if v else 'false'}")
        else:
            items.append(f"{k}={v}")
    return items


def cmd_spin_limits(args):
    _, settings = settings_of(args.db, args.campaign)
    os.makedirs(args.out, exist_ok=True)
    for _, label, keys in settings:
        for seed in args.seeds:
            cmd = [sys.executable, os.path.join(HERE, "spin_limit.py"), "--rubble", args.rubble, "--N_t",
                   str(args.N_t), "--seed", str(seed), "--out", os.path.join(args.out, "runs"),
                   "--json", os.path.join(args.out, f"{label}-s{seed}.json")]
            for item in scene_sets(keys):
                cmd += ["--set", item]
            cmd += [f"{p:g}" for p in (args.periods or DEFAULT_PERIODS)]
            print("$", " ".join(cmd), flush=True)
            subprocess.run(cmd, check=True)


def limits_combine(piles):
    """One setting's spin limits from its piles' spin_limit.py documents: each pile's bracket, their envelope
    (a bound a pile did not find is None and leaves the envelope open on that side) and the median of the
    midpoints of the piles bracketed on both sides."""
    rows = [{"seed": d.get("seed"), "phi_lo_deg": d.get("phi_lo_deg"), "phi_hi_deg": d.get("phi_hi_deg"),
             "P_limit_h": d.get("P_limit_h", [None, None])} for d in piles]
    los = [r["phi_lo_deg"] for r in rows]
    his = [r["phi_hi_deg"] for r in rows]
    mids = [0.5 * (lo + hi) for lo, hi in zip(los, his) if lo is not None and hi is not None]
    median = statistics.median(mids) if mids else None
    slow = [r["P_limit_h"][0] for r in rows]  # the slowest period each pile spread at
    fast = [r["P_limit_h"][1] for r in rows]  # the fastest it settled at
    return {"piles": rows,
            "phi_lo_deg": None if not rows or None in los else min(los),
            "phi_hi_deg": None if not rows or None in his else max(his),
            "phi_mid_deg": median,
            "P_limit_h": [None if not rows or None in slow else min(slow),
                          None if not rows or None in fast else max(fast)]}


def limits_load(directory, label):
    """The setting's piles' documents from DIR/<label>-s<seed>.json, in seed order."""
    own = re.compile(re.escape(label) + r"-s\d+\.json")
    paths = [p for p in glob.glob(os.path.join(glob.escape(directory), "*.json")) if own.fullmatch(os.path.basename(p))]
    docs = [json.load(open(p)) for p in paths]
    return limits_combine(sorted(docs, key=lambda d: d.get("seed", 0)))


def value_of(fits, setting, estimator, P=None):
    rows = fits[(fits["setting"] == setting) & (fits["estimator"] == estimator)]
    if P is not None:
        rows = rows[[(p == P) or (math.isinf(p) and math.isinf(P)) for p in rows["P_spin_h"]]]
    if rows.empty:
        return (math.nan, math.nan, math.nan)
    r = rows.iloc[0]
    f = lambda x: math.nan if x is None or x != x else float(x)  # noqa: E731
    return (f(r["value"]), f(r["ci_lo"]), f(r["ci_hi"]))


def cmd_map(args):
    fits, settings = settings_of(args.db, args.campaign)
    os.makedirs(args.out, exist_ok=True)
    table = []
    spins = sorted({p for p in fits[fits["estimator"] == "qstar_vline"]["P_spin_h"]}, key=lambda p: -p)
    for text, label, keys in settings:
        limit = limits_load(args.spin_limits, label)
        row = {"setting": label, "name": short_label(keys), "keys": keys, **limit}
        for est in ("vline", "law"):
            row[f"K_{est}"] = value_of(fits, text, f"K_{est}")
            row[f"cstar_{est}"] = value_of(fits, text, f"cstar_{est}")
            for P in spins:
                row[f"qstar_{est}_P{P:g}"] = value_of(fits, text, f"qstar_{est}", P)
        table.append(row)
    with open(os.path.join(args.out, "material_map.json"), "w") as f:
        json.dump({"campaign": args.campaign, "spins_h": [str(p) for p in spins], "settings": table}, f, indent=1,
                  default=lambda x: None)
    fmt = lambda v: "n/a" if v != v else f"{v:.3g}"  # noqa: E731
    ci = lambda t: f"{fmt(t[0])} [{fmt(t[1])}, {fmt(t[2])}]"  # noqa: E731
    md = [f"# Material map of {args.campaign}", "",
          "| setting | bulk friction angle per pile (deg) | median (deg) | spin limit (h) | K (line) [95%] | "
          "K (law) [95%] | c* (line) | "
          + " | ".join(f"Q*_line {'no spin' if math.isinf(P) else f'{P:g} h'} (J/kg)" for P in spins) + " |",
          "|" + "---|" * (7 + len(spins))]
    bound = lambda x: "?" if x is None else f"{x:.1f}"  # noqa: E731
    for r in table:
        phi = ", ".join(f"{bound(p['phi_lo_deg'])}-{bound(p['phi_hi_deg'])}" for p in r["piles"]) or "not measured"
        mid = bound(r["phi_mid_deg"])
        lim = r["P_limit_h"]
        plim = f"{lim[0]:g}-{lim[1]:g}" if lim and None not in lim else "not bracketed"
        md.append(f"| {r['setting']} | {phi} | {mid} | {plim} | {ci(r['K_vline'])} | {ci(r['K_law'])} | "
                  f"{fmt(r['cstar_vline'][0])} | " + " | ".join(ci(r[f'qstar_vline_P{P:g}']) for P in spins) + " |")
    with open(os.path.join(args.out, "material_map.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print("\n".join(md))
    figure(table, spins, os.path.join(args.out, "material_map.png"))
    piles = built_piles(rubble.results_frame(args.db, args.campaign, all_columns=True)["result_json"])
    with open(os.path.join(args.out, "built_piles.json"), "w") as f:
        json.dump(piles, f, indent=1)
    text = built_piles_markdown(piles)
    with open(os.path.join(args.out, "built_piles.md"), "w") as f:
        f.write(text)
    print(text)


def collapse_law_of(scene):
    """The contact law a run's piles were built under, by name: the key pile_collapse_law, else the run's."""
    named = scene.get("pile_collapse_law", "scene")
    if named != "scene":
        return named
    law = (float(scene.get("slip_reset_b", 0.0)), bool(scene.get("normal_clamp", False)),
           bool(scene.get("spring_rotation", True)))
    return {(0.0, False, True): "study", (1.0, True, False): "coulomb"}.get(
        law, f"slip_reset_b {law[0]:g}, normal_clamp {str(law[1]).lower()}, spring_rotation {str(law[2]).lower()}")


def pile_family(scene):
    """What a built target pile depends on besides its seed: the size distribution, the collapse friction and
    law, the count."""
    d = scene.get("size_dist") or {"kind": "equal"}
    dist = d["kind"] + "".join(f", {k} {d[k]:g}" for k in ("r_max_over_r_min", "slope", "sigma") if k in d)
    return (f"{dist}; collapse mu_s {float(scene.get('pile_collapse_mu_s', 0.5)):g}, {collapse_law_of(scene)} law;"
            f" N_t {scene['N_t']}")


def built_piles(result_jsons):
    """The measured properties of each distinct target pile of the runs, grouped by family:
    per family the pile count and, per property, the median and range over the piles."""
    seen, families = set(), {}
    for text in result_jsons:
        r = json.loads(text)
        bodies = r["bodies"]
        # One pile by its measured bulk radius and packing (17 digits), not by its cache key: the key's text
        # changed between binaries (it names the SIMD target and its inputs since 2026-12-23) while the
        # particles did not.
        family = pile_family(r["scene"])
        identity = (family, repr(bodies["R_t_m"]), repr(bodies["packing_fraction_t"]))
        if identity in seen:
            continue
        seen.add(identity)
        grains = (r.get("grains") or {}).get("target") or {}
        rv = grains.get("r_mean_volume_m") or bodies["r_particle_m"]
        props = {"packing_fraction": bodies["packing_fraction_t"], "bulk_density_kgm3": bodies["density_t_kgm3"],
                 "r_max_over_r_min": grains.get("r_max_over_r_min", 1.0),
                 "r_q10_over_r_mv": grains.get("r_q10_m", rv) / rv, "r_q50_over_r_mv": grains.get("r_q50_m", rv) / rv,
                 "r_q90_over_r_mv": grains.get("r_q90_m", rv) / rv}
        if "powerlaw_slope_fit" in grains:
            props["powerlaw_slope_fit"] = grains["powerlaw_slope_fit"]
        families.setdefault(family, []).append(props)
    out = []
    for family, piles in families.items():
        row = {"family": family, "piles": len(piles)}
        for name in piles[0]:
            xs = [p[name] for p in piles if name in p]
            row[name] = {"median": statistics.median(xs), "min": min(xs), "max": max(xs)}
        out.append(row)
    return out


def built_piles_markdown(piles):
    cols = [("packing_fraction", "packing fraction", "{:.3f}"), ("bulk_density_kgm3", "bulk density (kg/m^3)", "{:.1f}"),
            ("r_max_over_r_min", "r_max/r_min", "{:.2f}"), ("r_q10_over_r_mv", "r_10 / r_mv", "{:.2f}"),
            ("r_q50_over_r_mv", "r_50 / r_mv", "{:.2f}"), ("r_q90_over_r_mv", "r_90 / r_mv", "{:.2f}"),
            ("powerlaw_slope_fit", "fitted slope", "{:.2f}")]
    md = ["| target piles | count | " + " | ".join(c[1] for c in cols) + " |", "|" + "---|" * (2 + len(cols))]
    for row in piles:
        cells = []
        for key, _, f in cols:
            v = row.get(key)
            cells.append("" if v is None else
                         f"{f.format(v['median'])} [{f.format(v['min'])}, {f.format(v['max'])}]")
        md.append(f"| {row['family']} | {row['piles']} | " + " | ".join(cells) + " |")
    return ("Built target piles, median [range] over the piles; radii quantiles over the mean-volume radius r_mv\n\n"
            + "\n".join(md) + "\n")


def figure(table, spins, path):
    import plot_common as pc

    fig, axes = pc.plt.subplots(1, 2, figsize=(10, 5.6))
    for i, r in enumerate(table):
        lo, hi, x = r["phi_lo_deg"], r["phi_hi_deg"], r["phi_mid_deg"]
        if lo is None or hi is None or x is None:
            continue
        xerr = [[x - lo], [hi - x]]  # the envelope of the piles' brackets about their median midpoint
        colour = f"C{i % 10}"
        K = r["K_vline"]
        if K[0] == K[0]:
            axes[0].errorbar([x], [K[0]], xerr=xerr, yerr=[[K[0] - K[1]], [K[2] - K[0]]], fmt="o", color=colour,
                             capsize=3, label=r["name"])
        q = r[f"qstar_vline_P{spins[0]:g}"] if spins else (math.nan,) * 3
        if q[0] == q[0]:
            axes[1].errorbar([x], [q[0]], xerr=xerr, yerr=[[q[0] - q[1]], [q[2] - q[0]]], fmt="o", color=colour,
                             capsize=3, label=r["name"])
    axes[0].set_xlabel("bulk friction angle of the built piles (deg): median, envelope")
    axes[0].set_ylabel("K (line estimator), 95% interval")
    axes[1].set_xlabel("bulk friction angle of the built piles (deg): median, envelope")
    axes[1].set_ylabel("Q*_RD without spin (J/kg), 95% interval")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=2, fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0.2, 1, 1))
    pc.savefig_atomic(fig, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[1])
    sub = ap.add_subparsers(dest="command", required=True)
    a = sub.add_parser("spin-limits")
    a.add_argument("--db", required=True)
    a.add_argument("--campaign", default="material-map-16")
    a.add_argument("--out", required=True)
    a.add_argument("--N_t", type=int, default=200)
    a.add_argument("--seeds", type=lambda t: [int(x) for x in t.split(",")], default=[1],
                   help="pile seeds, comma-separated (one pile each)")
    a.add_argument("--rubble", default="build/cli/rubble")
    a.add_argument("periods", nargs="*", type=float)
    m = sub.add_parser("map")
    m.add_argument("--db", required=True)
    m.add_argument("--campaign", default="material-map-16")
    m.add_argument("--spin-limits", required=True)
    m.add_argument("--out", required=True)
    args = ap.parse_args()
    return cmd_spin_limits(args) if args.command == "spin-limits" else cmd_map(args)


if __name__ == "__main__":
    sys.exit(main())
