"""Cross-section of a formed laminate: ``afpform section RESULTS --point P --normal N``.

A plane cut through every ply of a frame, for comparison with CT images or micrographs.
Each shell element is split into two triangles along d13 (as the contact surfaces are),
each triangle crossing the plane gives a segment, and the segments of a ply are chained
into polylines through the mesh edges they share. Each ply gives three lines: its
mid-surface and its two faces (the mid-surface moved by +- thickness/2 along the node
normals, the area-weighted mean of the element normals, with the node's mean thickness).

Outputs: CSV (one row per point: ply, surface, line, point, x, y, z, s, thickness; s is
the arc length along the line) and a VTU of line cells with cell data part_id, surface
(0 mid, 1 top = +normal side, -1 bottom) for ParaView.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import click
import numpy as np

from .compare import CompareError, _open_results, _read_frame

SURFACES = {"mid": 0, "top": 1, "bottom": -1}


@dataclass
class SectionLine:
    """One polyline of the cut: ply (part name), surface (mid / top / bottom), points (k,3),
    thickness (k,) of the cut elements at each point."""

    ply: str
    part_id: int
    surface: str
    points: np.ndarray
    thickness: np.ndarray

    @property
    def arc_length(self) -> np.ndarray:
        d = np.linalg.norm(np.diff(self.points, axis=0), axis=1)
        return np.concatenate([[0.0], np.cumsum(d)])


def cut_triangles(x: np.ndarray, tri: np.ndarray, origin, normal, values=None) -> list:
    """Polylines where the plane through origin with normal cuts the triangle mesh (x (n,3),
    tri (t,3)): a list of (points (k,3), values (k,)) with the nodal values (n,) (default 0)
    interpolated along the cut edges. Vertices exactly on the plane are nudged to its
    positive side by 1e-12 of the mesh size (so a cut never runs along an edge twice)."""
    vals = np.zeros(len(x)) if values is None else np.asarray(values, float)
    nrm = np.asarray(normal, float)
    nrm = nrm / np.linalg.norm(nrm)
    d = (x - np.asarray(origin, float)) @ nrm
    size = float(np.ptp(x, axis=0).max()) if len(x) else 1.0
    d = np.where(np.abs(d) < 1e-12 * size, 1e-12 * size, d)
    s = np.sign(d)
    cross = ~((s[tri] > 0).all(axis=1) | (s[tri] < 0).all(axis=1))
    seg_edges = []                   # per crossing triangle: its two cut edges (i, j), i < j
    for t in tri[cross]:
        es = []
        for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
            if s[a] != s[b]:
                es.append((min(a, b), max(a, b)))
        if len(es) == 2 and es[0] != es[1]:
            seg_edges.append(es)
    if not seg_edges:
        return []

    def point(e):
        a, b = e
        w = d[a] / (d[a] - d[b])
        return np.append(x[a] + w * (x[b] - x[a]), vals[a] + w * (vals[b] - vals[a]))

    nbr: dict = {}
    for k, (e0, e1) in enumerate(seg_edges):
        nbr.setdefault(e0, []).append(k)
        nbr.setdefault(e1, []).append(k)
    used = np.zeros(len(seg_edges), bool)
    lines = []
    # start at open ends first (edges used once), then the closed loops
    starts = [e for e, ks in nbr.items() if len(ks) == 1] + list(nbr)
    for e_start in starts:
        ks = [k for k in nbr[e_start] if not used[k]]
        if not ks:
            continue
        chain = [e_start]
        e, k = e_start, ks[0]
        while True:
            used[k] = True
            e0, e1 = seg_edges[k]
            e = e1 if e0 == e else e0
            chain.append(e)
            nxt = [q for q in nbr[e] if not used[q]]
            if not nxt:
                break
            k = nxt[0]
        pv = np.array([point(c) for c in chain])
        lines.append((pv[:, :3], pv[:, 3]))
    return lines


def _triangles(conn: np.ndarray) -> np.ndarray:
    tri = conn[:, 3] == conn[:, 2]
    return np.concatenate([conn[:, [0, 1, 2]], conn[~tri][:, [0, 2, 3]]])


def _node_normals_thickness(x, conn, thick):
    d = np.cross(x[conn[:, 2]] - x[conn[:, 0]], x[conn[:, 3]] - x[conn[:, 1]])
    n = np.zeros_like(x)
    t = np.zeros(len(x))
    c = np.zeros(len(x))
    for j in range(4):
        np.add.at(n, conn[:, j], d)
        np.add.at(t, conn[:, j], thick)
        np.add.at(c, conn[:, j], 1.0)
    n /= np.maximum(np.linalg.norm(n, axis=1), 1e-300)[:, None]
    return n, t / np.maximum(c, 1.0)


def section_lines(points, conn, part_id, thickness, names, origin, normal) -> list[SectionLine]:
    """The cut of every part (ply) of a frame: mid-surface and both faces."""
    out = []
    for p in np.unique(part_id):
        cp = conn[part_id == p]
        used = np.unique(cp)
        local = np.full(len(points), -1, np.int64)
        local[used] = np.arange(len(used))
        c = local[cp]
        x = points[used]
        n, t = _node_normals_thickness(x, c, thickness[part_id == p])
        tri = _triangles(c)
        name = names[p] if names and p < len(names) else f"part{p}"
        for surf, sign in SURFACES.items():
            xs = x + (0.5 * sign * t)[:, None] * n
            for line, tl in cut_triangles(xs, tri, origin, normal, t):
                out.append(SectionLine(name, int(p), surf, line, tl))
    return out


def write_section_csv(lines: list[SectionLine], path: Path) -> Path:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["ply", "surface", "line", "point", "x", "y", "z", "s", "thickness"])
        for k, ln in enumerate(lines):
            for i, (p, s, t) in enumerate(zip(ln.points, ln.arc_length, ln.thickness,
                                              strict=True)):
                w.writerow([ln.ply, ln.surface, k, i, *(f"{v:.9g}" for v in p), f"{s:.9g}",
                            f"{t:.9g}"])
    return path


def write_section_vtu(lines: list[SectionLine], path: Path) -> Path:
    import meshio
    pts, cells, pid, surf = [], [], [], []
    off = 0
    for ln in lines:
        k = len(ln.points)
        pts.append(ln.points)
        cells.append(np.stack([np.arange(off, off + k - 1), np.arange(off + 1, off + k)], 1))
        pid.append(np.full(k - 1, ln.part_id, np.int32))
        surf.append(np.full(k - 1, SURFACES[ln.surface], np.int32))
        off += k
    if not pts:
        pts, cells, pid, surf = [np.zeros((0, 3))], [np.zeros((0, 2), int)], [np.zeros(0)], \
            [np.zeros(0)]
    meshio.write(path, meshio.Mesh(np.concatenate(pts), [("line", np.concatenate(cells))],
                                   cell_data={"part_id": [np.concatenate(pid)],
                                              "surface": [np.concatenate(surf)]}))
    return path


def _vector(text: str, what: str):
    try:
        v = [float(s) for s in text.replace(" ", "").split(",")]
    except ValueError:
        raise click.BadParameter(f"{what} must be three numbers X,Y,Z, got {text!r}") from None
    if len(v) != 3 or not all(np.isfinite(v)):
        raise click.BadParameter(f"{what} must be three finite numbers X,Y,Z, got {text!r}")
    return np.array(v)


@click.command("section")
@click.argument("results", metavar="RESULTS", type=click.Path())
@click.option("--point", required=True, metavar="X,Y,Z", help="A point of the cutting plane.")
@click.option("--normal", required=True, metavar="NX,NY,NZ", help="The plane's normal.")
@click.option("--frame", type=int, default=-1, show_default=True,
              help="Frame index (negative counts from the end).")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help="Folder for section.csv and section.vtu (default: the results folder).")
def section(results, point, normal, frame, out_dir):
    """Cut every ply of a frame with a plane (mid-surface and both faces) and write the lines
    as CSV and VTU, for comparison with CT cross-sections."""
    p = _vector(point, "--point")
    n = _vector(normal, "--normal")
    if not np.linalg.norm(n) > 0:
        raise click.BadParameter("--normal must not be zero")
    try:
        res = _open_results(results)
        k = frame if frame >= 0 else len(res.frames) + frame
        if not 0 <= k < len(res.frames):
            raise click.BadParameter(f"frame {frame} does not exist ({len(res.frames)} frames)")
        fr = _read_frame(res, k)
        if "thickness" not in fr.mesh.cell_data:
            raise CompareError(f"frame {k} has no cell field 'thickness'")
        thick = np.concatenate([np.asarray(a) for a in fr.mesh.cell_data["thickness"]])
    except CompareError as exc:
        click.echo(f"afpform: {exc}", err=True)
        raise SystemExit(2) from None
    lines = section_lines(fr.points, fr.conn, fr.part_id, thick, res.parts, p, n)
    out = Path(out_dir) if out_dir else res.folder
    out.mkdir(parents=True, exist_ok=True)
    c = write_section_csv(lines, out / "section.csv")
    v = write_section_vtu(lines, out / "section.vtu")
    plies = sorted({ln.ply for ln in lines})
    click.echo(f"frame {k} (t = {fr.time:g}): {len(lines)} lines through {len(plies)} plies"
               + (f" ({', '.join(plies)})" if plies else ""))
    click.echo(f"wrote {c} and {v}")
