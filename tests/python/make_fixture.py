"""The fixture of the Python tests: one solved tiny scene with a short snapshot series (8 frames) (FIX/case), and a
results database (FIX/runs.sqlite) holding the three-case campaign tiny2, the eight-case tinyhist (with outcome
histories) and the imported published-style table as campaign pub. A few seconds."""
import os
import shutil
import sys

sys.path.insert(0, os.path.dirname(__file__))
from common import CASE, DB, FIX, SRC, run  # noqa: E402

shutil.rmtree(CASE, ignore_errors=True)
for f in (DB, DB + "-wal", DB + "-shm"):
    if os.path.exists(f):
        os.remove(f)
shutil.rmtree(os.path.join(FIX, "runs.cases"), ignore_errors=True)
os.makedirs(FIX, exist_ok=True)
run("solve", os.path.join(SRC, "campaigns/scenes/tiny.yaml"), "--set", "N_t=100", "--set", "N_p=10",
    "--set", "snapshot_frames=8", "--threads", "1", "--quiet", "--out", CASE)
run("run", os.path.join(SRC, "tests/python/data/tiny2.yaml"), "--db", DB, "--jobs", "2")
run("run", os.path.join(SRC, "tests/python/data/tiny2u.yaml"), "--db", DB, "--jobs", "2")
run("run", os.path.join(SRC, "tests/python/data/tinyhist.yaml"), "--db", DB, "--jobs", "2")
table = os.path.join(SRC, "tests/analysis/data/published_style.csv")
run("import", table, "--db", DB, "--campaign", "pub")
print("fixture ready:", FIX)
