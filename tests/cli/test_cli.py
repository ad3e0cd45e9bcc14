"""End-to-end tests of the ``afpform`` command line (run / check / schema).

Most tests call the click group in-process with ``click.testing.CliRunner`` (numba compiles or
loads its cache once per session); the Ctrl-C test starts a real process. Models are small:
the shipped cantilever (63 nodes, 40 shells) run for a few ms, and tiny decks in
tests/cli_decks/ whose errors only the model builder can find.
"""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import h5py
import jsonschema
import meshio
import numpy as np
import pytest
import yaml
from click.testing import CliRunner, Result

import afpform
from afpform.cli import main
from tests.helpers import ROOT, TESTS

BAD = TESTS / "bad_decks"
CLI_DECKS = TESTS / "cli_decks"
EXAMPLE = ROOT / "decks" / "examples" / "cantilever_plate.yaml"
BAD_DECKS = sorted(BAD.glob("*.yaml"))
BUILD_DECKS = sorted(CLI_DECKS.glob("build_*.yaml"))

_EXPECT = re.compile(r"^# expect: (?:(?P<file>[^\s:]+):)?(?P<line>\d+):(?P<col>\d+) (?P<msg>.+)$")

#: keeps the example run short: 4 ms (about 4600 steps), a frame every 1 ms
SHORT = ["--set", "control.end_time=4", "--set", "output.frames.every=1"]

# the example: 20 x 2 quads of 5 mm on a 100 x 10 plate, steel with nu = 0
N_NODES, N_SHELLS, N_TIP = 63, 40, 3


# ================================================================================ helpers

def cli(*args) -> Result:
    """Invoke ``afpform ARGS`` in-process (stdout and stderr kept apart)."""
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=True)


def assert_exit(result, code: int):
    """Exit code as expected, by sys.exit (not an exception escaping), and no traceback."""
    text = result.output
    assert result.exit_code == code, f"exit {result.exit_code}, expected {code}:\n{text}\n" \
        f"exception: {result.exception!r}"
    if code != 0:
        assert isinstance(result.exception, SystemExit), repr(result.exception)
    else:
        assert result.exception is None, repr(result.exception)
    assert "Traceback" not in text, text


def shown(path: Path) -> str:
    """How afpform names a file in messages: relative to the current folder when inside it."""
    path = Path(path).resolve()
    try:
        return str(path.relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def loc(path: Path, line, col) -> str:
    return f"{shown(path)}:{line}:{col}: "


def run_example(out: Path, *extra, threads=None):
    args = ["run", EXAMPLE, "--out", out, "--no-progress", *SHORT, *extra]
    if threads is not None:
        args += ["--threads", threads]
    return cli(*args)


def expectation(path: Path):
    m = _EXPECT.match(path.read_text().splitlines()[0])
    assert m, f"{path.name}: first line must be '# expect: [file:]line:col message'"
    return m


def h5_status(path: Path) -> dict:
    with h5py.File(path, "r") as f:
        return dict(f["summary"].attrs)


def read_pvd(path: Path) -> list[tuple[float, str]]:
    """(timestep, file) of every DataSet, parsed independently of afpform.output.read_pvd."""
    root = ET.parse(path).getroot()
    assert root.tag == "VTKFile" and root.get("type") == "Collection"
    return [(float(ds.get("timestep")), ds.get("file")) for ds in root.iter("DataSet")]


def cell_array(mesh: meshio.Mesh, name: str) -> np.ndarray:
    """A cell-data array of a frame, its blocks concatenated (element order)."""
    return np.concatenate(mesh.cell_data[name], axis=0)


def check_histories_consistent(h5: Path) -> tuple[np.ndarray, dict]:
    """All series have exactly nrows rows; returns (time, {series name: data})."""
    out = {}
    with h5py.File(h5, "r") as f:
        h = f["histories"]
        nrows = int(h.attrs["nrows"])

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out[name] = obj[()]
        h.visititems(visit)
        t = out.pop("time")
    assert len(t) == nrows
    for name, data in out.items():
        assert data.shape[0] == nrows, (name, data.shape, nrows)
    return t, out


def check_frames_readable(out_dir: Path, pvd: Path) -> list[tuple[float, str]]:
    """Every frame of the .pvd exists and meshio reads it; the .pvd and /frames agree."""
    frames = read_pvd(pvd)
    assert frames, f"{pvd} lists no frames"
    for t, rel in frames:
        m = meshio.read(out_dir / rel)
        assert m.points.shape == (N_NODES, 3)
        assert float(m.field_data["TimeValue"][0]) == t
    with h5py.File(out_dir / "results.h5", "r") as f:
        assert list(f["frames/time"][()]) == [t for t, _ in frames]
        assert list(f["frames/file"].asstr()[()]) == [rel for _, rel in frames]
        assert int(f["frames"].attrs["nframes"]) == len(frames)
    return frames


@pytest.fixture(scope="module")
def example_run(tmp_path_factory):
    """The shipped example, 4 ms, default threads: (result, output folder)."""
    out = tmp_path_factory.mktemp("example") / "out"
    return run_example(out), out


# ================================================================================ 1. bad decks

def test_bad_deck_corpus_present():
    assert len(BAD_DECKS) >= 50


@pytest.mark.parametrize("path", BAD_DECKS, ids=[p.stem for p in BAD_DECKS])
def test_check_bad_deck(path: Path):
    m = expectation(path)
    res = cli("check", path)
    assert_exit(res, 2)
    where = (path.parent / m["file"]).resolve() if m["file"] else path
    assert loc(where, m["line"], m["col"]) in res.stderr, res.stderr
    assert m["msg"] in res.stderr, res.stderr
    assert res.stderr.startswith("afpform: ")
    assert res.stdout == "", "nothing on stdout for a deck error"


RUN_BAD = ["03_unknown_top_key", "20_undefined_material", "28_include_cycle",
           "46_error_in_included_file", "56_tab_indent"]


@pytest.mark.parametrize("stem", RUN_BAD)
def test_run_bad_deck(stem: str, tmp_path):
    path = BAD / f"{stem}.yaml"
    m = expectation(path)
    out = tmp_path / "out"
    res = cli("run", path, "--out", out, "--no-progress")
    assert_exit(res, 2)
    where = (path.parent / m["file"]).resolve() if m["file"] else path
    assert loc(where, m["line"], m["col"]) in res.stderr, res.stderr
    assert m["msg"] in res.stderr, res.stderr
    assert not out.exists(), "a deck error must not create the output folder"


BAD_SETS = [
    ("control.end_time", "expected path.to.key=value"),
    ("=5", "empty part"),
    ("control..end_time=5", "empty part"),
    ("control.end_time=[1,", "YAML syntax error"),
    ("boundary.x=3", "must be an item number"),
    ("boundary.5={set: tip, fix: all}", "out of range"),
    ("control.end_tim=3", "unknown key 'end_tim' (did you mean 'end_time'?)"),
    ("control.end_time=-1", "end_time must be > 0"),
    ('materials.steel.E="100 mm"', "stress"),
]


@pytest.mark.parametrize("override,msg", BAD_SETS, ids=[s for s, _ in BAD_SETS])
@pytest.mark.parametrize("command", ["check", "run"])
def test_bad_set_override(command, override, msg, tmp_path):
    extra = ["--out", tmp_path / "out", "--no-progress"] if command == "run" else []
    res = cli(command, EXAMPLE, "--set", override, *extra)
    assert_exit(res, 2)
    assert "--set" in res.stderr, res.stderr
    assert override in res.stderr, res.stderr
    assert msg in res.stderr, res.stderr
    assert not (tmp_path / "out").exists()


def test_missing_deck_file(tmp_path):
    for command in ("check", "run"):
        res = cli(command, tmp_path / "nope.yaml")
        assert_exit(res, 2)
        assert "deck file not found" in res.stderr, res.stderr


# ================================================================================ 2. model builder

def _build_params():
    out = []
    for p in BUILD_DECKS:
        marks = []
        out.append(pytest.param(p, id=p.stem, marks=marks))
    return out


@pytest.mark.parametrize("path", _build_params())
def test_check_build_error(path: Path, tmp_path):
    m = expectation(path)
    res = cli("check", path)
    assert_exit(res, 2)
    assert loc(path, m["line"], m["col"]) in res.stderr, res.stderr
    assert m["msg"] in res.stderr, res.stderr
    # the excerpt of the offending line with a caret under the column
    lines = res.stderr.splitlines()
    src = path.read_text().splitlines()[int(m["line"]) - 1]
    i = next(k for k, ln in enumerate(lines) if ln.endswith(src))
    assert lines[i + 1].index("^") == lines[i].index(src) + int(m["col"]) - 1
    # run stops at the same place, before writing anything
    out = tmp_path / "out"
    res = cli("run", path, "--out", out, "--no-progress")
    assert_exit(res, 2)
    assert loc(path, m["line"], m["col"]) in res.stderr, res.stderr
    assert not out.exists()


def test_unknown_element_id_location(tmp_path):
    """Unknown element ids are located at the ids selector and named as elements."""
    path = CLI_DECKS / "build_unknown_element_id.yaml"
    m = expectation(path)
    res = cli("check", path)
    assert_exit(res, 2)
    assert loc(path, m["line"], m["col"]) + "error at sets.patch.select: " in res.stderr
    assert "31" in res.stderr


def _quad_strip():
    pts = np.array([[0, 0, 0], [10, 0, 0], [10, 10, 0], [0, 10, 0], [20, 0, 0], [20, 10, 0]],
                   dtype=float)
    return pts, np.array([[0, 1, 2, 3], [1, 4, 5, 2]])


def _write_sheet(kind: str, path: Path):
    pts, quads = _quad_strip()
    if kind == "tetra":
        tet = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
        meshio.write(path, meshio.Mesh(tet, [("tetra", np.array([[0, 1, 2, 3]]))]))
    elif kind == "lines":
        meshio.write(path, meshio.Mesh(pts, [("line", np.array([[0, 1], [1, 4]]))]))
    elif kind == "garbage":
        path.write_bytes(b"this is not a mesh file\n\x00\x01\x02<VTKFile oops")
    elif kind == "empty":
        path.write_bytes(b"")
    elif kind == "repeated_node":
        meshio.write(path, meshio.Mesh(pts, [("quad", np.array([[0, 1, 4, 1], [1, 4, 5, 2]]))]))
    elif kind == "zero_area":
        line = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0]], dtype=float)
        meshio.write(path, meshio.Mesh(line, [("triangle", np.array([[0, 1, 2]]))]))
    elif kind in ("good", "good_with_tetra"):
        cells = [("quad", quads)]
        if kind == "good_with_tetra":
            p = np.vstack([pts, [[0, 0, 10]]])
            cells.append(("tetra", np.array([[0, 1, 3, 6]])))
            meshio.write(path, meshio.Mesh(p, cells))
        else:
            meshio.write(path, meshio.Mesh(pts, cells))
    else:  # pragma: no cover
        raise ValueError(kind)


MESH_ERRORS = [
    ("tetra", "has no surface cells (triangles or quads) for shell elements; it has: 1 tetra"),
    ("lines", "has no surface cells (triangles or quads) for shell elements; it has: 2 line"),
    ("garbage", "cannot read mesh file"),
    ("empty", "is empty"),
    ("repeated_node", "1 cell(s) repeat a node, e.g. cell 1 with nodes [1, 2, 5, 2]"),
    ("zero_area", "1 cell(s) have zero area, e.g. cell 1"),
]


def _mesh_deck(tmp_path: Path, kind: str) -> Path:
    deck = tmp_path / "mesh_file.yaml"
    shutil.copy(CLI_DECKS / "mesh_file.yaml", deck)
    _write_sheet(kind, tmp_path / "sheet.vtu")
    return deck


@pytest.mark.parametrize("kind,msg", MESH_ERRORS, ids=[k for k, _ in MESH_ERRORS])
def test_bad_mesh_file(kind, msg, tmp_path):
    deck = _mesh_deck(tmp_path, kind)
    res = cli("check", deck)
    assert_exit(res, 2)
    assert loc(deck, 10, 5) + "error at parts.sheet.mesh: " in res.stderr, res.stderr
    assert msg in res.stderr, res.stderr
    assert "sheet.vtu" in res.stderr, "the message must name the mesh file"
    assert "    mesh: {file: {path: sheet.vtu}}" in res.stderr


def test_good_mesh_file(tmp_path):
    deck = _mesh_deck(tmp_path, "good")
    res = cli("check", deck)
    assert_exit(res, 0)
    assert "nodes 6, shells 2 (0 triangles), parts 1, materials 1" in res.stdout


def test_mesh_file_volume_cells_ignored(tmp_path):
    deck = _mesh_deck(tmp_path, "good_with_tetra")
    with pytest.warns(UserWarning, match="ignoring volume cells"):
        res = cli("check", deck)
    assert_exit(res, 0)
    assert "nodes 6, shells 2" in res.stdout


def test_mesh_file_unknown_id_given_by_set(tmp_path):
    deck = _mesh_deck(tmp_path, "good")
    res = cli("check", deck, "--set", "sets={pin: {part: sheet, select: {ids: [7]}}}")
    assert_exit(res, 2)
    assert "unknown node number(s): 7; the mesh numbers its 6 nodes from 1 to 6" in res.stderr
    assert "--set" in res.stderr


# ================================================================================ 3. check, schema

def test_check_example_summary():
    res = cli("check", EXAMPLE)
    assert_exit(res, 0)
    out = res.stdout
    assert f"{shown(EXAMPLE)}: valid deck (afpform {afpform.__version__})" in out
    assert "title: Cantilever plate under a tip load" in out
    assert f"nodes {N_NODES}, shells {N_SHELLS} (0 triangles), parts 1, materials 1" in out
    assert re.search(rf"part plate: {N_NODES} nodes, {N_SHELLS} shells, mass 0\.00785\b", out)
    assert f"set root: {N_TIP} nodes" in out
    assert f"set tip: {N_TIP} nodes" in out
    assert "constraints 18 DOFs, point loads 3" in out
    m = re.search(r"initial stable time step ([0-9.eE+-]+)", out)
    assert m, out
    # 5 mm square, c = sqrt(E / rho) (nu = 0), dt = 0.9 * 5 / c
    expected = 0.9 * 5.0 / math.sqrt(210.0 / 7.85e-6)
    assert float(m[1]) == pytest.approx(expected, rel=1e-5)
    assert "end time 40" in out


def test_check_example_with_override():
    res = cli("check", EXAMPLE, "--set", "parts.plate.mesh.plate.elements=[10, 1]")
    assert_exit(res, 0)
    assert "nodes 22, shells 10" in res.stdout


def test_check_summary_prints_plain_numbers():
    res = cli("check", EXAMPLE)
    assert_exit(res, 0)
    assert "np.float64" not in res.stdout, res.stdout


def test_schema_is_valid_json_schema():
    res = cli("schema")
    assert_exit(res, 0)
    schema = json.loads(res.stdout)
    jsonschema.Draft202012Validator.check_schema(schema)
    assert schema.get("$schema", "").endswith("2020-12/schema")
    # an editor validating the shipped example (plain YAML) finds no error
    deck = yaml.safe_load(EXAMPLE.read_text())
    errors = list(jsonschema.Draft202012Validator(schema).iter_errors(deck))
    assert not errors, [e.message for e in errors]


def test_version():
    res = cli("--version")
    assert_exit(res, 0)
    assert afpform.__version__ in res.stdout


# ================================================================================ 4. run the example

def test_run_example_exit_and_message(example_run):
    res, out = example_run
    assert_exit(res, 0)
    assert re.search(r"^completed: t = 4 in \d+ steps", res.stdout, re.M), res.stdout
    assert "balance error" in res.stdout
    assert f"results: {out}/results.h5" in res.stdout
    assert sorted(p.name for p in out.iterdir()) == ["cantilever_plate.pvd", "frames",
                                                     "restart.npz", "results.h5"]


def test_run_example_histories(example_run):
    res, out = example_run
    assert_exit(res, 0)
    t, s = check_histories_consistent(out / "results.h5")
    # default history step end_time / 200 is overridden by the deck: every 0.2 ms
    np.testing.assert_allclose(t, 0.2 * np.arange(21), rtol=0, atol=1e-12)
    assert t[0] == 0.0 and t[-1] == 4.0
    n = len(t)
    for en in ("kinetic", "internal", "hourglass", "damping", "external", "error"):
        assert s[f"energy/{en}"].shape == (n,), en
        assert np.isfinite(s[f"energy/{en}"]).all(), en
    assert s["reaction/root/force"].shape == (n, 3)
    assert s["reaction/root/moment"].shape == (n, 3)
    assert np.isfinite(s["reaction/root/force"]).all()
    disp = s["nodes/tip/displacement"]
    assert disp.shape == (n, N_TIP, 3)
    assert np.all(disp[0] == 0.0)
    assert np.all(disp[-1, :, 2] < 0.0), "the tip moves down under the downward load"
    ext = s["energy/external"]
    assert ext[-1] > 0.0
    # energy balance: the error column is tiny compared with the external work
    assert np.max(np.abs(s["energy/error"])) < 1e-3 * np.max(np.abs(ext))
    with h5py.File(out / "results.h5", "r") as f:
        h = f["histories"]
        assert h["time"].attrs["units"] == "ms"
        assert h["energy/kinetic"].attrs["units"] == "J"
        assert h["reaction/root/force"].attrs["units"] == "kN"
        assert list(h["reaction/root/force"].attrs["columns"].astype(str)) == ["x", "y", "z"]
        assert h["nodes/tip/displacement"].attrs["units"] == "mm"


def test_run_example_meta_and_summary(example_run):
    res, out = example_run
    assert_exit(res, 0)
    with h5py.File(out / "results.h5", "r") as f:
        assert f.attrs["format"] == "afpform-results"
        meta = f["meta"]
        assert meta.attrs["afpform_version"] == afpform.__version__
        assert meta.attrs["title"] == "Cantilever plate under a tip load"
        assert json.loads(meta.attrs["units"])["length"] == "mm"
        assert meta["deck_text"].asstr()[()] == EXAMPLE.read_text()
        resolved = yaml.safe_load(meta["deck_resolved"].asstr()[()])
        assert resolved["control"]["end_time"] == 4          # the --set is in the resolved deck
        assert resolved["output"]["frames"]["every"] == 1
        summary = dict(f["summary"].attrs)
    assert summary["status"] == "completed"
    assert summary["message"] == ""
    assert summary["time"] == 4.0
    assert summary["steps"] > 0
    assert summary["energy_error"] < 1e-3


def test_run_example_frames(example_run):
    res, out = example_run
    assert_exit(res, 0)
    frames = check_frames_readable(out, out / "cantilever_plate.pvd")
    # frame times are exactly 0, 1, 2, 3, 4 (in the .pvd, in /frames and in each .vtu)
    assert [t for t, _ in frames] == [0.0, 1.0, 2.0, 3.0, 4.0]
    assert [rel for _, rel in frames] == [f"frames/cantilever_plate_{k:05d}.vtu" for k in range(5)]
    for k, (_t, rel) in enumerate(frames):
        m = meshio.read(out / rel)
        assert [c.type for c in m.cells] == ["quad"]
        assert sum(len(c.data) for c in m.cells) == N_SHELLS
        assert m.point_data["displacement"].shape == (N_NODES, 3)
        assert m.point_data["velocity"].shape == (N_NODES, 3)
        for name in ("stress", "strain", "moment"):
            assert cell_array(m, name).shape == (N_SHELLS, 3), name
        assert cell_array(m, "thickness").shape == (N_SHELLS,)
        pid = cell_array(m, "part_id")
        assert pid.shape == (N_SHELLS,)
        assert pid.dtype.kind == "i" and np.all(pid == 0)
        # NaN only where a field is undefined (documented): draw_in off the free boundary
        for name, arr in list(m.point_data.items()) + [(n, cell_array(m, n)) for n in m.cell_data]:
            if name == "draw_in":
                arr = arr[np.isfinite(arr)]
                assert len(arr) > 0, name
            assert np.isfinite(arr).all(), name
        if k == 0:
            assert np.all(m.point_data["displacement"] == 0.0)
            np.testing.assert_allclose(cell_array(m, "thickness"), 1.0)
    # the last frame and the last history row agree on the tip displacement
    m = meshio.read(out / frames[-1][1])
    x0 = m.points - m.point_data["displacement"]
    tip = np.flatnonzero(np.isclose(x0[:, 0], 100.0))
    assert len(tip) == N_TIP
    with h5py.File(out / "results.h5", "r") as f:
        hist_tip = f["histories/nodes/tip/displacement"][-1]
    np.testing.assert_allclose(np.sort(m.point_data["displacement"][tip, 2]),
                               np.sort(hist_tip[:, 2]), rtol=1e-12)


def test_no_duplicate_outputs_for_near_coincident_times(tmp_path):
    out = tmp_path / "out"
    res = cli("run", EXAMPLE, "--out", out, "--no-progress", "--threads", 1,
              "--set", "control.end_time=1", "--set", "output.frames.every=0.3",
              "--set", "output.histories.every=0.1")
    assert_exit(res, 0)
    frames = read_pvd(out / "cantilever_plate.pvd")
    t, _ = check_histories_consistent(out / "results.h5")
    assert len(frames) == 5, frames                  # 0, 0.3, 0.6, 0.9, 1
    assert len(t) == 11, t                           # 0, 0.1, ..., 1
    assert np.all(np.diff(t) > 1e-6)


# ================================================================================ 5. --set changes the run

def test_set_override_doubles_tip_displacement(example_run, tmp_path):
    base_res, base_out = example_run
    assert_exit(base_res, 0)
    out = tmp_path / "double"
    # the example's load is [0, 0, "-3.333e-3 N"] per tip node; give twice that, with units
    res = run_example(out, "--set", 'loads.point.0.force.2="-6.666e-3 N"', threads=1)
    assert_exit(res, 0)
    with h5py.File(base_out / "results.h5", "r") as f:
        w1 = f["histories/nodes/tip/displacement"][-1, :, 2]
    with h5py.File(out / "results.h5", "r") as f:
        w2 = f["histories/nodes/tip/displacement"][-1, :, 2]
        resolved = yaml.safe_load(f["meta/deck_resolved"].asstr()[()])
    assert resolved["loads"]["point"][0]["force"][2] == pytest.approx(-6.666e-6)   # kN
    assert np.all(w1 < 0)
    np.testing.assert_allclose(w2 / w1, 2.0, rtol=1e-6)


def test_set_override_end_time_and_name(tmp_path):
    out = tmp_path / "o"
    res = cli("run", EXAMPLE, "--out", out, "--no-progress", "--threads", 1,
              "--set", "control.end_time=0.5", "--set", "output.frames.every=0",
              "--set", "output.name=short")
    assert_exit(res, 0)
    frames = check_frames_readable(out, out / "short.pvd")
    assert [t for t, _ in frames] == [0.0, 0.5]
    assert h5_status(out / "results.h5")["time"] == 0.5


# ================================================================================ 6. numerical failure

def test_unstable_fixed_step_exits_3(tmp_path):
    from afpform.deck import load_deck
    from afpform.solver.setup import build_model

    stable = 0.9 * float(np.min(build_model(load_deck(EXAMPLE)).dt_elem0))
    dt = 20.0 * stable
    every = 2.0 * dt          # two steps of exactly dt_fixed per history interval
    out = tmp_path / "out"
    res = cli("run", EXAMPLE, "--out", out, "--no-progress", "--threads", 1,
              "--set", "control.end_time=4", "--set", f"control.dt_fixed={dt!r}",
              "--set", f"output.histories.every={every!r}")
    assert_exit(res, 3)
    err = res.stderr
    m = re.search(r"afpform: run stopped: (.+?) \(step (\d+), t = ([0-9.eE+-]+), "
                  r"((element|node) \d+ of part plate)", err)
    assert m, err
    assert "results so far are in the output folder" in err
    step, t_fail = int(m[2]), float(m[3])
    assert step > 0 and 0 < t_fail < 4
    summary = h5_status(out / "results.h5")
    assert summary["status"] == "failed"
    assert m[1] in summary["message"] and m[4] in summary["message"]
    assert summary["steps"] == step
    assert summary["time"] == pytest.approx(t_fail, rel=1e-5)
    t, s = check_histories_consistent(out / "results.h5")
    # the regular rows written before the failure, then the state at the failure
    assert len(t) >= 3, t
    np.testing.assert_allclose(t[:-1], every * np.arange(len(t) - 1), rtol=1e-12, atol=1e-15)
    assert t[-2] < t_fail
    assert t[-1] == pytest.approx(t_fail, rel=1e-5)
    assert s["nodes/tip/displacement"].shape == (len(t), N_TIP, 3)
    assert np.all(s["nodes/tip/displacement"][0] == 0.0)
    check_frames_readable(out, out / "cantilever_plate.pvd")


def _energy_limit_run(out: Path):
    return cli("run", EXAMPLE, "--out", out, "--no-progress", "--threads", 1,
               "--set", "control.end_time=4", "--set", "control.energy_error_limit=1e-9")


def test_energy_limit_exits_3(tmp_path):
    out = tmp_path / "out"
    res = _energy_limit_run(out)
    assert_exit(res, 3)
    m = re.search(r"run stopped: energy balance error ([0-9.eE+-]+) exceeds the limit 1e-09 "
                  r"\(control.energy_error_limit\) \(step (\d+), t = ([0-9.eE+-]+), node \d+ of part plate .*\)",
                  res.stderr)
    assert m, res.stderr
    # checked only after 5 % of end_time, at history times (every 0.2 ms): first at t = 0.4
    assert float(m[3]) == pytest.approx(0.4)
    summary = h5_status(out / "results.h5")
    assert summary["status"] == "failed"
    assert "energy balance error" in summary["message"]
    assert summary["steps"] == int(m[2])
    check_frames_readable(out, out / "cantilever_plate.pvd")


def test_energy_limit_failure_has_no_duplicate_row(tmp_path):
    out = tmp_path / "out"
    res = _energy_limit_run(out)
    assert_exit(res, 3)
    t, _ = check_histories_consistent(out / "results.h5")
    assert np.all(np.diff(t) > 0), t


def test_unwritable_output_folder_is_a_clean_error(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    res = cli("run", EXAMPLE, "--out", blocker / "sub", "--no-progress", *SHORT)
    assert res.exit_code == 2, (res.exit_code, repr(res.exception))
    assert "Traceback" not in res.output
    assert "a_file" in res.stderr


def test_default_output_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = cli("run", EXAMPLE, "--no-progress", "--threads", 1,
              "--set", "control.end_time=0.2", "--set", "output.frames.every=0")
    assert_exit(res, 0)
    out = tmp_path / "results" / "cantilever_plate"
    assert h5_status(out / "results.h5")["status"] == "completed"
    assert [t for t, _ in check_frames_readable(out, out / "cantilever_plate.pvd")] == [0.0, 0.2]


def test_progress_goes_to_current_stderr(tmp_path):
    import afpform.solver.run  # noqa: F401  (imported by an earlier run in this session)
    res = cli("run", EXAMPLE, "--out", tmp_path / "o", "--progress", "--threads", 1,
              "--set", "control.end_time=0.2")
    assert_exit(res, 0)
    assert re.search(r"t = 0\.2 / 0\.2 \(100\.0 %\)", res.stderr), res.stderr


# ================================================================================ 7. Ctrl-C

def test_ctrl_c_exits_130_with_readable_results(tmp_path):
    deck = CLI_DECKS / "long_run.yaml"
    out = tmp_path / "out"
    pvd = out / "long_run.pvd"
    # Python turns SIGINT into KeyboardInterrupt only if SIGINT is not ignored when it starts;
    # a test run in the background (nohup, '&' without job control) ignores it, so the child
    # installs Python's default handler explicitly, then runs the real CLI entry point.
    code = ("import signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler); "
            "from afpform.cli import main; sys.argv[0] = 'afpform'; main()")
    cmd = [sys.executable, "-c", code, "run", str(deck), "--out", str(out), "--no-progress"]
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    t0 = time.monotonic()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=env, cwd=tmp_path, start_new_session=True)
    try:
        # wait until a few frames exist and the run has gone on for ~5 s
        while True:
            assert proc.poll() is None, f"run ended early: {proc.communicate()}"
            nframes = len(read_pvd(pvd)) if pvd.exists() else 0
            if nframes >= 2 and time.monotonic() - t0 >= 5.0:
                break
            assert time.monotonic() - t0 < 90, "no frames after 90 s"
            time.sleep(0.1)
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 130, (proc.returncode, stdout, stderr)
    assert "interrupted" in stderr
    assert "Traceback" not in stderr + stdout, stderr
    summary = h5_status(out / "results.h5")
    assert summary["status"] == "interrupted", summary
    assert 0 < summary["time"] < 5000
    t, s = check_histories_consistent(out / "results.h5")
    # (>= and not >: an interrupt that lands just after a history row repeats that row, the
    # bug of test_energy_limit_failure_has_no_duplicate_row)
    assert len(t) >= 3 and np.all(np.diff(t) >= 0)
    assert t[-1] == pytest.approx(summary["time"])
    for name, data in s.items():
        assert np.isfinite(data).all(), name
    frames = check_frames_readable(out, pvd)
    assert len(frames) >= nframes
    with h5py.File(out / "results.h5", "r") as f:
        assert f["meta"].attrs["title"] == "Cantilever plate, long run (Ctrl-C test)"
        assert f["meta/deck_text"].asstr()[()] == deck.read_text()
    for _, rel in frames:
        m = meshio.read(out / rel)
        assert m.point_data["displacement"].shape == (N_NODES, 3)
        assert cell_array(m, "stress").shape == (N_SHELLS, 3)



@pytest.mark.parametrize("nth", [2, 3])
def test_ctrl_c_between_a_frames_vtu_and_its_h5_row_keeps_them_in_step(tmp_path, monkeypatch,
                                                                          nth):
    """The race the test above once hit: a SIGINT right after a frame's .pvd entry and before
    its results.h5 /frames row. The interrupt now waits for the row (solver/interrupts.py),
    so the .pvd and /frames list the same frames, and the final frame is not written twice."""
    from afpform.output.vtu import FrameWriter
    real, calls = FrameWriter._write_pvd, []

    def pvd_then_sigint(self):
        real(self)
        calls.append(len(self.frames))
        if len(calls) == nth:
            os.kill(os.getpid(), signal.SIGINT)

    monkeypatch.setattr(FrameWriter, "_write_pvd", pvd_then_sigint)
    old = signal.signal(signal.SIGINT, signal.default_int_handler)   # as in a terminal
    try:
        res = run_example(tmp_path / "out", threads=1)
    finally:
        signal.signal(signal.SIGINT, old)
    assert_exit(res, 130)
    frames = check_frames_readable(tmp_path / "out", tmp_path / "out" / "cantilever_plate.pvd")
    # the interrupted frame is the last one: no frame after it, none twice
    assert len(frames) == nth and len(calls) == nth
    assert h5_status(tmp_path / "out" / "results.h5")["status"] == "interrupted"

# ================================================================================ 8. threads

def test_threads_1_same_answer(tmp_path):
    """The example on two threads (its own process: make test's workers run one thread each,
    tests/conftest.py) and on one: the same steps and tip displacement to rounding."""
    base_out = tmp_path / "t2"
    env = dict(os.environ, NUMBA_NUM_THREADS="2")
    r = subprocess.run([sys.executable, "-m", "afpform.cli", "run", str(EXAMPLE), "--out",
                        str(base_out), "--no-progress", "--threads", "2", *SHORT],
                       capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    info = json.loads(str(np.load(base_out / "restart.npz")["__info__"]))
    assert info["threads"] == 2
    out = tmp_path / "t1"
    res = run_example(out, threads=1)
    assert_exit(res, 0)
    with h5py.File(base_out / "results.h5", "r") as f:
        d_default = f["histories/nodes/tip/displacement"][-1]
        steps_default = f["summary"].attrs["steps"]
    with h5py.File(out / "results.h5", "r") as f:
        d_one = f["histories/nodes/tip/displacement"][-1]
        steps_one = f["summary"].attrs["steps"]
    assert steps_one == steps_default
    np.testing.assert_allclose(d_one, d_default, rtol=1e-10, atol=1e-10 * np.abs(d_default).max())
