"""Run a deck: build, integrate to each output time, write histories and frames.

Monitors between chunks (PyFR-style): output times are registered up front and
the integrator advances *to* each one; the progress display, the energy check
and the failure handling run in Python between chunks of jitted steps. Every
history row and frame is written as soon as it exists; any exit (success,
SolverError, Ctrl-C, SIGTERM, crash) closes the files with a /summary of what happened.

Restart files (output.restart, afpform.output.restart): the whole state at output times,
at the end and at an interrupt, written without adding steps or output times; a resumed
run (resume=True) rebuilds the model from the same deck, takes the state back, copies the
history rows and frames written up to it into a new results.h5 and goes on: its results
are those of the run that never stopped, bit for bit on the same thread count.
"""

from __future__ import annotations

import json
import logging
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import __version__
from ..errors import DeckError, SolverError
from ..model.model import Model
from ..output.histories import added_mass, define_series, write_history
from . import fields
from .integrator import Integrator
from .interrupts import Terminated, deferred_interrupt
from .setup import build_model

log = logging.getLogger(__name__)



@dataclass
class RunResult:
    status: str                 # completed | failed | interrupted
    out_dir: Path
    steps: int
    time: float
    wall_s: float
    energies: dict
    message: str = ""
    warnings: list = field(default_factory=list)
    phase_s: dict = field(default_factory=dict)    # wall time per phase (Integrator.phase_times + output)


class Progress:
    """Progress on a terminal (one updating line) or plain log lines every 10 s.

    The first chunk of steps carries the kernels' compilation (seconds to minutes on a cold
    numba cache), so the line says "compiling" until it returns, and the rate and ETA are
    measured from its end. The ETA appears only once the rate rests on at least
    MIN_RATE_WALL_S of wall time and MIN_RATE_FRACTION of the run.
    """

    MIN_RATE_WALL_S = 2.0
    MIN_RATE_FRACTION = 0.005

    def __init__(self, end_time: float, enabled: bool, stream=None, t_start: float = 0.0,
                 steps_start: int = 0):
        self.end = end_time
        self.stream = stream if stream is not None else sys.stderr
        self.tty = enabled and hasattr(self.stream, "isatty") and self.stream.isatty()
        self.enabled = enabled
        self.last = 0.0
        self.warm = False                  # has the first chunk (the compilation) returned?
        self.t_wall0 = time.perf_counter()
        self.t_start, self.steps_start = t_start, steps_start    # where the rate is counted from

    def compiling(self):
        """Say that the first steps compile the kernels (call before the first chunk)."""
        if self.enabled:
            self._write("first steps: compiling the kernels, or loading them from the cache ...",
                        newline=not self.tty)

    def update(self, t: float, steps: int, dt: float, force: bool = False):
        now = time.perf_counter()
        if not self.warm:                  # the first chunk returned: count the rate from here
            self.warm = True
            self.t_wall0, self.t_start, self.steps_start = now, t, steps
            self.last = 0.0
        if not self.enabled:
            return
        if not force and now - self.last < (0.25 if self.tty else 10.0):
            return
        self.last = now
        el = now - self.t_wall0
        frac = t / self.end if self.end > 0 else 1.0
        done = (t - self.t_start) / (self.end - self.t_start) if self.end > self.t_start else 1.0
        msg = f"t = {t:.5g} / {self.end:.5g} ({100 * frac:5.1f} %)  step {steps}  dt {dt:.3g}"
        if el >= self.MIN_RATE_WALL_S and steps > self.steps_start:
            msg += f"  {(steps - self.steps_start) / el:,.0f} steps/s"
            if done >= self.MIN_RATE_FRACTION and done < 1.0:
                msg += f"  ETA {el * (1 - done) / done:,.0f} s"
        self._write(msg, newline=force or not self.tty)

    def _write(self, msg: str, newline: bool):
        self.stream.write(("\r" + msg + "   " if self.tty else msg) + ("\n" if newline else ""))
        self.stream.flush()


def output_times(end: float, every: float) -> np.ndarray:
    """0, every, 2 every, ..., end (end always included); every <= 0 gives [0, end]."""
    if every <= 0 or every >= end:
        return np.array([0.0, end])
    n = int(math.floor(end / every + 1e-9))
    ts = every * np.arange(n + 1)
    if end - ts[-1] > 1e-9 * end:
        ts = np.append(ts, end)
    return ts


def run_deck(deck, out_dir: str | Path | None = None, threads: int | None = None,
             progress: bool | None = None, command_line: str = "",
             resume: bool = False, resume_from: str | Path | None = None) -> RunResult:
    """Build and run a validated deck. Raises SolverError after flushing outputs on failure.

    resume: go on from the output folder's restart file (DeckError when there is none or it
    was made with another deck; see module docstring); resume_from: from that restart file
    instead (one of the output folder's kept files, output.restart.keep)."""
    from ..output import FrameWriter, HistoryWriter

    d = deck.data
    control, output = d["control"], d["output"]
    _set_threads(threads if threads is not None else control.get("threads", 0))
    model = build_model(deck)
    out = Path(out_dir) if out_dir is not None else Path(output["dir"])
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise DeckError(f"cannot create the output folder {str(out)!r}: {exc.strerror or exc}",
                        file="--out" if out_dir is not None else str(deck.path),
                        keypath=("output", "dir")) from None
    name = output.get("name") or deck.path.stem
    end = float(control["end_time"])
    integ = Integrator(model, dt_scale=control.get("dt_scale", 0.9), dt_fixed=control.get("dt_fixed") or 0.0,
                       dt_collapse=control.get("dt_collapse", 1e-3))
    warnings = _check_fixed_step(model, integ)
    rinfo = (_resume_state(deck, model, integ, out, end, warnings, resume_from)
             if resume or resume_from is not None else None)
    if rinfo is None:
        for line in integ.initial_penetrations():
            log.warning(line)
            warnings.append(line)
    meta = {"afpform_version": __version__, "title": d.get("title", ""), "units": deck.units,
            "deck_file": str(deck.path), "command_line": command_line, "deck_text": deck.text,
            "deck_resolved": deck.resolved_yaml(),
            "parts": json.dumps(list(model.part_names))}
    old = None
    if rinfo is not None:
        old = _read_earlier_outputs(out, rinfo)
        old["warnings"] = warnings
        meta["resumed"] = json.dumps(old["resumed"] + [{"time": rinfo["time"],
                                                        "step": rinfo["step"],
                                                        "command_line": command_line}])
    hist = HistoryWriter(out / "results.h5", meta)
    frames = FrameWriter(out, name, model.conn)
    from .forming_fields import FormingFields
    forming = FormingFields(model, output["frames"].get("wrinkle_length"),
                            output["frames"].get("delamination_depth"),
                            output["frames"].get("tow_rotation"))
    wall0 = float(rinfo["wall_s"]) if rinfo else 0.0
    series = define_series(hist, model, deck, forming, wall0)
    if rinfo is not None:
        _copy_earlier_outputs(hist, frames, series, old, rinfo)
    h_times = output_times(end, float(output["histories"]["every"]))
    f_times = output_times(end, float(output["frames"]["every"]))
    targets = _merge_times(h_times, f_times, 1e-9 * end)
    show = output.get("progress", True) if progress is None else progress
    prog = Progress(end, show, t_start=integ.time, steps_start=integ.steps)
    prog.compiling()
    energy_limit = float(control.get("energy_error_limit", 0.10))
    t_wall0 = time.perf_counter() - wall0
    restart = _Restarts(out, output["restart"], deck, hist, integ, series, t_wall0,
                        rinfo["time"] if rinfo else 0.0)
    status, message = "completed", ""
    chunk = 64
    try:
        for tgt in targets[targets >= integ.time * (1 - 1e-12)]:
            while True:
                c0 = time.perf_counter()
                done = integ.advance(tgt, chunk) if tgt > integ.time else True
                el = time.perf_counter() - c0
                # aim at ~0.2 s per chunk so Ctrl-C and progress stay responsive
                chunk = int(min(max(chunk * (0.2 / el if el > 0 else 2.0), 16), 1 << 20))
                prog.update(integ.time, integ.steps, integ.dt)
                if done:
                    break
            o0 = time.perf_counter()
            with deferred_interrupt():   # a Ctrl-C here waits for whole rows and frames
                _write_outputs(tgt, hist, frames, integ, model, series, forming, h_times,
                               f_times, end, energy_limit)
                restart.due(tgt, end)
            series.output_s += time.perf_counter() - o0
        prog.update(integ.time, integ.steps, integ.dt, force=True)
    except SolverError as exc:
        status, message = "failed", str(exc)
        _final_outputs(hist, frames, integ, model, series, status, message, t_wall0,
                       forming=forming)
        raise
    except KeyboardInterrupt as exc:
        status, message = "interrupted", ("terminated (SIGTERM)" if isinstance(exc, Terminated)
                                          else "interrupted by the user (Ctrl-C)")
        with deferred_interrupt():       # the state as it stands: whole steps, whole rows
            restart.write()
        _final_outputs(hist, frames, integ, model, series, status, message, t_wall0,
                       forming=forming)
        raise
    except BaseException as exc:
        status, message = "failed", f"internal error: {exc!r}"
        _final_outputs(hist, frames, integ, model, series, status, message, t_wall0, frame=False)
        raise
    _final_outputs(hist, frames, integ, model, series, status, message, t_wall0, frame=False)
    added = added_mass(model, integ)
    if added.sum() > 0:
        warnings.append("mass scaling added " + ", ".join(
            f"{a:.4g} to {p} ({100 * a / max(m, 1e-300):.2f} %)"
            for p, a, m in zip(model.part_names, added, model.part_mass, strict=True) if a > 0))
    return RunResult(status, out, integ.steps, integ.time, time.perf_counter() - t_wall0,
                     integ.energies(), message, warnings,
                     dict(integ.phase_times(), output=series.output_s))



class _Restarts:
    """Writes the restart file (output.restart) at output times `every` apart, at the end and
    on demand (an interrupt); what the run loop needs besides the state goes with it."""

    def __init__(self, out, cfg, deck, hist, integ, series, t_wall0, t_last):
        from ..output.restart import restart_path
        self.path = restart_path(out)
        self.on = bool(cfg["write"])
        self.every = float(cfg["every"])
        self.keep = int(cfg.get("keep", 1))
        self.deck, self.hist, self.integ, self.series = deck, hist, integ, series
        self.t_wall0 = t_wall0
        self.t_last = t_last

    def due(self, tgt, end):
        if tgt >= end * (1 - 1e-12) or tgt - self.t_last >= self.every * (1 - 1e-9):
            self.write()

    def write(self):
        if not self.on or not np.isfinite(self.integ.state.x).all():
            return
        import numba

        from ..output.restart import keep_restart, write_restart
        self.hist.flush()              # the rows it counts are on file before it exists
        s = self.series
        write_restart(self.path, self.integ.state, {
            "afpform_version": __version__, "time": self.integ.time, "step": self.integ.steps,
            "nrows": self.hist.nrows, "nframes": self.hist.nframes,
            "last_step": s.last_step, "last_frame_step": s.last_frame_step,
            "output_s": s.output_s, "wall_s": time.perf_counter() - self.t_wall0,
            "threads": numba.get_num_threads(), "deck": deck_fingerprint(self.deck.data)})
        keep_restart(self.path, self.integ.time, self.keep)
        self.t_last = self.integ.time


# the keys a resumed run may change: they do not enter the steps, or (the step's controls) they
# are what a user changes to go on past a failure from the last restart file before it
RESUME_FREE_KEYS = (("control", "end_time"), ("control", "threads"), ("output", "dir"),
                    ("output", "progress"), ("output", "restart"), ("control", "dt_scale"),
                    ("control", "dt_collapse"), ("control", "energy_error_limit"))
# State arrays that hold nothing between steps, sized by the thread count (solver.state.init_state)
_SCRATCH = ("cbuf", "tacc", "tsc")


def deck_fingerprint(data: dict) -> dict:
    """The deck data as JSON-like values, without the keys a resumed run may change."""
    d = json.loads(json.dumps(data, default=str))
    for sect, key in RESUME_FREE_KEYS:
        d.get(sect, {}).pop(key, None)
    return d


def _resume_state(deck, model, integ, out, end, warnings, path=None) -> dict:
    """Load the restart file of `out` (or `path`) into integ.state; its info. DeckError when
    there is none, it is not readable, it was made with another deck, or it lies past
    end_time."""
    import numba

    from ..output.restart import (
        RestartFileError,
        first_difference,
        read_restart,
        restart_path,
        restore_state,
    )
    given = path
    path = restart_path(out) if path is None else Path(path)
    try:
        arrays, info = read_restart(path)
    except RestartFileError as exc:
        raise DeckError(f"cannot resume: {exc} (a run writes it at output times unless "
                        f"output.restart.write is false; run without --resume to start "
                        f"afresh)", file="--resume" if given is None else "--resume-from") from None
    diff = first_difference(info.get("deck"), deck_fingerprint(deck.data))
    if diff is not None:
        key = ".".join(str(k) for k in diff)
        raise deck.error(diff, f"cannot resume: {key} differs from the deck that {path} was "
                               f"made with (only control.end_time, threads, dt_scale, "
                               f"dt_collapse and energy_error_limit and output.dir, progress "
                               f"and restart may change; an interval left to its default "
                               f"follows end_time: give it in the deck)")
    t = float(info["time"])
    if t > end * (1 + 1e-12):
        raise deck.error(("control", "end_time"), f"cannot resume: control.end_time = {end:g} "
                         f"lies before the restart time {t:g} of {path}")
    try:
        kept, grown = restore_state(integ.state, arrays, _SCRATCH, ("sc",))
    except RestartFileError as exc:
        raise DeckError(f"cannot resume: {exc}", file=str(path)) from None
    if grown:
        warnings.append(f"{path} was made by an older afpform with fewer run counters: the new "
                        f"ones (energy/tools, energy/gravity) count from the resume time {t:g}")
        log.warning(warnings[-1])
    if kept or int(info["threads"]) != numba.get_num_threads():
        warnings.append(f"resumed on {numba.get_num_threads()} threads, the restart was made on "
                        f"{info['threads']}: the results differ from those of an uninterrupted "
                        f"run at the level of rounding")
        log.warning(warnings[-1])
    from ..output.restart import numbered_restarts
    for tk, later in numbered_restarts(out):
        if tk > t * (1 + 1e-12):
            # kept restarts of the continuation this resume replaces: the run writes its
            # own at those times (and they would count as the newest when old ones go)
            later.unlink(missing_ok=True)
            log.info("removed %s (after the resume time)", later)
    integ.resumed()
    log.info("resuming at t = %g, step %d, from %s", t, int(info["step"]), path)
    return info


def _read_earlier_outputs(out: Path, info: dict) -> dict:
    """The history rows and frames of results.h5 up to the restart (what a resumed run keeps),
    read before the new results.h5 replaces it; the old file is kept as
    results.before-resume.h5 until they are copied."""
    import h5py
    path = out / "results.h5"
    n, nf = int(info["nrows"]), int(info["nframes"])
    try:
        with h5py.File(path, "r") as f:
            h = f["histories"]
            have = int(h.attrs.get("nrows", h["time"].shape[0]))
            if have < n or int(f["frames"].attrs.get("nframes", 0)) < nf:
                raise OSError(f"it holds {have} history rows, the restart file counts {n}")
            rows = {"time": np.asarray(h["time"][:n])}

            def visit(name, obj):
                if isinstance(obj, h5py.Dataset) and name != "time":
                    rows[name] = np.asarray(obj[:n])
            h.visititems(visit)
            frames = list(zip(np.asarray(f["frames/time"][:nf]).tolist(),
                              f["frames/file"].asstr()[:nf].tolist(), strict=True))
            resumed = json.loads(f["meta"].attrs.get("resumed", "[]"))
    except (OSError, KeyError, ValueError) as exc:
        raise DeckError(f"cannot resume: the results of the earlier run, {path}, are not "
                        f"readable ({exc})", file="--resume") from None
    backup = out / "results.before-resume.h5"
    os.replace(path, backup)
    return {"rows": rows, "frames": frames, "resumed": resumed, "backup": backup}


def _copy_earlier_outputs(hist, frames, series, old, info):
    """Put the earlier run's rows and frames into the new results.h5 and .pvd, and the run
    loop's bookkeeping where the restart left it."""
    rows = old["rows"]
    names = [name for name, _ in series if name in rows]
    missing = [name for name, _ in series if name not in rows]
    if missing:
        # the earlier run was made by an afpform that did not write these (the deck is the
        # same): NaN before the resume time, and counters (energy/tools, ...) start from it
        old["warnings"].append(f"the earlier results.h5 has no histories {', '.join(missing)} "
                               f"(an older afpform): they are NaN before the resume time "
                               f"{float(info['time']):g}, and the work counters among them "
                               f"count from it")
        log.warning(old["warnings"][-1])
    for i, t in enumerate(rows["time"]):
        hist.append(float(t), {k: rows[k][i] for k in names})
    for t, rel in old["frames"]:
        hist.add_frame(t, rel)
    frames.resume(old["frames"])
    hist.flush()
    old["backup"].unlink()
    series.last_step = int(info["last_step"])
    series.last_frame_step = int(info["last_frame_step"])
    series.output_s = float(info["output_s"])


def _write_outputs(tgt, hist, frames, integ, model, series, forming, h_times, f_times, end,
                   energy_limit):
    """The history row and/or frame due at output time tgt; the energy checks after a row."""
    if np.any(np.isclose(tgt, h_times, rtol=0, atol=1e-9 * end)):
        write_history(hist, integ, series)
        en = integ.energies()
        if integ.time > 0.05 * end and en["relative_error"] > energy_limit:
            raise SolverError(f"energy balance error {en['relative_error']:.3g} exceeds the limit "
                              f"{energy_limit:g} (control.energy_error_limit)", integ.steps,
                              integ.time, integ.hot_spot())
        # stored energy can't be negative: if it is, the scheme is feeding energy
        # into some mode (a step above the true stability limit)
        scale = max(abs(en["external"]), en["kinetic"] + abs(en["internal"]) + en["damping"])
        if (integ.time > 0.05 * end and scale > 0
                and en["internal"] + en["hourglass"] < -energy_limit * scale):
            raise SolverError(f"internal energy {en['internal']:.3g} is negative: numerical "
                              f"instability (reduce control.dt_scale)", integ.steps,
                              integ.time, integ.hot_spot())
    if np.any(np.isclose(tgt, f_times, rtol=0, atol=1e-9 * end)):
        _write_frame(hist, frames, integ, model, series, forming)


def _write_frame(hist, frames, integ, model, series, forming):
    """One frame at the current time: its VTU and .pvd entry, then its /frames row (never
    twice for the same step)."""
    if series.last_frame_step == integ.steps:
        return
    fname = frames.write(integ.time, integ.state.x, *fields.frame_fields(model, integ.state, forming))
    hist.add_frame(integ.time, fname)
    series.last_frame_step = integ.steps


def _merge_times(a, b, tol):
    """Sorted union of two time lists, merging times closer than tol (0.3 vs 0.30000000000000004)."""
    ts = np.sort(np.concatenate([a, b]))
    keep = np.concatenate([[True], np.diff(ts) > tol])
    return ts[keep]


def _set_threads(n):
    import numba
    n = int(n or 0)
    if n <= 0:
        n = numba.config.NUMBA_NUM_THREADS
    numba.set_num_threads(min(n, numba.config.NUMBA_NUM_THREADS))


def _check_fixed_step(model: Model, integ: Integrator) -> list[str]:
    out = []
    if integ.dt_fixed > 0:
        stable = integ.dt_scale * float(np.min(model.dt_elem0))
        if integ.dt_fixed > stable:
            out.append(f"control.dt_fixed = {integ.dt_fixed:g} exceeds the stable step {stable:g} "
                       f"(dt_scale x the smallest element step)")
            log.warning(out[-1])
    return out


def _final_outputs(hist, frames, integ, model, series, status, message, t_wall0, frame=True,
                   forming=None):
    try:
        with deferred_interrupt():   # a second Ctrl-C waits for the last frame and row
            if frame and integ.steps > 0 and np.isfinite(integ.state.x).all():
                _write_frame(hist, frames, integ, model, series, forming)
            if status != "completed" and np.isfinite(integ.state.x).all():
                write_history(hist, integ, series)
        en = integ.energies()
        hist.write_summary({"status": status, "message": message, "steps": integ.steps,
                            "time": integ.time, "wall_time_s": time.perf_counter() - t_wall0,
                            "energy_error": en["relative_error"],
                            "dt_min": float(integ.state.sc[9]),
                            "added_mass": float(added_mass(model, integ).sum()),
                            "phase_time_s": json.dumps(dict(integ.phase_times(),
                                                            output=series.output_s)),
                            "added_mass_per_part": json.dumps(
                                dict(zip(model.part_names, added_mass(model, integ).tolist(),
                                         strict=True))),
                            "physical_mass_per_part": json.dumps(
                                dict(zip(model.part_names, model.part_mass.tolist(), strict=True)))})
    finally:
        hist.close()
