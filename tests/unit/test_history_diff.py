"""``afpform diff NEW REF`` and :mod:`afpform.post.history_diff` on synthetic results files."""

from __future__ import annotations

import csv
import math

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

from afpform.output import HistoryWriter
from afpform.post.history_diff import (
    DEFAULT_RTOL,
    ResultsFileError,
    assert_matches,
    diff,
    diff_histories,
)


def make_results(path, t, series: dict, status="completed", message=""):
    """A results file with rows at times t; series: name -> (values (nrows, ...), columns)."""
    t = np.asarray(t, dtype=float)
    with HistoryWriter(path, {"title": "synthetic", "units": {"time": "ms"}},
                       flush_interval_s=10) as w:
        for name, (vals, cols) in series.items():
            vals = np.asarray(vals, dtype=float)
            w.add_series(name, 1 if vals.ndim == 1 else vals.shape[1:], columns=cols)
        for i, ti in enumerate(t):
            w.append(float(ti), {name: np.asarray(v, float)[i] for name, (v, _) in series.items()})
        w.write_summary({"status": status, "message": message, "steps": len(t)})
    return path


def standard(t, shift=0.0, kshift=0.0):
    t = np.asarray(t, float)
    disp = np.stack([np.stack([0.1 * t * (n + 1), 0.0 * t, -t * (n + 1)], axis=-1)
                     for n in range(3)], axis=1)  # (nrows, 3 nodes, 3)
    return {
        "energy/kinetic": (np.sin(t) + shift, None),
        "reaction/root/force": (np.stack([t, 2 * t, 3 * t + kshift], axis=-1), ["x", "y", "z"]),
        "nodes/tip/displacement": (disp, ["x", "y", "z"]),
    }


def invoke(*args):
    return CliRunner().invoke(diff, [str(a) for a in args], catch_exceptions=False)


@pytest.fixture
def ref(tmp_path):
    t = np.linspace(0.0, 2.0, 41)
    return make_results(tmp_path / "ref.h5", t, standard(t))


# ================================================================================ library

def test_identical_files_pass_with_zero_deviation(tmp_path, ref):
    t = np.linspace(0.0, 2.0, 41)
    new = make_results(tmp_path / "new.h5", t, standard(t))
    rows = diff_histories(new, ref)
    assert [r.series for r in rows] == sorted(standard(t))
    for r in rows:
        assert r.passed and r.max_abs == 0.0 and r.rel == 0.0 and r.note == ""
        assert r.rtol == DEFAULT_RTOL and r.rows == 41
    assert invoke(new, ref).exit_code == 0


def test_known_offset_same_grid(tmp_path, ref):
    t = np.linspace(0.0, 2.0, 41)
    new = make_results(tmp_path / "new.h5", t, standard(t, shift=0.01))
    (row,) = diff_histories(new, ref, series=["energy/kinetic"])
    assert row.max_abs == pytest.approx(0.01, abs=1e-12)
    scale = np.max(np.abs(np.sin(t)))
    assert row.scale == pytest.approx(scale, abs=1e-15)
    assert row.rel == pytest.approx(0.01 / scale, abs=1e-12)
    assert row.passed  # 0.01 / ~1 < 0.02


def test_offset_on_different_time_grids_linear_is_exact(tmp_path, ref):
    # linear series: interpolation of NEW (coarser, other grid) onto REF's times is exact
    tn = np.linspace(0.0, 2.0, 7)
    new = make_results(tmp_path / "new.h5", tn, standard(tn, kshift=0.01))
    rows = {r.series: r for r in diff_histories(new, ref)}
    f = rows["reaction/root/force"]
    assert f.max_abs == pytest.approx(0.01, abs=1e-12)
    assert f.column == "z"
    assert f.scale == pytest.approx(6.0, abs=1e-12)
    assert rows["nodes/tip/displacement"].max_abs == pytest.approx(0.0, abs=1e-12)


def test_offset_on_different_time_grids_sine_within_interpolation_bound(tmp_path, ref):
    tn = np.linspace(0.0, 2.0, 101)  # h = 0.02
    new = make_results(tmp_path / "new.h5", tn, standard(tn, shift=0.01))
    (row,) = diff_histories(new, ref, series=["energy/kinetic"])
    h = tn[1] - tn[0]
    bound = h * h / 8  # linear interpolation error bound with |sin''| <= 1
    assert abs(row.max_abs - 0.01) <= bound + 1e-12


def test_common_time_range_only(tmp_path, ref):
    tn = np.linspace(0.0, 1.0, 11)  # NEW stopped at t = 1 of 2
    new = make_results(tmp_path / "new.h5", tn, standard(tn), status="failed", message="boom")
    rows = {r.series: r for r in diff_histories(new, ref)}
    r = rows["reaction/root/force"]
    assert r.passed and r.max_abs == pytest.approx(0.0, abs=1e-12)
    assert r.rows == 21 and "only" in r.note
    res = invoke(new, ref)
    assert "status failed (boom)" in res.output
    assert "warning: the NEW run did not complete" in res.output


def test_tolerances_dict_globs_and_abs(tmp_path, ref):
    t = np.linspace(0.0, 2.0, 41)
    new = make_results(tmp_path / "new.h5", t, standard(t, shift=0.05))
    (row,) = diff_histories(new, ref, series=["energy/*"])
    assert not row.passed  # 0.05 / ~1 > 0.02
    (row,) = diff_histories(new, ref, series=["energy/*"], tolerances={"energy/*": 0.1})
    assert row.passed and row.rtol == 0.1
    # last matching pattern wins; an exact name beats patterns
    tols = {"*": 0.1, "energy/*": 0.001}
    (row,) = diff_histories(new, ref, series=["energy/kinetic"], tolerances=tols)
    assert not row.passed and row.rtol == 0.001
    tols["energy/kinetic"] = {"abs": 0.06}
    (row,) = diff_histories(new, ref, series=["energy/kinetic"], tolerances=tols)
    assert row.passed and (row.rtol, row.atol) == (0.0, 0.06)


def test_abs_tolerance_for_a_zero_series(tmp_path):
    t = np.linspace(0, 1, 5)
    ref = make_results(tmp_path / "ref.h5", t, {"dt": (0 * t, None)})
    new = make_results(tmp_path / "new.h5", t, {"dt": (0 * t + 1e-9, None)})
    (row,) = diff_histories(new, ref)
    assert not row.passed and row.scale == 0.0 and math.isinf(row.rel)
    (row,) = diff_histories(new, ref, tolerances={"dt": {"abs": 1e-8}})
    assert row.passed


def test_missing_series_and_empty_selection_fail(tmp_path, ref):
    t = np.linspace(0.0, 2.0, 41)
    s = standard(t)
    del s["reaction/root/force"]
    new = make_results(tmp_path / "new.h5", t, s)
    rows = {r.series: r for r in diff_histories(new, ref)}
    assert not rows["reaction/root/force"].passed
    assert rows["reaction/root/force"].note == "missing in NEW"
    assert rows["energy/kinetic"].passed
    rows = diff_histories(new, ref, series=["contact/*", "nope"])
    assert [r.passed for r in rows] == [False, False]
    res = invoke(new, ref)
    assert res.exit_code == 1
    assert "missing in NEW" in res.output and "1 FAIL" in res.output
    with pytest.raises(AssertionError, match="missing in NEW"):
        assert_matches(new, ref)


def test_nan_rows_are_left_out(tmp_path):
    t = np.linspace(0, 1, 11)
    v = t.copy()
    v[:3] = np.nan  # series added late
    ref = make_results(tmp_path / "ref.h5", t, {"a": (t, None)})
    new = make_results(tmp_path / "new.h5", t, {"a": (v, None)})
    (row,) = diff_histories(new, ref)
    assert row.passed and row.max_abs == pytest.approx(0, abs=1e-15) and row.rows == 8
    assert "only" in row.note  # NEW has no value before t = 0.3


def test_assert_matches_passes(tmp_path, ref):
    t = np.linspace(0.0, 2.0, 41)
    new = make_results(tmp_path / "new.h5", t, standard(t, shift=1e-3))
    rows = assert_matches(new, ref, {"energy/*": 0.01})
    assert len(rows) == 3


# ================================================================================ command

def test_tolerance_failure_exit_1_and_csv(tmp_path, ref):
    t = np.linspace(0.0, 2.0, 41)
    new = make_results(tmp_path / "new.h5", t, standard(t, shift=0.05))
    out_csv = tmp_path / "d.csv"
    res = invoke(new, ref, "--csv", out_csv)
    assert res.exit_code == 1
    assert "FAIL" in res.output and "2 of 3 series pass" in res.output
    rows = list(csv.DictReader(out_csv.open()))
    kin = next(r for r in rows if r["series"] == "energy/kinetic")
    assert kin["passed"] == "False" and float(kin["max_abs"]) == pytest.approx(0.05, abs=1e-12)
    # a looser tolerance file makes it pass
    tf = tmp_path / "tol.yaml"
    tf.write_text('"energy/*": 0.1\nreaction/root/force: {rel: 0.01, abs: 1.0e-9}\n')
    assert invoke(new, ref, "-t", tf).exit_code == 0
    assert invoke(new, ref, "--rtol", "0.1").exit_code == 0
    assert invoke(new, ref, "--series", "reaction/*").exit_code == 0


@pytest.mark.parametrize("case", ["missing", "not_hdf5", "foreign_hdf5", "bad_tol"])
def test_bad_input_exit_2(tmp_path, ref, case):
    new = tmp_path / "new.h5"
    args = [new, ref]
    if case == "not_hdf5":
        new.write_text("hello")
    elif case == "foreign_hdf5":
        with h5py.File(new, "w") as f:
            f["x"] = 1
    elif case == "bad_tol":
        new = make_results(new, [0, 1], {"a": ([0, 1], None)})
        tf = tmp_path / "tol.yaml"
        tf.write_text("a: 0.1\nb: {rel: -1}\n")
        args += ["-t", tf]
    res = invoke(*args)
    assert res.exit_code == 2
    err = res.output.strip()
    assert err.startswith("afpform: ") and "Traceback" not in err and "\n" not in err
    if case == "bad_tol":
        assert "tol.yaml:2:" in err
    elif case == "missing":
        assert "no such file" in err
    else:
        assert "not an" in err
    if case != "bad_tol":
        with pytest.raises(ResultsFileError):
            diff_histories(new, ref)
