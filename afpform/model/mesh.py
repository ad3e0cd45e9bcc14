"""Shell meshes: the `Mesh` data class, the plate generator and mesh-file import.

Conventions used everywhere in afpform:

- ``Mesh.x`` is an (n, 3) float64 C-contiguous array of node coordinates.
- ``Mesh.conn`` is an (e, 4) int64 C-contiguous array of 0-based node indices.
  Nodes go counter-clockwise seen from the side the element normal points to.
  A triangle is stored as a degenerate quad whose last node repeats the third
  one: ``conn[k, 3] == conn[k, 2]`` (and its first three nodes are distinct).
  No other repeated node is allowed.
- Every node belongs to at least one element (a free node would have no mass).
- ``original_node_ids`` / ``original_cell_ids`` are the 1-based numbers a user
  sees (generator numbering or position in the mesh file); the ``ids:`` set
  selector maps them back to 0-based indices.

The element normal and the element area come from the diagonals
d13 = x3 - x1 and d24 = x4 - x2: n = d13 × d24 / |d13 × d24| and
A = |d13 × d24| / 2 (what the one-point-quadrature shell uses). For a flat
quadrilateral (and for a triangle) A is the exact area; for a warped quad it is
the area of the quad projected on the plane normal to n, which is smaller than
the true area of the bilinear surface through the four nodes.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = [
    "Mesh",
    "MeshError",
    "PlateInfo",
    "element_areas",
    "element_centres",
    "element_normals",
    "plate_mesh",
    "remove_elements",
    "add_imperfection",
    "read_mesh",
]


class MeshError(ValueError):
    """A mesh that cannot be built or read (bad arrays, unreadable or unusable file)."""


# --------------------------------------------------------------------------- data classes

def _vec3(value, name: str) -> np.ndarray:
    try:
        a = np.array(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise MeshError(f"{name} must be 3 numbers, got {value!r}") from exc
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise MeshError(f"{name} must be 3 finite numbers, got {value!r}")
    return a


@dataclass(eq=False)
class PlateInfo:
    """The own frame of a generated plate (used by edge selections).

    A point p of the plate has local coordinates
    u = (p - origin)·axis_x in [0, size[0]] and v = (p - origin)·axis_y in [0, size[1]].
    """

    origin: np.ndarray
    axis_x: np.ndarray
    axis_y: np.ndarray
    size: tuple[float, float]
    elements: tuple[int, int] | None = None   # (nx, ny) of the generator

    def __post_init__(self):
        self.origin = _vec3(self.origin, "PlateInfo.origin")
        self.axis_x = _vec3(self.axis_x, "PlateInfo.axis_x")
        self.axis_y = _vec3(self.axis_y, "PlateInfo.axis_y")
        for name, a in (("axis_x", self.axis_x), ("axis_y", self.axis_y)):
            if abs(np.linalg.norm(a) - 1.0) > 1e-9:
                raise MeshError(f"PlateInfo.{name} must be a unit vector, got {a.tolist()}")
        if abs(float(self.axis_x @ self.axis_y)) > 1e-9:
            raise MeshError("PlateInfo.axis_x and PlateInfo.axis_y must be orthogonal")
        size = tuple(float(s) for s in self.size)
        if len(size) != 2 or not all(math.isfinite(s) and s > 0 for s in size):
            raise MeshError(f"PlateInfo.size must be two positive lengths, got {self.size!r}")
        self.size = size
        if self.elements is not None:
            self.elements = (int(self.elements[0]), int(self.elements[1]))

    @property
    def normal(self) -> np.ndarray:
        return np.cross(self.axis_x, self.axis_y)

    def local_coordinates(self, x: np.ndarray) -> np.ndarray:
        """(n, 2) in-plane coordinates (u, v) of the points x in the plate's own frame."""
        d = np.asarray(x, dtype=np.float64) - self.origin
        return np.stack([d @ self.axis_x, d @ self.axis_y], axis=1)


def _check_array(a, name: str, what: str, dtype, ncols: int) -> None:
    shape_txt = f"(n, {ncols})" if name == "Mesh.x" else f"(e, {ncols})"
    expected = f"expected a C-contiguous {np.dtype(dtype).name} numpy array of shape {shape_txt}"
    if not isinstance(a, np.ndarray):
        raise MeshError(f"{name}, {what}, is a {type(a).__name__}; {expected}")
    if a.dtype != dtype:
        raise MeshError(f"{name}, {what}, has dtype {a.dtype}; {expected}")
    if a.ndim != 2 or a.shape[1] != ncols:
        raise MeshError(f"{name}, {what}, has shape {a.shape}; {expected}")
    if not a.flags.c_contiguous:
        raise MeshError(f"{name}, {what}, is not C-contiguous; {expected} "
                        f"(use np.ascontiguousarray)")


def _check_ids(ids, name: str, what: str, count: int) -> np.ndarray:
    if ids is None:
        return np.arange(1, count + 1, dtype=np.int64)
    if not isinstance(ids, np.ndarray) or ids.dtype != np.int64:
        raise MeshError(f"{name}, {what}, must be an int64 numpy array of shape ({count},)")
    if ids.shape != (count,):
        raise MeshError(f"{name}, {what}, has shape {ids.shape}; expected ({count},)")
    if count and ids.min() < 1:
        raise MeshError(f"{name}, {what}, must be >= 1 (1-based), found {int(ids.min())}")
    if np.unique(ids).size != count:
        raise MeshError(f"{name}, {what}, contains repeated ids")
    return np.ascontiguousarray(ids)


@dataclass(eq=False)
class Mesh:
    """A shell mesh of 4-node quads (triangles as degenerate quads). See the module doc."""

    x: np.ndarray
    conn: np.ndarray
    plate: PlateInfo | None = None
    original_node_ids: np.ndarray | None = field(default=None)
    original_cell_ids: np.ndarray | None = field(default=None)
    # (e,3) the mesh's own fibre direction of each element, where it has one: the grid lines
    # of a plate with mesh_angle, cell data fibre1 (or fibre) of a file (afpform drape)
    fibre: np.ndarray | None = field(default=None)

    def __post_init__(self):
        _check_array(self.x, "Mesh.x", "the node coordinates", np.float64, 3)
        _check_array(self.conn, "Mesh.conn", "the element connectivity", np.int64, 4)
        n, e = self.x.shape[0], self.conn.shape[0]
        if n == 0 or e == 0:
            raise MeshError(f"the mesh is empty ({n} nodes, {e} elements)")
        if not np.all(np.isfinite(self.x)):
            bad = np.flatnonzero(~np.all(np.isfinite(self.x), axis=1))
            raise MeshError(f"Mesh.x, the node coordinates, has non-finite values "
                            f"at {bad.size} node(s), first index {int(bad[0])}")
        c = self.conn
        lo, hi = int(c.min()), int(c.max())
        if lo < 0 or hi >= n:
            bad = np.flatnonzero(np.any((c < 0) | (c >= n), axis=1))
            raise MeshError(f"Mesh.conn, the element connectivity, refers to node index "
                            f"{lo if lo < 0 else hi}, outside 0..{n - 1}; "
                            f"{bad.size} element(s), first index {int(bad[0])}")
        a, b, cc, d = c[:, 0], c[:, 1], c[:, 2], c[:, 3]
        first3_distinct = (a != b) & (b != cc) & (a != cc)
        quad_ok = first3_distinct & (d != a) & (d != b) & (d != cc)
        tri_ok = first3_distinct & (d == cc)
        bad = np.flatnonzero(~(quad_ok | tri_ok))
        if bad.size:
            k = int(bad[0])
            raise MeshError(
                f"Mesh.conn, the element connectivity, repeats a node in {bad.size} element(s), "
                f"first index {k}: {c[k].tolist()}; only a triangle stored as "
                f"[n1, n2, n3, n3] may repeat a node")
        used = np.zeros(n, dtype=bool)
        used[c.ravel()] = True
        if not used.all():
            free = np.flatnonzero(~used)
            raise MeshError(f"Mesh.x has {free.size} node(s) not used by any element "
                            f"(first index {int(free[0])}); a free node has no mass")
        self.original_node_ids = _check_ids(self.original_node_ids, "Mesh.original_node_ids",
                                            "the 1-based node numbers", n)
        self.original_cell_ids = _check_ids(self.original_cell_ids, "Mesh.original_cell_ids",
                                            "the 1-based element numbers", e)
        if self.plate is not None and not isinstance(self.plate, PlateInfo):
            raise MeshError(f"Mesh.plate must be a PlateInfo or None, "
                            f"got {type(self.plate).__name__}")

    @property
    def n_nodes(self) -> int:
        return int(self.x.shape[0])

    @property
    def n_elements(self) -> int:
        return int(self.conn.shape[0])

    @property
    def is_triangle(self) -> np.ndarray:
        """(e,) bool: the element is a triangle (conn[:, 3] == conn[:, 2])."""
        return self.conn[:, 3] == self.conn[:, 2]

    def centres(self) -> np.ndarray:
        return element_centres(self.x, self.conn)

    def areas(self) -> np.ndarray:
        return element_areas(self.x, self.conn)

    def normals(self) -> np.ndarray:
        return element_normals(self.x, self.conn)


# --------------------------------------------------------------------------- geometry

def _diagonal_cross(x, conn) -> np.ndarray:
    x = np.asarray(x, dtype=np.float64)
    conn = np.asarray(conn)
    d13 = x[conn[:, 2]] - x[conn[:, 0]]
    d24 = x[conn[:, 3]] - x[conn[:, 1]]
    return np.cross(d13, d24)


def element_centres(x, conn) -> np.ndarray:
    """(e, 3) centroid of the distinct nodes of each element (3 for a triangle)."""
    x = np.asarray(x, dtype=np.float64)
    conn = np.asarray(conn)
    p = x[conn]                                   # (e, 4, 3)
    tri = conn[:, 3] == conn[:, 2]
    s = p[:, 0] + p[:, 1] + p[:, 2]
    return np.where(tri[:, None], s / 3.0, (s + p[:, 3]) / 4.0)


def element_areas(x, conn) -> np.ndarray:
    """(e,) element areas 0.5 |d13 × d24|.

    Exact for triangles and flat quads; for a warped quad this is the projected
    area (on the plane normal to d13 × d24), a little less than the true area.
    """
    return 0.5 * np.linalg.norm(_diagonal_cross(x, conn), axis=1)


def element_normals(x, conn) -> np.ndarray:
    """(e, 3) unit normals d13 × d24 / |d13 × d24|. Raises MeshError for zero-area elements."""
    c = _diagonal_cross(x, conn)
    norm = np.linalg.norm(c, axis=1)
    bad = np.flatnonzero(~(norm > 0.0))
    if bad.size:
        raise MeshError(f"{bad.size} element(s) have zero area (no normal), "
                        f"first index {int(bad[0])}")
    return c / norm[:, None]


# --------------------------------------------------------------------------- plate

def _rotation_z(deg: float) -> np.ndarray:
    t = math.radians(deg)
    c, s = math.cos(t), math.sin(t)
    # exact values at multiples of 90 degrees, so edges stay axis-aligned
    if float(deg) % 90.0 == 0.0:
        c, s = round(c), round(s)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _count_from_size(length: float, h: float) -> int:
    # round half up, tolerant of float noise (0.25/0.1 = 2.4999999999999996 -> 3, like 25/10)
    r = length / h
    return max(1, int(math.floor(r + 0.5 + 1e-9 * max(1.0, r))))


def plate_mesh(size: tuple[float, float], elements: tuple[int, int] | None = None,
               element_size: float | None = None, origin=(0.0, 0.0, 0.0),
               rotation_deg: float = 0.0, mesh_angle_deg: float = 0.0) -> Mesh:
    """A flat lx × ly rectangle of nx × ny quads.

    Give exactly one of ``elements=(nx, ny)`` or ``element_size=h`` (then
    nx = max(1, round(lx / h)), rounding halves up, same for y). Nodes are
    numbered row by row, x fastest: node (i, j) is j*(nx+1) + i, i in 0..nx;
    element (i, j) is j*nx + i with nodes (i,j), (i+1,j), (i+1,j+1), (i,j+1),
    counter-clockwise seen from +z. The plate's first corner is at ``origin``
    and the whole plate is rotated in its plane by ``rotation_deg`` about the z
    axis through ``origin``. The plate's own frame is kept in ``Mesh.plate``.
    ``mesh_angle_deg`` not a multiple of 180 gives grid lines at that angle to the plate's
    x side, clipped to the rectangle (``rotated_grid_in_rectangle``; the numbering rule above
    is then void): each element's first edge runs along the rotated lines.
    """
    try:
        lx, ly = (float(s) for s in size)
    except (TypeError, ValueError) as exc:
        raise MeshError(f"plate size must be two lengths [lx, ly], got {size!r}") from exc
    if not (math.isfinite(lx) and math.isfinite(ly) and lx > 0 and ly > 0):
        raise MeshError(f"plate size must be two positive lengths, got {size!r}")
    if (elements is None) == (element_size is None):
        raise MeshError("plate needs exactly one of elements=[nx, ny] or element_size")
    if elements is not None:
        try:
            nx, ny = elements
        except (TypeError, ValueError) as exc:
            raise MeshError(f"plate elements must be two integers [nx, ny], "
                            f"got {elements!r}") from exc
        for v in (nx, ny):
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise MeshError(f"plate elements must be two integers >= 1, got {elements!r}")
        nx, ny = int(nx), int(ny)
    else:
        try:
            h = float(element_size)
        except (TypeError, ValueError):
            h = float("nan")
        if not (math.isfinite(h) and h > 0):
            raise MeshError(f"plate element_size must be a positive length, got {element_size!r}")
        nx, ny = _count_from_size(lx, h), _count_from_size(ly, h)
    try:
        rot = float(rotation_deg)
    except (TypeError, ValueError):
        rot = float("nan")
    if not math.isfinite(rot):
        raise MeshError(f"plate rotation must be a finite angle, got {rotation_deg!r}")
    o = _vec3(origin, "plate origin")

    R = _rotation_z(rot)
    ma = float(mesh_angle_deg)
    if not math.isfinite(ma):
        raise MeshError(f"plate mesh_angle must be a finite angle, got {mesh_angle_deg!r}")
    if ma % 90.0 == 0.0 and (ma // 90.0) % 2 == 0:
        u = np.linspace(0.0, lx, nx + 1)
        v = np.linspace(0.0, ly, ny + 1)
        uu, vv = np.meshgrid(u, v)                    # (ny+1, nx+1), x fastest when raveled
        local = np.stack([uu.ravel(), vv.ravel(), np.zeros(uu.size)], axis=1)
        i, j = np.meshgrid(np.arange(nx, dtype=np.int64), np.arange(ny, dtype=np.int64))
        n00 = (j * (nx + 1) + i).ravel()
        conn = np.stack([n00, n00 + 1, n00 + nx + 2, n00 + nx + 1], axis=1)
        if (ma // 180.0) % 2:                         # 180 deg: the same lines, edges reversed
            conn = conn[:, [2, 3, 0, 1]]
    else:
        xy, conn = rotated_grid_in_rectangle(lx, ly, nx, ny, ma)
        local = np.column_stack([xy, np.zeros(len(xy))])
    x = np.ascontiguousarray(local @ R.T + o)
    conn = np.ascontiguousarray(conn, dtype=np.int64)
    line = R @ np.array([math.cos(math.radians(ma)), math.sin(math.radians(ma)), 0.0])
    fibre = np.ascontiguousarray(np.tile(line, (len(conn), 1)))
    info = PlateInfo(origin=o, axis_x=R[:, 0].copy(), axis_y=R[:, 1].copy(),
                     size=(lx, ly), elements=(nx, ny))
    return Mesh(x=x, conn=conn, plate=info, fibre=fibre)


def _clip_polygon(poly: list, lx: float, ly: float) -> list:
    """Sutherland-Hodgman clip of a polygon [(u, v), ...] to the box [0, lx] x [0, ly]."""
    for axis, bound, keep_below in ((0, 0.0, False), (0, lx, True), (1, 0.0, False),
                                    (1, ly, True)):
        out = []
        n = len(poly)
        for k in range(n):
            p, q = poly[k], poly[(k + 1) % n]
            pin = p[axis] <= bound if keep_below else p[axis] >= bound
            qin = q[axis] <= bound if keep_below else q[axis] >= bound
            if pin:
                out.append(p)
            if pin != qin:
                t = (bound - p[axis]) / (q[axis] - p[axis])
                out.append((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])))
        poly = out
        if not poly:
            break
    return poly


def rotated_grid_in_rectangle(lx: float, ly: float, nx: int, ny: int, angle_deg: float):
    """Quads (and a few triangles at the border) of a grid whose lines run at angle_deg to
    the rectangle's x side, clipped to [0, lx] x [0, ly]: a flat ply meshed along its own
    fibres. Grid spacing lx/nx along the lines and ly/ny across them, centred on the
    rectangle. Grid nodes within 0.35 of a spacing of the border are first moved onto it, so
    that no cut piece is thinner than that; cut pieces of more than four corners are split
    into quads (and one triangle). Returns (local points (k,2), conn (e,4))."""
    a = math.radians(angle_deg)
    e1 = np.array([math.cos(a), math.sin(a)])
    e2 = np.array([-math.sin(a), math.cos(a)])
    hu, hv = lx / nx, ly / ny
    h = min(hu, hv)
    c = np.array([0.5 * lx, 0.5 * ly])
    corners = np.array([[0, 0], [lx, 0], [lx, ly], [0, ly]], float) - c
    ur = np.abs(corners @ e1).max()
    vr = np.abs(corners @ e2).max()
    iu = np.arange(-math.ceil(ur / hu) - 1, math.ceil(ur / hu) + 2)
    iv = np.arange(-math.ceil(vr / hv) - 1, math.ceil(vr / hv) + 2)
    U, V = np.meshgrid(iu * hu, iv * hv, indexing="ij")
    G = c + U[..., None] * e1 + V[..., None] * e2            # (nu, nv, 2) grid nodes
    snap = 0.35 * h
    for axis, bound in ((0, 0.0), (0, lx), (1, 0.0), (1, ly)):
        near = np.abs(G[..., axis] - bound) < snap
        G[..., axis] = np.where(near, bound, G[..., axis])
    pts: dict = {}
    conn = []
    tol = 1e-9 * max(lx, ly)

    def node(p):
        key = (round(p[0] / tol), round(p[1] / tol))
        return pts.setdefault(key, (len(pts), p))[0]

    for i in range(len(iu) - 1):
        for j in range(len(iv) - 1):
            quad = [tuple(G[i, j]), tuple(G[i + 1, j]), tuple(G[i + 1, j + 1]), tuple(G[i, j + 1])]
            poly = _clip_polygon(quad, lx, ly)
            clean = []
            for p in poly:          # drop repeated corners (snapped nodes, cuts at a node)
                if not clean or math.dist(p, clean[-1]) > 1e-6 * h:
                    clean.append(p)
            if len(clean) > 1 and math.dist(clean[0], clean[-1]) <= 1e-6 * h:
                clean.pop()
            if len(clean) < 3:
                continue
            xy = np.array(clean)
            area = 0.5 * np.sum(xy[:, 0] * np.roll(xy[:, 1], -1) - np.roll(xy[:, 0], -1) * xy[:, 1])
            if abs(area) < 1e-3 * h * h:
                continue
            if area < 0:
                clean = clean[::-1]
            # start at the corner whose next edge runs most along +e1 (the grid line)
            d = np.roll(np.array(clean), -1, axis=0) - np.array(clean)
            k0 = int(np.argmax(d @ e1 / np.linalg.norm(d, axis=1)))
            ids = [node(p) for p in clean[k0:] + clean[:k0]]
            k = 1
            while k + 2 < len(ids):              # fan of quads from the first corner
                conn.append([ids[0], ids[k], ids[k + 1], ids[k + 2]])
                k += 2
            if k + 1 < len(ids):
                conn.append([ids[0], ids[k], ids[k + 1], ids[k + 1]])
    order = sorted(pts.values())
    xy = np.array([p for _, p in order], float)
    return xy, np.array(conn, np.int64)


def sphere_mesh(radius: float, divisions: int, centre=(0.0, 0.0, 0.0)) -> Mesh:
    """A closed sphere of 6 divisions^2 quads (a cube projected on the sphere with equal
    angles along each cube edge), normals pointing outward (closed bladders, balloons)."""
    r = float(radius)
    n = int(divisions)
    if not (math.isfinite(r) and r > 0):
        raise MeshError(f"sphere radius must be a positive length, got {radius!r}")
    if n < 1:
        raise MeshError(f"sphere divisions must be an integer >= 1, got {divisions!r}")
    t = np.tan(np.linspace(-0.25 * np.pi, 0.25 * np.pi, n + 1))
    uu, vv = np.meshgrid(t, t)
    pts, cells = [], []
    for axis in range(3):
        for side in (-1.0, 1.0):
            p = np.empty((uu.size, 3))
            p[:, axis] = side
            p[:, (axis + 1) % 3] = uu.ravel()
            p[:, (axis + 2) % 3] = vv.ravel()
            i, j = np.meshgrid(np.arange(n), np.arange(n))
            n00 = (j * (n + 1) + i).ravel()
            q = np.stack([n00, n00 + 1, n00 + n + 2, n00 + n + 1], axis=1)
            cells.append(q + sum(len(a) for a in pts))
            pts.append(p)
    x = np.concatenate(pts)
    x /= np.linalg.norm(x, axis=1)[:, None]
    conn = np.concatenate(cells)
    # merge the nodes the faces share (cube edges and corners)
    _, first, inverse = np.unique(np.round(x, 9), axis=0, return_index=True,
                                  return_inverse=True)
    order = np.argsort(first)
    renum = np.empty_like(order)
    renum[order] = np.arange(len(order))
    x = x[first[order]]
    conn = renum[inverse.reshape(-1)[conn]]
    # outward normals: the mean of a face's nodes is its direction from the centre
    d = np.cross(x[conn[:, 2]] - x[conn[:, 0]], x[conn[:, 3]] - x[conn[:, 1]])
    inward = np.einsum("ij,ij->i", d, x[conn].mean(axis=1)) < 0
    conn[inward] = conn[inward][:, ::-1]
    return Mesh(x=np.ascontiguousarray(r * x + _vec3(centre, "sphere centre")),
                conn=np.ascontiguousarray(conn, dtype=np.int64))


def remove_elements(mesh: Mesh, remove: np.ndarray) -> Mesh:
    """The mesh without the elements where remove (e,) is True; nodes left without an
    element are dropped and the rest renumbered in their order. The plate frame is kept
    (edge selections still work on what is left)."""
    remove = np.asarray(remove, dtype=bool)
    keep = ~remove
    if not keep.any():
        raise MeshError(f"remove takes away all {mesh.n_elements} elements of the mesh")
    conn = mesh.conn[keep]
    used = np.zeros(mesh.n_nodes, bool)
    used[conn.ravel()] = True
    new_id = np.cumsum(used) - 1
    ids = mesh.original_node_ids
    cids = mesh.original_cell_ids
    return Mesh(x=np.ascontiguousarray(mesh.x[used]), conn=np.ascontiguousarray(new_id[conn]),
                plate=mesh.plate, original_node_ids=None if ids is None else ids[used],
                original_cell_ids=None if cids is None else cids[keep],
                fibre=None if mesh.fibre is None else np.ascontiguousarray(mesh.fibre[keep]))


def add_imperfection(mesh: Mesh, amplitude: float, wavelength: float, seed: int = 0,
                     waves: int = 24) -> Mesh:
    """The mesh with its nodes moved along the (area-averaged) node normals by
    w(x) = A sum_k cos(k_k . x + phi_k), scaled so that max |w| = amplitude: `waves` plane
    waves of wave number 2 pi / wavelength in random directions (in the plane normal to the
    mean normal) with random phases (numpy default_rng(seed)). Smooth at the element scale
    when the wavelength spans a few elements."""
    if not (amplitude > 0 and wavelength > 0):
        raise MeshError(f"imperfection needs amplitude > 0 and wavelength > 0, got "
                        f"{amplitude!r}, {wavelength!r}")
    x, conn = mesh.x, mesh.conn
    en = element_normals(x, conn) * element_areas(x, conn)[:, None]
    nn = np.zeros_like(x)
    for a in range(4):
        use = np.ones(len(conn), bool) if a < 3 else ~mesh.is_triangle
        np.add.at(nn, conn[use, a], en[use])
    nn /= np.maximum(np.linalg.norm(nn, axis=1), 1e-300)[:, None]
    mean = en.sum(axis=0)
    mean = mean / np.linalg.norm(mean) if np.linalg.norm(mean) > 0 else np.array([0, 0, 1.0])
    t1 = np.cross(mean, [1.0, 0, 0] if abs(mean[0]) < 0.9 else [0, 1.0, 0])
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(mean, t1)
    rng = np.random.default_rng(int(seed))
    ang = rng.uniform(0, 2 * np.pi, waves)
    phase = rng.uniform(0, 2 * np.pi, waves)
    k = 2 * np.pi / wavelength * (np.cos(ang)[:, None] * t1 + np.sin(ang)[:, None] * t2)
    w = np.cos(x @ k.T + phase).sum(axis=1)
    w *= amplitude / max(float(np.abs(w).max()), 1e-300)
    return Mesh(x=np.ascontiguousarray(x + w[:, None] * nn), conn=conn, plate=mesh.plate,
                original_node_ids=mesh.original_node_ids,
                original_cell_ids=mesh.original_cell_ids, fibre=mesh.fibre)


# --------------------------------------------------------------------------- file import

_IGNORED_PREFIXES = ("vertex", "line")
_VOLUME_PREFIXES = ("tetra", "hexahedron", "wedge", "pyramid")


def _surface_corners(cell_type: str) -> int | None:
    """3 or 4 corner nodes for a supported surface cell type, else None.

    meshio orders the nodes of higher-order cells corners first (VTK order),
    so quad8/quad9/triangle6/... reduce to their first 3 or 4 nodes.
    """
    if cell_type == "triangle" or (cell_type.startswith("triangle") and cell_type[8:].isdigit()):
        return 3
    if cell_type == "quad" or (cell_type.startswith("quad") and cell_type[4:].isdigit()):
        return 4
    return None


def _to_degenerate_quads(cells: np.ndarray, corners: int) -> np.ndarray:
    """(m, 4) connectivity: triangles padded, collapsed quads rotated to [a, b, c, c]."""
    if corners == 3:
        return np.concatenate([cells[:, :3], cells[:, 2:3]], axis=1)
    q = np.array(cells[:, :4], dtype=np.int64)
    # A quad collapsed on one side (two cyclically adjacent nodes equal) is a triangle:
    # rotate it cyclically (keeps the orientation) so the repeated pair is at positions 2, 3.
    # Quads with other repeats are left alone and rejected by the caller.
    for p in (0, 1, 3):
        rep = (q[:, p] == q[:, (p + 1) % 4]) & (q[:, 2] != q[:, 3])
        if rep.any():
            q[rep] = np.roll(q[rep], -(p - 2), axis=1)
    return q


def _error_text(exc: BaseException) -> str:
    import meshio

    msg = str(exc).strip()
    if isinstance(exc, meshio.ReadError) and msg:
        return msg
    return f"{type(exc).__name__}: {msg}" if msg else type(exc).__name__


def _meshio_read(path: Path, file_format: str | None):
    """meshio.read without its sys.exit(1) on unreadable files.

    meshio.read() prints the reader's error and calls sys.exit(1) when a file
    cannot be parsed, so the format readers are called directly here (through
    meshio's reader table, falling back to meshio.read with SystemExit caught).
    """
    import contextlib
    import io

    import meshio

    try:
        from meshio import _helpers
        readers = _helpers.reader_map
        formats = [file_format] if file_format else _helpers._filetypes_from_path(path)
    except meshio.ReadError as exc:
        raise MeshError(f"cannot read mesh file {str(path)!r}: {_error_text(exc)} "
                        f"(give the file a mesh extension meshio knows, e.g. .vtu, .msh, "
                        f".inp, .stl, .obj)") from exc
    except (ImportError, AttributeError):      # meshio internals changed: public API
        out = io.StringIO()
        try:
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(out), \
                    warnings.catch_warnings():
                warnings.simplefilter("ignore")
                return meshio.read(path, file_format=file_format)
        except (Exception, SystemExit) as exc:
            text = " ".join(out.getvalue().split()) or _error_text(exc)
            raise MeshError(f"cannot read mesh file {str(path)!r}: {text}") from None

    problems = []
    for fmt in formats:
        reader = readers.get(fmt)
        if reader is None:
            raise MeshError(f"cannot read mesh file {str(path)!r}: meshio has no reader "
                            f"for format {fmt!r}")
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                return reader(str(path))
        except (Exception, SystemExit) as exc:  # ReadError, but also KeyError, ValueError, ...
            text = _error_text(exc)
            if text == "ReadError":
                text = f"not a valid {fmt} file"
            if fmt == "abaqus" and isinstance(exc, KeyError):
                text += (" (a node number used by an element is unknown; note that meshio's "
                         "Abaqus reader keeps only the last *NODE block, so put all nodes in "
                         "one *NODE block)")
            problems.append((fmt, text))
    if len(problems) == 1:
        detail = f"meshio ({problems[0][0]} reader): {problems[0][1]}"
    else:
        detail = "; ".join(f"as {f}: {t}" for f, t in problems)
    raise MeshError(f"cannot read mesh file {str(path)!r}: {detail}")


def read_mesh(path: str | Path, scale: float = 1.0, translate=(0.0, 0.0, 0.0),
              file_format: str | None = None) -> Mesh:
    """Read a shell mesh from any file meshio reads (.vtu, .vtk, .msh, .inp, .stl, .obj, ...).

    All triangle and quad cell blocks are kept, in file order (higher-order
    ones reduced to their corner nodes, triangles stored as [a, b, c, c]);
    vertex and line cells are ignored, and so are volume cells when there are
    surface cells too (with a warning). Nodes no surface cell uses are removed
    and the rest renumbered; coincident nodes are NOT merged. Coordinates
    become x = scale * p + translate.

    ``original_node_ids`` is the 1-based position of each node in the file's
    node list; ``original_cell_ids`` is the 1-based position of each element
    among all cells of the file (of every type, in file order; meshio does not
    keep the files' own node/element labels).
    """
    path = Path(path)
    try:
        s = float(scale)
    except (TypeError, ValueError) as exc:
        raise MeshError(f"mesh scale must be a number, got {scale!r}") from exc
    if not (math.isfinite(s) and s > 0):
        raise MeshError(f"mesh scale must be a positive number, got {scale!r}")
    t = _vec3(translate, "mesh translate")
    if not path.is_file():
        raise MeshError(f"mesh file {str(path)!r} does not exist"
                        if not path.exists() else f"mesh file {str(path)!r} is not a file")
    if path.stat().st_size == 0:
        raise MeshError(f"mesh file {str(path)!r} is empty")
    m = _meshio_read(path, file_format)

    points = np.asarray(m.points, dtype=np.float64)
    if points.ndim != 2 or points.shape[0] == 0:
        raise MeshError(f"mesh file {str(path)!r} contains no nodes (empty, or not a "
                        f"{path.suffix or 'mesh'} mesh file)")
    if points.shape[1] < 3:
        points = np.concatenate([points, np.zeros((points.shape[0], 3 - points.shape[1]))], 1)
    elif points.shape[1] > 3:
        raise MeshError(f"mesh file {str(path)!r} has {points.shape[1]}-dimensional points")

    blocks, ids, types = [], [], {}
    volume, unsupported = [], []
    fib_name = next((k for k in ("fibre1", "fibre") if k in m.cell_data), None)
    fibres = []
    offset = 0
    for ib, block in enumerate(m.cells):
        data = np.asarray(block.data)
        count = len(data)
        ct = block.type
        types[ct] = types.get(ct, 0) + count
        corners = _surface_corners(ct)
        if corners is not None and count:
            if data.ndim != 2 or data.shape[1] < corners:
                raise MeshError(f"mesh file {str(path)!r}: {ct} cells with "
                                f"{data.shape[1] if data.ndim == 2 else '?'} nodes")
            blocks.append(_to_degenerate_quads(data.astype(np.int64), corners))
            ids.append(np.arange(offset + 1, offset + count + 1, dtype=np.int64))
            if fib_name is not None:
                fd = np.asarray(m.cell_data[fib_name][ib], float)
                fibres.append(fd if fd.shape == (count, 3) else None)
        elif corners is None and not ct.startswith(_IGNORED_PREFIXES):
            (volume if ct.startswith(_VOLUME_PREFIXES) else unsupported).append(ct)
        offset += count

    def type_list() -> str:
        return ", ".join(f"{n} {k}" for k, n in types.items()) or "no cells"

    if unsupported:
        raise MeshError(f"mesh file {str(path)!r} has surface cells afpform cannot use "
                        f"({', '.join(sorted(set(unsupported)))}); only triangles and quads "
                        f"(4-node shells) are supported. The file has: {type_list()}")
    if not blocks:
        raise MeshError(f"mesh file {str(path)!r} has no surface cells (triangles or quads) "
                        f"for shell elements; it has: {type_list()}")
    if volume:
        warnings.warn(f"mesh file {str(path)!r}: ignoring volume cells "
                      f"({', '.join(sorted(set(volume)))}); only its surface cells are used",
                      stacklevel=2)

    conn = np.concatenate(blocks, axis=0)
    cell_ids = np.concatenate(ids)
    n_file = points.shape[0]
    if conn.min() < 0 or conn.max() >= n_file:
        raise MeshError(f"mesh file {str(path)!r}: a cell refers to a node that does not exist")
    used = np.zeros(n_file, dtype=bool)
    used[conn.ravel()] = True
    keep = np.flatnonzero(used)
    new_index = np.full(n_file, -1, dtype=np.int64)
    new_index[keep] = np.arange(keep.size, dtype=np.int64)
    conn = np.ascontiguousarray(new_index[conn])
    x = np.ascontiguousarray(points[keep] * s + t)
    node_ids = (keep + 1).astype(np.int64)

    # elements the Mesh class would reject, reported with the file's numbering
    a, b, c, d = conn.T
    bad = ~((a != b) & (b != c) & (a != c) & (((d != a) & (d != b) & (d != c)) | (d == c)))
    if bad.any():
        k = np.flatnonzero(bad)
        raise MeshError(f"mesh file {str(path)!r}: {k.size} cell(s) repeat a node, e.g. cell "
                        f"{int(cell_ids[k[0]])} with nodes {(node_ids[conn[k[0]]]).tolist()}")
    if not np.all(np.isfinite(x)):
        k = int(np.flatnonzero(~np.isfinite(x).all(axis=1))[0])
        raise MeshError(f"mesh file {str(path)!r}: node {int(node_ids[k])} has coordinates "
                        f"{points[keep[k]].tolist()}: expected finite numbers (after scale "
                        f"{s:g} and translate {t.tolist()})")
    area = element_areas(x, conn)
    span = float(np.linalg.norm(x.max(0) - x.min(0)))
    zero = np.flatnonzero(area <= 1e-12 * span * span)
    if zero.size:
        raise MeshError(f"mesh file {str(path)!r}: {zero.size} cell(s) have zero area, "
                        f"e.g. cell {int(cell_ids[zero[0]])}")
    fibre = None
    if fibres and all(f is not None for f in fibres):
        fibre = np.concatenate(fibres)
        norm = np.linalg.norm(fibre, axis=1)
        if not np.all(np.isfinite(norm) & (norm > 0)):
            raise MeshError(f"mesh file {str(path)!r}: cell data '{fib_name}' has zero or "
                            "non-finite directions")
        fibre = np.ascontiguousarray(fibre / norm[:, None])
    return Mesh(x=x, conn=conn, original_node_ids=node_ids, original_cell_ids=cell_ids,
                fibre=fibre)

