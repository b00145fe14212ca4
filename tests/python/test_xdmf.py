"""The XDMF sidecars of final.h5 and snapshots.h5, read by meshio, agree with the HDF5 data read by h5py."""
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
from common import CASE, main, need_module  # noqa: E402

need_module("meshio")
need_module("h5py")
import h5py  # noqa: E402
import meshio  # noqa: E402
import numpy as np  # noqa: E402


def test_final():
    mesh = meshio.read(os.path.join(CASE, "final.xdmf"))
    with h5py.File(os.path.join(CASE, "final.h5"), "r") as h5:
        assert np.array_equal(mesh.points, h5["position"][()])
        assert np.array_equal(mesh.point_data["mass_kg"], h5["mass"][()])
        assert np.array_equal(mesh.point_data["velocity_mps"], h5["velocity"][()])
        assert np.array_equal(mesh.point_data["in_LR"], h5["in_LR"][()])
        assert np.array_equal(mesh.point_data["fragment"], h5["fragment"][()])
        n = h5["position"].shape[0]
    assert mesh.cells[0].type == "vertex" and len(mesh.cells[0].data) == n


def test_series():
    with meshio.xdmf.TimeSeriesReader(os.path.join(CASE, "snapshots.xdmf")) as reader, \
            h5py.File(os.path.join(CASE, "snapshots.h5"), "r") as h5:
        points, cells = reader.read_points_cells()
        count = int(h5.attrs["count"])
        assert reader.num_steps == count >= 6
        assert np.array_equal(points, h5["snapshot_000001/position"][()])
        for k in (0, count // 2, count - 1):
            t, data, _ = reader.read_data(k)
            g = h5[f"snapshot_{k + 1:06d}"]
            assert t == g.attrs["time_s"], (t, g.attrs["time_s"])
            assert np.array_equal(data["position_m"], g["position"][()])
            assert np.array_equal(data["spin_radps"], g["spin"][()])
            assert np.array_equal(data["body"], h5["body"][()])
            assert np.array_equal(data["fragment"], g["fragment"][()])


main([test_final, test_series])
