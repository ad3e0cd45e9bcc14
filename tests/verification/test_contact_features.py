"""Contact features against independent references: rotating tools, the contact moment,
friction multiplier curves (speed, pressure, Hersey number), the stiffening penalty,
initial penetrations (ignore / remove) and self contact of a folded strip."""

import numpy as np
import pytest

from afpform.model.build import add_constraints, add_rigid_contact, add_shell_contact, shell_model
from afpform.model.mesh import plate_mesh
from afpform.physics.contact.laws import KCAP
from afpform.physics.contact.pairs import friction_row
from afpform.physics.contact.ranges import ACC_M, AUX_GAP
from afpform.physics.rigid_tools import place_tools, tool_motion
from afpform.solver.integrator import Integrator
from tests.helpers import STEEL_HEAD
from tests.verification.test_contact import STEEL0, G, _plane, _rotation_y


def _rodrigues(axis, angle):
    """Rotation matrix about a unit axis (an independent formula: matrix exponential)."""
    from scipy.linalg import expm
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return expm(angle * K)


def test_place_tools_matches_the_matrix_exponential():
    rng = np.random.default_rng(3)
    X = rng.normal(size=(20, 3))
    axis = np.array([0.3, -0.5, 0.8])
    ref = np.array([[1.0, 2.0, -0.5]])
    rot = np.array([[*(axis / np.linalg.norm(axis)), 0.7]])     # curve 0 scaled by 0.7 rad
    rot_curve = np.array([0], np.int64)
    cx, cy, coff = np.array([0.0, 10.0]), np.array([0.0, 1.0]), np.array([0, 2])
    u, v, th, om = np.zeros((1, 3)), np.zeros((1, 3)), np.zeros(1), np.zeros((1, 3))
    curve = np.array([[0, -1, -1]])
    tool_motion(curve, np.array([[2.0, 0.0, 0.0]]), rot, rot_curve, cx, cy, coff, 5.0, u, v, th,
                om)
    assert th[0] == pytest.approx(0.35) and u[0, 0] == pytest.approx(1.0)
    assert om[0] == pytest.approx(0.07 * axis / np.linalg.norm(axis))
    xr = np.zeros_like(X)
    place_tools(X, np.zeros(20, np.int64), ref, rot, u, th, xr)
    expect = ref + u + (X - ref) @ _rodrigues(axis, 0.35).T
    assert np.abs(xr - expect).max() < 1e-12


def test_facet_normals_turn_with_a_rotating_tool_only():
    """Facet normals, kept in the state: those of a rotating tool follow R n0 (the matrix
    exponential), those of a tool that only translates stay the reference ones."""
    from afpform.physics.rigid_tools import facet_normals
    rng = np.random.default_rng(5)
    X = rng.normal(size=(12, 3))
    tri = np.array([[0, 1, 2], [3, 4, 5], [6, 7, 8], [9, 10, 11]], np.int64)
    ftool = np.array([0, 0, 1, 1], np.int64)
    vtool = np.repeat(np.array([0, 1], np.int64), 6)
    axis = np.array([0.2, 0.9, -0.4])
    rot = np.array([[*(axis / np.linalg.norm(axis)), 1.0],    # tool 0 turns (curve 0)
                    [1.0, 0.0, 0.0, 0.0]])                     # tool 1 does not
    rot_curve = np.array([0, -1], np.int64)
    ref = np.zeros((2, 3))
    u = np.array([[0.0, 0.0, 0.0], [3.0, -1.0, 2.0]])
    th = np.array([0.6, 0.0])
    n0 = np.cross(X[tri[:, 1]] - X[tri[:, 0]], X[tri[:, 2]] - X[tri[:, 0]])
    n0 /= np.linalg.norm(n0, axis=1)[:, None]
    assert np.allclose(np.linalg.norm(n0, axis=1), 1.0)
    xr = np.zeros_like(X)
    place_tools(X, vtool, ref, rot, u, th, xr)
    n = n0.copy()
    facet_normals(xr, tri, ftool, rot_curve, n, False)
    R = _rodrigues(axis, 0.6)
    assert np.abs(n[:2] - n0[:2] @ R.T).max() < 1e-12
    assert np.array_equal(n[2:], n0[2:])
    facet_normals(xr, tri, ftool, rot_curve, n, True)    # every facet: translation keeps n
    assert np.abs(n[2:] - n0[2:]).max() < 1e-12


def _block_on_tilting_plane(alpha_deg, mu, t_rot=40.0, t_end=52.0):
    """A 10 x 10 plate on a rigid plane that rotates about y (through the plate's centre) from
    flat to alpha along a smooth curve, then holds."""
    alpha = np.radians(alpha_deg)
    m = plate_mesh((10.0, 10.0), elements=(4, 4), origin=(-5.0, -5.0, 0.5))
    tt = np.linspace(0.0, t_rot, 41)
    ang = tt / t_rot - np.sin(2 * np.pi * tt / t_rot) / (2 * np.pi)     # 0 -> 1, smooth ends
    model = shell_model(m.x, m.conn, STEEL0, 1.0,
                        curves=[(np.r_[tt, 1e9], np.r_[ang, 1.0])])
    model.grav = np.array([0.0, 0.0, -G])
    rx, rtri = _plane(60.0, 6, np.eye(3))
    add_rigid_contact(model, rx, rtri, np.arange(model.n_nodes), friction_row(mu), half=0.5,
                      margin=1.0, cell=12.0, depth=2.0)
    model.rig_ref[0] = [0.0, 0.0, 0.0]
    model.rig_rot[0] = [0.0, 1.0, 0.0, alpha]
    model.rig_rot_curve[0] = 0
    it = Integrator(model)
    it.advance(t_rot)
    R = _rotation_y(alpha)
    down = R @ np.array([1.0, 0.0, 0.0])
    if down[2] > 0:
        down = -down
    x = it.state.x.copy()
    ts, ss = [], []
    for t in np.linspace(t_rot + 0.5, t_end, 24):
        it.advance(t)
        ts.append(t)
        ss.append(np.mean((it.state.x - x) @ down))
    return np.array(ts), np.array(ss), it, R


def test_block_on_a_rotated_plane_slides_with_g_sin_minus_mu_cos():
    """The incline made by rotating the tool: after the rotation the plate slides down the
    rotated plane with a = g (sin a - mu cos a) (it lies on the plane: the rotated facets are
    where Rodrigues puts them)."""
    mu, alpha = 0.2, np.radians(30.0)
    ts, ss, it, R = _block_on_tilting_plane(30.0, mu)
    A = np.polyfit(ts, ss, 2)
    assert 2 * A[0] == pytest.approx(G * (np.sin(alpha) - mu * np.cos(alpha)), rel=0.01)
    n = R @ np.array([0.0, 0.0, 1.0])
    assert ((it.state.x @ n) > 0.5 - 0.05 * 0.5).all()
    assert it.state.tool_th[0] == pytest.approx(alpha)


def test_contact_moment_about_the_tool_reference_point():
    """A plate resting off-centre on a plane: the moment of the contact force about the
    tool's reference point is r x F with F its weight (statics)."""
    a, b = 3.0, -2.0
    m = plate_mesh((10.0, 10.0), elements=(4, 4), origin=(a - 5.0, b - 5.0, 0.5))
    model = shell_model(m.x, m.conn, STEEL0, 1.0)
    model.grav = np.array([0.0, 0.0, -G])
    rx, rtri = _plane(60.0, 6, np.eye(3))
    add_rigid_contact(model, rx, rtri, np.arange(model.n_nodes), friction_row(0.3), half=0.5,
                      margin=1.0, cell=12.0, depth=2.0)
    model.rig_ref[0] = [0.0, 0.0, 0.0]
    it = Integrator(model)
    from afpform.solver.kernels import SC_STEP
    model.dq = np.full((model.n_nodes, 1), 2.0)           # settle quickly
    model.dq_curve = np.array([-1], np.int64)
    model.dq_dof = np.zeros(1, np.int64)        # DQ_ALL
    it.advance(4.0)
    assert it.state.sc[SC_STEP] > 0
    W = model.mphys.sum() * G
    expect = np.cross([a, b, 0.0], [0.0, 0.0, -W])
    assert it.state.cp_acc[0, ACC_M:ACC_M + 3] == pytest.approx(expect, rel=0.01, abs=1e-3 * W)


def _sled(fric, curves=(), speed=0.16, p=7.848e-7):
    """The sled of test_contact: a 10 x 10 ply pressed by p onto a plane, pulled at speed.
    Returns the mean ratio of pulling force to normal force over the sliding phase."""
    m = plate_mesh((10.0, 10.0), elements=(10, 10), origin=(-20.0, -5.0, 0.115))
    card = {"type": "elastic", "density": 1.193e-6, "E": 0.1, "nu": 0.3}
    ramp = ([0.0, 5.0, 1e9], [0.0, 1.0, 1.0])
    pull = ([0.0, 6.0, 7.0, 1e9], [0.0, 0.0, speed, speed])
    model = shell_model(m.x, m.conn, card, 0.23, curves=[ramp, pull, *curves])
    model.pr_elem = np.arange(model.n_elems, dtype=np.int64)
    model.pr_val = np.full(model.n_elems, -p)
    model.pr_curve = np.zeros(model.n_elems, np.int64)
    nodes = np.arange(model.n_nodes)
    add_constraints(model, nodes, ["ux"], kind="velocity", curve=1, scale=1.0, group="pull")
    add_constraints(model, nodes, ["uy", "rx", "ry", "rz"], group="guide")
    rx, rtri = _plane(50.0, 10, np.eye(3))
    add_rigid_contact(model, rx, rtri, nodes, fric, half=0.115, margin=0.5, cell=8.0, depth=1.0)
    it = Integrator(model)
    ratio = []
    for tt in np.linspace(12.0, 24.0, 41):
        it.advance(tt)
        ratio.append(it.reactions()["pull"][0] / it.state.ct_fn.sum())
    return float(np.mean(ratio))


# multiplier curves: curve ids 2 (after ramp and pull); their abscissae in solver units
STRIBECK = ([0.0, 1e-4, 1e-3, 1e-2, 1.0], [1.0, 0.8, 0.5, 1.5, 3.0])


@pytest.mark.parametrize("kind", ["velocity", "pressure", "hersey"])
def test_friction_multiplier_curves(kind):
    """mu_eff = mu x multiplier(x) with x the slip speed (0.16 mm/ms), the contact pressure
    (7.848e-7 GPa) or the Hersey number eta v / p: the sled returns the interpolated value."""
    mu, v, p, eta = 0.4, 0.16, 7.848e-7, 2e-9         # eta = 2 Pa s in GPa ms
    if kind == "velocity":
        curve, x = ([0.0, 0.1, 0.2], [1.0, 1.5, 2.0]), v
        row = friction_row(mu, curve_velocity=2)
    elif kind == "pressure":
        curve, x = ([0.0, 5e-7, 1e-6], [1.0, 0.8, 0.6]), p
        row = friction_row(mu, curve_pressure=2)
    else:
        curve, x = STRIBECK, eta * v / p
        row = friction_row(mu, curve_hersey=2, viscosity=eta)
    mult = np.interp(x, *curve)
    assert _sled(row, [curve], v, p) == pytest.approx(mu * mult, rel=0.01)


def test_stiffening_penalty_follows_its_force_law():
    """A plate pressed onto a plane by a pressure: every interior node carries p A_node, and its
    penetration solves k d (1 + d / d_r) = p A_node (k = alpha m / dt^2)."""
    p, t = 2e-3, 1.0
    m = plate_mesh((10.0, 10.0), elements=(4, 4), origin=(-5.0, -5.0, 0.5))
    model = shell_model(m.x, m.conn, STEEL0, t)
    model.pr_elem = np.arange(model.n_elems, dtype=np.int64)
    model.pr_val = np.full(model.n_elems, -p)
    model.pr_curve = np.full(model.n_elems, -1, np.int64)
    model.dq = np.full((model.n_nodes, 1), 5.0)
    model.dq_curve = np.array([-1], np.int64)
    model.dq_dof = np.zeros(1, np.int64)        # DQ_ALL
    rx, rtri = _plane(60.0, 6, np.eye(3))
    dref = 1e-3
    add_rigid_contact(model, rx, rtri, np.arange(model.n_nodes),
                      friction_row(0.0, penetration_ref=dref), half=0.5, margin=1.0,
                      cell=12.0, depth=2.0)
    it = Integrator(model)
    it.advance(3.0)
    dt = it.dt
    from afpform.solver.fields import nodal_areas
    A = nodal_areas(model)
    inner = [n for n in range(model.n_nodes) if abs(m.x[n, 0]) < 4 and abs(m.x[n, 1]) < 4]
    k = 0.1 * model.mass[inner] / dt ** 2
    F = p * A[inner]
    d = (-1 + np.sqrt(1 + 4 * F / (k * dref))) * dref / 2        # k d + k d^2 / d_r = F
    kcap = KCAP * model.mass[inner] / dt ** 2
    assert (k * (1 + 2 * d / dref) < kcap).all()                   # below the cap here
    got = -it.state.ct_aux[inner, AUX_GAP]
    assert got == pytest.approx(d, rel=0.02)
    lin = F / k
    assert (got < 0.8 * lin).all()                                 # stiffer than the linear law


def _sunk_plate(ignore):
    m = plate_mesh((10.0, 10.0), elements=(4, 4), origin=(-5.0, -5.0, 0.3))
    model = shell_model(m.x, m.conn, STEEL0, 1.0)
    rx, rtri = _plane(60.0, 6, np.eye(3))
    add_rigid_contact(model, rx, rtri, np.arange(model.n_nodes),
                      friction_row(0.2, ignore_initial=ignore), half=0.5, name="plate-plane",
                      margin=1.0, cell=12.0, depth=2.0)
    return model


def test_ignored_initial_penetration_stays_put_and_resists_deeper():
    """Started 0.2 mm inside the plane: 'report' pushes the plate out (it leaves with kinetic
    energy), 'ignore' leaves it at rest until it is pushed deeper, then resists."""
    pushed = Integrator(_sunk_plate(False))
    pushed.advance(0.5)
    assert pushed.state.x[:, 2].mean() > 0.35
    still = Integrator(_sunk_plate(True))
    lines = still.initial_penetrations()
    assert "ignored" in lines[0]
    still.advance(0.5)
    assert np.abs(still.state.x[:, 2] - 0.3).max() < 1e-12
    assert abs(still.energies()["kinetic"]) < 1e-20
    # pressed: now it resists (force = pressure x area at equilibrium)
    model = _sunk_plate(True)
    p = 1e-3
    model.pr_elem = np.arange(model.n_elems, dtype=np.int64)
    model.pr_val = np.full(model.n_elems, -p)
    model.pr_curve = np.full(model.n_elems, -1, np.int64)
    model.dq = np.full((model.n_nodes, 1), 5.0)
    model.dq_curve = np.array([-1], np.int64)
    model.dq_dof = np.zeros(1, np.int64)        # DQ_ALL
    it = Integrator(model)
    it.advance(3.0)
    assert it.state.ct_fn.sum() == pytest.approx(p * 100.0, rel=0.01)
    assert 0.3 - it.state.x[:, 2].max() < 0.01                    # only slightly deeper


REMOVE_DECK = STEEL_HEAD + """parts:
  plate:
    mesh: {plate: {size: [10, 10], elements: [4, 4], origin: [-5, -5, 0.3]}}
    section: {material: steel, thickness: 1.0}
  plane:
    rigid: {surface: {rectangle: {size: 60, h: 10, origin: [0, 0, 0]}}}
  top:
    mesh: {plate: {size: [10, 10], elements: [4, 4], origin: [-5, -5, 1.0]}}
    section: {material: steel, thickness: 1.0}
contacts:
  - {slave: plate, master: plane, friction: 0.2, initial: remove}
  - {slave: top, master: plate, friction: 0.2, initial: remove}
control: {end_time: 0.2}
"""


def test_removed_initial_penetration_moves_nodes_onto_the_surface(tmp_path):
    """'remove': the plate sunk 0.2 mm into the plane is moved up onto it, and the ply above
    (mid-surfaces 0.7 apart instead of 1.0) is separated to touching, before the run; the
    moved geometry is the stress-free reference, so nothing moves in the run."""
    from afpform.deck import load_deck
    from afpform.solver.setup import build_model
    p = tmp_path / "remove.yaml"
    p.write_text(REMOVE_DECK)
    model = build_model(load_deck(p))
    plate = model.node_part == 0
    top = model.node_part == 1
    z_plate = model.x0[plate, 2]
    z_top = model.x0[top, 2]
    assert z_plate.min() > 0.5 - 1e-3 and z_plate.max() < 0.5 + 0.35
    assert (z_top - z_plate[: top.sum()]).min() > 1.0 - 0.02
    it = Integrator(model)
    assert it.initial_penetrations() == []
    it.advance(0.2)
    assert it.energies()["kinetic"] < 1e-9


def _folded_strip(t=0.4, R=1.5, leg=12.0, width=4.0, h=0.5):
    """A strip folded into a U: bottom leg z = 0, a half circle of radius R, top leg z = 2R
    back over it. Returns (x, conn, s) with s the arc length of each node."""
    arc = np.pi * R
    S = 2 * leg + arc
    m = plate_mesh((S, width), elements=(int(round(S / h)), int(round(width / h))))
    s, y = m.x[:, 0], m.x[:, 1]
    x = np.zeros_like(m.x)
    bottom = s <= leg
    top = s >= leg + arc
    mid = ~bottom & ~top
    phi = (s[mid] - leg) / R
    x[bottom] = np.c_[s[bottom], y[bottom], np.zeros(bottom.sum())]
    x[mid] = np.c_[leg + R * np.sin(phi), y[mid], R - R * np.cos(phi)]
    x[top] = np.c_[leg - (s[top] - leg - arc), y[top], np.full(top.sum(), 2 * R)]
    return x, m.conn, s, leg, arc


@pytest.mark.parametrize("self_contact", [True, False])
def test_self_contact_stops_a_folded_strip_from_passing_through_itself(self_contact):
    """The top leg of a U-folded strip is pressed onto the bottom leg: with self contact it
    comes to rest one thickness above it (no node deeper than 5 % of t, and the total normal
    contact force carries the load); without it the leg passes through (the test can fail)."""
    t = 0.4
    x, conn, s, leg, arc = _folded_strip(t)
    card = {"type": "elastic", "density": 1.5e-6, "E": 0.5, "nu": 0.3}
    ramp = ([0.0, 10.0, 1e9], [0.0, 1.0, 1.0])
    model = shell_model(x, conn, card, t, fibre_dir=(0.0, 1.0, 0.0), curves=[ramp])
    from afpform.model.mesh import element_centres, element_normals
    cen = element_centres(x, conn)
    nrm = element_normals(x, conn)
    p = 2e-5
    topel = np.flatnonzero(cen[:, 2] > 2 * 1.5 - 1e-6)
    model.pr_elem = topel.astype(np.int64)
    model.pr_val = -p * np.sign(nrm[topel, 2])              # downwards on the top leg
    model.pr_curve = np.zeros(len(topel), np.int64)
    model.dq = np.full((model.n_nodes, 1), 3.0)
    model.dq_curve = np.array([-1], np.int64)
    model.dq_dof = np.zeros(1, np.int64)        # DQ_ALL
    add_constraints(model, np.flatnonzero(s <= leg - 2.0), ["ux", "uy", "uz", "rx", "ry", "rz"],
                    group="base")
    if self_contact:
        add_shell_contact(model, np.arange(model.n_nodes), np.arange(model.n_elems),
                          friction_row(0.0, self_contact=True), name="strip-strip")
    it = Integrator(model)
    over = (s >= leg + arc + 1.0) & (x[:, 0] < leg - 3.0)      # top-leg nodes over the base
    zmin = np.inf
    for tt in np.linspace(1.0, 16.0, 31):
        it.advance(tt)
        zmin = min(zmin, float(it.state.x[over, 2].min()))
    if self_contact:
        assert zmin > t * 0.95
        assert it.state.st_fn.sum() > 0.0                    # the contact carries load
        assert it.energies()["relative_error"] < 0.02
    else:
        assert zmin < 0.0
