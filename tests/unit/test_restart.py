"""Restart files and `afpform run --resume` (afpform/output/restart.py, solver/run.py).

The reference is the run that never stopped: a run continued from its restart file (after
it ended, after a Ctrl-C in the middle of an output interval, after a SIGTERM) must give
the same histories and frames bit for bit on the same thread count, since every array of
the state and every counter of the run loop goes through the file."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

from afpform.cli import main
from afpform.output.restart import (
    RESTART_FILE,
    RestartFileError,
    first_difference,
    read_restart,
)
from afpform.solver.integrator import Integrator
from tests.helpers import CLI_DECKS_DIR, ROOT

EXAMPLES = ROOT / "decks" / "examples"
TACK = EXAMPLES / "tack_peel.yaml"            # ply on ply: tack and friction state
SLED = EXAMPLES / "friction_sled.yaml"        # ply on a rigid plane: stick/slip state
LONG = CLI_DECKS_DIR / "long_run.yaml"
# wall-clock series: the only ones a resumed run may not repeat
WALL = ("run/wall_time", "run/phase_time")


def cli(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=True)


def ok(res, code=0):
    assert res.exit_code == code, f"exit {res.exit_code}:\n{res.output}\n{res.exception!r}"
    assert "Traceback" not in res.output
    return res


def run(deck, out, *extra):
    return cli("run", deck, "--out", out, "--no-progress", "--threads", 1, *extra)


def outputs(out: Path) -> dict:
    """Every history (but the wall-clock ones) to its nrows, the frame list, the summary."""
    res = {}
    with h5py.File(out / "results.h5", "r") as f:
        h = f["histories"]
        n = int(h.attrs["nrows"])

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and name not in WALL:
                res[name] = obj[:n]
        h.visititems(visit)
        res["frames"] = list(zip(f["frames/time"][()].tolist(), f["frames/file"].asstr()[()], strict=True))
        res["summary"] = dict(f["summary"].attrs)
    return res


def assert_same_run(a: Path, b: Path):
    """Histories, frame list and the frames' files of two output folders agree exactly."""
    ra, rb = outputs(a), outputs(b)
    assert sorted(ra) == sorted(rb)
    for name in ra:
        if name in ("frames", "summary"):
            continue
        assert ra[name].shape == rb[name].shape, name
        assert np.array_equal(ra[name], rb[name], equal_nan=True), name
    assert ra["frames"] == rb["frames"]
    for _, rel in ra["frames"]:
        assert (a / rel).read_bytes() == (b / rel).read_bytes(), rel
    for key in ("status", "steps", "time", "energy_error"):
        assert ra["summary"][key] == rb["summary"][key], key


@pytest.fixture(scope="module")
def tack_whole(tmp_path_factory):
    out = tmp_path_factory.mktemp("tack") / "whole"
    ok(run(TACK, out))
    return out


def test_a_completed_run_goes_on_to_a_later_end_time(tack_whole, tmp_path):
    """Run to 0.3 ms, then --resume with the deck's 0.6 ms: the 0.6 ms run, bit for bit."""
    out = tmp_path / "b"
    ok(run(TACK, out, "--set", "control.end_time=0.3"))
    arrays, info = read_restart(out / RESTART_FILE)
    assert info["time"] == pytest.approx(0.3) and info["step"] > 0
    assert info["nframes"] == 4                  # 0, 0.1, 0.2, 0.3
    res = ok(run(TACK, out, "--resume"))
    assert "completed: t = 0.6" in res.output
    assert_same_run(tack_whole, out)
    assert not (out / "results.before-resume.h5").exists()
    with h5py.File(out / "results.h5", "r") as f:
        resumed = json.loads(f["meta"].attrs["resumed"])
    assert [r["time"] for r in resumed] == [pytest.approx(0.3)]


def test_a_run_stopped_between_output_times_resumes_bit_for_bit(tmp_path, monkeypatch):
    """A Ctrl-C after 1 234 steps, in the middle of a history interval: the restart file is
    written there, and the resumed run repeats the uninterrupted one, rigid-tool contact with
    its stick/slip state included."""
    short = ["--set", "control.end_time=10"]
    whole = tmp_path / "whole"
    ok(run(SLED, whole, *short))
    real = Integrator.advance
    stop_at = 1234

    def advance(self, t_target, max_steps=1 << 62):
        if self.steps >= stop_at:
            raise KeyboardInterrupt
        return real(self, t_target, min(max_steps, stop_at - self.steps))

    out = tmp_path / "cut"
    monkeypatch.setattr(Integrator, "advance", advance)
    res = run(SLED, out, *short)
    monkeypatch.undo()
    ok(res, 130)
    assert "--resume" in res.output
    _, info = read_restart(out / RESTART_FILE)
    assert info["step"] == stop_at
    with h5py.File(out / "results.h5", "r") as f:
        assert f["summary"].attrs["status"] == "interrupted"
        t = f["histories/time"][()]
    # the interrupted file ends with a row at the interrupt, off the 0.5 ms grid
    assert t[-1] == pytest.approx(info["time"]) and abs(t[-1] / 0.5 - round(t[-1] / 0.5)) > 1e-6
    ok(run(SLED, out, *short, "--resume"))
    assert_same_run(whole, out)


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL], ids=["SIGTERM", "SIGKILL"])
def test_a_killed_run_goes_on_from_its_restart_file(tmp_path, sig):
    """SIGTERM (timeout, a batch scheduler) ends a run like a Ctrl-C: exit 143, summary
    'interrupted', readable files, a restart file where it stopped. After a SIGKILL (the OOM
    killer, a power cut of the process) the restart file of the last output time is there.
    Either way --resume goes on from it with the rows up to it kept and the frames numbered
    on."""
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "afpform.cli", "run", str(LONG), "--out", str(out),
           "--no-progress", "--threads", "1"]
    t0 = time.monotonic()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=dict(os.environ, PYTHONUNBUFFERED="1"))
    try:
        while not (out / RESTART_FILE).exists() or time.monotonic() - t0 < 3.0:
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() - t0 < 120, "no restart file after 120 s"
            time.sleep(0.1)
        proc.send_signal(sig)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    _, info = read_restart(out / RESTART_FILE)
    with h5py.File(out / "results.h5", "r") as f:
        if sig == signal.SIGTERM:
            assert proc.returncode == 143, (proc.returncode, stdout, stderr)
            assert "terminated (SIGTERM)" in stderr and "Traceback" not in stderr
            assert f["summary"].attrs["status"] == "interrupted"
            assert f["summary"].attrs["message"] == "terminated (SIGTERM)"
        else:
            assert proc.returncode == -signal.SIGKILL
            assert f["summary"].attrs["status"] == "running"
            # the last restart is at an output time, its rows on file
            assert info["time"] / 0.5 == pytest.approx(round(info["time"] / 0.5))
        assert int(f["histories"].attrs["nrows"]) >= info["nrows"]
        before = f["histories/energy/internal"][: info["nrows"]]
    t_r = info["time"]
    end = 0.5 * np.ceil(t_r / 0.5) + 2.0
    ok(run(LONG, out, "--resume", "--set", f"control.end_time={end}"))
    got = outputs(out)
    t = got["time"]
    assert np.all(np.diff(t) > 0) and t[-1] == pytest.approx(end)
    assert np.array_equal(got["energy/internal"][: info["nrows"]], before)
    assert got["summary"]["status"] == "completed"
    names = [rel for _, rel in got["frames"]]
    assert names == [f"frames/long_run_{k:05d}.vtu" for k in range(len(names))]
    assert got["frames"][-1][0] == pytest.approx(end)


def test_resume_errors_name_the_cause(tack_whole, tmp_path):
    # no restart file
    res = ok(run(TACK, tmp_path / "none", "--resume"), 2)
    assert "cannot resume: no restart file" in res.output
    # another deck: the key and where it is
    out = tmp_path / "b"
    ok(run(TACK, out, "--set", "control.end_time=0.1"))
    res = ok(run(TACK, out, "--resume", "--set", "contacts.0.tack=2.0e-2 MPa"), 2)
    assert "contacts.0.tack differs from the deck" in res.output
    # an end time before the restart
    res = ok(run(TACK, out, "--resume", "--set", "control.end_time=0.05"), 2)
    assert "lies before the restart time 0.1" in res.output
    # a default interval follows end_time: named, with the hint to give it
    deck = tmp_path / "nodefault.yaml"
    deck.write_text(TACK.read_text().replace("  histories: {every: 0.002}\n", "")
                    .replace("include: [../", f"include: [{EXAMPLES.parent}/"))
    ok(run(deck, tmp_path / "c", "--set", "control.end_time=0.1"))
    res = ok(run(deck, tmp_path / "c", "--resume"), 2)
    assert "output.histories.every differs" in res.output and "give it in the deck" in res.output


def test_a_run_goes_on_with_a_shorter_step(tack_whole, tmp_path):
    """control.dt_scale may change on --resume (going on past a failure from the last
    restart): the first part is the deck's run, the rest takes more, shorter steps."""
    out = tmp_path / "b"
    ok(run(TACK, out, "--set", "control.end_time=0.3"))
    ok(run(TACK, out, "--resume", "--set", "control.dt_scale=0.45"))
    a, b = outputs(tack_whole), outputs(out)
    _, info = read_restart(out / RESTART_FILE)
    k = int(np.searchsorted(a["time"], 0.3 + 1e-9))
    assert np.array_equal(a["energy/internal"][:k], b["energy/internal"][:k])
    assert np.array_equal(a["time"], b["time"])
    n_first = int(a["run/steps"][k - 1])
    # half the step: twice the steps, less the rounding up of each 0.002 ms history interval
    # to whole steps (ceil(11.1) = 12 of the deck's steps, ceil(22.2) = 23 of the halved ones)
    ratio = (b["run/steps"][-1] - n_first) / (a["run/steps"][-1] - n_first)
    assert 1.85 < ratio <= 2.0, ratio


def test_restart_files_can_be_switched_off(tmp_path):
    out = tmp_path / "o"
    ok(run(TACK, out, "--set", "control.end_time=0.1", "--set", "output.restart.write=false"))
    assert not (out / RESTART_FILE).exists()


def test_restart_file_reader_refuses_other_files(tmp_path):
    bad = tmp_path / "restart.npz"
    bad.write_bytes(b"not a zip")
    with pytest.raises(RestartFileError, match="cannot read"):
        read_restart(bad)
    np.savez(bad, x=np.zeros(3))
    with pytest.raises(RestartFileError, match="not an afpform restart file"):
        read_restart(bad)
    with pytest.raises(RestartFileError, match="no restart file"):
        read_restart(tmp_path / "missing.npz")


def test_first_difference():
    a = {"x": 1, "y": {"z": [1, 2, {"w": 3}]}}
    assert first_difference(a, json.loads(json.dumps(a))) is None
    b = json.loads(json.dumps(a))
    b["y"]["z"][2]["w"] = 4
    assert first_difference(a, b) == ("y", "z", 2, "w")
    b = json.loads(json.dumps(a))
    b["v"] = 0
    assert first_difference(a, b) == ("v",)
    b = json.loads(json.dumps(a))
    b["y"]["z"].append(5)
    assert first_difference(a, b) == ("y", "z")


def test_a_restart_of_an_older_afpform_goes_on_and_says_which_counters_start_anew(tmp_path):
    """A restart file and results.h5 of an afpform from before the tools' and gravity's work
    counters (a shorter run-counter array sc, no energy/tools history; made here from a run
    of this one by cutting them out) still resume: the steps are those of the run that never
    stopped, the new history is NaN before the resume time and counts from it, and the run
    says so."""
    whole, out = tmp_path / "whole", tmp_path / "old"
    # the plane rises at 0.002 / 40 mm/ms against the pressed sled: the tool does work (the
    # first 16 ms of the deck's 40, stopped at 8)
    lift = ("--set", "curves.lift={x: [0, 40], y: [0, 1]}",
            "--set", "parts.plane.rigid.motion={uz: {curve: lift, scale: 0.002}}",
            "--set", "control.end_time=16")
    ok(run(SLED, whole, *lift))
    ok(run(SLED, out, *lift, "--set", "control.end_time=8"))
    arrays, info = read_restart(out / RESTART_FILE)
    from afpform.solver import kernels as K
    arrays["sc"] = arrays["sc"][:K.SC_WTOOL]            # the older array
    np.savez(out / RESTART_FILE, **arrays, __info__=np.array(json.dumps(info)))
    with h5py.File(out / "results.h5", "a") as f:
        assert "energy/tools" in f["histories"]
        del f["histories/energy/tools"]
    res = ok(run(SLED, out, "--resume", *lift))
    assert "made by an older afpform" in res.output and "energy/tools" in res.output
    a, b = outputs(whole), outputs(out)
    t = a["time"]
    assert np.array_equal(t, b["time"])
    for name in a:
        if name not in ("frames", "summary", "energy/tools"):
            assert np.array_equal(a[name], b[name], equal_nan=True), name
    k = int(np.searchsorted(t, 8.0 + 1e-9))             # the rows after the restart time
    assert np.isnan(b["energy/tools"][:k]).all()
    # the tool's work: the normal force p A (the pressure ramped over 0-5 ms) times the
    # plane's rise at 0.002 / 40 mm/ms, over the run: p A 5e-5 (16 - 2.5) = 5.297e-8 J
    assert a["energy/tools"][-1] == pytest.approx(7.848e-5 * 5e-5 * 13.5, rel=0.02)
    w0 = a["energy/tools"][k - 1]
    assert w0 > 0.0
    assert np.allclose(b["energy/tools"][k:], a["energy/tools"][k:] - w0, rtol=1e-12, atol=1e-15)


def test_kept_restart_files_take_a_run_up_again_before_an_event(tack_whole, tmp_path):
    """output.restart.keep = 3: the three newest restart files stay as restart-t<time>.npz
    (restart.npz the newest under a second name); --resume-from an older one goes on from
    there, and the run is the one that never stopped, bit for bit; the kept files of the
    continuation it replaces go; a missing file is an input error."""
    out = tmp_path / "k"
    keep = ("--set", "output.restart.keep=3", "--set", "output.restart.every=0.1")
    ok(run(TACK, out, *keep))
    from afpform.output.restart import numbered_restarts
    kept = numbered_restarts(out)
    assert [t for t, _ in kept] == pytest.approx([0.4, 0.5, 0.6])
    assert os.path.samefile(kept[-1][1], out / RESTART_FILE)
    _, info = read_restart(kept[0][1])
    assert info["time"] == pytest.approx(0.4)
    res = ok(run(TACK, out, *keep, "--resume-from", kept[0][1]))
    assert "completed: t = 0.6" in res.output
    assert_same_run(tack_whole, out)
    assert [t for t, _ in numbered_restarts(out)] == pytest.approx([0.4, 0.5, 0.6])
    res = ok(run(TACK, out, "--resume-from", out / "restart-t9.npz"), 2)
    assert "cannot resume: no restart file" in res.output and "--resume-from" in res.output
