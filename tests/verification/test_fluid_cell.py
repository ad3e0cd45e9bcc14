"""Fluid cells against independent references.

- Volume: a closed trilinear hexahedron (volume by 2x2x2 Gauss quadrature of det J) and a
  tetrahedron of triangles; the follower load is the gradient of that volume (central
  differences).
- Gas: a neo-Hookean balloon inflated by gas mass inflow follows the membrane's
  pressure-volume relation p = 2 mu t0 A0 / (3 V0) (1/lambda - 1/lambda^7),
  lambda = (V/V0)^(1/3), within 1 % (through the pressure maximum at lambda = 7^(1/6)),
  for both gas laws; the adiabatic gas conserves energy (U - U0 = c_p T (m - m0) - int p dV)
  and a sealed adiabatic balloon keeps p V^gamma and settles where the adiabat meets the
  membrane curve (brentq).
- Prescribed pressure: the clamped square membrane's centre deflection and bulge volume
  against the Foppl-von Karman membrane solution computed here by minimising its energy
  on a fine triangle mesh (scipy L-BFGS), the square-membrane counterpart of Hencky's
  solution.
"""


import h5py
import numpy as np
import pytest
from scipy.optimize import brentq, minimize

from afpform.deck import load_deck
from afpform.errors import DeckError
from afpform.model.mesh import element_areas, sphere_mesh
from afpform.physics.fluid_cell import FS_P, NFS, apply_cell_pressure, cell_volumes
from afpform.solver.run import run_deck
from afpform.solver.setup import build_model
from tests.helpers import TESTS

FIX = TESTS / "deck_fixtures"
MU, T0, R0, DIV = 1.0e-3, 0.5, 50.0, 10


def _volume(conn, x, sign=None):
    e = np.arange(len(conn))
    v, vs = np.zeros(1), np.zeros(1)
    zi = np.zeros(0, np.int64)
    cell_volumes(conn, x, np.zeros((0, 3), np.int64), np.zeros((0, 3)), e,
                 np.ones(len(e)) if sign is None else sign, np.zeros(len(e), np.int64), zi,
                 np.zeros(0), zi, v, vs)
    return v[0]


def _hexahedron(seed=1, n=3):
    """Boundary quads (n x n per face) of a random trilinear hexahedron, and its volume."""
    rng = np.random.default_rng(seed)
    corners = np.array([[i, j, k] for k in (0, 1) for j in (0, 1) for i in (0, 1)], float)
    corners = corners * [3.0, 2.0, 1.5] + rng.uniform(-0.3, 0.3, (8, 3))

    def X(r, s, t):            # trilinear map of [0,1]^3
        w = np.array([(1 - r) * (1 - s) * (1 - t), r * (1 - s) * (1 - t), (1 - r) * s * (1 - t),
                      r * s * (1 - t), (1 - r) * (1 - s) * t, r * (1 - s) * t, (1 - r) * s * t,
                      r * s * t])
        return w @ corners

    g = 0.5 + 0.5 * np.array([-1, 1]) / np.sqrt(3.0)
    vol, h = 0.0, 0.25      # X is linear in each variable: central differences are exact
    for r in g:
        for s in g:
            for t in g:
                J = np.array([(X(r + h, s, t) - X(r - h, s, t)) / (2 * h),
                              (X(r, s + h, t) - X(r, s - h, t)) / (2 * h),
                              (X(r, s, t + h) - X(r, s, t - h)) / (2 * h)])
                vol += np.linalg.det(J) / 8.0
    pts, conn = {}, []

    def node(p):
        key = tuple(np.round(p, 12))
        return pts.setdefault(key, len(pts))

    u = np.linspace(0, 1, n + 1)
    for axis in range(3):
        for side in (0.0, 1.0):
            for a in range(n):
                for b in range(n):
                    quad = []
                    for da, db in ((0, 0), (1, 0), (1, 1), (0, 1)):
                        p = [0.0, 0.0, 0.0]
                        p[axis] = side
                        p[(axis + 1) % 3] = u[a + da]
                        p[(axis + 2) % 3] = u[b + db]
                        quad.append(node(X(*p)))
                    # outward: (axis+1, axis+2) order is right-handed about +axis
                    conn.append(quad if side == 1.0 else quad[::-1])
    x = np.array(list(pts))
    return np.ascontiguousarray(x), np.array(conn, np.int64), vol


def test_volume_of_a_trilinear_hexahedron_and_a_tetrahedron():
    x, conn, ref = _hexahedron()
    assert _volume(conn, x) == pytest.approx(ref, rel=1e-12)
    assert _volume(conn, x + [40.0, -7.0, 3.0]) == pytest.approx(ref, rel=1e-12)
    assert _volume(conn, x, -np.ones(len(conn))) == pytest.approx(-ref, rel=1e-12)
    tet = np.array([[0, 0, 0], [2, 0, 0], [0, 3, 0], [0.5, 0.4, 1.7]], float)
    faces = np.array([[0, 2, 1, 1], [0, 1, 3, 3], [1, 2, 3, 3], [0, 3, 2, 2]], np.int64)
    assert _volume(faces, tet) == pytest.approx(2 * 3 * 1.7 / 6, rel=1e-12)


@pytest.mark.parametrize("shape", ["hexahedron", "tetrahedron"])
def test_pressure_load_is_the_gradient_of_the_volume(shape):
    if shape == "hexahedron":
        x, conn, _ = _hexahedron(seed=4, n=2)
    else:
        x = np.array([[0, 0, 0], [2, 0, 0], [0, 3, 0], [0.5, 0.4, 1.7]], float)
        conn = np.array([[0, 2, 1, 1], [0, 1, 3, 3], [1, 2, 3, 3], [0, 3, 2, 2]], np.int64)
    e = np.arange(len(conn))
    st = np.zeros((1, NFS))
    st[0, FS_P] = 1.0
    f = np.zeros((len(x), 6))
    apply_cell_pressure(conn, x, e, np.ones(len(e)), np.zeros(len(e), np.int64), st, f)
    h = 1e-6
    fd = np.zeros((len(x), 3))
    for i in range(len(x)):
        for d in range(3):
            xp, xm = x.copy(), x.copy()
            xp[i, d] += h
            xm[i, d] -= h
            fd[i, d] = (_volume(conn, xp) - _volume(conn, xm)) / (2 * h)
    assert np.allclose(f[:, :3], fd, rtol=0, atol=1e-8 * np.abs(fd).max())
    assert np.allclose(f[:, :3].sum(axis=0), 0.0, atol=1e-12)   # a closed surface: no net force


def _history(res, *names):
    with h5py.File(res.out_dir / "results.h5") as f:
        h = f["histories"]
        return [h[n][:] for n in names]


def _membrane_pressure(lam, A0, V0):
    """Gauge pressure of the uniformly inflated faceted neo-Hookean sphere (virtual work:
    p dV = dW with V = lam^3 V0 and W = A0 t0 mu (2 lam^2 + lam^-4 - 3) / 2)."""
    return 2.0 * MU * T0 * A0 / (3.0 * V0) * (1.0 / lam - lam ** -7)


@pytest.fixture(scope="module")
def sphere_A0():
    m = sphere_mesh(R0, DIV)
    return float(element_areas(m.x, m.conn).sum())


@pytest.mark.parametrize("law", ["isothermal", "adiabatic"])
def test_balloon_inflated_by_mass_inflow_follows_the_membrane_curve(tmp_path, sphere_A0, law):
    deck = load_deck(FIX / "balloon.yaml", [f"fluid_cells.gas.gas.law={law}"])
    res = run_deck(deck, tmp_path, progress=False)
    assert res.status == "completed"
    assert res.energies["relative_error"] < 1e-3
    t, p, V, m, T, W = _history(res, "time", "fluid/gas/pressure", "fluid/gas/volume",
                                "fluid/gas/mass", "fluid/gas/temperature", "fluid/gas/work")
    lam = (V / V[0]) ** (1 / 3)
    assert lam[-1] > 1.45                                   # past the maximum at 1.383
    ref = _membrane_pressure(lam, sphere_A0, V[0])
    k = lam > 1.05                                          # after the start-up transient
    assert np.max(np.abs(p[k] / ref[k] - 1)) < 0.01
    # mass: the inflow curve integrated (ramp 0 -> 1.2e-5 kg/ms over 10 ms)
    rate = 1.2e-5
    assert m[-1] - m[0] == pytest.approx(rate * (t[-1] - 5.0), rel=1e-9)
    pabs = p + 1.01325e-4
    dW = np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(V))
    assert W[-1] == pytest.approx(dW, rel=2e-3)             # work = int p dV
    if law == "isothermal":
        assert np.allclose(T, 293.15, rtol=1e-12)
        assert np.allclose(pabs * V, m * 287.05 * 293.15, rtol=1e-12)
    else:
        # energy of the gas: U - U0 = c_p T_in (m - m0) - int p_abs dV
        g, R, Tin = 1.4, 287.05, 293.15
        U = m * R * T / (g - 1)
        work = np.concatenate([[0], np.cumsum(0.5 * (pabs[1:] + pabs[:-1]) * np.diff(V))])
        rhs = g * R / (g - 1) * Tin * (m - m[0]) - work
        assert np.max(np.abs(U - U[0] - rhs)) < 2e-3 * np.max(np.abs(U - U[0]))
        assert T[-1] > Tin + 1.0      # the inflow's flow work p v heats the gas above T_in


def test_sealed_adiabatic_balloon_settles_on_the_adiabat(tmp_path, sphere_A0):
    p0 = 1.01325e-4 + 3.0e-5                          # 30 kPa over ambient, no inflow
    deck = load_deck(FIX / "balloon.yaml", ["fluid_cells.gas.gas.law=adiabatic",
                                            "fluid_cells.gas.gas.inflow=null",
                                            f"fluid_cells.gas.gas.initial_pressure={p0}",
                                            "loads.damping.0.q=1.0", "control.end_time=60"])
    res = run_deck(deck, tmp_path, progress=False)
    assert res.status == "completed"
    p, V, m = _history(res, "fluid/gas/pressure", "fluid/gas/volume", "fluid/gas/mass")
    pabs = p + 1.01325e-4
    assert np.allclose(m, m[0], rtol=1e-14)
    assert np.allclose(pabs * V ** 1.4, p0 * V[0] ** 1.4, rtol=1e-4)
    lam_eq = brentq(lambda lam: p0 * lam ** (-4.2) - 1.01325e-4
                    - _membrane_pressure(lam, sphere_A0, V[0]), 1.0, 2.0)
    assert (V[-1] / V[0]) ** (1 / 3) == pytest.approx(lam_eq, rel=2e-3)


def test_stiff_gas_breathing_mode_matches_the_one_degree_of_freedom_ode(tmp_path, sphere_A0):
    """A sealed balloon in 5 MPa gas, 10 kPa over ambient at the start: the gas is stiffer than
    the membrane (its breathing mode would be unstable at the shells' own step). Uniform
    scaling x = lam x0 gives I lam'' = (p(lam) - p_amb) 3 lam^2 V0 - A0 t0 mu (2 lam -
    2 lam^-5) - q I lam', p V^gamma = const, I = sum m R0^2 (solve_ivp)."""
    from scipy.integrate import solve_ivp
    pamb, g, q = 5.0e-3, 1.4, 0.2
    p0 = pamb + 1.0e-5
    deck = load_deck(FIX / "balloon.yaml", ["fluid_cells.gas.gas.law=adiabatic",
                                            "fluid_cells.gas.gas.inflow=null",
                                            f"fluid_cells.gas.gas.initial_pressure={p0}",
                                            f"fluid_cells.gas.ambient_pressure={pamb}",
                                            f"loads.damping.0.q={q}", "control.end_time=10",
                                            "output.histories.every=0.05",
                                            "control.dt_scale=0.3"])   # accurate: omega dt ~ 0.6
    model = build_model(deck)
    res = run_deck(deck, tmp_path, progress=False)
    assert res.status == "completed"
    assert res.energies["relative_error"] < 0.01
    t, V, dt = _history(res, "time", "fluid/gas/volume", "dt")
    V0 = V[0]
    inertia = float(model.mass.sum()) * R0 ** 2

    def rhs(_, y):
        lam, w = y
        p = p0 * lam ** (-3 * g)
        f = (p - pamb) * 3 * lam ** 2 * V0 - sphere_A0 * T0 * MU * (2 * lam - 2 * lam ** -5)
        return [w, f / inertia - q * w]

    ode = solve_ivp(rhs, (0, t[-1]), [1.0, 0.0], t_eval=t, rtol=1e-10, atol=1e-13)
    lam = (V / V0) ** (1 / 3)
    amp = np.max(np.abs(ode.y[0] - 1))
    assert amp > 1e-4

    def period(y):                                  # mean period from the upward crossings
        z = y - y[len(y) // 2:].mean()
        up = np.flatnonzero((z[:-1] < 0) & (z[1:] >= 0))
        tc = t[up] - z[up] * (t[up + 1] - t[up]) / (z[up + 1] - z[up])
        return (tc[-1] - tc[0]) / (len(tc) - 1)
    # central differences shorten a period T by asin(w dt / 2) / (w dt / 2), w = 2 pi / T
    wdt = 2 * np.pi / period(ode.y[0]) * dt[-1]
    T_cd = period(ode.y[0]) * (wdt / 2) / np.arcsin(wdt / 2)
    first = t < 0.6 * period(ode.y[0])             # the first swing
    print("breathing mode: period FE / (ODE, central differences)", period(lam) / T_cd,
          "first peak FE / ODE", (lam[first].max() - 1) / (ode.y[0][first].max() - 1))
    assert period(lam) == pytest.approx(T_cd, rel=0.003)
    assert lam[first].max() - 1 == pytest.approx(ode.y[0][first].max() - 1, rel=0.02)
    # the step followed the gas: 1/dt^2 = 1/dt_elem^2 + omega^2/4, omega^2 = 3 gamma p / (R rho t)
    dt_elem = float(np.min(model.dt_elem0))
    w2 = g * p0 / V0 * sphere_A0 ** 2 / float(model.mass.sum())
    assert dt[1] == pytest.approx(0.3 / np.sqrt(1 / dt_elem ** 2 + w2 / 4), rel=0.02)
    # at dt_scale 0.9 that step is stable; the shells' own step is not (omega dt = 2.4)
    from afpform.errors import SolverError
    from afpform.solver.integrator import Integrator
    it = Integrator(model, dt_scale=0.9)
    it.advance(10.0)
    assert np.max(np.abs(it.state.x)) < 1.01 * R0
    with pytest.raises(SolverError):
        Integrator(model, dt_fixed=0.9 * dt_elem).advance(10.0)


def fvk_square_membrane(qhat, nu, n=32):
    """Centre deflection w0 / a of a square membrane [-a, a]^2 clamped at its edges under the
    pressure q, qhat = q a / (E h) (Foppl-von Karman membrane, no bending): the minimum of its
    energy on n x n squares of four linear triangles each (L-BFGS). Returns (w0 / a, volume
    / a^3)."""
    s = np.linspace(-1, 1, n + 1)
    X, Y = np.meshgrid(s, s)
    c = 0.5 * (s[:-1] + s[1:])
    CX, CY = np.meshgrid(c, c)
    xy = np.vstack([np.stack([X.ravel(), Y.ravel()], 1), np.stack([CX.ravel(), CY.ravel()], 1)])
    tris = []
    for j in range(n):
        for i in range(n):
            mid = (n + 1) ** 2 + j * n + i
            a, b = j * (n + 1) + i, j * (n + 1) + i + 1
            cc, d = b + n + 1, a + n + 1
            tris += [(a, b, mid), (b, cc, mid), (cc, d, mid), (d, a, mid)]
    T = np.array(tris)
    P = xy[T]
    A2 = ((P[:, 1, 0] - P[:, 0, 0]) * (P[:, 2, 1] - P[:, 0, 1])
          - (P[:, 2, 0] - P[:, 0, 0]) * (P[:, 1, 1] - P[:, 0, 1]))
    A = 0.5 * A2
    Bx = np.stack([P[:, 1, 1] - P[:, 2, 1], P[:, 2, 1] - P[:, 0, 1], P[:, 0, 1] - P[:, 1, 1]], 1)
    By = np.stack([P[:, 2, 0] - P[:, 1, 0], P[:, 0, 0] - P[:, 2, 0], P[:, 1, 0] - P[:, 0, 0]], 1)
    Bx, By = Bx / A2[:, None], By / A2[:, None]
    nn = len(xy)
    free = np.flatnonzero(np.max(np.abs(xy), axis=1) < 1 - 1e-12)
    load = np.zeros(nn)
    np.add.at(load, T, np.repeat(A[:, None] / 3, 3, 1))
    D = 1.0 / (1.0 - nu ** 2)

    def energy(z):
        U = np.zeros((3, nn))
        U[:, free] = z.reshape(3, -1)
        u, v, w = U[0][T], U[1][T], U[2][T]
        wx, wy = (Bx * w).sum(1), (By * w).sum(1)
        exx = (Bx * u).sum(1) + 0.5 * wx ** 2
        eyy = (By * v).sum(1) + 0.5 * wy ** 2
        g = (By * u).sum(1) + (Bx * v).sum(1) + wx * wy
        Nx, Ny, Nxy = D * (exx + nu * eyy), D * (eyy + nu * exx), D * 0.5 * (1 - nu) * g
        E = np.sum(0.5 * A * (Nx * exx + Ny * eyy + Nxy * g)) - qhat * load @ U[2]
        G = np.zeros((3, nn))
        np.add.at(G[0], T, A[:, None] * (Nx[:, None] * Bx + Nxy[:, None] * By))
        np.add.at(G[1], T, A[:, None] * (Ny[:, None] * By + Nxy[:, None] * Bx))
        np.add.at(G[2], T, A[:, None] * ((Nx * wx + Nxy * wy)[:, None] * Bx
                                         + (Ny * wy + Nxy * wx)[:, None] * By))
        G[2] -= qhat * load
        return E, G[:, free].ravel()

    z0 = np.zeros((3, len(free)))
    z0[2] = 0.8 * qhat ** (1 / 3) * (1 - xy[free, 0] ** 2) * (1 - xy[free, 1] ** 2)
    r = minimize(energy, z0.ravel(), jac=True, method="L-BFGS-B",
                 options={"maxiter": 20000, "maxcor": 30, "gtol": 1e-14, "ftol": 1e-16})
    w = np.zeros(nn)
    w[free] = r.x.reshape(3, -1)[2]
    return w[np.argmin(np.linalg.norm(xy, axis=1))], float(load @ w)


def test_square_membrane_under_pressure_matches_the_membrane_solution(tmp_path):
    a, E, h, nu, q = 100.0, 3.0, 0.1, 0.3, 5.85e-6
    w_ref, vol_ref = fvk_square_membrane(q * a / (E * h), nu)
    assert w_ref / (q * a / (E * h)) ** (1 / 3) == pytest.approx(0.722, abs=0.002)
    res = run_deck(load_deck(FIX / "square_membrane.yaml"), tmp_path, progress=False)
    assert res.status == "completed"
    w, V, p = _history(res, "nodes/centre/displacement", "fluid/air/volume", "fluid/air/pressure")
    assert p[-1] == pytest.approx(q)
    assert abs(V[0]) < 1e-6                     # the membrane lies on its wall
    assert w[-1, 0, 2] / (a * w_ref) == pytest.approx(1.0, abs=0.03)
    assert V[-1] / (a ** 3 * vol_ref) == pytest.approx(1.0, abs=0.03)


# ----------------------------------------------------------------------- deck errors at build
BALLOON = (FIX / "balloon.yaml").read_text()


def _build(tmp_path, text):
    p = tmp_path / "deck.yaml"
    p.write_text(text)
    return build_model(load_deck(p))


def test_cell_of_shells_is_oriented_outward_automatically(tmp_path):
    import meshio
    m = sphere_mesh(10.0, 3)
    meshio.write_points_cells(tmp_path / "inward.vtu", m.x, [("quad", m.conn[:, ::-1])])
    text = BALLOON.replace("mesh: {sphere: {radius: 50, divisions: 10}}",
                           "mesh: {file: {path: inward.vtu}}")
    model = _build(tmp_path, text)
    assert model.fc_st0[0, 0] == pytest.approx(_volume(m.conn, m.x), rel=1e-12)
    assert np.all(model.fc_esign == -1.0)


def test_open_or_twisted_cells_are_errors(tmp_path):
    import meshio
    m = sphere_mesh(10.0, 3)
    conn = m.conn.copy()
    meshio.write_points_cells(tmp_path / "open.vtu", m.x, [("quad", conn[1:])])
    with pytest.raises(DeckError, match="is not closed: 4 shell edges"):
        _build(tmp_path, BALLOON.replace("mesh: {sphere: {radius: 50, divisions: 10}}",
                                         "mesh: {file: {path: open.vtu}}"))
    conn[0] = conn[0, ::-1]
    meshio.write_points_cells(tmp_path / "twisted.vtu", m.x, [("quad", conn)])
    with pytest.raises(DeckError, match="not consistently oriented") as info:
        _build(tmp_path, BALLOON.replace("mesh: {sphere: {radius: 50, divisions: 10}}",
                                         "mesh: {file: {path: twisted.vtu}}"))
    assert info.value.keypath == ("fluid_cells", "gas", "boundary")


def test_inward_normals_with_a_wall_and_a_flat_gas_cell_are_errors(tmp_path):
    text = (FIX / "square_membrane.yaml").read_text()
    low = text.replace("origin: [0, 0, 5], normal", "origin: [0, 0, 0], normal")
    with pytest.raises(DeckError, match=r"encloses a volume of -6666.* its normals point into "
                                        r"the gas \(turn the pieces that do with flip: true\)\n"):
        _build(tmp_path, low.replace("{part: film}, {part: wall}", "{part: film, flip: true}, "
                                     "{part: wall}"))
    gas = text.replace("""pressure: {value: "5.85 kPa", curve: ramp}""", "gas: {}")
    with pytest.raises(DeckError, match="a gas needs a volume > 0"):
        _build(tmp_path, gas)


def test_open_bladder_fed_from_a_reservoir_through_a_regulator(tmp_path):
    """The clamped square membrane as an open gas cell: 1 l of air (the reservoir) plus the
    volume the membrane sweeps, filled until the regulator closes at 5.85 kPa. It settles
    at that pressure with the bulge of the prescribed-pressure run (the FvK reference), and
    p V = m R T holds with V = 1 l + the bulge."""
    text = (FIX / "square_membrane.yaml").read_text()
    text = text.replace("""    boundary: [{part: film}, {part: wall}]
    pressure: {value: "5.85 kPa", curve: ramp}""", """    boundary: [{part: film}]
    initial_volume: 1 l
    gas: {inflow: {rate: "10 g/s", max_pressure: "5.85 kPa"}}""")
    text = text.replace("control: {end_time: 40}", "control: {end_time: 60}")
    p = tmp_path / "open.yaml"
    p.write_text(text)
    res = run_deck(load_deck(p), tmp_path / "out", progress=False)
    assert res.status == "completed"
    w, V, pg, m = _history(res, "nodes/centre/displacement", "fluid/air/volume",
                           "fluid/air/pressure", "fluid/air/mass")
    assert V[0] == pytest.approx(1e6, rel=1e-12)
    assert pg[-1] == pytest.approx(5.85e-6, rel=0.01)        # the regulator's overshoot
    a, E, h = 100.0, 3.0, 0.1
    w_ref, vol_ref = fvk_square_membrane(pg[-1] * a / (E * h), 0.3)
    assert w[-1, 0, 2] / (a * w_ref) == pytest.approx(1.0, abs=0.03)
    assert (V[-1] - V[0]) / (a ** 3 * vol_ref) == pytest.approx(1.0, abs=0.03)
    assert (pg[-1] + 1.01325e-4) * V[-1] == pytest.approx(m[-1] * 287.05 * 293.15, rel=1e-12)


def test_open_cell_needs_a_held_edge_and_closed_cells_no_initial_volume(tmp_path):
    text = (FIX / "square_membrane.yaml").read_text()
    opened = text.replace("""    boundary: [{part: film}, {part: wall}]
    pressure: {value: "5.85 kPa", curve: ramp}""", """    boundary: [{part: film}]
    initial_volume: 1 l
    gas: {}""")
    loose = opened.replace("  - {set: top, fix: translations}\n", "")
    with pytest.raises(DeckError, match=r"free edge of fluid cell 'air' must be held .* 39 of "
                                        r"its 160 edge nodes are not"):
        _build(tmp_path, loose)
    walls = opened.replace("boundary: [{part: film}]", "boundary: [{part: film}, {part: wall}]")
    with pytest.raises(DeckError, match="has rigid walls: its volume is computed"):
        _build(tmp_path, walls)
    closed = BALLOON.replace("      law: isothermal", "      law: isothermal\n").replace(
        "    gas:\n", "    initial_volume: 1 l\n    gas:\n")
    with pytest.raises(DeckError, match="is closed: its volume is computed"):
        _build(tmp_path, closed)
