"""scripts/provenance_spin.py on a hand-made database: the pairing by pile and the relative change per bin.
Two piles at one speed, two longitude bins; the spin keeps 0.6 and 0.9 of what no spin keeps in bin 0 (mean
-0.25, standard error 0.15), and 1.5 and 1.1 in bin 1 (+0.30, 0.20). A third, unpaired pile must be ignored."""
import os
import sqlite3
import subprocess
import sys
import tempfile

here = os.path.dirname(os.path.abspath(__file__))
script = os.path.join(here, "..", "..", "scripts", "provenance_spin.py")

with tempfile.TemporaryDirectory() as tmp:
    db = os.path.join(tmp, "t.sqlite")
    con = sqlite3.connect(db)
    # The two relations the script reads, as docs/database.md describes them (a table stands in for the view).
    con.execute("CREATE TABLE campaign_results (campaign TEXT, case_id TEXT, scene_v_imp_mps REAL, "
                "scene_P_spin_h TEXT, scene_replica INTEGER)")
    con.execute("CREATE TABLE provenance (case_id TEXT, kind TEXT, bin INTEGER, lo_deg REAL, hi_deg REAL, "
                "mass_kg REAL, mass_in_LR_kg REAL)")
    still = {0: (0.5, 0.2), 1: (0.4, 0.5), 2: (0.9, 0.9)}  # replica: (f bin 0, f bin 1) without spin
    ratio = {0: (0.6, 1.5), 1: (0.9, 1.1)}                # spun / still, replicas 0 and 1 only
    for rep, f in still.items():
        cases = [("inf", f)] + ([("3.0", tuple(a * r for a, r in zip(f, ratio[rep])))] if rep in ratio else [])
        for P, fs in cases:
            cid = f"c{rep}{P}"
            con.execute("INSERT INTO campaign_results VALUES ('x', ?, 9.0, ?, ?)", (cid, P, rep))
            for b, fb in enumerate(fs):
                con.execute("INSERT INTO provenance VALUES (?, 'lon', ?, ?, ?, 100.0, ?)",
                            (cid, b, -180.0 + 30 * b, -150.0 + 30 * b, 100.0 * fb))
    con.commit()
    con.close()
    out = subprocess.run([sys.executable, script, "--db", db, "--campaign", "x"], capture_output=True, text=True,
                         check=True).stdout
    print(out)
    assert "2 pile pairs" in out, out
    assert "| -180 .. -150 | 0.450 | 0.330 | -0.25 +- 0.15 (n 2) |" in out, out
    assert "| -150 .. -120 | 0.350 | 0.425 | +0.30 +- 0.20 (n 2) |" in out, out
print("ok")
