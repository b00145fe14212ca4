"""`rubble compare` on the fixture's real runs: two settings of one campaign (tiny2: eps_n 0.8 at 8 and 9 m/s,
eps_n 0.5 at 9 m/s) pair at 9 m/s and name the 8 m/s run as unpaired; two campaigns (tiny2u against tiny2's
eps_n 0.8 runs: the same case ids) differ by nothing; usage errors exit 2 with the reason; `rubble report
--compare-with` carries the section."""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
from common import DB, main, run, tmpdir  # noqa: E402


def test_two_settings_of_one_campaign():
    out = tmpdir("rubble-compare-")
    p = run("compare", "--db", DB, "--campaign", "tiny2", "--a", "eps_n=0.8", "--b", "eps_n=0.5", "--out", out,
            "--resamples", "200")
    j = json.load(open(os.path.join(out, "compare.json")))
    assert j["differs"] == {"eps_n": [0.8, 0.5]}, j["differs"]
    assert [(pt["v_imp_mps"], pt["n_pairs"]) for pt in j["points"]] == [(9.0, 1)], j["points"]
    pt = j["points"][0]
    assert abs(pt["dM_LR_over_M_tot"] - (pt["M_LR_over_M_tot_b"] - pt["M_LR_over_M_tot_a"])) < 1e-12
    assert pt["sd"] is None  # one pair: no spread
    assert [(u["side"], u["v_imp_mps"]) for u in j["unpaired"]] == [("a", 8.0)], j["unpaired"]
    assert "dqstar_vline" in j["groups"][0] and "ci95" in j["dK_vline"]
    assert "A only" in p.stdout and os.path.getsize(os.path.join(out, "compare.md")) > 0


def test_two_campaigns_same_runs_differ_by_nothing():
    out = tmpdir("rubble-compare-")
    run("compare", "--db", DB, "--campaign", "tiny2u", "--campaign", "tiny2", "--b", "eps_n=0.8", "--out", out,
        "--resamples", "200")
    j = json.load(open(os.path.join(out, "compare.json")))
    assert j["differs"] == {} and not j["unpaired"], j
    assert all(pt["dM_LR_over_M_tot"] == 0 for pt in j["points"]) and len(j["points"]) == 2
    assert any("do not differ" in w for w in j["warnings"])


def test_usage_errors_name_the_reason():
    out = tmpdir("rubble-compare-")
    cases = [
        (["--campaign", "tiny2"], "choose two of its settings"),
        (["--campaign", "tiny2", "--campaign", "tiny2u"], "mixes settings: eps_n"),
        (["--campaign", "nosuch", "--campaign", "tiny2u"], "no campaign 'nosuch'"),
        (["--campaign", "tiny2", "--a", "eps_n=0.8", "--b", "epsn=0.5"], "has scene key 'epsn'"),
        (["--campaign", "tiny2", "--a", "eps_n", "--b", "eps_n=0.5"], "expected KEY=VALUE"),
        # values are read by the scene's parser (its message), and one that no case has lists those there are
        (["--campaign", "tiny2", "--a", "eps_n=0.8", "--b", "eps_n=abc"], "--b eps_n=abc: key 'eps_n'"),
        (["--campaign", "tiny2", "--a", "eps_n=0.8", "--b", "eps_n=1.5"], "--b eps_n=1.5: key 'eps_n'"),
        (["--campaign", "tiny2", "--a", "eps_n=0.8", "--b", "eps_n=0.3"], "the values there are eps_n: 0.5, 0.8"),
        (["--campaign", "tiny2", "--a", "eps_n=0.8", "--b", "size_dist=gaussian"], "kind must be one of"),
        (["--campaign", "tiny2", "--a", "eps_n=0.8", "--b", "eps_n=0.5", "--b", "eps_n=0.3"],
         "--b: key 'eps_n' given twice (eps_n=0.5, eps_n=0.3)"),
    ]
    for args, needle in cases:
        p = run("compare", "--db", DB, *args, "--out", out, check=False)
        assert p.returncode == 2, (args, p.returncode, p.stderr)
        assert needle in p.stderr, (args, p.stderr)
    # a 100 kB value is echoed in part, as the scene's own messages do
    p = run("compare", "--db", DB, "--campaign", "tiny2", "--a", "eps_n=0.8", "--b", "size_dist=" + "x" * 100000,
            "--out", out, check=False)
    assert p.returncode == 2 and len(p.stderr) < 2000, (p.returncode, len(p.stderr))
    assert "--set" not in p.stderr, p.stderr  # the option the user gave is named, not --set
    p = run("compare", "--db", DB, "--campaign", "tiny2", "--a", "eps_n=0.8", "--b", "eps_n=0." + "1" * 50000,
            "--out", out, check=False)
    assert p.returncode == 2 and len(p.stderr) < 2000, (p.returncode, len(p.stderr))


def test_report_has_the_comparison():
    out = tmpdir("rubble-report-compare-")
    html = os.path.join(out, "report.html")
    run("report", "--db", DB, "--campaign", "tiny2u", "--compare-with", "tiny2u", "--out", out)
    text = open(html).read()
    assert "Paired comparison" in text and "B &minus; A" in text
    p = run("report", "--db", DB, "--campaign", "tiny2u", "--compare-with", "nosuch", "--out", out, check=False)
    assert p.returncode == 2 and "no campaign 'nosuch'" in p.stderr, p.stderr


main([test_two_settings_of_one_campaign, test_two_campaigns_same_runs_differ_by_nothing,
      test_usage_errors_name_the_reason, test_report_has_the_comparison])
