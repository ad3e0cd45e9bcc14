"""The fishnet (pin-jointed net) kinematic draping algorithm and its exports.

Mack & Taylor (1956), Van West, Pipes & Keefe (1990), Long & Rudd (1994):
the fabric is a net of inextensible fibres of two families crossing at
pin joints a distance L apart; the joints do not slip and the fibres may
rotate freely about them (trellising, in-plane shear), so the fabric maps on
the surface with every link of length L.

1. The seed point on the surface and two fibre directions in its tangent
   plane (angles from a reference direction, counter-clockwise about the
   surface normal) start four half *generator* paths, geodesics stepped with
   chord L (:meth:`Surface.geodesic_step`): nodes (i, 0) and (0, j).
2. Every other node (i, j) is the point of the surface at distance L from
   both of its known neighbours (i - si, j) and (i, j - sj) (si, sj = signs
   of i, j), on the far side from (i - si, j - sj)
   (:meth:`Surface.circle_intersection`). Nodes are solved by fronts
   |i| + |j| = k, vectorised over the four quadrants.
3. A node is left out (NaN, ``valid`` False) where its point is off the
   surface's domain, where the spheres do not meet (a locked cell) or where
   a parent is missing; the net ends there.

Shear angle of a cell: gamma = 90° - theta, theta the mean over the cell's
four corners of the angle between fibre 1 (+i) and fibre 2 (+j) there, each
direction the tangent at the corner of the geodesic to the neighbouring node
(:meth:`Surface.tangent_toward`; exact on a plane, sphere and cylinder).
gamma > 0: the fibres have closed up (theta < 90°); gamma < 0: opened.
The angle theta is unsigned (0..180°).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .surfaces import DrapeError, Surface, _dot, _perpendicular, _unit

__all__ = [
    "DrapeResult",
    "drape",
    "parse_extent",
    "write_flat",
    "write_mesh",
    "write_outline_csv",
    "write_shear_map",
]

#: refuse nets larger than this many nodes (memory)
MAX_NODES = 4_000_000
#: default cap on each half generator of a bounded surface (the surface's end stops it first)
DEFAULT_MAX_CELLS = 1000


# --------------------------------------------------------------------------- result

@dataclass(eq=False)
class DrapeResult:
    """A draped net. Arrays are indexed [a, b] = node (i, j) with i = a - i0, j = b - j0.

    - ``nodes`` (ni, nj, 3): positions, NaN where ``valid`` is False;
    - ``shear`` (ni-1, nj-1): shear angle of each cell in degrees (NaN where
      ``cell_valid`` is False), gamma = 90° - angle(fibre 1, fibre 2);
    - ``fibre1``, ``fibre2`` (ni-1, nj-1, 3): unit fibre directions per cell
      (mean of the corner tangents along +i and +j);
    - ``flat`` (ni, nj, 2): the same net unsheared in the plane, (i L, j L)
      (fibre 1 along x, fibre 2 along y);
    - ``seed``, ``normal``: the seed point and the surface normal there;
      ``directions`` (2, 3): the initial fibre directions; ``angles``: their
      angles (degrees) from ``reference``.
    """

    surface: Surface
    step: float
    nodes: np.ndarray
    valid: np.ndarray
    seed_index: tuple[int, int]
    seed: np.ndarray
    normal: np.ndarray
    reference: np.ndarray
    directions: np.ndarray
    angles: tuple[float, float]
    shear: np.ndarray = field(repr=False)
    cell_valid: np.ndarray = field(repr=False)
    fibre1: np.ndarray = field(repr=False)
    fibre2: np.ndarray = field(repr=False)
    limited: dict = field(default_factory=dict)

    # -- sizes and statistics
    @property
    def shape(self) -> tuple[int, int]:
        return self.valid.shape

    @property
    def n_nodes(self) -> int:
        return int(self.valid.sum())

    @property
    def n_cells(self) -> int:
        return int(self.cell_valid.sum())

    @property
    def index_range(self) -> tuple[int, int, int, int]:
        """(i_min, i_max, j_min, j_max) of the net's index box."""
        i0, j0 = self.seed_index
        ni, nj = self.shape
        return -i0, ni - 1 - i0, -j0, nj - 1 - j0

    def shear_stats(self) -> dict:
        g = self.shear[self.cell_valid]
        if g.size == 0:
            return {"max_abs": math.nan, "mean_abs": math.nan, "min": math.nan, "max": math.nan}
        return {"max_abs": float(np.max(np.abs(g))), "mean_abs": float(np.mean(np.abs(g))),
                "min": float(g.min()), "max": float(g.max())}

    @property
    def flat(self) -> np.ndarray:
        i0, j0 = self.seed_index
        ni, nj = self.shape
        a, b = np.meshgrid(np.arange(ni) - i0, np.arange(nj) - j0, indexing="ij")
        return np.stack([a * self.step, b * self.step], axis=-1).astype(np.float64)

    def node(self, i: int, j: int) -> np.ndarray:
        """Position of net node (i, j) (seed = (0, 0)); NaN if it is not in the net."""
        i0, j0 = self.seed_index
        a, b = i + i0, j + j0
        if not (0 <= a < self.shape[0] and 0 <= b < self.shape[1]):
            return np.full(3, np.nan)
        return self.nodes[a, b].copy()

    # -- mesh
    def mesh_arrays(self):
        """(x (n, 3), conn (e, 4), node_ij (n, 2), cell_ab (e, 2)) of the valid cells.

        Quads (i, j), (i+1, j), (i+1, j+1), (i, j+1): counter-clockwise about
        fibre 1 × fibre 2, i.e. seen from the surface's normal side when the
        fibre 2 angle exceeds the fibre 1 angle by less than 180°. Nodes no
        valid cell uses are left out (a Mesh has no free nodes).
        """
        ni, nj = self.shape
        cv = self.cell_valid
        a, b = np.nonzero(cv)
        used = np.zeros((ni, nj), dtype=bool)
        for da, db in ((0, 0), (1, 0), (1, 1), (0, 1)):
            used[a + da, b + db] = True
        number = np.full((ni, nj), -1, dtype=np.int64)
        na, nb = np.nonzero(used)
        number[na, nb] = np.arange(na.size)
        x = np.ascontiguousarray(self.nodes[na, nb], dtype=np.float64)
        conn = np.stack([number[a, b], number[a + 1, b], number[a + 1, b + 1],
                         number[a, b + 1]], axis=1).astype(np.int64)
        i0, j0 = self.seed_index
        node_ij = np.stack([na - i0, nb - j0], axis=1)
        return x, np.ascontiguousarray(conn), node_ij, np.stack([a, b], axis=1)

    def to_mesh(self):
        """The net as an :class:`afpform.model.mesh.Mesh` of quads."""
        from ..model.mesh import Mesh
        x, conn, _, _ = self.mesh_arrays()
        if conn.shape[0] == 0:
            raise DrapeError("the net has no complete cell")
        return Mesh(x=x, conn=conn)

    def cell_data(self):
        """(shear (e,), fibre1 (e, 3), fibre2 (e, 3)) in the order of :meth:`mesh_arrays`."""
        a, b = np.nonzero(self.cell_valid)
        return self.shear[a, b], self.fibre1[a, b], self.fibre2[a, b]

    # -- outline
    def outline(self) -> list[np.ndarray]:
        """Boundary loops of the valid cells as node index pairs (k, 2) [a, b].

        Each loop is closed (first node not repeated), counter-clockwise in the
        flat pattern (i along x, j along y); the longest loop comes first
        (the outer boundary), holes after.
        """
        cv = self.cell_valid
        a, b = np.nonzero(cv)
        edges = {}
        for da0, db0, da1, db1 in ((0, 0, 1, 0), (1, 0, 1, 1), (1, 1, 0, 1), (0, 1, 0, 0)):
            for pa, pb, qa, qb in np.stack([a + da0, b + db0, a + da1, b + db1], 1).tolist():
                edges[((pa, pb), (qa, qb))] = True
        boundary = {}
        for (p, q) in edges:
            if (q, p) not in edges:
                boundary.setdefault(p, []).append(q)
        loops = []
        while boundary:
            start = next(iter(boundary))
            loop = [start]
            cur = start
            while True:
                nxt = boundary[cur].pop()
                if not boundary[cur]:
                    del boundary[cur]
                if nxt == start:
                    break
                loop.append(nxt)
                cur = nxt
                if cur not in boundary:          # pragma: no cover - loops always close
                    break
            loops.append(np.array(loop, dtype=np.int64))
        loops.sort(key=lambda lp: -len(lp))
        return loops

    def outline_flat(self) -> list[np.ndarray]:
        """:meth:`outline` in flat-pattern coordinates (k, 2)."""
        i0, j0 = self.seed_index
        return [np.stack([(lp[:, 0] - i0) * self.step, (lp[:, 1] - j0) * self.step], axis=1)
                .astype(np.float64) for lp in self.outline()]

    def summary(self) -> str:
        s = self.shear_stats()
        i_lo, i_hi, j_lo, j_hi = self.index_range
        return (f"net: {self.n_nodes} nodes, {self.n_cells} cells, i {i_lo}..{i_hi}, "
                f"j {j_lo}..{j_hi}, step {self.step:g}\n"
                f"shear angle: max |gamma| {s['max_abs']:.3f} deg, mean |gamma| "
                f"{s['mean_abs']:.3f} deg (range {s['min']:.3f} .. {s['max']:.3f} deg)")


# --------------------------------------------------------------------------- set-up helpers

def parse_extent(cells=None, size=None, step: float = 1.0):
    """(i_minus, i_plus, j_minus, j_plus) cell counts from ``cells`` or ``size``, or None.

    cells: n (all four half generators), [ni, nj] (ni along both halves of
    fibre 1, nj of fibre 2) or [i_minus, i_plus, j_minus, j_plus]. size: the
    longest length of each half generator from the seed, a length or
    [size_1, size_2] (cells = floor(size / step)).
    """
    if cells is not None and size is not None:
        raise DrapeError("give cells or size, not both", key="cells")
    if cells is None and size is None:
        return None
    if cells is not None:
        vals = [cells] if np.ndim(cells) == 0 else list(cells)
        if len(vals) not in (1, 2, 4) or not all(
                isinstance(v, (int, np.integer)) and not isinstance(v, bool) and v >= 0
                for v in vals):
            raise DrapeError(f"cells must be an integer >= 0, [ni, nj] or [i_minus, i_plus, "
                             f"j_minus, j_plus]; got {cells!r}", key="cells")
        vals = [int(v) for v in vals]
    else:
        raw = [size] if np.ndim(size) == 0 else list(size)
        if len(raw) not in (1, 2):
            raise DrapeError(f"size must be a length or [size_1, size_2], got {size!r}",
                             key="size")
        vals = []
        for v in raw:
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) \
                    or not math.isfinite(v) or v < 0:
                raise DrapeError(f"size must be lengths >= 0, got {size!r}", key="size")
            vals.append(int(math.floor(float(v) / step + 1e-9)))
    if len(vals) == 1:
        vals = vals * 4
    elif len(vals) == 2:
        vals = [vals[0], vals[0], vals[1], vals[1]]
    return tuple(vals)


def _seed_point(surface: Surface, seed) -> np.ndarray:
    if seed is None:
        p = np.asarray(surface.default_seed, dtype=np.float64)
    else:
        try:
            s = np.array(seed, dtype=np.float64).reshape(-1)
        except (TypeError, ValueError):
            raise DrapeError(f"seed must be [x, y] or [x, y, z], got {seed!r}",
                             key="seed") from None
        if s.shape not in ((2,), (3,)) or not np.all(np.isfinite(s)):
            raise DrapeError(f"seed must be [x, y] or [x, y, z] (finite numbers), got {seed!r}",
                             key="seed")
        if s.size == 2:
            p = surface.vertical_point(float(s[0]), float(s[1]))
            if p is None:
                raise DrapeError(f"the vertical line x = {s[0]:g}, y = {s[1]:g} does not meet "
                                 f"the surface ({surface.describe()}); give the seed as "
                                 f"[x, y, z] for its closest point", key="seed")
        else:
            p = surface.closest_point(s[None])[0]
    p = np.asarray(p, dtype=np.float64)
    if not (np.all(np.isfinite(p)) and surface.inside(p[None])[0]):
        raise DrapeError(f"the seed {np.round(p, 6).tolist()} is not on the surface "
                         f"({surface.describe()})", key="seed")
    return p


def _angles(angles) -> tuple[float, float]:
    if angles is None:
        return 0.0, 90.0
    vals = [angles] if np.ndim(angles) == 0 else list(angles)
    try:
        if any(isinstance(v, (bool, str)) for v in vals):
            raise TypeError
        vals = [float(v) for v in vals]
    except (TypeError, ValueError):
        raise DrapeError(f"angles must be a number (fibre 1; fibre 2 = +90) or [a1, a2] in "
                         f"degrees, got {angles!r}", key="angles") from None
    if len(vals) == 1:
        vals = [vals[0], vals[0] + 90.0]
    if len(vals) != 2 or not all(math.isfinite(v) for v in vals):
        raise DrapeError(f"angles must be a number or [a1, a2] in degrees, got {angles!r}",
                         key="angles")
    d = (vals[1] - vals[0]) % 180.0
    if min(d, 180.0 - d) < 1.0:
        raise DrapeError(f"the two fibre directions must differ (by at least 1 deg, not 180), "
                         f"got {vals[0]:g} and {vals[1]:g}", key="angles")
    return vals[0], vals[1]


# --------------------------------------------------------------------------- the algorithm

def drape(surface: Surface, step: float, seed=None, angles=None, reference=None,
          cells=None, size=None) -> DrapeResult:
    """Drape a pin-jointed net of link length ``step`` on ``surface`` (see the module doc).

    seed: [x, y] (the highest point of the surface on that vertical line),
    [x, y, z] (its closest point on the surface) or None (the surface's
    default seed: origin, pole, ...). angles: fibre 1 and fibre 2 directions
    in degrees from ``reference`` (a vector projected on the tangent plane at
    the seed; default global x, or y where the normal is near x),
    counter-clockwise about the surface normal; one number a means [a, a+90];
    default [0, 90]. cells / size: net extent (:func:`parse_extent`); needed
    for a surface without an end (infinite plane, cylinder, whole sphere);
    on a bounded surface the net otherwise grows until the surface ends.
    """
    if isinstance(step, bool):
        raise DrapeError(f"step must be a positive length, got {step!r}", key="step")
    try:
        L = float(step)
    except (TypeError, ValueError):
        raise DrapeError(f"step must be a positive length, got {step!r}", key="step") from None
    if not (math.isfinite(L) and L > 0):
        raise DrapeError(f"step must be a positive length, got {step!r}", key="step")
    extent = parse_extent(cells, size, L)
    if extent is None:
        if not surface.bounded:
            raise DrapeError(f"the surface has no end ({surface.describe()}): give the net "
                             f"extent (cells or size)", key="cells")
        extent = (DEFAULT_MAX_CELLS,) * 4
    a1, a2 = _angles(angles)
    p0 = _seed_point(surface, seed)
    n0 = surface.normal(p0[None])[0]
    if reference is None:
        ref = _perpendicular(n0)
    else:
        try:
            r = np.array(reference, dtype=np.float64).reshape(-1)
        except (TypeError, ValueError):
            r = np.full(1, np.nan)
        if r.shape != (3,) or not np.all(np.isfinite(r)):
            raise DrapeError(f"reference must be 3 numbers, got {reference!r}",
                             key="reference")
        r = r - (r @ n0) * n0
        if np.linalg.norm(r) < 1e-6 * max(1.0, float(np.linalg.norm(reference))):
            raise DrapeError(f"the reference direction {list(reference)} is normal to the "
                             f"surface at the seed", key="reference")
        ref = r / np.linalg.norm(r)
    side = np.cross(n0, ref)
    dirs = np.array([math.cos(math.radians(a)) * ref + math.sin(math.radians(a)) * side
                     for a in (a1, a2)])

    # ---- generators: +t1, -t1, +t2, -t2 in lockstep
    limits = np.array([extent[1], extent[0], extent[3], extent[2]])
    t0 = np.array([dirs[0], -dirs[0], dirs[1], -dirs[1]])
    gens = _generators(surface, p0, t0, L, limits)
    ip, im, jp, jm = (len(g) for g in gens)
    ni, nj = im + ip + 1, jm + jp + 1
    if ni * nj > MAX_NODES:
        raise DrapeError(f"the net would have {ni} x {nj} nodes (more than {MAX_NODES}); "
                         f"use a longer step or give cells/size", key="step")
    X = np.full((ni, nj, 3), np.nan)
    V = np.zeros((ni, nj), dtype=bool)
    i0, j0 = im, jm
    X[i0, j0] = p0
    V[i0, j0] = True
    for k, g in enumerate(gens):
        if not g:
            continue
        pts = np.array(g)
        n = len(g)
        rng = np.arange(1, n + 1)
        if k == 0:
            X[i0 + rng, j0] = pts
            V[i0 + rng, j0] = True
        elif k == 1:
            X[i0 - rng, j0] = pts
            V[i0 - rng, j0] = True
        elif k == 2:
            X[i0, j0 + rng] = pts
            V[i0, j0 + rng] = True
        else:
            X[i0, j0 - rng] = pts
            V[i0, j0 - rng] = True

    # ---- interior nodes by fronts |i| + |j| = k
    aa, bb = np.meshgrid(np.arange(ni), np.arange(nj), indexing="ij")
    ii, jj = aa - i0, bb - j0
    inner = (ii != 0) & (jj != 0)
    ai, bi = aa[inner], bb[inner]
    si, sj = np.sign(ii[inner]), np.sign(jj[inner])
    level = np.abs(ii[inner]) + np.abs(jj[inner])
    order = np.argsort(level, kind="stable")
    ai, bi, si, sj, level = ai[order], bi[order], si[order], sj[order], level[order]
    bounds = np.searchsorted(level, np.arange(level.max() + 2 if level.size else 0))
    Xf = X.reshape(-1, 3)
    Vf = V.reshape(-1)
    for k in range(2, len(bounds) - 1):
        s, e = bounds[k], bounds[k + 1]
        if s == e:
            continue
        a, b, da, db = ai[s:e], bi[s:e], si[s:e], sj[s:e]
        ia = (a - da) * nj + b
        ib = a * nj + (b - db)
        ic = (a - da) * nj + (b - db)
        ok = Vf[ia] & Vf[ib] & Vf[ic]
        if not ok.any():
            continue
        sel = np.flatnonzero(ok)
        x = surface.circle_intersection(Xf[ia[sel]], Xf[ib[sel]], Xf[ic[sel]], L)
        good = np.all(np.isfinite(x), axis=1)
        if good.any():
            good[good] = surface.inside(x[good])
        tgt = a[sel] * nj + b[sel]
        Xf[tgt[good]] = x[good]
        Vf[tgt[good]] = True

    shear, cell_valid, f1, f2 = _cell_shear(surface, X, V)
    limited = {name: (len(g) == lim) for name, g, lim in
               zip(("+i", "-i", "+j", "-j"), gens, limits, strict=True)}
    return DrapeResult(surface=surface, step=L, nodes=X, valid=V, seed_index=(i0, j0),
                       seed=p0, normal=n0, reference=ref, directions=dirs, angles=(a1, a2),
                       shear=shear, cell_valid=cell_valid, fibre1=f1, fibre2=f2,
                       limited=limited)


def _generators(surface: Surface, p0, t0, L: float, limits) -> list[list[np.ndarray]]:
    """The four half generator paths from p0 along the tangents t0 (4, 3), at most limits[k]."""
    gens: list[list[np.ndarray]] = [[] for _ in range(4)]
    P = np.repeat(p0[None], 4, axis=0)
    T = surface.tangent_plane(P, t0)
    active = np.asarray(limits) > 0
    while active.any():
        idx = np.flatnonzero(active)
        Q = surface.geodesic_step(P[idx], T[idx], L)
        ok = np.all(np.isfinite(Q), axis=1)
        if ok.any():
            ok[ok] = surface.inside(Q[ok])
        # the geodesic must move on: reject a step that turned back (|angle| > 90 deg)
        if ok.any():
            ok[ok] = _dot(Q[ok] - P[idx[ok]], T[idx[ok]]) > 0
        for r, k in enumerate(idx):
            if not ok[r]:
                active[k] = False
                continue
            gens[k].append(Q[r].copy())
            if len(gens[k]) >= limits[k]:
                active[k] = False
        good = idx[ok]
        if good.size:
            T[good] = -surface.tangent_toward(Q[ok], P[good])
            P[good] = Q[ok]
    return gens


def _cell_shear(surface: Surface, X, V):
    """Per-cell shear angle (deg), validity and fibre directions (see the module doc)."""
    ni, nj = V.shape
    nan3 = np.full((ni, nj, 3), np.nan)
    Tip, Tim, Tjp, Tjm = nan3.copy(), nan3.copy(), nan3.copy(), nan3.copy()
    e = V[:-1, :] & V[1:, :]
    if e.any():
        P, Q = X[:-1, :][e], X[1:, :][e]
        Tip[:-1, :][e] = surface.tangent_toward(P, Q)
        Tim[1:, :][e] = surface.tangent_toward(Q, P)
    e = V[:, :-1] & V[:, 1:]
    if e.any():
        P, Q = X[:, :-1][e], X[:, 1:][e]
        Tjp[:, :-1][e] = surface.tangent_toward(P, Q)
        Tjm[:, 1:][e] = surface.tangent_toward(Q, P)
    cv = V[:-1, :-1] & V[1:, :-1] & V[:-1, 1:] & V[1:, 1:]
    corners = [
        (Tip[:-1, :-1], Tjp[:-1, :-1]),
        (-Tim[1:, :-1], Tjp[1:, :-1]),
        (Tip[:-1, 1:], -Tjm[:-1, 1:]),
        (-Tim[1:, 1:], -Tjm[1:, 1:]),
    ]
    theta = np.zeros(cv.shape)
    s1 = np.zeros(cv.shape + (3,))
    s2 = np.zeros(cv.shape + (3,))
    for f1, f2 in corners:
        theta += np.arctan2(np.linalg.norm(np.cross(f1, f2), axis=-1), _dot(f1, f2))
        s1 += f1
        s2 += f2
    shear = 90.0 - np.degrees(theta / 4.0)
    cv &= np.isfinite(shear)
    shear[~cv] = np.nan
    f1, f2 = _unit(s1), _unit(s2)
    f1[~cv] = np.nan
    f2[~cv] = np.nan
    return shear, cv, f1, f2


# --------------------------------------------------------------------------- exports

_DATA_FORMATS = (".vtu", ".vtk", ".msh", ".xdmf", ".xmf")


def _meshio_write(path: Path, mesh, file_format: str | None = None) -> None:
    import meshio
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        meshio.write(path, mesh, file_format=file_format)
    except (OSError, meshio.WriteError, KeyError, ValueError) as exc:
        raise DrapeError(f"cannot write {str(path)!r}: {exc}", key="output") from None


def write_mesh(result: DrapeResult, path) -> Path:
    """Write the net as a quad shell mesh any meshio format (a deck's parts.*.mesh.file).

    .vtu, .vtk, .msh and .xdmf files carry cell data ``shear_angle`` (deg),
    ``fibre1`` and ``fibre2`` (e, 3) and point data ``flat`` (n, 3): the
    flat-pattern position (i L, j L, 0). Other formats get the geometry only.
    """
    import meshio
    path = Path(path)
    x, conn, node_ij, _ = result.mesh_arrays()
    if conn.shape[0] == 0:
        raise DrapeError("the net has no complete cell: nothing to write")
    shear, f1, f2 = result.cell_data()
    if path.suffix.lower() in _DATA_FORMATS:
        flat = np.zeros((x.shape[0], 3))
        flat[:, :2] = node_ij * result.step
        mesh = meshio.Mesh(x, [("quad", conn)],
                           point_data={"flat": flat},
                           cell_data={"shear_angle": [shear.astype(np.float64)],
                                      "fibre1": [f1], "fibre2": [f2]})
    else:
        mesh = meshio.Mesh(x, [("quad", conn)])
    fmt = None
    if path.suffix.lower() == ".msh":
        fmt = "gmsh22"
        tag = [np.ones(conn.shape[0], dtype=np.int32)]
        mesh.cell_data["gmsh:physical"] = tag
        mesh.cell_data["gmsh:geometrical"] = tag
    _meshio_write(path, mesh, fmt)
    return path


def _point_shear(result: DrapeResult, x_count: int, conn, shear):
    acc = np.zeros(x_count)
    cnt = np.zeros(x_count)
    for k in range(4):
        np.add.at(acc, conn[:, k], shear)
        np.add.at(cnt, conn[:, k], 1.0)
    return acc / np.maximum(cnt, 1.0)


def write_shear_map(result: DrapeResult, path) -> Path:
    """A VTU of the draped net coloured by shear: cell data ``shear_angle`` and
    ``abs_shear_angle`` (deg), point data ``shear_angle`` (mean of the node's cells)."""
    import meshio
    path = Path(path)
    x, conn, _, cell_ab = result.mesh_arrays()
    if conn.shape[0] == 0:
        raise DrapeError("the net has no complete cell: nothing to write")
    shear, _, _ = result.cell_data()
    i0, j0 = result.seed_index
    mesh = meshio.Mesh(x, [("quad", conn)],
                       point_data={"shear_angle": _point_shear(result, x.shape[0], conn, shear)},
                       cell_data={"shear_angle": [shear], "abs_shear_angle": [np.abs(shear)],
                                  "cell_i": [(cell_ab[:, 0] - i0).astype(np.int32)],
                                  "cell_j": [(cell_ab[:, 1] - j0).astype(np.int32)]})
    _meshio_write(path, mesh, "vtu")
    return path


def write_flat(result: DrapeResult, path) -> Path:
    """A VTU of the flat pattern: quads at (i L, j L, 0) with cell data ``shear_angle``
    (the draped cell's shear), plus the outline of the valid region as line cells
    (shear_angle NaN on them)."""
    import meshio
    path = Path(path)
    x, conn, node_ij, _ = result.mesh_arrays()
    if conn.shape[0] == 0:
        raise DrapeError("the net has no complete cell: nothing to write")
    shear, _, _ = result.cell_data()
    flat = np.zeros((x.shape[0], 3))
    flat[:, :2] = node_ij * result.step
    i0, j0 = result.seed_index
    number = {(int(i), int(j)): k for k, (i, j) in enumerate(node_ij.tolist())}
    lines = []
    for lp in result.outline():
        ids = [number[(int(a) - i0, int(b) - j0)] for a, b in lp]
        lines.extend(zip(ids, ids[1:] + ids[:1], strict=True))
    cells = [("quad", conn)]
    data = [shear]
    if lines:
        cells.append(("line", np.array(lines, dtype=np.int64)))
        data.append(np.full(len(lines), np.nan))
    mesh = meshio.Mesh(flat, cells, cell_data={"shear_angle": data})
    _meshio_write(path, mesh, "vtu")
    return path


def write_outline_csv(result: DrapeResult, path) -> Path:
    """The flat-pattern outline as CSV rows ``loop,x,y`` (loop 0 the outer boundary)."""
    path = Path(path)
    rows = ["loop,x,y"]
    for k, lp in enumerate(result.outline_flat()):
        rows.extend(f"{k},{x:.12g},{y:.12g}" for x, y in lp)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text("\n".join(rows) + "\n")
    except OSError as exc:
        raise DrapeError(f"cannot write {str(path)!r}: {exc}", key="output") from None
    return path
