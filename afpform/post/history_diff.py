"""Compare the time histories of a results file with a reference: ``afpform diff NEW REF``.

For every series of the reference (or those selected by name or glob pattern) the new
series is interpolated linearly onto the reference times that lie in the time range both
files cover, and the largest deviation is reported::

    max_abs = max over compared rows and columns of |new(t_ref) - ref(t_ref)|
    scale   = max |ref| over the whole reference series (all rows and columns)
    rel     = max_abs / scale        (0 if both are 0, inf if only scale is 0)

A series passes when ``max_abs <= atol + rtol * scale`` (numpy ``isclose`` style): a
relative tolerance alone (default ``rtol = 0.02``) is ``max_abs / scale <= rtol``, an
absolute one (``atol``) is for series that stay at or pass through zero. Multi-column
series ``(nrows, k)`` and ``(nrows, nnodes, k)`` are compared column by column against the
series' common scale; the worst column is reported. NaN rows (before a series was added,
rows without a value) are left out of both sides.

Tolerances per series: a mapping ``{pattern: tol}`` (or a YAML file of one), where a
pattern is a series name or an ``fnmatch`` glob (``*`` also matches ``/``) and ``tol`` is a
number (relative tolerance) or a mapping with ``rel`` and/or ``abs``::

    "energy/*": 0.05
    "reaction/*/force": {abs: 1.0e-6}
    nodes/tip/displacement: {rel: 0.01, abs: 1.0e-9}

An exact name wins over patterns; otherwise the *last* matching pattern wins (write the
general patterns first, the special cases after them), and series no pattern matches get
the defaults.

A series of the reference that NEW lacks, a name or pattern that selects nothing, a
series whose row shape differs, and a series with no rows to compare are failures.

Exit codes of the command: 0 all series pass, 1 some fail, 2 bad input (a file missing or
not an afpform results file, a bad tolerance file) with a one-line message.
"""

from __future__ import annotations

import csv
import fnmatch
import math
import sys
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, fields
from pathlib import Path

import click
import h5py
import numpy as np

from ..errors import DeckError

__all__ = ["Row", "ResultsFileError", "diff_histories", "assert_matches", "read_tolerances",
           "file_info", "format_table", "write_csv", "diff"]

DEFAULT_RTOL = 0.02
_GLOB_CHARS = set("*?[")


class ResultsFileError(ValueError):
    """A file that is missing, unreadable or not an afpform results file (exit code 2)."""


@dataclass
class Row:
    """The comparison of one series (the worst of its columns)."""

    series: str
    column: str = ""          # worst column: "" for scalar series, "z", "1", "[2, z]", ...
    max_abs: float = math.nan  # max |new - ref| over the compared rows
    scale: float = math.nan    # max |ref| over the reference series
    rel: float = math.nan      # max_abs / scale
    t_at_max: float = math.nan  # reference time of max_abs
    rtol: float = DEFAULT_RTOL
    atol: float = 0.0
    passed: bool = False
    rows: int = 0              # reference rows compared
    note: str = ""             # why it failed, or what was special

    @property
    def result(self) -> str:
        return "pass" if self.passed else "FAIL"


# ================================================================================ reading

@dataclass
class FileInfo:
    """What a results file says about its run."""

    path: Path
    status: str
    message: str
    nrows: int
    t_first: float
    t_last: float

    def describe(self) -> str:
        s = f"{self.path}: status {self.status}"
        if self.message:
            s += f" ({self.message.splitlines()[0]})"
        if self.nrows:
            s += f", {self.nrows} rows, t = {self.t_first:.6g} .. {self.t_last:.6g}"
        else:
            s += ", no history rows"
        return s


class _Results:
    """An open afpform results file: histories by series name."""

    def __init__(self, path):
        self.path = Path(path)
        if not self.path.exists():
            raise ResultsFileError(f"{self.path}: no such file")
        if self.path.is_dir():
            raise ResultsFileError(f"{self.path}: is a folder, expected a results .h5 file")
        try:
            self.f = h5py.File(self.path, "r", locking=False)
        except OSError as exc:
            raise ResultsFileError(f"{self.path}: not an HDF5 file or not readable "
                                   f"({str(exc).splitlines()[0]})") from None
        fmt = self.f.attrs.get("format")
        if isinstance(fmt, bytes):
            fmt = fmt.decode()
        if fmt != "afpform-results" or "histories" not in self.f or \
                "time" not in self.f["histories"]:
            self.f.close()
            raise ResultsFileError(f"{self.path}: not an afpform results file (HDF5 without "
                                   "format = 'afpform-results' and /histories/time)")
        h = self.f["histories"]
        self.nrows = int(h.attrs.get("nrows", h["time"].shape[0]))
        self.time = np.asarray(h["time"][: self.nrows], dtype=np.float64)
        names: list[str] = []

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and name != "time":
                names.append(name)

        h.visititems(visit)
        self.names = sorted(names)

    def close(self):
        self.f.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def info(self) -> FileInfo:
        s = self.f["summary"].attrs if "summary" in self.f else {}
        status = _text(s.get("status", "unknown"))
        message = _text(s.get("message", ""))
        ok = self.time[np.isfinite(self.time)]
        return FileInfo(self.path, status, message, self.nrows,
                        float(ok[0]) if ok.size else math.nan,
                        float(ok[-1]) if ok.size else math.nan)

    def series(self, name: str) -> tuple[np.ndarray, list[str]]:
        """(values as (nrows, ncols) float64, column labels)."""
        ds = self.f["histories"][name]
        a = np.asarray(ds[: self.nrows], dtype=np.float64)
        cols = [_text(c) for c in ds.attrs.get("columns", [])]
        if a.ndim == 1:
            return a[:, None], [""]
        if a.ndim == 2:
            k = a.shape[1]
            labels = cols if len(cols) == k else [str(j) for j in range(k)]
            return a, labels
        n, k = a.shape[1], a.shape[-1]
        last = cols if len(cols) == k else [str(j) for j in range(k)]
        inner = [",".join(str(i) for i in idx) for idx in np.ndindex(*a.shape[1:-1])]
        labels = [f"[{i}, {c}]" for i in inner for c in last] if n else []
        return a.reshape(a.shape[0], -1), labels


def _text(v) -> str:
    if isinstance(v, bytes):
        return v.decode("utf-8", "replace")
    return str(v)


def file_info(path) -> FileInfo:
    """Status, message and time range of a results file (raises ResultsFileError)."""
    with _Results(path) as r:
        return r.info()


# ================================================================================ tolerances

def _norm_tol(pattern, tol, where: str = "") -> tuple[float, float]:
    """(rtol, atol) of one tolerance entry: a number, or a mapping with rel and/or abs."""
    def num(v, what):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
            raise ValueError(f"{where}tolerance '{pattern}': {what} must be a number >= 0, "
                             f"found {v!r}")
        return float(v)

    if isinstance(tol, Mapping):
        unknown = set(tol) - {"rel", "abs"}
        if unknown or not tol:
            raise ValueError(f"{where}tolerance '{pattern}': expected a number or a mapping "
                             f"with 'rel' and/or 'abs', found keys {sorted(map(str, tol))}")
        return (num(tol["rel"], "rel") if "rel" in tol else 0.0,
                num(tol["abs"], "abs") if "abs" in tol else 0.0)
    return num(tol, "the relative tolerance"), 0.0


def read_tolerances(path) -> dict:
    """The ``{pattern: tol}`` mapping of a YAML tolerance file, checked.

    Raises DeckError (file:line:col) for a bad file.
    """
    from ..deck.yaml_marks import describe_value, make_excerpt, parse_yaml

    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise DeckError(f"cannot read the tolerance file: {exc.strerror or exc}",
                        file=str(p)) from None
    data, marks = parse_yaml(text, str(p))
    if data is None:
        return {}

    def err(kp, msg):
        m, _ = marks.lookup(kp, prefer="value")
        return DeckError(msg, file=str(p), line=m.line if m else None,
                         col=m.col if m else None, keypath=kp,
                         excerpt=make_excerpt(text, m.line, m.col) if m else None)

    if not isinstance(data, dict):
        raise err((), "a tolerance file is a mapping {series or glob pattern: tolerance}, "
                      f"found {describe_value(data)}")
    for k, v in data.items():
        try:
            _norm_tol(k, v)
        except ValueError as exc:
            raise err((k,), str(exc)) from None
    return data


def _tolerance_for(name: str, tolerances: Mapping | None, rtol: float,
                   atol: float) -> tuple[float, float]:
    if not tolerances:
        return rtol, atol
    if name in tolerances:
        return _norm_tol(name, tolerances[name])
    found = None
    for pat, tol in tolerances.items():
        if fnmatch.fnmatchcase(name, str(pat)):
            found = (pat, tol)
    if found is None:
        return rtol, atol
    return _norm_tol(*found)


# ================================================================================ comparing

def _select(ref_names: list[str], new_names: list[str],
            series: Iterable[str] | None) -> tuple[list[str], list[Row]]:
    """Names to compare, and failure rows for selections that name nothing."""
    if series is None:
        return list(ref_names), []
    if isinstance(series, str):
        series = [series]
    chosen: list[str] = []
    bad: list[Row] = []
    for s in series:
        s = str(s).strip("/")
        if _GLOB_CHARS & set(s):
            hit = [n for n in ref_names if fnmatch.fnmatchcase(n, s)]
            if not hit:
                bad.append(Row(s, note="pattern matches no series of REF"))
        else:
            hit = [s] if s in ref_names else []
            if not hit:
                bad.append(Row(s, note="not in REF" + (" (only in NEW)" if s in new_names
                                                        else " nor in NEW")))
        chosen += [n for n in hit if n not in chosen]
    return chosen, bad


def _compare(name, rt, rv, rcols, nt, nv, rtol, atol) -> Row:
    row = Row(name, rtol=rtol, atol=atol)
    if rv.shape[1] != nv.shape[1]:
        row.note = f"row shape differs: {rv.shape[1]} values in REF, {nv.shape[1]} in NEW"
        return row
    finite_ref = rv[np.isfinite(rv)]
    scale = float(np.max(np.abs(finite_ref))) if finite_ref.size else 0.0
    row.scale = scale
    worst = -1.0
    compared_rows: set = set()
    lo_hi = None
    for j in range(rv.shape[1]):
        rm = np.isfinite(rt) & np.isfinite(rv[:, j])
        nm = np.isfinite(nt) & np.isfinite(nv[:, j])
        if not rm.any() or not nm.any():
            continue
        tr, yr = rt[rm], rv[rm, j]
        tn, yn = nt[nm], nv[nm, j]
        order = np.argsort(tn, kind="stable")
        tn, yn = tn[order], yn[order]
        lo, hi = max(tr.min(), tn[0]), min(tr.max(), tn[-1])
        eps = 1e-9 * max(abs(lo), abs(hi), hi - lo, 1e-300)
        inside = (tr >= lo - eps) & (tr <= hi + eps)
        if not inside.any():
            continue
        lo_hi = (lo, hi, tr.min(), tr.max())
        idx = np.flatnonzero(inside)
        d = np.abs(np.interp(tr[idx], tn, yn) - yr[idx])
        k = int(np.argmax(d))
        compared_rows.update(np.flatnonzero(rm)[idx].tolist())
        if d[k] > worst:
            worst = float(d[k])
            row.max_abs = worst
            row.t_at_max = float(tr[idx[k]])
            row.column = rcols[j] if j < len(rcols) else str(j)
    row.rows = len(compared_rows)
    if worst < 0:
        row.note = "no rows to compare (no common time range or all NaN)"
        return row
    if scale > 0:
        row.rel = worst / scale
    else:
        row.rel = 0.0 if worst == 0 else math.inf
    row.passed = bool(worst <= atol + rtol * scale)
    if lo_hi is not None:
        lo, hi, r0, r1 = lo_hi
        span = max(r1 - r0, 1e-300)
        if lo > r0 + 1e-9 * span or hi < r1 - 1e-9 * span:
            row.note = f"compared over t = {lo:.6g} .. {hi:.6g} only (REF: {r0:.6g} .. {r1:.6g})"
    return row


def diff_histories(new_path, ref_path, series: Iterable[str] | None = None,
                   tolerances: Mapping | str | Path | None = None,
                   rtol: float = DEFAULT_RTOL, atol: float = 0.0) -> list[Row]:
    """Compare the histories of results file ``new_path`` with those of ``ref_path``.

    series: names or glob patterns of the series to compare (default: all of REF).
    tolerances: ``{pattern: tol}`` or the path of a YAML file of one (see the module
    docstring); series no pattern matches get ``rtol`` / ``atol``.
    Returns one :class:`Row` per series, in REF's (sorted) order, failures of the
    selection first. Raises ResultsFileError for a missing or foreign file, DeckError for
    a bad tolerance file, ValueError for a bad tolerance value.
    """
    if isinstance(tolerances, (str, Path)):
        tolerances = read_tolerances(tolerances)
    if tolerances:
        for k, v in tolerances.items():
            _norm_tol(k, v)
    _norm_tol("default", {"rel": rtol, "abs": atol})
    with _Results(ref_path) as ref, _Results(new_path) as new:
        names, rows = _select(ref.names, new.names, series)
        new_set = set(new.names)
        for name in names:
            rt_, at_ = _tolerance_for(name, tolerances, rtol, atol)
            if name not in new_set:
                rows.append(Row(name, rtol=rt_, atol=at_, note="missing in NEW"))
                continue
            rv, rcols = ref.series(name)
            nv, _ = new.series(name)
            rows.append(_compare(name, ref.time, rv, rcols, new.time, nv, rt_, at_))
    return rows


# ================================================================================ output

def _g(x: float) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return f"{x:.4g}"


def format_table(rows: list[Row]) -> str:
    """The rows as a fixed-width text table with a closing count line."""
    head = ["series", "column", "max|new-ref|", "scale", "rel", "t@max", "tolerance", "result"]
    body = []
    for r in rows:
        tol = []
        if r.rtol:
            tol.append(f"rel {r.rtol:g}")
        if r.atol:
            tol.append(f"abs {r.atol:g}")
        body.append([r.series, r.column or "-", _g(r.max_abs), _g(r.scale), _g(r.rel),
                     _g(r.t_at_max), " + ".join(tol) or "0", r.result
                     + (f"  {r.note}" if r.note else "")])
    widths = [max(len(h), *(len(b[i]) for b in body)) if body else len(h)
              for i, h in enumerate(head)]
    lines = ["  ".join(h.ljust(w) for h, w in zip(head, widths, strict=True)).rstrip()]
    for b in body:
        lines.append("  ".join(c.ljust(w) for c, w in zip(b, widths, strict=True)).rstrip())
    nfail = sum(not r.passed for r in rows)
    lines.append(f"{len(rows) - nfail} of {len(rows)} series pass"
                 + (f", {nfail} FAIL" if nfail else ""))
    return "\n".join(lines)


def write_csv(rows: list[Row], path) -> None:
    """The rows as CSV (one line per series; NaN as 'nan')."""
    names = [f.name for f in fields(Row)]
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for r in rows:
            w.writerow([repr(v) if isinstance(v, float) else v
                        for v in (getattr(r, n) for n in names)])


def assert_matches(new, ref, tolerances: Mapping | str | Path | None = None,
                   series: Iterable[str] | None = None, rtol: float = DEFAULT_RTOL,
                   atol: float = 0.0) -> list[Row]:
    """pytest helper: raise AssertionError with the table unless every series passes.

    Returns the rows when all pass.
    """
    rows = diff_histories(new, ref, series=series, tolerances=tolerances, rtol=rtol, atol=atol)
    if not rows or not all(r.passed for r in rows):
        raise AssertionError(f"results {new} differ from reference {ref}:\n"
                             + (format_table(rows) if rows else "no series compared"))
    return rows


# ================================================================================ command

def _fail(msg: str, code: int = 2):
    click.echo(f"afpform: {msg}", err=True)
    sys.exit(code)


@click.command("diff")
@click.argument("new", metavar="NEW", type=click.Path(dir_okay=False))
@click.argument("ref", metavar="REF", type=click.Path(dir_okay=False))
@click.option("-s", "--series", "series", multiple=True, metavar="NAME|GLOB",
              help="Series to compare (repeatable; glob patterns allowed, e.g. 'energy/*'). "
                   "Default: every series of REF.")
@click.option("--rtol", type=float, default=DEFAULT_RTOL, show_default=True,
              help="Relative tolerance: max|new-ref| / max|ref|.")
@click.option("--atol", type=float, default=0.0, show_default=True,
              help="Absolute tolerance added to rtol * max|ref|.")
@click.option("-t", "--tolerances", "tol_file", type=click.Path(dir_okay=False), default=None,
              help="YAML file {series or glob: tol}; tol a number (relative) or "
                   "{rel: .., abs: ..}. Last matching pattern wins; exact names first.")
@click.option("--csv", "csv_path", type=click.Path(dir_okay=False), default=None,
              help="Also write the table as CSV.")
def diff(new, ref, series, rtol, atol, tol_file, csv_path):
    """Compare the histories of results file NEW with reference REF.

    NEW is interpolated onto REF's times (over the common time range). Exit 0 when all
    series pass, 1 when any fails, 2 for bad input.
    """
    try:
        tolerances = read_tolerances(tol_file) if tol_file else None
        _norm_tol("--rtol/--atol", {"rel": rtol, "abs": atol})
        info_new, info_ref = file_info(new), file_info(ref)
        rows = diff_histories(new, ref, series=list(series) or None, tolerances=tolerances,
                              rtol=rtol, atol=atol)
    except (ResultsFileError, ValueError) as exc:
        _fail(str(exc))
    except DeckError as exc:
        _fail(str(exc).splitlines()[0])
    click.echo(f"NEW {info_new.describe()}")
    click.echo(f"REF {info_ref.describe()}")
    for tag, inf in (("NEW", info_new), ("REF", info_ref)):
        if inf.status != "completed":
            click.echo(f"warning: the {tag} run did not complete (status {inf.status})")
    click.echo(format_table(rows))
    if csv_path:
        try:
            write_csv(rows, csv_path)
        except OSError as exc:
            _fail(f"cannot write {csv_path}: {exc.strerror or exc}")
    sys.exit(0 if rows and all(r.passed for r in rows) else 1)
