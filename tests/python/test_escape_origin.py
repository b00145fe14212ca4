"""scripts/escape_origin.py: the specific energy against the closed form of two point masses, and the whole
analysis on the fixture's solved tiny case (8 frames): escaped is 1 - M_LR/M_tot of result.json, the first
contact is found, and the fractions keep their bookkeeping (returned <= unbound, lost_bound <= 1 - unbound,
each shell's LR fraction in [0, 1])."""
import importlib.util
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
from common import CASE, SRC, main  # noqa: E402

spec = importlib.util.spec_from_file_location("escape_origin", os.path.join(SRC, "scripts", "escape_origin.py"))
eo = importlib.util.module_from_spec(spec)
spec.loader.exec_module(eo)
import numpy as np  # noqa: E402


def test_energy_closed_form():
    pos = np.array([[0.0, 0.0, 0.0], [100.0, 0.0, 0.0]])
    vel = np.array([[0.0, 1.0, 0.0], [0.0, -0.5, 0.0]])
    mass = np.array([2e9, 4e9])
    e = eo.specific_energy(pos, vel, mass)
    # e_i = v_i^2 / 2 - G m_j / d; relative error from float sums only
    assert math.isclose(e[0], 0.5 - eo.G * 4e9 / 100.0, rel_tol=1e-12), e
    assert math.isclose(e[1], 0.125 - eo.G * 2e9 / 100.0, rel_tol=1e-12), e


def test_fixture_case_bookkeeping():
    vals = eo.analyse(CASE, [0.1, 1.0])
    result = json.load(open(os.path.join(CASE, "result.json")))
    assert vals["escaped"] == 1.0 - result["outcome"]["M_LR_over_M_tot"]
    assert "unbound_0.1" in vals, vals  # the bodies touched within the series
    for dt in ("0.1", "1"):
        u, r, lb = vals[f"unbound_{dt}"], vals[f"returned_{dt}"], vals[f"lost_bound_{dt}"]
        assert 0 <= r <= u <= 1 and 0 <= lb <= 1 - u + 1e-12, vals
        # what is not in the LR at the end = the unbound that did not return + the bound that was lost
        assert math.isclose(vals["escaped"], u - r + lb, abs_tol=1e-9), vals
    shells = [v for k, v in vals.items() if k.startswith("shell_") and math.isfinite(v)]
    assert shells and all(0 <= f <= 1 for f in shells), vals


main([test_energy_closed_form, test_fixture_case_bookkeeping])
