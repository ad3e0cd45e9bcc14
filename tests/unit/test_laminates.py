"""The laminates section: a flat ply stack expanded into parts and neighbour contacts."""

import numpy as np
import pytest

from afpform.errors import DeckError
from afpform.solver.setup import build_model
from tests.helpers import UD_HEAD

MAT = UD_HEAD
LAM = MAT + """laminates:
  lam:
    plate: {size: [40, 40], element_size: 5, origin: [0, 0, 0.1]}
    material: ud
    thickness: 0.178
    plies: [0, 45, -45, 90]
    repeat: 2
    symmetric: true
    contact: {friction: {along: 1.37, across: 1.14}, tack: 1.0e-2 MPa}
control: {end_time: 1}
"""


@pytest.fixture
def load_lam(load_text):
    """The Deck of a laminate deck text written as lam.yaml (conftest's load_text)."""
    return lambda text: load_text(text, name="lam.yaml")


def test_laminate_expands_into_stacked_plies_and_neighbour_contacts(load_lam):
    d = load_lam(LAM).data
    seq = [0, 45, -45, 90] * 2
    seq = seq + seq[::-1]
    names = [f"lam_{k:02d}" for k in range(1, 17)]
    assert list(d["parts"]) == names
    for k, (n, a) in enumerate(zip(names, seq, strict=True)):
        part = d["parts"][n]
        assert part["section"]["fibre_angle"] == a
        assert part["section"]["thickness"] == 0.178
        assert part["mesh"]["plate"]["origin"] == pytest.approx([0, 0, 0.1 + 0.178 * k])
        assert part["hourglass"]["type"] == "stiffness"            # defaults filled
    assert [(c["slave"], c["master"]) for c in d["contacts"]] == list(zip(names[1:], names[:-1],
                                                                          strict=True))
    assert d["contacts"][0]["tack"] == pytest.approx(1e-5)          # converted: GPa
    model = build_model(load_lam(LAM))
    top = model.epart == 15
    assert np.allclose(model.x0[model.conn[top]][..., 2], 0.1 + 0.178 * 15)
    assert len(model.shell_pair_names) == 30                        # both passes


def test_plies_meshed_along_their_fibres(load_lam):
    d = load_lam(LAM.replace("    repeat: 2\n", "    mesh_along_fibres: true\n")).data
    p = d["parts"]["lam_02"]
    assert p["mesh"]["plate"]["mesh_angle"] == 45.0
    assert p["section"]["fibre_reference"] == "mesh" and p["section"]["fibre_angle"] == 0.0
    model = build_model(load_lam(LAM.replace("    repeat: 2\n",
                                                    "    mesh_along_fibres: true\n")))
    f = model.fibre0[model.epart == 1]
    assert np.allclose(f, [np.sqrt(0.5), np.sqrt(0.5), 0])


def test_laminate_errors_point_into_the_laminate(load_lam):
    with pytest.raises(DeckError) as info:
        load_lam(LAM.replace("    material: ud", "    material: udd"))
    assert (info.value.line, info.value.col) == (7, 15)
    assert "material 'udd' is not defined (did you mean 'ud'?)" in str(info.value)
    clash = LAM.replace("laminates:", "parts:\n  lam_03: {mesh: {plate: {size: [1, 1], elements: "
                        "[1, 1]}}, section: {material: ud, thickness: 1}}\nlaminates:")
    with pytest.raises(DeckError, match="makes a ply 'lam_03', but a part of that name exists"):
        load_lam(clash)
    with pytest.raises(DeckError, match="parts needs at least one part"):
        load_lam(MAT + "control: {end_time: 1}\n")


PLY_CONTACTS = MAT + """parts:
  tool: {rigid: {surface: {rectangle: {size: [60, 60], h: 10}}}}
  cover:
    mesh: {plate: {size: [50, 50], element_size: 10, origin: [-5, -5, 1.0]}}
    section: {material: ud, thickness: 0.1}
laminates:
  lam:
    plate: {size: [40, 40], element_size: 10, origin: [0, 0, 0.1]}
    material: ud
    thickness: 0.2
    plies: [0, 90, 0]
    contact: {friction: 0.5, tack: 1.0e-2 MPa, two_way: false}
    ply_contacts:
      - {master: tool, friction: 0.22}
      - {master: cover, friction: 1.63}
control: {end_time: 1}
"""


def test_ply_contacts_make_every_ply_a_slave_and_one_way_pairs_make_one_pass(load_lam):
    d = load_lam(PLY_CONTACTS).data
    pairs = [(c["slave"], c["master"]) for c in d["contacts"]]
    plies = ["lam_01", "lam_02", "lam_03"]
    assert pairs == [("lam_02", "lam_01"), ("lam_03", "lam_02")] + \
        [(p, "tool") for p in plies] + [(p, "cover") for p in plies]
    assert d["contacts"][2]["friction"]["along"] == 0.22         # filled like any contact
    model = build_model(load_lam(PLY_CONTACTS))
    # ply-ply one way (2 passes), ply-cover two way (6 passes)
    names = list(model.shell_pair_names)
    assert len(names) == 8 and "lam_01-lam_02" not in names and "cover-lam_02" in names
    # the one-way pass carries the whole tack, the two-way passes half of it each
    from afpform.physics.contact.pairs import FR_TACK
    assert model.sp_fric[names.index("lam_02-lam_01"), FR_TACK] == pytest.approx(1e-5)
    with pytest.raises(DeckError, match="is a ply of the laminate itself") as info:
        load_lam(PLY_CONTACTS.replace("master: cover", "master: lam_02"))
    assert info.value.line == 18                                  # the master in the deck

