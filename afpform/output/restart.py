"""Restart files: the whole solver state of a run, so that `afpform run --resume` goes on
from it as if the run had never stopped.

One file per output folder, ``<out>/restart.npz`` (numpy's uncompressed npz; with
output.restart.keep = N > 1 the N newest are also kept as ``restart-t<time>.npz``): every array
of :class:`afpform.solver.state.State` under its field name, and ``__info__``, a JSON
string with what the run loop needs besides the arrays (time, step, the rows and frames
already written, wall time so far, the thread count, the deck it was made with). It is
replaced atomically (written to a temporary file, fsync'ed, renamed), so a run killed
while writing one keeps the previous one.

Size: about 1.5 kB per shell with its contact entries: 34 MB for the 2 mm quarter
hemisphere deck (2.25e4 shells; 0.07 s to write with the fsync, 0.05 s to read), about
135 MB for the full one.
"""

from __future__ import annotations

import dataclasses
import json
import os
from pathlib import Path

import numpy as np

RESTART_FILE = "restart.npz"
FORMAT = "afpform-restart"
FORMAT_VERSION = 1
_INFO = "__info__"


def restart_path(out_dir: Path) -> Path:
    """The restart file of an output folder."""
    return Path(out_dir) / RESTART_FILE


def numbered_path(out_dir: Path, time: float) -> Path:
    """The name under which a restart file of time `time` is kept (output.restart.keep)."""
    return Path(out_dir) / f"restart-t{time:.10g}.npz"


def numbered_restarts(out_dir: Path) -> list[tuple[float, Path]]:
    """The kept restart files of an output folder, (time, path) oldest first."""
    found = []
    for p in Path(out_dir).glob("restart-t*.npz"):
        try:
            found.append((float(p.name[len("restart-t"):-len(".npz")]), p))
        except ValueError:
            continue
    return sorted(found)


def keep_restart(path: Path, time: float, keep: int) -> None:
    """With keep > 1, give the restart file `path` of time `time` a second name
    (numbered_path; a hard link, a copy where the file system has none) and delete the kept
    files beyond the `keep` newest."""
    if keep <= 1:
        return
    import shutil
    path = Path(path)
    name = numbered_path(path.parent, time)
    tmp = name.with_name(f".{name.name}.{os.getpid()}.tmp")
    try:
        try:
            os.link(path, tmp)
        except OSError:
            shutil.copyfile(path, tmp)
        os.replace(tmp, name)
    finally:
        if tmp.exists():
            tmp.unlink()
    for _, old in numbered_restarts(path.parent)[:-keep]:
        old.unlink(missing_ok=True)


def write_restart(path: Path, state, info: dict) -> None:
    """Write every array of `state` (a State dataclass) and `info` (JSON-able) to `path`,
    atomically: a reader sees the old file or the new one, never a part of one."""
    path = Path(path)
    arrays = {f.name: getattr(state, f.name) for f in dataclasses.fields(state)}
    meta = dict(info, format=FORMAT, format_version=FORMAT_VERSION)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrays, **{_INFO: np.array(json.dumps(meta))})
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


class RestartFileError(Exception):
    """A restart file that cannot be read or is not one."""


def read_restart(path: Path) -> tuple[dict[str, np.ndarray], dict]:
    """(arrays by State field name, info) of a restart file; RestartFileError when it is
    missing, unreadable or of another format."""
    path = Path(path)
    if not path.is_file():
        raise RestartFileError(f"no restart file {path}")
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except (OSError, ValueError, EOFError) as exc:
        raise RestartFileError(f"cannot read the restart file {path}: {exc}") from None
    try:
        info = json.loads(str(arrays.pop(_INFO)))
    except (KeyError, ValueError):
        raise RestartFileError(f"{path} is not an afpform restart file") from None
    if info.get("format") != FORMAT:
        raise RestartFileError(f"{path} is not an afpform restart file")
    if int(info.get("format_version", 0)) > FORMAT_VERSION:
        raise RestartFileError(f"{path} has restart format {info.get('format_version')}; this "
                               f"afpform reads up to {FORMAT_VERSION}")
    return arrays, info


def restore_state(state, arrays: dict[str, np.ndarray], scratch: tuple[str, ...] = (),
                  grows: tuple[str, ...] = ()) -> tuple[list[str], list[str]]:
    """Copy the saved arrays into `state` in place (the kernels hold references to them).

    Every field must be in the file with its shape and dtype, except those in `scratch`
    (buffers that hold nothing between steps and whose size depends on the thread count),
    which keep the fresh state's arrays when their shape differs, and those in `grows`
    (1-D arrays of counters that newer versions extend at the end: solver.kernels' sc), of
    which a shorter saved array fills the start, the new counters staying 0. Returns (the
    scratch fields kept, the fields grown); raises RestartFileError naming the first field
    that does not fit."""
    kept, grown = [], []
    for f in dataclasses.fields(state):
        cur = getattr(state, f.name)
        if f.name not in arrays:
            raise RestartFileError(f"the restart file has no array {f.name!r}")
        a = arrays[f.name]
        if a.shape != cur.shape or a.dtype != cur.dtype:
            if f.name in scratch:
                kept.append(f.name)
                continue
            if (f.name in grows and a.ndim == 1 and cur.ndim == 1 and a.dtype == cur.dtype
                    and a.shape[0] < cur.shape[0]):
                cur[:a.shape[0]] = a
                grown.append(f.name)
                continue
            raise RestartFileError(f"array {f.name!r} of the restart file has shape {a.shape} "
                                   f"({a.dtype}); this model's has {cur.shape} ({cur.dtype})")
        cur[...] = a
    return kept, grown


def first_difference(a, b, path: tuple = ()) -> tuple | None:
    """The key path of the first place where two JSON-like trees differ (None if equal)."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in list(a) + [k for k in b if k not in a]:
            if k not in a or k not in b:
                return path + (k,)
            d = first_difference(a[k], b[k], path + (k,))
            if d is not None:
                return d
        return None
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            d = first_difference(x, y, path + (i,))
            if d is not None:
                return d
        return None
    return None if a == b else path
