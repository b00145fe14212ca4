"""`rubble report` of the fixture's tiny2u campaign (two real runs of one physics setting) renders in a real browser: headless
Chromium loads the page without errors, every embedded figure decodes, the tables are there, and the screenshot
is not blank; the fit tables print the replica-bootstrap intervals. Skipped (77) only without chromium."""
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.dirname(__file__))
from common import tmpdir, DB, SRC, main, need_binary, run  # noqa: E402

OUT = tmpdir("rubble-report-")
HTML = os.path.join(OUT, "report.html")


def chromium(*args):
    exe = need_binary("chromium")
    profile = tmpdir("rubble-chromium-")
    cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
           "--disable-background-networking", "--disable-component-update", "--disable-sync",
           "--user-data-dir=" + profile, "--virtual-time-budget=5000", *args, "file://" + HTML]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


def test_report_written():
    p = run("report", "--db", DB, "--campaign", "tiny2u", "--out", OUT)
    assert os.path.getsize(HTML) > 20_000, p.stdout
    text = open(HTML).read()
    assert "http://" not in text.replace("http://www.w3.org", "") and 'src="data:image/png;base64,' in text
    for needle in ("Q*<sub>RD</sub> per group", "Runs", "Campaign file", "name: tiny2u", "physics version"):
        assert needle in text, needle
    # The study's K and c* beside this campaign's (rubble report passes kPublished's).
    assert re.search(r'<tr><td><span class="study">Ballouz et al\. 2014[^<]*</span></td><td>0\.3814</td>'
                     r'(<td>&ndash;</td>){3}<td>4\.83</td></tr>', text), text.split('id="spin"')[-1][:2000]


def test_intervals_and_settings():
    # The page prints the replica-bootstrap intervals (not only the regression's standard error) and says
    # whether K is resolved from 0; the settings table lists the shared scene keys. A summary with intervals,
    # made from the fixture's by adding them (its two runs have no replicas).
    import json
    summary_path = next(os.path.join(d, f) for d, _, fs in os.walk(OUT) for f in fs if f == "summary.json")
    summary = json.load(open(summary_path))
    summary["spin"] = {"K_vline": {"value": 0.1771, "stderr": 0.0404, "ci95": [-0.03, 0.35], "n_groups": 2},
                       "K_law": {"value": 0.30, "stderr": 0.02, "ci95": [0.21, 0.39], "n_groups": 2},
                       "cstar_vline": {"value": 5.0, "stderr": 1.0, "ci95": [3.1, 9.9]},
                       "cstar_law": {"value": 4.0, "stderr": 0.5, "ci95": None}}
    for g in summary.get("groups", []):
        g["qstar_vline"] = {"value": 2.772, "stderr": 0.05137, "ci95": [2.59, 2.975]}
    summary["bootstrap"] = {"resamples": 2000, "unit": "replicas"}
    summary["figures"] = []  # they live beside the real summary
    fake = os.path.join(OUT, "with_ci", "summary.json")
    os.makedirs(os.path.dirname(fake), exist_ok=True)
    json.dump(summary, open(fake, "w"))
    page = os.path.join(OUT, "with_ci.html")
    script = os.path.join(SRC, "analysis/plots/report_html.py")
    subprocess.run([sys.executable, script, fake, page, "--db", DB, "--campaign", "tiny2u"], check=True)
    text = open(page).read()
    assert "0.1771 [-0.03, 0.35]" in text and "2.772 [2.59, 2.975]" in text, text[:3000]
    rows = re.findall(r"<tr><td>(line \(study\)|universal law)</td><td>[^<]*(?:<span[^>]*>[^<]*</span>)?</td>"
                      r"<td>(yes|no)</td>", text)
    assert rows == [("line (study)", "no"), ("universal law", "yes")], rows
    assert "4 [" not in text.split("universal law")[1].split("</tr>")[0]  # no interval, none printed
    assert '<h2 id="settings">Settings</h2>' in text and "<code>N_t</code>" in text


def test_browser():
    # One Chromium run: the DOM after the load event, and a screenshot.
    png = os.path.join(OUT, "report.png")
    p = chromium("--dump-dom", "--screenshot=" + png, "--window-size=1280,2400", "--hide-scrollbars")
    bodies = re.findall(r"<body([^>]*)>", p.stdout)
    assert bodies, (p.stdout[:500], p.stderr[-2000:])
    attrs = dict(re.findall(r'data-([a-z-]+)="(\d+)"', bodies[-1]))
    assert attrs.get("errors") == "0", attrs
    # outcomes, provenance, universal_law (no oblique groups: no rescaled figure)
    assert int(attrs["images"]) >= 3 and attrs["images"] == attrs["images-loaded"], attrs
    assert int(attrs["tables"]) >= 4, attrs
    assert p.stdout.count('<span class="state done">done</span>') == 2  # the campaign's runs
    # The study's K in the rendered page, beside this campaign's.
    study = re.search(r'<span class="study">Ballouz[^<]*</span></td><td>([^<]*)</td>', p.stdout)
    assert study and study.group(1) == "0.3814", p.stdout.split('id="spin"')[-1][:2000]
    assert os.path.exists(png), p.stderr[-2000:]
    import matplotlib.image as mpimg
    import numpy as np

    img = mpimg.imread(png)
    assert img.shape[0] >= 2000 and img.shape[1] >= 1200, img.shape
    # Not blank: many distinct colours (text, tables, figures), a good share of non-white pixels.
    rgb = (img[..., :3] * 255).astype(np.uint8).reshape(-1, 3)
    assert len(np.unique(rgb[::7], axis=0)) > 200
    dark = (rgb.min(axis=1) < 200).mean()
    assert dark > 0.03, dark


def test_missing_matplotlib_is_named():
    # An interpreter without matplotlib (here: one that fails every script) is reported with the fix.
    fake = os.path.join(OUT, "nopython")
    with open(fake, "w") as f:
        f.write("#!/bin/sh\nexit 1\n")
    os.chmod(fake, 0o755)
    p = run("analyze", "--db", DB, "--campaign", "tiny2u", "--out", os.path.join(OUT, "nompl"), check=False,
            env={"RUBBLE_PYTHON": fake})
    assert p.returncode == 3, p.stdout + p.stderr
    assert "cannot import matplotlib" in p.stdout and "install python3-matplotlib" in p.stdout, p.stdout


main([test_report_written, test_intervals_and_settings, test_browser, test_missing_matplotlib_is_named])
