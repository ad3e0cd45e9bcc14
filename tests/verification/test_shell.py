"""Belytschko-Tsay shell and explicit integrator against independent references."""

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid, solve_bvp

from afpform.model.build import add_constraints, shell_model
from afpform.model.mesh import plate_mesh
from afpform.physics.shell_bt import reference_frame_data, shell_forces
from afpform.solver.bundles import shell_force_args
from afpform.solver.integrator import Integrator
from afpform.solver.state import init_state
from tests.helpers import STEEL, distorted_patch, set_damping, set_point_loads, strip


def _evaluate(model, state, dt_prev=0.0):
    """One internal-force evaluation at state.x; returns nodal internal forces (n,6)."""
    shell_forces(*shell_force_args(model, state, dt_prev))
    f = np.zeros((model.n_nodes, 6))
    for a in range(4):
        np.add.at(f, model.conn[:, a], state.fe[:, a, :])
    return f


def _global_membrane_stress(model, state):
    """Element-frame membrane forces rotated to the global x-y frame: (e,2,2)."""
    _, _, _, e1, e2, _ = reference_frame_data(state.x, model.conn)
    N = np.zeros((model.n_elems, 2, 2))
    N[:, 0, 0], N[:, 1, 1] = state.Nm[:, 0], state.Nm[:, 1]
    N[:, 0, 1] = N[:, 1, 0] = state.Nm[:, 2]
    R = np.stack([e1[:, :2], e2[:, :2]], axis=2)     # columns: local axes in global x-y
    return np.einsum("eij,ejk,elk->eil", R, N, R)


def _svk_resultant(G, E, nu, t):
    """Analytic St. Venant-Kirchhoff membrane force per length for x = (I + G) X, plane stress."""
    F = np.eye(2) + G
    Eg = 0.5 * (F.T @ F - np.eye(2))
    c = E / (1 - nu ** 2)
    S = c * np.array([[Eg[0, 0] + nu * Eg[1, 1], (1 - nu) * Eg[0, 1]],
                      [(1 - nu) * Eg[0, 1], Eg[1, 1] + nu * Eg[0, 0]]])
    return t * F @ S @ F.T / np.linalg.det(F)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_membrane_patch_distorted_mesh(seed):
    x0, conn = distorted_patch(seed)
    model = shell_model(x0, conn, STEEL, 1.0)
    s = init_state(model)
    G = np.array([[1.0e-3, 4.0e-4], [-2.0e-4, -5.0e-4]])
    s.x[:, :2] = x0[:, :2] + x0[:, :2] @ G.T
    f = _evaluate(model, s)
    N = _global_membrane_stress(model, s)
    ref = _svk_resultant(G, 210.0, 0.3, 1.0)
    scale = np.abs(ref).max()
    assert np.abs(N - ref).max() < 1e-10 * scale
    inner = (x0[:, 0] > 1e-9) & (x0[:, 0] < 10 - 1e-9) & (x0[:, 1] > 1e-9) & (x0[:, 1] < 10 - 1e-9)
    # uniform stress: interior nodes are in equilibrium to round-off
    assert np.abs(f[inner, :3]).max() < 1e-10 * scale * 10.0


def _rotation(axis, angle):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def test_rigid_translation_and_rotation_give_no_stress():
    x0, conn = distorted_patch(3)
    model = shell_model(x0, conn, STEEL, 1.0)
    s = init_state(model)
    R = _rotation([1.0, 2.0, 0.5], np.pi / 2)
    s.x[:] = x0 @ R.T + np.array([3.0, -7.0, 11.0])
    f = _evaluate(model, s)
    assert np.abs(s.Nm).max() < 1e-12 * 210.0
    assert np.abs(f).max() < 1e-11
    # strained, then rotated 90 degrees: the element-frame stress is unchanged
    G = np.array([[2.0e-3, 1.0e-3], [0.0, -1.0e-3]])
    s.x[:] = x0
    s.x[:, :2] += x0[:, :2] @ G.T
    _evaluate(model, s)
    N_before = s.Nm.copy()
    s.x[:] = s.x @ R.T
    _evaluate(model, s)
    assert np.abs(s.Nm - N_before).max() < 1e-10 * np.abs(N_before).max()


def test_rigid_rotation_through_rates_gives_no_bending():
    """Turn a plate 90 degrees about an in-plane axis in increments with the velocities of the
    rotation: curvature, shear and hourglass rates must stay zero."""
    m = plate_mesh((10.0, 6.0), elements=(5, 3))
    model = shell_model(m.x, m.conn, STEEL, 1.0)
    s = init_state(model)
    axis = np.array([0.3, 1.0, 0.0]) / np.linalg.norm([0.3, 1.0, 0.0])
    omega = 0.5
    n = 400
    dt = (np.pi / 2) / omega / n
    c = m.x.mean(axis=0)
    for k in range(n):
        R = _rotation(axis, omega * dt * (k + 1))
        s.x[:] = (m.x - c) @ R.T + c
        s.w[:] = omega * axis
        s.v[:] = np.cross(omega * axis, s.x - c)
        _evaluate(model, s, dt)
    assert np.abs(s.mom).max() < 1e-12
    assert np.abs(s.qs).max() < 1e-12
    assert np.abs(s.hgq).max() < 1e-12
    assert np.abs(s.Nm).max() < 1e-9


def test_small_deflection_cantilever_matches_beam_theory():
    L, b, t, P = 100.0, 10.0, 1.0, -1.0e-5
    card = {"type": "elastic", "density": 7.85e-6, "E": 210.0, "nu": 0.0}
    model, m, root, tip = strip(L, b, 20, 2, card, t, curves=[([0.0, 20.0, 1e9], [0.0, 1.0, 1.0])])
    set_point_loads(model, tip, [0, 0, P / len(tip), 0, 0, 0], curve=0)
    set_damping(model, 1.0)   # about critical for the first bending mode (omega_1 = 0.53 /ms)
    it = Integrator(model)
    it.advance(40.0)
    w_tip = it.state.x[tip, 2].mean()
    E, G = 210.0, 105.0
    w_ref = P * L ** 3 / (3 * E * b * t ** 3 / 12) + P * L / (5 / 6 * G * b * t)
    assert abs(w_tip / w_ref - 1) < 0.02
    # reaction at the clamp balances the applied load
    assert it.reactions()["root"][2] == pytest.approx(-P, rel=1e-3)


def _elastica_tip(load):
    """Tip position / L of a clamped strip under self-weight, l^3 w / B = load (scipy BVP).

    psi(s) is the slope below horizontal, s from the clamp (s in [0, 1]):
    psi'' = -load (1 - s) cos(psi), psi(0) = 0, psi'(1) = 0.
    """
    s = np.linspace(0.0, 1.0, 401)

    def f(s, y):
        return np.vstack([y[1], -load * (1 - s) * np.cos(y[0])])

    def bc(ya, yb):
        return np.array([ya[0], yb[1]])

    y0 = np.vstack([0.3 * s, 0.3 * (1 - s)])
    sol = solve_bvp(f, bc, s, y0, tol=1e-8, max_nodes=100000)
    assert sol.success
    psi = sol.sol(s)[0]
    return cumulative_trapezoid(np.cos(psi), s)[-1], -cumulative_trapezoid(np.sin(psi), s)[-1]


@pytest.mark.parametrize("load", [8.0, 20.0])
def test_large_deflection_elastica_under_self_weight(load):
    L, b, t, rho, g = 100.0, 10.0, 1.0, 1.0e-6, 9.81e-3
    w = rho * g * t * b
    E = 12 * L ** 3 * w / (load * b * t ** 3)      # so that L^3 w / (E b t^3 / 12) = load
    card = {"type": "elastic", "density": rho, "E": E, "nu": 0.0}
    omega1 = 3.516 * np.sqrt(E * b * t ** 3 / 12 / (rho * b * t * L ** 4))
    T1 = 2 * np.pi / omega1
    model, m, root, tip = strip(L, b, 40, 2, card, t, curves=[([0.0, 3 * T1, 1e9], [0.0, 1.0, 1.0])])
    model.grav = np.array([0.0, 0.0, -g])
    model.grav_curve = 0
    set_damping(model, 1.6 * omega1)
    it = Integrator(model)
    it.advance(5 * T1)
    xr, zr = _elastica_tip(load)
    tip_x = it.state.x[tip, 0].mean() / L
    tip_z = it.state.x[tip, 2].mean() / L
    assert abs(tip_x - xr) < 0.01 and abs(tip_z - zr) < 0.01, (tip_x, xr, tip_z, zr)


def test_simply_supported_plate_frequency_and_energy_conservation():
    a, t = 100.0, 1.0
    E, nu, rho = 210.0, 0.3, 7.85e-6
    n = 20
    m = plate_mesh((a, a), elements=(n, n))
    model = shell_model(m.x, m.conn, STEEL, t)
    x, y = m.x[:, 0], m.x[:, 1]
    on_x = np.flatnonzero(np.isclose(x, 0) | np.isclose(x, a))
    on_y = np.flatnonzero(np.isclose(y, 0) | np.isclose(y, a))
    edge = np.union1d(on_x, on_y)
    add_constraints(model, edge, ["uz"], group="edges")
    add_constraints(model, on_x, ["rx"], group="edges")   # hard simple support: no twist along the edge
    add_constraints(model, on_y, ["ry"], group="edges")
    add_constraints(model, edge, ["ux", "uy"], group="edges")
    it = Integrator(model)
    V = 1.0e-3
    k = np.pi / a
    it.state.v[:, 2] = V * np.sin(k * x) * np.sin(k * y)
    it.state.w[:, 0] = V * k * np.sin(k * x) * np.cos(k * y)      # d(vz)/dy
    it.state.w[:, 1] = -V * k * np.cos(k * x) * np.sin(k * y)     # -d(vz)/dx
    D = E * t ** 3 / (12 * (1 - nu ** 2))
    omega = 2 * k ** 2 * np.sqrt(D / (rho * t))
    T = 2 * np.pi / omega
    centre = int(np.argmin((x - a / 2) ** 2 + (y - a / 2) ** 2))
    times, wc, energy = [], [], []
    nsamp = 40
    for i in range(1, 20 * nsamp + 1):
        it.advance(i * T / nsamp)
        times.append(it.time)
        wc.append(it.state.x[centre, 2])
        en = it.energies()
        energy.append(en["kinetic"] + en["internal"] + en["hourglass"])
    times, wc = np.array(times), np.array(wc)
    # period from the upward zero crossings (linear interpolation)
    sgn = np.sign(wc)
    idx = np.flatnonzero((sgn[:-1] < 0) & (sgn[1:] >= 0))
    tz = times[idx] - wc[idx] * (times[idx + 1] - times[idx]) / (wc[idx + 1] - wc[idx])
    T_sim = np.mean(np.diff(tz))
    assert abs(T_sim / T - 1) < 0.03, (T_sim, T)
    e0 = 0.5 * rho * t * V ** 2 * (a / 2) ** 2        # kinetic energy of the initial mode
    energy = np.array(energy)
    assert abs(energy[0] / e0 - 1) < 0.05
    assert np.abs(energy - energy[0]).max() / energy[0] < 0.01


def _same_parity_chunks_share_no_node(conn, ptr):
    """Independent check of a chunking: node sets of chunks 2i+p and 2j+p are disjoint."""
    sets = [set(conn[ptr[k]:ptr[k + 1]].ravel().tolist()) for k in range(len(ptr) - 1)]
    return all(not (sets[a] & sets[b]) for a in range(len(sets)) for b in range(a + 2, len(sets), 2))


def test_element_chunks_are_race_free_on_plates_and_refused_on_scrambled_meshes():
    from afpform.model.build import element_chunks
    m = plate_mesh((60.0, 40.0), elements=(60, 40))
    ptr, direct = element_chunks(m.conn, len(m.x))
    assert direct and len(ptr) == 33 and ptr[0] == 0 and ptr[-1] == len(m.conn)
    assert _same_parity_chunks_share_no_node(m.conn, ptr)
    # fewer elements: fewer, wider chunks (one row and a half here), still race-free
    m = plate_mesh((48.0, 24.0), elements=(48, 24))
    ptr, direct = element_chunks(m.conn, len(m.x))
    assert direct and len(ptr) == 17 and _same_parity_chunks_share_no_node(m.conn, ptr)
    # a small mesh: one chunk, run serially
    s = plate_mesh((10.0, 10.0), elements=(10, 10))
    assert element_chunks(s.conn, len(s.x))[0].tolist() == [0, 100]
    # elements in random order: every chunk touches every other, no direct scatter
    conn = m.conn[np.random.default_rng(0).permutation(len(m.conn))]
    ptr, direct = element_chunks(conn, len(m.x))
    assert not direct and not _same_parity_chunks_share_no_node(conn, ptr)


def test_direct_scatter_matches_the_gathered_element_forces():
    """Forces added into the nodes by the chunked element loop equal the sum of fe."""
    m = plate_mesh((40.0, 30.0), elements=(40, 30))
    model = shell_model(m.x, m.conn, STEEL, 0.5)
    assert model.direct and len(model.chunk_ptr) > 2
    rng = np.random.default_rng(3)
    s = init_state(model)
    s.x += 0.02 * rng.standard_normal(s.x.shape)
    s.v[:] = 1e-3 * rng.standard_normal(s.v.shape)
    s.w[:] = 1e-3 * rng.standard_normal(s.w.shape)
    s2 = init_state(model)
    for a in ("x", "v", "w"):
        getattr(s2, a)[:] = getattr(s, a)
    f = _evaluate(model, s, 1e-3)
    s2.fint[:] = 123.0                      # must be overwritten, not added to
    shell_forces(*shell_force_args(model, s2, 1e-3, direct=True))
    assert np.abs(f).max() > 0.0
    assert np.abs(s2.fint - f).max() < 1e-12 * np.abs(f).max()
    assert np.array_equal(s.dte, s2.dte) and np.array_equal(s.Nm, s2.Nm)


def test_direct_scatter_and_gather_give_the_same_motion():
    """A vibrating cantilever plate integrated with and without the direct scatter."""
    runs = []
    for direct in (True, False):
        m = plate_mesh((80.0, 20.0), elements=(80, 20))
        model = shell_model(m.x, m.conn, STEEL, 0.5)
        assert len(model.chunk_ptr) > 2
        model.direct = direct
        add_constraints(model, np.flatnonzero(m.x[:, 0] < 1e-9),
                        ["ux", "uy", "uz", "rx", "ry", "rz"])
        it = Integrator(model)
        it.state.v[:, 2] = 0.5 * (m.x[:, 0] / 80.0) ** 2
        it.advance(1e30, 400)
        runs.append(it.state.x - m.x)
    assert np.abs(runs[1][:, 2]).max() > 1e-2
    assert np.abs(runs[0] - runs[1]).max() < 1e-8 * np.abs(runs[1]).max()
