"""Fibre angles of a deformed mesh, projected onto a plane, and their axial statistics.

Pure numpy; no file I/O. Used by ``afpform compare`` (:mod:`afpform.post.compare`).

Conventions
-----------
Plane. A plane is given by its unit normal ``n`` (default +z, the tool plane). Its in-plane
axes are ``e1`` = the projection of global +x onto the plane, normalised (global +y is used
instead when +x is within 1e-6 of parallel to ``n``), and ``e2 = n x e1``, so that
(e1, e2, n) is right-handed. For the default normal +z, e1 = +x and e2 = +y. Projected
coordinates of a point p are ``(p . e1, p . e2)`` (length units of the model).

Angles. All angles are in degrees. The angle of a direction is measured from a reference
axis in the plane, counter-clockwise about ``n`` (from e1 towards e2). A fibre has no sign
(d and -d are the same fibre), so angles are *axial*: defined modulo 180 deg and folded
into the interval (-90, 90] (-90 is reported as +90).

Means. The mean of a set of axial angles is the axial (doubled-angle) circular mean::

    mean = 1/2 * atan2(sum w_k sin 2 theta_k, sum w_k cos 2 theta_k)

folded into (-90, 90], and the spread is the axial circular standard deviation::

    R   = |sum w_k exp(2 i theta_k)| / sum w_k           (0 <= R <= 1)
    std = 1/2 * sqrt(-2 ln R)                             (converted to deg)

which equals the ordinary standard deviation for small spreads. With a mean of angles
near +89 and -89 this gives ~90, not 0.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "plane_basis",
    "project",
    "fold_axial",
    "element_centres",
    "projected_areas",
    "projected_angles",
    "axial_mean",
    "area_mask",
    "split_index",
    "area_polygon",
    "clip_polygon",
    "clip_area",
    "rectangle",
    "overlap_areas",
]

#: a projected fibre shorter than this (the fibre is unit length) has no defined angle
MIN_PROJECTED_LENGTH = 1e-6


def plane_basis(normal=(0.0, 0.0, 1.0)) -> np.ndarray:
    """In-plane axes of the plane with the given normal.

    normal: (3,) any non-zero length. Returns a (3, 3) array whose rows are e1, e2, n
    (unit vectors, right-handed; see the module docstring). Raises ValueError for a zero or
    non-finite normal.
    """
    n = np.asarray(normal, dtype=np.float64).reshape(3)
    ln = np.linalg.norm(n)
    if not np.isfinite(ln) or ln == 0.0:
        raise ValueError(f"plane normal must be a finite non-zero vector, got {tuple(n)}")
    n = n / ln
    e1 = None
    for g in (np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])):
        p = g - (g @ n) * n
        lp = np.linalg.norm(p)
        if lp > 1e-6:
            e1 = p / lp
            break
    assert e1 is not None  # x and y cannot both be parallel to n
    e2 = np.cross(n, e1)
    return np.stack([e1, e2, n])


def project(vectors: np.ndarray, basis: np.ndarray) -> np.ndarray:
    """In-plane components of points or vectors: (k, 3) -> (k, 2) (= (v . e1, v . e2))."""
    v = np.asarray(vectors, dtype=np.float64)
    return v @ basis[:2].T


def fold_axial(deg) -> np.ndarray:
    """Fold axial angles [deg] into (-90, 90]; NaN stays NaN. Any shape."""
    a = np.asarray(deg, dtype=np.float64)
    r = np.mod(a + 90.0, 180.0) - 90.0  # [-90, 90)
    return np.where(r <= -90.0, r + 180.0, r)


def _nodes_mask(conn: np.ndarray) -> np.ndarray:
    """(e, 4) bool: which of the 4 connectivity slots are distinct nodes (a triangle repeats
    its 3rd node in the 4th slot)."""
    conn = np.asarray(conn)
    m = np.ones(conn.shape, dtype=bool)
    if conn.shape[1] == 4:
        m[:, 3] = conn[:, 3] != conn[:, 2]
    return m


def element_centres(points: np.ndarray, conn: np.ndarray) -> np.ndarray:
    """Centres of the elements: the mean of their distinct nodes.

    points: (n, 3) current coordinates; conn: (e, 4) 0-based (triangles with
    conn[:, 3] == conn[:, 2]) or (e, 3). Returns (e, 3).
    """
    pts = np.asarray(points, dtype=np.float64)
    conn = np.asarray(conn)
    m = _nodes_mask(conn)
    x = pts[conn] * m[..., None]
    return x.sum(axis=1) / m.sum(axis=1)[:, None]


def projected_areas(points: np.ndarray, conn: np.ndarray, basis: np.ndarray) -> np.ndarray:
    """Area of each element's projection onto the plane (shoelace formula, >= 0).

    points: (n, 3); conn: (e, 4) or (e, 3) as in :func:`element_centres`; basis from
    :func:`plane_basis`. Returns (e,) in length^2. For a triangle stored as a degenerate quad
    the repeated node adds a zero-length edge, so the formula holds unchanged.
    """
    p = project(np.asarray(points, dtype=np.float64), basis)[np.asarray(conn)]  # (e, k, 2)
    x, y = p[..., 0], p[..., 1]
    xn, yn = np.roll(x, -1, axis=1), np.roll(y, -1, axis=1)
    return 0.5 * np.abs(np.sum(x * yn - xn * y, axis=1))


def projected_angles(fibres: np.ndarray, basis: np.ndarray, axis_deg=0.0) -> np.ndarray:
    """Axial angle of each fibre direction projected onto the plane.

    fibres: (e, 3) directions (any length; the solver writes unit vectors); basis from
    :func:`plane_basis`; axis_deg: scalar or (e,) angle of the reference axis from e1
    [deg]. Returns (e,) angles [deg] in (-90, 90] measured from the reference axis,
    counter-clockwise about the normal; NaN where the projected fibre is shorter than
    :data:`MIN_PROJECTED_LENGTH` times the fibre length (fibre along the normal).
    """
    f = np.asarray(fibres, dtype=np.float64)
    q = project(f, basis)
    lf = np.linalg.norm(f, axis=1)
    lq = np.hypot(q[:, 0], q[:, 1])
    ang = np.degrees(np.arctan2(q[:, 1], q[:, 0])) - np.asarray(axis_deg, dtype=np.float64)
    ang = fold_axial(ang)
    return np.where(lq > MIN_PROJECTED_LENGTH * lf, ang, np.nan)


def axial_mean(deg, weights=None) -> tuple[float, float, int]:
    """Axial circular mean and standard deviation of angles [deg].

    deg: (k,) angles (NaN entries are ignored); weights: (k,) >= 0 or None (equal weights).
    When the weights of the valid entries sum to 0 (e.g. all projected areas zero), equal
    weights are used. Returns (mean in (-90, 90] deg, std deg, number of valid angles);
    (nan, nan, 0) for an empty set.
    """
    a = np.asarray(deg, dtype=np.float64).ravel()
    w = np.ones_like(a) if weights is None else np.asarray(weights, dtype=np.float64).ravel()
    if w.shape != a.shape:
        raise ValueError(f"weights of shape {w.shape} for angles of shape {a.shape}")
    ok = np.isfinite(a) & np.isfinite(w)
    a, w = a[ok], w[ok]
    if a.size == 0:
        return float("nan"), float("nan"), 0
    if not np.sum(w) > 0.0:
        w = np.ones_like(a)
    t = np.radians(2.0 * a)
    s, c = np.sum(w * np.sin(t)), np.sum(w * np.cos(t))
    mean = float(fold_axial(0.5 * np.degrees(np.arctan2(s, c))))
    r = min(1.0, float(np.hypot(s, c) / np.sum(w)))
    if r > 0.0:
        std = float(np.degrees(0.5 * np.sqrt(max(0.0, -2.0 * np.log(r)))))
    else:
        std = float("inf")  # perfectly uniform spread
    return mean, std, int(a.size)


def area_mask(xy: np.ndarray, centre, size: float, shape: str = "square") -> np.ndarray:
    """Which projected points lie inside an area (boundary included).

    xy: (k, 2) projected coordinates; centre: (2,); size: side length of a square whose
    sides are parallel to e1, e2 (``|dx| <= size/2`` and ``|dy| <= size/2``), or diameter
    of a circle (``dx^2 + dy^2 <= (size/2)^2``). Returns (k,) bool.
    """
    d = np.asarray(xy, dtype=np.float64) - np.asarray(centre, dtype=np.float64).reshape(1, 2)
    h = 0.5 * float(size)
    if shape == "square":
        return (np.abs(d[:, 0]) <= h) & (np.abs(d[:, 1]) <= h)
    if shape == "circle":
        return d[:, 0] ** 2 + d[:, 1] ** 2 <= h * h
    raise ValueError(f"unknown area shape {shape!r} (square or circle)")


def split_index(xy: np.ndarray, centre, size: float, nx: int, ny: int) -> np.ndarray:
    """Sub-area of each point when the area's bounding square is split into nx x ny cells.

    Cell (i, j), 0-based, covers ``x0 + i*size/nx <= x < x0 + (i+1)*size/nx`` (the last
    cell includes its upper edge), x0 = cx - size/2, and the same with j along e2; each
    point of the area thus falls into exactly one cell. xy: (k, 2). Returns (k, 2) int
    (i, j); the values are meaningful only for points inside the area (:func:`area_mask`).
    """
    d = np.asarray(xy, dtype=np.float64) - np.asarray(centre, dtype=np.float64).reshape(1, 2)
    u = (d + 0.5 * float(size)) / float(size)  # 0..1 across the bounding square
    i = np.clip(np.floor(u[:, 0] * nx), 0, nx - 1).astype(np.int64)
    j = np.clip(np.floor(u[:, 1] * ny), 0, ny - 1).astype(np.int64)
    return np.stack([i, j], axis=1)


#: a circular area is clipped as this regular polygon (its area is 0.04 % short of the
#: circle's: n sin(2 pi / n) / (2 pi))
CIRCLE_SIDES = 128


def area_polygon(centre, size: float, shape: str = "square") -> np.ndarray:
    """Corners (k, 2) of an area in the plane, counter-clockwise: the square of side size
    (sides along e1, e2), or a circle of diameter size as a regular CIRCLE_SIDES-gon
    inscribed in it."""
    c = np.asarray(centre, dtype=np.float64).reshape(2)
    h = 0.5 * float(size)
    if shape == "square":
        return c + h * np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    if shape == "circle":
        t = 2.0 * np.pi * np.arange(CIRCLE_SIDES) / CIRCLE_SIDES
        return c + h * np.stack([np.cos(t), np.sin(t)], axis=1)
    raise ValueError(f"unknown area shape {shape!r} (square or circle)")


def clip_polygon(poly, clip: np.ndarray) -> list:
    """poly (k, 2; either orientation, simple) clipped to the convex polygon clip (m, 2,
    counter-clockwise): Sutherland-Hodgman, one half-plane per edge of clip. Returns the
    corners as a list of (x, y) (empty when nothing is inside)."""
    out = [tuple(p) for p in np.asarray(poly, dtype=np.float64)]
    m = len(clip)
    for i in range(m):
        if not out:
            return out
        ax, ay = clip[i]
        bx, by = clip[(i + 1) % m]
        ex, ey = bx - ax, by - ay
        inp, out = out, []
        side = [ex * (y - ay) - ey * (x - ax) for x, y in inp]   # >= 0: inside (left)
        for j in range(len(inp)):
            p, q = inp[j], inp[(j + 1) % len(inp)]
            sp, sq = side[j], side[(j + 1) % len(inp)]
            if sp >= 0.0:
                out.append(p)
            if (sp >= 0.0) != (sq >= 0.0):
                t = sp / (sp - sq)
                out.append((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])))
    return out


def clip_area(poly, clips) -> float:
    """Area of polygon poly inside every convex polygon of clips (a list of (m, 2) arrays,
    counter-clockwise): clip_polygon by each, then the shoelace formula (exact up to
    rounding)."""
    out = [tuple(p) for p in np.asarray(poly, dtype=np.float64)]
    for c in clips:
        out = clip_polygon(out, c)
    if len(out) < 3:
        return 0.0
    x = np.array([p[0] for p in out])
    y = np.array([p[1] for p in out])
    return 0.5 * abs(float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)))


def rectangle(lo, hi) -> np.ndarray:
    """Corners (4, 2), counter-clockwise, of the rectangle lo <= (x, y) <= hi."""
    (x0, y0), (x1, y1) = lo, hi
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=np.float64)


def overlap_areas(points: np.ndarray, conn: np.ndarray, basis: np.ndarray, clips,
                  cells=None) -> np.ndarray:
    """Projected area of each element inside all the convex polygons of clips (a list of
    (m, 2) arrays, counter-clockwise, e.g. from :func:`area_polygon` and :func:`rectangle`):
    (e,) length^2, 0 for elements outside.

    points, conn, basis as in :func:`projected_areas`; cells: indices of the elements to
    consider (default all; the others get 0). Only elements whose projected bounding box
    meets those of all clips are clipped."""
    conn = np.asarray(conn)
    xy = project(np.asarray(points, dtype=np.float64), basis)
    out = np.zeros(conn.shape[0])
    idx = np.arange(conn.shape[0]) if cells is None else np.asarray(cells, dtype=np.int64)
    if idx.size == 0:
        return out
    p = xy[conn[idx]]                                     # (k, 4, 2)
    lo, hi = p.min(axis=1), p.max(axis=1)
    near = np.ones(idx.size, dtype=bool)
    for c in clips:
        near &= np.all((hi >= c.min(axis=0)) & (lo <= c.max(axis=0)), axis=1)
    mask = _nodes_mask(conn[idx])
    for k in np.flatnonzero(near):
        out[idx[k]] = clip_area(p[k][mask[k]], clips)
    return out
