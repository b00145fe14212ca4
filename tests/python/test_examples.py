"""examples/figure2_and_table.py runs on a campaign (the imported published-style table, which has the study's
spins) once analysed, and on a solve's folder: Figure 2 drawn, the Q*_RD table and K printed, the snapshots read."""
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from common import CASE, DB, SRC, main, need_module, run  # noqa: E402

for m in ("matplotlib", "pandas", "h5py"):
    need_module(m)


def test_figure2_and_table():
    with tempfile.TemporaryDirectory() as tmp:
        db = os.path.join(tmp, "runs.sqlite")
        shutil.copy(DB, db)  # analyze stores its fits: not into the shared fixture
        example = os.path.join(SRC, "examples", "figure2_and_table.py")
        before = subprocess.run([sys.executable, example, db, "pub", "--out", tmp], capture_output=True, text=True)
        assert before.returncode == 0, before.stderr
        assert "no Q*_RD table" in before.stdout and "rubble analyze" in before.stdout, before.stdout
        run("analyze", "--db", db, "--campaign", "pub", "--out", os.path.join(tmp, "an"))
        p = subprocess.run([sys.executable, example, db, "pub", CASE, "--out", tmp], capture_output=True,
                           text=True)
        assert p.returncode == 0, p.stderr
        assert os.path.getsize(os.path.join(tmp, "figure2.png")) > 0
        assert "qstar_vline" in p.stdout and "K_vline" in p.stdout, p.stdout
        assert "snapshot frames" in p.stdout and "largest remnant" in p.stdout, p.stdout


main([test_figure2_and_table])
