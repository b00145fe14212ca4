"""`rubble show` on the fixture case: mass-loss map, provenance curves, one frame per snapshot, an MP4 with every
frame (ffmpeg). Skipped (77) only when ffmpeg is not installed, after the pictures were checked."""
import csv
import glob
import json
import os
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(__file__))
from common import tmpdir, CASE, SKIP, main, need_module, run  # noqa: E402

need_module("h5py")
need_module("matplotlib")
OUT = tmpdir("rubble-show-")


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", path
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")


def test_show():
    p = run("show", CASE, "--out", OUT, "--color", "longitude")
    for name in ("massloss_map.png", "provenance.png", "frame_0000.png"):
        w, h = png_size(os.path.join(OUT, name))
        assert w > 500 and h > 300, (name, w, h)
    with open(os.path.join(CASE, "result.json")) as f:
        result = json.load(f)
    frames = sorted(glob.glob(os.path.join(OUT, "frame_*.png")))
    import h5py

    with h5py.File(os.path.join(CASE, "snapshots.h5"), "r") as h5:
        assert len(frames) == int(h5.attrs["count"]), (len(frames), p.stdout)
    # The fragments' mass distribution: one row per fragment (n_fragments of them), the first the LR, masses
    # falling, summing to M_tot.
    assert png_size(os.path.join(OUT, "mass_distribution.png"))[0] > 300
    with open(os.path.join(OUT, "mass_distribution.csv")) as f:
        dist = list(csv.DictReader(f))
    out = result["outcome"]
    assert len(dist) == out["n_fragments"], (len(dist), out["n_fragments"])
    assert abs(float(dist[0]["mass_kg"]) - out["M_LR_kg"]) <= 1e-6 * out["M_LR_kg"]
    masses = [float(r["mass_kg"]) for r in dist]
    assert masses == sorted(masses, reverse=True)
    assert abs(sum(masses) - out["M_tot_kg"]) <= 1e-9 * out["M_tot_kg"]
    # The map's data: one row per target particle; the retained mass is the outcome's target mass in the LR.
    with open(os.path.join(OUT, "massloss.csv")) as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == result["bodies"]["N_t"]
    held = sum(float(r["mass_kg"]) for r in rows if r["in_LR"] == "1")
    prov = result["outcome"]["provenance"]
    assert abs(held - sum(prov["lon_mass_in_LR_kg"])) <= 1e-9 * held
    # Per longitude bin too: the map and the provenance curves tell the same story.
    edges = prov["lon_bin_edges_deg"]
    for k in range(len(edges) - 1):
        m = sum(float(r["mass_kg"]) for r in rows if r["in_LR"] == "1" and
                edges[k] <= float(r["lon_deg"]) < edges[k + 1])
        assert abs(m - prov["lon_mass_in_LR_kg"][k]) <= 1e-6 * max(1.0, m), (k, m, prov["lon_mass_in_LR_kg"][k])
    assert any(r["surface"] == "1" for r in rows) and any(r["surface"] == "0" for r in rows)


def test_movie():
    if not shutil.which("ffmpeg"):
        print("skip: ffmpeg not installed (Debian package ffmpeg): frames only")
        sys.exit(SKIP)
    movie = os.path.join(OUT, "movie.mp4")
    assert os.path.getsize(movie) > 1000
    probe = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries",
                            "stream=nb_read_frames,codec_name", "-of", "json", movie],
                           capture_output=True, text=True, check=True)
    stream = json.loads(probe.stdout)["streams"][0]
    assert int(stream["nb_read_frames"]) == len(glob.glob(os.path.join(OUT, "frame_*.png"))), stream
    assert stream["codec_name"] == "h264"


def test_case_from_db():
    # --db DB --case ID finds the case folder; a case without snapshots (tiny2 has snapshot_frames 0) still
    # gets its map and curves, the original positions then coming from the pile.
    from common import DB
    import sqlite3

    case_id = sqlite3.connect(DB).execute("SELECT case_id FROM results WHERE case_id NOT LIKE 'import%' "
                                          "LIMIT 1").fetchone()[0]
    out = tmpdir("rubble-show-db-")
    run("show", "--db", DB, "--case", case_id, "--out", out, "--no-movie", "--max-frames", "3")
    assert os.path.exists(os.path.join(out, "massloss_map.png")) and not glob.glob(os.path.join(out, "frame_*"))
    with open(os.path.join(out, "massloss.csv")) as f:
        assert sum(1 for _ in f) == 1 + 50
    # An id the database does not hold, or a path posing as one (another database's case folder): bad input,
    # looked up, not followed; CASE_DIR together with --db/--case is refused instead of one being ignored.
    bad = run("show", "--db", DB, "--case", "0000000000000000", check=False)
    assert bad.returncode == 2 and "--case 0000000000000000: no such case in" in bad.stderr, bad.stderr
    path = run("show", "--db", DB, "--case", "../other.cases/" + case_id, check=False)
    assert path.returncode == 2 and "no such case" in path.stderr, path.stderr
    both = run("show", os.path.dirname(DB), "--db", DB, "--case", case_id, check=False)
    assert both.returncode == 2 and "not both" in both.stderr, both.stderr


main([test_show, test_case_from_db, test_movie])
