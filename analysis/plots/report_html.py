"""One self-contained HTML page for a campaign (`rubble report`): figures embedded, fit tables with their
intervals (the replica bootstrap's, the regression's standard error beside them), the settings, the groups, the runs (state, cost, provenance), the campaign file, the code and physics versions.
Usage: report_html.py SUMMARY.json REPORT.html --db DB --campaign NAME --rubble-version V --physics-version N
                      [--study NAME --study-K K --study-cstar C]
SUMMARY.json is `rubble analyze`'s, its figures beside it. Standard library only (sqlite3, base64, html), so
the page renders from any browser with nothing else. The database is opened read-only."""
import argparse
import base64
import datetime
import html
import json
import math
import os
import sqlite3
import tempfile

ap = argparse.ArgumentParser()
ap.add_argument("summary")
ap.add_argument("out")
ap.add_argument("--db", required=True)
ap.add_argument("--campaign", required=True)
ap.add_argument("--rubble-version", default="?")
ap.add_argument("--physics-version", default="?")
ap.add_argument("--compare", help="compare.json of `rubble compare` (this campaign as A): adds a section")
# The published study's values, given by `rubble report` from one place (kPublished, analysis/summary.hpp).
ap.add_argument("--study", default="the study", help="who published --study-K and --study-cstar")
ap.add_argument("--study-K", type=float, help="the study's K (its line estimator)")
ap.add_argument("--study-cstar", type=float, help="the study's c*")
args = ap.parse_args()

with open(args.summary) as f:
    summary = json.load(f)
analysis_dir = os.path.dirname(os.path.abspath(args.summary))
con = sqlite3.connect("file:" + os.path.abspath(args.db) + "?mode=ro", uri=True)
con.row_factory = sqlite3.Row
camp = con.execute("SELECT * FROM campaigns WHERE name = ?", (args.campaign,)).fetchone()
if camp is None:
    raise SystemExit(f"report_html.py: no campaign '{args.campaign}' in {args.db}")

esc = html.escape


def num(x, fmt="{:.4g}"):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "&ndash;"
    if isinstance(x, float) and math.isinf(x):
        return "inf"
    return fmt.format(x) if isinstance(x, (int, float)) else esc(str(x))


def ci_text(entry, fmt="{:.4g}"):
    """A fit's value with its 95% replica-bootstrap interval, the regression standard error after it (small)."""
    if not entry or entry.get("value") is None:
        return "&ndash;"
    out = num(entry["value"], fmt)
    ci = entry.get("ci95")
    if ci:
        out += f" [{num(ci[0], fmt)}, {num(ci[1], fmt)}]"
    if entry.get("stderr") is not None:
        out += f' <span class="se">&plusmn; {num(entry["stderr"], fmt)} se</span>'
    return out


def resolved_from(entry, x):
    """'yes' / 'no' whether the 95% interval excludes x; '&ndash;' without an interval."""
    ci = (entry or {}).get("ci95")
    if not ci:
        return "&ndash;"
    return "no" if ci[0] <= x <= ci[1] else "yes"


def period(p):
    return "no spin" if p is None or (isinstance(p, float) and math.isinf(p)) else f"{p:g} h"


def table(headers, rows, cls=""):
    head = "<thead><tr>" + "".join(f"<th>{h}</th>" for h in headers) + "</tr></thead>" if any(headers) else ""
    out = [f'<table class="{cls}">{head}<tbody>']
    for r in rows:
        out.append("<tr>" + "".join(f"<td>{c}</td>" for c in r) + "</tr>")
    out.append("</tbody></table>")
    return "\n".join(out)


parts = []
b = summary.get("bodies", {})
parts.append(f"<h1>Campaign <code>{esc(args.campaign)}</code></h1>")
parts.append(f"<p>{esc(camp['description'] or '')}</p>")
versions = [r[0] for r in con.execute(
    "SELECT DISTINCT COALESCE(r.rubble_version, 'imported') FROM results r JOIN campaign_cases cc ON "
    "cc.case_id = r.case_id JOIN campaigns g ON g.campaign_id = cc.campaign_id WHERE g.name = ?", (args.campaign,))]
parts.append(table(["", ""], [
    ["report written", datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")],
    ["by rubble", esc(args.rubble_version) + f", physics version {esc(str(args.physics_version))}"],
    ["runs made by", esc(", ".join(versions) or "-")],
    ["database", esc(os.path.abspath(args.db))],
    ["bodies", f"M_t {num(b.get('M_t_kg'))} kg, R_t {num(b.get('R_t_m'))} m, M_p {num(b.get('M_p_kg'))} kg, "
               f"R_p {num(b.get('R_p_m'))} m"],
], "meta"))

# Settings: the scene keys every case of the campaign shares, and those that vary (beyond the grid's axes).
scenes = [json.loads(r[0]) for r in con.execute(
    "SELECT c.scene_json FROM cases c JOIN campaign_cases cc ON cc.case_id = c.case_id JOIN campaigns g ON "
    "g.campaign_id = cc.campaign_id WHERE g.name = ? AND c.scene_json IS NOT NULL", (args.campaign,))]
if scenes:
    axes = {"b", "delta_deg", "P_spin_h", "v_imp_mps", "seed", "replica"}
    keys = sorted(set().union(*(s.keys() for s in scenes)) - axes)
    shared, varying = [], []
    for k in keys:
        values = sorted({json.dumps(s.get(k), sort_keys=True) for s in scenes})
        (shared if len(values) == 1 else varying).append([f"<code>{esc(k)}</code>", esc(", ".join(values))])
    parts.append('<h2 id="settings">Settings</h2>')
    parts.append(f"<p>The scene keys of the campaign's {len(scenes)} cases (docs/scene.md), the grid's axes (b, "
                 "&delta;, P, v, seed, replica) left out: first those that vary between its settings, then those "
                 "all cases share.</p>")
    if varying:
        parts.append(table(["varies", "values"], varying, "meta"))
    # Shared keys in three column pairs: a short table, not a page of rows.
    third = (len(shared) + 2) // 3
    rows = [sum((shared[i + k * third] if i + k * third < len(shared) else ["", ""] for k in range(3)), [])
            for i in range(third)]
    parts.append(table(["key", "value"] * 3, rows, "meta"))

# Fits per group.
parts.append('<h2 id="groups">Q*<sub>RD</sub> per group</h2>')
parts.append("<p>Two estimators (docs/method.md): the study's line through M_LR/M_tot = 0.5 and the universal-law "
             "fit. Each value is followed by its 95% interval from the replica bootstrap "
             f"({num(summary.get('bootstrap', {}).get('resamples'), '{}')} resamples of "
             f"{esc(str(summary.get('bootstrap', {}).get('unit', 'replicas')))}; none without replicas) and, in grey, "
             "the regression's standard error, which ignores the scatter between piles. * = extrapolated (the points "
             "do not cross 0.5).</p>")
rows = []
for g in summary.get("groups", []):
    vl, law = g.get("qstar_vline", {}), g.get("qstar_law", {})
    rows.append([num(g["b"], "{:g}"), num(g["delta_deg"], "{:g}"), period(g.get("P_spin_h")), g["n"],
                 ci_text(vl) + (" *" if vl.get("extrapolated") else ""),
                 num(vl.get("v_star_mps"), "{:.3f}"),
                 ci_text(law) + (" *" if law.get("extrapolated") else ""),
                 num(g.get("max_residual"), "{:.3f}")])
parts.append(table(["b", "&delta; (deg)", "spin", "n", "Q* line (J/kg)", "v* (m/s)", "Q* law (J/kg)",
                    "max residual"], rows, "fits"))

spin = summary.get("spin", {})
if spin:
    parts.append('<h2 id="spin">Spin: K and c*</h2>')
    rows = []
    for est, name in (("vline", "line (study)"), ("law", "universal law")):
        K, c = spin.get(f"K_{est}", {}), spin.get(f"cstar_{est}", {})
        rows.append([name, ci_text(K), resolved_from(K, 0.0), K.get("n_groups", "&ndash;"),
                     num(K.get("max_deviation"), "{:.3f}"), ci_text(c)])
    if args.study_K is not None or args.study_cstar is not None:
        rows.append([f'<span class="study">{esc(args.study)}</span>', num(args.study_K), "&ndash;", "&ndash;",
                     "&ndash;", num(args.study_cstar)])
    parts.append(table(["estimator", "K [95%]", "K resolved from 0", "groups", "max deviation", "c* [95%]"], rows,
                       "fits"))
    study = (f"The last row is the published study's (its line estimator; docs/method.md lists what its numbers "
             f"imply). " if args.study_K is not None else "")
    parts.append(f"<p>{study}&ldquo;Resolved from 0&rdquo;: whether the interval excludes K = 0 (no spin "
                 "effect).</p>")

if summary.get("oblique"):
    parts.append('<h2 id="oblique">Oblique impacts: (&alpha;, A)</h2>')
    rows = [[num(o["abs_b"], "{:g}"), num(o["delta_deg"], "{:g}"), num(o["alpha_geom"], "{:.4f}"), o["n_points"],
             f"{num(o['free']['alpha'], '{:.3f}')}, {num(o['free']['A'], '{:.3f}')}",
             num(o["free"]["chi2"], "{:.3g}"),
             f"{num(o['constrained']['alpha'], '{:.3f}')}, {num(o['constrained']['A'], '{:.3f}')}",
             num(o["constrained"]["chi2"], "{:.3g}")] for o in summary["oblique"]]
    parts.append(table(["|b|", "&delta;", "&alpha;<sub>geom</sub>", "points", "free (&alpha;, A)", "&chi;&sup2;",
                        "constrained (&alpha;, A)", "&chi;&sup2;"], rows, "fits"))

if summary.get("warnings"):
    parts.append('<h2 id="warnings">Warnings</h2><ul>' +
                 "".join(f"<li>{esc(str(w))}</li>" for w in summary["warnings"]) + "</ul>")


def interval(ci):
    return "&ndash;" if not ci else f"[{ci[0]:+.3g}, {ci[1]:+.3g}]"


def signed(x):
    return "&ndash;" if x is None else f"{x:+.3g}"


# A paired comparison against another campaign or setting (rubble compare), when asked for.
if args.compare:
    with open(args.compare) as f:
        cmp = json.load(f)

    def side(s):
        sel = " ".join(f"{k}={json.dumps(v)}" for k, v in s["selection"].items())
        return f"<code>{esc(s['campaign'])}</code> {esc(sel)} ({s['n_runs']} runs)"

    parts.append('<h2 id="compare">Paired comparison</h2>')
    parts.append(f"<p>A: {side(cmp['a'])}; B: {side(cmp['b'])}. Differences are B &minus; A; 95% intervals from a "
                 f"paired bootstrap ({cmp['bootstrap']['resamples']} resamples of {esc(cmp['bootstrap']['unit'])}).</p>")
    if cmp["differs"]:
        parts.append("<p>They differ in " + ", ".join(
            f"<code>{esc(k)}</code> {esc(json.dumps(v[0]))} &rarr; {esc(json.dumps(v[1]))}"
            for k, v in cmp["differs"].items()) + ".</p>")
    rows = [[num(p["b"], "{:g}"), num(p["delta_deg"], "{:g}"), period(p.get("P_spin_h")), num(p["v_imp_mps"], "{:g}"),
             p["n_pairs"], num(p["M_LR_over_M_tot_a"]), num(p["M_LR_over_M_tot_b"]), signed(p["dM_LR_over_M_tot"]),
             num(p["sd"])] for p in cmp["points"]]
    parts.append(table(["b", "&delta;", "spin", "v (m/s)", "pairs", "M_LR/M_tot A", "B", "&Delta;", "sd of pairs"],
                       rows, "fits"))
    rows = [[num(g["b"], "{:g}"), num(g["delta_deg"], "{:g}"), period(g.get("P_spin_h")), g["n_pairs"],
             num(g["dqstar_vline"]["a"]), num(g["dqstar_vline"]["b"]),
             signed(g["dqstar_vline"]["value"]) + " " + interval(g["dqstar_vline"]["ci95"]),
             signed(g["dqstar_law"]["value"]) + " " + interval(g["dqstar_law"]["ci95"])] for g in cmp["groups"]]
    parts.append(table(["b", "&delta;", "spin", "pairs", "Q* line A", "Q* line B", "&Delta;Q* line [95%]",
                        "&Delta;Q* law [95%]"], rows, "fits"))
    rows = [[name, num(cmp[key]["a"]), num(cmp[key]["b"]), signed(cmp[key]["value"]) + " " + interval(cmp[key]["ci95"])]
            for name, key in (("K (line)", "dK_vline"), ("K (law)", "dK_law"), ("c* (line)", "dcstar_vline"),
                              ("c* (law)", "dcstar_law"))]
    parts.append(table(["", "A", "B", "B &minus; A [95%]"], rows, "fits"))
    if cmp["unpaired"]:
        parts.append(f"<p class='note'>{len(cmp['unpaired'])} run(s) without a partner: " + ", ".join(
            f"{u['side'].upper()} {esc(u['case_id'])}" for u in cmp["unpaired"]) + "</p>")
    png = os.path.join(os.path.dirname(os.path.abspath(args.compare)), "compare.png")
    if os.path.exists(png):
        with open(png, "rb") as f:
            data = base64.b64encode(f.read()).decode()
        parts.append(f'<figure><img class="figure" alt="compare" src="data:image/png;base64,{data}">'
                     "<figcaption>compare.png</figcaption></figure>")

# Figures, embedded as data: URIs so the page is one file.
parts.append('<h2 id="figures">Figures</h2>')
for fig in summary.get("figures", []):
    if not fig.get("written"):
        parts.append(f"<p class='note'>{esc(fig['kind'])}: not drawn ({esc(fig.get('note', ''))})</p>")
        continue
    with open(os.path.join(analysis_dir, fig["png"]), "rb") as f:
        data = base64.b64encode(f.read()).decode()
    parts.append(f'<figure><img class="figure" alt="{esc(fig["kind"])}" src="data:image/png;base64,{data}">'
                 f'<figcaption>{esc(fig["png"])} (data: {esc(fig["csv"])})</figcaption></figure>')

# Runs: state, cost, outcome, and where they ran (the last attempt).
parts.append('<h2 id="runs">Runs</h2>')
q = """SELECT c.case_id, c.b, c.delta_deg, c.P_spin_h, c.v_imp_mps, c.N_t, c.state, c.attempts,
  c.cost_particle_steps, r.M_LR_over_M_tot, r.solve_wall_s, r.rubble_version, r.stop_reason,
  a.host, a.backend, a.wall_s, a.cpu_user_s, a.peak_rss_kb, a.status AS last_status, a.error
FROM cases c JOIN campaign_cases cc ON cc.case_id = c.case_id JOIN campaigns g ON g.campaign_id = cc.campaign_id
LEFT JOIN results r ON r.case_id = c.case_id
LEFT JOIN attempts a ON a.attempt_id = (SELECT MAX(attempt_id) FROM attempts WHERE case_id = c.case_id)
WHERE g.name = ? ORDER BY c.b, c.delta_deg, c.P_spin_h IS NULL, c.P_spin_h, c.v_imp_mps"""
rows = []
states = {}
for r in con.execute(q, (args.campaign,)):
    states[r["state"]] = states.get(r["state"], 0) + 1
    rows.append([f"<code>{esc(r['case_id'])}</code>", num(r["b"], "{:g}"), num(r["delta_deg"], "{:g}"),
                 period(r["P_spin_h"]), num(r["v_imp_mps"], "{:g}"), num(r["N_t"], "{}"),
                 f'<span class="state {esc(r["state"])}">{esc(r["state"])}</span>', r["attempts"],
                 num(r["cost_particle_steps"], "{:.3g}"), num(r["M_LR_over_M_tot"], "{:.4f}"),
                 num(r["wall_s"], "{:.1f}"), num(r["cpu_user_s"], "{:.1f}"),
                 num(r["peak_rss_kb"] / 1024 if r["peak_rss_kb"] else None, "{:.0f}"),
                 esc(r["host"] or ""), esc(r["rubble_version"] or ""),
                 esc((r["error"] or "")[:120])])
parts.append("<p>" + ", ".join(f"{n} {esc(s)}" for s, n in sorted(states.items())) + "</p>")
parts.append(table(["case", "b", "&delta;", "spin", "v (m/s)", "N_t", "state", "attempts", "cost (particle-steps)",
                    "M_LR/M_tot", "wall (s)", "CPU (s)", "peak RSS (MiB)", "host", "code", "last error"], rows,
                   "runs"))

parts.append('<h2 id="campaign">Campaign file</h2>')
parts.append(f"<pre>{esc(camp['yaml_text'] or '(imported: no campaign file)')}</pre>")

page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>rubble report: {esc(args.campaign)}</title>
<style>
body {{ font-family: sans-serif; margin: 1.5em auto; max-width: 1200px; color: #222; }}
table {{ border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 0.85em; }}
th, td {{ border: 1px solid #ccc; padding: 0.2em 0.5em; text-align: right; }}
th {{ background: #eee; }}
table.meta td {{ text-align: left; }}
table.runs td:nth-last-child(-n+3) {{ text-align: left; }}
figure {{ display: inline-block; margin: 0.5em; }}
img.figure {{ max-width: 560px; border: 1px solid #ddd; }}
figcaption {{ font-size: 0.8em; color: #555; }}
pre {{ background: #f6f6f6; padding: 0.8em; overflow-x: auto; }}
.state.done {{ color: #070; }} .state.failed {{ color: #b00; font-weight: bold; }}
.note {{ color: #a50; }}
.se {{ color: #888; font-size: 0.85em; }}
</style>
<script>
// For headless checks (tests/python/test_report.py): errors and loaded images end up as attributes of the body.
window.rubbleErrors = 0;
window.addEventListener("error", function () {{ window.rubbleErrors += 1; }}, true);
window.addEventListener("load", function () {{
  var imgs = document.querySelectorAll("img.figure"), ok = 0;
  for (var i = 0; i < imgs.length; i++) if (imgs[i].complete && imgs[i].naturalWidth > 0) ok += 1;
  document.body.setAttribute("data-images", String(imgs.length));
  document.body.setAttribute("data-images-loaded", String(ok));
  document.body.setAttribute("data-tables", String(document.querySelectorAll("table").length));
  document.body.setAttribute("data-errors", String(window.rubbleErrors));
}});
</script></head>
<body>
{chr(10).join(parts)}
</body></html>
"""
fd, tmp = tempfile.mkstemp(dir=os.path.dirname(os.path.abspath(args.out)), suffix=".html")
with os.fdopen(fd, "w") as f:
    f.write(page)
os.chmod(tmp, 0o644)  # mkstemp makes it private
os.replace(tmp, args.out)
print(f"report_html.py: {args.out} ({len(page) // 1024} KiB)")
