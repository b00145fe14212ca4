"""scripts/material_map.py: one setting's spin limits combined from its piles, and the built piles' table (no
solver runs)."""
import json
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from common import SRC, main, need_module  # noqa: E402

need_module("numpy")
need_module("pandas")
sys.path.insert(0, os.path.join(SRC, "scripts"))
import material_map  # noqa: E402


def pile(seed, lo, hi, spreads, settles):
    return {"seed": seed, "phi_lo_deg": lo, "phi_hi_deg": hi, "P_limit_h": [spreads, settles]}


def test_envelope_and_median():
    c = material_map.limits_combine([pile(1, 5.0, 11.0, 4.0, 5.0), pile(2, 8.0, 10.0, 3.5, 4.0),
                                     pile(3, 6.0, 16.0, 3.0, 3.5)])
    assert c["phi_lo_deg"] == 5.0 and c["phi_hi_deg"] == 16.0  # the lowest and highest bounds
    assert c["phi_mid_deg"] == 9.0  # midpoints 8, 9, 11
    assert c["P_limit_h"] == [3.0, 5.0]  # the fastest spreading period, the slowest settling one
    assert [p["seed"] for p in c["piles"]] == [1, 2, 3]
    even = material_map.limits_combine([pile(1, 5.0, 11.0, 4.0, 5.0), pile(2, 8.0, 10.0, 3.5, 4.0)])
    assert even["phi_mid_deg"] == 8.5


def test_open_brackets_stay_open():
    # A pile that settled at every period tried has no upper bound: the envelope is open above, and the
    # median uses only the piles bracketed on both sides.
    c = material_map.limits_combine([pile(1, 5.0, None, None, 3.0), pile(2, 8.0, 10.0, 3.5, 4.0)])
    assert c["phi_lo_deg"] == 5.0 and c["phi_hi_deg"] is None
    assert c["phi_mid_deg"] == 9.0
    assert c["P_limit_h"] == [None, 4.0]
    nothing = material_map.limits_combine([])
    assert nothing["phi_lo_deg"] is None and nothing["phi_mid_deg"] is None and nothing["piles"] == []


def test_load_reads_every_seed_of_the_setting_only():
    with tempfile.TemporaryDirectory() as d:
        for name, doc in (("mu_s0.2-s2.json", pile(2, 8.0, 10.0, 3.5, 4.0)),
                          ("mu_s0.2-s1.json", pile(1, 5.0, 11.0, 4.0, 5.0)),
                          ("mu_s0.25-s1.json", pile(1, 1.0, 2.0, 9.0, 10.0))):
            with open(os.path.join(d, name), "w") as f:
                json.dump(doc, f)
        c = material_map.limits_load(d, "mu_s0.2")
        assert [p["seed"] for p in c["piles"]] == [1, 2]
        assert c["phi_lo_deg"] == 5.0 and c["phi_hi_deg"] == 11.0


def result(key, phi, scene, grains=None):
    r = {"bodies": {"pile_key_t": key, "R_t_m": 1000.0 + phi, "packing_fraction_t": phi,
                    "density_t_kgm3": 2000.0 * phi / 0.6, "r_particle_m": 10.0}, "scene": {"N_t": 1000, **scene}}
    if grains:
        r["grains"] = {"target": grains}
    return json.dumps(r)


def test_built_piles_one_row_per_pile_family():
    uniform = {"size_dist": {"kind": "uniform", "r_max_over_r_min": 2.0}}
    g = {"r_mean_volume_m": 10.0, "r_max_over_r_min": 2.0, "r_q10_m": 7.0, "r_q50_m": 9.5, "r_q90_m": 12.0}
    rows = [result("a", 0.59, {}), result("a2", 0.59, {}),  # one pile, two runs (two key texts): counted once
            result("b", 0.61, {}),
            result("c", 0.58, {"slip_reset_b": 1.0, "normal_clamp": True, "spring_rotation": False}),
            # the Coulomb run on the study's piles is the study's family
            result("a", 0.59, {"slip_reset_b": 1.0, "normal_clamp": True, "pile_collapse_law": "study"}),
            result("u", 0.60, uniform, g)]
    piles = {r["family"]: r for r in material_map.built_piles(rows)}
    assert set(piles) == {"equal; collapse mu_s 0.5, study law; N_t 1000",
                          "equal; collapse mu_s 0.5, coulomb law; N_t 1000",
                          "uniform, r_max_over_r_min 2; collapse mu_s 0.5, study law; N_t 1000"}
    study = piles["equal; collapse mu_s 0.5, study law; N_t 1000"]
    assert study["piles"] == 2
    assert abs(study["packing_fraction"]["median"] - 0.60) < 1e-12
    assert study["packing_fraction"]["min"] == 0.59 and study["packing_fraction"]["max"] == 0.61
    u = piles["uniform, r_max_over_r_min 2; collapse mu_s 0.5, study law; N_t 1000"]
    assert u["r_q10_over_r_mv"]["median"] == 0.7 and u["r_max_over_r_min"]["median"] == 2.0
    assert "| 2 | 0.600 [0.590, 0.610] |" in material_map.built_piles_markdown(material_map.built_piles(rows))


if __name__ == "__main__":
    main([test_envelope_and_median, test_open_brackets_stay_open, test_load_reads_every_seed_of_the_setting_only,
          test_built_piles_one_row_per_pile_family])
