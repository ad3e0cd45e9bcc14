"""Loads, constraints, mass scaling and hourglass control against independent references."""

import numpy as np
import pytest

from afpform.model.build import add_constraints, shell_model
from afpform.model.mesh import plate_mesh
from afpform.physics.shell_bt import shell_forces
from afpform.solver.bundles import shell_force_args
from afpform.solver.integrator import Integrator
from afpform.solver.state import init_state
from tests.helpers import (
    STEEL,
    STEEL_HEAD,
    distorted_patch,
    set_damping,
)


def _clamped_square(n=16, a=100.0, t=1.0, **kw):
    m = plate_mesh((a, a), elements=(n, n))
    model = shell_model(m.x, m.conn, STEEL, t, **kw)
    x, y = m.x[:, 0], m.x[:, 1]
    edge = np.flatnonzero(np.isclose(x, 0) | np.isclose(x, a) | np.isclose(y, 0) | np.isclose(y, a))
    add_constraints(model, edge, ["ux", "uy", "uz", "rx", "ry", "rz"], group="edge")
    centre = int(np.argmin((x - a / 2) ** 2 + (y - a / 2) ** 2))
    return model, m, centre


def test_pressure_on_clamped_plate_equilibrium_and_kirchhoff_deflection():
    a, t, p = 100.0, 1.0, 1.0e-7
    model, m, centre = _clamped_square(20, a, t, curves=[([0.0, 15.0, 1e9], [0.0, 1.0, 1.0])])
    model.pr_elem = np.arange(model.n_elems, dtype=np.int64)
    model.pr_val = np.full(model.n_elems, p)
    model.pr_curve = np.zeros(model.n_elems, dtype=np.int64)
    D = 210.0 * t ** 3 / (12 * (1 - 0.09))
    omega = 36.0 / a ** 2 * np.sqrt(D / (7.85e-6 * t))     # first mode of a clamped square plate
    set_damping(model, 1.5 * omega)
    it = Integrator(model)
    it.advance(30.0)
    # equilibrium: the clamp carries the whole pressure resultant
    assert it.reactions()["edge"][2] == pytest.approx(-p * a * a, rel=2e-3)
    # Timoshenko & Woinowsky-Krieger, table 35: w_max = 0.00126 p a^4 / D
    w_ref = 0.00126 * p * a ** 4 / D
    assert it.state.x[centre, 2] == pytest.approx(w_ref, rel=0.04)


def test_quarter_plate_with_mirror_conditions_equals_the_full_plate():
    """The clamped square under pressure as a quarter: the two inner edges mirror planes
    (x = a/2: ux, ry, rz fixed; y = a/2: uy, rx, rz; the centre node both). Its centre
    deflection is the full plate's (the same nodes, run here) and Timoshenko's, and its clamp
    carries a quarter of the pressure resultant (the quarter decks' symmetry conditions)."""
    a, t, p = 100.0, 1.0, 1.0e-7
    D = 210.0 * t ** 3 / (12 * (1 - 0.09))
    omega = 36.0 / a ** 2 * np.sqrt(D / (7.85e-6 * t))
    ramp = [([0.0, 15.0, 1e9], [0.0, 1.0, 1.0])]
    results = []
    for quarter in (False, True):
        side = a / 2 if quarter else a
        n = 10 if quarter else 20
        m = plate_mesh((side, side), elements=(n, n))
        model = shell_model(m.x, m.conn, STEEL, t, curves=ramp)
        x, y = m.x[:, 0], m.x[:, 1]
        clamp = np.isclose(x, 0) | np.isclose(y, 0)
        if not quarter:
            clamp |= np.isclose(x, a) | np.isclose(y, a)
        add_constraints(model, np.flatnonzero(clamp), ["ux", "uy", "uz", "rx", "ry", "rz"],
                        group="edge")
        if quarter:
            mx, my = np.isclose(x, side) & ~clamp, np.isclose(y, side) & ~clamp
            add_constraints(model, np.flatnonzero(mx & ~my), ["ux", "ry", "rz"], group="mx")
            add_constraints(model, np.flatnonzero(my & ~mx), ["uy", "rx", "rz"], group="my")
            add_constraints(model, np.flatnonzero(mx & my), ["ux", "uy", "rx", "ry", "rz"],
                            group="mc")
        model.pr_elem = np.arange(model.n_elems, dtype=np.int64)
        model.pr_val = np.full(model.n_elems, p)
        model.pr_curve = np.zeros(model.n_elems, dtype=np.int64)
        set_damping(model, 1.5 * omega)
        it = Integrator(model)
        it.advance(30.0)
        centre = int(np.argmin((x - a / 2) ** 2 + (y - a / 2) ** 2))
        results.append((it.state.x[centre, 2], it.reactions()["edge"][2]))
    (w_full, r_full), (w_q, r_q) = results
    assert w_q == pytest.approx(w_full, rel=1e-6)
    assert w_q == pytest.approx(0.00126 * p * a ** 4 / D, rel=0.04)
    assert r_q == pytest.approx(r_full / 4, rel=1e-6)
    assert r_q == pytest.approx(-p * a * a / 4, rel=2e-3)


def _sheared_square(dynamic: bool, shear: float = 8.0):
    """A 10 mm steel square (2 x 2 shells) in simple shear: the bottom edge clamped, the top
    edge pulled along x by `shear` mm at 1 mm/ms, every node held in its plane. Returns
    (integrator, model, step before the shear). dynamic: mass scaling during the run to
    keep the first step."""
    m = plate_mesh((10.0, 10.0), elements=(2, 2))
    model = shell_model(m.x, m.conn, STEEL, 1.0, curves=[([0.0, 1e9], [1.0, 1.0])])
    y = m.x[:, 1]
    bottom, top = np.flatnonzero(np.isclose(y, 0)), np.flatnonzero(np.isclose(y, 10))
    rest = np.setdiff1d(np.arange(len(y)), bottom)
    add_constraints(model, bottom, ["ux", "uy", "uz", "rx", "ry", "rz"], group="bottom")
    add_constraints(model, rest, ["uz", "rx", "ry", "rz"], group="plane")
    add_constraints(model, top, ["uy"], group="top")
    add_constraints(model, top, ["ux"], kind="velocity", curve=0, scale=1.0, group="top")
    dt0 = 0.9 * float(model.dt_elem0.min())
    if dynamic:
        model.ms_dt = dt0
    it = Integrator(model)
    it.advance(shear)
    return it, model, dt0


def test_dynamic_mass_scaling_keeps_the_step_and_adds_the_mass_the_distortion_needs():
    """Simple shear by 8 mm over 10 (38.7 deg): the elements' altitudes shrink and the sheared
    steel stiffens, so the step falls below the first one (to 0.31 of it without mass
    scaling). With mass_scaling.dynamic at the first step the step never falls below it; the
    added mass is, element by element, rho t A ((dt_target / dt_e)^2 - 1), dt_e the step of
    the final shape at the physical density (the element kernel on the final state); the
    nodal masses hold it; the energy balance closes with the kinetic energy it took out."""
    import copy

    from afpform.physics.shell_bt import REF_RHO
    from afpform.solver import kernels as K
    plain, _, dt0 = _sheared_square(False)
    assert plain.state.sc[K.SC_DTMIN] < 0.5 * dt0
    it, model, dt0 = _sheared_square(True)
    assert it.state.sc[K.SC_DTMIN] >= dt0 * (1 - 1e-12)
    top = np.isclose(model.x0[:, 1], 10)
    assert it.state.x[top, 0] - model.x0[top, 0] == pytest.approx(8.0, rel=1e-9)
    rho, t, area = STEEL["density"], 1.0, 25.0
    phys, s = copy.deepcopy(model), copy.deepcopy(it.state)
    phys.eref[:, REF_RHO] = rho
    shell_forces(*shell_force_args(phys, s, it.dt))
    want = rho * t * area * (np.maximum(dt0 / (0.9 * s.dte), 1.0) ** 2 - 1.0)
    assert want.sum() > 5.0 * model.mphys.sum()                # it did add mass
    assert it.state.ms_added.sum() == pytest.approx(want.sum(), rel=0.01)
    assert model.eref[:, REF_RHO] * t * area - rho * t * area == pytest.approx(want, rel=0.01)
    assert it.state.mass.sum() == pytest.approx(model.mphys.sum() + it.state.ms_added.sum(),
                                                rel=1e-12)
    assert model.mass.sum() == model.mphys.sum()               # the contacts' masses stay
    en = it.energies()
    assert en["mass_scaling"] > 0.0
    assert en["relative_error"] < 1e-3


def test_dynamic_mass_scaling_conserves_momentum():
    """A free steel square thrown at (3, -2, 1) mm/ms and set shearing (v_x = 600 y /ms): it
    shears back and forth by some 30 deg and the mass added to its distorted elements keeps
    the step; the total momentum stays M v0 (the nodes keep their momentum as they gain
    mass), to rounding. (This violent motion balances its energy only to a few per cent,
    with or without mass scaling; the energy is checked on the sheared square.)"""
    m = plate_mesh((10.0, 10.0), elements=(2, 2))
    model = shell_model(m.x - [5.0, 5.0, 0.0], m.conn, STEEL, 1.0)
    model.ms_dt = 0.9 * float(model.dt_elem0.min())
    it = Integrator(model)
    v0 = np.array([3.0, -2.0, 1.0])
    it.state.v[:] = v0
    it.state.v[:, 0] += 600.0 * model.x0[:, 1]
    M = model.mass.sum()
    it.advance(0.05)
    assert it.state.ms_added.sum() > 0.2 * M
    p = (it.state.mass[:, None] * it.state.v).sum(axis=0)
    assert p == pytest.approx(M * v0, rel=1e-12, abs=1e-12 * M * 600.0 * 5.0)


def test_uniaxial_tension_by_prescribed_displacement_follows_svk():
    L, b, t = 50.0, 10.0, 1.0
    card = {"type": "elastic", "density": 7.85e-6, "E": 210.0, "nu": 0.0}
    m = plate_mesh((L, b), elements=(10, 2))
    d_end = 5.0        # 10 % engineering strain
    model = shell_model(m.x, m.conn, card, t, curves=[([0.0, 2.0, 1e9], [0.0, 1.0, 1.0])])
    left = np.flatnonzero(np.isclose(m.x[:, 0], 0))
    right = np.flatnonzero(np.isclose(m.x[:, 0], L))
    add_constraints(model, left, ["ux", "uy", "uz", "rx", "ry", "rz"], group="left")
    add_constraints(model, right, ["uy", "uz", "rx", "ry", "rz"], group="right")
    add_constraints(model, right, ["ux"], kind="displacement", curve=0, scale=d_end, group="right")
    set_damping(model, 2.0)
    it = Integrator(model)
    it.advance(6.0)
    lam = 1 + d_end / L
    force = t * lam * 210.0 * (lam ** 2 - 1) / 2 * b      # N11 * width, SVK with nu = 0
    assert it.state.x[right, 0] == pytest.approx(L + d_end, abs=1e-9)
    assert it.reactions()["right"][0] == pytest.approx(force, rel=2e-3)
    assert it.reactions()["left"][0] == pytest.approx(-force, rel=2e-3)
    en = it.energies()
    assert en["relative_error"] < 1e-3


def test_gravity_acts_on_physical_mass_with_mass_scaling():
    model0, m, _ = _clamped_square(8)
    dt0 = 0.9 * model0.dt_elem0.min()
    model, m, centre = _clamped_square(8, dt_min=4 * dt0)
    phys = float(model.mphys.sum())
    # density scaled by (dt_min / (0.9 dt_e))^2 = 16 for every element of this uniform mesh
    assert model.added_mass.sum() == pytest.approx(15 * phys, rel=1e-12)
    assert model.mass.sum() == pytest.approx(16 * phys, rel=1e-12)
    model.grav = np.array([0.0, 0.0, -9.81e-3])
    set_damping(model, 0.5)
    assert 0.9 * model.dt_elem0.min() == pytest.approx(4 * dt0, rel=1e-12)
    it = Integrator(model)
    it.advance(80.0)
    assert it.dt == pytest.approx(4 * dt0, rel=1e-3)
    assert it.reactions()["edge"][2] == pytest.approx(phys * 9.81e-3, rel=2e-3)


@pytest.mark.parametrize("hg_type", ["stiffness", "viscous"])
def test_hourglass_forces_vanish_for_linear_velocity_fields(hg_type):
    x0, conn = distorted_patch(5)
    model = shell_model(x0, conn, STEEL, 1.0, hourglass=(hg_type, 0.1, 0.1, 0.1))
    s = init_state(model)
    L = np.array([[1e-3, 2e-4, 0.0], [-3e-4, 5e-4, 0.0], [1e-4, -2e-4, 0.0]])
    s.v[:] = x0 @ L.T                       # linear in x, y (incl. linear out-of-plane vz)
    s.w[:] = np.array([3e-6, -1e-6, 0.0])   # uniform spin
    shell_forces(*shell_force_args(model, s, 1e-3))
    assert np.abs(s.hgq).max() < 1e-18
    # a non-linear field does excite them (the test can fail)
    s.v[:, 2] = 1e-3 * x0[:, 0] * x0[:, 1]
    shell_forces(*shell_force_args(model, s, 1e-3))
    assert np.abs(s.hgq[:, 2]).max() > 1e-12


def test_hourglass_mode_stiffness_conserves_viscous_dissipates():
    """Single square element, free, out-of-plane hourglass velocity pattern (1, -1, 1, -1)."""
    x0 = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    conn = np.array([[0, 1, 2, 3]])
    out = {}
    for typ in ("stiffness", "viscous"):
        model = shell_model(x0, conn, STEEL, 0.1, hourglass=(typ, 0.1, 0.1, 0.1))
        it = Integrator(model)
        it.state.v[:, 2] = 1e-3 * np.array([1.0, -1.0, 1.0, -1.0])
        it.advance(2000 * model.dt_elem0.min())
        out[typ] = it.energies()
    e0 = 0.5 * 7.85e-6 * 0.1 * 1e-6 * 1.0
    s = out["stiffness"]
    assert s["hourglass"] > 0.05 * e0                       # the mode is resisted by the hourglass spring
    assert abs(s["kinetic"] + s["hourglass"] + s["internal"] - e0) < 1e-2 * e0
    assert abs(s["internal"]) < 3e-3 * e0          # a pure hourglass mode strains nothing else
    v = out["viscous"]
    assert v["kinetic"] < 0.5 * e0 and v["hourglass"] > 0.5 * e0   # energy dissipated by the damper
    assert v["relative_error"] < 1e-3


@pytest.mark.parametrize("dofs", ["translations", "rotations"])
def test_damping_of_the_translations_or_of_the_rotations_alone(dofs):
    """A free plate ringing about a rigid translation (random velocities and spins), damped on
    one kind of DOF (loads.damping[].dofs). The internal forces sum to zero, so the linear
    momentum P = sum m v follows the scalar recursion of the damped update: with the
    translations damped P_N = P_0 r(dt/2) r(dt)^(N-1), r(d) = (1 - q d/2) / (1 + q d/2) (the
    first step spans half a step; -> exp(-q t)); with only the
    rotations damped P stays P_0 (no drag on the laminate's motion). Either way the ringing
    decays, into the damping term of a balance that closes."""
    from afpform.physics.loads import DQ_ROTATIONS, DQ_TRANSLATIONS
    m = plate_mesh((40.0, 40.0), elements=(8, 8))
    model = shell_model(m.x, m.conn, STEEL, 1.0)
    q = 1.0
    set_damping(model, q, dofs=DQ_TRANSLATIONS if dofs == "translations" else DQ_ROTATIONS)
    dt = 0.8 * 0.9 * float(model.dt_elem0.min())
    it = Integrator(model, dt_fixed=dt)
    rng = np.random.default_rng(3)
    s = it.state
    v0 = np.array([0.3, -0.2, 0.1])
    s.v[:] = v0
    s.v[:, 2] += 1e-3 * rng.standard_normal(len(s.v))          # bending: v_z and spins
    s.w[:, :2] = 1e-4 * rng.standard_normal((len(s.w), 2))
    P0 = (s.mass[:, None] * s.v).sum(0)
    ring0 = 0.5 * (np.sum(s.mass[:, None] * (s.v - P0 / s.mass.sum()) ** 2)
                   + np.sum(s.inertia[:, None] * s.w ** 2))
    steps = 4000
    it.advance(1e30, steps)
    P = (s.mass[:, None] * s.v).sum(0)
    if dofs == "translations":
        def r(d):
            return (1 - 0.5 * q * d) / (1 + 0.5 * q * d)
        expected = P0 * r(0.5 * dt) * r(dt) ** (steps - 1)
        assert P == pytest.approx(expected, rel=1e-9)
        assert np.exp(-q * (it.time - 0.5 * dt)) == pytest.approx(r(dt) ** steps, rel=1e-3)
        assert np.linalg.norm(P) < 0.5 * np.linalg.norm(P0)        # the test can fail
    else:
        assert P == pytest.approx(P0, rel=1e-9)
    ring = 0.5 * (np.sum(s.mass[:, None] * (s.v - P / s.mass.sum()) ** 2)
                  + np.sum(s.inertia[:, None] * s.w ** 2))
    e = it.energies()
    assert ring + e["internal"] + e["hourglass"] < 0.5 * ring0
    # the damping term is what the motion lost: the ringing's energy and the rigid one's
    M = s.mass.sum()
    lost = ring0 - ring - e["internal"] - e["hourglass"] + 0.5 * (P0 @ P0 - P @ P) / M
    assert e["damping"] == pytest.approx(lost, rel=1e-3)


def test_deck_damping_items_name_the_dofs_they_damp(tmp_path):
    """loads.damping[].dofs and parts.<p>.damping.dofs reach the model as physics.loads.DQ_*
    per item (default all), with the rate on the nodes of the named parts."""
    from afpform.deck import load_deck
    from afpform.physics.loads import DQ_ALL, DQ_ROTATIONS
    from afpform.solver.setup import build_model
    p = tmp_path / "deck.yaml"
    p.write_text(STEEL_HEAD + """parts:
  a:
    mesh: {plate: {size: [10, 10], elements: [2, 2]}}
    section: {material: steel, thickness: 1.0}
    damping: {q: 0.1}
  b:
    mesh: {plate: {size: [10, 10], elements: [2, 2], origin: [0, 0, 5]}}
    section: {material: steel, thickness: 1.0}
control: {end_time: 1}
loads:
  damping: [{q: 0.2, dofs: rotations, parts: [b]}]
""")
    model = build_model(load_deck(p))
    assert model.dq_dof.tolist() == [DQ_ROTATIONS, DQ_ALL]
    a = model.node_part == model.part_names.index("a")
    assert np.all(model.dq[a] == [0.0, 0.1]) and np.all(model.dq[~a] == [0.2, 0.0])
