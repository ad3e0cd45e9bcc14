"""Neo-Hookean film (bladder material) against closed forms: the membrane law at uniaxial and
equibiaxial stretch, objectivity, and a strip pulled quasi-statically to twice its length
(the reaction force F = sigma b t = mu (lambda^2 - 1/lambda) b t0 / lambda: width and
thickness both shrink by lambda^-1/2)."""

import numpy as np
import pytest

from afpform.deck import load_deck
from afpform.model.build import add_constraints, shell_model
from afpform.model.mesh import plate_mesh
from afpform.physics.materials import PackContext, get_law, membrane_resultant
from afpform.solver.integrator import Integrator
from afpform.solver.setup import build_model
from tests.helpers import set_damping

MU = 1.0e-3                          # 1 MPa in GPa
CARD = {"type": "neo_hookean", "density": 1.0e-6, "mu": MU}


def _N(F, t0=0.1):
    law = get_law("neo_hookean")
    props = law.pack(CARD, PackContext())
    z = np.zeros(1)
    return membrane_resultant(law.law_id, props, z, z, np.zeros(1, np.int64), F[0, 0], F[0, 1],
                              F[1, 0], F[1, 1], 1.0, 0.0, t0, np.zeros(1), 0.0)


@pytest.mark.parametrize("lam", [1.01, 1.5, 3.0])
def test_uniaxial_and_equibiaxial_stress(lam):
    t0 = 0.1
    l2 = lam ** -0.5                                       # free cross stretch
    N11, N22, N12, t, _ = _N(np.diag([lam, l2]), t0)
    assert t == pytest.approx(t0 / (lam * l2))
    assert N11 / t == pytest.approx(MU * (lam ** 2 - 1 / lam), rel=1e-12)
    assert abs(N22) < 1e-15 and N12 == 0.0                 # plane stress: the side is free
    N11, N22, _, t, _ = _N(np.diag([lam, lam]), t0)
    assert N11 / t == pytest.approx(MU * (lam ** 2 - lam ** -4), rel=1e-12) == N22 / t


def test_rotation_does_not_stress_and_stress_rotates_with_the_film():
    c, s = np.cos(0.7), np.sin(0.7)
    R = np.array([[c, -s], [s, c]])
    assert np.allclose(_N(R)[:3], 0.0, atol=1e-18)
    U = np.array([[1.4, 0.2], [0.2, 0.9]])
    a = np.array(_N(U)[:3])
    b = np.array(_N(R @ U)[:3])
    Sa = np.array([[a[0], a[2]], [a[2], a[1]]])
    Sb = np.array([[b[0], b[2]], [b[2], b[1]]])
    assert np.allclose(Sb, R @ Sa @ R.T, rtol=1e-12, atol=1e-18)


def test_strip_pulled_to_twice_its_length():
    L, b, t0 = 20.0, 4.0, 0.1
    m = plate_mesh((L, b), elements=(10, 2))
    v, tr = 0.02, 20.0
    d_end = L
    t_end = d_end / v + tr / 2
    model = shell_model(m.x, m.conn, CARD, t0, curves=[([0.0, tr, t_end],
                                                        [0.0, v * tr / 2, d_end])])
    x = m.x
    left = np.flatnonzero(np.isclose(x[:, 0], 0))
    right = np.flatnonzero(np.isclose(x[:, 0], L))
    add_constraints(model, left, ["ux", "uz", "rx", "ry", "rz"], group="left")
    add_constraints(model, left[:1], ["uy"], group="pin")
    add_constraints(model, right, ["uz", "rx", "ry", "rz"], group="right")
    add_constraints(model, right, ["ux"], kind="displacement", curve=0, scale=1.0, group="right")
    set_damping(model, 0.05)
    it = Integrator(model)
    worst = 0.0
    for tt in np.linspace(tr, t_end, 40):
        it.advance(tt)
        lam = (L + it.state.x[right, 0].mean() - L) / L
        F = -it.reactions()["left"][0]
        ref = MU * (lam ** 2 - 1 / lam) * (b / np.sqrt(lam)) * (t0 / np.sqrt(lam))
        worst = max(worst, abs(F / ref - 1))
    assert lam == pytest.approx(2.0, rel=1e-3)
    assert worst < 0.02, worst


def test_deck_card(tmp_path):
    p = tmp_path / "film.yaml"
    p.write_text("afpform: 1\nmaterials:\n  film: {type: neo_hookean, density: 1.0e-6, "
                 "E: '3 MPa'}\nparts:\n  b:\n    mesh: {plate: {size: [10, 10], elements: [2, 2]}}"
                 "\n    section: {material: film, thickness: 0.05}\ncontrol: {end_time: 1}\n")
    m = build_model(load_deck(p))
    from afpform.physics.materials.neo_hookean import MU as SLOT
    assert m.mprops[0, SLOT] == pytest.approx(1e-3)
