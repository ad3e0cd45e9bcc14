"""``afpform sweep``: sweep files, run folders, summary.csv, resume, failures, Dask.

The sweep command is invoked in-process with CliRunner; each run is a real ``afpform run``
subprocess of the shipped cantilever for 0.05 ms (~60 steps, ~1.5 s with numba's cache
warm; the first run after a change of the kernels compiles for ~30 s).
"""

from __future__ import annotations

import csv
import json
import math
import shutil
from pathlib import Path

import h5py
import meshio
import numpy as np
import pytest
from click.testing import CliRunner

from afpform.batch.sweep import (
    SummaryItem,
    extract_summary,
    load_sweep,
    override_text,
    plan_runs,
    run_name,
    sweep,
)
from afpform.deck.yaml_marks import parse_scalar
from afpform.output import HistoryWriter
from tests.helpers import ROOT

EXAMPLE = ROOT / "decks" / "examples" / "cantilever_plate.yaml"

SUMMARY = """\
summary:
  tip_final: {series: nodes/tip/displacement, reduce: final, component: 2}
  tip0_z: {series: nodes/tip/displacement, reduce: final, component: [0, z]}
  ke_max: {series: energy/kinetic, reduce: max}
  sxx_max: {frame_field: stress, reduce: absmax, component: 0}
"""


def invoke(*args):
    return CliRunner().invoke(sweep, [str(a) for a in args], catch_exceptions=False)


def write_sweep(folder: Path, body: str, deck: str = "deck.yaml") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    if not (folder / deck).exists():
        shutil.copy(EXAMPLE, folder / deck)
    p = folder / "sweep.yaml"
    p.write_text(f"deck: {deck}\n" + body)
    return p


def read_csv(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


GRID_2X1 = """\
out: out
grid:
  materials.steel.E: [190, 210]
  control.end_time: [0.05]
set: {output.frames.every: 0.05}
workers: 2
threads: 1
""" + SUMMARY


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory):
    folder = tmp_path_factory.mktemp("local")
    sf = write_sweep(folder, GRID_2X1)
    res = invoke(sf)
    return folder, sf, res


# ================================================================================ local runs

def test_local_grid_summary_matches_results(local_sweep):
    folder, sf, res = local_sweep
    assert res.exit_code == 0, res.output
    assert "2 of 2 run(s) completed" in res.output
    rows = read_csv(folder / "out" / "summary.csv")
    assert [r["materials.steel.E"] for r in rows] == ["190", "210"]
    assert [r["control.end_time"] for r in rows] == ["0.05", "0.05"]
    assert [r["run"] for r in rows] == ["run000_materials.steel.E=190_control.end_time=0.05",
                                        "run001_materials.steel.E=210_control.end_time=0.05"]
    for r in rows:
        d = folder / "out" / r["run"]
        assert r["status"] == "completed" and r["exit_code"] == "0" and r["reused"] == "no"
        assert float(r["wall_s"]) > 0
        with h5py.File(d / "results.h5", "r") as f:
            assert f["summary"].attrs["status"] == "completed"
            u = f["histories/nodes/tip/displacement"][:]
            ke = f["histories/energy/kinetic"][:]
            last_frame = f["frames/file"].asstr()[-1]
        assert float(r["tip_final"]) == u[-1, :, 2].mean()
        assert float(r["tip0_z"]) == u[-1, 0, 2]
        assert float(r["ke_max"]) == ke.max()
        sxx = np.concatenate(meshio.read(d / last_frame).cell_data["stress"])[:, 0]
        assert float(r["sxx_max"]) == np.abs(sxx).max()
        rec = json.loads((d / "sweep_run.json").read_text())
        assert rec["status"] == "completed" and rec["exit_code"] == 0
        assert rec["overrides"] == ["output.frames.every=0.05",
                                    f"materials.steel.E={r['materials.steel.E']}",
                                    "control.end_time=0.05"]
        log = (d / "run.log").read_text()
        assert "--threads 1" in log and "completed: t = 0.05" in log
    # the two stiffnesses give different answers
    assert rows[0]["tip_final"] != rows[1]["tip_final"]


def test_dask_local_cluster_same_summary(local_sweep, tmp_path):
    distributed = pytest.importorskip("distributed")
    folder, _, res = local_sweep
    assert res.exit_code == 0, res.output
    sf = write_sweep(tmp_path, GRID_2X1)
    with distributed.LocalCluster(n_workers=1, processes=False, threads_per_worker=2,
                                  dashboard_address=None) as cluster:
        res = invoke(sf, "--scheduler", cluster.scheduler_address)
    assert res.exit_code == 0, res.output
    assert "on the Dask cluster" in res.output
    local = read_csv(folder / "out" / "summary.csv")
    dask = read_csv(tmp_path / "out" / "summary.csv")
    assert len(dask) == 2
    for a, b in zip(local, dask, strict=True):
        for k in ("run", "materials.steel.E", "control.end_time", "status", "exit_code"):
            assert a[k] == b[k]
        for k in ("tip_final", "tip0_z", "ke_max", "sxx_max"):
            assert float(b[k]) == pytest.approx(float(a[k]), rel=1e-12, abs=0)


def test_failed_run_resume_and_fix(tmp_path):
    sf = write_sweep(tmp_path, """\
out: out
grid:
  parts.plate.section.material: [steel, alu]
set: {control.end_time: 0.05}
workers: 2
""" + SUMMARY)
    res = invoke(sf)
    assert res.exit_code == 1, res.output
    out = tmp_path / "out"
    rows = read_csv(out / "summary.csv")
    assert [r["status"] for r in rows] == ["completed", "failed"]
    assert rows[1]["exit_code"] == "2"
    assert "material 'alu' is not defined" in rows[1]["message"]
    assert all(math.isnan(float(rows[1][k])) for k in ("tip_final", "ke_max", "sxx_max"))
    assert not math.isnan(float(rows[0]["tip_final"]))
    # failed runs are listed at the end of the output with the end of their log
    tail = res.output[res.output.index("did not complete"):]
    assert rows[1]["run"] in tail and "last lines of run.log" in tail
    assert "afpform: --set: error at parts.plate.section.material" in tail
    assert rows[1]["run"] in (out / "failed.txt").read_text()

    done = out / rows[0]["run"] / "results.h5"
    mtime = done.stat().st_mtime_ns
    # fix the deck: add the material; the completed run is skipped, the failed one rerun
    deck = tmp_path / "deck.yaml"
    deck.write_text(deck.read_text().replace(
        "materials:\n",
        "materials:\n  alu: {type: elastic, density: 2.7e-6, E: \"70 GPa\", nu: 0.0}\n"))
    res = invoke(sf)
    assert res.exit_code == 0, res.output
    assert f"{rows[0]['run']}: completed earlier, skipped" in res.output
    assert "1 completed earlier, 1 to run" in res.output
    assert done.stat().st_mtime_ns == mtime
    rows2 = read_csv(out / "summary.csv")
    assert [r["status"] for r in rows2] == ["completed", "completed"]
    assert [r["reused"] for r in rows2] == ["yes", "no"]
    assert rows2[0]["tip_final"] == rows[0]["tip_final"]
    # softer aluminium bends more
    assert abs(float(rows2[1]["tip_final"])) > abs(float(rows2[0]["tip_final"]))
    assert not (out / "failed.txt").exists()

    res = invoke(sf, "--dry-run")
    assert res.exit_code == 0, res.output
    assert res.output.count("skip (completed earlier)") == 2


def test_interrupted_run_goes_on_from_its_restart_file(local_sweep):
    """A run the sweep records as interrupted, with a restart file, is resumed (afpform run
    --resume) on the next sweep, not started again; the summary is the same."""
    folder, sf, _ = local_sweep
    out = folder / "out"
    rows = read_csv(out / "summary.csv")
    run_dir = out / rows[1]["run"]
    assert (run_dir / "restart.npz").is_file()
    rec = json.loads((run_dir / "sweep_run.json").read_text())
    (run_dir / "sweep_run.json").write_text(json.dumps(dict(rec, status="interrupted")))
    res = invoke(sf)
    assert res.exit_code == 0, res.output
    assert "1 completed earlier, 1 to run" in res.output
    rec = json.loads((run_dir / "sweep_run.json").read_text())
    assert rec["status"] == "completed" and rec["command"].endswith("--resume")
    rows2 = read_csv(out / "summary.csv")
    for key in ("tip_final", "ke_max", "sxx_max"):
        assert rows2[1][key] == rows[1][key], key
    with h5py.File(run_dir / "results.h5", "r") as f:
        assert json.loads(f["meta"].attrs["resumed"])[0]["time"] == pytest.approx(0.05)


# ================================================================================ sweep files

def test_dry_run_lists_runs(tmp_path):
    sf = write_sweep(tmp_path, """\
grid:
  materials.steel.E: [190, "210 GPa"]
zip:
  control.end_time: [0.05, 0.1, 0.2]
  output.frames.every: [0.05, 0.1, 0.2]
set: {output.histories.every: 0.01}
""")
    res = invoke(sf, "--dry-run")
    assert res.exit_code == 0, res.output
    assert "6 run(s)" in res.output
    names = [r.name for r in plan_runs(load_sweep(sf))]
    assert names[0] == ("run000_materials.steel.E=190_control.end_time=0.05_"
                        "output.frames.every=0.05")
    assert names[3].startswith("run003_materials.steel.E=210_GPa_control.end_time=0.05_")
    for n in names:
        assert f"{n}: run:" in res.output
    assert not (tmp_path / "results").exists()  # nothing written
    runs = plan_runs(load_sweep(sf))
    assert runs[4].overrides == ["output.histories.every=0.01", "materials.steel.E=210 GPa",
                                 "control.end_time=0.1", "output.frames.every=0.1"]
    assert runs[4].dir == tmp_path / "results" / "sweep" / runs[4].name


@pytest.mark.parametrize("value", [1, -2, 0.1, 1e-3, 2.5e10, 210.0, "steel", "210 GPa", "yes",
                                   "1.5", "null", "a: b", "[x", True, None, [1, 2.5, "a"],
                                   {"a": 1}, "", "x=y"])
def test_override_text_reads_back(value):
    assert parse_scalar(override_text(value)) == value


def test_run_name_is_sanitised_and_bounded():
    n = run_name(7, 3, {"a.b": "x / y*z", "c": [1, 2]})
    assert n == "run007_a.b=x_y_z_c=1_2"
    long = run_name(1, 3, {"k" * 80: "v" * 80})
    assert len(long) <= 120 and long.startswith("run001_kkk")


BAD = [
    ("unknown key", "grd: {control.end_time: [1]}\n", 2, 1, "unknown key 'grd'"),
    ("grid value not a list", "grid:\n  control.end_time: 0.5\n", 3, 21,
     "expected a list of values"),
    ("missing deck file", None, 1, 7, "deck file not found"),
    ("zip lengths", "zip: {control.end_time: [1, 2], output.frames.every: [1]}\n", 2, 54,
     "same length"),
    ("key twice", "grid: {control.end_time: [1]}\nset: {control.end_time: 2}\n", 3, 7,
     "given twice"),
    ("bad reduce", "summary:\n  x: {series: energy/kinetic, reduce: last}\n", 3, 39,
     "expected one of final"),
    ("unknown summary key", "summary:\n  x: {series: dt, reduce: max, comp: 1}\n", 3, 32,
     "unknown key 'comp' (did you mean 'component'?)"),
    ("bad workers", "workers: 0\n", 2, 10, "whole number >= 1"),
]


@pytest.mark.parametrize("case", BAD, ids=[b[0] for b in BAD])
def test_bad_sweep_file_exit_2(tmp_path, case):
    _, body, line, col, msg = case
    sf = write_sweep(tmp_path, body or "", deck="nope.yaml" if body is None else "deck.yaml")
    if body is None:
        (tmp_path / "nope.yaml").unlink()
    res = invoke(sf)
    assert res.exit_code == 2, res.output
    first = res.output.splitlines()[0]
    assert first.startswith(f"afpform: {sf}:{line}:{col}: "), first
    assert msg in first and "Traceback" not in res.output


def test_missing_deck_key_and_missing_file(tmp_path):
    sf = tmp_path / "s.yaml"
    sf.write_text("grid: {a: [1]}\n")
    res = invoke(sf)
    assert res.exit_code == 2 and f"{sf}:1:1: error at <root>: missing required key 'deck'" \
        in res.output
    res = invoke(tmp_path / "none.yaml")
    assert res.exit_code == 2 and "cannot read the sweep file" in res.output


# ================================================================================ summary

def test_extract_summary_reductions(tmp_path):
    t = np.array([0.0, 1.0, 2.0])
    disp = np.array([[[0, 0, 0], [0, 0, 0]],
                     [[1, 0, -1], [3, 0, -3]],
                     [[2, 0, 5], [4, 0, -7]]], dtype=float)
    with HistoryWriter(tmp_path / "results.h5", {}) as w:
        w.add_series("nodes/tip/displacement", (2, 3), columns=["x", "y", "z"])
        w.add_series("energy/kinetic")
        for i in range(3):
            w.append(t[i], {"nodes/tip/displacement": disp[i], "energy/kinetic": [np.nan, 1, 4][i]})
        w.write_summary({"status": "completed"})
    items = [
        SummaryItem("a", "final", series="nodes/tip/displacement", component="z"),
        SummaryItem("b", "final", series="nodes/tip/displacement", component=[1, 2]),
        SummaryItem("c", "min", series="nodes/tip/displacement", component=2),
        SummaryItem("d", "absmax", series="nodes/tip/displacement", component=2, combine="mean"),
        SummaryItem("e", "mean", series="energy/kinetic"),
        SummaryItem("f", "final", series="energy/kinetic"),
        SummaryItem("g", "max", series="nope"),
        SummaryItem("h", "max", series="energy/kinetic", component=1),
        SummaryItem("i", "absmax", series="nodes/tip/displacement"),
    ]
    vals, problems = extract_summary(tmp_path, items)
    assert vals["a"] == -1.0 and vals["b"] == -7.0 and vals["c"] == -7.0
    assert vals["d"] == 2.0 and vals["e"] == 2.5 and vals["f"] == 4.0 and vals["i"] == 7.0
    assert math.isnan(vals["g"]) and math.isnan(vals["h"])
    assert len(problems) == 2 and "series 'nope' not in results.h5" in problems[0]


# ================================================================================ cells above a threshold

def _grid(nx, ny, dx, dy, z=0.0):
    """Points (rotated out of the xy plane about the x axis by 30 deg, so areas are checked in
    3-D) and quads of an nx x ny cell grid; cell (i, j) is number j * nx + i."""
    i, j = np.meshgrid(np.arange(nx + 1), np.arange(ny + 1), indexing="xy")
    c, s = np.cos(np.radians(30)), np.sin(np.radians(30))
    y = j.ravel() * dy
    pts = np.stack([i.ravel() * dx, c * y - s * z, s * y + c * z], axis=1)
    n = lambda a, b: b * (nx + 1) + a  # noqa: E731
    ci, cj = np.meshgrid(np.arange(nx), np.arange(ny), indexing="xy")
    ci, cj = ci.ravel(), cj.ravel()
    conn = np.stack([n(ci, cj), n(ci + 1, cj), n(ci + 1, cj + 1), n(ci, cj + 1)], axis=1)
    return pts, conn


def _results_with_frame(folder: Path, parts: list[str], pts, conn, cell: dict, point: dict):
    from afpform.output import FrameWriter
    fw = FrameWriter(folder, "f", conn)
    rel = fw.write(1.0, pts, point, cell)
    with HistoryWriter(folder / "results.h5", {"parts": json.dumps(parts)}) as w:
        w.add_series("energy/kinetic")
        w.append(1.0, {"energy/kinetic": 0.0})
        w.add_frame(1.0, rel)
        w.write_summary({"status": "completed"})


def test_cells_above_threshold_count_area_and_regions(tmp_path):
    """count_above, area_above, regions_above (with part and min_cells) against the cell
    count, the cells' area dx dy (a grid tilted out of plane), and scipy's labelling of the
    same mask on the grid with 8-connectivity (cells sharing a node)."""
    ndimage = pytest.importorskip("scipy.ndimage")
    nx, ny, dx, dy = 24, 18, 1.5, 0.8
    pa, ca = _grid(nx, ny, dx, dy)
    pb, cb = _grid(nx, ny, dx, dy, z=5.0)
    pts = np.concatenate([pa, pb])
    conn = np.concatenate([ca, cb + len(pa)])
    # a triangle (degenerate quad) among the quads of ply b: the frame holds three cell
    # blocks (quads, a triangle, quads), which must line up with the cell arrays again
    conn[nx * ny + 40, 3] = conn[nx * ny + 40, 2]
    rng = np.random.default_rng(7)
    wa = rng.uniform(0.0, 20.0, nx * ny)
    # a diagonal chain of cells that touch at corners only: one region by node sharing
    for k in range(6):
        wa[(2 + k) * nx + 3 + k] = 30.0
    wb = np.full(nx * ny, 1.0)
    wb[[5, 40, 41]] = 50.0              # ply "b": one lone cell, one pair
    wr = np.concatenate([wa, wb])
    wr[3] = np.nan                      # NaN is never above
    part_id = np.repeat([0, 1], nx * ny).astype(np.int32)
    _results_with_frame(tmp_path, ["a", "b"], pts, conn,
                        {"wrinkle": wr, "part_id": part_id,
                         "pair": np.stack([wr, -wr], axis=1)},
                        {"h": pts[:, 2]})
    th = 17.0
    items = [
        SummaryItem("n_all", "count_above", frame_field="wrinkle", threshold=th),
        SummaryItem("n_a", "count_above", frame_field="wrinkle", threshold=th, part="a"),
        SummaryItem("area_a", "area_above", frame_field="wrinkle", threshold=th, part="a"),
        SummaryItem("reg_a", "regions_above", frame_field="wrinkle", threshold=th, part="a"),
        SummaryItem("reg_a3", "regions_above", frame_field="wrinkle", threshold=th, part="a",
                    min_cells=3),
        SummaryItem("reg_b", "regions_above", frame_field="wrinkle", threshold=th, part="b"),
        SummaryItem("reg_b2", "regions_above", frame_field="wrinkle", threshold=th, part="b",
                    min_cells=2),
        SummaryItem("max_b", "max", frame_field="wrinkle", part="b"),
        SummaryItem("area_b", "area_above", frame_field="wrinkle", threshold=th, part="b"),
        SummaryItem("chain", "regions_above", frame_field="wrinkle", threshold=25.0, part="a"),
        SummaryItem("pts_b", "count_above", frame_field="h", threshold=0.0, part="b"),
        SummaryItem("comp", "count_above", frame_field="pair", threshold=th, component=1),
        SummaryItem("no_comp", "count_above", frame_field="pair", threshold=th),
        SummaryItem("no_part", "max", frame_field="wrinkle", part="c"),
        SummaryItem("pt_area", "area_above", frame_field="h", threshold=0.0),
    ]
    vals, problems = extract_summary(tmp_path, items)
    mask = np.nan_to_num(wa, nan=0.0) > th
    mask[3] = False
    lab_a, n_a = ndimage.label(mask.reshape(ny, nx), structure=np.ones((3, 3)))
    sizes = np.bincount(lab_a.ravel())[1:]
    assert vals["n_a"] == mask.sum() and vals["n_all"] == mask.sum() + 3
    assert vals["area_a"] == pytest.approx(mask.sum() * dx * dy, rel=1e-12)
    assert vals["reg_a"] == n_a and n_a > 5
    assert vals["reg_a3"] == np.count_nonzero(sizes >= 3) < n_a
    assert vals["reg_b"] == 2 and vals["reg_b2"] == 1 and vals["max_b"] == 50.0
    assert vals["area_b"] == pytest.approx(2.5 * dx * dy, rel=1e-12)
    assert vals["chain"] == 1
    # the points of part b's cells: all lie above z = 0 (its grid sits 5 above a's)
    assert vals["pts_b"] == (nx + 1) * (ny + 1)
    assert vals["comp"] == 0
    for k in ("no_comp", "no_part", "pt_area"):
        assert math.isnan(vals[k])
    text = "\n".join(problems)
    assert "has 2 components: choose one with 'component'" in text
    assert "part 'c' is not a deformable part of this run (parts: a, b)" in text
    assert "needs a cell field; 'h' is point data" in text


def test_region_labels_numbering():
    from afpform.post.cell_regions import region_labels
    _, conn = _grid(5, 1, 1.0, 1.0)
    lab = region_labels(conn, np.array([True, False, True, True, False]))
    assert lab.tolist() == [0, -1, 1, 1, -1]
    assert region_labels(conn, np.zeros(5, bool)).tolist() == [-1] * 5


BAD_ABOVE = [
    ("no threshold", "  x: {frame_field: wrinkle, reduce: regions_above}\n", 3, 3,
     "missing 'threshold'"),
    ("threshold without above", "  x: {frame_field: wrinkle, reduce: max, threshold: 2}\n", 3,
     42, "'threshold' goes with reduce: count_above, area_above, regions_above"),
    ("min_cells on count", "  x: {frame_field: w, reduce: count_above, threshold: 1, "
     "min_cells: 2}\n", 3, 58, "'min_cells' goes with reduce: regions_above"),
    ("bad min_cells", "  x: {frame_field: w, reduce: regions_above, threshold: 1, "
     "min_cells: 0}\n", 3, 71, "expected a whole number >= 1, found number 0"),
    ("part on series", "  x: {series: dt, reduce: max, part: ply1}\n", 3, 32,
     "'part' goes with 'frame_field'"),
    ("above on series", "  x: {series: dt, reduce: area_above, threshold: 1}\n", 3, 27,
     "expected one of final, max, min, absmax, mean, found string 'area_above'"),
]


@pytest.mark.parametrize("case", BAD_ABOVE, ids=[b[0] for b in BAD_ABOVE])
def test_bad_threshold_reduce_exit_2(tmp_path, case):
    _, body, line, col, msg = case
    sf = write_sweep(tmp_path, "summary:\n" + body)
    res = invoke(sf)
    assert res.exit_code == 2, res.output
    first = res.output.splitlines()[0]
    assert first.startswith(f"afpform: {sf}:{line}:{col}: "), first
    assert msg in first and "Traceback" not in res.output
