"""AFP tow boundaries (section.tows): which elements a boundary crosses, against a brute-force
loop over the lines; a ply pulled across its fibres splits at its tow boundary on every mesh,
at the boundary's strength (closed form from the card's curve); deck errors."""

import math

import numpy as np
import pytest

from afpform.deck import load_deck
from afpform.errors import DeckError
from afpform.model.build import add_constraints, shell_model
from afpform.model.mesh import plate_mesh
from afpform.physics.materials import afp_ud
from afpform.solver.fields import forming_fields
from afpform.solver.integrator import Integrator
from afpform.solver.setup import build_model
from afpform.solver.state import init_state
from tests.helpers import afp_ply, materials_yaml, set_damping
from tests.verification.test_afp_ud import E2_EPS, E2_SIG, afp_card


def tow_deck(mat="ply", angle=0, tows="null", nx=4, ny=4) -> str:
    """A 30 x 20 mm part of material mat (the soft ply, or steel) with section.tows = tows."""
    return ("afpform: 1\n"
            + materials_yaml(afp_ply(), "steel: {type: elastic, density: 7.8e-6, E: 210, nu: 0.3}")
            + f"""parts:
  ply:
    section: {{material: {mat}, thickness: 0.23, fibre_angle: {angle},
               tows: {tows}}}
    mesh: {{plate: {{size: [30, 20], elements: [{nx}, {ny}], origin: [-10, -5, 0]}}}}
control: {{end_time: 1}}
""")


def _crossed(x, conn, normal_to_fibres, point, width):
    """Brute force: element e is on a boundary when a line eta = eta_P + k width lies in
    (eta_min, eta_max] of its nodes (eta the coordinate along normal_to_fibres)."""
    out = []
    eta_p = float(np.dot(point, normal_to_fibres))
    for row in conn:
        eta = [float(np.dot(x[n], normal_to_fibres)) for n in row]
        lo, hi = min(eta), max(eta)
        k = math.ceil((lo - eta_p) / width) - 1
        hit = False
        while eta_p + k * width <= hi:
            if eta_p + k * width > lo:
                hit = True
            k += 1
        out.append(hit)
    return np.array(out)


@pytest.mark.parametrize("angle, nx, ny, normal", [(0, 15, 10, (0.0, 1.0, 0.0)),
                                                   (0, 20, 13, (0.0, 1.0, 0.0)),
                                                   (90, 16, 10, (-1.0, 0.0, 0.0))])
def test_the_elements_a_tow_boundary_crosses(tmp_path, angle, nx, ny, normal):
    """Tows 6.35 mm wide, a tow centred on y = 0 (fibres along x) or a boundary through
    x = 1.2 (fibres along y): the marked elements (their weakness 1 - 0.8 in the state's
    history, the frames' tow_boundary) are exactly those the lines cross."""
    p = tmp_path / "d.yaml"
    point = [0.0, 3.175, 0.0] if angle == 0 else [1.2, 0.0, 0.0]
    tows = f"{{width: 6.35, boundary_at: {point}, boundary_strength: 0.8}}"
    p.write_text(tow_deck(mat="ply", angle=angle, tows=tows, nx=nx, ny=ny))
    model = build_model(load_deck(p))
    ref = _crossed(model.x0, model.conn, np.array(normal), np.array(point), 6.35)
    assert 0 < ref.sum() < len(ref)
    assert np.array_equal(model.tow_weak > 0, ref)
    assert np.allclose(model.tow_weak[ref], 0.2, rtol=1e-12)
    state = init_state(model)
    assert np.array_equal(state.hist[:, afp_ud.H_TOWW], model.tow_weak)
    assert np.array_equal(forming_fields(model, state)["tow_boundary"], ref.astype(np.int32))
    assert f"{nx * ny} shells, mass" in model.summary()
    assert f"added mass 0, {int(ref.sum())} shells on tow boundaries" in model.summary()


def test_tows_need_an_afp_ply_and_a_positive_width(tmp_path):
    p = tmp_path / "d.yaml"
    p.write_text(tow_deck(mat="steel", angle=0, tows="{width: 6.35}", nx=4,
                             ny=4))
    with pytest.raises(DeckError) as exc:
        build_model(load_deck(p))
    assert "parts.ply.section.tows" in str(exc.value) and "afp_ud" in str(exc.value)
    p.write_text(tow_deck(mat="ply", angle=0, tows="{width: -1}", nx=4, ny=4))
    with pytest.raises(DeckError) as exc:
        load_deck(p)
    msg = str(exc.value)
    assert "parts.ply.section.tows.width" in msg and "d.yaml:14:30:" in msg and "> 0" in msg
    # without tows nothing changes: no weakness, no extra frame field
    p.write_text(tow_deck(mat="ply", angle=0, tows="null", nx=4, ny=4))
    model = build_model(load_deck(p))
    assert model.tow_weak.size == 0
    assert "tow_boundary" not in forming_fields(model, init_state(model))


@pytest.mark.parametrize("nx", [10, 12, 16])
def test_a_ply_pulled_across_its_fibres_splits_at_its_tow_boundary(nx):
    """The strip of test_afp_ud's transverse tension (30 mm across the fibres, 18 mm along,
    the card's curve), one tow boundary at x = 17.3 of strength s = 0.9: on 3, 2.5 and
    1.875 mm elements the strain localises in the element column that holds the boundary
    (without tows it picks its own), and the force peaks at the boundary's strength
    s sigma_peak b t0 exp(-eps_peak) (sigma_peak = 3.8e-5 GPa at eps_peak = 0.08: the peak of
    sigma(eps) exp(-eps), the force per unit width of a ply of thickness t0 exp(-eps))."""
    L, b, t0, s, xb = 30.0, 18.0, 0.23, 0.9, 17.3
    m = plate_mesh((L, b), elements=(nx, 6))
    v, tr = 0.021, 10.0
    d_end = L * (np.exp(0.12) - 1)
    t_end = d_end / v + tr / 2
    curve = ([0.0, tr, t_end], [0.0, v * tr / 2, d_end])
    model = shell_model(m.x, m.conn, afp_card(), t0, fibre_dir=(0.0, 1.0, 0.0), curves=[curve])
    xe = m.x[m.conn][:, :, 0]
    on = (xe.min(axis=1) < xb) & (xb <= xe.max(axis=1))
    model.tow_weak = np.where(on, 1.0 - s, 0.0)
    bottom = np.flatnonzero(np.isclose(m.x[:, 0], 0))
    top = np.flatnonzero(np.isclose(m.x[:, 0], L))
    add_constraints(model, bottom, ["ux", "uy", "uz", "rx", "ry", "rz"], group="bottom")
    add_constraints(model, top, ["uy", "uz", "rx", "ry", "rz"], group="top")
    add_constraints(model, top, ["ux"], kind="displacement", curve=0, scale=1.0, group="top")
    set_damping(model, 0.3)
    it = Integrator(model)
    fmax = 0.0
    for tt in np.linspace(tr, t_end, 300):
        it.advance(tt)
        fmax = max(fmax, -it.reactions()["bottom"][0])
    eps2 = forming_fields(model, it.state)["eps2"].reshape(6, nx)
    col = int(np.argmax(eps2.mean(axis=0)))
    assert on.reshape(6, nx)[:, col].all(), (col, xb)
    assert np.delete(eps2, col, axis=1).max() < 0.08 < eps2[:, col].min()
    i = int(np.argmax(E2_SIG))
    assert E2_EPS[i] == 0.08
    ref = s * E2_SIG[i] * b * t0 * np.exp(-E2_EPS[i])
    assert fmax == pytest.approx(ref, rel=0.01), (fmax, ref)
