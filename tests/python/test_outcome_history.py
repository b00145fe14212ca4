"""scripts/outcome_history.py: the time lookup, the line estimator's Q* and K against closed forms, on
synthetic histories, and K at the end against `rubble analyze` on the fixture's tinyhist runs."""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
from common import SRC, main  # noqa: E402

sys.path.insert(0, os.path.join(SRC, "scripts"))
import outcome_history as oh  # noqa: E402


def history(values, times=(1.0, 2.0, 3.0)):
    return {"t_tdyn": list(times), "M_LR_over_M_tot": list(values)}


def test_value_at_takes_the_last_record_not_after_t():
    h = history([0.6, 0.55, 0.5])
    assert oh.value_at(h, 0.5) is None
    assert oh.value_at(h, 1.0) == 0.6
    assert oh.value_at(h, 2.9) == 0.55
    assert oh.value_at(h, 8.0) == 0.5


def test_line_qstar_crosses_one_half():
    # M = 1.3 - 0.1 v crosses 0.5 at v* = 8: Q* = 0.5 mu 64 / M_tot.
    q = oh.line_qstar([(6.0, 0.7), (10.0, 0.3)], mu=2.0, m_tot=4.0)
    assert abs(q - 0.5 * 2.0 * 64.0 / 4.0) < 1e-12


def test_k_matches_the_closed_form():
    # No spin crosses 0.5 at v* = 10, the spinning group at 9: K = (1 - 81/100) / w2.
    mu, m_tot, w2 = 1.0, 1.0, 0.6
    groups = {}
    for r in range(3):
        groups.setdefault((1000, 9.0, math.inf), {})[r] = history([0.55] * 3)
        groups.setdefault((1000, 11.0, math.inf), {})[r] = history([0.45] * 3)
        groups.setdefault((1000, 9.0, 3.0), {})[r] = history([0.5] * 3)
        groups.setdefault((1000, 11.0, 3.0), {})[r] = history([0.4] * 3)
    bodies = {"mu": mu, "m_tot": m_tot, "w2": {(1000, 3.0): w2}}
    k = oh.k_at(groups, bodies, 1000, 3.0, [0, 1, 2], 3.0)
    assert abs(k - (1.0 - 81.0 / 100.0) / w2) < 1e-12


def test_k_at_the_end_equals_rubble_analyze():
    # The fixture's tinyhist campaign (real runs; each history ends with the final outcome): the script's K at
    # a time past every run's end is the study's line K that `rubble analyze` fits to the same outcomes.
    import json
    import tempfile

    from common import DB, run

    runs, bodies = oh.load(DB, "tinyhist")
    assert len(runs) == 8, len(runs)
    groups = oh.groups_of(runs)
    k = oh.k_at(groups, bodies, 50, 3.0, [0, 1], 1e9)
    with tempfile.TemporaryDirectory() as out:
        run("analyze", "--db", DB, "--campaign", "tinyhist", "--out", out)
        summary = json.load(open(os.path.join(out, "summary.json")))
    expected = summary["spin"]["K_vline"]["value"]
    assert math.isfinite(k) and abs(k - expected) <= 1e-9 * max(1.0, abs(expected)), (k, expected)


if __name__ == "__main__":
    main([test_value_at_takes_the_last_record_not_after_t, test_line_qstar_crosses_one_half,
          test_k_matches_the_closed_form, test_k_at_the_end_equals_rubble_analyze])
