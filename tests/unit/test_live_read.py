"""Reading results.h5 while a run writes it (docs/results-format.md, "Reading a running
result"): the writer's sequence lock ``flush_seq`` and ``afpform.output.read_consistent``."""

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

from afpform.output import HistoryWriter, read_consistent, read_histories
from tests.helpers import CLI_DECKS_DIR

LONG = CLI_DECKS_DIR / "long_run.yaml"
TIP = "nodes/tip/displacement"

#: the second process: reads the histories n times while the run goes on, and prints per
#: read the row count and the last row (time, tip displacement)
READER = """
import json, sys, time
from afpform.output import read_histories
path, n = sys.argv[1], int(sys.argv[2])
out = []
for _ in range(n):
    h = read_histories(path, ["nodes/tip/displacement", "energy/kinetic"], timeout_s=20)
    t, u, ke = h["time"], h["nodes/tip/displacement"], h["energy/kinetic"]
    assert len(t) == len(u) == len(ke), (len(t), len(u), len(ke))
    out.append({"nrows": len(t), "time": t.tolist(), "tip": u[-1].tolist() if len(t) else None,
                "ke": ke.tolist()})
    time.sleep(0.05)
print(json.dumps(out))
"""


def read_elsewhere(path: Path, timeout_s: float) -> dict | str:
    """read_histories(path) in another process (the HDF5 library of the writer's own
    process shares its open file and refuses a second open with other locking flags):
    the histories as lists, or "timeout"."""
    code = ("import json, sys\nfrom afpform.output import read_histories\n"
            "try:\n    h = read_histories(sys.argv[1], timeout_s=float(sys.argv[2]))\n"
            "except TimeoutError:\n    print(json.dumps('timeout'))\nelse:\n"
            "    print(json.dumps({k: v.tolist() for k, v in h.items()}))\n")
    r = subprocess.run([sys.executable, "-c", code, str(path), str(timeout_s)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def test_read_waits_for_a_flush_under_way(tmp_path):
    """While a flush is under way (flush_seq odd) read_consistent does not return; once the
    flush is complete it returns the rows of that flush."""
    p = tmp_path / "r.h5"
    w = HistoryWriter(p, {"title": "t"}, flush_interval_s=3600)
    w.add_series("x", 2)
    for i in range(5):
        w.append(0.1 * i, {"x": [i, -i]})
    w.flush()
    assert np.shape(read_elsewhere(p, 5)["x"]) == (5, 2)
    for i in range(5, 9):
        w.append(0.1 * i, {"x": [i, -i]})
    w._begin_write()     # a flush begins: from here the file may change under a reader
    assert read_elsewhere(p, 0.5) == "timeout"
    w.flush()
    h = read_elsewhere(p, 5)
    assert h["time"] == pytest.approx(0.1 * np.arange(9))
    assert [x for x, _ in h["x"]] == list(range(9))
    w.close()
    with h5py.File(p, "r") as f:      # a closed file opens normally, flush_seq even
        assert f.attrs["flush_seq"] % 2 == 0 and f["histories"].attrs["nrows"] == 9


def test_read_consistent_retries_a_torn_read(tmp_path):
    """A read that fails (as one overlapping a flush may) is tried again."""
    p = tmp_path / "r.h5"
    with HistoryWriter(p, {}) as w:
        w.add_series("x")
        w.append(0.0, {"x": 1.0})
    calls = []

    def read(f):
        calls.append(1)
        if len(calls) < 3:
            raise KeyError("torn")
        return float(f["histories/x"][0])
    assert read_consistent(p, read, timeout_s=5) == 1.0 and len(calls) == 3


def test_second_process_reads_the_last_history_step_during_a_run(tmp_path):
    """A run of the cantilever; a second process reads the histories 40 times while it goes
    on. Every read is complete (all series as long as time) and its last row is the row of
    the finished file at that index."""
    out = tmp_path / "out"
    h5 = out / "results.h5"
    env = dict(os.environ, PYTHONUNBUFFERED="1", NUMBA_NUM_THREADS="1")
    run = subprocess.Popen([sys.executable, "-m", "afpform.cli", "run", str(LONG), "--out",
                            str(out), "--no-progress", "--threads", "1"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                           cwd=tmp_path, start_new_session=True)
    try:
        t0 = time.monotonic()
        while not (h5.exists() and _nrows(h5) >= 3):
            assert run.poll() is None, f"run ended early: {run.communicate()}"
            assert time.monotonic() - t0 < 120, "no history rows after 120 s"
            time.sleep(0.2)
        reader = subprocess.run([sys.executable, "-c", READER, str(h5), "40"],
                                capture_output=True, text=True, env=env, timeout=120)
        assert run.poll() is None, "the run ended before the reads did: they were not live"
        run.send_signal(signal.SIGTERM)
        run.communicate(timeout=60)
    finally:
        if run.poll() is None:
            run.kill()
            run.communicate()
    assert reader.returncode == 0, reader.stderr
    reads = json.loads(reader.stdout)
    counts = [r["nrows"] for r in reads]
    assert counts == sorted(counts) and counts[-1] > counts[0], counts
    with h5py.File(h5, "r") as f:
        h = f["histories"]
        n = int(h.attrs["nrows"])
        t, tip, ke = h["time"][:n], h[TIP][:n], h["energy/kinetic"][:n]
    for r in reads:
        k = r["nrows"]
        assert 3 <= k <= n
        assert r["time"] == t[:k].tolist()
        assert r["ke"] == ke[:k].tolist()
        assert r["tip"] == tip[k - 1].tolist()


def _nrows(path: Path) -> int:
    try:
        return len(read_histories(path, [], timeout_s=5)["time"])
    except (OSError, TimeoutError):
        return 0
