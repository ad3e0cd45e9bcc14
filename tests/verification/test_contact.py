"""Penalty contact with rigid tools and friction against Newton's laws on an incline."""

import numpy as np
import pytest

from afpform.model.build import add_rigid_contact, shell_model
from afpform.model.mesh import plate_mesh
from afpform.physics.contact.pairs import friction_row
from afpform.physics.contact.ranges import ACC_DISS
from afpform.solver.integrator import Integrator
from tests.helpers import ROOT

G = 9.81e-3
STEEL0 = {"type": "elastic", "density": 7.85e-6, "E": 210.0, "nu": 0.3}


def _rotation_y(alpha):
    c, s = np.cos(alpha), np.sin(alpha)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _plane(size, n, R):
    """Rigid square plane of n x n cells (two triangles each), centred at 0, rotated by R."""
    g = np.linspace(-size / 2, size / 2, n + 1)
    X, Y = np.meshgrid(g, g)
    x0 = np.c_[X.ravel(), Y.ravel(), np.zeros(X.size)] @ R.T
    tri = []
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i
            b, c, d = a + 1, a + n + 2, a + n + 1
            tri += [[a, b, c], [a, c, d]]
    return x0, np.array(tri, dtype=np.int64)


def _block_on_incline(alpha_deg, mu_a, mu_b=None, fibre_deg=0.0, t_end=12.0):
    """A 10 x 10 plate (4 x 4 shells) resting on a rigid plane inclined by alpha about y."""
    alpha = np.radians(alpha_deg)
    R = _rotation_y(alpha)
    m = plate_mesh((10.0, 10.0), elements=(4, 4), origin=(-5.0, -5.0, 0.0))
    t = 1.0
    x = (m.x + np.array([0.0, 0.0, t / 2])) @ R.T           # bottom face on the plane
    b = np.radians(fibre_deg)
    fib = R @ np.array([np.cos(b), np.sin(b), 0.0])
    model = shell_model(x, m.conn, STEEL0, t, fibre_dir=fib)
    model.grav = np.array([0.0, 0.0, -G])
    rx, rtri = _plane(60.0, 6, R)
    add_rigid_contact(model, rx, rtri, np.arange(model.n_nodes), friction_row(mu_a, mu_b),
                      half=t / 2, margin=1.0, cell=12.0, depth=2.0)
    it = Integrator(model)
    down = R @ np.array([1.0, 0.0, 0.0])                    # down-slope direction
    if np.dot(down, [0, 0, -1]) < 0:
        down = -down
    ts, ss = [], []
    for tt in np.linspace(0.5, t_end, 24):
        it.advance(tt)
        ts.append(tt)
        ss.append(np.mean((it.state.x - x) @ down))
    return np.array(ts), np.array(ss), it, R


@pytest.mark.parametrize("mu", [0.2, 0.4])
def test_block_slides_with_g_sin_minus_mu_cos(mu):
    alpha = np.radians(30.0)
    ts, ss, it, R = _block_on_incline(30.0, mu)
    a_ref = G * (np.sin(alpha) - mu * np.cos(alpha))
    A = np.polyfit(ts, ss, 2)                               # s = a t^2 / 2 + v0 t + s0
    assert 2 * A[0] == pytest.approx(a_ref, rel=0.01)
    # the plate stays on the plane: no node sinks more than 5 % of the half thickness
    n = R @ np.array([0.0, 0.0, 1.0])
    assert ((it.state.x @ n) > 0.5 - 0.05 * 0.5).all()


def test_block_sticks_when_mu_exceeds_tan_alpha():
    ts, ss, it, R = _block_on_incline(20.0, 0.5)
    assert np.abs(ss).max() < 1e-4 * 10.0                    # creeps less than 1e-4 of its size
    # equilibrium: the tool carries the weight
    w = it.model.mphys.sum() * G
    assert it.state.cp_force[0, 2] == pytest.approx(-w, rel=0.02)


@pytest.mark.parametrize("fibre_deg", [0.0, 90.0, 45.0])
def test_orthotropic_friction_along_across_and_elliptic(fibre_deg):
    mu_a, mu_b = 0.2, 0.35
    th = np.radians(fibre_deg)
    mu = np.sqrt((mu_a * np.cos(th)) ** 2 + (mu_b * np.sin(th)) ** 2)
    alpha = np.radians(30.0)
    ts, ss, it, R = _block_on_incline(30.0, mu_a, mu_b, fibre_deg)
    a_ref = G * (np.sin(alpha) - mu * np.cos(alpha))
    A = np.polyfit(ts, ss, 2)
    assert 2 * A[0] == pytest.approx(a_ref, rel=0.01)


@pytest.mark.parametrize("mu", [0.22, 0.88, 1.37])
def test_friction_sled_returns_the_input_mu(mu, capsys):
    """The brief's sled in short: a 10 x 10 mm ply (1 mm shells) pressed onto a rigid plane
    (5 mm facets, so nodes cross facet edges) by 7.848e-4 N/mm^2, then pulled at 0.16 mm/ms;
    mu = pulling force / normal force over the sliding phase."""
    from afpform.model.build import add_constraints
    p = 7.848e-7                                           # GPa
    m = plate_mesh((10.0, 10.0), elements=(10, 10), origin=(-20.0, -5.0, 0.115))
    card = {"type": "elastic", "density": 1.193e-6, "E": 0.1, "nu": 0.3}
    ramp = ([0.0, 5.0, 1e9], [0.0, 1.0, 1.0])
    pull = ([0.0, 6.0, 7.0, 1e9], [0.0, 0.0, 0.16, 0.16])   # velocity: still, then 0.16 mm/ms
    model = shell_model(m.x, m.conn, card, 0.23, curves=[ramp, pull])
    model.pr_elem = np.arange(model.n_elems, dtype=np.int64)
    model.pr_val = np.full(model.n_elems, -p)               # presses down (normal is +z)
    model.pr_curve = np.zeros(model.n_elems, np.int64)
    nodes = np.arange(model.n_nodes)
    add_constraints(model, nodes, ["ux"], kind="velocity", curve=1, scale=1.0, group="pull")
    add_constraints(model, nodes, ["uy", "rx", "ry", "rz"], group="guide")
    rx, rtri = _plane(50.0, 10, np.eye(3))
    add_rigid_contact(model, rx, rtri, nodes, friction_row(mu), half=0.115, margin=0.5,
                      cell=8.0, depth=1.0)
    it = Integrator(model)
    ratio = []
    for tt in np.linspace(8.0, 40.0, 161):
        it.advance(tt)
        fn = it.state.ct_fn.sum()
        ratio.append(it.reactions()["pull"][0] / fn)
    ratio = np.array(ratio)
    fn_ref = p * 100.0
    assert it.state.ct_fn.sum() == pytest.approx(fn_ref, rel=0.01)
    err = abs(ratio.mean() / mu - 1)
    osc = (ratio.max() - ratio.min()) / 2 / mu
    # energy: the work of the pulling constraint goes into friction, kinetic and internal energy
    from afpform.solver import kernels as K
    en = it.energies()
    w_pull = it.state.sc[K.SC_WREAC]
    w_sum = en["contact_dissipation"] + en["kinetic"] + en["internal"] + en["hourglass"]
    with capsys.disabled():
        print(f"\n  sled mu = {mu}: mean {ratio.mean():.5f} ({100 * err:.3f} %), oscillation amplitude"
              f" {100 * osc:.3f} % over 5.1 mm of sliding; pull work {w_pull:.5g} J vs friction +"
              f" kinetic + internal {w_sum:.5g} J")
    assert err < 0.01
    assert w_sum == pytest.approx(w_pull, rel=0.02)


def test_friction_sled_deck_runs_and_returns_mu(tmp_path):
    """The shipped deck end to end (short): machine force / normal force = 0.88."""

    import h5py

    from afpform.deck import load_deck
    from afpform.solver.run import run_deck
    deck = load_deck(ROOT / "decks" / "examples" / "friction_sled.yaml",
                     ["control.end_time=12", "output.histories.every=0.25"])
    res = run_deck(deck, tmp_path, progress=False)
    assert res.status == "completed"
    with h5py.File(tmp_path / "results.h5") as f:
        t = f["histories/time"][:]
        pull = f["histories/reaction/sled_nodes/force"][:, 0]
        tool = f["histories/contact/sled-plane/force"][:]
    sliding = t > 8.0
    fn = -tool[sliding, 2]
    assert fn == pytest.approx(7.848e-5, rel=1e-3)               # p A in kN
    assert pull[sliding] / fn == pytest.approx(0.88, rel=1e-3)
    assert tool[sliding, 0] == pytest.approx(pull[sliding], rel=1e-3)   # the tool feels the drag


def test_initial_penetration_is_reported():
    """A plate started 0.2 mm inside the plane (half thickness 0.5) is reported with its depth."""
    alpha = 0.0
    R = _rotation_y(alpha)
    m = plate_mesh((10.0, 10.0), elements=(4, 4), origin=(-5.0, -5.0, 0.3))
    model = shell_model(m.x, m.conn, STEEL0, 1.0)
    rx, rtri = _plane(60.0, 6, R)
    add_rigid_contact(model, rx, rtri, np.arange(model.n_nodes), friction_row(0.2), half=0.5,
                      name="plate-plane", margin=1.0, cell=12.0, depth=2.0)
    lines = Integrator(model).initial_penetrations()
    assert len(lines) == 1 and "25 nodes start inside" in lines[0]
    assert "up to 0.2 " in lines[0]


def _run_deck_text(tmp_path, text: str, name: str):
    """Run the deck `text` (written to tmp_path/name) to its end; the results.h5 path."""
    from afpform.deck import load_deck
    from afpform.solver.run import run_deck
    p = tmp_path / name
    p.write_text(text)
    res = run_deck(load_deck(p), tmp_path / "out", progress=False)
    assert res.status == "completed"
    return tmp_path / "out" / "results.h5"


def _weight_on_ply_deck(curve: str, z: float, weight: str, gravity: str) -> str:
    """A ply (5 x 5 shells, only uz free) on a rigid base with a rigid weight over it, free
    along z: the deck text, with the curve line, the weight's origin z, its further keys and
    the gravity's extra keys given."""
    return f"""
afpform: 1
curves:
  {curve}
materials:
  ply: {{type: elastic, density: 1.193e-6, E: 20, nu: 0.3}}
parts:
  sheet:
    mesh: {{plate: {{size: [10, 10], elements: [5, 5]}}}}
    section: {{material: ply, thickness: 0.23}}
  base:
    rigid: {{surface: {{rectangle: {{size: 20, h: 5, origin: [5, 5, -0.115]}}}}}}
  weight:
    rigid:
      surface: {{rectangle: {{size: 8, h: 4, origin: [5, 5, {z}], normal: "-z"}}}}
      free: [uz]
{weight}sets:
  all: {{part: sheet, select: {{all: true}}}}
boundary:
  - {{set: all, fix: [ux, uy, rx, ry, rz]}}
loads:
  gravity: {{acceleration: [0, 0, "-9.81 m/s^2"]{gravity}}}
  damping: [{{q: 2.0}}]
contacts:
  - {{slave: sheet, master: base, friction: 0.2}}
  - {{slave: sheet, master: weight, friction: 0.2, damping: 0.5}}
control: {{end_time: 8}}
output: {{histories: {{every: 0.1}}, frames: {{every: 0}}}}
"""


def test_free_tool_rests_on_the_ply_under_its_own_weight(tmp_path):
    """A blankholder-like weight (free along z, 1 g) settles on a ply lying on a rigid base:
    the ply carries the weight and the base carries weight + ply."""
    text = _weight_on_ply_deck("ramp: {x: [0, 2], y: [0, 1]}", 0.115, '      mass: "1 g"\n',
                               ", curve: ramp")
    import h5py
    with h5py.File(_run_deck_text(tmp_path, text, "weight.yaml")) as f:
        on_weight = f["histories/contact/sheet-weight/force"][-1]
        on_base = f["histories/contact/sheet-base/force"][-1]
    g = 9.81e-3
    m_ply = 1.193e-6 * 0.23 * 100.0
    assert on_weight[2] == pytest.approx(1e-3 * g, rel=0.01)          # holds the weight up
    assert -on_base[2] == pytest.approx((1e-3 + m_ply) * g, rel=0.01)  # base carries both


def test_phase_timers_add_up_to_the_wall_time_of_the_steps():
    """The cycle-counter phase timers (Integrator.phase_times) against time.perf_counter
    around the advance calls: the phases of a block sliding on a plane sum to the measured
    wall time of the steps (the counter's rate is measured once, independently), and the
    element and tool-contact phases are not empty."""
    import time
    _, _, it, _ = _block_on_incline(30.0, 0.2, t_end=0.5)     # compiled, contact established
    p0 = it.phase_times()
    t0 = time.perf_counter()
    it.advance(it.time + 1e9, 20000)
    wall = time.perf_counter() - t0
    d = {k: v - p0[k] for k, v in it.phase_times().items()}
    assert sum(d.values()) == pytest.approx(wall, rel=0.05, abs=2e-3), (d, wall)
    assert d["elements"] > 0 and d["tool_contact"] > 0 and d["nodes"] > 0
    assert d["ply_search"] == 0.0 and d["ply_contact"] == 0.0


def test_damped_free_tool_falls_at_the_terminal_speed(tmp_path):
    """A free tool (no contact reached) with mass-proportional damping q under gravity:
    v(t) = -(g/q)(1 - exp(-q t)), z(t) = -(g/q)(t - (1 - exp(-q t))/q) (the ODE m dv/dt =
    -m g - m q v in closed form); the damping curve switches it off at t1, after which the
    tool falls freely (v grows by g per time)."""
    q, t1, t_end = 0.5, 6.0, 8.0
    text = f"""
afpform: 1
curves:
  settle: {{x: [0, {t1}, {t1 + 1e-6}], y: [1, 1, 0]}}
materials:
  ply: {{type: elastic, density: 1.193e-6, E: 20, nu: 0.3}}
parts:
  sheet:
    mesh: {{plate: {{size: [10, 10], elements: [2, 2]}}}}
    section: {{material: ply, thickness: 0.23}}
  weight:
    rigid:
      surface: {{rectangle: {{size: 8, h: 4, origin: [5, 5, 50], normal: "-z"}}}}
      free: [uz]
      mass: "1 g"
      damping: {{q: {q}, curve: settle}}
sets:
  all: {{part: sheet, select: {{all: true}}}}
boundary:
  - {{set: all, fix: all}}
loads:
  gravity: {{acceleration: [0, 0, "-9.81 m/s^2"]}}
contacts:
  - {{slave: sheet, master: weight, friction: 0.2}}
control: {{end_time: {t_end}}}
output: {{histories: {{every: 0.5}}, frames: {{every: 0}}}}
"""
    import h5py
    with h5py.File(_run_deck_text(tmp_path, text, "fall.yaml")) as f:
        t = f["histories/time"][:]
        uz = f["histories/tool/weight/displacement"][:, 2]
    g = 9.81e-3
    damped = t <= t1
    z = -(g / q) * (t - (1.0 - np.exp(-q * t)) / q)
    # the histories record u^{n+1} at t^n: a lag of about v dt (2e-5 mm here)
    np.testing.assert_allclose(uz[damped], z[damped], rtol=1e-3, atol=3e-5)
    z1 = -(g / q) * (t1 - (1.0 - np.exp(-q * t1)) / q)
    v1 = -(g / q) * (1.0 - np.exp(-q * t1))
    s = t[-1] - t1
    assert uz[-1] == pytest.approx(z1 + v1 * s - 0.5 * g * s * s, rel=2e-3)


def test_carried_tool_follows_its_carrier_then_rests_with_its_weight_and_force(tmp_path):
    """A light pressing tool (0.01 g, free along z, a force of 0.05 N down besides its weight)
    hung on a carrier that descends at 0.5 mm/ms from 1 mm above a ply on a base: the force
    (5 mm/ms^2 on that mass) catches the carrier up in 0.2 ms and would drive it ahead, so
    until it lands it moves with the carrier exactly (u = -0.5 t); then the ply holds it and
    the carrier goes on without it, and the ply carries the tool's weight + force, the base
    that plus the ply's weight (statics)."""
    text = _weight_on_ply_deck("lower: {x: [0, 4], y: [0, 1]}", 1.115,
                               '      mass: "0.01 g"\n      force: [0, 0, "-0.05 N"]\n'
                               '      carrier: {uz: {curve: lower, scale: -2}}\n', "")
    import h5py
    with h5py.File(_run_deck_text(tmp_path, text, "carried.yaml")) as f:
        t = f["histories/time"][:]
        uz = f["histories/tool/weight/displacement"][:, 2]
        on_weight = f["histories/contact/sheet-weight/force"][-1]
        on_base = f["histories/contact/sheet-base/force"][-1]
    g = 9.81e-3
    before = (t >= 0.3) & (t <= 1.8)                   # caught up at 0.2 ms, lands at 2 ms
    # on the carrier, within one step's travel (dt = 4.2e-4 ms: 2.1e-4 mm)
    np.testing.assert_allclose(uz[before], -0.5 * t[before], atol=2.5e-4)
    assert np.ptp(uz[before] + 0.5 * t[before]) < 1e-9      # the same lag all the way
    assert uz[-1] == pytest.approx(-1.0, abs=0.01)     # at rest on the ply, not at -2
    push = 5e-5 + 1e-5 * g                             # force + weight [kN]
    m_ply = 1.193e-6 * 0.23 * 100.0
    assert on_weight[2] == pytest.approx(push, rel=0.01)
    assert -on_base[2] == pytest.approx(push + m_ply * g, rel=0.01)


def _plate_between_moving_planes(full, t_end=3.0):
    """A steel plate (6 x 6 shells) flying down at a speed that varies across it towards a
    rigid plane that rises at 1 mm/ms (prescribed by a curve), a fixed plane above it facing
    down, friction 0.3. Returns (states at 40 times, skipped tool-entry evaluations)."""
    from afpform.solver import kernels as K
    m = plate_mesh((10.0, 10.0), elements=(6, 6), origin=(-5.0, -5.0, 0.0))
    model = shell_model(m.x, m.conn, STEEL0, 0.5,
                        curves=[(np.array([0.0, 3.0]), np.array([0.0, 3.0]))])
    nodes = np.arange(model.n_nodes)
    rx, rtri = _plane(40.0, 4, np.eye(3))
    add_rigid_contact(model, rx - [0.0, 0.0, 3.0], rtri, nodes, friction_row(0.3), half=0.25,
                      margin=1.0, cell=12.0, depth=2.0, name="lower", tool="lower")
    add_rigid_contact(model, rx[:, [1, 0, 2]] + [0.0, 0.0, 2.0], rtri, nodes, friction_row(0.3),
                      half=0.25, margin=1.0, cell=12.0, depth=2.0, name="upper", tool="upper")
    model.rig_curve[0, 2] = 0
    model.rig_scale[0, 2] = 1.0                      # the lower plane rises at 1 mm/ms
    it = Integrator(model)
    x0 = model.x0
    it.state.v[:, 2] = -0.5 - 0.3 * np.sin(x0[:, 0]) * np.cos(0.7 * x0[:, 1])
    it.state.v[:, 0] = 0.05 * np.sin(x0[:, 1])
    it.state.sc[K.SC_FULL_CONTACT] = 1.0 if full else 0.0
    out = []
    for tt in np.linspace(t_end / 40, t_end, 40):
        it.advance(tt)
        s = it.state
        out.append((s.x.copy(), s.v.copy(), s.w.copy(), s.ct_fn.copy(), s.ct_ft.copy(),
                    s.cp_acc.copy()))
    return out, it.state.sc[K.SC_NTSKIP]


def test_far_tool_contact_entries_wait_and_the_run_is_the_same_to_the_bit():
    """Tool-contact entries too far to touch (physics.contact.tool, "Far entries") are not
    evaluated until the search travel has covered half their clearance: the plate and the
    rising plane close 2.75 mm, the plate bounces off it (its friction dissipates) and flies
    up towards the upper plane, and every position, velocity, contact force and pair sum is
    bit-identical to the run that evaluates every entry in every step."""
    ref, nskip_ref = _plate_between_moving_planes(True)
    got, nskip = _plate_between_moving_planes(False)
    assert nskip_ref == 0.0
    assert ref[-1][1][:, 2].mean() > 1.0              # bounced: up at about 1.5 mm/ms
    assert ref[-1][5][0, ACC_DISS] > 0.0              # with friction on the lower plane
    steps = 3.0 / 2.9e-4
    assert nskip > 0.5 * 2 * 49 * steps               # most evaluations waited
    for a, b in zip(ref, got, strict=True):
        for u, w in zip(a, b, strict=True):
            assert np.array_equal(u, w)
