"""Shell-shell contact: stacking without penetration, tack strength, ply-on-ply friction."""

import numpy as np
import pytest

from afpform.model.build import add_constraints, add_shell_contact
from afpform.physics.contact.pairs import friction_row
from afpform.physics.loads import DQ_ALL
from afpform.solver.bundles import ply_contact_args
from afpform.solver.integrator import Integrator
from tests.helpers import PLY_STACK_CARD, PLY_T, ROOT, ply_stack

CARD = PLY_STACK_CARD
T = PLY_T
_stack = ply_stack


def _press_top(model, top, p):
    """Pressure p on the elements top (curve 0) and mass damping 2 /ms on every node."""
    model.pr_elem, model.pr_val = top.astype(np.int64), np.full(len(top), -p)
    model.pr_curve = np.zeros(len(top), np.int64)
    model.dq = np.full((model.n_nodes, 1), 2.0)
    model.dq_dof = np.array([DQ_ALL])     # (it was empty: the kernel read past its end)
    model.dq_curve = np.array([-1])


def test_stack_of_four_plies_pressed_at_1_MPa_does_not_interpenetrate():
    p = 1e-3                                                      # 1 MPa in GPa
    model, nodes, elems = _stack(4, curves=[([0.0, 2.0, 1e9], [0.0, 1.0, 1.0])])
    for k in range(3):                                            # ply k+1 on ply k, both ways
        add_shell_contact(model, nodes[k + 1], elems[k], friction_row(0.3), name=f"{k + 1}-{k}")
        add_shell_contact(model, nodes[k], elems[k + 1], friction_row(0.3), name=f"{k}-{k + 1}")
    add_constraints(model, nodes[0], ["ux", "uy", "uz", "rx", "ry", "rz"], group="base")
    for k in range(1, 4):
        add_constraints(model, nodes[k], ["ux", "uy", "rx", "ry", "rz"], group=f"guide{k}")
    _press_top(model, elems[3], p)
    it = Integrator(model)
    worst = np.inf
    for tt in np.linspace(0.5, 6.0, 12):
        it.advance(tt)
        z = it.state.x[:, 2]
        for k in range(3):
            worst = min(worst, (z[nodes[k + 1]] - z[nodes[k]]).min())
    # every interface carries the pressure; the gap closes by at most 5 % of a ply thickness
    assert worst > 0.95 * T, worst
    assert it.reactions()["base"][2] == pytest.approx(p * 36.0, rel=0.02)


def test_a_ply_edge_is_rounded_a_node_beside_it_is_pushed_in_plane_never_through_the_ply():
    """Two plies side by side in one plane, their edges 2T apart, the second sliding toward
    the first at 0.5 mm/ms. The contact surface is each ply's offset surface rounded round its
    edge (radius T): nothing touches until the edges are T apart, then the edges bounce apart in
    plane. With the facet normal there (a node level with the facet: a penetration of the whole
    thickness) the edge nodes were launched out of plane at about T sqrt(alpha) / dt."""
    model, nodes, elems = _stack(2, beside=2.0 * T)
    add_shell_contact(model, nodes[1], elems[0], friction_row(0.0), name="b-a")
    add_shell_contact(model, nodes[0], elems[1], friction_row(0.0), name="a-b")
    it = Integrator(model)
    it.state.v[nodes[1], 0] = -0.5
    it.advance(0.2)                                      # 0.1 mm of travel: out of reach
    assert np.abs(it.state.v[nodes[0]]).max() == 0.0
    closest = np.inf
    for tt in np.linspace(0.21, 3.0, 280):
        it.advance(tt)
        x = it.state.x
        closest = min(closest, x[nodes[1], 0].min() - x[nodes[0], 0].max())
        assert np.abs(x[:, 2]).max() < 1e-9              # nothing leaves the plane
    v = it.state.v
    m = model.mass
    assert 0.5 * T < closest < T                         # they touched, the edges held
    # after the bounce the first ply carries most of the momentum and the two separate;
    # momentum along x is conserved
    assert v[nodes[0], 0].mean() < -0.25
    assert v[nodes[1], 0].mean() > v[nodes[0], 0].mean()
    assert (m * v[:, 0]).sum() == pytest.approx(-0.5 * m[nodes[1]].sum(), rel=1e-6)


def test_a_node_in_a_sharp_groove_keeps_its_side_when_its_closest_facet_changes_wall():
    """Two plies folded into nested V grooves (walls at 50 deg: their normals 100 deg apart),
    T + 0.001 mm apart along the walls' normals, the upper one 0.0005 mm off centre, pressed
    in and moving across at 0.01 mm/ms. Its groove nodes come to the bisector, where their
    closest facet changes from one wall to the other while they touch. The side is the one
    they are on: with the side of their last push (whose dot with the new wall's normal is
    cos 100 deg < 0) they were put behind the other wall, 2T deep, and launched at 555 mm/ms
    (in a 2 mm Double Sine fold at 60 mm/ms, at walls 90 deg apart)."""
    beta, off = np.radians(50.0), 0.0005

    def groove(x, k):
        x[:, 0] -= off * k                                    # the upper ply off centre
        x[:, 2] += np.abs(x[:, 0] - 3.0 + off * k) * np.tan(beta)
        return x

    model, nodes, elems = _stack(2, gap=T * (1.0 / np.cos(beta) - 1.0) + 0.001,
                                 curves=[([0, 1e9], [1, 1])], shape=groove)
    add_shell_contact(model, nodes[1], elems[0], friction_row(0.0), name="upper-lower")
    add_constraints(model, nodes[0], ["ux", "uy", "uz", "rx", "ry", "rz"], group="base")
    _press_top(model, elems[1], 1e-6)
    it = Integrator(model)
    it.state.v[nodes[1], 0] = 0.01
    walls = np.array([[np.sin(beta), 0.0, np.cos(beta)], [-np.sin(beta), 0.0, np.cos(beta)]])
    corner = np.array([3.0, 0.0, 0.0])
    groove_nodes = nodes[1][np.abs(model.x0[nodes[1], 0] - (3.0 - off)) < 1e-9]
    vmax, dmin, crossed = 0.0, np.inf, False
    for tt in np.linspace(0.01, 2.0, 200):
        it.advance(tt)
        x = it.state.x
        vmax = max(vmax, np.abs(it.state.v[nodes[1]]).max())
        # distance of the upper ply's nodes to the lower ply's walls (the nearer one)
        dmin = min(dmin, ((x[nodes[1]] - corner) @ walls.T).min(axis=1).min())
        crossed |= bool(np.any(x[groove_nodes, 0] > 3.0))
    assert crossed                                            # the closest wall changed
    assert vmax < 0.5                                         # nothing launched (0.09)
    assert 0.9 * T < dmin < T                                 # on the walls, never through


def test_a_node_between_two_layers_of_a_folded_ply_is_on_the_side_where_it_is():
    """A ply between two layers of a ply folded over itself (a Z fold: the layers face the same
    way), squeezed by 0.002 mm: it touches the lower layer (0.0015 mm deep), which pushes it up.
    When it passes the middle its closest facet changes to the upper layer, whose normal is
    the push's (0 deg apart), but the node is below that layer: the push's side put it
    behind, 2T deep (as the back of a layer of ply 1's fold did to a ply-2 node in the 2 mm
    Double Sine, whose gap went from -0.001 to -0.46 mm in one step), and launched it. It is on
    the side where it is: it stays between the layers, at the speed the squeeze gives it."""
    z = (0.0, T - 0.0015, 2.0 * T - 0.002)

    def layers(x, k):
        x[:, 2] = z[k]
        return x

    model, nodes, elems = _stack(3, shape=layers)
    add_shell_contact(model, nodes[1], np.concatenate([elems[0], elems[2]]), friction_row(0.0),
                      name="ply-fold")
    add_constraints(model, np.concatenate([nodes[0], nodes[2]]),
                    ["ux", "uy", "uz", "rx", "ry", "rz"], group="fold")
    it = Integrator(model)
    vmax, zlo, zhi, crossed = 0.0, np.inf, -np.inf, False
    for tt in np.linspace(0.005, 1.0, 200):
        it.advance(tt)
        zs = it.state.x[nodes[1], 2]
        vmax = max(vmax, np.abs(it.state.v[nodes[1]]).max())
        zlo, zhi = min(zlo, zs.min()), max(zhi, zs.max())
        crossed |= bool(zs.max() > 0.5 * (z[0] + z[2]))
    assert crossed                                     # the closest layer changed
    assert vmax < 1.0                                  # 0.38 (the push's side: 546 mm/ms)
    assert T - 0.0025 < zlo and zhi < T + 0.0005      # never 0.0025 mm into either layer


def test_a_node_pressed_into_a_groove_takes_both_walls_and_comes_to_rest():
    """A ply folded into a V groove (walls at 45 deg: their normals 90 deg apart) pressed at
    1 MPa into the same groove of a fixed ply, under mass damping 2 /ms. Its crease nodes are
    pressed into both walls at once. With one facet pushing per step (the closest, which
    changes wall from step to step) they jittered at the velocity change one wall's force
    gives in one step, and the contact's damping took out energy that the switching force
    put in (the closing pockets of the 2 mm Double Sine: 16 mm/ms, a dissipation counter of
    2.4 J against 0.08 J of external work). With both walls pushing, the ply comes to rest in
    the groove: its speed, and the contact dissipation after the first millisecond, decay
    to nothing."""
    beta = np.radians(45.0)

    def groove(x, k):
        x[:, :2] = 3.0 + (x[:, :2] - 3.0) * (1.0 - 0.2 * k)     # the upper ply inside the lower
        x[:, 2] += np.abs(x[:, 0] - 3.0) * np.tan(beta) + k * T / np.cos(beta)
        return x

    model, nodes, elems = _stack(2, gap=-T, curves=[([0, 1e9], [1, 1])], shape=groove)
    add_shell_contact(model, nodes[1], elems[0], friction_row(0.0), name="upper-lower")
    add_constraints(model, nodes[0], ["ux", "uy", "uz", "rx", "ry", "rz"], group="base")
    _press_top(model, elems[1], 1e-3)
    it = Integrator(model)
    crease = nodes[1][np.abs(model.x0[nodes[1], 0] - 3.0) < 1e-9]
    vlate, d1 = 0.0, None
    for tt in np.linspace(0.02, 3.0, 150):
        it.advance(tt)
        if tt > 2.0:
            vlate = max(vlate, np.abs(it.state.v[crease]).max())
        if d1 is None and tt >= 1.0:
            d1 = it.energies()["contact_dissipation"]
    d3 = it.energies()["contact_dissipation"]
    # one wall per step: 0.26 mm/ms, and the dissipation grew by 3.7e-5 J/ms without end
    assert vlate < 1e-3
    assert d3 - d1 < 0.01 * d1


def test_a_one_way_pair_sees_a_fast_master_ply_coming():
    """One-way pair (the upper ply's nodes on the lower ply's shells), the upper ply at rest,
    the lower one coming up at 1 mm/ms from 3 mm away: out of reach of the first search. The
    candidate lists must be rebuilt because the master moves (its nodes are no slaves): the
    plies meet at their surfaces and the upper one takes the momentum (the sum is conserved);
    when only the slaves' speed counted, the lower ply passed through the upper one."""
    model, nodes, elems = _stack(2, gap=3.0 - T)
    add_shell_contact(model, nodes[1], elems[0], friction_row(0.0), name="upper-lower")
    it = Integrator(model)
    it.state.v[nodes[0], 2] = 1.0
    closest = np.inf
    for tt in np.linspace(0.005, 5.0, 1000):
        it.advance(tt)
        z = it.state.x[:, 2]
        closest = min(closest, z[nodes[1]].min() - z[nodes[0]].max())
    m, v = model.mass, it.state.v
    assert 0.5 * T < closest < T                     # they touched at the surfaces, no deeper
    assert v[nodes[1], 2].mean() > 0.5                # the upper ply was pushed up
    assert (m * v[:, 2]).sum() == pytest.approx(m[nodes[0]].sum(), rel=1e-6)


def test_tack_needs_the_separation_stress_times_the_bonded_area():
    sigma = 1e-5                                                  # 1.0e-2 MPa in GPa
    pull = ([0.0, 1e9], [1.0, 1.0])                             # constant lift velocity
    model, nodes, elems = _stack(2, gap=-1e-5, curves=[pull])    # touching: bonded
    add_shell_contact(model, nodes[1], elems[0], friction_row(0.5, tack=sigma), name="tack")
    add_constraints(model, nodes[0], ["ux", "uy", "uz", "rx", "ry", "rz"], group="base")
    add_constraints(model, nodes[1], ["ux", "uy", "rx", "ry", "rz"], group="guide")
    # slow enough that the bond opening (sigma A_s / k ~ 1e-5 mm) spans many samples
    add_constraints(model, nodes[1], ["uz"], kind="velocity", curve=0, scale=2e-4, group="lift")
    it = Integrator(model)
    peak = 0.0
    for tt in np.linspace(0.002, 0.6, 300):
        it.advance(tt)
        peak = max(peak, it.reactions()["lift"][2])
    assert peak == pytest.approx(sigma * 36.0, rel=0.05)
    # released: the plies have separated and the bonds broke
    assert it.reactions()["lift"][2] == pytest.approx(0.0, abs=1e-3 * sigma * 36)
    assert it.energies()["cohesive"] > 0.0


def test_ply_on_ply_friction_returns_mu():
    p, mu = 1e-6, 1.37
    model, nodes, elems = _stack(2, size=6.0, curves=[([0.0, 2.0, 1e9], [0.0, 1.0, 1.0]),
                                                     ([0.0, 3.0, 4.0, 1e9], [0.0, 0.0, 0.1, 0.1])])
    add_shell_contact(model, nodes[1], elems[0], friction_row(mu), name="top-bottom")
    add_constraints(model, nodes[0], ["ux", "uy", "uz", "rx", "ry", "rz"], group="base")
    add_constraints(model, nodes[1], ["ux"], kind="velocity", curve=1, scale=1.0, group="pull")
    add_constraints(model, nodes[1], ["uy", "rx", "ry", "rz"], group="guide")
    top = elems[1]
    model.pr_elem, model.pr_val = top.astype(np.int64), np.full(len(top), -p)
    model.pr_curve = np.zeros(len(top), np.int64)
    it = Integrator(model)
    ratios = []
    for tt in np.linspace(5.0, 12.0, 30):
        it.advance(tt)
        ratios.append(it.reactions()["pull"][0] / it.state.st_fn.sum())
    assert np.mean(ratios) == pytest.approx(mu, rel=0.01)
    # momentum: the drag on the bottom ply equals the pull on the top one
    assert -it.reactions()["base"][0] == pytest.approx(it.reactions()["pull"][0], rel=0.01)


def test_tack_deck_two_plies_release_at_tack_times_area(tmp_path):
    """The shipped deck: the symmetric pair's normal forces sum to -tack x area at release."""

    import h5py

    from afpform.deck import load_deck
    from afpform.solver.run import run_deck
    deck = load_deck(ROOT / "decks" / "examples" / "tack_peel.yaml")
    assert run_deck(deck, tmp_path, progress=False).status == "completed"
    with h5py.File(tmp_path / "results.h5") as f:
        total = f["histories/contact/top-bottom/normal"][:] + f["histories/contact/bottom-top/normal"][:]
        coh = f["histories/energy/cohesive"][-1]
    assert total.min() == pytest.approx(-1e-5 * 36.0, rel=0.05)
    assert total[-1] == 0.0 and coh > 0.0


def _run_approach(full, t_end=3.0):
    """Two plies, the lower one coming up at 1 mm/ms from 1 mm below and waving (its nodes'
    speeds vary across it), the upper one free; pairs both ways with friction and tack. Returns
    (states at 40 times, skipped entry evaluations, the upper ply's mean speed at the end)."""
    from afpform.solver import kernels as K
    model, nodes, elems = _stack(2, gap=1.0 - T)
    add_shell_contact(model, nodes[1], elems[0], friction_row(0.3, tack=1e-6), name="upper-lower")
    add_shell_contact(model, nodes[0], elems[1], friction_row(0.3, tack=1e-6), name="lower-upper")
    it = Integrator(model)
    x0 = model.x0[nodes[0]]
    it.state.v[nodes[0], 2] = 1.0 + 0.3 * np.sin(x0[:, 0]) * np.cos(0.7 * x0[:, 1])
    it.state.v[nodes[0], 0] = 0.05 * np.sin(x0[:, 1])
    it.state.sc[K.SC_FULL_CONTACT] = 1.0 if full else 0.0
    out = []
    for tt in np.linspace(t_end / 40, t_end, 40):
        it.advance(tt)
        out.append((it.state.x.copy(), it.state.v.copy(), it.state.w.copy(), it.state.st_fn.copy()))
    return out, it.state.sc[K.SC_NSKIP], float(it.state.v[nodes[1], 2].mean())


def test_far_ply_contact_entries_wait_and_the_run_is_the_same_to_the_bit():
    """Entries too far to touch are not evaluated (physics.contact.ply, "far entries") until
    the search travel has covered half their clearance: the plies approach over 0.77 mm,
    touch, bond and bounce, and every position, velocity and contact force is bit-identical to
    the run that evaluates every entry in every step."""
    ref, nskip_ref, vup = _run_approach(True)
    got, nskip, _ = _run_approach(False)
    assert nskip_ref == 0.0
    assert vup > 0.3                                 # they touched: the upper ply was pushed up
    assert nskip > 0.0                               # and entries waited on the way
    for a, b in zip(ref, got, strict=True):
        for u, w in zip(a, b, strict=True):
            assert np.array_equal(u, w)


def test_contact_ranges_take_every_entry_once_in_blocks_dealt_in_turn():
    """range_entry: with nr ranges every entry belongs to exactly one range, and each range
    holds about 1/nr of every stretch of the entry list (the pairs lie in it one after the
    other, so contiguous ranges gave one thread a pair's cheap entries and another the
    costly ones)."""
    from afpform.physics.contact.ranges import ENTRY_BLOCK, range_entry
    for ns, nr in ((1000, 1), (5000, 2), (5003, 3), (130, 4)):
        owner = np.full(ns, -1)
        for t in range(nr):
            for i in range(ns):
                s = range_entry(i, t, nr)
                if s >= ns:
                    break
                assert owner[s] == -1
                owner[s] = t
        assert (owner >= 0).all()
        if nr == 1:
            continue
        for third in np.array_split(owner, 3):          # three pairs one after the other
            counts = np.bincount(third, minlength=nr)
            assert counts.max() - counts.min() <= 2 * ENTRY_BLOCK


def _pressed_stack(p, fric, nranges=1, n=24):
    """A 4-ply stack of n x n mm (1 mm shells; n = 24: 3 750 ply-contact entries, two-way
    pairs of row fric, the plies' nodes over each other's) on a rigid plane (n = 24: 2 500
    tool entries), pressed at p, its contact loops split into nranges ranges; the
    Integrator."""
    from afpform.model.build import add_rigid_contact
    from afpform.solver.bundles import step_bundles
    assert n <= 30                                  # the plane's grid reaches x, y = 30
    model, nodes, elems = _stack(4, size=float(n), ne=n,
                                 curves=[([0.0, 1.0, 1e9], [0.0, 1.0, 1.0])])
    for k in range(3):
        add_shell_contact(model, nodes[k + 1], elems[k], fric, name=f"{k + 1}-{k}")
        add_shell_contact(model, nodes[k], elems[k + 1], fric, name=f"{k}-{k + 1}")
    g = np.linspace(-6.0, 30.0, 7)
    X, Y = np.meshgrid(g, g)
    rx = np.c_[X.ravel(), Y.ravel(), np.full(X.size, -0.5 * T)]
    tri = [[j * 7 + i, j * 7 + i + 1, j * 7 + i + 8] for j in range(6) for i in range(6)]
    tri += [[j * 7 + i, j * 7 + i + 8, j * 7 + i + 7] for j in range(6) for i in range(6)]
    add_rigid_contact(model, rx, np.array(tri, np.int64), np.arange(model.n_nodes),
                      friction_row(0.2), half=0.5 * T, margin=0.3, cell=8.0, depth=0.2)
    for k in range(4):
        add_constraints(model, nodes[k], ["ux", "uy", "rx", "ry", "rz"], group=f"guide{k}")
    _press_top(model, elems[3], p)
    it = Integrator(model)
    s = it.state
    s.cbuf = np.zeros((nranges,) + s.cbuf.shape[1:])
    s.tacc = np.zeros((nranges,) + s.tacc.shape[1:])
    s.tsc = np.zeros((nranges,) + s.tsc.shape[1:])
    it._bundles = step_bundles(model, s)
    return it


def test_parallel_contact_ranges_give_the_serial_forces():
    """A 4-ply stack of 16 x 16 mm (1 734 ply-contact entries, two-way pairs) on a rigid
    plane (1 156 tool entries; both above SERIAL_ENTRIES, so the loops run in ranges),
    pressed at 1 MPa: the force loops split into 3 ranges give the run of one serial range,
    to rounding (only the order in which a node's forces add up differs)."""
    from afpform.physics.contact.ranges import ACC_FN, SERIAL_ENTRIES
    p = 1e-3

    def run(nranges):
        it = _pressed_stack(p, friction_row(0.3), nranges, n=16)
        s, model = it.state, it.model
        assert len(model.cs_node) >= SERIAL_ENTRIES and len(model.sh_node) >= SERIAL_ENTRIES
        it.advance(1.5)
        return s.x.copy(), s.cp_acc[:, ACC_FN].sum(), s.sp_acc[:, ACC_FN].copy()

    x1, tool1, ply1 = run(1)
    x3, tool3, ply3 = run(3)
    assert abs(x1[:, 2].min()) < 0.05 * T     # the bottom ply's mid-surface rests on the plane
    assert tool1 == pytest.approx(p * 16.0 ** 2, rel=0.02)    # and the plane carries the load
    np.testing.assert_allclose(x3, x1, rtol=0, atol=1e-9 * T)
    assert tool3 == pytest.approx(tool1, rel=1e-9)
    np.testing.assert_allclose(ply3, ply1, rtol=1e-9)


def _closest_by_projection(p, a, b, c):
    """Closest point of triangle abc to p, found another way than the kernels' (Ericson's
    Voronoi regions): the projection onto the plane when it falls inside, else the nearest
    of the three edges' clamped projections."""
    e1, e2 = b - a, c - a
    u, w = np.linalg.solve([[e1 @ e1, e1 @ e2], [e1 @ e2, e2 @ e2]], [e1 @ (p - a), e2 @ (p - a)])
    if u >= 0 and w >= 0 and u + w <= 1:
        return a + u * e1 + w * e2
    ends = ((a, b), (b, c), (c, a))
    qs = [s + np.clip((p - s) @ (e - s) / ((e - s) @ (e - s)), 0.0, 1.0) * (e - s) for s, e in ends]
    return min(qs, key=lambda q: np.linalg.norm(p - q))


def _probe_in_groove(normal):
    """A fixed ply folded into a V groove along y at x = 3 (walls at 16 deg: their normals 32
    deg apart, the angle between the facets whose push alternated in the 2 mm Double Sine's
    closing), and one node of a second ply (the others 20 mm away) as the probe; the contact
    force on every node as a function of the positions (no velocity), and k."""
    from afpform.physics import bundles as B
    from afpform.physics.contact.pairs import FR_ALPHA
    from afpform.physics.contact.ply import shell_contact_forces, shell_search
    from afpform.solver.bundles import fill
    beta = np.radians(16.0)

    def shape(x, k):
        x[:, 2] = np.abs(x[:, 0] - 3.0) * np.tan(beta) if k == 0 else x[:, 2] + 20.0
        return x

    m, nodes, elems = _stack(2, shape=shape)
    add_shell_contact(m, nodes[1], elems[0], friction_row(0.0, smooth_max=normal == "smooth_max"),
                      name="probe-groove")
    s = Integrator(m).state
    dt = 1e-3

    def forces(x):
        s.x[:] = x
        s.v[:] = 0.0
        s.st_fn[:] = 0.0
        fext = np.zeros_like(s.fext)
        shell_search(s.x, fill(B.PlyContact, m, s))
        shell_contact_forces(*ply_contact_args(m, s, dt, False, fext))
        return fext

    probe = nodes[1][15]
    x = s.x.copy()

    def place(px, py, depth):
        """x with the probe at (px, py) above the groove, about depth into its wall."""
        y = x.copy()
        y[probe] = [px, py, abs(px - 3.0) * np.tan(beta) + (T - depth) / np.cos(beta)]
        return y

    return m, probe, place, forces, m.sp_fric[0, FR_ALPHA] * m.mass[probe] / dt ** 2


def test_smooth_max_pushes_as_the_gradient_of_one_potential():
    """normal: smooth_max. A node pressed into several facets (over the bisector of a 32 deg
    groove, beside it over one wall, over a wall's vertex and edges): the contact forces on
    the node and on every facet node are minus the gradient of W(P) = k P^2 / 2, P =
    (sum p_i^8)^(1/8) of the penetrations p_i = T - d_i, computed here by central differences
    with the distances to a closest point found another way. And the force is continuous
    across the bisector, where the closest facet's jumps (the switching that pumped)."""
    from afpform.physics.contact.pairs import SMOOTH_Q
    m, probe, place, forces, k = _probe_in_groove("smooth_max")

    def energy(x):
        pq = 0.0
        for tri in m.sh_tri:
            d = np.linalg.norm(x[probe] - _closest_by_projection(x[probe], *x[tri]))
            if T - d > 0.0:
                pq += (T - d) ** SMOOTH_Q
        return 0.5 * k * pq ** (2.0 / SMOOTH_Q)

    h = 1e-7
    for px, py, depth in [(3.0, 2.5, 0.03), (3.02, 2.5, 0.03), (2.97, 3.0, 0.02),
                          (3.05, 2.95, 0.04), (2.0, 2.0, 0.03)]:
        x = place(px, py, depth)
        f = forces(x)
        moved = np.flatnonzero(np.abs(f).sum(axis=1))
        assert probe in moved and len(moved) >= 4           # the probe and two facets at least
        grad = np.zeros((len(moved), 3))
        for i, nid in enumerate(moved):
            for j in range(3):
                xp, xm = x.copy(), x.copy()
                xp[nid, j] += h
                xm[nid, j] -= h
                grad[i, j] = (energy(xp) - energy(xm)) / (2 * h)
        np.testing.assert_allclose(f[moved, :3], -grad, rtol=0,
                                   atol=2e-6 * np.abs(f[probe, :3]).max())
        np.testing.assert_allclose(f[:, :3].sum(axis=0), 0.0, atol=1e-12)   # momentum
    # across the bisector: smooth_max changes by O(offset), the closest facet jumps
    jump = {}
    for normal in ("smooth_max", "closest"):
        _, pr, pl, fo, _ = (m, probe, place, forces, k) if normal == "smooth_max" else \
            _probe_in_groove(normal)
        fa, fb = fo(pl(3.0 - 1e-5, 2.5, 0.03))[pr, :3], fo(pl(3.0 + 1e-5, 2.5, 0.03))[pr, :3]
        jump[normal] = np.linalg.norm(fa - fb) / np.linalg.norm(fa)
    assert jump["smooth_max"] < 1e-3
    assert jump["closest"] > 0.4                 # 2 sin 16 deg = 0.55: one wall, then the other


def test_smooth_max_over_the_masters_nodes_is_as_stiff_as_the_closest_facet():
    """normal: smooth_max on a 4-ply stack (12 x 12 mm) whose nodes lie exactly over the master's nodes
    (vertices of six triangles: P = 6^(1/8) p, the contact 6^(1/4) = 1.57x stiffer there),
    pressed at 1 MPa (ramped over 1 ms): with its penalty factor scaled by 6^(-1/4)
    (SMOOTH_K) it comes to rest as the closest facet does; with the unscaled penalty 0.1 the
    nodes oscillate at the step's period (|v| about 1 mm/ms) and the contact damping takes
    out what the unstable step puts in."""
    from afpform.physics.contact.pairs import FR_ALPHA, SMOOTH_K
    vmax, diss = {}, {}
    for case in ("scaled", "unscaled"):
        fric = friction_row(0.3, smooth_max=True)
        assert fric.fric[FR_ALPHA] == pytest.approx(0.1 * SMOOTH_K)
        if case == "unscaled":
            fric.fric[FR_ALPHA] = 0.1
        it = _pressed_stack(1e-3, fric, n=12)
        it.advance(1.5)
        vmax[case] = np.abs(it.state.v).max()
        diss[case] = it.energies()["contact_dissipation"]
    assert vmax["scaled"] < 1e-6 and diss["scaled"] < 1e-5
    assert vmax["unscaled"] > 0.1 and diss["unscaled"] > 0.1


def test_a_fast_peel_releases_the_tack_energy_the_forces_stored():
    """Two plies bonded by tack (10 kPa on 1 mm^2 nodes: the strength gap sigma A / k is
    1e-5 mm), the lower fixed, the upper leaving at 0.05 mm/ms: 8e-6 mm per step, so a bond
    breaks one step after it held at up to 1e-5 mm, past its strength gap by up to 0.8 of it.
    No tool and no damping, so the contact forces' work (external) plus the released tack
    energy (cohesive) must be zero: the law 'the tools supply what the run uses' with no
    supply (to 5e-5 here). The counter 1/2 k g^2 at the breaking gap g counted g / g_last
    times what the springs stored (in the hemisphere quarter, 47x what all its bonds can
    hold). Faster, at 0.2 mm/ms, the bonds break within one step: no tension, nothing
    released."""
    for v0, released in ((0.05, True), (0.2, False)):
        model, nodes, elems = _stack(2, gap=-1e-7)
        add_shell_contact(model, nodes[1], elems[0], friction_row(0.0, damping=0.0, tack=1e-5),
                          name="upper-lower")
        add_constraints(model, nodes[0], ["ux", "uy", "uz", "rx", "ry", "rz"], group="base")
        it = Integrator(model)
        it.state.v[nodes[1], 2] = v0
        it.advance(0.2)
        e = it.energies()
        assert (it.state.st_bond == -1.0).sum() == len(nodes[1])       # every bond released
        if released:
            assert e["cohesive"] > 1e-9 and e["external"] < 0.0      # the tack took work out
            assert abs(e["external"] + e["cohesive"]) < 1e-3 * e["cohesive"]
        else:
            assert e["cohesive"] == 0.0
            assert abs(e["external"]) < 1e-10     # the initial 1e-7 mm squeeze's energy only
