"""Nodes tied to rigid tools: the picture-frame kinematics with four hinged bars against the
closed-form machine force of a St. Venant-Kirchhoff specimen, and a tie along the fibres."""

import numpy as np
import pytest

from afpform.deck import load_deck
from afpform.solver.integrator import Integrator
from afpform.solver.setup import build_model

L, T, E, NU, V, DMAX = 100.0, 1.0, 0.01, 0.3, 1.0, 40.0


def frame_angle(d):
    """Half angle alpha at the fixed hinge (from the vertical diagonal): cos a = (sqrt2 L + d)/2L."""
    return np.arccos((np.sqrt(2) * L + d) / (2 * L))


def machine_force(d):
    """F_m = dW/dd for W = mu sin^2(theta) L^2 t / 2 (SVK, the frame's homogeneous shear with
    unstretched edges: E12 = sin(theta)/2), theta = pi/2 - 2 alpha, dtheta/dd = 1/(L sin a)."""
    a = frame_angle(d)
    th = np.pi / 2 - 2 * a
    mu = E / (2 * (1 + NU))
    return mu * L * T * np.sin(th) * np.cos(th) / np.sin(a)


def frame_deck(tmp_path, along="all", fibre_angle=0):
    tt = np.linspace(0.0, DMAX / V, 81)
    rot = np.pi / 4 - frame_angle(V * tt)            # the bottom-right bar turns counter-clockwise
    c = lambda x, y: f"{{x: {list(map(float, x))}, y: {list(map(float, y))}}}"  # noqa: E731
    h = np.sqrt(2) * L
    bar = "{{rigid: {{surface: {{rectangle: {{size: 1, h: 1, origin: [0, {y}, -5]}}}}, " \
          "centre: [0, {y}, 0], motion: {{{m}rotation: {{axis: [0, 0, {s}], curve: turn}}}}}}}}"
    up = "uy: {curve: lift}, "
    text = f"""afpform: 1
curves:
  turn: {c(tt, rot)}
  lift: {c(tt, V * tt)}
materials:
  soft: {{type: elastic, density: 1.0e-6, E: {E}, nu: {NU}}}
parts:
  sheet:
    mesh: {{plate: {{size: [{L}, {L}], elements: [10, 10], rotation: 45}}}}
    section: {{material: soft, thickness: {T}, fibre_angle: {fibre_angle}}}
  br: {bar.format(y=0, m="", s=1)}
  bl: {bar.format(y=0, m="", s=-1)}
  tr: {bar.format(y=h, m=up, s=-1)}
  tl: {bar.format(y=h, m=up, s=1)}
sets:
  e_br: {{part: sheet, select: {{edge: ymin}}}}
  e_bl: {{part: sheet, select: {{edge: xmin}}}}
  e_tr: {{part: sheet, select: {{edge: xmax}}}}
  e_tl: {{part: sheet, select: {{edge: ymax}}}}
boundary:
  - {{set: e_br, tie: {{tool: br, along: {along}}}}}
  - {{set: e_bl, tie: {{tool: bl, along: {along}}}}}
  - {{set: e_tr, tie: {{tool: tr, along: {along}}}}}
  - {{set: e_tl, tie: {{tool: tl, along: {along}}}}}
loads:
  damping: [{{q: 0.5}}]
control: {{end_time: {DMAX / V}}}
"""
    p = tmp_path / "frame.yaml"
    p.write_text(text)
    return build_model(load_deck(p))


def test_tied_edges_follow_the_hinged_bars_and_the_machine_force_is_closed_form(tmp_path):
    model = frame_deck(tmp_path)
    it = Integrator(model)
    ds, work = [], []
    for d in np.linspace(2.0, DMAX, 39):
        it.advance(d / V)
        ds.append(d)
        work.append(it.energies()["external"])
        # the tied corners sit on the hinges: the pulled one at (0, sqrt2 L + d)
        top = np.argmax(model.x0[:, 1])
        assert it.state.x[top] == pytest.approx([0.0, np.sqrt(2) * L + d, 0.0], abs=1e-6 * L)
    ds, work = np.array(ds), np.array(work)
    fm = np.gradient(work, ds)                           # virtual work: F_m = dW/dd
    ref = machine_force(ds)
    sel = ds > 6.0
    assert fm[sel] == pytest.approx(ref[sel], rel=0.03)
    # the internal energy is the closed-form strain energy (quasi-static pull)
    th = np.pi / 2 - 2 * frame_angle(DMAX)
    w_ref = 0.5 * E / (2 * (1 + NU)) * np.sin(th) ** 2 * L * L * T
    assert it.energies()["internal"] == pytest.approx(w_ref, rel=0.02)


def test_tie_along_the_fibres_leaves_the_cross_direction_free(tmp_path):
    """Tied along the fibres only: each tied node follows the bar except in the free
    in-plane direction across its (tool-rotated) fibre: the position off that direction
    (along the fibre and out of plane) is the bar's, the component along it is free (it
    differs), the free direction is normal to the fibre and in the plane, and with fewer
    constraints the quasi-static strain energy cannot exceed the
    fully tied frame's (a minimum over a larger set)."""
    full = Integrator(frame_deck(tmp_path))
    full.advance(20.0)
    m = frame_deck(tmp_path, along="fibre", fibre_angle=0)
    part = Integrator(m)
    part.advance(20.0)
    assert m.tie_dir.any()
    s = part.state
    worst_along, worst_across = 0.0, 0.0
    from afpform.physics.curves import curve_value
    t = part.time
    for k, n in enumerate(m.tie_node):
        if not m.tie_dir[k, :3].any():
            continue                                      # hinge nodes: tied fully
        tk = m.tie_tool[k]
        ax = m.rig_rot[tk, :3]
        a = m.rig_rot[tk, 3] * curve_value(m.cx, m.cy, m.coff, m.rig_rot_curve[tk], t)
        u = np.array([0.0 if m.rig_curve[tk, i] < 0 else m.rig_scale[tk, i]
                      * curve_value(m.cx, m.cy, m.coff, m.rig_curve[tk, i], t) for i in range(3)])
        K = np.array([[0, -ax[2], ax[1]], [ax[2], 0, -ax[0]], [-ax[1], ax[0], 0]])
        R = np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K
        target = m.rig_ref[tk] + u + R @ (m.x0[n] - m.rig_ref[tk])
        e = R @ m.tie_dir[k, :3]                          # the free direction
        assert abs(m.tie_dir[k, 2]) < 1e-12               # in the plate's plane (z normal)
        gap = s.x[n] - target
        worst_along = max(worst_along, np.linalg.norm(gap - (gap @ e) * e))
        worst_across = max(worst_across, abs(gap @ e))
    assert worst_along < 1e-6 * L
    assert worst_across > 1e-3 * L
    assert part.energies()["internal"] <= full.energies()["internal"] * 1.01


def test_gripped_tie_holds_to_its_grip_then_slips_along_the_fibre(tmp_path):
    """A strip (E = 1 GPa, nu = 0, 50 x 10 x 1 mm, fibres along x) tied at x = 0 to a fixed
    bar with a grip of 0.1 N/mm and pulled at x = 50 at 1e-3 mm/ms: the pull force is the
    elastic E b t u / L until it reaches the grip times the tied width, g b = 1 N, and stays
    there while the tied edge slips along the fibre; the slip is the pull less the strip's
    stretch at that force, u - g L / (E t). The tied edge's shares of the width sum to b."""
    import h5py

    from afpform.solver.run import run_deck
    Es, b, t, Ls, g, v = 1.0, 10.0, 1.0, 50.0, 1e-4, 1e-3
    text = f"""afpform: 1
curves:
  one: {{x: [0, 1], y: [1, 1]}}
materials:
  soft: {{type: elastic, density: 1.0e-6, E: {Es}, nu: 0}}
parts:
  strip:
    mesh: {{plate: {{size: [{Ls}, {b}], elements: [10, 2]}}}}
    section: {{material: soft, thickness: {t}, fibre_angle: 0}}
  bar: {{rigid: {{surface: {{rectangle: {{size: 2, h: 2, origin: [0, 5, -5]}}}}}}}}
sets:
  held: {{part: strip, select: {{edge: xmin}}}}
  pulled: {{part: strip, select: {{edge: xmax}}}}
boundary:
  - {{set: held, tie: {{tool: bar, grip: "0.1 N/mm"}}}}
  - {{set: pulled, prescribe: {{dof: ux, type: velocity, curve: one, scale: {v}}}}}
  - {{set: pulled, fix: [uy, uz, rx, ry, rz]}}
loads:
  damping: [{{q: 1.0}}]
control: {{end_time: 20}}
output:
  histories: {{every: 0.5, nodes: [{{set: held, fields: [displacement]}}]}}
  frames: {{every: 0}}
"""
    p = tmp_path / "grip.yaml"
    p.write_text(text)
    m = build_model(load_deck(p))
    assert m.tie_dir[:, 6].sum() == pytest.approx(g * b, rel=1e-12)     # the shares: b
    assert np.allclose(np.abs(m.tie_dir[:, 3]), 1.0)                       # slip along x
    res = run_deck(load_deck(p), tmp_path / "out", progress=False)
    assert res.status == "completed"
    with h5py.File(tmp_path / "out" / "results.h5") as f:
        tt = f["histories/time"][:]
        pull = f["histories/reaction/pulled/force"][:, 0]
        held = f["histories/reaction/held/force"][:, 0]
        ux = f["histories/nodes/held/displacement"][:, :, 0]
    u = v * tt
    elastic = u < 0.8 * g * Ls / (Es * t)            # before the grip is reached
    late = u > 2.0 * g * Ls / (Es * t)
    assert elastic.sum() > 5 and late.sum() > 5
    np.testing.assert_allclose(pull[elastic][2:], (Es * b * t * u / Ls)[elastic][2:], rtol=0.03)
    np.testing.assert_allclose(pull[late], g * b, rtol=0.02)
    np.testing.assert_allclose(-held[late], g * b, rtol=0.02)
    np.testing.assert_allclose(ux[elastic], 0.0, atol=1e-9)
    slip = u[late] - g * Ls / (Es * t)
    np.testing.assert_allclose(ux[late].mean(axis=1), slip, rtol=0.03, atol=2e-5)
