"""``afpform compare``: fibre angles of a forming result against measured areas.

Reads a results folder (``results.h5`` and its VTU frames), a CSV of measured areas (format in
docs/compare.md), and for each area computes the mean projected fibre angle of the named ply's
elements whose centres lie inside the area. Prints a table, writes ``compare.csv`` and
``compare.vtu`` (the frame with the cell fields ``fibre_angle``, ``angle_deviation`` and
``compare_area``).

The math is in :mod:`afpform.post.fibre_angles`. The command object is :data:`compare`
(registered on the CLI with ``main.add_command(compare)``); :func:`compare_results` is the same
computation as a function.

Every input problem raises :class:`CompareError` (a :class:`afpform.errors.DeckError`, exit code
2) located at file:line and column; the command prints it without a traceback.
"""

from __future__ import annotations

import csv
import io
import json
import math
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path

import click
import numpy as np

from afpform.errors import DeckError
from afpform.post import fibre_angles as fa
from afpform.post.cell_regions import cell_areas

__all__ = ["compare", "compare_results", "read_measured", "CompareError", "MeasuredArea",
           "AreaResult", "CompareReport"]

REQUIRED_COLUMNS = ("name", "x", "y", "size", "ply", "axis", "measured")
OPTIONAL_COLUMNS = ("shape", "std", "split", "frame")
#: free-text columns that are read and ignored
IGNORED_COLUMNS = ("note", "comment")
#: weights of the area means (compare_results, --weight)
WEIGHTS = ("area", "count", "overlap")

OUTPUT_COLUMNS = ("area", "ply", "frame", "x", "y", "n_elements", "measured", "measured_std",
                  "simulated_mean", "simulated_std", "deviation", "abs_deviation",
                  "fibre_coverage", "origin_x", "origin_y", "wrinkle", "shear_angle")

#: below this fibre coverage an area is more tow gap than tow: the run warns that its mean
#: rests on few fibres (docs/compare.md)
THIN_COVERAGE = 0.5


class CompareError(DeckError):
    """Bad input to ``afpform compare``: ``file:line: column 'c': message``."""

    def __str__(self) -> str:
        s = self.location if self.file is not None else "afpform compare"
        if self.keypath:
            s += f": column {self.keypath[-1]!r}"
        s += f": {self.message}"
        if self.excerpt:
            s += "\n" + self.excerpt
        return s


# ----------------------------------------------------------------------------- measured CSV
@dataclass
class MeasuredArea:
    """One row of the measured-areas CSV (angles in degrees, lengths in model units)."""

    name: str
    x: float
    y: float
    size: float
    ply: str  # as written: a part name or an integer part id
    axis: str  # as written: "x", "y" or a number
    axis_deg: float  # reference axis, deg from plane axis 1, counter-clockwise
    measured: float
    shape: str = "square"
    std: float = math.nan
    split: tuple[int, int] = (1, 1)
    frame: int | None = None
    file: str = ""
    line: int = 0


def _err(msg: str, file, line=None, column: str | None = None) -> CompareError:
    return CompareError(msg, file=str(file), line=line, keypath=(column,) if column else ())


def _number(text: str, file, line: int, column: str, finite: bool = True) -> float:
    try:
        v = float(text)
    except ValueError:
        raise _err(f"expected a number, got {text!r}", file, line, column) from None
    if finite and not math.isfinite(v):
        raise _err(f"expected a finite number, got {text!r}", file, line, column)
    return v


_SPLIT = re.compile(r"^\s*(\d+)\s*(?:[xX*]\s*(\d+)\s*)?$")


def read_measured(path) -> list[MeasuredArea]:
    """Parse a measured-areas CSV (see docs/compare.md). Raises :class:`CompareError`."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise _err("measured-areas file not found", path) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise _err(f"cannot read the measured-areas file: {exc}", path) from None

    header: list[str] | None = None
    header_line = 0
    rows: list[MeasuredArea] = []
    seen: dict[str, int] = {}
    for lineno, raw in enumerate(text.splitlines(), start=1):
        if not raw.strip() or raw.lstrip().startswith("#"):
            continue
        try:
            fields = [f.strip() for f in next(csv.reader([raw], skipinitialspace=True))]
        except csv.Error as exc:
            raise _err(f"cannot parse the line as CSV: {exc}", path, lineno) from None
        if header is None:
            header = [f.lower() for f in fields]
            header_line = lineno
            known = REQUIRED_COLUMNS + OPTIONAL_COLUMNS + IGNORED_COLUMNS
            for col in header:
                if col not in known:
                    raise _err(f"unknown column {col!r}; the columns are "
                               f"{', '.join(REQUIRED_COLUMNS + OPTIONAL_COLUMNS)}",
                               path, lineno, col or "<empty>")
            for col in REQUIRED_COLUMNS:
                if col not in header:
                    raise _err(f"missing column {col!r} in the header (found: "
                               f"{', '.join(header)}; required: {', '.join(REQUIRED_COLUMNS)})",
                               path, lineno, col)
            dup = sorted({c for c in header if header.count(c) > 1})
            if dup:
                raise _err("column given twice in the header", path, lineno, dup[0])
            continue
        if len(fields) != len(header):
            raise _err(f"{len(fields)} fields, but the header (line {header_line}) has "
                       f"{len(header)} columns", path, lineno)
        rec = dict(zip(header, fields, strict=True))
        for col in REQUIRED_COLUMNS:
            if rec[col] == "":
                raise _err("empty value; a value is required", path, lineno, col)
        name = rec["name"]
        if name in seen:
            raise _err(f"area name {name!r} already used on line {seen[name]}", path, lineno,
                       "name")
        seen[name] = lineno
        x = _number(rec["x"], path, lineno, "x")
        y = _number(rec["y"], path, lineno, "y")
        size = _number(rec["size"], path, lineno, "size")
        if size <= 0:
            raise _err(f"size must be > 0, got {rec['size']!r}", path, lineno, "size")
        axis = rec["axis"]
        if axis.lower() == "x":
            axis_deg = 0.0
        elif axis.lower() == "y":
            axis_deg = 90.0
        else:
            try:
                axis_deg = float(axis)
            except ValueError:
                raise _err(f"expected x, y or an angle in degrees, got {axis!r}", path, lineno,
                           "axis") from None
            if not math.isfinite(axis_deg):
                raise _err(f"expected a finite angle, got {axis!r}", path, lineno, "axis")
        measured = _number(rec["measured"], path, lineno, "measured")
        shape = (rec.get("shape") or "square").lower()
        if shape not in ("square", "circle"):
            raise _err(f"expected square or circle, got {rec['shape']!r}", path, lineno, "shape")
        std = math.nan
        if rec.get("std"):
            std = _number(rec["std"], path, lineno, "std")
            if std < 0:
                raise _err(f"a standard deviation must be >= 0, got {rec['std']!r}", path,
                           lineno, "std")
        split = (1, 1)
        if rec.get("split"):
            m = _SPLIT.match(rec["split"])
            if not m:
                raise _err(f"expected NxM (e.g. 2x2) or N, got {rec['split']!r}", path, lineno,
                           "split")
            nx = int(m.group(1))
            ny = int(m.group(2)) if m.group(2) is not None else nx
            if nx < 1 or ny < 1:
                raise _err(f"split counts must be >= 1, got {rec['split']!r}", path, lineno,
                           "split")
            split = (nx, ny)
        frame = None
        if rec.get("frame"):
            try:
                frame = int(rec["frame"])
            except ValueError:
                raise _err(f"expected an integer frame index, got {rec['frame']!r}", path,
                           lineno, "frame") from None
        rows.append(MeasuredArea(name=name, x=x, y=y, size=size, ply=rec["ply"], axis=axis,
                                 axis_deg=axis_deg, measured=measured, shape=shape, std=std,
                                 split=split, frame=frame, file=str(path), line=lineno))
    if header is None:
        raise _err("the file has no header line (name, x, y, size, ply, axis, measured)", path)
    if not rows:
        raise _err("no areas: the file has a header but no data rows", path)
    return rows


# ----------------------------------------------------------------------------- results
@dataclass
class _Results:
    folder: Path
    h5: Path
    parts: list[str] | None
    frames: list[tuple[float, str]]
    time_unit: str
    length_unit: str = ""


def _open_results(path) -> _Results:
    import h5py

    from afpform.output.hdf5 import read_part_names

    p = Path(path)
    if p.is_dir():
        h5 = p / "results.h5"
        if not h5.exists():
            cands = sorted(p.glob("*.h5"))
            if not cands:
                raise _err("no results.h5 in the results folder", p)
            if len(cands) > 1:
                names = ", ".join(c.name for c in cands)
                raise _err(f"no results.h5 and several .h5 files ({names}); give the file "
                           "itself", p)
            h5 = cands[0]
    elif p.exists():
        h5 = p
    else:
        raise _err("results folder or file not found", p)
    try:
        with h5py.File(h5, "r", locking=False) as f:
            meta = f["meta"].attrs if "meta" in f else {}
            parts = read_part_names(f)
            time_unit = length_unit = ""
            if "units" in meta:
                try:
                    units = json.loads(meta["units"])
                    time_unit = str(units.get("time", ""))
                    length_unit = str(units.get("length", ""))
                except (TypeError, ValueError, AttributeError):
                    time_unit = length_unit = ""
            if "frames" not in f:
                raise _err("no /frames group: not an afpform results file", h5)
            g = f["frames"]
            n = int(g.attrs.get("nframes", len(g["time"])))
            times = [float(t) for t in g["time"][:n]]
            files = list(g["file"].asstr()[:n])
    except CompareError:
        raise
    except (OSError, KeyError, ValueError, TypeError) as exc:
        raise _err(f"cannot read the results file: {exc}", h5) from None
    if not files:
        raise _err("the results file lists no frames", h5)
    return _Results(folder=h5.parent, h5=h5, parts=parts, frames=list(zip(times, files,
                    strict=True)), time_unit=time_unit, length_unit=length_unit)


@dataclass
class _Frame:
    index: int
    time: float
    path: Path
    mesh: object  # meshio.Mesh
    points: np.ndarray  # (n, 3)
    conn: np.ndarray  # (e, 4), triangles with conn[:, 3] == conn[:, 2]
    fibre1: np.ndarray  # (e, 3)
    part_id: np.ndarray  # (e,)
    #: optional cell fields averaged per area (AREA_FIELDS), None where the frame has none
    wrinkle: np.ndarray | None = None  # (e,) wrinkle indicator [deg]
    shear_angle: np.ndarray | None = None  # (e,) in-plane shear angle [deg]


def _read_frame(res: _Results, index: int) -> _Frame:
    import meshio

    from afpform.output.vtu import frame_cells

    t, rel = res.frames[index]
    path = res.folder / rel
    if not path.exists():
        raise _err(f"frame {index} file not found (listed in {res.h5.name})", path)
    try:
        mesh = meshio.read(path)
    except Exception as exc:  # meshio raises various types for broken files
        raise _err(f"cannot read frame {index}: {type(exc).__name__}: {exc}", path) from None
    try:
        conn = frame_cells(mesh)
    except ValueError as exc:
        raise _err(str(exc), path) from None
    ne = conn.shape[0]

    def cell_field(name, ncomp):
        if name not in mesh.cell_data:
            raise _err(f"frame {index} has no cell field {name!r} (fields: "
                       f"{', '.join(mesh.cell_data) or 'none'})", path)
        a = np.concatenate([np.asarray(x) for x in mesh.cell_data[name]])
        want = (ne,) if ncomp is None else (ne, ncomp)
        if a.shape != want:
            raise _err(f"cell field {name!r} has shape {a.shape}, expected {want}", path)
        return a

    optional = {k: cell_field(k, None).astype(np.float64) if k in mesh.cell_data else None
                for k in ("wrinkle", "shear_angle")}
    return _Frame(index=index, time=t, path=path, mesh=mesh,
                  points=np.asarray(mesh.points, dtype=np.float64), conn=conn,
                  fibre1=cell_field("fibre1", 3).astype(np.float64),
                  part_id=cell_field("part_id", None).astype(np.int64), **optional)


# ----------------------------------------------------------------------------- computation
@dataclass
class AreaResult:
    """One row of the comparison (a measured area, or one sub-area of a split area)."""

    name: str
    ply: str
    part_id: int
    frame: int
    x: float
    y: float
    n_elements: int  # elements of the ply inside with a defined projected fibre angle
    n_inside: int  # elements of the ply whose centre is inside (n_elements + undefined ones)
    measured: float
    measured_std: float
    mean: float  # simulated axial mean, deg, relative to the area's axis, in (-90, 90]
    std: float  # simulated axial std, deg
    deviation: float  # mean - measured wrapped into (-90, 90]; NaN for an empty area
    line: int = 0
    #: share of the ply's surface inside the area that its tows cover: the reference (fibre)
    #: area of the overlapping elements over their current area there (1 as laid, 1/s where
    #: the tows spread s-fold into gaps, > 1 where the ply gathered); NaN where no element
    #: overlaps
    coverage: float = math.nan
    #: where the area's material lay before forming: the same weighted mean as the angle's of
    #: the elements' reference centres (frame positions minus the `displacement` field),
    #: projected on the plane; NaN where the frame has no displacement or no element counts
    origin_x: float = math.nan
    origin_y: float = math.nan
    #: the same weighted means of the frame's wrinkle indicator (the angle between an
    #: element's normal and its smoothed neighbourhood's, forming_fields) and of the
    #: magnitude of its in-plane shear angle, deg; NaN where the frame has no such field
    wrinkle: float = math.nan
    shear: float = math.nan

    @property
    def abs_deviation(self) -> float:
        return abs(self.deviation)


@dataclass
class CompareReport:
    rows: list[AreaResult]
    #: per frame index used: dict of full-mesh cell arrays fibre_angle, angle_deviation,
    #: compare_area
    fields: dict[int, dict[str, np.ndarray]] = field(default_factory=dict)
    frames: dict[int, _Frame] = field(default_factory=dict)
    main_frame: int = -1
    results: _Results | None = None
    weight: str = "area"
    #: the measured areas the rows come from (a split area's rows share one)
    areas: list[MeasuredArea] = field(default_factory=list)

    @property
    def mean_abs_deviation(self) -> float:
        d = [r.abs_deviation for r in self.rows if r.n_elements > 0]
        return float(np.mean(d)) if d else math.nan

    @property
    def n_empty(self) -> int:
        return sum(1 for r in self.rows if r.n_elements == 0)


def _resolve_ply(area: MeasuredArea, parts: list[str] | None) -> tuple[int, str]:
    if parts is not None and area.ply in parts:
        return parts.index(area.ply), area.ply
    try:
        pid = int(area.ply)
    except ValueError:
        pid = None
    if pid is not None and (parts is None or 0 <= pid < len(parts)):
        return pid, (parts[pid] if parts is not None else str(pid))
    known = ", ".join(parts) if parts else "(the results file has no part names)"
    if pid is not None:
        msg = f"part id {pid} out of range 0..{len(parts) - 1} (parts: {known})"
    else:
        msg = f"unknown ply {area.ply!r}; the parts of the results are: {known}"
    raise _err(msg, area.file, area.line, "ply")


def _frame_index(k: int, n: int, where: tuple) -> int:
    i = k if k >= 0 else n + k
    if not 0 <= i < n:
        raise _err(f"frame {k} out of range: the results have {n} frames (0..{n - 1}, or "
                   f"negative from the end)", *where)
    return i


def compare_results(results, measured, frame: int | None = None, normal=(0.0, 0.0, 1.0),
                    weight: str = "area") -> CompareReport:
    """Compare the fibre angles of a results folder (or its .h5) with measured areas.

    measured: a CSV path or a list of :class:`MeasuredArea`; frame: index into /frames
    (negative from the end; default the last) used for rows without a ``frame`` value;
    normal: (3,) normal of the projection plane; weight: ``"area"`` (projected element areas
    of the elements whose centres lie in the area), ``"count"`` (the same elements, equal
    weights) or ``"overlap"`` (every element of the ply that overlaps the area, weighted by
    its fibre content there: the share of its projected area inside the area times its
    reference area, so a tow spread over a gap counts with its own fibres only). Raises
    :class:`CompareError` for bad input.
    """
    if weight not in WEIGHTS:
        raise ValueError(f"weight must be one of {', '.join(WEIGHTS)}, got {weight!r}")
    areas = read_measured(measured) if not isinstance(measured, list) else measured
    res = _open_results(results)
    nfr = len(res.frames)
    main = _frame_index(-1 if frame is None else int(frame), nfr, ("--frame",))
    try:
        basis = fa.plane_basis(normal)
    except ValueError as exc:
        raise _err(str(exc), "--normal") from None

    resolved = []
    for a in areas:
        pid, pname = _resolve_ply(a, res.parts)
        k = main if a.frame is None else _frame_index(a.frame, nfr, (a.file, a.line, "frame"))
        resolved.append((a, pid, pname, k))

    report = CompareReport(rows=[], main_frame=main, results=res, weight=weight,
                           areas=list(areas))
    geo: dict[int, tuple] = {}
    for k in sorted({main} | {r[3] for r in resolved}):
        fr = _read_frame(res, k)
        xy = fa.project(fa.element_centres(fr.points, fr.conn), basis)
        proj = fa.projected_areas(fr.points, fr.conn, basis)
        w = proj if weight == "area" else np.ones(fr.conn.shape[0])
        ang0 = fa.projected_angles(fr.fibre1, basis, 0.0)
        ne = fr.conn.shape[0]
        report.frames[k] = fr
        report.fields[k] = {"fibre_angle": ang0,
                            "angle_deviation": np.full(ne, np.nan),
                            "compare_area": np.full(ne, -1, dtype=np.int32)}
        # per element: reference (fibre) and current area per projected area, so that an
        # element's projected overlap with an area converts to either
        aproj = np.maximum(proj, 1e-300)
        surface_area = cell_areas(fr.points, fr.conn)
        fibre_area = _fibre_areas(fr, surface_area) / aproj
        surface_area = surface_area / aproj
        geo[k] = (xy, w, ang0, fibre_area, surface_area, _reference_centres(fr, basis))

    for a, pid, pname, k in resolved:
        fr = report.frames[k]
        xy, w0, ang0, fibre_area, surface_area, xy0 = geo[k]
        inside = (fr.part_id == pid) & fa.area_mask(xy, (a.x, a.y), a.size, a.shape)
        ang = fa.fold_axial(ang0 - a.axis_deg)
        nx, ny = a.split
        ij = fa.split_index(xy, (a.x, a.y), a.size, nx, ny)
        poly = fa.area_polygon((a.x, a.y), a.size, a.shape)
        for i in range(nx):
            for j in range(ny):
                if (nx, ny) == (1, 1):
                    sel, name, cx, cy = inside, a.name, a.x, a.y
                    clips = [poly]
                else:
                    sel = inside & (ij[:, 0] == i) & (ij[:, 1] == j)
                    name = f"{a.name}/{i + 1},{j + 1}"
                    cx = a.x + (i + 0.5 - 0.5 * nx) * a.size / nx
                    cy = a.y + (j + 0.5 - 0.5 * ny) * a.size / ny
                    hx, hy = 0.5 * a.size / nx, 0.5 * a.size / ny
                    clips = [poly, fa.rectangle((cx - hx, cy - hy), (cx + hx, cy + hy))]
                ov = fa.overlap_areas(fr.points, fr.conn, basis, clips,
                                      np.flatnonzero(fr.part_id == pid))
                surf = float(np.dot(ov, surface_area))
                coverage = float(np.dot(ov, fibre_area)) / surf if surf > 0.0 else math.nan
                w = w0
                if weight == "overlap":
                    sel = ov > 0.0
                    w = ov * fibre_area
                mean, std, n = fa.axial_mean(ang[sel], w[sel])
                dev = float(fa.fold_axial(mean - a.measured)) if n else math.nan
                ox = oy = math.nan
                wsum = float(w[sel].sum()) if n else 0.0
                if xy0 is not None and wsum > 0.0:
                    ox, oy = (float(v) for v in w[sel] @ xy0[sel] / wsum)
                wr, sh = (float(w[sel] @ np.abs(f[sel]) / wsum) if f is not None and wsum > 0.0
                          else math.nan for f in (fr.wrinkle, fr.shear_angle))
                row = AreaResult(name=name, ply=pname, part_id=pid, frame=k, x=cx, y=cy,
                                 n_elements=n, n_inside=int(sel.sum()), measured=a.measured,
                                 measured_std=a.std, mean=mean, std=std, deviation=dev,
                                 line=a.line, coverage=coverage, origin_x=ox, origin_y=oy,
                                 wrinkle=wr, shear=sh)
                f = report.fields[k]
                f["angle_deviation"][sel] = fa.fold_axial(ang[sel] - a.measured)
                f["compare_area"][sel] = len(report.rows)
                report.rows.append(row)
    return report


def _reference_centres(fr: _Frame, basis) -> np.ndarray | None:
    """(e, 2) projected reference centres of a frame's elements (positions minus the
    `displacement` point field); None where the frame has no such field."""
    d = fr.mesh.point_data.get("displacement")
    if d is None or np.shape(d) != fr.points.shape:
        return None
    x0 = fr.points - np.asarray(d, dtype=np.float64)
    return fa.project(fa.element_centres(x0, fr.conn), basis)


def _fibre_areas(fr: _Frame, a: np.ndarray) -> np.ndarray:
    """Reference (undeformed) area of each element of a frame, its fibre content: the current
    area over the membrane J = exp(e_xx + e_yy) of the frame's log strain (`strain`, det of the
    stretch = exp of its log's trace); the current area where the frame has no strain field.
    a: (e,) the current areas (cell_regions.cell_areas)."""
    st = fr.mesh.cell_data.get("strain")
    if st is None:
        return a
    e = np.concatenate([np.asarray(b, dtype=np.float64) for b in st])
    if e.ndim != 2 or e.shape[0] != a.shape[0] or e.shape[1] < 2:
        return a
    return a * np.exp(-(e[:, 0] + e[:, 1]))


# ----------------------------------------------------------------------------- output
def _fmt(v: float, nd: int = 2, axial: bool = False) -> str:
    """v with nd decimals, no "-0.00"; axial=True also shows a value that rounds to -90 as 90
    (the same fibre)."""
    if v is None or not math.isfinite(v):
        return "nan"
    r = round(v, nd) + 0.0
    if axial and r <= -90.0:
        r += 180.0
    return f"{r:.{nd}f}"


def format_table(report: CompareReport) -> str:
    """The printed table: one line per area."""
    head = ("area", "ply", "n", "measured", "meas std", "sim mean", "sim std", "|dev|", "cover",
            "from x", "from y", "wrinkle", "shear")
    lines = []
    for r in report.rows:
        lines.append((r.name, r.ply, str(r.n_elements), _fmt(r.measured),
                      "" if not math.isfinite(r.measured_std) else _fmt(r.measured_std),
                      _fmt(r.mean, axial=True), _fmt(r.std), _fmt(r.abs_deviation),
                      _fmt(r.coverage), _fmt(r.origin_x, 1), _fmt(r.origin_y, 1),
                      _fmt(r.wrinkle, 1), _fmt(r.shear, 1)))
    wid = [max(len(h), *(len(li[c]) for li in lines)) for c, h in enumerate(head)]
    left = 2  # area and ply left-aligned, numbers right-aligned

    def fmt(cols):
        return "  ".join(c.ljust(wid[i]) if i < left else c.rjust(wid[i])
                         for i, c in enumerate(cols)).rstrip()

    out = [fmt(head), "  ".join("-" * w for w in wid)]
    out += [fmt(li) for li in lines]
    return "\n".join(out)


def write_csv(report: CompareReport, path: Path) -> None:
    buf = io.StringIO()
    wr = csv.writer(buf, lineterminator="\n")
    wr.writerow(OUTPUT_COLUMNS)

    def num(v):
        return "nan" if not math.isfinite(v) else repr(float(v))

    for r in report.rows:
        wr.writerow([r.name, r.ply, r.frame, num(r.x), num(r.y), r.n_elements, num(r.measured),
                     num(r.measured_std), num(r.mean), num(r.std), num(r.deviation),
                     num(r.abs_deviation), num(r.coverage), num(r.origin_x), num(r.origin_y),
                     num(r.wrinkle), num(r.shear)])
    path.write_text(buf.getvalue(), encoding="utf-8")


def write_vtu(report: CompareReport, k: int, path: Path) -> None:
    """Write frame k with the comparison's cell fields added to ``path`` (.vtu).

    Written by the project's :class:`afpform.output.FrameWriter` (same format as the frames,
    TimeValue included) into a temporary folder next to ``path``, then renamed into place.
    """
    import os
    import tempfile

    from afpform.output import FrameWriter

    fr = report.frames[k]
    m = fr.mesh
    cell_data = {name: np.concatenate([np.asarray(b) for b in blocks])
                 for name, blocks in m.cell_data.items()}
    cell_data.update(report.fields[k])
    path = Path(path)
    with tempfile.TemporaryDirectory(prefix=".compare-", dir=path.parent) as tmp:
        w = FrameWriter(Path(tmp), "compare", fr.conn)
        rel = w.write(fr.time, fr.points, point_data=dict(m.point_data), cell_data=cell_data)
        os.replace(Path(tmp) / rel, path)


def _parse_normal(text: str):
    parts = [p for p in re.split(r"[,\s]+", text.strip()) if p]
    try:
        v = [float(p) for p in parts]
    except ValueError:
        v = []
    if len(v) != 3 or not all(math.isfinite(c) for c in v) or not any(v):
        raise _err(f"expected three numbers nx,ny,nz (not all zero), got {text!r}", "--normal")
    return v


def _run(results, measured_path, frame, normal, weight, out_dir, plot=False) -> None:
    nvec = _parse_normal(normal)
    rep = compare_results(results, measured_path, frame=frame, normal=nvec, weight=weight)
    res = rep.results
    out = Path(out_dir) if out_dir is not None else res.folder
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _err(f"cannot create the output folder: {exc.strerror or exc}", out) from None

    tu = f" {res.time_unit}" if res.time_unit else ""
    used = sorted({r.frame for r in rep.rows})
    desc = ", ".join(f"{k} (t = {res.frames[k][0]:.6g}{tu})" for k in used)
    click.echo(f"results: {res.h5}; frame{'s' if len(used) > 1 else ''} {desc} of "
               f"{len(res.frames)}")
    wdesc = {"area": "projected element area", "count": "element count",
             "overlap": "fibre content of the elements' overlap with the area"}[weight]
    click.echo(f"plane normal ({', '.join(f'{c:g}' for c in nvec)}); angles in deg, axial, in "
               f"(-90, 90]; mean weighted by {wdesc}")
    click.echo(format_table(rep))
    for r in rep.rows:
        if r.n_elements == 0:
            none = ("no element of this ply overlaps it" if weight == "overlap" else
                    "no element centre of this ply lies inside")
            why = (none if r.n_inside == 0 else
                   f"{r.n_inside} elements inside, but their fibres are normal to the plane")
            click.echo(f"warning: area {r.name!r} (ply {r.ply}, frame {r.frame}): {why}; "
                       f"reported as NaN", err=True)
        elif r.coverage < THIN_COVERAGE:
            click.echo(f"warning: area {r.name!r} (ply {r.ply}, frame {r.frame}): the ply's "
                       f"tows cover {100 * r.coverage:.0f} % of its surface there (tow gaps): "
                       f"its mean rests on few fibres", err=True)
    n_ok = len(rep.rows) - rep.n_empty
    click.echo(f"mean |deviation|: {_fmt(rep.mean_abs_deviation)} deg over {n_ok} area"
               f"{'' if n_ok == 1 else 's'} with elements; {rep.n_empty} empty area"
               f"{'' if rep.n_empty == 1 else 's'}")

    csv_path = out / "compare.csv"
    vtu_path = out / "compare.vtu"
    try:
        write_csv(rep, csv_path)
        write_vtu(rep, rep.main_frame, vtu_path)
        written = [csv_path, vtu_path]
        for k in rep.frames:
            if k != rep.main_frame:
                p = out / f"compare_frame{k}.vtu"
                write_vtu(rep, k, p)
                written.append(p)
        if plot:
            from afpform.post.compare_plot import plot_report
            plot_report(rep, out / "compare.png", normal=nvec)
            written.append(out / "compare.png")
    except OSError as exc:
        raise _err(f"cannot write the output: {exc.strerror or exc}",
                   getattr(exc, "filename", None) or out) from None
    click.echo("wrote " + ", ".join(str(p) for p in written))


@click.command("compare")
@click.argument("results", metavar="RESULTS", type=click.Path())
@click.option("--measured", "measured_path", required=True, metavar="AREAS.csv",
              type=click.Path(dir_okay=False),
              help="CSV of measured areas (columns name, x, y, size, ply, axis, measured; "
                   "optional shape, std, split, frame). See docs/compare.md.")
@click.option("--frame", type=int, default=None,
              help="Frame index (default: the last; negative counts from the end).")
@click.option("--normal", default="0,0,1", show_default=True, metavar="NX,NY,NZ",
              help="Normal of the projection (tool) plane.")
@click.option("--weight", type=click.Choice(list(WEIGHTS)), default="area",
              show_default=True,
              help="Weights of the area mean: projected areas or count of the elements whose "
                   "centres lie inside, or the fibre content of every element's overlap "
                   "with the area.")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help="Folder for compare.csv and compare.vtu (default: the results folder).")
@click.option("--plot", is_flag=True,
              help="Also write compare.png: the ply's fibre-angle map in top view with the "
                   "areas and their measured and simulated means.")
def compare(results, measured_path, frame, normal, weight, out_dir, plot):
    """Compare the fibre angles of RESULTS (a results folder or its .h5) with measured areas.

    For each area of the CSV the mean fibre angle of the ply's elements whose centres lie in
    the area, projected onto the tool plane, is compared with the measured mean. Prints a table
    and the mean absolute deviation; writes compare.csv and compare.vtu.
    """
    try:
        _run(results, measured_path, frame, normal, weight, out_dir, plot)
    except DeckError as exc:
        click.echo(f"afpform: {exc}", err=True)
        sys.exit(exc.exit_code)
