"""Rigid-tool surface meshes: plane, hemisphere punch, die, blankholders, double sine,
cylinder segment and the curved L/Z-flange mandrel (pure numpy, vectorised).

Every generator returns a :class:`~afpform.model.mesh.Mesh` of 4-node quads
(none of the surfaces here needs a triangle: the hemisphere is a cubed-sphere
patch without a pole fan, the rings with a hole are O-grids) whose element
normals (d13 × d24, i.e. counter-clockwise node order seen from that side)
point to the **contact side**, the side where the laminate is. Each function
says which side that is.

Common arguments:

- ``h``: target element edge length. Each generator picks the number of
  divisions of every edge or arc from it (rounded to the nearest integer, at
  least 1); edges are at most about 1.6 h (never 2 h) and at least about
  0.5 h, except across a feature shorter than h (a small fillet, a short wall).
- ``origin``: (x, y, z) of the generator's reference point (documented per
  function). Nothing is rotated: the surfaces are built in the global axes
  (plus ``normal``/``axis`` arguments where a direction is free).

Lengths are in whatever unit the caller uses; angles are in degrees.
All nodes are used and no element has zero area. Nodes lie exactly on the
analytic surface (to rounding); element centres lie inside a convex surface by
about d²/(8 R) for an element of diagonal d on a radius R.
"""

from __future__ import annotations

import math

import numpy as np

from .mesh import Mesh, MeshError, PlateInfo, element_areas

__all__ = [
    "annular_blankholder",
    "curved_flange_tool",
    "cylinder_segment",
    "die",
    "double_sine",
    "double_sine_blankholder",
    "double_sine_die",
    "double_sine_height",
    "hemisphere_punch",
    "node_normals",
    "offset",
    "rectangle",
]


# --------------------------------------------------------------------------- argument checks

def _num(value, name: str, *, positive: bool = True, allow_zero: bool = False) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise MeshError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise MeshError(f"{name} must be finite, got {value!r}")
    if positive and not (v > 0 or (allow_zero and v == 0)):
        raise MeshError(f"{name} must be {'>= 0' if allow_zero else '> 0'}, got {value!r}")
    return v


def _vec3(value, name: str) -> np.ndarray:
    try:
        a = np.array(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise MeshError(f"{name} must be 3 numbers, got {value!r}") from None
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise MeshError(f"{name} must be 3 finite numbers, got {value!r}")
    return a


def _size2(size, name: str) -> tuple[float, float]:
    if np.ndim(size) == 0:
        s = _num(size, name)
        return s, s
    try:
        lx, ly = (float(v) for v in size)
    except (TypeError, ValueError):
        raise MeshError(f"{name} must be a length or two lengths [lx, ly], got {size!r}") from None
    return _num(lx, name), _num(ly, name)


_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def _direction(value, name: str) -> np.ndarray:
    """A unit vector from a 3-vector or '+x', '-z', 'y', ..."""
    if isinstance(value, str):
        s = value.strip().lower()
        sign = -1.0 if s.startswith("-") else 1.0
        s = s.lstrip("+-")
        if s not in _AXES:
            raise MeshError(f"{name} must be a vector or one of +x, -x, +y, -y, +z, -z; "
                            f"got {value!r}")
        return sign * np.array(_AXES[s])
    v = _vec3(value, name)
    n = float(np.linalg.norm(v))
    if n == 0.0:
        raise MeshError(f"{name} must not be the zero vector")
    return v / n


def _ndiv(length: float, h: float, minimum: int = 1) -> int:
    """Number of divisions of a length: round(length / h), halves up, at least ``minimum``."""
    r = length / h
    return max(minimum, int(math.floor(r + 0.5 + 1e-9 * max(1.0, r))))


# --------------------------------------------------------------------------- building blocks

def _grid_conn(nu: int, nv: int, first: int = 0, periodic_u: bool = False) -> np.ndarray:
    """Quads of a structured grid whose node (i, j) is first + j * ku + i, u fastest.

    ku = nu (periodic in u: node nu is node 0) or nu + 1. Node order
    (i, j), (i+1, j), (i+1, j+1), (i, j+1): the normal is e_u × e_v.
    """
    ku = nu if periodic_u else nu + 1
    i, j = np.meshgrid(np.arange(nu, dtype=np.int64), np.arange(nv, dtype=np.int64))
    i, j = i.ravel(), j.ravel()
    i1 = (i + 1) % ku if periodic_u else i + 1
    n00, n10 = first + j * ku + i, first + j * ku + i1
    n01, n11 = n00 + ku, n10 + ku
    return np.stack([n00, n10, n11, n01], axis=1)


def reverse_order(conn: np.ndarray) -> np.ndarray:
    """The same elements with the opposite normal ([a,b,c,d] -> [a,d,c,b]; [a,b,c,c] -> [a,c,b,b])."""
    out = conn[:, [0, 3, 2, 1]].copy()
    tri = conn[:, 3] == conn[:, 2]
    if tri.any():
        out[tri] = conn[tri][:, [0, 2, 1, 1]]
    return out


def _mesh(x, conn, plate: PlateInfo | None = None) -> Mesh:
    x = np.ascontiguousarray(x, dtype=np.float64)
    conn = np.ascontiguousarray(conn, dtype=np.int64)
    m = Mesh(x=x, conn=conn, plate=plate)
    area = element_areas(m.x, m.conn)
    span = float(np.linalg.norm(x.max(0) - x.min(0)))
    if not np.all(area > 1e-14 * span * span):     # a bug guard, never expected
        raise MeshError(f"tool mesh has {int(np.sum(~(area > 1e-14 * span * span)))} "
                        f"zero-area element(s)")
    return m


def _revolve(r: np.ndarray, z: np.ndarray, theta: np.ndarray, closed: bool):
    """Surface of revolution about the z axis of the profile (r[i], z[i]), i along the profile.

    Nodes (p * q, 3) with node (i, j) = j * p + i at angle theta[j]
    (q angles; ``closed``: the last element joins angle q-1 back to angle 0).
    The element normal is t_r e_z - t_z e_r for the profile tangent (t_r, t_z):
    the profile's left-hand side in the (r, z) half-plane.
    """
    p, q = r.size, theta.size
    ct, st = np.cos(theta), np.sin(theta)
    x = np.empty((q, p, 3))
    x[:, :, 0] = ct[:, None] * r[None, :]
    x[:, :, 1] = st[:, None] * r[None, :]
    x[:, :, 2] = z[None, :]
    # grid in (profile i = u, angle j = v): normal e_s × e_theta = t_r e_z - t_z e_r
    conn = _grid_conn(p - 1, q if closed else q - 1, 0, periodic_u=False)
    if closed:
        conn = np.where(conn >= p * q, conn - p * q, conn)
    return x.reshape(-1, 3), conn


def _square_with_hole(half: float, r: float, h: float):
    """Planar (z = 0) mesh of the square [-half, half]² minus the disc of radius r.

    Structure: an O-grid ring around the hole from the circle to a concentric
    square of half-side a = min(1.5 r, half), and around that a tensor-product
    "frame" grid out to the outer square. All quads, counter-clockwise seen
    from +z. Returns (xy (n, 2), conn (e, 4), hole ring node indices (N,)) with
    hole node j at the angle 2 pi j / N (j = 0 on the +x axis, counter-clockwise).
    """
    if not r < half:
        raise MeshError(f"the hole (radius {r:g}) does not fit in the square "
                        f"(half-size {half:g})")
    a = min(1.5 * r, half)
    if half - a < 0.5 * h:
        a = half
    if a - r < 0.25 * min(h, r):
        raise MeshError(f"the square (half-size {half:g}) leaves no room around the hole "
                        f"(radius {r:g}) at element size {h:g}")
    n1 = 0 if a == half else _ndiv(half - a, h)
    # tangential sizes: 2 pi r / N on the circle, 8 a / N on the square; their
    # geometric mean is h, the square's at most 1.5 h
    ratio = 8.0 * a / (2.0 * math.pi * r)
    m = max(1, int(round(a / (h * math.sqrt(ratio)))), math.ceil(a / (1.5 * h) - 1e-9))
    xs = np.linspace(-a, a, 2 * m + 1)
    if n1:
        out = np.linspace(a, half, n1 + 1)[1:]
        xs = np.concatenate([-out[::-1], xs, out])
    nx = xs.size - 1                              # cells per side of the tensor grid
    lo, hi, c = n1, n1 + 2 * m, n1 + m

    # frame: tensor grid nodes minus those strictly inside the inner square
    jj, ii = np.meshgrid(np.arange(nx + 1), np.arange(nx + 1), indexing="ij")
    inside = (ii > lo) & (ii < hi) & (jj > lo) & (jj < hi)
    keep = ~inside.ravel()
    idx = np.full((nx + 1) * (nx + 1), -1, dtype=np.int64)
    idx[keep] = np.arange(int(keep.sum()), dtype=np.int64)
    xy_frame = np.stack([xs[ii.ravel()[keep]], xs[jj.ravel()[keep]]], axis=1)
    grid = _grid_conn(nx, nx)                     # tensor-grid numbering j * (nx+1) + i
    ci, cj = np.meshgrid(np.arange(nx), np.arange(nx))
    cell_in = ((ci >= lo) & (ci < hi) & (cj >= lo) & (cj < hi)).ravel()
    conn_frame = idx[grid[~cell_in]]

    # inner-square perimeter, counter-clockwise from (a, 0)
    M = m
    pi_ = np.concatenate([np.full(M, hi), np.arange(hi, lo, -1), np.full(2 * M, lo),
                          np.arange(lo, hi), np.full(M, hi)])
    pj_ = np.concatenate([np.arange(c, hi), np.full(2 * M, hi), np.arange(hi, lo, -1),
                          np.full(2 * M, lo), np.arange(lo, c)])
    perim = idx[pj_ * (nx + 1) + pi_]
    N = 8 * M
    S = np.stack([xs[pi_], xs[pj_]], axis=1)
    phi = 2.0 * math.pi * np.arange(N) / N
    C = r * np.stack([np.cos(phi), np.sin(phi)], axis=1)

    # O-grid rings 0 (circle) .. k (square), uniform in the blending parameter;
    # mean radial size h, at most 1.5 h (at the square's corners)
    k = max(_ndiv(0.5 * ((a - r) + (math.sqrt(2.0) * a - r)), h),
            math.ceil((math.sqrt(2.0) * a - r) / (1.5 * h) - 1e-9))
    t = np.arange(k) / k
    rings_xy = C[None, :, :] + t[:, None, None] * (S - C)[None, :, :]      # (k, N, 2)
    first = xy_frame.shape[0]
    ring_idx = np.empty((k + 1, N), dtype=np.int64)
    ring_idx[:k] = first + np.arange(k * N).reshape(k, N)
    ring_idx[k] = perim
    jn = (np.arange(N) + 1) % N
    r0, r1 = ring_idx[:-1], ring_idx[1:]
    conn_o = np.stack([r0, r1, r1[:, jn], r0[:, jn]], axis=2).reshape(-1, 4)
    xy = np.concatenate([xy_frame, rings_xy.reshape(-1, 2)], axis=0)
    conn = np.concatenate([conn_frame, conn_o], axis=0)
    return xy, conn, ring_idx[0].copy()


# --------------------------------------------------------------------------- plane

def rectangle(size, h: float, origin=(0.0, 0.0, 0.0), normal="+z") -> Mesh:
    """A flat lx × ly rectangle centred on ``origin``, normals along ``normal``.

    ``size`` is one length (a square) or [lx, ly]. ``normal`` is a vector or
    '+z', '-z', '+x', ... (default +z: the laminate lies above). The in-plane
    axes are e1 = the global x axis projected on the plane (the global y axis
    when the normal is near x) and e2 = normal × e1; lx runs along e1, ly
    along e2. nx = round(lx / h), ny = round(ly / h) quads. ``Mesh.plate`` holds
    the plate frame (first corner, e1, e2), so plate edge selectors work.
    """
    lx, ly = _size2(size, "rectangle size")
    h = _num(h, "rectangle h")
    o = _vec3(origin, "rectangle origin")
    n = _direction(normal, "rectangle normal")
    ref = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = ref - (ref @ n) * n
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    nx, ny = _ndiv(lx, h), _ndiv(ly, h)
    u, v = np.meshgrid(np.linspace(-lx / 2, lx / 2, nx + 1), np.linspace(-ly / 2, ly / 2, ny + 1))
    x = o + u.ravel()[:, None] * e1 + v.ravel()[:, None] * e2
    corner = o - 0.5 * lx * e1 - 0.5 * ly * e2
    info = PlateInfo(origin=corner, axis_x=e1, axis_y=e2, size=(lx, ly), elements=(nx, ny))
    return _mesh(x, _grid_conn(nx, ny), plate=info)


# --------------------------------------------------------------------------- hemisphere

def hemisphere_punch(radius: float, h: float, origin=(0.0, 0.0, 0.0), skirt: float = 0.0,
                     direction: str = "up") -> Mesh:
    """A hemispherical punch head: pole at ``origin``, normals outward (away from the centre).

    ``direction='up'`` (default): the pole is the top point, the sphere centre
    is at origin - (0, 0, radius) and the cap lies below the pole, down to the
    equator; a punch under the laminate pushing upward. ``direction='down'``:
    the mirror image (centre at origin + (0, 0, radius), pole at the bottom), a
    punch above the laminate pushing it down into a :func:`die` whose top face
    looks up. ``skirt`` > 0 adds a vertical cylinder of that height, same
    radius, from the equator away from the pole (the punch shank).

    Mesh: the equiangular "cubed sphere": the hemisphere is the top face and
    the upper halves of the four side faces of a cube, each cube face gridded
    uniformly in the angles (xi, eta) in [-pi/4, pi/4] and projected on the
    sphere. All quads, no pole and no slivers (edge lengths vary by a factor
    ≈ 1.4, angles 60..120 degrees at the cube corners); a node sits on the
    pole, grid lines run along x and y through it (mirror symmetric about the
    xz and yz planes), and the equator carries 8 m equally spaced nodes
    (m = round(0.87 * pi R / (4 h)): mean edge ≈ h, longest ≈ 1.15 h) that
    the skirt continues.
    """
    R = _num(radius, "hemisphere radius")
    h = _num(h, "hemisphere h")
    o = _vec3(origin, "hemisphere origin")
    skirt = _num(skirt, "hemisphere skirt", allow_zero=True)
    if direction not in ("up", "down"):
        raise MeshError(f"hemisphere direction must be 'up' or 'down', got {direction!r}")
    m = max(1, int(round(0.87 * math.pi * R / (4.0 * h))))
    ks = _ndiv(skirt, h) if skirt > 0 else 0

    # lattice points (a, b, c) of the cube surface, a, b in -m..m, c in -ks..m;
    # quads per face with the normal along the face's outward direction
    s = np.arange(-m, m, dtype=np.int64)
    cs = np.arange(-ks, m, dtype=np.int64)

    def face(u0, v0, fix_axis, fix_val, pattern):
        uu, vv = np.meshgrid(u0, v0, indexing="ij")
        uu, vv = uu.ravel(), vv.ravel()
        corners = []
        for du, dv in pattern:
            pt = np.empty((uu.size, 3), dtype=np.int64)
            free = [ax for ax in range(3) if ax != fix_axis]
            pt[:, fix_axis] = fix_val
            pt[:, free[0]] = uu + du
            pt[:, free[1]] = vv + dv
            corners.append(pt)
        return np.stack(corners, axis=1)                 # (q, 4, 3)

    ccw = [(0, 0), (1, 0), (1, 1), (0, 1)]              # normal e_u × e_v
    cw = [(0, 0), (0, 1), (1, 1), (1, 0)]               # normal -e_u × e_v
    quads = [
        face(s, s, 2, m, ccw),      # top c = m: (a, b), e_a × e_b = +z
        face(s, cs, 0, m, ccw),     # a = +m: (b, c), y × z = +x
        face(s, cs, 0, -m, cw),     # a = -m: -x
        face(s, cs, 1, m, cw),      # b = +m: (a, c), x × z = -y, reversed: +y
        face(s, cs, 1, -m, ccw),    # b = -m: -y
    ]
    lat = np.concatenate(quads, axis=0)                  # (e, 4, 3)
    w = 2 * m + 1
    key = ((lat[..., 0] + m) * w + (lat[..., 1] + m)) * (m + ks + 1) + (lat[..., 2] + ks)
    ukey, inv = np.unique(key.ravel(), return_inverse=True)
    conn = inv.reshape(-1, 4).astype(np.int64)
    c_ = ukey % (m + ks + 1) - ks
    ab = ukey // (m + ks + 1)
    b_ = ab % w - m
    a_ = ab // w - m

    g = np.tan(0.25 * math.pi / m * np.stack([a_, b_, np.maximum(c_, 0)], axis=1))
    p = g / np.linalg.norm(g, axis=1)[:, None]
    sk = c_ < 0
    if sk.any():                                          # skirt: cylinder below the equator
        phi = np.arctan2(g[sk, 1], g[sk, 0])
        p[sk, 0] = np.cos(phi)
        p[sk, 1] = np.sin(phi)
        p[sk, 2] = (skirt / R) * c_[sk] / ks
    x = R * p
    x[:, 2] -= R                                          # pole at 0
    if direction == "down":
        x[:, 2] *= -1.0
        conn = reverse_order(conn)                             # the mirror flips the orientation
    return _mesh(x + o, conn)


# --------------------------------------------------------------------------- die and blankholder

def die(cavity_radius: float, die_radius: float, outer_size, h: float,
        origin=(0.0, 0.0, 0.0), depth: float = 0.0) -> Mesh:
    """Stamping die: flat top face with a round cavity, fillet and cavity wall; normals up/into the cavity.

    Geometry (axis of the cavity = vertical line through ``origin``; the top
    face is the plane z = origin z):

    - ``cavity_radius``: radius of the vertical cavity wall (the narrowest
      opening; a punch of radius R leaves a clearance cavity_radius - R).
    - ``die_radius``: radius of the fillet (the die entry radius) that turns
      from the top face down into the wall. The flat top face therefore ends
      at r = cavity_radius + die_radius and the wall starts at
      z = -die_radius (0 gives a sharp edge).
    - ``outer_size``: side length of the square outer boundary of the top
      face, centred on the axis (must exceed 2 (cavity_radius + die_radius)).
    - ``depth``: height of the cylindrical wall below the fillet (0: none),
      so the cavity is open from z = 0 down to z = -(die_radius + depth).

    Normals point to the laminate side: +z on the top face, up and toward
    the axis on the fillet (away from the fillet's centre circle), toward the
    axis on the wall. The top face is the O-grid/frame mesh of
    :func:`annular_blankholder`; fillet and wall rings share its N hole nodes
    (equal angles 2 pi j / N).
    """
    rw = _num(cavity_radius, "die cavity_radius")
    rho = _num(die_radius, "die die_radius", allow_zero=True)
    L = _num(outer_size, "die outer_size")
    h = _num(h, "die h")
    o = _vec3(origin, "die origin")
    depth = _num(depth, "die depth", allow_zero=True)
    rc = rw + rho
    xy, conn_top, hole = _square_with_hole(0.5 * L, rc, h)
    N = hole.size
    x_top = np.concatenate([xy, np.zeros((xy.shape[0], 1))], axis=1)

    # profile from the wall bottom upward, ending on the hole circle (r = rc, z = 0)
    pr, pz = [], []
    if depth > 0:
        nw = _ndiv(depth, h)
        zw = np.linspace(-rho - depth, -rho, nw + 1)
        pr.append(np.full(nw, rw))
        pz.append(zw[:-1])
    if rho > 0:
        nf = _ndiv(0.5 * math.pi * rho, h)
        al = np.linspace(0.5 * math.pi, 0.0, nf + 1)
        pr.append(rc - rho * np.sin(al))
        pz.append(-rho * (1.0 - np.cos(al)))
    else:
        pr.append(np.array([rc]))
        pz.append(np.array([0.0]))
    r_prof, z_prof = np.concatenate(pr), np.concatenate(pz)
    if r_prof.size == 1:                                  # flat die, no fillet, no wall
        return _mesh(x_top + o, conn_top)
    theta = 2.0 * math.pi * np.arange(N) / N
    x_rev, conn_rev = _revolve(r_prof, z_prof, theta, closed=True)
    p = r_prof.size
    # renumber: the last profile ring is the top face's hole ring
    n_top = x_top.shape[0]
    i_prof = np.tile(np.arange(p), N)
    j_ang = np.repeat(np.arange(N), p)
    new = np.empty(p * N, dtype=np.int64)
    own = i_prof < p - 1
    new[own] = n_top + np.arange(int(own.sum()))
    new[~own] = hole[j_ang[~own]]
    x = np.concatenate([x_top, x_rev[own]], axis=0)
    conn = np.concatenate([conn_top, new[conn_rev]], axis=0)
    return _mesh(x + o, conn)


def annular_blankholder(inner_radius: float, outer_size, h: float,
                        origin=(0.0, 0.0, 0.0)) -> Mesh:
    """Flat blankholder ring in the plane z = origin z: square outer boundary of side
    ``outer_size`` centred on ``origin``, round hole of ``inner_radius``; normals -z
    (it presses on the laminate from above).

    Mesh: an O-grid ring of quads around the hole out to a square of
    half-side min(1.5 r, outer_size/2), then a tensor-product frame of quads
    out to the outer square (edges ≤ about 1.5 h).
    """
    r = _num(inner_radius, "blankholder inner_radius")
    L = _num(outer_size, "blankholder outer_size")
    h = _num(h, "blankholder h")
    o = _vec3(origin, "blankholder origin")
    xy, conn, _ = _square_with_hole(0.5 * L, r, h)
    x = np.concatenate([xy, np.zeros((xy.shape[0], 1))], axis=1)
    return _mesh(x + o, reverse_order(conn))


# --------------------------------------------------------------------------- double sine

_FORMS = ("sum", "product")


def double_sine_height(x, y, wavelength: float, amplitude: float, form: str = "sum",
                       peak_at_origin: bool = False):
    """Height z(x, y) and slopes (z_x, z_y) of the double sine (x, y relative to its origin).

    ``form='sum'``: z = A (sin kx + sin ky), two intersecting waves each of
    amplitude A (peak 2 A); ``form='product'``: z = A sin kx sin ky (peak A);
    k = 2 pi / wavelength. ``peak_at_origin=True`` uses cos instead of sin
    (a peak, z = 2 A or A, at the origin and mirror symmetry about x = 0 and y = 0).
    """
    if form not in _FORMS:
        raise MeshError(f"double sine form must be 'sum' or 'product', got {form!r}")
    k = 2.0 * math.pi / wavelength
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    if peak_at_origin:
        sx, sy, cx, cy = np.cos(k * x), np.cos(k * y), -np.sin(k * x), -np.sin(k * y)
    else:
        sx, sy, cx, cy = np.sin(k * x), np.sin(k * y), np.cos(k * x), np.cos(k * y)
    if form == "sum":
        return amplitude * (sx + sy), amplitude * k * cx, amplitude * k * cy
    return amplitude * sx * sy, amplitude * k * cx * sy, amplitude * k * sx * cy


def _ds_args(wavelength, amplitude, size, h, origin, form, what):
    lam = _num(wavelength, f"{what} wavelength")
    A = _num(amplitude, f"{what} amplitude", positive=False)
    lx, ly = _size2(size, f"{what} size")
    h = _num(h, f"{what} h")
    o = _vec3(origin, f"{what} origin")
    if form not in _FORMS:
        raise MeshError(f"{what} form must be 'sum' or 'product', got {form!r}")
    g = abs(A) * 2.0 * math.pi / lam                      # largest |z_x| (and |z_y|)
    d = h / math.sqrt(1.0 + 0.5 * g * g)                  # plan spacing: 3D edges ≈ h
    return lam, A, lx, ly, d, o


def _ds_offset(xy, lam, A, form, peak, dist):
    """Nodes of the double sine over the plan points xy, moved by dist along the unit normal."""
    z, zx, zy = double_sine_height(xy[:, 0], xy[:, 1], lam, A, form, peak)
    n = np.stack([-zx, -zy, np.ones_like(z)], axis=1)
    n /= np.linalg.norm(n, axis=1)[:, None]
    return np.stack([xy[:, 0], xy[:, 1], z], axis=1) + dist * n


def _check_clearance(c, lam, A, what):
    kappa = abs(A) * (2.0 * math.pi / lam) ** 2           # bound on the surface curvature
    if kappa > 0 and abs(c) >= 1.0 / kappa:
        raise MeshError(f"{what} clearance {c:g} is not below the smallest radius of "
                        f"curvature 1/(A k²) = {1.0 / kappa:g} of the double sine: the "
                        f"offset surface would fold")


def double_sine(wavelength: float, amplitude: float, size, h: float,
                origin=(0.0, 0.0, 0.0), form: str = "sum", normal: str = "up",
                peak_at_origin: bool = False, clearance: float = 0.0,
                radius: float | None = None) -> Mesh:
    """The Double Sine surface z = origin z + f(x - x0, y - y0) over a size × size square
    (or [lx, ly]) centred on ``origin``; see :func:`double_sine_height` for f.

    The brief's tool ("two intersecting sinusoidal waves, wavelength 2 pi inch,
    amplitude 1/2 inch") is ``form='sum'`` (default) with wavelength 159.59 mm
    and amplitude 12.7 mm: one wave along x plus one along y, each of
    amplitude A, so the crest where they cross is 2 A high. ``form='product'``
    (A sin kx sin ky, an egg crate of height A) is the other reading.

    ``normal='up'`` (default): normals on the +z side (a die under the
    laminate); 'down': on the -z side (a punch above it). Plan grid of
    quads with spacing h / sqrt(1 + g²/2), g = 2 pi A / wavelength the
    steepest slope, so 3D edges stay between about 0.8 h and 1.2 h.

    ``clearance``: every node moved that far along the exact unit normal away from the
    contact side (down for 'up', like :func:`double_sine_die`; up for 'down': a punch whose
    gap to the nominal surface, and so to a die on it, is the same everywhere).
    ``radius``: only the cells whose plan centre lies within this distance of the origin
    (a punch over the inner zone, inside a blankholder ring); None: the whole square.
    """
    lam, A, lx, ly, d, o = _ds_args(wavelength, amplitude, size, h, origin, form, "double sine")
    if normal not in ("up", "down"):
        raise MeshError(f"double sine normal must be 'up' or 'down', got {normal!r}")
    c = _num(clearance, "double sine clearance", positive=False)
    _check_clearance(c, lam, A, "double sine")
    nx, ny = _ndiv(lx, d), _ndiv(ly, d)
    u, v = np.meshgrid(np.linspace(-lx / 2, lx / 2, nx + 1), np.linspace(-ly / 2, ly / 2, ny + 1))
    xy = np.stack([u.ravel(), v.ravel()], axis=1)
    x = _ds_offset(xy, lam, A, form, peak_at_origin, -c if normal == "up" else c)
    conn = _grid_conn(nx, ny)
    mesh = _mesh(x + o, conn if normal == "up" else reverse_order(conn))
    if radius is not None:
        r = _num(radius, "double sine radius")
        from .mesh import remove_elements
        mesh = remove_elements(mesh, np.linalg.norm(xy[conn].mean(axis=1), axis=1) > r)
    return mesh


def double_sine_die(wavelength: float, amplitude: float, size, h: float,
                    origin=(0.0, 0.0, 0.0), form: str = "sum", clearance: float = 0.0,
                    peak_at_origin: bool = False) -> Mesh:
    """The die under the part: the :func:`double_sine` surface moved ``clearance`` down
    along its (exact, analytic) unit normal; normals up (+z side).

    The nominal double sine is the part's reference surface (e.g. the
    laminate's lower face or mid-surface, as the caller chooses); every die
    node is q - clearance n(q) for a node q of the nominal surface (exact
    offset surface). Needs |clearance| < 1 / (A k²).
    """
    lam, A, lx, ly, d, o = _ds_args(wavelength, amplitude, size, h, origin, form,
                                    "double sine die")
    c = _num(clearance, "double sine die clearance", positive=False)
    _check_clearance(c, lam, A, "double sine die")
    nx, ny = _ndiv(lx, d), _ndiv(ly, d)
    u, v = np.meshgrid(np.linspace(-lx / 2, lx / 2, nx + 1), np.linspace(-ly / 2, ly / 2, ny + 1))
    xy = np.stack([u.ravel(), v.ravel()], axis=1)
    x = _ds_offset(xy, lam, A, form, peak_at_origin, -c)
    return _mesh(x + o, _grid_conn(nx, ny))


def double_sine_blankholder(wavelength: float, amplitude: float, size, h: float,
                            origin=(0.0, 0.0, 0.0), form: str = "sum",
                            inner_radius: float | None = None, clearance: float = 0.0,
                            peak_at_origin: bool = False) -> Mesh:
    """The blankholder over the outer (flange) zone: the :func:`double_sine` surface
    restricted to the square ``size`` minus the disc of ``inner_radius`` about the
    origin (default: 0.35 of the smaller side), moved ``clearance`` up along the
    exact unit normal; normals down (-z side: it presses from above).

    The double sine has no flat zone, so the ring follows the surface (it is
    the matching upper half of the flange zone); its plan mesh is the O-grid
    and frame of :func:`annular_blankholder` with spacing h / sqrt(1 + g²).
    """
    lam, A, lx, ly, d, o = _ds_args(wavelength, amplitude, size, h, origin, form,
                                    "double sine blankholder")
    if abs(lx - ly) > 1e-12 * max(lx, ly):
        raise MeshError("double sine blankholder needs a square size (one length)")
    r = 0.35 * lx if inner_radius is None else _num(inner_radius,
                                                      "double sine blankholder inner_radius")
    c = _num(clearance, "double sine blankholder clearance", positive=False)
    _check_clearance(c, lam, A, "double sine blankholder")
    g = abs(A) * 2.0 * math.pi / lam
    xy, conn, _ = _square_with_hole(0.5 * lx, r, h / math.sqrt(1.0 + g * g))
    x = _ds_offset(xy, lam, A, form, peak_at_origin, c)
    return _mesh(x + o, reverse_order(conn))


# --------------------------------------------------------------------------- cylinder

def _axis_frame(axis):
    """(a, u, w): the cylinder axis, the direction at angle 0 and w = a × u."""
    if isinstance(axis, str) and axis.strip().lower().lstrip("+") in _AXES:
        name = axis.strip().lower().lstrip("+")
        a = np.array(_AXES[name])
        u = np.array([1.0, 0.0, 0.0]) if name == "z" else np.array([0.0, 0.0, 1.0])
    else:
        raise MeshError(f"cylinder axis must be 'x', 'y' or 'z', got {axis!r}")
    return a, u, np.cross(a, u)


def cylinder_segment(radius: float, length: float, angle_deg: float, h: float,
                     origin=(0.0, 0.0, 0.0), axis: str = "y", outward: bool = True) -> Mesh:
    """Part of a circular cylinder surface whose axis (``axis`` = 'x', 'y' or 'z')
    passes through ``origin``.

    The surface spans ``length`` along the axis (centred on origin) and the
    angle ``angle_deg`` (0 < angle <= 360) symmetric about the direction u =
    +z (u = +x for axis 'z'): a point is origin + R (cos t u + sin t w) + s a,
    w = a × u, |t| <= angle/2, |s| <= length/2. So for axis 'y' the segment is
    the top of a horizontal cylinder (a convex mandrel / a roller). 360
    degrees gives a closed tube (the seam nodes are shared).

    ``outward=True``: normals point away from the axis (laminate outside, on a
    mandrel); False: toward the axis (laminate inside, a concave tool).
    """
    R = _num(radius, "cylinder radius")
    Lz = _num(length, "cylinder length")
    ang = _num(angle_deg, "cylinder angle_deg")
    if ang > 360.0 + 1e-9:
        raise MeshError(f"cylinder angle_deg must be at most 360, got {angle_deg!r}")
    h = _num(h, "cylinder h")
    o = _vec3(origin, "cylinder origin")
    a, u, w = _axis_frame(axis)
    closed = ang >= 360.0 - 1e-9
    th = math.radians(min(ang, 360.0))
    nt = _ndiv(R * th, h, minimum=3 if closed else 1)
    ns = _ndiv(Lz, h)
    t = (np.arange(nt) / nt * th) if closed else np.linspace(-th / 2, th / 2, nt + 1)
    s = np.linspace(-Lz / 2, Lz / 2, ns + 1)
    tt, ss = np.meshgrid(t, s)                        # angle fastest
    tt, ss = tt.ravel()[:, None], ss.ravel()[:, None]
    x = o + R * (np.cos(tt) * u + np.sin(tt) * w) + ss * a
    conn = _grid_conn(nt, ns, periodic_u=closed)       # normal e_t × a = radial outward
    return _mesh(x, conn if outward else reverse_order(conn))


# --------------------------------------------------------------------------- curved flange

def _flange_profile(rb, rt, H, wt, wb, rho_t, rho_b, h):
    """Polyline (r, z) of the L/Z-flange tool cross-section, from inner to outer."""
    dr = rt - rb
    Lw = math.hypot(dr, H)
    beta = math.atan2(H, dr)                          # web angle from the horizontal
    ux, uz = dr / Lw, H / Lw
    T_t = rho_t * math.tan(0.5 * beta)
    T_b = rho_b * math.tan(0.5 * beta) if wb > 0 else 0.0
    if wt <= T_t:
        raise MeshError(f"flange tool: top flange width {wt:g} must exceed the fillet's "
                        f"tangent length {T_t:g}")
    if wb > 0 and wb <= T_b:
        raise MeshError(f"flange tool: bottom flange width {wb:g} must exceed the fillet's "
                        f"tangent length {T_b:g}")
    if Lw <= T_t + T_b:
        raise MeshError(f"flange tool: web (length {Lw:g}) too short for fillets "
                        f"(tangent lengths {T_b:g} + {T_t:g})")
    if rb - wb <= 0:
        raise MeshError(f"flange tool: bottom flange reaches the axis (radius_bottom "
                        f"{rb:g} - bottom flange width {wb:g} <= 0)")
    segs_r, segs_z = [], []

    def line(p0, p1):
        n = _ndiv(math.hypot(p1[0] - p0[0], p1[1] - p0[1]), h)
        t = np.linspace(0.0, 1.0, n + 1)
        segs_r.append(p0[0] + t * (p1[0] - p0[0]))
        segs_z.append(p0[1] + t * (p1[1] - p0[1]))

    def arc(cr, cz, rho, psi0, psi1):
        n = _ndiv(rho * abs(psi1 - psi0), h)
        psi = np.linspace(psi0, psi1, n + 1)
        segs_r.append(cr + rho * np.cos(psi))
        segs_z.append(cz + rho * np.sin(psi))

    if wb > 0:
        line((rb - wb, 0.0), (rb - T_b, 0.0))
        if rho_b > 0:
            arc(rb - T_b, rho_b, rho_b, -0.5 * math.pi, beta - 0.5 * math.pi)
    w0 = (rb + T_b * ux, T_b * uz)
    w1 = (rt - T_t * ux, H - T_t * uz)
    line(w0, w1)
    if rho_t > 0:
        arc(rt + T_t, H - rho_t, rho_t, 0.5 * math.pi + beta, 0.5 * math.pi)
    line((rt + T_t, H), (rt + wt, H))
    # drop the repeated joint points
    r = [segs_r[0]] + [s[1:] for s in segs_r[1:]]
    z = [segs_z[0]] + [s[1:] for s in segs_z[1:]]
    return np.concatenate(r), np.concatenate(z)


def curved_flange_tool(radius_bottom: float = 254.0, radius_top: float = 285.8,
                       height: float = 31.75, flange_width: float = 25.4,
                       fillet_radius: float = 6.35, length_angle_deg: float = 30.0,
                       h: float = 2.0, origin=(0.0, 0.0, 0.0), *,
                       bottom_flange_width: float | None = None,
                       bottom_fillet_radius: float | None = None,
                       side: str = "up") -> Mesh:
    """Subscale curved L/Z-flange mandrel (the brief's bladder-forming application).

    A surface of revolution about the vertical axis through ``origin``
    (the centre of curvature of the curved flange in plan), spanning
    ``length_angle_deg`` about the +x direction (|theta| <= angle/2). Its
    cross-section in the (r, z) half-plane (z from origin z), inner to outer:

    - bottom flange: z = 0 from r = radius_bottom - bottom_flange_width to
      the web (``bottom_flange_width`` defaults to ``flange_width``; 0 gives
      the L-flange tool: web + top flange only);
    - concave fillet of ``bottom_fillet_radius`` (default ``fillet_radius``);
    - the web, a straight generatrix (a conical frustum) from
      (radius_bottom, 0) to (radius_top, height): the brief's tool radius of
      254 mm (10 in) at the bottom and 285.8 mm (11.25 in) at the top; with the
      default height 31.75 mm (1.25 in, an assumption) the web is at 45 degrees;
    - convex fillet of ``fillet_radius`` (default 6.35 mm = 1/4 in, about the
      laminate thickness, an assumption);
    - top flange: z = height from the web out to r = radius_top + flange_width
      (default 25.4 mm = 1 in, an assumption).

    Flange widths are measured from the sharp corners (the intersections of
    the web and flange lines); the fillets are tangent to both. The default
    Z section (25.4 + 44.9 + 25.4 mm of developed length, minus the fillets)
    carries the brief's 76.2 mm Z laminate and the default 30 degrees of arc
    (133 mm at the bottom radius) its 76.2 mm length with margin.

    ``side='up'`` (default): normals on the upper side of the section (the
    laminate lies on the tool and is pressed down onto it); ``side='down'``:
    the lower side (the tool above the laminate, which a bladder under it
    presses up onto the tool, as in the brief).
    """
    rb = _num(radius_bottom, "flange tool radius_bottom")
    rt = _num(radius_top, "flange tool radius_top")
    H = _num(height, "flange tool height")
    wt = _num(flange_width, "flange tool flange_width")
    rho_t = _num(fillet_radius, "flange tool fillet_radius", allow_zero=True)
    wb = wt if bottom_flange_width is None else _num(bottom_flange_width,
                                                       "flange tool bottom_flange_width",
                                                       allow_zero=True)
    rho_b = rho_t if bottom_fillet_radius is None else _num(bottom_fillet_radius,
                                                              "flange tool bottom_fillet_radius",
                                                              allow_zero=True)
    ang = _num(length_angle_deg, "flange tool length_angle_deg")
    if ang >= 360.0:
        raise MeshError(f"flange tool length_angle_deg must be below 360, got {ang:g}")
    h = _num(h, "flange tool h")
    o = _vec3(origin, "flange tool origin")
    if side not in ("up", "down"):
        raise MeshError(f"flange tool side must be 'up' or 'down', got {side!r}")
    r, z = _flange_profile(rb, rt, H, wt, wb, rho_t, rho_b, h)
    th = math.radians(ang)
    nt = _ndiv(float(r.max()) * th, h)
    theta = np.linspace(-th / 2, th / 2, nt + 1)
    x, conn = _revolve(r, z, theta, closed=False)     # normal: left of the profile = up
    return _mesh(x + o, conn if side == "up" else reverse_order(conn))


# --------------------------------------------------------------------------- offset

def node_normals(mesh: Mesh) -> np.ndarray:
    """(n, 3) unit node normals: the area-weighted mean of the normals of the elements around each node."""
    x, conn = mesh.x, mesh.conn
    c = np.cross(x[conn[:, 2]] - x[conn[:, 0]], x[conn[:, 3]] - x[conn[:, 1]])  # 2 A n
    tri = conn[:, 3] == conn[:, 2]
    acc = np.zeros_like(x)
    for k in range(4):
        wk = c if k < 3 else np.where(tri[:, None], 0.0, c)
        np.add.at(acc, conn[:, k], wk)
    norm = np.linalg.norm(acc, axis=1)
    if not np.all(norm > 0):
        raise MeshError("a node's surrounding element normals cancel: no node normal")
    return acc / norm[:, None]


def offset(mesh: Mesh, distance: float) -> Mesh:
    """A copy of ``mesh`` with every node moved ``distance`` along its node normal
    (:func:`node_normals`); positive moves to the side the normals point to.

    The connectivity (and so the normal side) is kept. For a curved surface
    this is the exact offset surface only to O(h²) (the averaged normal is
    not the exact one); generators with an analytic surface can instead be
    rebuilt with shifted dimensions (radius + distance, ...).
    """
    d = _num(distance, "offset distance", positive=False)
    x = mesh.x + d * node_normals(mesh)
    return Mesh(x=np.ascontiguousarray(x), conn=mesh.conn.copy(),
                original_node_ids=mesh.original_node_ids.copy(),
                original_cell_ids=mesh.original_cell_ids.copy())
