"""``afpform sweep SWEEP.yaml``: run a deck over a grid of ``--set`` overrides.

The sweep file format, the run folders, ``summary.csv``, resuming and Dask clusters are
described in docs/sweep.md. In short: every run is ``afpform run DECK --set ... --out
OUT/<run name>`` in its own subprocess (``NUMBA_NUM_THREADS`` = threads, output captured
to ``run.log``), a few at a time on this machine or as tasks on a Dask distributed cluster;
``OUT/summary.csv`` gets one row per run with its overrides, status and the scalar results
asked for under ``summary:``. A second ``afpform sweep`` skips runs that completed with the
same deck and overrides.

Exit codes: 0 every run completed, 1 some run failed or was interrupted, 2 bad sweep file
or options (file:line:col, no traceback), 130 the sweep was interrupted (Ctrl-C).
"""

from __future__ import annotations

import csv
import datetime as _dt
import difflib
import hashlib
import itertools
import json
import math
import os
import re
import shlex
import signal
import socket
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import click

from ..deck.yaml_marks import MarkMap, describe_value, make_excerpt, parse_scalar, parse_yaml
from ..errors import DeckError
from ..output.restart import RESTART_FILE
from ..post.cell_regions import cell_areas, regions_above

__all__ = ["Sweep", "Run", "SummaryItem", "SweepError", "load_sweep", "plan_runs", "execute_run",
           "extract_summary", "run_sweep", "sweep"]

TOP_KEYS = ("deck", "out", "grid", "zip", "set", "workers", "threads", "scheduler", "summary",
            "timeout_s")
SUMMARY_KEYS = ("series", "frame_field", "reduce", "component", "combine", "frame", "part",
                "threshold", "min_cells")
REDUCES = ("final", "max", "min", "absmax", "mean")
#: frame-field reductions against a threshold (post.cell_regions): how many cells (points),
#: their area, how many connected regions of them
ABOVE = ("count_above", "area_above", "regions_above")
COMBINES = ("mean", "max", "min", "absmax", "sum")
#: summary.csv columns besides the varied keys and the summary quantities
RESERVED = ("run", "status", "exit_code", "wall_s", "reused", "message")

RUN_FILE = "sweep_run.json"
LOG_FILE = "run.log"
RESULTS_FILE = "results.h5"
SUMMARY_FILE = "summary.csv"
FAILED_FILE = "failed.txt"
LOG_TAIL = 10
MAX_NAME = 120


# ================================================================================ data

class SweepError(Exception):
    """A problem of the sweep itself that is not in the sweep file (exit code 2)."""


@dataclass
class SummaryItem:
    """One scalar of summary.csv: a reduced history series or frame field."""

    name: str
    reduce: str
    series: str | None = None
    frame_field: str | None = None
    component: object = None   # None, int, str (column name), or [i, j]
    combine: str | None = None
    frame: int = -1
    part: str | None = None          # frame fields: the cells (points) of this part only
    threshold: float | None = None   # count_above, area_above, regions_above
    min_cells: int = 1               # regions_above: smaller regions do not count


@dataclass
class Sweep:
    """A loaded sweep file (paths resolved)."""

    path: Path
    deck: Path
    out: Path
    axes: list[list[tuple[str, list]]]   # each axis: [(key, values)], values varied together
    fixed: list[tuple[str, object]]
    workers: int | None = None
    threads: int = 1
    scheduler: str | None = None
    summary: list[SummaryItem] = field(default_factory=list)
    timeout_s: float | None = None

    @property
    def varied_keys(self) -> list[str]:
        return [k for axis in self.axes for k, _ in axis]


@dataclass
class Run:
    """One run of a sweep."""

    index: int
    name: str
    values: dict          # varied key -> value (as in the sweep file)
    overrides: list[str]  # every --set text, fixed ones first
    dir: Path

    def job(self, sw: Sweep) -> dict:
        """What a worker needs to execute the run (plain types only: picklable, JSON)."""
        return {"name": self.name, "index": self.index, "dir": str(self.dir),
                "deck": str(sw.deck), "overrides": list(self.overrides),
                "values": {k: override_text(v) for k, v in self.values.items()},
                "threads": int(sw.threads), "timeout_s": sw.timeout_s}


# ================================================================================ loading

def _display(p: Path) -> str:
    try:
        return str(p.relative_to(Path.cwd()))
    except ValueError:
        return str(p)


class _Src:
    """A parsed sweep file with its marks, for located errors."""

    def __init__(self, path: Path, text: str, marks: MarkMap):
        self.path, self.text, self.marks = path, text, marks
        self.name = _display(path)

    def error(self, keypath, message: str, at: str = "value") -> DeckError:
        m, _ = self.marks.lookup(tuple(keypath), prefer=at)
        if m is None:
            return DeckError(message, file=self.name, keypath=tuple(keypath))
        return DeckError(message, file=self.name, line=m.line, col=m.col, keypath=tuple(keypath),
                         excerpt=make_excerpt(self.text, m.line, m.col))


def _did_you_mean(word: str, choices) -> str:
    m = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return f" (did you mean '{m[0]}'?)" if m else ""


def _check_key(src: _Src, kp: tuple, key) -> str:
    segs = key.split(".") if isinstance(key, str) else []
    if not isinstance(key, str) or "=" in key or not key.strip() or \
            any(not s.strip() or s != s.strip() for s in segs):
        raise src.error(kp, f"'{key}' is not a deck key path (expected e.g. control.end_time)",
                        at="key")
    return key


def _pos_int(src: _Src, kp, v, what: str) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or v < 1:
        raise src.error(kp, f"{what} must be a whole number >= 1, found {describe_value(v)}")
    return v


def load_sweep(path) -> Sweep:
    """Read and check a sweep file. Raises DeckError (file:line:col) for every mistake."""
    path = Path(path).expanduser()
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise DeckError(f"cannot read the sweep file: {exc.strerror or exc}",
                        file=_display(path)) from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise DeckError(f"the sweep file is not UTF-8 text ({exc.reason} at byte {exc.start})",
                        file=_display(path)) from None
    path = path.resolve()
    data, marks = parse_yaml(text, _display(path))
    src = _Src(path, text, marks)
    if data is None:
        raise DeckError("the sweep file is empty: expected a mapping with 'deck:' and 'grid:'",
                        file=src.name, line=1, col=1)
    if not isinstance(data, dict):
        raise src.error((), f"a sweep file is a mapping (deck, out, grid, ...), found "
                            f"{describe_value(data)}")
    for k in data:
        if k not in TOP_KEYS:
            raise src.error((k,), f"unknown key '{k}'{_did_you_mean(k, TOP_KEYS)}; expected "
                                  f"one of {', '.join(TOP_KEYS)}", at="key")
    base = path.parent

    # deck
    if "deck" not in data:
        raise src.error((), "missing required key 'deck' (the deck file, relative to the "
                            "sweep file)")
    deck = data["deck"]
    if not isinstance(deck, str) or not deck.strip():
        raise src.error(("deck",), f"expected the path of a deck file, found {describe_value(deck)}")
    deck_path = (base / os.path.expanduser(deck)).resolve()
    if not deck_path.is_file():
        raise src.error(("deck",), f"deck file not found: '{deck}' (looked for {deck_path})")

    # out
    out = data.get("out", f"results/{path.stem}")
    if not isinstance(out, str) or not out.strip():
        raise src.error(("out",), f"expected a folder path, found {describe_value(out)}")
    out_path = (base / os.path.expanduser(out)).resolve()

    seen: dict[str, tuple] = {}

    def claim(kp, key):
        _check_key(src, kp, key)
        if key in seen:
            raise src.error(kp, f"'{key}' is given twice (also at {'.'.join(map(str, seen[key]))})"
                                "; a key can be varied or fixed only once", at="key")
        seen[key] = kp

    def values_list(kp, v):
        if not isinstance(v, list):
            raise src.error(kp, f"expected a list of values, e.g. [1, 2], found {describe_value(v)}")
        if not v:
            raise src.error(kp, "expected a list of at least one value, found an empty list")
        return v

    axes: list[list[tuple[str, list]]] = []
    grid = data.get("grid") or {}
    if not isinstance(grid, dict):
        raise src.error(("grid",), "expected a mapping {deck.key.path: [values]}, found "
                                   f"{describe_value(grid)}")
    for k, v in grid.items():
        claim(("grid", k), k)
        axes.append([(k, values_list(("grid", k), v))])

    zp = data.get("zip") or {}
    groups = [(("zip",), zp)] if isinstance(zp, dict) else None
    if isinstance(zp, list):
        groups = [(("zip", i), g) for i, g in enumerate(zp)]
    if groups is None:
        raise src.error(("zip",), "expected a mapping {key: [values]} of lists of the same length "
                                  f"(or a list of such mappings), found {describe_value(zp)}")
    for gkp, g in groups:
        if not isinstance(g, dict):
            raise src.error(gkp, f"expected a mapping {{key: [values]}}, found {describe_value(g)}")
        if not g:
            continue
        axis = []
        n0 = None
        for k, v in g.items():
            claim(gkp + (k,), k)
            v = values_list(gkp + (k,), v)
            if n0 is None:
                n0 = (k, len(v))
            elif len(v) != n0[1]:
                raise src.error(gkp + (k,), f"zip lists must have the same length: '{k}' has "
                                            f"{len(v)} values, '{n0[0]}' has {n0[1]}")
            axis.append((k, v))
        axes.append(axis)

    fixed = []
    st = data.get("set") or {}
    if not isinstance(st, dict):
        raise src.error(("set",), "expected a mapping {deck.key.path: value}, found "
                                  f"{describe_value(st)}")
    for k, v in st.items():
        claim(("set", k), k)
        fixed.append((k, v))

    workers = data.get("workers")
    if workers is not None:
        workers = _pos_int(src, ("workers",), workers, "workers")
    threads = _pos_int(src, ("threads",), data.get("threads", 1), "threads")
    scheduler = data.get("scheduler")
    if scheduler is not None and (not isinstance(scheduler, str) or not scheduler.strip()):
        raise src.error(("scheduler",), "expected a Dask scheduler address such as "
                                        f"tcp://host:8786, found {describe_value(scheduler)}")
    timeout = data.get("timeout_s")
    if timeout is not None and (isinstance(timeout, bool) or not isinstance(timeout, (int, float))
                                or not timeout > 0):
        raise src.error(("timeout_s",), f"expected a number of seconds > 0, found "
                                        f"{describe_value(timeout)}")

    summary = _load_summary(src, data.get("summary") or {}, set(seen))
    return Sweep(path, deck_path, out_path, axes, fixed, workers, threads,
                 scheduler.strip() if scheduler else None, summary,
                 float(timeout) if timeout is not None else None)


def _load_summary(src: _Src, sm, varied: set) -> list[SummaryItem]:
    if not isinstance(sm, dict):
        raise src.error(("summary",), "expected a mapping {column name: {series: ..., reduce: "
                                      f"...}}, found {describe_value(sm)}")
    items = []
    for name, spec in sm.items():
        kp = ("summary", name)
        if name in RESERVED or name in varied or not name.strip() or \
                any(c in name for c in ",\n\r\""):
            raise src.error(kp, f"'{name}' cannot name a summary column (reserved names: "
                                f"{', '.join(RESERVED)} and the varied keys; no commas or "
                                "quotes)", at="key")
        if not isinstance(spec, dict):
            raise src.error(kp, "expected a mapping such as {series: energy/kinetic, reduce: "
                                f"max}}, found {describe_value(spec)}")
        for k in spec:
            if k not in SUMMARY_KEYS:
                raise src.error(kp + (k,), f"unknown key '{k}'{_did_you_mean(k, SUMMARY_KEYS)}; "
                                           f"expected {', '.join(SUMMARY_KEYS)}", at="key")
        has_s, has_f = "series" in spec, "frame_field" in spec
        if has_s == has_f:
            raise src.error(kp, "give exactly one of 'series' (a history series such as "
                                "energy/kinetic) and 'frame_field' (a frame array)", at="key")
        what = "series" if has_s else "frame_field"
        target = spec[what]
        if not isinstance(target, str) or not target.strip():
            raise src.error(kp + (what,), f"expected a name, found {describe_value(target)}")
        allowed = REDUCES if has_s else tuple(r for r in REDUCES if r != "final") + ABOVE
        if "reduce" not in spec:
            raise src.error(kp, f"missing 'reduce' (one of {', '.join(allowed)})", at="key")
        red = spec["reduce"]
        if red not in allowed:
            extra = " ('final' is for series; a frame field is reduced over its cells)" \
                if red == "final" else ""
            raise src.error(kp + ("reduce",), f"expected one of {', '.join(allowed)}, found "
                                              f"{describe_value(red)}{extra}")
        comp = spec.get("component")
        ok = comp is None or (isinstance(comp, (int, str)) and not isinstance(comp, bool)) or (
            isinstance(comp, list) and 1 <= len(comp) <= 2 and all(
                isinstance(c, (int, str)) and not isinstance(c, bool) for c in comp))
        if not ok:
            raise src.error(kp + ("component",), "expected an index or column name (e.g. 2 or "
                                                 "z), or [node, component], found "
                                                 f"{describe_value(comp)}")
        comb = spec.get("combine")
        if comb is not None and comb not in COMBINES:
            raise src.error(kp + ("combine",), f"expected one of {', '.join(COMBINES)}, found "
                                               f"{describe_value(comb)}")
        frame = spec.get("frame", -1)
        if not has_f and "frame" in spec:
            raise src.error(kp + ("frame",), "'frame' goes with 'frame_field'", at="key")
        if isinstance(frame, bool) or not isinstance(frame, int):
            raise src.error(kp + ("frame",), f"expected a frame number (0 the first, -1 the "
                                             f"last), found {describe_value(frame)}")
        part, threshold, min_cells = _load_above(src, kp, spec, has_f, red)
        items.append(SummaryItem(name, red, target.strip("/") if has_s else None,
                                 target if has_f else None, comp, comb, frame, part, threshold,
                                 min_cells))
    return items


def _load_above(src: _Src, kp: tuple, spec: dict, has_f: bool, red: str):
    """(part, threshold, min_cells) of a summary item, checked against its reduce."""
    part = spec.get("part")
    if part is not None:
        if not has_f:
            raise src.error(kp + ("part",), "'part' goes with 'frame_field'", at="key")
        if not isinstance(part, str) or not part.strip():
            raise src.error(kp + ("part",), f"expected a part name, found {describe_value(part)}")
    threshold = spec.get("threshold")
    if red in ABOVE:
        if threshold is None:
            raise src.error(kp, f"missing 'threshold' (reduce: {red} counts the values above it)",
                            at="key")
        if isinstance(threshold, bool) or not isinstance(threshold, (int, float)) \
                or not math.isfinite(threshold):
            raise src.error(kp + ("threshold",), "expected a number, found "
                                                 f"{describe_value(threshold)}")
        threshold = float(threshold)
    elif threshold is not None:
        raise src.error(kp + ("threshold",), f"'threshold' goes with reduce: "
                                             f"{', '.join(ABOVE)}", at="key")
    min_cells = spec.get("min_cells", 1)
    if "min_cells" in spec and red != "regions_above":
        raise src.error(kp + ("min_cells",), "'min_cells' goes with reduce: regions_above",
                        at="key")
    if isinstance(min_cells, bool) or not isinstance(min_cells, int) or min_cells < 1:
        raise src.error(kp + ("min_cells",), "expected a whole number >= 1, found "
                                             f"{describe_value(min_cells)}")
    return (part.strip() if part else None), threshold, min_cells


# ================================================================================ runs

def override_text(value) -> str:
    """The text of a --set value that reads back (with the deck's YAML rules) as ``value``."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and not math.isfinite(value):
        return ".nan" if math.isnan(value) else (".inf" if value > 0 else "-.inf")
    cand = str(value) if isinstance(value, (int, float, str)) else None
    if isinstance(value, float):
        cand = repr(value)
    if cand is not None and cand.strip() == cand and cand:
        try:
            back = parse_scalar(cand)
        except DeckError:
            back = None
        if type(back) is type(value) and back == value:
            return cand
    return json.dumps(value, ensure_ascii=False, separators=(", ", ": "))


def _name_part(text: str) -> str:
    s = re.sub(r"[^A-Za-z0-9._=+\-]+", "_", text)
    return s.strip("_") or "_"


def run_name(index: int, width: int, values: dict) -> str:
    """A stable, readable, file-system-safe folder name: run003_a.b=1_c=x."""
    base = f"run{index:0{width}d}"
    tail = "".join(f"_{_name_part(k)}={_name_part(override_text(v))}" for k, v in values.items())
    name = base + tail
    if len(name) > MAX_NAME:
        h = hashlib.sha1(name.encode()).hexdigest()[:8]
        name = name[: MAX_NAME - 9].rstrip("_") + "_" + h
    return name


def plan_runs(sw: Sweep) -> list[Run]:
    """The runs of a sweep: the cartesian product of the axes, the last axis fastest."""
    combos = list(itertools.product(*[range(len(axis[0][1])) for axis in sw.axes]))
    width = max(3, len(str(len(combos) - 1)))
    fixed = [f"{k}={override_text(v)}" for k, v in sw.fixed]
    runs = []
    for i, combo in enumerate(combos):
        values = {}
        for axis, j in zip(sw.axes, combo, strict=True):
            for k, vals in axis:
                values[k] = vals[j]
        name = run_name(i, width, values)
        ov = fixed + [f"{k}={override_text(v)}" for k, v in values.items()]
        runs.append(Run(i, name, values, ov, sw.out / name))
    return runs


# ================================================================================ one run

def _now() -> str:
    return _dt.datetime.now().astimezone().isoformat(timespec="seconds")


def _write_json(path: Path, data: dict) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    os.replace(tmp, path)


def read_run_record(run_dir) -> dict | None:
    try:
        return json.loads((Path(run_dir) / RUN_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def results_status(run_dir) -> tuple[str | None, str]:
    """(status, message) of /summary in the run's results.h5; (None, why) without one."""
    p = Path(run_dir) / RESULTS_FILE
    if not p.is_file():
        return None, "no results.h5"
    try:
        import h5py
        with h5py.File(p, "r", locking=False) as f:
            a = f["summary"].attrs
            st, msg = a.get("status", "unknown"), a.get("message", "")
    except Exception as exc:  # unreadable, truncated, ...
        return None, f"results.h5 unreadable: {exc}"
    st = st.decode() if isinstance(st, bytes) else str(st)
    msg = msg.decode() if isinstance(msg, bytes) else str(msg)
    return st, msg


def log_tail(run_dir, n: int = LOG_TAIL) -> list[str]:
    """The last n non-empty lines of the run's log."""
    try:
        text = (Path(run_dir) / LOG_FILE).read_text(encoding="utf-8", errors="replace")
    except OSError:
        return []
    lines = [ln.rstrip() for ln in text.replace("\r", "\n").splitlines() if ln.strip()]
    return lines[-n:]


def _log_message(run_dir) -> str:
    """The error the run printed: its last 'afpform: ...' line, else its last line."""
    lines = [ln for ln in log_tail(run_dir, 200) if not ln.startswith("# afpform sweep")]
    for ln in reversed(lines):
        if ln.startswith("afpform: "):
            return ln[len("afpform: "):]
    return lines[-1] if lines else ""


class _Procs:
    """The subprocesses running now (local mode), so Ctrl-C can reach them."""

    def __init__(self):
        self.lock = threading.Lock()
        self.procs: set = set()
        self.stop = False


def _afpform_cmd() -> list[str]:
    # afpform/cli.py has an ``if __name__ == "__main__"`` guard
    return [sys.executable, "-m", "afpform.cli"]


def execute_run(job: dict, procs: _Procs | None = None) -> dict:
    """Run one job (see Run.job) in a subprocess; returns its outcome.

    Runs where the job says (a worker of a Dask cluster or this machine): creates the run
    folder, writes sweep_run.json, captures the output in run.log, and classifies the
    outcome from the exit code and the status in results.h5.
    """
    d = Path(job["dir"])
    d.mkdir(parents=True, exist_ok=True)
    resume = resumable(d, job)
    if not resume:
        for stale in (d / RESULTS_FILE, d / RESTART_FILE):
            try:
                stale.unlink()
            except FileNotFoundError:
                pass
    threads = int(job.get("threads") or 1)
    cmd = _afpform_cmd() + ["run", job["deck"]]
    for ov in job["overrides"]:
        cmd += ["--set", ov]
    cmd += ["--out", str(d), "--threads", str(threads), "--no-progress"]
    if resume:
        cmd.append("--resume")
    record = {"afpform_sweep": 1, "name": job["name"], "index": job.get("index"),
              "deck": job["deck"], "overrides": job["overrides"], "values": job.get("values", {}),
              "status": "running", "exit_code": None, "wall_s": None, "message": "",
              "host": socket.gethostname(), "started": _now(), "finished": None,
              "command": shlex.join(cmd)}
    _write_json(d / RUN_FILE, record)

    import afpform
    env = dict(os.environ)
    env["NUMBA_NUM_THREADS"] = str(threads)
    env["PYTHONUNBUFFERED"] = "1"
    root = str(Path(afpform.__file__).resolve().parent.parent)
    env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")

    timeout = job.get("timeout_s")
    t0 = time.perf_counter()
    rc, note = None, ""
    with open(d / LOG_FILE, "w", encoding="utf-8") as log:
        log.write(f"# afpform sweep run {job['name']} on {record['host']} at {record['started']}\n"
                  f"# {record['command']}\n")
        log.flush()
        if procs is not None and procs.stop:
            rc, note = None, "not started: the sweep was interrupted"
        else:
            p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT,
                                 stdin=subprocess.DEVNULL, cwd=str(d), env=env)
            if procs is not None:
                with procs.lock:
                    procs.procs.add(p)
            try:
                try:
                    rc = p.wait(timeout=timeout)
                except subprocess.TimeoutExpired:
                    note = f"timed out after {timeout:g} s (timeout_s)"
                    p.send_signal(signal.SIGINT)  # lets afpform write its results
                    try:
                        rc = p.wait(timeout=30)
                    except subprocess.TimeoutExpired:
                        p.kill()
                        rc = p.wait()
            finally:
                if procs is not None:
                    with procs.lock:
                        procs.procs.discard(p)
    wall = time.perf_counter() - t0

    h5_status, h5_msg = results_status(d)
    if rc is None:
        status, message = "interrupted", note
    elif note:
        status, message = "failed", note
    elif rc == 0 and h5_status == "completed":
        status, message = "completed", ""
    elif rc == 130 or h5_status == "interrupted" or rc == -signal.SIGINT:
        status, message = "interrupted", h5_msg or "interrupted"
    else:
        status = "failed"
        if rc < 0:
            message = f"killed by signal {signal.Signals(-rc).name}" if -rc in signal.valid_signals() \
                else f"killed by signal {-rc}"
        elif rc == 0:
            message = f"exit code 0 but results.h5 says {h5_status or h5_msg}"
        else:
            message = (h5_msg if h5_status == "failed" and h5_msg else "") or _log_message(d) \
                or f"exit code {rc}"
    record.update(status=status, exit_code=rc, wall_s=round(wall, 3), message=message,
                  finished=_now())
    _write_json(d / RUN_FILE, record)
    return {"name": job["name"], "status": status, "exit_code": rc, "wall_s": wall,
            "message": message, "host": record["host"]}


def resumable(run_dir: Path, job: dict) -> bool:
    """An earlier run of the same deck and overrides in run_dir was interrupted (Ctrl-C of the
    sweep, SIGTERM) and left a restart file: the run goes on from it (afpform run --resume)
    instead of starting again. Runs that failed or timed out start again."""
    rec = read_run_record(run_dir)
    return bool(rec and rec.get("status") == "interrupted"
                and rec.get("deck") == job["deck"] and rec.get("overrides") == job["overrides"]
                and (Path(run_dir) / RESTART_FILE).is_file())


def completed_earlier(run: Run, sw: Sweep) -> dict | None:
    """The record of an earlier run of the same deck and overrides that completed, else None."""
    rec = read_run_record(run.dir)
    if not rec or rec.get("status") != "completed":
        return None
    if rec.get("deck") != str(sw.deck) or rec.get("overrides") != run.overrides:
        return None
    st, _ = results_status(run.dir)
    return rec if st == "completed" else None


# ================================================================================ summary

def _index(labels: list[str], c, n: int, what: str) -> int:
    if isinstance(c, str):
        if c in labels:
            return labels.index(c)
        if re.fullmatch(r"-?\d+", c):
            c = int(c)
        else:
            raise ValueError(f"{what} '{c}' not found (columns: {', '.join(labels) or 'none'})")
    if not -n <= c < n:
        raise ValueError(f"{what} {c} out of range (size {n})")
    return c % n


def _combine(a, how: str):
    import numpy as np
    with np.errstate(all="ignore"):
        import warnings
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            if how == "mean":
                return np.nanmean(a, axis=-1)
            if how == "max":
                return np.nanmax(a, axis=-1)
            if how == "min":
                return np.nanmin(a, axis=-1)
            if how == "absmax":
                return np.nanmax(np.abs(a), axis=-1)
            return np.nansum(a, axis=-1)


def _select_entries(a, labels, comp, what: str):
    """Rows of `a` (time or cells first) with the component chosen; (rows, entries) 2-D."""
    shape = a.shape[1:]
    if comp is None:
        return a.reshape(a.shape[0], -1)
    if not shape:
        raise ValueError(f"{what} has one value per row: leave 'component' out")
    if isinstance(comp, list):
        if len(comp) > len(shape):
            raise ValueError(f"{what} has {len(shape)} axes after the first, 'component' "
                             f"{comp} has {len(comp)}")
        if len(comp) == len(shape):
            idx = [_index([], c, n, "index") for c, n in zip(comp[:-1], shape[:-1], strict=True)]
            idx.append(_index(labels, comp[-1], shape[-1], "component"))
            return a[(slice(None), *idx)].reshape(a.shape[0], 1)
        # fewer indices than axes: they index the first axes after time
        idx = [_index([], c, n, "index") for c, n in zip(comp, shape, strict=False)]
        return a[(slice(None), *idx)].reshape(a.shape[0], -1)
    j = _index(labels, comp, shape[-1], "component")
    return a[..., j].reshape(a.shape[0], -1)


def _reduce(v, how: str) -> float:
    import numpy as np
    fin = v[np.isfinite(v)]
    if fin.size == 0:
        return math.nan
    if how == "final":
        return float(fin[-1])
    if how == "max":
        return float(fin.max())
    if how == "min":
        return float(fin.min())
    if how == "absmax":
        return float(np.abs(fin).max())
    return float(fin.mean())


def _series_value(f, item: SummaryItem) -> float:
    import numpy as np
    h = f["histories"]
    if item.series not in h or not hasattr(h[item.series], "shape"):
        raise ValueError(f"series '{item.series}' not in results.h5")
    ds = h[item.series]
    n = int(h.attrs.get("nrows", ds.shape[0]))
    a = np.asarray(ds[:n], dtype=np.float64)
    labels = [c.decode() if isinstance(c, bytes) else str(c) for c in ds.attrs.get("columns", [])]
    e = _select_entries(a, labels, item.component, f"series '{item.series}'")
    if e.shape[1] == 1:
        per_row = e[:, 0]
    else:
        how = item.combine or ("mean" if item.reduce == "final" else item.reduce)
        per_row = _combine(e, how)
    return _reduce(per_row, item.reduce)


def _frame_value(f, run_dir: Path, item: SummaryItem, cache: dict) -> float:
    import meshio
    import numpy as np

    from ..output.vtu import frame_cells
    fr = f["frames"]
    nf = int(fr.attrs.get("nframes", fr["file"].shape[0]))
    if nf == 0:
        raise ValueError("no frames in results.h5")
    if not -nf <= item.frame < nf:
        raise ValueError(f"frame {item.frame} out of range ({nf} frames)")
    rel = fr["file"].asstr()[item.frame % nf]
    if rel not in cache:
        cache[rel] = meshio.read(run_dir / rel)
    m = cache[rel]
    on_cells = item.frame_field in m.cell_data
    if on_cells:
        a = np.concatenate([np.asarray(b) for b in m.cell_data[item.frame_field]])
    elif item.frame_field in m.point_data:
        a = np.asarray(m.point_data[item.frame_field])
    else:
        raise ValueError(f"frame {rel} has no array '{item.frame_field}' (cell data: "
                         f"{', '.join(m.cell_data) or 'none'}; point data: "
                         f"{', '.join(m.point_data) or 'none'})")
    a = np.asarray(a, dtype=np.float64)
    e = _select_entries(a, [], item.component, f"frame field '{item.frame_field}'")
    conn = frame_cells(m)
    if item.part is not None:
        cells = _part_cells(f, m, item.part, rel)
        if on_cells:
            e = e[cells]
        else:
            e = e[np.unique(conn[cells])]
        conn = conn[cells]
    if item.reduce not in ABOVE:
        return _reduce(e.ravel(), item.reduce)
    if e.shape[1] != 1:
        raise ValueError(f"frame field '{item.frame_field}' has {e.shape[1]} components: "
                         f"choose one with 'component' for reduce: {item.reduce}")
    v = e[:, 0]
    with np.errstate(invalid="ignore"):
        above = v > item.threshold
    if item.reduce == "count_above":
        return float(np.count_nonzero(above))
    if not on_cells:
        raise ValueError(f"reduce: {item.reduce} needs a cell field; '{item.frame_field}' is "
                         "point data")
    if item.reduce == "area_above":
        return float(cell_areas(m.points, conn[above]).sum())
    return float(regions_above(conn, v, item.threshold, item.min_cells))


def _part_cells(f, m, part: str, rel: str):
    """Indices of the frame's cells of a deformable part (its part_id, by name from the
    results' `parts` list)."""
    import numpy as np

    from ..output.hdf5 import read_part_names
    names = read_part_names(f) or []
    if part not in names:
        raise ValueError(f"part '{part}' is not a deformable part of this run (parts: "
                         f"{', '.join(names) or 'none'})")
    if "part_id" not in m.cell_data:
        raise ValueError(f"frame {rel} has no part_id array")
    pid = np.concatenate([np.asarray(b) for b in m.cell_data["part_id"]]).ravel()
    return np.flatnonzero(pid == names.index(part))


def extract_summary(run_dir, items: list[SummaryItem]) -> tuple[dict, list[str]]:
    """({name: value}, problems) of the summary quantities of one run (NaN where missing)."""
    run_dir = Path(run_dir)
    out = {it.name: math.nan for it in items}
    problems: list[str] = []
    if not items:
        return out, problems
    try:
        import h5py
        f = h5py.File(run_dir / RESULTS_FILE, "r", locking=False)
    except Exception as exc:
        return out, [f"cannot read results.h5: {exc}"]
    cache: dict = {}
    with f:
        for it in items:
            try:
                out[it.name] = (_series_value(f, it) if it.series is not None
                                else _frame_value(f, run_dir, it, cache))
            except Exception as exc:
                problems.append(f"summary {it.name}: {exc}")
    return out, problems


# ================================================================================ the sweep

@dataclass
class Outcome:
    run: Run
    status: str = "pending"
    exit_code: int | None = None
    wall_s: float = math.nan
    reused: bool = False
    message: str = ""
    values: dict = field(default_factory=dict)


def _fmt(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return "nan" if math.isnan(v) else repr(v)
    return str(v)


def write_summary(sw: Sweep, outcomes: list[Outcome]) -> Path:
    """OUT/summary.csv (one row per run, in run order) and OUT/failed.txt; atomically."""
    sw.out.mkdir(parents=True, exist_ok=True)
    path = sw.out / SUMMARY_FILE
    tmp = path.with_name(path.name + ".tmp")
    keys = sw.varied_keys
    names = [it.name for it in sw.summary]
    with open(tmp, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["run", *keys, "status", "exit_code", "wall_s", "reused", *names, "message"])
        for o in outcomes:
            w.writerow([o.run.name, *(override_text(o.run.values[k]) for k in keys), o.status,
                        _fmt(o.exit_code),
                        "nan" if math.isnan(o.wall_s) else f"{o.wall_s:.3f}",
                        "yes" if o.reused else "no",
                        *(_fmt(o.values.get(n, math.nan)) for n in names), o.message])
    os.replace(tmp, path)
    bad = [o for o in outcomes if o.status not in ("completed", "pending")]
    fpath = sw.out / FAILED_FILE
    if bad:
        fpath.write_text(_failed_report(bad) + "\n", encoding="utf-8")
    elif fpath.exists():
        fpath.unlink()
    return path


def _failed_report(bad: list[Outcome]) -> str:
    lines = [f"{len(bad)} run(s) did not complete:"]
    for o in bad:
        ec = "" if o.exit_code is None else f", exit code {o.exit_code}"
        lines.append(f"\n{o.run.name}: {o.status}{ec}: {o.message}")
        lines.append(f"  folder: {o.run.dir}")
        tail = log_tail(o.run.dir)
        if tail:
            lines.append(f"  last lines of {LOG_FILE}:")
            lines += [f"    {ln}" for ln in tail]
    return "\n".join(lines)


def _apply(o: Outcome, res: dict, sw: Sweep) -> None:
    o.status, o.exit_code, o.wall_s = res["status"], res["exit_code"], float(res["wall_s"])
    o.message = res.get("message", "")
    o.values = {it.name: math.nan for it in sw.summary}
    if o.status == "completed":
        o.values, problems = extract_summary(o.run.dir, sw.summary)
        if problems:
            o.message = "; ".join(filter(None, [o.message, *problems]))


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def run_sweep(sw: Sweep, force: bool = False, echo=click.echo) -> list[Outcome]:
    """Run (or resume) a sweep; returns the outcome of every run. summary.csv is rewritten
    after every finished run. KeyboardInterrupt propagates after the summary is written."""
    runs = plan_runs(sw)
    outcomes = [Outcome(r) for r in runs]
    todo: list[Outcome] = []
    for o in outcomes:
        rec = None if force else completed_earlier(o.run, sw)
        if rec is not None:
            o.reused = True
            _apply(o, {"status": "completed", "exit_code": rec.get("exit_code", 0),
                       "wall_s": rec.get("wall_s") if rec.get("wall_s") is not None
                       else math.nan, "message": ""}, sw)
            echo(f"{o.run.name}: completed earlier, skipped")
        else:
            todo.append(o)
    sw.out.mkdir(parents=True, exist_ok=True)
    write_summary(sw, outcomes)
    n = len(todo)
    if sw.scheduler and sw.scheduler != "local":
        where = f"on the Dask cluster at {sw.scheduler}"
    else:
        workers = sw.workers or max(1, _cores() // max(sw.threads, 1))
        where = f"with {min(workers, max(n, 1))} local process(es)"
    echo(f"sweep {_display(sw.path)}: {len(runs)} run(s), {len(runs) - n} completed earlier, "
         f"{n} to run {where} x {sw.threads} thread(s); results in {_display(sw.out)}")
    done = [0]
    lock = threading.Lock()

    def finished(o: Outcome, res: dict):
        with lock:
            _apply(o, res, sw)
            done[0] += 1
            msg = f"[{done[0]}/{n}] {o.run.name}: {o.status} ({o.wall_s:.1f} s)"
            if o.status != "completed":
                msg += f", exit code {o.exit_code}: {o.message}" if o.exit_code is not None \
                    else f": {o.message}"
            echo(msg)
            write_summary(sw, outcomes)

    try:
        if todo:
            if sw.scheduler and sw.scheduler != "local":
                _run_dask(sw, todo, finished)
            else:
                _run_local(sw, todo, finished, workers)
    finally:
        write_summary(sw, outcomes)
    return outcomes


def _run_local(sw: Sweep, todo: list[Outcome], finished, workers: int) -> None:
    from concurrent.futures import ThreadPoolExecutor, as_completed

    procs = _Procs()
    ex = ThreadPoolExecutor(max_workers=min(workers, len(todo)))
    futs = {ex.submit(execute_run, o.run.job(sw), procs): o for o in todo}
    try:
        for fut in as_completed(futs):
            finished(futs[fut], _result_or_failure(fut, futs[fut]))
    except KeyboardInterrupt:
        procs.stop = True
        for fut in futs:
            fut.cancel()
        # a Ctrl-C in the terminal reaches the runs too (one process group); only runs
        # still going after a grace period get a SIGINT of their own (a second one could
        # cut short the writing of their results)
        grace = time.monotonic() + 3
        with procs.lock:
            running = list(procs.procs)
        for p in running:
            try:
                p.wait(timeout=max(0.0, grace - time.monotonic()))
            except subprocess.TimeoutExpired:
                try:
                    p.send_signal(signal.SIGINT)
                except OSError:
                    pass
        deadline = time.monotonic() + 30
        for fut, o in futs.items():
            if fut.cancelled():
                o.status, o.message = "interrupted", "not started: the sweep was interrupted"
                continue
            try:
                res = fut.result(timeout=max(0.1, deadline - time.monotonic()))
            except Exception:
                with procs.lock:
                    for p in procs.procs:
                        p.kill()
                res = {"status": "interrupted", "exit_code": None, "wall_s": math.nan,
                       "message": "interrupted"}
            if o.status == "pending":
                _apply(o, res, sw)
        ex.shutdown(wait=False, cancel_futures=True)
        raise
    ex.shutdown(wait=True)


def _result_or_failure(fut, o: Outcome) -> dict:
    try:
        return fut.result()
    except Exception as exc:  # an error of the sweep machinery, not of the run
        return {"name": o.run.name, "status": "failed", "exit_code": None, "wall_s": math.nan,
                "message": f"could not execute the run: {type(exc).__name__}: {exc}"}


def _run_dask(sw: Sweep, todo: list[Outcome], finished) -> None:
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise SweepError("a scheduler address needs Dask distributed: pip install "
                         "'afpform[cluster]' (or run without a scheduler)") from None
    try:
        client = Client(sw.scheduler, timeout="15s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise SweepError(f"cannot connect to the Dask scheduler at {sw.scheduler}: "
                         f"{exc}") from None
    futs = {}
    token = hashlib.sha1(f"{sw.out}{time.time()}".encode()).hexdigest()[:8]
    try:
        for o in todo:
            fut = client.submit(execute_run, o.run.job(sw), key=f"afpform-{o.run.name}-{token}",
                                pure=False)
            futs[fut] = o
        for fut in as_completed(list(futs)):
            finished(futs[fut], _result_or_failure(fut, futs[fut]))
    except KeyboardInterrupt:
        for fut, o in futs.items():
            if o.status == "pending":
                fut.cancel()
                o.status = "interrupted"
                o.message = "cancelled: the sweep was interrupted (the run may still be going)"
        raise
    finally:
        client.close()


# ================================================================================ command

def _dry_run(sw: Sweep, force: bool, check: bool, echo=click.echo) -> int:
    runs = plan_runs(sw)
    echo(f"sweep {_display(sw.path)}: {len(runs)} run(s) of {_display(sw.deck)} into "
         f"{_display(sw.out)}")
    if sw.fixed:
        echo("fixed: " + " ".join(f"--set {k}={override_text(v)}" for k, v in sw.fixed))
    bad = 0
    for r in runs:
        state = "run"
        if not force and completed_earlier(r, sw) is not None:
            state = "skip (completed earlier)"
        line = f"{r.name}: {state}: " + " ".join(
            f"{k}={override_text(v)}" for k, v in r.values.items())
        if check:
            from ..deck import load_deck
            try:
                load_deck(sw.deck, r.overrides)
            except DeckError as exc:
                bad += 1
                line += f"\n    deck error: {str(exc).splitlines()[0]}"
        echo(line)
    return bad


@click.command("sweep")
@click.argument("sweep_file", metavar="SWEEP.yaml", type=click.Path(dir_okay=False))
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="Dask scheduler address (tcp://host:8786) to run on a cluster; 'local' for "
                   "local processes. Overrides 'scheduler:' of the sweep file.")
@click.option("--workers", type=click.IntRange(min=1), default=None,
              help="Local runs at a time (default: workers of the file, else cores // threads).")
@click.option("--threads", type=click.IntRange(min=1), default=None,
              help="Numba threads per run (default: threads of the file, else 1).")
@click.option("--force", is_flag=True, help="Rerun every run, also those completed earlier.")
@click.option("--dry-run", is_flag=True,
              help="List the runs (and whether each would run or be skipped); run nothing.")
@click.option("--check/--no-check", default=True, show_default=True,
              help="With --dry-run: load the deck with each run's overrides.")
def sweep(sweep_file, scheduler, workers, threads, force, dry_run, check):
    """Run the deck of SWEEP.yaml for every combination of its grid (docs/sweep.md).

    One folder per run under 'out:' with run.log, sweep_run.json and the results;
    summary.csv there lists every run. A second call skips runs that completed.
    Exit 0 all runs completed, 1 some did not, 2 bad sweep file, 130 interrupted.
    """
    try:
        sw = load_sweep(sweep_file)
    except DeckError as exc:
        click.echo(f"afpform: {exc}", err=True)
        sys.exit(2)
    if scheduler is not None:
        sw.scheduler = scheduler.strip() or None
    if workers is not None:
        sw.workers = workers
    if threads is not None:
        sw.threads = threads
    if dry_run:
        bad = _dry_run(sw, force, check)
        if bad:
            click.echo(f"{bad} run(s) have deck errors")
        sys.exit(1 if bad else 0)
    try:
        outcomes = run_sweep(sw, force)
    except (DeckError, SweepError) as exc:
        click.echo(f"afpform: {exc}", err=True)
        sys.exit(2)
    except KeyboardInterrupt:
        click.echo(f"afpform: sweep interrupted; {SUMMARY_FILE} lists what was done; run the "
                   "same command again to resume", err=True)
        sys.exit(130)
    ok = sum(o.status == "completed" for o in outcomes)
    bad = [o for o in outcomes if o.status != "completed"]
    click.echo(f"{ok} of {len(outcomes)} run(s) completed; summary: "
               f"{_display(sw.out / SUMMARY_FILE)}")
    if bad:
        click.echo("")
        click.echo(_failed_report(bad))
    sys.exit(0 if not bad else 1)
