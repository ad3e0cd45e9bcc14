"""Time-history output: one HDF5 file per run, written by :class:`HistoryWriter`.

Layout (see docs/results-format.md for the full description)::

    /meta          attrs: afpform_version, title, units (JSON), created, command_line, ...
                   datasets: deck_text, deck_resolved (scalar variable-length UTF-8 strings)
    /histories     time (nrows,) and one dataset per series, e.g. energy/kinetic (nrows,),
                   reaction/root/force (nrows, 3), nodes/tip/displacement (nrows, nnodes, 3)
    /frames        time (nframes,) float64, file (nframes,) str
    /summary       attrs: status, message, steps, wall_time_s, energy_error, ...

Crash safety. Rows given to :meth:`HistoryWriter.append` are kept in memory buffers and
written to the file only by :meth:`HistoryWriter.flush` (called automatically every
``flush_interval_s`` seconds, and by ``add_series``, ``add_frame``, ``write_summary`` and
``close``). A flush resizes every history dataset to exactly the number of rows written so
far, writes the buffered rows, calls ``H5Fflush``, then records the row count in the
attribute ``/histories.attrs["nrows"]`` (and ``/frames.attrs["nframes"]``) and calls
``H5Fflush`` again. Between flushes the HDF5 library does no I/O on the file at all, so a
process killed at any moment outside a flush (exception, Ctrl-C, SIGKILL) leaves a file that
h5py opens normally, holding every row up to the last flush, all series of exactly
``nrows`` rows. A kill that lands inside a flush (rare: a flush takes a few
milliseconds for ~20 series) can leave some datasets one flush longer than others;
``nrows`` still names the rows complete in all of them, so careful readers use
``ds[:nrows]``. Data reach the operating system at each flush; no fsync is done, so a power
loss may lose more.

Live reading. The writer holds HDF5's file lock, so another process opens the file with
``h5py.File(path, "r", locking=False)``. HDF5 gives such a reader no isolation from a flush
under way, so every flush is fenced by the root attribute ``flush_seq`` (a sequence lock):
made odd (and flushed to the file) before the first byte of a flush changes, even again
(with ``nrows`` and ``nframes``) when the flush is complete. :func:`read_consistent` opens
the file, reads, and accepts what it read when ``flush_seq`` was the same even number before
and after; otherwise it reads again. Between flushes the file on disk does not change.

The file is created with HDF5's default (earliest) format versions on purpose: with
``libver="latest"`` (or "v110" and newer) HDF5 sets a "file open for write" flag in the
superblock, and a file whose writer died is then refused by every reader ("file is already
open for write (may use <h5clear file> to clear file consistency flags)") until ``h5clear -s``
is run on it. With the default format no such flag exists.
"""

from __future__ import annotations

import atexit
import datetime as _dt
import json
import shlex
import sys
import time as _time
import weakref
from collections.abc import Mapping, Sequence
from pathlib import Path

import h5py
import numpy as np

__all__ = ["HistoryWriter", "read_consistent", "read_histories", "read_part_names"]

_STR = h5py.string_dtype("utf-8")

#: metadata keys always stored as string datasets below /meta (not attributes)
LONG_TEXT_KEYS = ("deck_text", "deck_resolved")
#: any other string longer than this is stored as a dataset too (HDF5 attributes in the
#: default file format must fit a 64 KiB object header)
_MAX_ATTR_CHARS = 16384

#: target size in bytes of one HDF5 chunk of a history dataset
_CHUNK_BYTES = 1 << 16
#: rows are flushed early when the memory buffers would exceed this many bytes
_MAX_BUFFER_BYTES = 64 << 20

_open_writers: weakref.WeakSet = weakref.WeakSet()


@atexit.register
def _close_open_writers() -> None:  # pragma: no cover - exercised at interpreter exit
    """Flush and close writers still open when the interpreter exits normally or by an
    uncaught exception (not after os._exit or a signal that kills the process)."""
    for w in list(_open_writers):
        try:
            w.close()
        except Exception:
            pass


def _attr_value(value):
    """Convert a Python value into something h5py stores as an attribute."""
    if value is None:
        return ""
    if isinstance(value, (str, bool, int, float, np.generic)):
        return value
    if isinstance(value, Path):
        return str(value)
    if isinstance(value, (dict, Mapping)):
        return json.dumps(value, default=str)
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "US":
            return np.asarray(value.astype(str), dtype=_STR)
        return value
    if isinstance(value, (list, tuple)):
        if all(isinstance(v, str) for v in value):
            return np.array(list(value), dtype=_STR) if value else json.dumps([])
        try:
            arr = np.asarray(value)
        except Exception:
            arr = None
        if arr is not None and arr.dtype.kind in "biuf" and arr.ndim >= 1:
            return arr
        return json.dumps(value, default=str)
    return str(value)


def _write_attrs(obj, mapping: Mapping) -> None:
    for key, value in mapping.items():
        v = _attr_value(value)
        if isinstance(v, str) and len(v) > _MAX_ATTR_CHARS:
            # too long for an attribute: store as string dataset next to the attributes
            if key in obj:
                del obj[key]
            obj.create_dataset(key, data=v, dtype=_STR)
            if key in obj.attrs:
                del obj.attrs[key]
        else:
            obj.attrs[key] = v


class _Series:
    __slots__ = ("name", "shape", "ds", "buf", "rowbytes")

    def __init__(self, name: str, shape: tuple[int, ...], ds, cap: int):
        self.name = name
        self.shape = shape  # shape of one row: () for scalar series
        self.ds = ds
        self.rowbytes = 8 * int(np.prod(shape, dtype=np.int64))
        self.buf = np.full((cap,) + shape, np.nan)


class HistoryWriter:
    """Writes the HDF5 results file of a run: metadata, time histories, frame index, summary.

    Parameters
    ----------
    path:
        file to create (an existing file is overwritten).
    metadata:
        written below ``/meta``. Strings, numbers and bools become attributes; dicts (e.g.
        ``units``) are stored as JSON strings; ``deck_text`` and ``deck_resolved`` (and any
        string over 16384 characters) become scalar variable-length UTF-8 string datasets.
        ``afpform_version``, ``created`` (ISO 8601, local time with offset) and
        ``command_line`` are filled in when absent.
    flush_interval_s:
        :meth:`append` flushes the file when this much time has passed since the last flush;
        0 flushes on every append.
    """

    def __init__(self, path: Path, metadata: dict | None = None, flush_interval_s: float = 0.5):
        self.path = Path(path)
        self.flush_interval_s = float(flush_interval_s)
        self._f: h5py.File | None = None
        self._series: dict[str, _Series] = {}
        self._nrows = 0  # rows on file (after the last flush)
        self._nbuf = 0  # rows in the memory buffers, not yet on file
        self._cap = 256  # capacity of the memory buffers
        self._max_buf_rows = 1 << 16
        self._summary_written = False
        self._committed = (0, 0)

        self.path.parent.mkdir(parents=True, exist_ok=True)
        # default libver on purpose: see the module docstring
        self._f = h5py.File(self.path, "w")
        f = self._f
        f.attrs["format"] = "afpform-results"
        f.attrs["format_version"] = 1
        # the sequence lock of live readers (module docstring): odd while a flush writes
        self._seq = 1
        self._writing = True
        f.attrs["flush_seq"] = np.int64(self._seq)

        meta = dict(metadata or {})
        if "afpform_version" not in meta:
            try:
                from afpform import __version__ as _v
            except Exception:  # pragma: no cover
                _v = "unknown"
            meta["afpform_version"] = _v
        meta.setdefault("created", _dt.datetime.now().astimezone().isoformat(timespec="seconds"))
        meta.setdefault("command_line", shlex.join(sys.argv))
        g = f.create_group("meta")
        for key in LONG_TEXT_KEYS:
            if key in meta:
                text = meta.pop(key)
                g.create_dataset(key, data="" if text is None else str(text), dtype=_STR)
        _write_attrs(g, meta)

        h = self._hist_grp = f.create_group("histories")
        h.attrs["nrows"] = np.int64(0)
        self._time_ds = h.create_dataset(
            "time", shape=(0,), maxshape=(None,), chunks=(_CHUNK_BYTES // 8,),
            dtype="f8", fillvalue=np.nan)
        units = (metadata or {}).get("units")
        self._time_ds.attrs["units"] = (
            str(units["time"]) if isinstance(units, Mapping) and "time" in units else "")
        self._time_ds.attrs["description"] = "simulation time of each history row"
        self._time_buf = np.full(self._cap, np.nan)

        fr = self._frames_grp = f.create_group("frames")
        fr.attrs["nframes"] = np.int64(0)
        self._frame_time = fr.create_dataset(
            "time", shape=(0,), maxshape=(None,), chunks=(1024,), dtype="f8")
        self._frame_file = fr.create_dataset(
            "file", shape=(0,), maxshape=(None,), chunks=(1024,), dtype=_STR)
        self._nframes = 0

        s = f.create_group("summary")
        s.attrs["status"] = "running"
        self._flush_file()      # flush_seq even: the new file is consistent
        _open_writers.add(self)

    # ------------------------------------------------------------------ series
    def add_series(self, name: str, ncols: int | Sequence[int] = 1, units: str = "",
                   columns: list[str] | None = None, description: str = "") -> None:
        """Declare a history series ``/histories/<name>``.

        ``ncols`` is the shape of one row: 1 → 1-D dataset ``(nrows,)``; an int k > 1 →
        ``(nrows, k)``; a tuple such as ``(nnodes, 3)`` → ``(nrows, nnodes, 3)``. ``columns``
        names the entries of the last axis. A series added after rows were written is
        NaN for those rows.
        """
        self._check_open()
        if not isinstance(name, str) or not name.strip("/"):
            raise ValueError(f"series name must be a non-empty string, got {name!r}")
        name = name.strip("/")
        parts = name.split("/")
        if any(p in ("", ".", "..") for p in parts):
            raise ValueError(f"invalid series name {name!r}")
        if name == "time":
            raise ValueError("'time' is reserved for the time column of /histories")
        if name in self._series:
            raise ValueError(f"series {name!r} already exists")
        h = self._f["histories"]
        # a series can't be a group of another series, nor contain one
        for i in range(1, len(parts) + 1):
            prefix = "/".join(parts[:i])
            if prefix in self._series or (i == 1 and prefix == "time"):
                raise ValueError(f"series {name!r} conflicts with existing series {prefix!r}")
        if name in h:
            raise ValueError(f"series {name!r} conflicts with existing group /histories/{name}")

        if isinstance(ncols, (int, np.integer)):
            n = int(ncols)
            if n < 1:
                raise ValueError(f"series {name!r}: ncols must be >= 1, got {ncols}")
            shape: tuple[int, ...] = () if n == 1 else (n,)
        else:
            shape = tuple(int(k) for k in ncols)
            if not shape or any(k < 1 for k in shape):
                raise ValueError(f"series {name!r}: invalid row shape {ncols!r}")
        if columns is not None:
            columns = [str(c) for c in columns]
            last = shape[-1] if shape else 1
            if len(columns) != last:
                raise ValueError(
                    f"series {name!r}: {len(columns)} column names for a last axis of {last}")

        # flush first so the new dataset starts with exactly the rows already on file
        self._begin_write()
        self._flush_rows()
        rowbytes = 8 * int(np.prod(shape, dtype=np.int64))
        chunk_rows = max(1, min(1 << 16, _CHUNK_BYTES // max(rowbytes, 1)))
        ds = h.create_dataset(
            name, shape=(self._nrows,) + shape, maxshape=(None,) + shape,
            chunks=(chunk_rows,) + shape, dtype="f8", fillvalue=np.nan)
        ds.attrs["units"] = str(units)
        ds.attrs["columns"] = np.array(columns or [], dtype=_STR)
        ds.attrs["description"] = str(description)
        self._series[name] = _Series(name, shape, ds, self._cap)
        self._update_buffer_limit()
        self._flush_file()

    @property
    def series(self) -> list[str]:
        """Names of the declared series."""
        return list(self._series)

    @property
    def nrows(self) -> int:
        """Rows appended so far (on file and buffered)."""
        return self._nrows + self._nbuf

    @property
    def nframes(self) -> int:
        """Frames recorded so far (on file)."""
        return self._nframes

    def _update_buffer_limit(self) -> None:
        rowbytes = 8 + sum(s.rowbytes for s in self._series.values())
        self._max_buf_rows = max(16, min(1 << 16, _MAX_BUFFER_BYTES // rowbytes))

    def _grow(self) -> None:
        newcap = min(2 * self._cap, max(self._max_buf_rows, self._cap + 1))
        tb = np.full(newcap, np.nan)
        tb[: self._nbuf] = self._time_buf[: self._nbuf]
        self._time_buf = tb
        for s in self._series.values():
            b = np.full((newcap,) + s.shape, np.nan)
            b[: self._nbuf] = s.buf[: self._nbuf]
            s.buf = b
        self._cap = newcap

    # ------------------------------------------------------------------ rows
    def append(self, time: float, values: Mapping[str, float | np.ndarray]) -> None:
        """Add one row: ``time`` and a value for some or all series (the others get NaN)."""
        if self._f is None:
            raise ValueError(f"HistoryWriter for {self.path} is closed")
        series = self._series
        for name in values:
            if name not in series:
                raise KeyError(name)
        if self._nbuf >= self._max_buf_rows:
            self._flush_rows()
        if self._nbuf >= self._cap:
            self._grow()
        i = self._nbuf
        for name, v in values.items():
            s = series[name]
            if s.shape:
                a = np.asarray(v, dtype=np.float64)
                if a.shape != s.shape:
                    if a.size != s.buf[i].size:
                        raise ValueError(
                            f"series {name!r}: value of shape {a.shape}, expected {s.shape}")
                    a = a.reshape(s.shape)
                s.buf[i] = a
            else:
                s.buf[i] = v
        self._time_buf[i] = time
        self._nbuf = i + 1
        if self.flush_interval_s <= 0 or (
                _time.monotonic() - self._last_flush >= self.flush_interval_s):
            self.flush()

    def _begin_write(self) -> None:
        """Make flush_seq odd on file before the file changes (the live readers' fence)."""
        if self._writing:
            return
        self._seq += 1
        self._f.attrs.modify("flush_seq", np.int64(self._seq))
        self._f.flush()
        self._writing = True

    def _flush_rows(self) -> None:
        """Write the buffered rows; every history dataset ends with exactly nrows rows."""
        nb = self._nbuf
        if nb == 0:
            return
        self._begin_write()
        n0 = self._nrows
        n1 = n0 + nb
        # the buffers and counters change only after every dataset holds the rows: an
        # exception or Ctrl-C in the middle of the writes (the long part) leaves them as
        # they were, so the flush of close() writes the same rows again (clearing each
        # buffer right after its write left a time column of NaN rows behind such a flush)
        self._time_ds.resize((n1,))
        self._time_ds[n0:n1] = self._time_buf[:nb]
        for s in self._series.values():
            s.ds.resize(n1, axis=0)
            s.ds[n0:n1] = s.buf[:nb]
        self._nrows = n1
        self._nbuf = 0
        self._time_buf[:nb] = np.nan
        for s in self._series.values():
            s.buf[:nb] = np.nan

    def _flush_file(self) -> None:
        f = self._f
        committed = (self._nrows, self._nframes)
        if committed != self._committed:
            # Two-phase: first everything written since the last flush reaches the file,
            # then the row/frame counts are updated in place (one small write each). A
            # process killed in the middle of a flush leaves counts that match data which
            # is completely on file, even if some datasets were already resized.
            self._begin_write()
            f.flush()
            self._hist_grp.attrs.modify("nrows", np.int64(self._nrows))
            self._frames_grp.attrs.modify("nframes", np.int64(self._nframes))
            self._committed = committed
        if self._writing:
            # the flush is complete once this reaches the file: flush_seq even again
            f.flush()
            self._seq += 1
            f.attrs.modify("flush_seq", np.int64(self._seq))
            self._writing = False
        f.flush()
        self._last_flush = _time.monotonic()

    def flush(self) -> None:
        """Write buffered rows and flush the file to the OS."""
        self._check_open()
        self._flush_rows()
        self._flush_file()

    # ------------------------------------------------------------------ frames, summary
    def add_frame(self, time: float, filename: str) -> None:
        """Record a frame file (path relative to the output folder) at ``time``; flushes."""
        self._check_open()
        self._begin_write()
        k = self._nframes
        self._frame_time.resize((k + 1,))
        self._frame_file.resize((k + 1,))
        self._frame_time[k] = time
        self._frame_file[k] = str(filename)
        self._nframes = k + 1
        self.flush()

    def write_summary(self, summary: Mapping) -> None:
        """Set attributes of ``/summary`` (status, message, steps, wall_time_s, ...); flushes.

        Keys not given keep their previous value; dicts are stored as JSON strings.
        """
        self._check_open()
        self._begin_write()
        s = self._f["summary"]
        _write_attrs(s, summary)
        self._summary_written = True
        self.flush()

    # ------------------------------------------------------------------ lifetime
    def _check_open(self) -> None:
        if self._f is None:
            raise ValueError(f"HistoryWriter for {self.path} is closed")

    @property
    def closed(self) -> bool:
        return self._f is None

    def close(self) -> None:
        """Flush and close the file. Safe to call more than once."""
        f = self._f
        if f is None:
            return
        try:
            if f.id.valid:
                self._flush_rows()
                self._flush_file()
        finally:
            self._f = None
            _open_writers.discard(self)
            if f.id.valid:
                f.close()

    def __enter__(self) -> HistoryWriter:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        # An exception leaving the with-block before the solver wrote a summary: record it,
        # so the file says why it ends early.
        if exc_type is not None and self._f is not None and not self._summary_written:
            try:
                status = "interrupted" if issubclass(exc_type, KeyboardInterrupt) else "failed"
                self.write_summary({"status": status,
                                    "message": f"{exc_type.__name__}: {exc}"})
            except Exception:
                pass
        self.close()

    def __repr__(self) -> str:
        state = "closed" if self._f is None else f"{self.nrows} rows"
        return f"<HistoryWriter {str(self.path)!r} {state}>"


def read_part_names(f) -> list[str] | None:
    """The deformable part names of an open results file (/meta `parts`, a JSON list; the
    index is the frames' part_id), None when the file has none."""
    meta = f["meta"].attrs if "meta" in f else {}
    if "parts" not in meta:
        return None
    v = meta["parts"]
    if isinstance(v, bytes):
        v = v.decode()
    if isinstance(v, str):
        return [str(s) for s in json.loads(v)]
    return [s.decode() if isinstance(s, bytes) else str(s) for s in np.ravel(v)]


def read_consistent(path, read, timeout_s: float = 30.0, retry_s: float = 0.02):
    """``read(f)`` on the results file at path, also while a run writes it: opened with
    ``locking=False`` (the writer holds HDF5's lock), and read again until no flush
    overlapped the read (the sequence lock ``flush_seq``, module docstring). Files without
    ``flush_seq`` (written by older versions) are read once. Raises TimeoutError when no
    consistent read succeeded within timeout_s (a writer that died inside a flush leaves
    flush_seq odd: open such a file normally, it holds the rows of ``nrows``)."""
    deadline = _time.monotonic() + timeout_s
    last: BaseException | None = None
    while True:
        try:
            with h5py.File(path, "r", locking=False) as f:
                seq = f.attrs.get("flush_seq")
                if seq is None:
                    return read(f)
                seq = int(seq)
                if seq % 2 == 0:
                    out = read(f)
            if seq % 2 == 0:
                with h5py.File(path, "r", locking=False) as f:
                    if int(f.attrs["flush_seq"]) == seq:
                        return out
        except (OSError, KeyError, ValueError, RuntimeError) as exc:
            # a read that overlapped a flush may see a torn file: read again
            last = exc
        if _time.monotonic() > deadline:
            raise TimeoutError(f"{path}: no consistent read within {timeout_s:g} s (the file "
                               f"changed during every read{f'; last error: {last}' if last else ''})")
        _time.sleep(retry_s)


def read_histories(path, names: Sequence[str] | None = None, timeout_s: float = 30.0) -> dict:
    """{"time": (nrows,), name: (nrows, ...)} of the history series names (all when None) of
    a results file, complete rows only (``nrows``), consistent also during a run
    (read_consistent)."""
    def read(f):
        h = f["histories"]
        n = int(h.attrs.get("nrows", h["time"].shape[0]))
        out = {"time": np.asarray(h["time"][:n])}
        if names is None:
            keys: list = []
            h.visititems(lambda k, o: keys.append(k) if isinstance(o, h5py.Dataset)
                         and k != "time" else None)
        else:
            keys = list(names)
        for k in keys:
            out[k] = np.asarray(h[k][:n])
        return out
    return read_consistent(path, read, timeout_s)
