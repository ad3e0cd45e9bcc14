"""Selective mass scaling (physics.selective_mass) against independent references: the added
mass matrix assembled here element by element, numpy's solve of the coupled system, the
generalized eigenvalues of the shells' stiffness (finite differences of the element forces)
and mass (scipy), momentum and energy conservation, and beam theory's first bending period."""

import numpy as np
import pytest
from scipy.linalg import eigh

from afpform.model.build import add_constraints, selective_mass_fields, shell_model
from afpform.model.mesh import plate_mesh
from afpform.physics import bundles as B
from afpform.physics.loads import BC_FIXED, BC_VELOCITY
from afpform.physics.selective_mass import (
    apply_matrix,
    fixed_translations,
    node_elements,
    selective_mass_update,
)
from afpform.physics.shell_bt import REF_A0, REF_RHO, REF_T0, shell_forces
from afpform.solver import kernels as K
from afpform.solver.bundles import fill, shell_force_args
from afpform.solver.integrator import Integrator
from afpform.solver.state import init_state
from tests.helpers import STEEL, diamond_strip, set_point_loads, strip
from tests.verification.test_afp_ud import afp_card


def _added_mass_matrix(model, beta):
    """Lambda (n,n) per translation direction, assembled from its definition: c_e (I - J/n_e)
    on the element's nodes, c_e = beta m_e / n_e."""
    n = model.n_nodes
    lam = np.zeros((n, n))
    for e, c in enumerate(model.conn):
        nodes = np.unique(c)
        k = len(nodes)
        me = model.eref[e, REF_RHO] * model.eref[e, REF_T0] * model.eref[e, REF_A0]
        lam[np.ix_(nodes, nodes)] += beta * me / k * (np.eye(k) - np.ones((k, k)) / k)
    return lam


def _mixed_model(beta):
    x, conn = diamond_strip(3, 2, 2.0)          # quads and triangles
    model = shell_model(x, conn, STEEL, 0.5, sms_beta=beta)
    return model


def test_added_mass_matrix_is_the_assembled_one_and_leaves_translations_alone():
    beta = 3.0
    model = _mixed_model(beta)
    assert (model.conn[:, 3] == model.conn[:, 2]).any() and (model.conn[:, 3] != model.conn[:, 2]).any()
    n = model.n_nodes
    rng = np.random.default_rng(0)
    dm = model.mass * (1.0 + rng.uniform(0.0, 0.2, n))
    A = np.diag(dm) + _added_mass_matrix(model, beta)
    p = rng.normal(size=(n, 3))
    out = np.zeros((n, 3))
    pbar = np.zeros((model.n_elems, 4))
    ptr, elem = node_elements(model.conn, n)
    pq = apply_matrix(ptr, elem, model.conn, model.eref, beta, dm, p, pbar, out)
    assert np.abs(out - A @ p).max() < 1e-12 * np.abs(A @ p).max()
    assert pq == pytest.approx(np.sum(p * (A @ p)), rel=1e-12)
    # a uniform translation carries the lumped mass only: momentum and 1/2 m v^2 unchanged
    apply_matrix(ptr, elem, model.conn, model.eref, beta, dm, np.ones((n, 3)), pbar, out)
    assert np.abs(out - dm[:, None]).max() < 1e-12 * dm.max()
    # every element mode orthogonal to its translation has the mass (1 + beta) m_e / n_e
    e = 0
    nodes = np.unique(model.conn[e])
    single = shell_model(model.x0[nodes], np.searchsorted(nodes, model.conn[e:e + 1]), STEEL, 0.5,
                         sms_beta=beta)
    lam = _added_mass_matrix(single, beta) + np.diag(single.mass)
    ev = np.sort(np.linalg.eigvalsh(lam))
    me = single.mass.sum()
    assert ev[0] == pytest.approx(me / len(nodes), rel=1e-12)
    assert ev[1:] == pytest.approx((1.0 + beta) * me / len(nodes), rel=1e-12)


def _update(model, s, qnode, dt, vold, v, refresh):
    """One call of the solve (v changed in place) at t = 0 with dt = dt_prev; its iterations."""
    nodes = fill(B.Nodes, model, s, mass=model.mass, qnode=qnode, vold=vold, v=v)
    return selective_mass_update(fill(B.SelectiveMass, model, s), nodes,
                                 fill(B.Constraints, model, s), fill(B.Shells, model, s),
                                 fill(B.Tables, model, s), 0.0, dt, dt, refresh)


def test_solve_matches_numpy_with_constrained_translations_and_their_reactions():
    """One velocity update: the coupled system solved with fixed and moving translations, the
    free velocity handed to apply_constraints giving the support's force."""
    beta = 4.0
    model = _mixed_model(beta)
    n = model.n_nodes
    fixed = np.array([0, 1])
    moving = np.array([n - 1])
    add_constraints(model, fixed, ["ux", "uz"])
    add_constraints(model, moving, ["uy"], kind="velocity", scale=0.3)   # curve -1: constant
    selective_mass_fields(model, beta, tol=1e-13, maxit=500)
    rng = np.random.default_rng(1)
    qnode = np.zeros((n, 2))
    qnode[:, 0] = rng.uniform(0.0, 0.5, n)
    dt = dta = 1e-3
    vold = rng.normal(size=(n, 3))
    v = vold + rng.normal(size=(n, 3))            # the lumped update's result
    dm = (1.0 + 0.5 * qnode[:, 0] * dta) * model.mass
    b = dm[:, None] * (v - vold)
    A = np.diag(dm) + _added_mass_matrix(model, beta)
    # reference: Dirichlet rows at the constrained DOFs, per direction
    dv = np.zeros((n, 3))
    dv[moving, 1] = 0.3 - vold[moving, 1]
    for node, d in [(k, 0) for k in fixed] + [(k, 2) for k in fixed]:
        dv[node, d] = -vold[node, d]
    fix = fixed_translations(n, model.bc_node, model.bc_dof, model.mass)
    for d in range(3):
        f = fix[:, d] == 0
        c = ~f
        dv[f, d] = np.linalg.solve(A[np.ix_(f, f)], b[f, d] - A[np.ix_(f, c)] @ dv[c, d])
    reaction = (A @ dv - b) / dta
    s = init_state(model)
    vnew = v.copy()
    its = _update(model, s, qnode, dt, vold, vnew, True)
    assert 0 < its < 500
    free = fix == 0
    assert np.abs((vnew - vold - dv)[free]).max() < 1e-10 * np.abs(dv).max()
    # at the constrained DOFs: v_t - R dta / ((1 + h) m), so that apply_constraints' reaction
    # m (1 + h) (v_t - v_f) / dta is R
    vt = vold + dv
    got_r = dm[:, None] * (vt - vnew) / dta
    assert np.abs((got_r - reaction)[~free]).max() < 1e-9 * np.abs(reaction[~free]).max()
    assert model.bc_type.tolist().count(BC_VELOCITY) == 1 and BC_FIXED in model.bc_type
    # no force and constraints at their targets: nothing to solve, nothing moves
    vold[fixed, 0] = vold[fixed, 2] = 0.0
    vold[moving, 1] = 0.3
    vnew = vold.copy()
    its = _update(model, s, qnode, dt, vold, vnew, False)
    assert its == 0 and np.array_equal(vnew, vold)


def _stiffness(model, eps=1e-7):
    """K (6n, 6n) of the shells at the reference state, column by column from the element
    forces of a unit rate over one step (the rate form starts from zero stress)."""
    n = model.n_nodes
    K = np.zeros((6 * n, 6 * n))
    dt = 1.0
    for i in range(6 * n):
        s = init_state(model)
        node, d = divmod(i, 6)
        if d < 3:
            s.v[node, d] = eps / dt
            s.x[node, d] += eps
        else:
            s.w[node, d - 3] = eps / dt
        shell_forces(*shell_force_args(model, s, dt))
        f = np.zeros((n, 6))
        for a in range(4):
            np.add.at(f, model.conn[:, a], s.fe[:, a, :])
        K[:, i] = f.reshape(-1) / eps
    return 0.5 * (K + K.T)


def _critical_step(model, beta):
    """2 / omega_max of (K, M) with M = lumped + Lambda on the translations and the nodal
    rotational inertia (scipy), and the solver's estimate sqrt(1 + beta) min dt_e."""
    n = model.n_nodes
    K = _stiffness(model)
    M = np.zeros((6 * n, 6 * n))
    lam = _added_mass_matrix(model, beta)
    for d in range(3):
        idx = np.arange(n) * 6 + d
        M[np.ix_(idx, idx)] = np.diag(model.mass) + lam
        M[idx + 3, idx + 3] = model.inertia
    w2 = eigh(K, M, eigvals_only=True)[-1]
    s = init_state(model)
    shell_forces(*shell_force_args(model, s, 0.0))
    return 2.0 / np.sqrt(w2), np.sqrt(1.0 + beta) * float(s.dte.min())


@pytest.mark.parametrize("card", [STEEL, afp_card(fibre={"E1": 2.5})], ids=["steel", "afp_ud"])
def test_stable_step_grows_by_sqrt_one_plus_beta_and_the_estimate_bounds_it(card):
    m = plate_mesh((12.0, 8.0), elements=(4, 3))
    x = m.x.copy()
    x[5, :2] += (0.4, -0.3)                        # one distorted interior node
    out = {}
    for beta in (0.0, 3.0):
        model = shell_model(x, m.conn, card, 0.5, sms_beta=beta)
        out[beta] = _critical_step(model, beta)
    for crit, est in out.values():
        assert est <= crit                         # the element bound holds
        assert est > 0.4 * crit                    # and is not far below it
    ratio = out[3.0][0] / out[0.0][0]
    assert 0.9 * 2.0 < ratio <= 2.0 * (1 + 1e-9)


def test_free_plate_keeps_the_momentum_of_the_impulse_and_its_energy():
    """A point load on a free plate: the lumped momentum sum m v is F t (the added mass carries
    none). Released with a twisting velocity and no load: kinetic (with the added mass's) plus
    internal energy stay what they were."""
    beta = 3.0
    m = plate_mesh((20.0, 10.0), elements=(8, 4))
    model = shell_model(m.x, m.conn, STEEL, 1.0, sms_beta=beta)
    F = np.array([2e-4, -1e-4, 5e-4])
    set_point_loads(model, [0], [*F, 0.0, 0.0, 0.0])
    selective_mass_fields(model, beta, tol=1e-12)
    it = Integrator(model)
    it.advance(2.0)
    s = it.state
    t_half = it.time - 0.5 * it.dt
    p = (model.mass[:, None] * s.v).sum(axis=0)
    assert np.abs(p - F * t_half).max() < 1e-8 * np.abs(F * t_half).max()
    assert s.sc[K.SC_SMS_IT] > 0                          # iterations counted

    # thin (0.1 mm): the twist's period is some 240 lumped steps, so that the mid-step kinetic
    # energy's own error (about (omega dt)^2) stays small
    model = shell_model(m.x, m.conn, STEEL, 0.1, sms_beta=beta)
    selective_mass_fields(model, beta, tol=1e-12)
    it = Integrator(model)
    xc = m.x - m.x.mean(axis=0)
    # a twist (relative motion) with the spins that leave no transverse shear rate
    it.state.v[:, 2] = 1e-4 * xc[:, 0] * xc[:, 1]
    it.state.w[:, 0] = 1e-4 * xc[:, 0]
    it.state.w[:, 1] = -1e-4 * xc[:, 1]
    vz = it.state.v[:, 2]
    e0 = (0.5 * np.sum(model.mass * vz ** 2) + 0.5 * vz @ _added_mass_matrix(model, beta) @ vz
          + 0.5 * np.sum(model.inertia[:, None] * it.state.w ** 2))
    assert e0 > 1.2 * 0.5 * np.sum(model.mass * vz ** 2)
    it.advance(1e-9)
    assert it.state.sc[K.SC_E0] == pytest.approx(e0, rel=1e-12)
    most = 0.0
    for tt in np.linspace(0.02, 1.0, 50):
        it.advance(tt)
        en = it.energies()
        most = max(most, en["internal"])
        assert abs(en["kinetic"] + en["internal"] + en["hourglass"] - e0) < 5e-3 * e0
    assert most > 0.5 * e0                       # the energy went back and forth


def test_cantilever_first_bending_period_is_kept_with_half_the_steps():
    """A strip released with the velocity of the first beam mode: its period against Euler-
    Bernoulli's 2 pi / ((1.8751)^2 sqrt(E I / (rho A L^4))), with and without beta = 3."""
    L, b, t = 100.0, 10.0, 1.0
    E, rho = 210.0, 7.85e-6
    card = {"type": "elastic", "density": rho, "E": E, "nu": 0.0}
    k1 = 1.8751040687 / L
    period = 2 * np.pi / (k1 ** 2 * np.sqrt(E * t ** 2 / (12.0 * rho)))
    res = {}
    for beta in (0.0, 3.0):
        model, mesh, root, tip = strip(L, b, 20, 2, card, t, sms_beta=beta)
        if beta:
            selective_mass_fields(model, beta)
        it = Integrator(model)
        xs = mesh.x[:, 0]
        sig = (np.cosh(k1 * L) + np.cos(k1 * L)) / (np.sinh(k1 * L) + np.sin(k1 * L))
        phi = (np.cosh(k1 * xs) - np.cos(k1 * xs) - sig * (np.sinh(k1 * xs) - np.sin(k1 * xs)))
        dphi = k1 * (np.sinh(k1 * xs) + np.sin(k1 * xs) - sig * (np.cosh(k1 * xs) - np.cos(k1 * xs)))
        it.state.v[:, 2] = 1e-3 * phi / np.abs(phi).max()
        it.state.w[:, 1] = -1e-3 * dphi / np.abs(phi).max()
        ts = np.linspace(0.0, 1.6 * period, 801)
        z = []
        for tt in ts[1:]:
            it.advance(tt)
            z.append(it.state.x[tip, 2].mean())
        z = np.array(z)
        cross = [i for i in range(1, len(z)) if z[i - 1] > 0.0 >= z[i] or z[i - 1] < 0.0 <= z[i]]
        tc = [ts[1:][i - 1] + (ts[1] - ts[0]) * z[i - 1] / (z[i - 1] - z[i]) for i in cross]
        res[beta] = (2.0 * (tc[1] - tc[0]), it.steps)
    for beta, (T, _) in res.items():
        assert T == pytest.approx(period, rel=0.03), beta
    assert res[3.0][0] == pytest.approx(res[0.0][0], rel=0.01)
    assert res[3.0][1] < 0.55 * res[0.0][1]


def test_deck_switch_ties_refused_and_the_step(tmp_path):
    """control.selective_mass_scaling from a deck: with ties a located deck error; on a plate
    the run's step is sqrt(1 + beta) times the lumped one and the iterations are reported."""
    from afpform.deck import load_deck
    from afpform.errors import DeckError
    from afpform.solver.setup import build_model
    from tests.verification.test_ties import frame_deck
    with pytest.raises(DeckError) as info:
        frame_deck(tmp_path)  # builds: no selective mass
        p = tmp_path / "frame.yaml"
        p.write_text(p.read_text().replace("control: {", "control: {selective_mass_scaling: "
                                           "{beta: 2}, "))
        build_model(load_deck(p))
    msg = str(info.value)
    assert "control.selective_mass_scaling" in msg and "ties" in msg and "frame.yaml" in msg
    text = """afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210.0, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [20, 10], elements: [8, 4]}}
    section: {material: steel, thickness: 0.5}
sets:
  edge: {part: plate, select: {edge: xmin}}
boundary:
  - {set: edge, fix: all}
loads:
  gravity: {acceleration: [0, 0, -9.81e-3]}
control: {end_time: 0.5%s}
"""
    steps = {}
    for beta, extra in ((0.0, ""), (3.0, ", selective_mass_scaling: {beta: 3}")):
        p = tmp_path / f"plate{int(beta)}.yaml"
        p.write_text(text % extra)
        it = Integrator(build_model(load_deck(p)))
        it.advance(0.5)
        steps[beta] = (it.dt, it.steps, it.state.sc[K.SC_SMS_IT])
    assert steps[3.0][0] == pytest.approx(2.0 * steps[0.0][0], rel=1e-3)
    assert steps[0.0][2] == 0 and steps[3.0][2] > steps[3.0][1]
