"""A film under tension clamps a ply on a curved tool: the ply slides along the tool only when
pulled by the friction of both its faces on the film's pressure (the foil wrap of the forming
trials; docs/notebook/2026-12-25-hemisphere-drift-and-foil.md).

A film wrapped over half a cylinder of radius r (wrap angle pi) with its legs pulled down
carries a tension T per width: frictionless along the wrap, T is the same all round, it
presses with p = T / r, and the normal force on the ply under a film of width w is
N = p r pi w = pi F_end, F_end = T w the pull on one leg. Pulled along the cylinder's axis,
the ply slides against mu_film N above and mu_tool N below (its own tension across the axis
adds no pressure: it is pre-curved and slack), so the steady pull is

    F = (mu_tool + mu_film) pi F_end,

whatever r, T and the stiffnesses.
"""

import math

import h5py
import meshio
import numpy as np
import pytest

from tests.helpers import run_deck

R = 20.0          # mm, the cylinder
T_PLY, T_FILM = 0.2, 0.05
GAP = 0.002       # mm between the surfaces at the start
L_LEG = 10.0      # mm of each film leg below the axis
W_FILM, L_PLY = 20.0, 40.0
STRETCH = 0.01    # each leg's pull-down over the film's length
T_TENSION, T_HOLD, T_END = 2.0, 3.0, 10.0   # ms: tension ramp, the pull starts, the end
V_PULL = 0.5      # mm/ms


def _arc_grid(radius, n_arc, ys, legs=0.0, n_leg=0):
    """Quads on the cylinder of `radius` (axis y, top at +z) over the wrap angle pi, and
    straight legs of length `legs` down from its ends (n_leg elements each)."""
    t = np.linspace(-0.5 * math.pi, 0.5 * math.pi, n_arc + 1)
    pts = [(radius * math.sin(a), radius * math.cos(a)) for a in t]
    if n_leg:
        zs = -legs * np.arange(1, n_leg + 1) / n_leg
        pts = [(-radius, z) for z in zs[::-1]] + pts + [(radius, z) for z in zs]
    xz = np.array(pts)
    nu, nv = len(xz), len(ys)
    x = np.array([[xz[i, 0], y, xz[i, 1]] for y in ys for i in range(nu)])
    conn = [[j * nu + i, j * nu + i + 1, (j + 1) * nu + i + 1, (j + 1) * nu + i]
            for j in range(nv - 1) for i in range(nu - 1)]
    return x, np.array(conn)


def _write_mesh(path, x, conn):
    meshio.write(path, meshio.Mesh(x, [("quad", conn)]))


def _deck(tmp_path, mu_film):
    r_ply = R + 0.5 * T_PLY + GAP
    r_film = R + T_PLY + 0.5 * T_FILM + 2 * GAP
    _write_mesh(tmp_path / "ply.vtu", *_arc_grid(r_ply, 30, np.linspace(-0.5 * L_PLY,
                                                                          0.5 * L_PLY, 21)))
    _write_mesh(tmp_path / "film.vtu", *_arc_grid(r_film, 30, np.linspace(-0.5 * W_FILM,
                                                                            0.5 * W_FILM, 11),
                                                  L_LEG, 5))
    length = math.pi * r_film + 2 * L_LEG
    drop = STRETCH * length
    text = f"""
afpform: 1
title: a film in tension clamps a ply on a cylinder; the ply pulled along the axis
curves:
  tension: {{x: [0, {T_TENSION}], y: [0, 1]}}
  pull: {{x: [0, {T_HOLD}, {T_HOLD + 1.0}, {T_END}], y: [0, 0, 1, 1]}}
materials:
  film: {{type: elastic, density: 2.2e-6, E: "0.4 GPa", nu: 0.3}}
  ply: {{type: elastic, density: 1.2e-6, E: "2 GPa", nu: 0.3}}
parts:
  ply:
    mesh: {{file: {{path: ply.vtu}}}}
    section: {{material: ply, thickness: {T_PLY}}}
  film:
    mesh: {{file: {{path: film.vtu}}}}
    section: {{material: film, thickness: {T_FILM}}}
  tool:
    rigid:
      surface: {{cylinder_segment: {{radius: {R}, length: 60, angle: 200, h: 0.5,
                                     axis: y}}}}
sets:
  legs: {{part: film, select: {{box: {{min: [-100, -100, {-L_LEG - 0.01}],
                                       max: [100, 100, {-L_LEG + 0.01}]}}}}}}
  pulled: {{part: ply, select: {{box: {{min: [-100, {0.5 * L_PLY - 0.01}, -100],
                                         max: [100, {0.5 * L_PLY + 0.01}, 100]}}}}}}
boundary:
  - {{set: legs, fix: [ux, uy, rx, ry, rz]}}
  - {{set: legs, prescribe: {{dof: uz, type: displacement, curve: tension, scale: {-drop}}}}}
  - {{set: pulled, prescribe: {{dof: uy, type: velocity, curve: pull, scale: {V_PULL}}}}}
contacts:
  - {{slave: ply, master: tool, friction: 0.22}}
  - {{slave: film, master: ply, friction: {mu_film}}}
loads:
  damping: [{{q: 0.5, dofs: rotations}}]
control:
  end_time: {T_END}
output:
  frames: {{every: {T_END}}}
  histories: {{every: 0.05}}
"""
    path = tmp_path / "deck.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("mu_film", [0.22, 0.0])
def test_film_tension_clamps_the_ply(tmp_path, mu_film):
    out = run_deck(_deck(tmp_path, mu_film), tmp_path / "out")
    with h5py.File(out / "results.h5", "r") as f:
        assert f["summary"].attrs["status"] == "completed"
        h = f["histories"]
        n = int(h.attrs["nrows"])
        t = h["time"][:n]
        pull = h["reaction/pulled/force"][:n, 1]         # the force that pulls the ply (+y)
        legs = h["reaction/legs/force"][:n, 2]           # both legs' pull-down
    steady = t >= T_HOLD + 2.0                           # sliding at V_PULL for >= 1 mm
    f_end = 0.5 * np.abs(legs[steady]).mean()
    expected = (0.22 + mu_film) * math.pi * f_end
    assert f_end > 0.0
    # the set-up: both legs pulled down by STRETCH of the length stretch the film by
    # 2 STRETCH, its width held at the legs (plane strain across: E / (1 - nu^2)), so
    # F_end = E t 2 STRETCH w / (1 - nu^2) less what the ply and the penalties take up
    assert f_end / (0.4 * T_FILM * 2 * STRETCH * W_FILM / (1 - 0.3 ** 2)) == \
        pytest.approx(1.0, abs=0.05)
    # the model: -0.4 % (both faces) and +0.2 % (the tool's face alone) on this mesh; -1.9 %
    # and -0.1 % on a finer one (40 elements round the wrap)
    assert pull[steady].mean() == pytest.approx(expected, rel=0.03)
