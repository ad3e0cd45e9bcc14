"""Kinematic draping (fishnet, afpform.drape): each test against a reference computed
another way — closed-form lattices on developable surfaces, the continuum Chebyshev-net
solution and a closed-form spherical recursion on the hemisphere, the exact surface
formulas, and a refinement study on the Double Sine."""

from __future__ import annotations

import math
import time

import meshio
import numpy as np
import pytest
from click.testing import CliRunner
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from afpform.drape import (
    DrapeError,
    Plane,
    Sphere,
    TriangulatedSurface,
    drape,
    surface_from_spec,
    write_flat,
    write_mesh,
    write_outline_csv,
    write_shear_map,
)
from afpform.drape.command import drape as drape_command
from afpform.drape.surfaces import closest_on_triangles
from afpform.model import tools
from afpform.model.mesh import read_mesh

# ================================================================================ helpers


def edge_lengths(r):
    """All link lengths |x(i+1,j) - x(i,j)|, |x(i,j+1) - x(i,j)| between valid nodes."""
    X, V = r.nodes, r.valid
    e1 = np.linalg.norm(X[1:] - X[:-1], axis=2)[V[1:] & V[:-1]]
    e2 = np.linalg.norm(X[:, 1:] - X[:, :-1], axis=2)[V[:, 1:] & V[:, :-1]]
    return np.concatenate([e1, e2])


def assert_links(r, L, rel=1e-9):
    e = edge_lengths(r)
    assert e.size > 0
    assert np.max(np.abs(e - L)) <= rel * L


def net_index(r):
    """(i, j) integer net coordinates of every array slot."""
    i0, j0 = r.seed_index
    ni, nj = r.shape
    return np.meshgrid(np.arange(ni) - i0, np.arange(nj) - j0, indexing="ij")


# ================================================================================ developable


@pytest.mark.parametrize("angle", [0.0, 30.0, 45.0])
def test_flat_plate_is_a_square_lattice(angle):
    """Plane: the net must be seed + i L t1 + j L t2 exactly (t1 at `angle` from x, t2 at +90),
    with zero shear in every cell."""
    L = 2.5
    seed = np.array([1.0, -2.0])
    r = drape(Plane((0, 0, 3.0), "+z"), L, seed=seed, angles=angle, cells=[6, 7, 5, 8])
    assert r.shape == (14, 14) and r.valid.all()
    ii, jj = net_index(r)
    a1, a2 = math.radians(angle), math.radians(angle + 90.0)
    expected = np.zeros(r.shape + (3,))
    expected[..., 0] = seed[0] + L * (ii * math.cos(a1) + jj * math.cos(a2))
    expected[..., 1] = seed[1] + L * (ii * math.sin(a1) + jj * math.sin(a2))
    expected[..., 2] = 3.0
    assert np.max(np.abs(r.nodes - expected)) < 1e-12 * L * 20
    assert np.nanmax(np.abs(r.shear)) < 1e-6
    assert r.cell_valid.all()
    assert_links(r, L)
    np.testing.assert_allclose(r.flat[..., 0], ii * L)
    np.testing.assert_allclose(r.flat[..., 1], jj * L)
    # fibre directions are the initial ones everywhere
    np.testing.assert_allclose(r.fibre1, np.broadcast_to([math.cos(a1), math.sin(a1), 0],
                                                         r.fibre1.shape), atol=1e-12)


def test_rectangle_ends_the_net():
    """A bounded rectangle (tools.rectangle's analytic form): the net stops at its edges."""
    s = surface_from_spec("rectangle", {"size": [10.0, 6.0], "h": 1.0})
    r = drape(s, 1.0, seed=[0.0, 0.0])
    assert r.index_range == (-5, 5, -3, 3)
    assert r.valid.all() and r.n_nodes == 11 * 7
    outline = r.outline_flat()
    assert len(outline) == 1
    lp = outline[0]
    assert lp[:, 0].min() == -5 and lp[:, 0].max() == 5 and lp[:, 1].min() == -3
    # counter-clockwise loop of the boundary: shoelace area = the rectangle
    x, y = lp[:, 0], lp[:, 1]
    assert 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) == pytest.approx(60.0)


def _chord_sigma(R, L, beta):
    """Unrolled length sigma of a link whose unrolled direction makes beta with the axis:
    4 R² sin²(sigma sin(beta) / 2R) + (sigma cos(beta))² = L² (independent root finding)."""
    def g(s):
        return 4 * R * R * math.sin(s * math.sin(beta) / (2 * R)) ** 2 \
            + (s * math.cos(beta)) ** 2 - L * L
    return brentq(g, L * (1 - 1e-12), 2 * L, xtol=1e-15, rtol=1e-15)


@pytest.mark.parametrize("outward", [True, False])
@pytest.mark.parametrize("angle", [0.0, 30.0, 45.0])
def test_cylinder_is_an_unrolled_lattice(angle, outward):
    """Cylinder (axis y, radius R, tools.cylinder_segment's geometry), fibre 1 at `angle` to the
    axis: zero shear, links of length L, and the net unrolls onto the plane exactly as the
    rectangular lattice i s1 d1 + j s2 d2, d1 at `angle` and d2 at `angle` + 90 from the axis,
    s the unrolled length of a link of chord L in that direction (from the chord formula
    solved with brentq, independently of the solver)."""
    R, L = 50.0, 4.0
    s = surface_from_spec("cylinder_segment", {"radius": R, "length": 120.0, "angle": 160.0,
                                               "axis": "y", "h": 5.0, "outward": outward})
    r = drape(s, L, seed=[0.0, 0.0], angles=[angle, angle + 90.0], reference=[0, 1, 0],
              cells=10)
    assert r.valid.all() and r.shape == (21, 21)
    assert np.nanmax(np.abs(r.shear)) < 1e-6
    assert_links(r, L)
    X = r.nodes
    assert np.max(np.abs(np.hypot(X[..., 0], X[..., 2]) - R)) < 1e-12 * R
    # unrolled coordinates: arc length from the top line (x = 0, z = R) and the axial y
    u = np.stack([R * np.arctan2(X[..., 0], X[..., 2]), X[..., 1]], axis=-1)
    # the seed frame: normal n = +z (outward) or -z, reference y; the fibre 1 angle is counted
    # counter-clockwise about n, so seen from outside the x component is -sin for n = +z
    sign = -1.0 if outward else 1.0
    b1, b2 = math.radians(angle), math.radians(angle + 90.0)
    d1 = np.array([sign * math.sin(b1), math.cos(b1)])
    d2 = np.array([sign * math.sin(b2), math.cos(b2)])
    s1, s2 = _chord_sigma(R, L, b1), _chord_sigma(R, L, b2)
    ii, jj = net_index(r)
    expected = ii[..., None] * s1 * d1 + jj[..., None] * s2 * d2
    assert np.max(np.linalg.norm(u - expected, axis=-1)) < 1e-9 * L
    # isometric: 3D chords between any two nodes are the chords of their unrolled offsets
    k = np.random.default_rng(1).integers(0, 21 * 21, size=(200, 2))
    P, Q = X.reshape(-1, 3)[k[:, 0]], X.reshape(-1, 3)[k[:, 1]]
    du = u.reshape(-1, 2)[k[:, 1]] - u.reshape(-1, 2)[k[:, 0]]
    chord = np.sqrt(4 * R * R * np.sin(du[:, 0] / (2 * R)) ** 2 + du[:, 1] ** 2)
    np.testing.assert_allclose(np.linalg.norm(Q - P, axis=1), chord, rtol=0, atol=1e-10 * L)


def test_cylinder_segment_ends_at_its_edges():
    """The net stops at the segment's ends (|y| <= length/2) and angle limits."""
    R = 20.0
    s = surface_from_spec("cylinder_segment", {"radius": R, "length": 30.0, "angle": 90.0,
                                               "h": 2.0})
    r = drape(s, 2.0, seed=[0, 0], reference=[0, 1, 0])
    X = r.nodes[r.valid]
    assert np.all(np.abs(X[:, 1]) <= 15.0 + 1e-9)
    assert np.all(np.abs(np.arctan2(X[:, 0], X[:, 2])) <= math.radians(45.0) + 1e-9)
    i_lo, i_hi, j_lo, j_hi = r.index_range
    assert (i_lo, i_hi) == (-7, 7)                # 7 links of 2 along the axis fit in 15
    # around: chord 2 = 2 R sin(d/2) per link, 45 deg / d links
    d = 2 * math.asin(1.0 / R)
    assert (j_lo, j_hi) == (-int(math.radians(45) / d), int(math.radians(45) / d))


# ================================================================================ hemisphere


def _chebyshev_sphere_reference(zeta):
    """Shear (deg) of the continuum Chebyshev net on a unit sphere with two orthogonal geodesic
    generators, gamma = -f(zeta), zeta = u v / R²: (zeta f')' = -cos f, f(0) = 0 (docs/drape.md:
    Hazzidakis K = -theta_uv / sin theta, theta = 90° + f on the generators, similarity in u v)."""
    z0 = 1e-6
    y0 = [-z0 + z0 ** 3 / 18.0, -z0 + z0 ** 3 / 6.0]          # f, zeta f' from the series

    def rhs(z, y):
        return [y[1] / z, -math.cos(y[0])]

    sol = solve_ivp(rhs, [z0, float(np.max(zeta)) * 1.01], y0, rtol=1e-11, atol=1e-13,
                    dense_output=True)
    return -np.degrees(sol.sol(zeta)[0])


def _sphere_net_reference(R, L, n):
    """The discrete net on the sphere by spherical trigonometry (no surface code): generators
    along the meridians phi = 0 and 90 deg with angular step d = 2 asin(L / 2R); node (i, j)
    the apex of the isosceles spherical triangle on A = (i-1, j), B = (i, j-1) with legs d,
    X = c1 (A + B)/|A + B| ± c2 (A × B)/|A × B|, c1 = cos d / cos(g/2), the sign away from
    C = (i-1, j-1). Unit vectors about the centre, quadrant i, j >= 0, (n+1)²."""
    d = 2 * math.asin(L / (2 * R))
    U = np.full((n + 1, n + 1, 3), np.nan)
    t = np.arange(n + 1) * d
    U[:, 0] = np.stack([np.sin(t), 0 * t, np.cos(t)], axis=1)
    U[0, :] = np.stack([0 * t, np.sin(t), np.cos(t)], axis=1)
    for k in range(2, 2 * n + 1):
        i = np.arange(max(1, k - n), min(n, k - 1) + 1)
        j = k - i
        A, B, C = U[i - 1, j], U[i, j - 1], U[i - 1, j - 1]
        cg = np.sum(A * B, axis=1)
        c1 = math.cos(d) / np.sqrt((1 + cg) / 2)
        m = (A + B) / np.linalg.norm(A + B, axis=1)[:, None]
        w = np.cross(A, B)
        w /= np.linalg.norm(w, axis=1)[:, None]
        c2 = np.sqrt(np.clip(1 - c1 ** 2, 0, None))
        X1, X2 = c1[:, None] * m + c2[:, None] * w, c1[:, None] * m - c2[:, None] * w
        far = np.sum(X1 * C, axis=1) < np.sum(X2 * C, axis=1)
        X = np.where(far[:, None], X1, X2)
        X[c1 > 1] = np.nan
        U[i, j] = X
    return U


def _corner_shear(U, k):
    """Shear (deg) of cell (k, k) of a unit-sphere net from great-circle tangents at its four
    corners (tangent at P toward Q: Q - (P.Q) P), a separate implementation."""
    def tan(P, Q):
        t = Q - np.dot(P, Q) * P
        return t / np.linalg.norm(t)
    p00, p10, p01, p11 = U[k, k], U[k + 1, k], U[k, k + 1], U[k + 1, k + 1]
    pairs = [(tan(p00, p10), tan(p00, p01)), (-tan(p10, p00), tan(p10, p11)),
             (tan(p01, p11), -tan(p01, p00)), (-tan(p11, p01), -tan(p11, p10))]
    th = [math.atan2(np.linalg.norm(np.cross(a, b)), np.dot(a, b)) for a, b in pairs]
    return 90.0 - math.degrees(np.mean(th))


def test_hemisphere_diagonal_matches_the_chebyshev_net():
    """Hemisphere (tools.hemisphere_punch geometry, R = 100) draped from the pole with the
    generators along the meridians phi = 0 and 90 deg, L = R / 20.

    References: (1) the continuum Chebyshev-net solution (ODE in zeta = u v / R², solved by
    scipy) at the centres of the diagonal cells, u = v = (k + 1/2) R d, within 0.5 deg;
    (2) the same discrete net by closed-form spherical trigonometry, nodes within 1e-9 R and
    the diagonal shears from its own tangent computation within 1e-6 deg. Also the net is
    mirror-symmetric about the diagonal plane x = y, every link is L and every node on the
    sphere."""
    R, L = 100.0, 5.0
    s = surface_from_spec("hemisphere_punch", {"radius": R, "h": 5.0})
    r = drape(s, L, seed=[0.0, 0.0], angles=[0, 90])
    i0, j0 = r.seed_index
    c = np.array([0.0, 0.0, -R])
    X = r.nodes
    assert np.nanmax(np.abs(np.linalg.norm(X - c, axis=2) - R)) < 1e-12 * R
    assert np.all(X[r.valid][:, 2] >= -R - 1e-9)          # above the equator
    assert_links(r, L)
    # symmetry: node (i, j) mirrored in x = y is node (j, i); shear too
    n = min(i0, j0, r.shape[0] - 1 - i0, r.shape[1] - 1 - j0)
    Q = X[i0:i0 + n + 1, j0:j0 + n + 1]
    Qt = np.swapaxes(Q, 0, 1)[..., [1, 0, 2]]
    both = np.isfinite(Q[..., 0]) & np.isfinite(Qt[..., 0])
    assert np.array_equal(np.isfinite(Q[..., 0]), np.isfinite(Qt[..., 0]))
    assert np.max(np.abs(Q[both] - Qt[both])) < 1e-9 * R
    S = r.shear[i0:i0 + n, j0:j0 + n]
    np.testing.assert_allclose(S, S.T, atol=1e-8, equal_nan=True)

    diag = [k for k in range(n) if r.cell_valid[i0 + k, j0 + k]]
    assert len(diag) >= 15
    gam = np.array([r.shear[i0 + k, j0 + k] for k in diag])
    ell = R * 2 * math.asin(L / (2 * R))                  # geodesic length of a link
    zeta = ((np.array(diag) + 0.5) * ell / R) ** 2
    ref = _chebyshev_sphere_reference(zeta)
    err = np.abs(gam - ref)
    print(f"\nhemisphere diagonal: {len(diag)} cells, max shear {gam.max():.3f} deg "
          f"(continuum {ref[np.argmax(gam)]:.3f} deg), max |diff| {err.max():.4f} deg")
    assert err.max() < 0.5
    assert gam.max() > 40.0                              # the diagonal reaches the rim region
    assert np.all(np.diff(gam) > 0)                      # shear grows away from the pole

    U = _sphere_net_reference(R, L, n)
    Xr = c + R * U
    fin = np.isfinite(Xr[..., 0]) & np.isfinite(Q[..., 0])
    assert np.max(np.abs(Q[fin] - Xr[fin])) < 1e-9 * R
    ref2 = np.array([_corner_shear(U, k) for k in diag])
    assert np.max(np.abs(gam - ref2)) < 1e-6


def test_hemisphere_200_by_200_net_is_fast():
    """A 201 x 201-node net (cells 100 each way) on the analytic hemisphere in well under 5 s."""
    R = 1.0
    L = 2 * R * math.sin(0.5 * 0.999 * (math.pi / 2) / 100)   # 100 links fit on a meridian
    s = Sphere((0, 0, -R), R, cap_axis=(0, 0, 1))
    t = time.perf_counter()
    r = drape(s, L, seed=[0, 0], cells=100)
    wall = time.perf_counter() - t
    assert r.shape == (201, 201)
    assert r.n_nodes > 20000
    assert wall < 5.0, f"{wall:.2f} s"


# ================================================================================ double sine


def test_double_sine_net_on_surface_and_converges():
    """The brief's Double Sine (wavelength 159.59, amplitude 12.7, 'sum'): nodes on the surface
    (|z - f(x, y)| from tools.double_sine_height < 1e-8 wavelength), links L, finite shear; and
    refining L = 8, 4, 2 converges on L = 1: node positions at the same net coordinates and the
    mean shear of a patch approach the L = 1 values at second order."""
    lam, A = 159.59, 12.7
    s = surface_from_spec("double_sine", {"wavelength": lam, "amplitude": A, "size": 300.0,
                                          "h": 5.0})
    nets = {L: drape(s, L, seed=[0.0, 0.0], size=64.0) for L in (8.0, 4.0, 2.0, 1.0)}
    for L, r in nets.items():
        X = r.nodes[r.valid]
        z, _, _ = tools.double_sine_height(X[:, 0], X[:, 1], lam, A, "sum")
        assert np.max(np.abs(X[:, 2] - z)) < 1e-8 * lam
        assert_links(r, L)
        assert np.all(np.isfinite(r.shear[r.cell_valid]))
        assert r.cell_valid.all()                         # the 128 x 128 square fits on it

    def at(r, k):                                          # nodes at net coordinates 8 (i, j)
        f = int(round(8 / r.step))
        i0, j0 = r.seed_index
        return r.nodes[i0 - 8 * f:i0 + 8 * f + 1:f, j0 - 8 * f:j0 + 8 * f + 1:f]

    def patch(r):                                           # mean shear over [40, 48]²
        i0, j0 = r.seed_index
        a, b = int(round(40 / r.step)), int(round(48 / r.step))
        return float(np.mean(r.shear[i0 + a:i0 + b, j0 + a:j0 + b]))

    fine = at(nets[1.0], 8)
    dx = [float(np.max(np.linalg.norm(at(nets[L], 8) - fine, axis=-1))) for L in (8.0, 4.0, 2.0)]
    dg = [abs(patch(nets[L]) - patch(nets[1.0])) for L in (8.0, 4.0, 2.0)]
    print(f"\ndouble sine: max node offset from L=1 at L=8,4,2: {dx}; patch shear "
          f"{[round(patch(nets[L]), 4) for L in (8.0, 4.0, 2.0, 1.0)]} deg")
    assert dx[0] > dx[1] > dx[2]
    assert dx[0] / dx[1] > 3.0 and dx[1] / dx[2] > 3.0     # second order (4, minus the ref's)
    assert dg[0] > dg[1] > dg[2]
    assert dg[2] < 0.01
    assert 5.0 < patch(nets[1.0]) < 20.0                   # a sheared region, not a flat one


# ================================================================================ meshes


def test_closest_on_triangles_against_dense_sampling():
    """The Voronoi-region closest point never loses to a dense barycentric sampling and lies on
    the triangle."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        a, b, c = rng.normal(size=(3, 3))
        p = rng.normal(size=(50, 3)) * 2
        q, bary = closest_on_triangles(p, a, b, c)
        assert np.all(bary >= -1e-12) and np.allclose(bary.sum(1), 1)
        uu, vv = np.meshgrid(np.linspace(0, 1, 201), np.linspace(0, 1, 201))
        keep = uu + vv <= 1
        S = a + uu[keep, None] * (b - a) + vv[keep, None] * (c - a)
        dmin = np.min(np.linalg.norm(p[:, None] - S[None], axis=2), axis=1)
        d = np.linalg.norm(p - q, axis=1)
        assert np.all(d <= dmin + 1e-12)
        assert np.all(d >= dmin - 0.02 * np.linalg.norm(b - a))


def test_triangulated_hemisphere_close_to_analytic():
    """Draping on the tools.hemisphere_punch mesh (triangulated: true): nodes on the mesh,
    links L, and the shear field within a degree or so of the exact sphere's (the facets are
    inside the sphere by about h²/8R)."""
    R, L = 100.0, 10.0
    mesh_s = surface_from_spec("hemisphere_punch", {"radius": R, "h": 4.0,
                                                    "triangulated": True})
    assert isinstance(mesh_s, TriangulatedSurface)
    rm = drape(mesh_s, L, seed=[0.0, 0.0])
    ra = drape(surface_from_spec("hemisphere_punch", {"radius": R}), L, seed=[0.0, 0.0])
    assert np.max(mesh_s.distance(rm.nodes[rm.valid])) < 1e-9 * R
    assert_links(rm, L)
    # the common window of cells about the seed
    (am, bm), (aa, ba) = rm.seed_index, ra.seed_index
    lo_i, lo_j = min(am, aa), min(bm, ba)
    hi_i = min(rm.shear.shape[0] - am, ra.shear.shape[0] - aa)
    hi_j = min(rm.shear.shape[1] - bm, ra.shear.shape[1] - ba)
    gm = rm.shear[am - lo_i:am + hi_i, bm - lo_j:bm + hi_j]
    ga = ra.shear[aa - lo_i:aa + hi_i, ba - lo_j:ba + hi_j]
    both = np.isfinite(gm) & np.isfinite(ga)
    assert both.sum() > 0.9 * ra.n_cells
    diff = np.abs(gm - ga)[both]
    print(f"\ntriangulated vs exact hemisphere: median |diff| {np.median(diff):.3f}, "
          f"max {diff.max():.3f} deg")
    assert np.median(diff) < 0.3 and np.max(diff) < 3.0


def test_mesh_file_surface_and_bruteforce_search(tmp_path):
    """A Double Sine mesh written to a file and read back as a 'file' surface: the net lies on
    the mesh; the brute-force closest-point search (no scipy) gives the same net."""
    m = tools.double_sine(159.59, 12.7, 120.0, 6.0)
    path = tmp_path / "tool.vtu"
    meshio.write(path, meshio.Mesh(m.x, [("quad", m.conn)]))
    s = surface_from_spec("file", {"path": "tool.vtu"}, base_dir=tmp_path)
    r = drape(s, 8.0, seed=[5.0, -3.0], size=40.0)
    assert r.n_nodes > 60
    assert np.max(s.distance(r.nodes[r.valid])) < 1e-9 * 120
    assert_links(r, 8.0)
    s._tree = None
    r2 = drape(s, 8.0, seed=[5.0, -3.0], size=40.0)
    assert np.array_equal(r.valid, r2.valid)
    assert np.nanmax(np.abs(r.nodes - r2.nodes)) < 1e-9


# ================================================================================ export / CLI


def test_export_round_trip(tmp_path):
    """Written meshes read back (meshio and afpform read_mesh) with one quad per valid cell and
    the cell data; the shear map and flat pattern files are readable."""
    s = surface_from_spec("hemisphere_punch", {"radius": 50.0})
    r = drape(s, 6.0, seed=[0.0, 0.0])
    shear, f1, f2 = r.cell_data()
    for name in ("ply.vtu", "ply.msh"):
        p = write_mesh(r, tmp_path / name)
        mm = meshio.read(p)
        assert [c.type for c in mm.cells] == ["quad"] and len(mm.cells[0].data) == r.n_cells
        np.testing.assert_allclose(mm.cell_data["shear_angle"][0], shear)
        np.testing.assert_allclose(mm.cell_data["fibre1"][0], f1)
        np.testing.assert_allclose(np.linalg.norm(mm.cell_data["fibre2"][0], axis=1), 1.0)
        m = read_mesh(p)
        assert m.conn.shape == (r.n_cells, 4) and not np.any(m.conn[:, 3] == m.conn[:, 2])
        assert np.max(np.abs(np.linalg.norm(m.x - [0, 0, -50.0], axis=1) - 50.0)) < 1e-9
        # quads counter-clockwise seen from outside: element normals point away from the centre
        cen = m.x[m.conn].mean(axis=1) - [0, 0, -50.0]
        assert np.all(np.sum(m.normals() * cen, axis=1) > 0)
    sm = meshio.read(write_shear_map(r, tmp_path / "shear.vtu"))
    assert len(sm.cells[0].data) == r.n_cells and sm.point_data["shear_angle"].shape[0] > 0
    fl = meshio.read(write_flat(r, tmp_path / "flat.vtu"))
    assert np.all(fl.points[:, 2] == 0)
    assert {c.type for c in fl.cells} == {"quad", "line"}
    rows = write_outline_csv(r, tmp_path / "o.csv").read_text().splitlines()
    assert rows[0] == "loop,x,y" and len(rows) > 10


def _invoke(args):
    return CliRunner().invoke(drape_command, [str(a) for a in args], catch_exceptions=True)


def test_cli_end_to_end(tmp_path, monkeypatch):
    """`afpform drape spec.yaml` writes the mesh, shear map, flat pattern and outline next to the
    spec and prints the numbers of the API's drape."""
    spec = tmp_path / "spec.yaml"
    spec.write_text("surface:\n  hemisphere_punch: {radius: 100, origin: [0, 0, 0], h: 5}\n"
                    "seed: [0, 0]\nangles: [0, 90]\nstep: 10\n"
                    "output:\n  mesh: out/ply.vtu\n  shear_map: shear.vtu\n  flat: flat.vtu\n"
                    "  outline: outline.csv\n")
    res = _invoke([spec])
    assert res.exit_code == 0, res.output
    r = drape(surface_from_spec("hemisphere_punch", {"radius": 100}), 10, seed=[0, 0])
    st = r.shear_stats()
    assert f"{r.n_nodes} nodes" in res.output
    assert f"max |gamma| {st['max_abs']:.3f} deg" in res.output
    assert f"mean |gamma| {st['mean_abs']:.3f} deg" in res.output
    for f in ("out/ply.vtu", "shear.vtu", "flat.vtu", "outline.csv"):
        assert (tmp_path / f).is_file()
    assert read_mesh(tmp_path / "out/ply.vtu").conn.shape[0] == r.n_cells
    # options override the spec, option paths are relative to the working directory
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    monkeypatch.chdir(cwd)
    res = _invoke([spec, "--step", "20", "-o", "p.msh", "--angles", "45"])
    assert res.exit_code == 0, res.output
    assert "step 20" in res.output and "fibre 1 at 45 deg, fibre 2 at 135 deg" in res.output
    assert read_mesh(cwd / "p.msh").conn.shape[0] > 0
    assert not (tmp_path / "p.msh").exists()
    # no spec: everything from options
    res = _invoke(["--surface", "cylinder", "-p", "radius=30", "-p", "axis=x", "--step", "2",
                   "--cells", "3,4", "--seed", "0,0,40"])
    assert res.exit_code == 0, res.output
    assert "63 nodes" in res.output and "max |gamma| 0.000 deg" in res.output


BAD_SPECS = [
    ("surface:\n  hemisphere_punch: {radius: -100}\nstep: 10\n", "2:30",
     "surface.hemisphere_punch.radius", "must be > 0"),
    ("surface:\n  hemisphere_punch: {radius: 100, radus: 3}\nstep: 10\n", "2:35",
     "surface.hemisphere_punch.radus", "unknown parameter 'radus'"),
    ("surface:\n  hemisphere_punh: {radius: 100}\nstep: 10\n", "2:3",
     "surface.hemisphere_punh", "did you mean 'hemisphere_punch'"),
    ("surface:\n  hemisphere_punch: {radius: 100}\nstep: 10\nseed: [500, 0]\n", "4:7",
     "seed", "does not meet the surface"),
    ("surface:\n  sphere: {radius: 1}\nstep: 0.1\n", "1:1", "<root>",
     "give the net extent"),
    ("surface:\n  plane: {}\nstep: 1\ncells: [1, 2, 3]\n", "4:8", "cells",
     "cells must be"),
    ("surface:\n  plane: {}\nstep: abc\ncells: 2\n", "3:7", "step",
     "step must be a positive length"),
    ("surface:\n  plane: {}\nstep: 1\ncells: 2\noutput: {mseh: a.vtu}\n", "5:10",
     "output.mseh", "did you mean 'mesh'"),
    ("surface:\n  file: {path: missing.stl}\nstep: 1\n", "2:16", "surface.file.path",
     "does not exist"),
    ("surface:\n  plane: {}\nstep: 1\ncells: 2\nstep: 2\n", "5:1", "step", "duplicate key"),
]


@pytest.mark.parametrize("text,where,key,msg", BAD_SPECS)
def test_cli_bad_spec(tmp_path, text, where, key, msg):
    """A bad spec: exit code 2, 'file:line:col: error at KEY: message', no traceback."""
    spec = tmp_path / "bad.yaml"
    spec.write_text(text)
    res = _invoke([spec])
    assert res.exit_code == 2, res.output
    assert isinstance(res.exception, SystemExit)
    assert f"bad.yaml:{where}: error at {key}:" in res.output, res.output
    assert msg in res.output
    assert "Traceback" not in res.output


def test_cli_bad_options(tmp_path):
    """Option errors name the option; a missing spec file is reported."""
    res = _invoke(["--surface", "plane", "--step", "-1", "--cells", "2"])
    assert res.exit_code == 2 and "'--step'" in res.output and "positive" in res.output
    res = _invoke(["--surface", "plane", "--step", "1", "--cells", "2", "--seed", "1,x"])
    assert res.exit_code == 2 and "'--seed'" in res.output
    res = _invoke([tmp_path / "nope.yaml"])
    assert res.exit_code == 2 and "does not exist" in res.output
    res = _invoke(["--surface", "sphere", "-p", "radius=1", "--step", "0.1", "--cells", "2",
                   "--reference", "0,0,1", "--seed", "0,0,5"])
    assert res.exit_code == 2 and "'--reference'" in res.output and "normal" in res.output


# ================================================================================ API errors


def test_api_errors():
    p = Plane()
    with pytest.raises(DrapeError, match="no end"):
        drape(p, 1.0)
    with pytest.raises(DrapeError, match="must differ"):
        drape(p, 1.0, angles=[10, 190], cells=2)
    with pytest.raises(DrapeError, match="not both"):
        drape(p, 1.0, cells=2, size=3)
    with pytest.raises(DrapeError, match="step"):
        drape(p, 0.0, cells=2)
    with pytest.raises(DrapeError, match="too large|more than"):
        drape(p, 1.0, cells=2000)
    s = Sphere((0, 0, 0), 1.0, cap_axis=(0, 0, 1))
    with pytest.raises(DrapeError, match="not on the surface"):
        drape(s, 0.1, seed=[0, 0, -3])
    with pytest.raises(DrapeError) as e:
        surface_from_spec("double_sine", {"wavelength": 10, "amplitude": 1, "size": 5,
                                          "form": "sine"})
    assert e.value.key == "form"


def test_plane_far_from_the_origin():
    """Tolerances follow the coordinates: an inclined plane 2e5 away from the origin."""
    o = np.array([1e5, -2e5, 3e4])
    n = np.array([1.0, 2.0, 3.0]) / math.sqrt(14.0)
    r = drape(Plane(o, n), 0.5, seed=o + [1.0, 1.0, -1.0], angles=20, cells=5)
    assert r.valid.all()
    assert np.max(np.abs((r.nodes - o) @ n)) < 1e-9
    assert_links(r, 0.5)
    assert np.nanmax(np.abs(r.shear)) < 1e-6


def test_double_sine_seed_closest_point():
    """Seed [x, y, z]: the closest point of the Double Sine, checked with scipy's minimize of
    the distance over the plan position (independent of the solver's projection)."""
    from scipy.optimize import minimize
    lam, A = 159.59, 12.7
    s = surface_from_spec("double_sine", {"wavelength": lam, "amplitude": A, "size": 300.0})
    rng = np.random.default_rng(7)
    for p in rng.uniform([-60, -60, -15], [60, 60, 40], size=(5, 3)):
        r = drape(s, 10.0, seed=p, cells=1)

        def d2(xy, p=p):
            z, _, _ = tools.double_sine_height(xy[0], xy[1], lam, A, "sum")
            return (xy[0] - p[0]) ** 2 + (xy[1] - p[1]) ** 2 + (float(z) - p[2]) ** 2

        best = minimize(d2, p[:2], method="Nelder-Mead",
                        options={"xatol": 1e-10, "fatol": 1e-14, "maxiter": 4000})
        assert np.linalg.norm(r.seed - p) ** 2 == pytest.approx(best.fun, rel=1e-6, abs=1e-9)
        np.testing.assert_allclose(r.seed[:2], best.x, atol=1e-4)
