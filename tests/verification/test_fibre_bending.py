"""Fibre in-plane bending (section.fibre_bending, physics.fibre_bending): hinge springs on
the fibre lines, against the closed-form energy of bent fibre lines and its gradient."""

import numpy as np
import pytest

from afpform.deck import load_deck
from afpform.errors import DeckError
from afpform.physics import bundles as B
from afpform.physics.fibre_bending import fibre_hinge_forces
from afpform.solver.bundles import fill
from afpform.solver.setup import build_model
from afpform.solver.state import init_state
from tests.helpers import afp_ply, materials_yaml

D = 2.0e-4            # kN (0.2 N): in-plane flexural rigidity per width
H = 2.0               # mm: element size
NX, NY = 12, 5


def _model(tmp_path, angle=0.0):
    p = tmp_path / "ply.yaml"
    p.write_text(f"""
afpform: 1
{materials_yaml(afp_ply())}parts:
  ply:
    mesh: {{plate: {{size: [{NX * H}, {NY * H}], elements: [{NX}, {NY}]}}}}
    section: {{material: ply, thickness: 0.23, fibre_angle: {angle}, fibre_bending: {D}}}
control: {{end_time: 1}}
""")
    return build_model(load_deck(p))


def _hinge_energy(model, x):
    s = init_state(model)
    s.x[:] = x
    s.fext[:] = 0.0
    e = fibre_hinge_forces(fill(B.FibreBending, model, s), fill(B.Nodes, model, s), model.conn)
    return e, s.fext[:, :3].copy()


def test_fibre_lines_bent_into_circles_store_half_d_kappa_squared(tmp_path):
    """Each fibre line y = const bent within the plane into a circle of radius r = R - y,
    keeping its length (the node at x on the arc at angle x / r): its chords turn by h / r at
    every node, and the hinges store 1/2 D A_i / r^2 at each node with a neighbour on both
    sides (A_i: h^2 inside, h^2 / 2 on the ply's long edges), exactly."""
    m = _model(tmp_path)
    R = 40.0
    x0 = m.x0
    r = R - x0[:, 1]
    th = x0[:, 0] / r
    x = np.c_[r * np.sin(th), R - r * np.cos(th), x0[:, 2]]
    energy, _ = _hinge_energy(m, x)
    inner = (x0[:, 0] > 1e-9) & (x0[:, 0] < NX * H - 1e-9)
    edge = (np.abs(x0[:, 1]) < 1e-9) | (np.abs(x0[:, 1] - NY * H) < 1e-9)
    area = np.where(edge, 0.5, 1.0) * H * H
    expected = 0.5 * D * np.sum(area[inner] / r[inner] ** 2)
    assert len(m.fb_node) == inner.sum()
    assert energy == pytest.approx(expected, rel=1e-12)


def test_hinge_forces_are_minus_the_gradient_of_their_energy(tmp_path):
    """In the plane (the normal stays +z), a random perturbation of the nodes: the forces
    equal minus the central-difference gradient of the hinge energy."""
    m = _model(tmp_path)
    rng = np.random.default_rng(3)
    x = m.x0.copy()
    x[:, :2] += rng.uniform(-0.3, 0.3, (len(x), 2))
    _, f = _hinge_energy(m, x)
    eps = 1e-6
    for n in rng.choice(len(x), 8, replace=False):
        for d in range(2):
            xp, xm = x.copy(), x.copy()
            xp[n, d] += eps
            xm[n, d] -= eps
            g = (_hinge_energy(m, xp)[0] - _hinge_energy(m, xm)[0]) / (2 * eps)
            assert f[n, d] == pytest.approx(-g, rel=1e-5, abs=1e-12 * D)
    # balanced in force and in moment about z
    assert np.abs(f.sum(axis=0)).max() < 1e-12 * np.abs(f).max() * len(f)
    mz = np.sum(x[:, 0] * f[:, 1] - x[:, 1] * f[:, 0])
    assert abs(mz) < 1e-10 * np.abs(f).max() * np.abs(x).max() * len(f)


def test_fibres_bent_out_of_the_surface_store_nothing(tmp_path):
    """The ply wrapped on a cylinder about y (the fibres along x curve out of the surface,
    as over a punch): no in-plane turn, no energy, no force."""
    m = _model(tmp_path)
    R = 20.0
    th = m.x0[:, 0] / R
    x = np.c_[R * np.sin(th), m.x0[:, 1], R * (1.0 - np.cos(th))]
    energy, f = _hinge_energy(m, x)
    assert energy < 1e-20 and np.abs(f).max() < 1e-15


def test_fibre_bending_needs_a_mesh_along_the_fibres(tmp_path):
    with pytest.raises(DeckError) as exc:
        _model(tmp_path, angle=45.0)
    assert "parts.ply.section.fibre_bending" in str(exc.value)
    assert "meshed along its fibres" in str(exc.value)


def test_a_rigidity_that_would_limit_the_step_is_a_deck_error(tmp_path):
    p = tmp_path / "stiff.yaml"
    _model(tmp_path)
    text = (tmp_path / "ply.yaml").read_text().replace(f"fibre_bending: {D}", "fibre_bending: 1e3")
    p.write_text(text)
    with pytest.raises(DeckError) as exc:
        build_model(load_deck(p))
    assert "would limit the time step" in str(exc.value)
