"""Tests of afpform.output: HDF5 histories (read back with h5py) and VTU frames (read back
with meshio, an independent reader)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
import xml.etree.ElementTree as ET

import h5py
import meshio
import numpy as np
import pytest

from afpform.output import FrameWriter, HistoryWriter, read_pvd
from tests.helpers import ROOT


# ----------------------------------------------------------------------------- meshes
def grid_mesh(nx: int, ny: int):
    """nx*ny quads on the unit square; (points (n,3), conn (e,4))."""
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")

    def nid(a, b):
        return a * (ny + 1) + b

    conn = np.stack([nid(i, j), nid(i + 1, j), nid(i + 1, j + 1), nid(i, j + 1)], -1)
    conn = conn.reshape(-1, 4)
    x, y = np.meshgrid(np.linspace(0, 1, nx + 1), np.linspace(0, 1, ny + 1), indexing="ij")
    pts = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], -1)
    return pts, conn


def mixed_mesh():
    """3x2 quads where one quad (index 2) is a degenerate quad = triangle, plus a triangle
    at the end: cell types quad, quad, tri, quad, quad, quad, tri."""
    pts, conn = grid_mesh(3, 2)
    conn = conn.copy()
    conn[2, 3] = conn[2, 2]
    conn = np.vstack([conn, [[0, 4, 1, 1]]])
    rng = np.random.default_rng(1)
    pts = pts + rng.normal(scale=0.01, size=pts.shape)
    return pts, conn


def cells_from_meshio(m: meshio.Mesh):
    """(connectivity per cell in file order as lists, type per cell)."""
    out, types = [], []
    for block in m.cells:
        for row in block.data:
            out.append(list(row))
            types.append(block.type)
    return out, types


def cell_data_from_meshio(m: meshio.Mesh, name: str) -> np.ndarray:
    """meshio splits cell data by cell block; blocks are consecutive runs of one type in file
    order, so concatenating the blocks restores the original order."""
    return np.concatenate(m.cell_data[name], axis=0)


# ----------------------------------------------------------------------------- VTU
@pytest.mark.parametrize("compress", [False, True])
def test_vtu_round_trip_with_meshio(tmp_path, compress):
    pts0, conn = mixed_mesh()
    n, e = len(pts0), len(conn)
    tri = conn[:, 3] == conn[:, 2]
    assert tri.sum() == 2
    rng = np.random.default_rng(7)
    fw = FrameWriter(tmp_path, "shell", conn, compress=compress)
    written = []
    for k, t in enumerate([0.0, 1.25e-4, 3.0e-3]):
        pts = pts0 + k * 0.1
        pd = {
            "displacement": rng.normal(size=(n, 3)),
            "velocity": rng.normal(size=(n, 3)),
            "temperature": rng.normal(size=n),
        }
        cd = {
            "stress_membrane": rng.normal(size=(e, 3)) * 1e6,
            "thickness": rng.uniform(0.1, 0.2, size=e),
            "part_id": np.arange(e, dtype=np.int32) % 2 + 1,
            "flags": (np.arange(e) % 3).astype(np.int64),
        }
        rel = fw.write(t, pts, pd, cd)
        assert rel == f"frames/shell_{k:05d}.vtu"
        written.append((t, rel, pts, pd, cd))

    for t, rel, pts, pd, cd in written:
        path = tmp_path / rel
        assert path.is_file()
        m = meshio.read(path)
        np.testing.assert_array_equal(m.points, pts)
        assert m.points.dtype == np.float64
        got_conn, got_types = cells_from_meshio(m)
        want_conn = [list(r[:3]) if r[3] == r[2] else list(r) for r in conn]
        want_types = ["triangle" if r[3] == r[2] else "quad" for r in conn]
        assert got_conn == want_conn
        assert got_types == want_types
        assert {b.type for b in m.cells} == {"quad", "triangle"}
        for name, a in pd.items():
            np.testing.assert_array_equal(m.point_data[name], a)
            assert m.point_data[name].dtype == np.float64
        for name, a in cd.items():
            got = cell_data_from_meshio(m, name)
            np.testing.assert_array_equal(got, a)
            assert got.dtype == a.dtype, name
        assert m.field_data["TimeValue"].tolist() == [t]

    # header as promised
    head = (tmp_path / written[0][1]).read_bytes()[:400].decode()
    assert 'type="UnstructuredGrid"' in head and 'version="1.0"' in head
    assert 'header_type="UInt64"' in head
    assert ('compressor="vtkZLibDataCompressor"' in head) == compress
    # no temporary files left behind
    assert not [p for p in (tmp_path / "frames").iterdir() if p.suffix != ".vtu"]
    assert not list(tmp_path.glob(".*"))


def test_vtu_all_triangles_and_bad_input(tmp_path):
    pts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], float)
    fw = FrameWriter(tmp_path, "tri", np.array([[0, 1, 2], [1, 3, 2]]))
    m = meshio.read(tmp_path / fw.write(0.0, pts, {}, {}))
    assert [b.type for b in m.cells] == ["triangle"]
    np.testing.assert_array_equal(m.cells[0].data, [[0, 1, 2], [1, 3, 2]])
    with pytest.raises(ValueError, match="point_data"):
        fw.write(0.0, pts, {"u": np.zeros(3)}, {})
    with pytest.raises(ValueError, match="cell_data"):
        fw.write(0.0, pts, {}, {"s": np.zeros((3, 3))})
    with pytest.raises(ValueError, match="node"):
        fw.write(0.0, pts[:3], {}, {})
    with pytest.raises(ValueError):
        FrameWriter(tmp_path, "bad", np.zeros((3, 5), int))


def test_pvd_series(tmp_path):
    pts, conn = mixed_mesh()
    fw = FrameWriter(tmp_path, "plate", conn)
    times = [0.0, 0.1 + 0.2, 1e-7]  # deliberately awkward floats: must round-trip exactly
    rels = [fw.write(t, pts, {"displacement": np.zeros((len(pts), 3))}, {}) for t in times]
    pvd = tmp_path / "plate.pvd"
    root = ET.parse(pvd).getroot()
    assert root.tag == "VTKFile" and root.get("type") == "Collection"
    ds = root.findall("./Collection/DataSet")
    assert [float(d.get("timestep")) for d in ds] == times
    assert [d.get("file") for d in ds] == rels
    assert read_pvd(pvd) == list(zip(times, rels, strict=True))
    for _, f in read_pvd(pvd):
        assert (tmp_path / f).is_file()
        assert f.startswith("frames/")


def test_big_frame_write_time(tmp_path):
    pts, conn = grid_mesh(300, 300)
    n, e = len(pts), len(conn)
    rng = np.random.default_rng(0)
    pd = {"displacement": rng.normal(size=(n, 3)), "velocity": rng.normal(size=(n, 3))}
    cd = {
        "stress_membrane": rng.normal(size=(e, 3)),
        "moment": rng.normal(size=(e, 3)),
        "strain": rng.normal(size=(e, 3)),
        "thickness": rng.normal(size=e),
        "part_id": np.ones(e, np.int32),
    }
    t0 = time.perf_counter()
    fw = FrameWriter(tmp_path, "big", conn)
    t1 = time.perf_counter()
    rel = fw.write(0.0, pts, pd, cd)
    t2 = time.perf_counter()
    size = (tmp_path / rel).stat().st_size
    print(f"\n300x300 quads ({e} cells, {n} nodes): setup {t1 - t0:.3f} s, "
          f"frame write {t2 - t1:.3f} s, {size / 1e6:.1f} MB")
    assert t2 - t1 < 5.0  # loose: the goal is well under a second
    m = meshio.read(tmp_path / rel)
    assert sum(len(b.data) for b in m.cells) == e


# ----------------------------------------------------------------------------- HDF5
META = {
    "title": "plate forming test",
    "units": {"length": "mm", "time": "ms", "mass": "kg", "force": "kN", "energy": "J"},
    "command_line": "afpform run plate.yaml",
    "deck_text": "title: plate\n" + "# x\n" * 20000,  # > 64 KiB: must be a dataset
    "deck_resolved": "title: plate\nunits: SI\n",
}


def make_writer(path, **kw):
    w = HistoryWriter(path, META, **kw)
    w.add_series("energy/kinetic", units="J", description="kinetic energy")
    w.add_series("energy/internal", units="J")
    w.add_series("dt", units="ms")
    w.add_series("reaction/root/force", ncols=3, units="kN", columns=["x", "y", "z"])
    w.add_series("nodes/tip/displacement", ncols=(2, 3), units="mm", columns=["x", "y", "z"])
    w.add_series("elements/e1/stress", ncols=6, units="GPa")
    return w


def test_hdf5_layout_and_values(tmp_path):
    path = tmp_path / "results.h5"
    with make_writer(path) as w:
        w.append(0.0, {"energy/kinetic": 1.0, "dt": 1e-6,
                       "reaction/root/force": [1.0, 2.0, 3.0],
                       "nodes/tip/displacement": np.arange(6.0).reshape(2, 3)})
        w.append(1e-6, {"energy/internal": 5.0})  # everything else NaN
        w.append(2e-6, {"energy/kinetic": 3.0, "energy/internal": 4.0,
                        "elements/e1/stress": np.arange(6.0)})
        w.add_frame(0.0, "frames/shell_00000.vtu")
        w.add_frame(2e-6, "frames/shell_00001.vtu")
        with pytest.raises(KeyError, match="energy/nope"):
            w.append(3e-6, {"energy/nope": 1.0})
        with pytest.raises(ValueError):
            w.append(3e-6, {"reaction/root/force": [1.0, 2.0]})
        assert w.nrows == 3
        w.write_summary({"status": "completed", "message": "", "steps": 3,
                         "wall_time_s": 0.5, "energy_error": 1e-3})
    assert w.closed
    w.close()  # idempotent

    with h5py.File(path, "r") as f:
        h = f["histories"]
        np.testing.assert_array_equal(h["time"][:], [0.0, 1e-6, 2e-6])
        assert h.attrs["nrows"] == 3 and f["frames"].attrs["nframes"] == 2
        assert h["time"].attrs["units"] == "ms"  # from metadata units["time"]
        ke = h["energy/kinetic"]
        assert ke.shape == (3,) and ke.dtype == np.float64 and ke.maxshape == (None,)
        assert ke.chunks is not None
        np.testing.assert_array_equal(ke[:], [1.0, np.nan, 3.0])
        assert ke.attrs["units"] == "J" and ke.attrs["description"] == "kinetic energy"
        np.testing.assert_array_equal(h["energy/internal"][:], [np.nan, 5.0, 4.0])
        np.testing.assert_array_equal(h["dt"][:], [1e-6, np.nan, np.nan])
        rf = h["reaction/root/force"]
        assert rf.shape == (3, 3) and rf.maxshape == (None, 3)
        assert list(rf.attrs["columns"]) == ["x", "y", "z"] and rf.attrs["units"] == "kN"
        np.testing.assert_array_equal(rf[0], [1, 2, 3])
        assert np.isnan(rf[1:]).all()
        nd = h["nodes/tip/displacement"]
        assert nd.shape == (3, 2, 3) and nd.maxshape == (None, 2, 3)
        np.testing.assert_array_equal(nd[0], np.arange(6.0).reshape(2, 3))
        st = h["elements/e1/stress"]
        assert st.shape == (3, 6) and list(st.attrs["columns"]) == []
        np.testing.assert_array_equal(st[2], np.arange(6.0))

        fr = f["frames"]
        np.testing.assert_array_equal(fr["time"][:], [0.0, 2e-6])
        assert list(fr["file"].asstr()[:]) == ["frames/shell_00000.vtu",
                                               "frames/shell_00001.vtu"]

        s = f["summary"].attrs
        assert s["status"] == "completed" and s["steps"] == 3
        assert s["wall_time_s"] == 0.5 and s["energy_error"] == 1e-3

        m = f["meta"]
        assert m.attrs["title"] == META["title"]
        assert json.loads(m.attrs["units"]) == META["units"]
        assert m.attrs["command_line"] == "afpform run plate.yaml"
        assert m.attrs["afpform_version"]
        assert "T" in m.attrs["created"]
        assert m["deck_text"].asstr()[()] == META["deck_text"]
        assert m["deck_resolved"].asstr()[()] == META["deck_resolved"]


def test_hdf5_bad_series(tmp_path):
    with HistoryWriter(tmp_path / "r.h5", {}) as w:
        w.add_series("energy/kinetic")
        for bad in ["time", "energy/kinetic", "energy/kinetic/x", "", "a//b"]:
            with pytest.raises(ValueError):
                w.add_series(bad)
        with pytest.raises(ValueError):
            w.add_series("energy", ncols=2)  # is a group already
        with pytest.raises(ValueError):
            w.add_series("f", ncols=3, columns=["x", "y"])
    with pytest.raises(ValueError):
        w.append(0.0, {})


def test_hdf5_series_added_late_and_many_rows(tmp_path):
    path = tmp_path / "r.h5"
    n = 25_000
    with HistoryWriter(path, {"title": "many"}, flush_interval_s=1e9) as w:
        w.add_series("a")
        w.add_series("v", ncols=3)
        t0 = time.perf_counter()
        for i in range(n):
            w.append(i * 1e-3, {"a": float(i), "v": (i, -i, 2 * i)})
            if i == 9_999:
                w.flush()
                w.add_series("late")
        dt = time.perf_counter() - t0
        print(f"\n{n} appends of 2 series: {dt / n * 1e6:.1f} us per append")
        # the late series gets values from now on
        w.append(n * 1e-3, {"late": 7.0})
    with h5py.File(path, "r") as f:
        h = f["histories"]
        assert h["time"].shape == (n + 1,)
        np.testing.assert_allclose(h["time"][:], np.arange(n + 1) * 1e-3)
        np.testing.assert_array_equal(h["a"][:n], np.arange(n, dtype=float))
        assert np.isnan(h["a"][n])
        i = np.arange(n, dtype=float)
        np.testing.assert_array_equal(h["v"][:n], np.stack([i, -i, 2 * i], -1))
        late = h["late"][:]
        assert late.shape == (n + 1,)
        assert np.isnan(late[:n]).all() and late[n] == 7.0


def read_in_other_process(path, expr: str):
    """Evaluate expr (with f the open file) in another process that reads the file while
    this process still has it open for writing (locking=False, as a live monitor must)."""
    code = textwrap.dedent(f"""
        import json, math, sys, h5py
        def clean(x):
            if isinstance(x, float) and math.isnan(x):
                return None
            if isinstance(x, (list, tuple)):
                return [clean(v) for v in x]
            return x.decode() if isinstance(x, bytes) else x
        with h5py.File(sys.argv[1], "r", locking=False) as f:
            print(json.dumps(clean({expr})))
        """)
    r = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def test_hdf5_flush_keeps_exact_length(tmp_path):
    """Another process reading between flushes sees exactly the flushed rows."""
    path = tmp_path / "r.h5"
    w = HistoryWriter(path, {}, flush_interval_s=0)
    w.add_series("x", ncols=2)
    for i in range(5):
        w.append(float(i), {"x": [i, i]})
    w.append(5.0, {})  # flushed too: x is NaN in this row
    got = read_in_other_process(path, "[f['histories/time'].shape, f['histories/x'].shape,"
                                " f['histories/x'][:, 0].tolist()]")
    assert got == [[6], [6, 2], [0.0, 1.0, 2.0, 3.0, 4.0, None]]
    w.close()


class _InterruptOnce:
    """Stands in for an h5py dataset; the first row write raises KeyboardInterrupt (Ctrl-C
    landing in the middle of a flush), later ones go through."""

    def __init__(self, ds):
        self.ds, self.armed = ds, True

    def resize(self, *a, **k):
        return self.ds.resize(*a, **k)

    def __setitem__(self, key, value):
        if self.armed:
            self.armed = False
            raise KeyboardInterrupt
        self.ds[key] = value


def test_hdf5_ctrl_c_inside_a_flush_loses_no_row_and_writes_no_nan_time(tmp_path):
    """The rows of an interrupted flush are written again, complete, by close()."""
    path = tmp_path / "r.h5"
    w = HistoryWriter(path, {}, flush_interval_s=1e9)
    w.add_series("a")
    w.add_series("b", ncols=2)
    for i in range(4):
        w.append(0.5 * i, {"a": i, "b": [i, -i]})
    w.flush()
    for i in range(4, 7):
        w.append(0.5 * i, {"a": i, "b": [i, -i]})
    w._series["b"].ds = _InterruptOnce(w._series["b"].ds)
    with pytest.raises(KeyboardInterrupt):
        w.flush()                              # time and 'a' written, 'b' not
    w.close()
    with h5py.File(path, "r") as f:
        h = f["histories"]
        assert int(h.attrs["nrows"]) == 7
        assert h["time"][:].tolist() == [0.5 * i for i in range(7)]
        assert h["a"][:].tolist() == list(range(7))
        assert h["b"][:, 1].tolist() == [-i for i in range(7)]


@pytest.mark.parametrize("exc,status", [(RuntimeError, "failed"),
                                        (KeyboardInterrupt, "interrupted")])
def test_hdf5_context_manager_records_exception(tmp_path, exc, status):
    path = tmp_path / "r.h5"
    with pytest.raises(exc):
        with HistoryWriter(path, {}, flush_interval_s=1e9) as w:
            w.add_series("x")
            w.append(0.0, {"x": 1.0})
            raise exc("boom")
    assert w.closed
    with h5py.File(path, "r") as f:
        assert f["summary"].attrs["status"] == status
        assert "boom" in f["summary"].attrs["message"]
        np.testing.assert_array_equal(f["histories/x"][:], [1.0])  # buffered row kept


def test_hdf5_status_running_until_summary(tmp_path):
    w = HistoryWriter(tmp_path / "r.h5", {})
    assert read_in_other_process(tmp_path / "r.h5", "f['summary'].attrs['status']") == "running"
    w.close()


CHILD = textwrap.dedent(
    """
    import os, signal, sys
    import numpy as np
    from afpform.output import HistoryWriter
    path, how = sys.argv[1], sys.argv[2]
    w = HistoryWriter(path, {"title": "crash"}, flush_interval_s=1e9)
    w.add_series("energy/kinetic", units="J")
    w.add_series("reaction/root/force", ncols=3)
    for i in range(1000):
        w.append(i * 0.1, {"energy/kinetic": float(i), "reaction/root/force": [i, i, i]})
    w.add_frame(0.5, "frames/f_00000.vtu")
    w.flush()
    # rows after the last flush are lost, but must not corrupt the file
    for i in range(1000, 5000):
        w.append(i * 0.1, {"energy/kinetic": float(i)})
    if how == "kill":
        os.kill(os.getpid(), signal.SIGKILL)
    if how == "raise":
        raise RuntimeError("solver blew up")  # uncaught, writer never closed
    os._exit(1)
    """
)


@pytest.mark.parametrize("how", ["exit", "kill", "raise"])
def test_hdf5_crash_safety(tmp_path, how):
    """A writer that dies without close(): os._exit and SIGKILL keep the rows of the last
    flush; an uncaught exception also writes the buffered rows (atexit hook)."""
    path = tmp_path / "crash.h5"
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    r = subprocess.run([sys.executable, "-c", CHILD, str(path), how], env=env,
                       capture_output=True, text=True, timeout=60)
    if how == "kill":
        assert r.returncode == -signal.SIGKILL, r.stderr
    else:
        assert r.returncode == 1, r.stderr
    n = 5000 if how == "raise" else 1000
    with h5py.File(path, "r") as f:  # default locking: the dead writer holds no lock
        h = f["histories"]
        assert h.attrs["nrows"] == n
        assert h["time"].shape == (n,)
        np.testing.assert_array_equal(h["time"][:], np.arange(n) * 0.1)
        np.testing.assert_array_equal(h["energy/kinetic"][:], np.arange(float(n)))
        assert h["reaction/root/force"].shape == (n, 3)
        np.testing.assert_array_equal(h["reaction/root/force"][:1000, 2], np.arange(1000.0))
        assert np.isnan(h["reaction/root/force"][1000:]).all()
        assert f["frames"].attrs["nframes"] == 1
        assert h["energy/kinetic"].attrs["units"] == "J"
        assert list(f["frames/file"].asstr()[:]) == ["frames/f_00000.vtu"]
        assert f["summary"].attrs["status"] == "running"
        assert f["meta"].attrs["title"] == "crash"
