"""Tests of afpform.model.mesh and afpform.model.selectors against independent facts."""

from __future__ import annotations

import math
import warnings

import meshio
import numpy as np
import pytest
from scipy.integrate import dblquad

from afpform.model.mesh import (
    Mesh,
    MeshError,
    element_areas,
    element_centres,
    element_normals,
    plate_mesh,
    read_mesh,
)
from afpform.model.selectors import (
    SelectionError,
    by_ids,
    elements_in_box,
    elements_on_plane,
    nodes_in_box,
    nodes_on_plane,
    plate_edge_elements,
    plate_edge_nodes,
)

# --------------------------------------------------------------------------- helpers


def shoelace_xy(p):
    """Signed area of a polygon (k, >=2) in the xy plane (positive: counter-clockwise)."""
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def heron(a, b, c):
    la, lb, lc = np.linalg.norm(b - c), np.linalg.norm(a - c), np.linalg.norm(a - b)
    s = 0.5 * (la + lb + lc)
    return math.sqrt(max(s * (s - la) * (s - lb) * (s - lc), 0.0))


def bilinear(p):
    """Position and tangents of the bilinear patch through the 4 nodes p (4, 3), ξ, η in [-1, 1]."""
    def tangents(xi, eta):
        dxi = 0.25 * (-(1 - eta) * p[0] + (1 - eta) * p[1] + (1 + eta) * p[2] - (1 + eta) * p[3])
        deta = 0.25 * (-(1 - xi) * p[0] - (1 + xi) * p[1] + (1 + xi) * p[2] + (1 - xi) * p[3])
        return dxi, deta
    return tangents


def exact_patch_area(p):
    t = bilinear(p)

    def f(eta, xi):
        a, b = t(xi, eta)
        return float(np.linalg.norm(np.cross(a, b)))
    val, _ = dblquad(f, -1, 1, -1, 1, epsabs=1e-11, epsrel=1e-11)
    return val


def vector_area(p):
    t = bilinear(p)
    out = []
    for k in range(3):
        val, _ = dblquad(lambda eta, xi, k=k: float(np.cross(*t(xi, eta))[k]), -1, 1, -1, 1,
                         epsabs=1e-12, epsrel=1e-12)
        out.append(val)
    return np.array(out)


def random_rotation(rng):
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q


def rot_z(deg):
    t = math.radians(deg)
    return np.array([[math.cos(t), -math.sin(t), 0], [math.sin(t), math.cos(t), 0], [0, 0, 1]])


def same_point_sets(a, b, atol=1e-12):
    a = np.asarray(a)
    b = np.asarray(b)
    if a.shape != b.shape:
        return False
    used = np.zeros(len(b), dtype=bool)
    for p in a:
        d = np.linalg.norm(b - p, axis=1)
        d[used] = np.inf
        k = int(np.argmin(d))
        if d[k] > atol:
            return False
        used[k] = True
    return True


# --------------------------------------------------------------------------- plate


def test_plate_counts_numbering_and_coordinates():
    lx, ly, nx, ny = 4.0, 1.5, 4, 3
    m = plate_mesh((lx, ly), elements=(nx, ny))
    assert m.x.shape == ((nx + 1) * (ny + 1), 3) and m.conn.shape == (nx * ny, 4)
    assert m.x.dtype == np.float64 and m.conn.dtype == np.int64
    assert m.x.flags.c_contiguous and m.conn.flags.c_contiguous
    for j in range(ny + 1):
        for i in range(nx + 1):
            assert np.allclose(m.x[j * (nx + 1) + i], [i * lx / nx, j * ly / ny, 0.0])
    assert m.conn[0].tolist() == [0, 1, nx + 2, nx + 1]
    assert np.array_equal(m.original_node_ids, np.arange(1, m.n_nodes + 1))
    assert np.array_equal(m.original_cell_ids, np.arange(1, m.n_elements + 1))
    assert m.plate.size == (lx, ly) and m.plate.elements == (nx, ny)
    assert not m.is_triangle.any()


@pytest.mark.parametrize("rotation", [0.0, 30.0, 90.0, -135.0])
def test_plate_area_normals_and_counter_clockwise(rotation):
    lx, ly = 3.0, 2.0
    m = plate_mesh((lx, ly), elements=(6, 5), origin=(1.0, -2.0, 0.5), rotation_deg=rotation)
    area = element_areas(m.x, m.conn)
    assert area.sum() == pytest.approx(lx * ly, rel=1e-13)
    assert np.allclose(area, lx * ly / 30, rtol=1e-12)
    assert np.allclose(element_normals(m.x, m.conn), [0, 0, 1], atol=1e-14)
    for e in m.conn:               # independent of d13 x d24: shoelace in the xy plane
        assert shoelace_xy(m.x[e]) == pytest.approx(lx * ly / 30, rel=1e-12)
    assert np.allclose(m.x[:, 2], 0.5)


def test_plate_rotation_rotates_edges_about_origin():
    lx, ly, nx, ny = 4.0, 2.0, 8, 4
    o = np.array([1.0, 2.0, 3.0])
    m = plate_mesh((lx, ly), elements=(nx, ny), origin=o, rotation_deg=30.0)
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    ex, ey = np.array([c, s, 0.0]), np.array([-s, c, 0.0])      # by hand
    u = np.linspace(0, lx, nx + 1)
    v = np.linspace(0, ly, ny + 1)
    expected = {
        "xmin": o + v[:, None] * ey,
        "xmax": o + lx * ex + v[:, None] * ey,
        "ymin": o + u[:, None] * ex,
        "ymax": o + ly * ey + u[:, None] * ex,
    }
    for which, pts in expected.items():
        sel = plate_edge_nodes(m, which)
        assert same_point_sets(m.x[sel], pts, atol=1e-12), which
    # the corners of the rotated rectangle
    corners = [o, o + lx * ex, o + lx * ex + ly * ey, o + ly * ey]
    idx = [0, nx, (nx + 1) * (ny + 1) - 1, (nx + 1) * ny]
    assert np.allclose(m.x[idx], corners, atol=1e-12)


def test_plate_rotation_90_is_exact():
    m = plate_mesh((2.0, 1.0), elements=(2, 1), rotation_deg=90.0)
    assert set(np.round(m.x[:, 0], 15)) == {0.0, -1.0}
    assert np.array_equal(np.unique(m.x[:, 1]), [0.0, 1.0, 2.0])


@pytest.mark.parametrize("size,h,counts", [
    ((10.0, 3.0), 4.0, (3, 1)),      # 2.5 rounds up, 0.75 -> 1
    ((10.0, 10.0), 3.0, (3, 3)),     # 3.33
    ((10.0, 10.0), 100.0, (1, 1)),   # never below 1
    ((0.25, 0.3), 0.1, (3, 3)),      # 2.4999999999999996 is a half: up, like 25/10; 2.9999999999999996
    ((7.0, 2.0), 2.0, (4, 1)),       # 3.5 up, 1
    ((6.4, 1.0), 1.0, (6, 1)),
])
def test_plate_element_size_rounding(size, h, counts):
    m = plate_mesh(size, element_size=h)
    assert m.plate.elements == counts
    assert m.n_elements == counts[0] * counts[1]
    assert element_areas(m.x, m.conn).sum() == pytest.approx(size[0] * size[1])


@pytest.mark.parametrize("kwargs", [
    {"size": (1.0, 1.0)},
    {"size": (1.0, 1.0), "elements": (2, 2), "element_size": 0.5},
    {"size": (1.0, 1.0), "elements": (0, 2)},
    {"size": (1.0, 1.0), "elements": (2.5, 2)},
    {"size": (-1.0, 1.0), "elements": (2, 2)},
    {"size": (1.0, 1.0), "element_size": 0.0},
    {"size": (1.0, 1.0), "elements": (2, 2), "origin": (0.0, 1.0)},
])
def test_plate_rejects_bad_arguments(kwargs):
    with pytest.raises(MeshError):
        plate_mesh(**kwargs)


# --------------------------------------------------------------------------- Mesh validation


def _square():
    x = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0]], dtype=np.float64)
    conn = np.array([[0, 1, 2, 3], [1, 4, 2, 2]], dtype=np.int64)
    return x, conn


def test_mesh_accepts_quads_and_triangles():
    x, conn = _square()
    m = Mesh(x, conn)
    assert m.is_triangle.tolist() == [False, True]
    assert np.array_equal(m.original_node_ids, [1, 2, 3, 4, 5])


@pytest.mark.parametrize("change,words", [
    (lambda x, c: (x.astype(np.float32), c), ["Mesh.x", "node coordinates", "dtype float32"]),
    (lambda x, c: (x[:, :2].copy(), c), ["Mesh.x", "shape (5, 2)"]),
    (lambda x, c: (np.asfortranarray(x), c), ["Mesh.x", "C-contiguous"]),
    (lambda x, c: (x.tolist(), c), ["Mesh.x", "list"]),
    (lambda x, c: (x, c.astype(np.int32)), ["Mesh.conn", "element connectivity", "int32"]),
    (lambda x, c: (x, c[:, :3].copy()), ["Mesh.conn", "element connectivity", "has shape (2, 3)"]),
    (lambda x, c: (x, np.asfortranarray(c)), ["Mesh.conn", "C-contiguous"]),
    (lambda x, c: (x, c + 1), ["Mesh.conn", "outside 0..4"]),
    (lambda x, c: (x, np.array([[0, 1, 2, 3], [1, 1, 4, 2]], dtype=np.int64)), ["repeats"]),
    (lambda x, c: (x, np.array([[0, 1, 2, 3], [1, 4, 4, 4]], dtype=np.int64)), ["repeats"]),
    (lambda x, c: (x, np.array([[0, 1, 2, 3], [1, 4, 1, 2]], dtype=np.int64)), ["repeats"]),
    (lambda x, c: (x, c[:1].copy()), ["not used by any element"]),
    (lambda x, c: (np.where(x == 2, np.nan, x), c), ["non-finite"]),
])
def test_mesh_validation_messages(change, words):
    x, conn = change(*_square())
    with pytest.raises(MeshError) as info:
        Mesh(x, conn)
    for w in words:
        assert w in str(info.value)


def test_mesh_validates_original_ids():
    x, conn = _square()
    with pytest.raises(MeshError, match="original_node_ids"):
        Mesh(x, conn, original_node_ids=np.array([1, 2, 3], dtype=np.int64))
    with pytest.raises(MeshError, match="repeated"):
        Mesh(x, conn, original_cell_ids=np.array([4, 4], dtype=np.int64))
    m = Mesh(x, conn, original_cell_ids=np.array([10, 4], dtype=np.int64))
    assert m.original_cell_ids.tolist() == [10, 4]


# --------------------------------------------------------------------------- geometry


def test_flat_quad_area_equals_bilinear_surface_integral():
    rng = np.random.default_rng(1)
    for _ in range(4):
        ang = np.sort(rng.uniform(0, 2 * np.pi, 4))
        while np.min(np.diff(np.r_[ang, ang[0] + 2 * np.pi])) < 0.4:
            ang = np.sort(rng.uniform(0, 2 * np.pi, 4))
        r = rng.uniform(0.5, 2.0)
        flat = np.stack([r * np.cos(ang), 1.3 * r * np.sin(ang), np.zeros(4)], axis=1)  # convex
        p = flat @ random_rotation(rng).T + rng.normal(size=3)
        x = np.ascontiguousarray(p)
        conn = np.array([[0, 1, 2, 3]], dtype=np.int64)
        exact = exact_patch_area(p)
        assert element_areas(x, conn)[0] == pytest.approx(exact, rel=1e-9)
        assert exact == pytest.approx(abs(shoelace_xy(flat)), rel=1e-9)


def test_warped_quad_area_is_the_projected_area():
    p = np.array([[0, 0, 0], [2, 0, 0.5], [2.2, 1.5, -0.2], [0, 1, 0.7]], dtype=np.float64)
    conn = np.array([[0, 1, 2, 3]], dtype=np.int64)
    a = element_areas(p, conn)[0]
    n = element_normals(p, conn)[0]
    # the vector area of the bilinear patch is 0.5 d13 x d24: its length is our area and
    # its direction our normal
    va = vector_area(p)
    assert np.linalg.norm(va) == pytest.approx(a, rel=1e-9)
    assert np.allclose(va / np.linalg.norm(va), n, atol=1e-9)
    # = area of the quad projected on the plane normal to n (shoelace in that plane)
    e1 = np.cross(n, [1.0, 0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    proj = np.stack([p @ e1, p @ e2], axis=1)
    assert abs(shoelace_xy(proj)) == pytest.approx(a, rel=1e-12)
    # and smaller than the true area of the warped surface
    exact = exact_patch_area(p)
    assert a < exact
    assert exact - a > 1e-3 * exact


def test_triangles_centres_and_normals():
    rng = np.random.default_rng(2)
    x = np.ascontiguousarray(rng.normal(size=(7, 3)))
    conn = np.array([[0, 1, 2, 2], [3, 4, 5, 6], [6, 1, 4, 4]], dtype=np.int64)
    area = element_areas(x, conn)
    normal = element_normals(x, conn)
    centre = element_centres(x, conn)
    for k, e in enumerate(conn):
        nodes = list(dict.fromkeys(e.tolist()))
        assert np.allclose(centre[k], x[nodes].mean(axis=0))
        if len(nodes) == 3:
            a, b, c = x[nodes]
            assert area[k] == pytest.approx(heron(a, b, c), rel=1e-10)
            nt = np.cross(b - a, c - a)
            assert np.allclose(normal[k], nt / np.linalg.norm(nt))
    assert np.allclose(np.linalg.norm(normal, axis=1), 1.0)


def test_zero_area_normal_raises():
    x = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0]], dtype=np.float64)
    with pytest.raises(MeshError, match="zero area"):
        element_normals(x, np.array([[0, 1, 2, 2]], dtype=np.int64))


# --------------------------------------------------------------------------- read_mesh

# 7 points; point 3 is used by no surface cell (only by a vertex cell in some files or by none)
PTS = np.array([
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.3],
    [2.0, 0.0, 0.6],
    [5.0, 5.0, 5.0],     # unused
    [0.0, 1.0, 0.2],
    [1.0, 1.0, 0.5],
    [2.0, 1.0, 0.8],
])
QUAD = np.array([[0, 1, 5, 4]])
TRIS = np.array([[1, 2, 6], [1, 6, 5]])
LINE = np.array([[0, 4]])
VERT = np.array([[3]])
SURFACE = [[0, 1, 5, 4], [1, 2, 6, 6], [1, 6, 5, 5]]     # the quad, the triangles as [a, b, c, c]
EXPECTED_XYZ = np.array([PTS[e] for e in SURFACE])          # (3, 4, 3)

GMSH41 = """$MeshFormat
4.1 0 8
$EndMeshFormat
$Entities
1 1 1 0
1 5 5 5 0
1 0 0 0 0 1 0.2 0 0
1 0 0 0 2 1 0.8 0 0
$EndEntities
$Nodes
3 7 1 7
0 1 0 1
4
5 5 5
1 1 0 2
1
5
0 0 0
0 1 0.2
2 1 0 4
2
3
6
7
1 0 0.3
2 0 0.6
1 1 0.5
2 1 0.8
$EndNodes
$Elements
3 5 1 5
1 1 1 1
1 1 5
2 1 3 1
2 1 2 6 5
2 1 2 2
3 2 3 7
4 2 7 6
$EndElements
"""
# meshio orders the nodes of a gmsh 4.1 file as the node blocks come: 4 1 5 2 3 6 7
GMSH41_ORDER = [3, 0, 4, 1, 2, 5, 6]


def _write(tmp_path, kind):
    path = tmp_path / f"m_{kind}"
    all_cells = [("line", LINE), ("quad", QUAD), ("triangle", TRIS), ("vertex", VERT)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if kind == "vtu":
            path = path.with_suffix(".vtu")
            meshio.write(path, meshio.Mesh(PTS, all_cells))
        elif kind == "vtk":
            path = path.with_suffix(".vtk")
            meshio.write(path, meshio.Mesh(PTS, all_cells))
        elif kind == "gmsh22":
            path = path.with_suffix(".msh")
            meshio.write(path, meshio.Mesh(PTS, all_cells), file_format="gmsh22", binary=False)
        elif kind == "gmsh22-binary":
            path = path.with_suffix(".msh")
            meshio.write(path, meshio.Mesh(PTS, all_cells), file_format="gmsh22", binary=True)
        elif kind == "gmsh41":   # meshio's gmsh 4.1 writer cannot write mixed cells: by hand
            path = path.with_suffix(".msh")
            path.write_text(GMSH41)
        elif kind == "abaqus":   # meshio's Abaqus writer has no vertex cells
            path = path.with_suffix(".inp")
            meshio.write(path, meshio.Mesh(PTS, all_cells[:3]))
        elif kind == "obj":      # only triangles and quads in .obj
            path = path.with_suffix(".obj")
            meshio.write(path, meshio.Mesh(PTS, all_cells[1:3]))
        elif kind == "stl":      # triangles only; STL has no shared nodes
            path = path.with_suffix(".stl")
            meshio.write(path, meshio.Mesh(PTS, [("triangle", TRIS)]))
        elif kind == "nastran":
            path = path.with_suffix(".nas")
            meshio.write(path, meshio.Mesh(PTS, all_cells))
        elif kind == "ply":
            path = path.with_suffix(".ply")
            meshio.write(path, meshio.Mesh(PTS, all_cells[1:3]))
        else:
            raise AssertionError(kind)
    return path


# kind -> (surface elements expected (indices into SURFACE), original cell ids, node ids)
CASES = {
    "vtu": ([0, 1, 2], [2, 3, 4], [1, 2, 3, 5, 6, 7]),
    "vtk": ([0, 1, 2], [2, 3, 4], [1, 2, 3, 5, 6, 7]),
    "gmsh22": ([0, 1, 2], [2, 3, 4], [1, 2, 3, 5, 6, 7]),
    "gmsh22-binary": ([0, 1, 2], [2, 3, 4], [1, 2, 3, 5, 6, 7]),
    "gmsh41": ([0, 1, 2], [2, 3, 4], [2, 3, 4, 5, 6, 7]),
    "abaqus": ([0, 1, 2], [2, 3, 4], [1, 2, 3, 5, 6, 7]),
    "obj": ([0, 1, 2], [1, 2, 3], [1, 2, 3, 5, 6, 7]),
    "stl": ([1, 2], [1, 2], None),
    "nastran": ([0, 1, 2], [2, 3, 4], [1, 2, 3, 5, 6, 7]),
    "ply": ([0, 1, 2], [1, 2, 3], [1, 2, 3, 5, 6, 7]),
}


@pytest.mark.parametrize("kind", list(CASES))
def test_read_mesh_formats(tmp_path, kind):
    path = _write(tmp_path, kind)
    m = read_mesh(path)
    which, cell_ids, node_ids = CASES[kind]
    expected = EXPECTED_XYZ[which]
    atol = 1e-6 if kind == "stl" else 1e-12          # STL stores float32
    assert m.conn.shape == (len(which), 4)
    # element by element, node by node: same coordinates, same order (orientation kept)
    assert np.allclose(m.x[m.conn], expected, atol=atol)
    # triangles as degenerate quads, the quad not
    assert (m.conn[:, 3] == m.conn[:, 2]).tolist() == [k != 0 for k in which]
    # the unused point is gone, no node was merged or lost
    assert not np.any(np.all(np.isclose(m.x, PTS[3]), axis=1))
    n_used = len({i for k in which for i in SURFACE[k]})
    assert m.n_nodes == n_used
    ref_area = np.array([
        np.linalg.norm(np.cross(PTS[5] - PTS[0], PTS[4] - PTS[1])) / 2,
        heron(*PTS[TRIS[0]]),
        heron(*PTS[TRIS[1]]),
    ])[which]
    assert np.allclose(element_areas(m.x, m.conn), ref_area, rtol=1e-6)
    assert m.original_cell_ids.tolist() == cell_ids
    if node_ids is not None:
        assert m.original_node_ids.tolist() == node_ids
    if kind == "gmsh41":   # positions in meshio's node order, not the file's node tags
        assert np.allclose(PTS[GMSH41_ORDER][m.original_node_ids - 1], m.x)
    assert m.plate is None


def test_read_mesh_scale_translate_and_ids_selection(tmp_path):
    path = _write(tmp_path, "vtu")
    m = read_mesh(path, scale=1000.0, translate=(1.0, 2.0, 3.0))
    assert np.allclose(m.x[m.conn], EXPECTED_XYZ * 1000.0 + [1.0, 2.0, 3.0])
    # node 5 of the file (0-based point 4) and element 3 of the file (the first triangle)
    assert np.allclose(m.x[by_ids([5], m.original_node_ids)], PTS[4] * 1000 + [1, 2, 3])
    assert by_ids([3], m.original_cell_ids, what="element").tolist() == [1]
    with pytest.raises(SelectionError, match="4"):
        by_ids([4], m.original_node_ids)       # the unused point was removed


def test_read_mesh_higher_order_cells_reduce_to_corners(tmp_path):
    pts = np.array([[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0],            # quad corners
                    [1, 0, 0], [2, 1, 0], [1, 2, 0], [0, 1, 0], [1, 1, 0],  # mid-sides, centre
                    [3, 0, 0], [2.5, 0, 0], [2.5, 1, 0]], dtype=float)      # triangle6
    cells = [("quad9", np.array([[0, 1, 2, 3, 4, 5, 6, 7, 8]])),
             ("triangle6", np.array([[1, 9, 2, 10, 11, 5]]))]
    path = tmp_path / "ho.vtu"
    meshio.write(path, meshio.Mesh(pts, cells))
    m = read_mesh(path)
    assert np.allclose(m.x[m.conn], pts[[[0, 1, 2, 3], [1, 9, 2, 2]]])
    assert m.n_nodes == 5
    assert np.allclose(element_areas(m.x, m.conn), [4.0, 1.0])
    path8 = tmp_path / "ho8.vtu"
    meshio.write(path8, meshio.Mesh(pts[:8], [("quad8", np.array([[0, 1, 2, 3, 4, 5, 6, 7]]))]))
    assert read_mesh(path8).n_nodes == 4


def test_read_mesh_collapsed_quads_become_triangles(tmp_path):
    pts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], dtype=float)
    quads = np.array([[0, 0, 1, 2], [3, 2, 1, 3], [1, 3, 3, 2], [2, 2, 1, 0]])
    path = tmp_path / "collapsed.vtu"
    meshio.write(path, meshio.Mesh(pts, [("quad", quads)]))
    m = read_mesh(path)
    assert np.all(m.conn[:, 3] == m.conn[:, 2])
    assert np.allclose(element_areas(m.x, m.conn), 0.5)
    # orientation kept: the normal the collapsed quad's own diagonals give (by hand: + + + -)
    assert np.allclose(element_normals(m.x, m.conn)[:, 2], [1, 1, 1, -1])
    for k, q in enumerate(quads):   # the same triangle, its nodes cyclically shifted
        cyc = [int(q[i]) for i in range(4) if q[i] != q[(i + 1) % 4]]
        got = (m.original_node_ids[m.conn[k, :3]] - 1).tolist()
        assert got in [cyc[r:] + cyc[:r] for r in range(3)]


def test_read_mesh_tetra_only_names_cell_types(tmp_path):
    pts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    path = tmp_path / "tet.vtu"
    meshio.write(path, meshio.Mesh(pts, [("tetra", np.array([[0, 1, 2, 3]])),
                                         ("line", np.array([[0, 1]]))]))
    with pytest.raises(MeshError) as info:
        read_mesh(path)
    msg = str(info.value)
    assert "no surface cells" in msg and "1 tetra" in msg and "1 line" in msg


def test_read_mesh_ignores_volume_cells_next_to_surface_cells(tmp_path):
    pts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    path = tmp_path / "tet_tri.vtu"
    meshio.write(path, meshio.Mesh(pts, [("tetra", np.array([[0, 1, 2, 3]])),
                                         ("triangle", np.array([[0, 2, 1]]))]))
    with pytest.warns(UserWarning, match="tetra"):
        m = read_mesh(path)
    assert m.n_elements == 1 and m.n_nodes == 3 and m.original_cell_ids.tolist() == [2]


def test_read_mesh_polygons_are_refused(tmp_path):
    path = tmp_path / "poly.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nf 1 2 3 4 5\nf 1 2 4\n")
    with pytest.raises(MeshError, match="polygon"):
        read_mesh(path)


@pytest.mark.parametrize("name,content", [
    ("garbage.vtu", b"this is not a mesh\x00\x01\x02"),
    ("garbage.msh", b"this is not a mesh\x00\x01\x02"),
    ("garbage.stl", b"this is not a mesh\nat all\n"),
    ("garbage.inp", b"*HEADING\nnothing here\n"),
    ("garbage.xyz", b"1 2 3\n"),
    ("empty.vtu", b""),
])
def test_read_mesh_unreadable_files_raise_mesh_error(tmp_path, name, content):
    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(MeshError) as info:   # and no SystemExit from meshio.read
        read_mesh(path)
    assert name in str(info.value)


def test_read_mesh_missing_file_and_bad_scale(tmp_path):
    with pytest.raises(MeshError, match="does not exist"):
        read_mesh(tmp_path / "nope.vtu")
    path = _write(tmp_path, "vtu")
    with pytest.raises(MeshError, match="scale"):
        read_mesh(path, scale=0.0)
    with pytest.raises(MeshError, match="translate"):
        read_mesh(path, translate=(1.0, 2.0))


def test_read_mesh_abaqus_several_node_blocks_explains(tmp_path):
    path = tmp_path / "multi.inp"
    path.write_text("*NODE\n1, 0, 0, 0\n2, 1, 0, 0\n*NODE\n3, 1, 1, 0\n4, 0, 1, 0\n"
                    "*ELEMENT, TYPE=S4R\n1, 1, 2, 3, 4\n")
    with pytest.raises(MeshError, match=r"\*NODE"):
        read_mesh(path)


def test_read_mesh_abaqus_shell_types_and_labels(tmp_path):
    path = tmp_path / "labels.inp"
    path.write_text("*NODE\n10, 0, 0, 0\n20, 1, 0, 0\n30, 1, 1, 0\n40, 0, 1, 0\n"
                    "*ELEMENT, TYPE=S3\n7, 10, 20, 30\n*ELEMENT, TYPE=S4R\n5, 10, 20, 30, 40\n")
    m = read_mesh(path)
    assert m.conn.tolist() == [[0, 1, 2, 2], [0, 1, 2, 3]]
    # meshio does not keep Abaqus labels: the ids are positions in the file
    assert m.original_node_ids.tolist() == [1, 2, 3, 4]
    assert m.original_cell_ids.tolist() == [1, 2]


# --------------------------------------------------------------------------- selectors


@pytest.fixture
def cloud():
    return np.random.default_rng(7).uniform(-1.0, 2.0, size=(300, 3))


def test_nodes_in_box_matches_loop(cloud):
    lo, hi = np.array([0.0, -0.5, 0.2]), np.array([1.0, 1.5, 1.1])
    expect = [i for i, p in enumerate(cloud)
              if all(lo[k] <= p[k] <= hi[k] for k in range(3))]
    got = nodes_in_box(cloud, lo, hi)
    assert got.dtype == np.int64 and got.tolist() == expect


def test_nodes_on_plane_matches_loop(cloud):
    point, normal, tol = np.array([0.5, 0.5, 0.5]), np.array([1.0, 2.0, -0.5]), 0.1
    nn = normal / math.sqrt(sum(c * c for c in normal))
    expect = [i for i, p in enumerate(cloud)
              if abs(sum((p[k] - point[k]) * nn[k] for k in range(3))) <= tol]
    assert len(expect) > 0
    got = nodes_on_plane(cloud, point, normal, tol)
    assert got.dtype == np.int64 and got.tolist() == expect


def _random_mesh():
    rng = np.random.default_rng(3)
    m = plate_mesh((3.0, 2.0), elements=(9, 6), rotation_deg=20.0)
    x = np.ascontiguousarray(m.x + rng.normal(scale=0.05, size=m.x.shape))
    conn = m.conn.copy()
    conn[1::5, 3] = conn[1::5, 2]        # some triangles (no corner node left free)
    return Mesh(x, conn)


def _loop_centres(x, conn):
    out = []
    for e in conn:
        nodes = list(dict.fromkeys(e.tolist()))
        out.append([sum(x[n][k] for n in nodes) / len(nodes) for k in range(3)])
    return out


def test_elements_in_box_and_on_plane_match_loops():
    m = _random_mesh()
    centres = _loop_centres(m.x, m.conn)
    lo, hi = [0.5, 0.2, -0.05], [2.0, 1.5, 0.05]
    expect = [i for i, c in enumerate(centres) if all(lo[k] <= c[k] <= hi[k] for k in range(3))]
    assert 0 < len(expect) < m.n_elements
    assert elements_in_box(m.x, m.conn, lo, hi).tolist() == expect
    point, normal, tol = [1.0, 1.0, 0.0], [1.0, -1.0, 0.0], 0.2
    expect = [i for i, c in enumerate(centres)
              if abs((c[0] - 1.0) - (c[1] - 1.0)) / math.sqrt(2) <= tol]
    assert 0 < len(expect) < m.n_elements
    got = elements_on_plane(m.x, m.conn, point, normal, tol)
    assert got.dtype == np.int64 and got.tolist() == expect


@pytest.mark.parametrize("which", ["xmin", "xmax", "ymin", "ymax"])
def test_plate_edges_match_loops(which):
    lx, ly, nx, ny = 5.0, 2.0, 5, 4
    m = plate_mesh((lx, ly), elements=(nx, ny), origin=(3.0, -1.0, 2.0), rotation_deg=-40.0)
    nodes = []
    for j in range(ny + 1):
        for i in range(nx + 1):
            on = {"xmin": i == 0, "xmax": i == nx, "ymin": j == 0, "ymax": j == ny}[which]
            if on:
                nodes.append(j * (nx + 1) + i)
    got = plate_edge_nodes(m, which)
    assert got.dtype == np.int64 and got.tolist() == sorted(nodes)
    elems = [k for k, e in enumerate(m.conn) if any(n in nodes for n in e)]
    assert plate_edge_elements(m, which).tolist() == elems
    assert len(elems) == (ny if which[0] == "x" else nx)


def test_plate_edge_needs_plate_and_known_edge():
    x, conn = _square()
    with pytest.raises(SelectionError, match="plate"):
        plate_edge_nodes(Mesh(x, conn), "xmin")
    with pytest.raises(SelectionError, match="plate"):
        plate_edge_elements(None, "xmin")
    with pytest.raises(SelectionError, match="xmin"):
        plate_edge_nodes(plate_mesh((1, 1), elements=(1, 1)), "left")


def test_by_ids_matches_loop():
    rng = np.random.default_rng(5)
    orig = rng.permutation(np.r_[1:40, 55:90, 200:230]).astype(np.int64)
    want = [int(v) for v in rng.choice(orig, 25)] + [int(orig[0])]
    expect = sorted({i for i, v in enumerate(orig) for w in want if v == w})
    got = by_ids(want, orig)
    assert got.dtype == np.int64 and got.tolist() == expect
    assert by_ids(np.array(want, dtype=float), orig).tolist() == expect


def test_by_ids_unknown_lists_at_most_ten():
    orig = np.arange(1, 21, dtype=np.int64)
    unknown = list(range(100, 115))
    with pytest.raises(SelectionError) as info:
        by_ids([3] + unknown, orig)
    msg = str(info.value)
    assert "15 unknown" in msg and "100, 101" in msg and "109" in msg
    assert "110" not in msg and "5 more" in msg and "1 to 20" in msg
    with pytest.raises(SelectionError):
        by_ids([], orig)
    with pytest.raises(SelectionError, match="integer"):
        by_ids([1.5], orig)


def test_empty_selections_explain_bounding_box_and_nearest():
    m = plate_mesh((2.0, 1.0), elements=(4, 2))
    with pytest.raises(SelectionError) as info:
        nodes_in_box(m.x, [3.0, -1.0, -1.0], [4.0, 2.0, 1.0])
    msg = str(info.value)
    assert "min [0, 0, 0] max [2, 1, 0]" in msg            # the model's bounding box
    assert "3 nodes come within 1 of the box" in msg          # the x = 2 column, 1 away
    with pytest.raises(SelectionError) as info:
        nodes_on_plane(m.x, [0.0, 0.0, 0.5], [0.0, 0.0, 1.0], 1e-3)
    msg = str(info.value)
    assert "min [0, 0, 0] max [2, 1, 0]" in msg and "15 nodes come within 0.5" in msg
    with pytest.raises(SelectionError) as info:
        elements_in_box(m.x, m.conn, [0.0, 0.0, 0.1], [2.0, 1.0, 1.0])
    msg = str(info.value)
    assert "min [0.25, 0.25, 0] max [1.75, 0.75, 0]" in msg and "8 element centres" in msg
    with pytest.raises(SelectionError) as info:
        elements_on_plane(m.x, m.conn, [0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 0.1)
    assert "2 element centres come within 0.25" in str(info.value)
    assert nodes_in_box(m.x, [5, 5, 5], [6, 6, 6], allow_empty=True).size == 0
    with pytest.raises(SelectionError, match="must not exceed"):
        nodes_in_box(m.x, [1, 0, 0], [0, 1, 1])
    with pytest.raises(SelectionError, match="zero vector"):
        nodes_on_plane(m.x, [0, 0, 0], [0, 0, 0], 0.1)


def test_boundary_selector_finds_the_free_edge():
    from afpform.model.selectors import SelectionError, boundary_elements, boundary_nodes
    m = plate_mesh((4.0, 3.0), elements=(4, 3))
    nodes = boundary_nodes(m.conn)
    x = m.x[nodes]
    on_edge = (np.isclose(x[:, 0], 0) | np.isclose(x[:, 0], 4) | np.isclose(x[:, 1], 0)
               | np.isclose(x[:, 1], 3))
    assert len(nodes) == 2 * (5 + 4) - 4 and on_edge.all()
    assert len(boundary_elements(m.conn)) == 12 - 2          # all but the two inner ones
    from afpform.model.mesh import sphere_mesh
    with pytest.raises(SelectionError, match="no free boundary"):
        boundary_nodes(sphere_mesh(1.0, 2).conn)
