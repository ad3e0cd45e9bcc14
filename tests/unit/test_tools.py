"""Tests of afpform.model.tools (rigid-tool surfaces) against independent facts.

Areas are compared with closed forms (rectangle, 2 pi R² cap, annulus,
R theta L, Pappus' theorem for the die fillet and the flange tool) or with a
scipy quadrature of sqrt(1 + z_x² + z_y²) (double sine); nodes are checked
against the analytic surfaces written out again here, normals against the
analytic normals, and the topology (Euler characteristic, boundary edges,
consistent orientation, welded seams) against what the surface must be.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from scipy.integrate import dblquad
from scipy.optimize import minimize
from scipy.spatial import cKDTree

from afpform.model.mesh import Mesh, MeshError
from afpform.model.tools import (
    annular_blankholder,
    curved_flange_tool,
    cylinder_segment,
    die,
    double_sine,
    double_sine_blankholder,
    double_sine_die,
    hemisphere_punch,
    node_normals,
    offset,
    rectangle,
)

INCH = 25.4
LAM = 2.0 * math.pi * INCH          # the brief's double sine wavelength (2 pi inch)
AMP = 0.5 * INCH                    # and amplitude (1/2 inch)

# --------------------------------------------------------------------------- helpers


def edge_lengths(m: Mesh) -> np.ndarray:
    x, c = m.x, m.conn
    e = np.concatenate([np.linalg.norm(x[c[:, (k + 1) % 4]] - x[c[:, k]], axis=1)
                        for k in range(4)])
    return e[e > 0]


def topology(m: Mesh):
    """(euler characteristic, number of boundary edges, orientation consistent)."""
    c = m.conn
    tri = m.is_triangle
    a = np.concatenate([c[:, 0], c[:, 1], c[:, 2], c[~tri, 3]])
    b = np.concatenate([c[:, 1], c[:, 2], np.where(tri, c[:, 0], c[:, 3]), c[~tri, 0]])
    directed = a * m.n_nodes + b
    consistent = np.unique(directed).size == directed.size     # no directed edge twice
    und = np.minimum(a, b) * m.n_nodes + np.maximum(a, b)
    u, counts = np.unique(und, return_counts=True)
    assert counts.max() <= 2, "an edge shared by more than two elements"
    euler = m.n_nodes - u.size + m.n_elements
    return euler, int(np.sum(counts == 1)), consistent


def check_common(m: Mesh, h: float, euler: int | None = None):
    """Properties every tool mesh has: quads only, sizes, welded, oriented."""
    assert isinstance(m, Mesh)
    assert not m.is_triangle.any()
    assert m.areas().min() >= 1e-3 * h * h
    assert edge_lengths(m).max() < 2.0 * h
    assert len(cKDTree(m.x).query_pairs(1e-6 * h)) == 0, "coincident (unwelded) nodes"
    e, _, consistent = topology(m)
    assert consistent, "neighbouring elements with opposite orientation"
    if euler is not None:
        assert e == euler


def rel_err(a, b):
    return abs(a - b) / abs(b)


def check_convergence(build, exact, h, tol=0.01):
    """Area within tol at h and the error falling by at least half at h/2."""
    e1 = rel_err(build(h).areas().sum(), exact)
    e2 = rel_err(build(h / 2).areas().sum(), exact)
    assert e1 < tol, (e1, exact)
    assert e2 < 0.5 * e1 or e2 < 1e-12, (e1, e2)
    return e1, e2


def check_scaling(build, h):
    n1, n2 = build(h).n_nodes, build(h / 2).n_nodes
    assert 3.3 < n2 / n1 < 4.7, (n1, n2)


def ds_height(x, y, A, lam, form, peak=False):
    """The double sine written out again: value and gradient."""
    k = 2.0 * np.pi / lam
    if peak:
        fx, fy, dfx, dfy = np.cos(k * x), np.cos(k * y), -k * np.sin(k * x), -k * np.sin(k * y)
    else:
        fx, fy, dfx, dfy = np.sin(k * x), np.sin(k * y), k * np.cos(k * x), k * np.cos(k * y)
    if form == "sum":
        return A * (fx + fy), A * dfx, A * dfy
    return A * fx * fy, A * dfx * fy, A * fx * dfy


def ds_area(A, lam, size, form):
    def integrand(y, x):
        _, zx, zy = ds_height(x, y, A, lam, form)
        return math.sqrt(1.0 + zx * zx + zy * zy)
    s = size / 2
    return dblquad(integrand, -s, s, -s, s, epsabs=1e-6, epsrel=1e-9)[0]


# --------------------------------------------------------------------------- rectangle


def test_rectangle_area_normal_and_frame():
    o = np.array([10.0, -5.0, 3.0])
    m = rectangle((300.0, 200.0), 2.0, origin=o)
    check_common(m, 2.0, euler=1)
    assert m.areas().sum() == pytest.approx(60000.0, rel=1e-12)
    assert np.allclose(m.normals(), [0, 0, 1])
    assert np.allclose(m.x.min(0), o - [150, 100, 0]) and np.allclose(m.x.max(0), o + [150, 100, 0])
    assert m.n_elements == 150 * 100
    assert m.plate is not None and np.allclose(m.plate.origin, o - [150, 100, 0])
    for normal in ("-z", "+x", "-y", (1.0, 2.0, 2.0)):
        r = rectangle(50.0, 5.0, origin=o, normal=normal)
        n = {"-z": [0, 0, -1], "+x": [1, 0, 0], "-y": [0, -1, 0]}.get(normal)
        n = np.array(n if n is not None else np.array(normal) / 3.0, dtype=float)
        assert np.all(r.normals() @ n > 1 - 1e-12)
        assert np.abs((r.x - o) @ n).max() < 1e-9                # in the plane through origin
        assert r.areas().sum() == pytest.approx(2500.0, rel=1e-12)
        check_common(r, 5.0, euler=1)
    check_scaling(lambda h: rectangle(100.0, h), 4.0)


def test_bad_arguments_raise():
    with pytest.raises(MeshError):
        rectangle(-1.0, 1.0)
    with pytest.raises(MeshError):
        hemisphere_punch(10.0, 0.0)
    with pytest.raises(MeshError):
        die(60.0, 10.0, 120.0, 2.0)             # the hole does not fit in the square
    with pytest.raises(MeshError):
        cylinder_segment(10.0, 10.0, 400.0, 1.0)
    with pytest.raises(MeshError):
        double_sine(LAM, AMP, 300.0, 2.0, form="cosine")
    with pytest.raises(MeshError):              # offset beyond the radius of curvature folds
        double_sine_die(LAM, AMP, 300.0, 2.0, clearance=60.0)


# --------------------------------------------------------------------------- hemisphere


def test_hemisphere_geometry_normals_and_area():
    R, h = 63.5, 4.0
    o = np.array([1.0, 2.0, 30.0])
    m = hemisphere_punch(R, h, origin=o)
    check_common(m, h, euler=1)
    centre = o - [0, 0, R]
    d = m.x - centre
    rad = np.linalg.norm(d, axis=1)
    assert np.abs(rad - R).max() < 1e-9                        # every node on the sphere
    assert d[:, 2].min() > -1e-9                                # cap above the equator
    assert np.isclose(m.x[:, 2].max(), o[2])                    # the pole is the top node
    assert np.min(np.linalg.norm(m.x - o, axis=1)) < 1e-9       # a node on the pole
    # one boundary loop: the equator
    assert np.abs(d[np.abs(d[:, 2]) < 1e-9, 2]).max() < 1e-9
    # outward normals
    c = m.centres() - centre
    nref = c / np.linalg.norm(c, axis=1)[:, None]
    assert np.all(np.sum(m.normals() * nref, axis=1) > 0.95)
    # element centres lie inside the sphere by about d²/(8R) (d: diagonal)
    x, cn = m.x, m.conn
    d13 = np.linalg.norm(x[cn[:, 2]] - x[cn[:, 0]], axis=1)
    d24 = np.linalg.norm(x[cn[:, 3]] - x[cn[:, 1]], axis=1)
    dev = R - np.linalg.norm(c, axis=1)
    assert dev.min() > 0
    assert np.all(dev <= 1.2 * (d13 ** 2 + d24 ** 2) / (16 * R))
    assert dev.max() < h * h / (2 * R)
    # mirror symmetry about the xz and yz planes (grid lines along x and y)
    tree = cKDTree(d)
    for image in (d * [-1, 1, 1], d * [1, -1, 1], d[:, [1, 0, 2]]):   # and x <-> y
        dist, _ = tree.query(image)
        assert dist.max() < 1e-9
    check_convergence(lambda hh: hemisphere_punch(R, hh), 2 * math.pi * R * R, h)
    check_scaling(lambda hh: hemisphere_punch(R, hh), h)


def test_hemisphere_skirt_and_down():
    R, h, sk = 50.0, 3.0, 20.0
    m = hemisphere_punch(R, h, skirt=sk)
    check_common(m, h, euler=1)
    centre = np.array([0.0, 0.0, -R])
    d = m.x - centre
    on_skirt = d[:, 2] < -1e-9
    assert on_skirt.any()
    assert np.abs(np.hypot(d[on_skirt, 0], d[on_skirt, 1]) - R).max() < 1e-9
    assert np.abs(np.linalg.norm(d[~on_skirt], axis=1) - R).max() < 1e-9
    assert np.isclose(d[:, 2].min(), -sk)
    # outward normals on the skirt are radial
    c = m.centres() - centre
    low = c[:, 2] < 0
    nr = c[low] * [1, 1, 0]
    nr /= np.linalg.norm(nr, axis=1)[:, None]
    assert np.all(np.sum(m.normals()[low] * nr, axis=1) > 0.95)
    exact = 2 * math.pi * R * R + 2 * math.pi * R * sk
    assert rel_err(m.areas().sum(), exact) < 0.01

    dn = hemisphere_punch(R, h, origin=(0, 0, 5.0), direction="down")
    check_common(dn, h, euler=1)
    cdn = np.array([0.0, 0.0, 5.0 + R])
    assert np.abs(np.linalg.norm(dn.x - cdn, axis=1) - R).max() < 1e-9
    assert np.isclose(dn.x[:, 2].min(), 5.0) and dn.x[:, 2].max() <= 5.0 + R + 1e-9
    cc = dn.centres() - cdn
    assert np.all(np.sum(dn.normals() * cc / np.linalg.norm(cc, axis=1)[:, None], axis=1) > 0.95)


def test_hemisphere_brief_size_is_fast():
    hemisphere_punch(63.5, 2.0)                                 # warm-up (imports, caches)
    t = []
    for _ in range(3):
        t0 = time.perf_counter()
        m = hemisphere_punch(63.5, 2.0)
        t.append(time.perf_counter() - t0)
    print(f"\nhemisphere R = 63.5, h = 2: {m.n_nodes} nodes, {m.n_elements} quads, "
          f"built in {1e3 * min(t):.1f} ms (best of 3)")
    assert min(t) < 0.5
    e = edge_lengths(m)
    assert 0.7 * 2.0 < e.mean() < 1.3 * 2.0
    assert rel_err(m.areas().sum(), 2 * math.pi * 63.5 ** 2) < 0.002


# --------------------------------------------------------------------------- die / blankholder


def test_die_geometry_and_pappus_areas():
    rw, rho, L, depth, h = 66.0, 10.0, 300.0, 30.0, 4.0
    o = np.array([0.0, 0.0, -7.0])
    m = die(rw, rho, L, h, origin=o, depth=depth)
    check_common(m, h, euler=0)                                 # an annulus
    rc = rw + rho
    p = m.x - o
    r = np.hypot(p[:, 0], p[:, 1])
    top = np.abs(p[:, 2]) < 1e-9
    wall = p[:, 2] < -rho - 1e-9
    fil = ~top & ~wall
    assert np.all(r[top] >= rc - 1e-9) and np.all(np.abs(p[top, :2]).max(1) <= L / 2 + 1e-9)
    assert np.abs(np.abs(p[top, :2]).max(1) - L / 2).min() < 1e-9
    assert np.abs(r[wall] - rw).max() < 1e-9
    assert np.isclose(p[:, 2].min(), -rho - depth)
    # fillet nodes: on the torus tube around the circle r = rc, z = -rho, in the right quarter
    tube = np.hypot(r[fil] - rc, p[fil, 2] + rho)
    assert np.abs(tube - rho).max() < 1e-9
    assert np.all(r[fil] <= rc + 1e-9) and np.all(p[fil, 2] >= -rho - 1e-9)

    # normals: top +z, fillet away from the tube centre, wall toward the axis
    c = m.centres() - o
    rcn = np.hypot(c[:, 0], c[:, 1])
    er = np.stack([c[:, 0] / rcn, c[:, 1] / rcn, np.zeros_like(rcn)], axis=1)
    ez = np.array([0.0, 0.0, 1.0])
    etop = np.abs(c[:, 2]) < 1e-9
    ewall = c[:, 2] < -rho - 1e-9
    efil = ~etop & ~ewall
    n = m.normals()
    assert np.all(n[etop] @ ez > 0.999)
    assert np.all(np.sum(n[ewall] * -er[ewall], axis=1) > 0.999)
    vr, vz = rcn[efil] - rc, c[efil, 2] + rho
    nf = (vr[:, None] * er[efil] + vz[:, None] * ez) / np.hypot(vr, vz)[:, None]
    assert np.all(np.sum(n[efil] * nf, axis=1) > 0.95)

    # areas: top L² - pi rc², wall 2 pi rw depth, fillet by Pappus
    # (arc length pi rho / 2 times the path 2 pi of its centroid radius rc - 2 rho / pi)
    A = m.areas()
    a_top, a_wall, a_fil = A[etop].sum(), A[ewall].sum(), A[efil].sum()
    pappus = (0.5 * math.pi * rho) * 2 * math.pi * (rc - 2 * rho / math.pi)
    assert rel_err(a_top, L * L - math.pi * rc * rc) < 0.01
    assert rel_err(a_wall, 2 * math.pi * rw * depth) < 0.01
    assert rel_err(a_fil, pappus) < 0.01
    exact = L * L - math.pi * rc * rc + pappus + 2 * math.pi * rw * depth
    check_convergence(lambda hh: die(rw, rho, L, hh, depth=depth), exact, h)
    check_scaling(lambda hh: die(rw, rho, L, hh, depth=depth), h)
    # boundary: the outer square and the lower wall ring
    _, nb, _ = topology(m)
    n_ring = np.sum(np.abs(p[:, 2] + rho + depth) < 1e-9)
    n_sq = np.sum(np.abs(np.abs(p[:, :2]).max(1) - L / 2) < 1e-9)
    assert nb == n_ring + n_sq


def test_die_without_fillet_or_wall():
    m = die(70.0, 0.0, 300.0, 5.0)
    check_common(m, 5.0, euler=0)
    assert np.abs(m.x[:, 2]).max() == 0.0
    assert rel_err(m.areas().sum(), 300.0 ** 2 - math.pi * 70.0 ** 2) < 0.01
    m = die(70.0, 8.0, 300.0, 5.0)                              # fillet, no wall
    check_common(m, 5.0, euler=0)
    assert np.isclose(m.x[:, 2].min(), -8.0)


@pytest.mark.parametrize("r_in, L", [(80.0, 300.0), (10.0, 300.0), (120.0, 260.0)])
def test_annular_blankholder(r_in, L):
    h = 4.0
    o = np.array([5.0, 5.0, 12.0])
    m = annular_blankholder(r_in, L, h, origin=o)
    check_common(m, h, euler=0)
    p = m.x - o
    assert np.abs(p[:, 2]).max() == 0.0
    r = np.hypot(p[:, 0], p[:, 1])
    assert r.min() == pytest.approx(r_in, abs=1e-9)
    assert np.abs(p[:, :2]).max() == pytest.approx(L / 2, abs=1e-9)
    assert np.all(m.normals() @ [0, 0, -1.0] > 0.999)
    exact = L * L - math.pi * r_in * r_in
    check_convergence(lambda hh: annular_blankholder(r_in, L, hh), exact, h)
    check_scaling(lambda hh: annular_blankholder(r_in, L, hh), h)


# --------------------------------------------------------------------------- double sine


@pytest.mark.parametrize("form", ["sum", "product"])
def test_double_sine_surface_area_normals(form):
    size, h = 300.0, 6.0
    o = np.array([3.0, -4.0, 2.0])
    m = double_sine(LAM, AMP, size, h, origin=o, form=form)
    check_common(m, h, euler=1)
    p = m.x - o
    z, _, _ = ds_height(p[:, 0], p[:, 1], AMP, LAM, form)
    assert np.abs(p[:, 2] - z).max() < 1e-9
    assert np.abs(p[:, :2]).max() == pytest.approx(size / 2, abs=1e-9)
    c = m.centres() - o
    _, zx, zy = ds_height(c[:, 0], c[:, 1], AMP, LAM, form)
    nref = np.stack([-zx, -zy, np.ones_like(zx)], axis=1)
    nref /= np.linalg.norm(nref, axis=1)[:, None]
    assert np.all(np.sum(m.normals() * nref, axis=1) > 0.95)
    zc, _, _ = ds_height(c[:, 0], c[:, 1], AMP, LAM, form)
    k2 = AMP * (2 * math.pi / LAM) ** 2
    assert np.abs(c[:, 2] - zc).max() < 1.5 * k2 * h * h   # centre deviation ~ h² / (8 R_min)
    exact = ds_area(AMP, LAM, size, form)
    e1, e2 = check_convergence(lambda hh: double_sine(LAM, AMP, size, hh, form=form), exact, h)
    check_scaling(lambda hh: double_sine(LAM, AMP, size, hh, form=form), h)
    dn = double_sine(LAM, AMP, size, h, form=form, normal="down")
    assert np.all(np.sum(dn.normals() * nref, axis=1) < -0.95)


def test_double_sine_peak_at_origin():
    m = double_sine(LAM, AMP, 300.0, 5.0, peak_at_origin=True)
    i = np.argmin(np.linalg.norm(m.x[:, :2], axis=1))
    assert np.allclose(m.x[i], [0, 0, 2 * AMP])              # crest of the two waves: 2 A
    assert m.x[:, 2].max() == pytest.approx(2 * AMP, abs=1e-12)
    mp = double_sine(LAM, AMP, 300.0, 5.0, form="product", peak_at_origin=True)
    assert mp.x[:, 2].max() == pytest.approx(AMP, abs=1e-12)
    # mirror symmetric about x = 0 and y = 0 (both forms)
    for mm in (m, mp):
        tree = cKDTree(mm.x)
        for f in ([-1, 1, 1], [1, -1, 1]):
            assert tree.query(mm.x * f)[0].max() < 1e-9


def _surface_distance(p, form, peak=False):
    """(distance, side) of points p to the nominal double sine: its nearest point found by
    minimising the squared distances (one separable problem for all points, with gradient)."""
    n = len(p)

    def f(uv):
        u, v = uv[:n], uv[n:]
        z, zu, zv = ds_height(u, v, AMP, LAM, form, peak)
        du, dv, dz = u - p[:, 0], v - p[:, 1], z - p[:, 2]
        return (np.sum(du * du + dv * dv + dz * dz),
                np.concatenate([2 * (du + dz * zu), 2 * (dv + dz * zv)]))

    res = minimize(f, np.concatenate([p[:, 0], p[:, 1]]), jac=True, method="BFGS",
                   options={"gtol": 1e-12, "maxiter": 2000})
    u, v = res.x[:n], res.x[n:]
    z, _, _ = ds_height(u, v, AMP, LAM, form, peak)
    dist = np.sqrt((u - p[:, 0]) ** 2 + (v - p[:, 1]) ** 2 + (z - p[:, 2]) ** 2)
    return np.stack([dist, np.sign(p[:, 2] - z)], axis=1)


@pytest.mark.parametrize("form", ["sum", "product"])
def test_double_sine_die_and_blankholder_offsets(form):
    size, h, cl = 300.0, 6.0, 1.5
    d = double_sine_die(LAM, AMP, size, h, form=form, clearance=cl)
    check_common(d, h, euler=1)
    rng = np.random.default_rng(1)
    sample = d.x[rng.choice(d.n_nodes, 40, replace=False)]
    sample = sample[np.abs(sample[:, :2]).max(1) < size / 2 - 5]
    dist = _surface_distance(sample, form)
    assert np.allclose(dist[:, 0], cl, atol=1e-6) and np.all(dist[:, 1] < 0)   # below
    c = d.centres()
    _, zx, zy = ds_height(c[:, 0], c[:, 1], AMP, LAM, form)
    nref = np.stack([-zx, -zy, np.ones_like(zx)], axis=1)
    nref /= np.linalg.norm(nref, axis=1)[:, None]
    assert np.all(np.sum(d.normals() * nref, axis=1) > 0.95)                   # up

    r_in = 100.0
    b = double_sine_blankholder(LAM, AMP, size, h, form=form, inner_radius=r_in, clearance=cl)
    check_common(b, h, euler=0)
    sample = b.x[rng.choice(b.n_nodes, 40, replace=False)]
    sample = sample[np.abs(sample[:, :2]).max(1) < size / 2 - 5]
    dist = _surface_distance(sample, form)
    assert np.allclose(dist[:, 0], cl, atol=1e-6) and np.all(dist[:, 1] > 0)   # above
    c = b.centres()
    _, zx, zy = ds_height(c[:, 0], c[:, 1], AMP, LAM, form)
    nref = np.stack([-zx, -zy, np.ones_like(zx)], axis=1)
    nref /= np.linalg.norm(nref, axis=1)[:, None]
    assert np.all(np.sum(b.normals() * nref, axis=1) < -0.95)                  # down
    assert np.hypot(c[:, 0], c[:, 1]).min() > r_in - 2 * cl                    # the flange zone


# --------------------------------------------------------------------------- cylinder


@pytest.mark.parametrize("axis", ["x", "y", "z"])
@pytest.mark.parametrize("outward", [True, False])
def test_cylinder_segment(axis, outward):
    R, L, ang, h = 50.0, 120.0, 100.0, 4.0
    o = np.array([1.0, 2.0, 3.0])
    m = cylinder_segment(R, L, ang, h, origin=o, axis=axis, outward=outward)
    check_common(m, h, euler=1)
    a = {"x": np.array([1.0, 0, 0]), "y": np.array([0, 1.0, 0]), "z": np.array([0, 0, 1.0])}[axis]
    u = np.array([1.0, 0, 0]) if axis == "z" else np.array([0, 0, 1.0])
    p = m.x - o
    s = p @ a
    radial = p - s[:, None] * a
    assert np.abs(np.linalg.norm(radial, axis=1) - R).max() < 1e-9
    assert np.isclose(s.min(), -L / 2) and np.isclose(s.max(), L / 2)
    cosang = radial @ u / R                                     # symmetric about u
    assert cosang.min() == pytest.approx(math.cos(math.radians(ang / 2)), abs=1e-9)
    c = m.centres() - o
    rc = c - (c @ a)[:, None] * a
    nref = rc / np.linalg.norm(rc, axis=1)[:, None] * (1 if outward else -1)
    assert np.all(np.sum(m.normals() * nref, axis=1) > 0.95)
    exact = R * math.radians(ang) * L
    check_convergence(lambda hh: cylinder_segment(R, L, ang, hh, axis=axis), exact, h)
    check_scaling(lambda hh: cylinder_segment(R, L, ang, hh, axis=axis), h)


def test_cylinder_full_circle_is_a_welded_tube():
    m = cylinder_segment(30.0, 60.0, 360.0, 3.0, axis="z")
    check_common(m, 3.0, euler=0)
    _, nb, _ = topology(m)
    n_theta = np.sum(np.isclose(m.x[:, 2], -30.0))
    assert nb == 2 * n_theta
    assert rel_err(m.areas().sum(), 2 * math.pi * 30.0 * 60.0) < 0.01


# --------------------------------------------------------------------------- curved flange


def flange_segments(rb, rt, H, wt, wb, rho_t, rho_b):
    """The L/Z section built independently: fillet centres as intersections of offset lines.

    Returns a list of ('line', P0, P1) / ('arc', C, rho, P0, P1, convex), inner to outer.
    """
    u = np.array([rt - rb, H]) / math.hypot(rt - rb, H)
    nl = np.array([-u[1], u[0]])                              # left (upper) normal of the web
    Pb = np.array([rb, 0.0])

    def centre(z_line, side_z, side_web, rho):
        # point at distance rho from z = z_line (above: side_z = +1) and from the web line
        cz = z_line + side_z * rho
        # nl . (C - Pb) = side_web * rho
        cr = rb + (nl[1] * cz - side_web * rho) / (-nl[0])
        return np.array([cr, cz])

    def foot(C):                                              # projection on the web line
        return Pb + ((C - Pb) @ u) * u

    segs = []
    w_start = Pb
    if wb > 0:
        Cb = centre(0.0, +1, +1, rho_b)
        T1, T2 = np.array([Cb[0], 0.0]), foot(Cb)
        segs.append(("line", np.array([rb - wb, 0.0]), T1))
        segs.append(("arc", Cb, rho_b, T1, T2, False))
        w_start = T2
    Ct = centre(H, -1, -1, rho_t)
    T3, T4 = foot(Ct), np.array([Ct[0], H])
    segs.append(("line", w_start, T3))
    segs.append(("arc", Ct, rho_t, T3, T4, True))
    segs.append(("line", T4, np.array([rt + wt, H])))
    return segs


def profile_distance_and_normal(q, segs):
    """Distance of (r, z) points q to the section, and the section normal (up side) nearest."""
    best = np.full(len(q), np.inf)
    normal = np.zeros((len(q), 2))
    for s in segs:
        if s[0] == "line":
            P0, P1 = s[1], s[2]
            d = P1 - P0
            t = np.clip((q - P0) @ d / (d @ d), 0, 1)
            dist = np.linalg.norm(q - (P0 + t[:, None] * d), axis=1)
            n = np.broadcast_to(np.array([-d[1], d[0]]) / np.linalg.norm(d), q.shape)
        else:
            C, rho, P0, P1, convex = s[1:]
            a0, a1 = (math.atan2(*(P - C)[::-1]) for P in (P0, P1))
            v = q - C
            ang = np.arctan2(v[:, 1], v[:, 0])
            lo, hi = min(a0, a1), max(a0, a1)
            inside = (ang >= lo - 1e-12) & (ang <= hi + 1e-12)
            dist = np.where(inside, np.abs(np.linalg.norm(v, axis=1) - rho),
                            np.minimum(np.linalg.norm(q - P0, axis=1),
                                       np.linalg.norm(q - P1, axis=1)))
            n = v / np.linalg.norm(v, axis=1)[:, None] * (1 if convex else -1)
        better = dist < best
        best = np.where(better, dist, best)
        normal[better] = n[better]
    return best, normal


def pappus_area(segs, theta):
    """theta * integral of r ds over the section."""
    total = 0.0
    for s in segs:
        if s[0] == "line":
            P0, P1 = s[1], s[2]
            total += np.linalg.norm(P1 - P0) * 0.5 * (P0[0] + P1[0])
        else:
            C, rho, P0, P1, _ = s[1:]
            a0, a1 = (math.atan2(*(P - C)[::-1]) for P in (P0, P1))
            total += rho * abs(C[0] * (a1 - a0) + rho * (math.sin(a1) - math.sin(a0)))
    return theta * total


@pytest.mark.parametrize("kind", ["Z", "L"])
def test_curved_flange_tool(kind):
    rb, rt, H, wt, rho, ang, h = 254.0, 285.8, 31.75, 25.4, 6.35, 30.0, 3.0
    wb = wt if kind == "Z" else 0.0
    o = np.array([-100.0, 20.0, 5.0])

    def build(hh, side="up"):
        return curved_flange_tool(rb, rt, H, wt, rho, ang, hh, o, bottom_flange_width=wb, side=side)

    m = build(h)
    check_common(m, h, euler=1)
    segs = flange_segments(rb, rt, H, wt, wb, rho, rho)
    p = m.x - o
    q = np.stack([np.hypot(p[:, 0], p[:, 1]), p[:, 2]], axis=1)
    dist, _ = profile_distance_and_normal(q, segs)
    assert dist.max() < 1e-9                                   # every node on the tool
    th = np.arctan2(p[:, 1], p[:, 0])
    assert np.degrees(th.max()) == pytest.approx(ang / 2) and np.degrees(th.min()) == pytest.approx(-ang / 2)
    assert q[:, 0].min() == pytest.approx(rb - wb if wb else rb)
    assert q[:, 0].max() == pytest.approx(rt + wt)
    assert q[:, 1].min() == pytest.approx(0.0, abs=1e-12) and q[:, 1].max() == pytest.approx(H)
    # normals: the upper side of the section
    c = m.centres() - o
    rc = np.hypot(c[:, 0], c[:, 1])
    qc = np.stack([rc, c[:, 2]], axis=1)
    _, n2 = profile_distance_and_normal(qc, segs)
    nref = np.stack([n2[:, 0] * c[:, 0] / rc, n2[:, 0] * c[:, 1] / rc, n2[:, 1]], axis=1)
    assert np.all(np.sum(m.normals() * nref, axis=1) > 0.95)
    dn = build(h, side="down")
    assert np.all(np.sum(dn.normals() * nref, axis=1) < -0.95)
    exact = pappus_area(segs, math.radians(ang))
    check_convergence(build, exact, h)
    check_scaling(build, h)


def test_curved_flange_tool_defaults_hold_brief_laminate():
    m = curved_flange_tool()
    check_common(m, 2.0, euler=1)
    r = np.hypot(m.x[:, 0], m.x[:, 1])
    beta = math.atan2(31.75, 285.8 - 254.0)                    # web angle, about 45 degrees
    assert np.isclose(r[np.abs(m.x[:, 2]) < 1e-9].max(), 254.0 - 6.35 * math.tan(beta / 2))
    # 76.2 mm of arc fits in the span at the bottom radius
    assert 254.0 * math.radians(30.0) > 76.2
    with pytest.raises(MeshError):
        curved_flange_tool(flange_width=1.0)                   # shorter than the fillet


# --------------------------------------------------------------------------- offset


def test_offset_plane_and_sphere():
    r = rectangle(100.0, 5.0, origin=(0, 0, 1.0), normal="-z")
    o = offset(r, 2.0)
    assert np.allclose(o.x, r.x + [0, 0, -2.0])
    assert np.array_equal(o.conn, r.conn)
    R, h = 40.0, 2.0
    s = hemisphere_punch(R, h)
    n = node_normals(s)
    radial = (s.x - [0, 0, -R]) / R
    assert np.all(np.sum(n * radial, axis=1) > 0.999)
    so = offset(s, 3.0)
    err = np.abs(np.linalg.norm(so.x - [0, 0, -R], axis=1) - (R + 3.0))
    assert err.max() < 1e-3 * h                                 # O(h²) off the exact offset
    assert rel_err(so.areas().sum(), 2 * math.pi * (R + 3.0) ** 2) < 0.01


def test_double_sine_clearance_and_radius():
    """clearance: every node lies that far from the nominal surface along its exact normal
    (on the side away from the contact side); radius: only cells within the disc."""
    from afpform.model.tools import double_sine, double_sine_height
    lam, A, c = 159.59, 12.7, 1.75
    m = double_sine(lam, A, 320, 4, normal="down", peak_at_origin=True, clearance=c,
                    radius=112)
    cen = m.x[m.conn].mean(axis=1)
    assert np.hypot(cen[:, 0], cen[:, 1]).max() <= 112 + 4
    # back along the normal of the nominal surface: x - c n(q) must be on it for some q
    nom = double_sine(lam, A, 320, 4, normal="down", peak_at_origin=True)
    assert m.n_elements < nom.n_elements
    from scipy.optimize import minimize
    for p in m.x[::97]:
        def dist(q, p=p):
            z, _, _ = double_sine_height(q[0], q[1], lam, A, "sum", True)
            return (q[0] - p[0]) ** 2 + (q[1] - p[1]) ** 2 + (z - p[2]) ** 2
        r = minimize(dist, p[:2], method="Nelder-Mead", options={"xatol": 1e-9, "fatol": 1e-14})
        assert np.sqrt(r.fun) == pytest.approx(c, rel=1e-4)
