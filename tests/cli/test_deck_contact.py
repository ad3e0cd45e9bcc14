"""Tests of rigid parts and contacts in the deck layer (afpform.deck).

Bad decks of these features are in tests/bad_decks/NN_contact_*.yaml (run by test_deck.py).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from afpform.deck import deck_json_schema, load_deck
from afpform.errors import DeckError
from afpform.model.surfaces import SURFACES
from tests.helpers import STEEL_CARD, TESTS, load_text, materials_yaml

FIX = TESTS / "deck_fixtures"

BASE = """\
afpform: 1
curves:
  down: {x: [0, 10], y: [0, -1]}
""" + materials_yaml(STEEL_CARD) + """parts:
  plate:
    mesh: {plate: {size: [100, 100], elements: [10, 10]}}
    section: {material: steel, thickness: 1.0}
"""

PUNCH = """\
  punch:
    rigid:
      surface:
        rectangle: {size: 200, h: 5, origin: [50, 50, 2]}
      motion:
        uz: {curve: down, scale: 20}
"""


def raises(tmp_path: Path, text: str, overrides=()) -> DeckError:
    with pytest.raises(DeckError) as info:
        load_text(tmp_path, text, overrides)
    return info.value


def deck(parts: str = PUNCH, contacts: str = "contacts:\n  - {slave: plate, master: punch, "
         "friction: 0.2}\n", rest: str = "control: {end_time: 10}\n") -> str:
    return BASE + parts + contacts + rest


def test_rigid_part_and_contact_normalised(tmp_path):
    d = load_text(tmp_path, deck())
    data = d.data
    punch = data["parts"]["punch"]
    assert punch == {"rigid": {
        "surface": {"rectangle": {"size": [200.0, 200.0], "h": 5.0, "origin": [50.0, 50.0, 2.0],
                                  "normal": "+z"}},
        "motion": {"ux": None, "uy": None, "uz": {"curve": "down", "scale": 20.0},
                   "rotation": None},
        "free": [], "carrier": None, "mass": None, "force": [0.0, 0.0, 0.0], "damping": None,
        "crop": None}}
    # deformable parts are as before (no rigid key)
    plate = data["parts"]["plate"]
    assert set(plate) == {"mesh", "section", "hourglass", "damping"}
    assert data["contacts"] == [{
        "slave": "plate", "master": "punch",
        "friction": {"along": 0.2, "across": 0.2, "static_ratio": 1.0, "decay": 0.0},
        "penalty": 0.1, "damping": 0.2, "stiffening": None, "initial": "report", "normal": "closest",
        "tack": None, "tack_shear": None,
        "rebond": False, "two_way": True}]
    assert data["control"]["contact"] == {"margin": None, "depth": None}
    assert list(data).index("contacts") == list(data).index("loads") + 1


def test_contact_defaults_and_no_contacts(tmp_path):
    d = load_text(tmp_path, deck(contacts="contacts:\n  - {slave: plate, master: punch}\n"))
    c = d.data["contacts"][0]
    assert c["friction"] == {"along": 0.0, "across": 0.0, "static_ratio": 1.0, "decay": 0.0}
    assert c["penalty"] == 0.1 and c["damping"] == 0.2
    # a deck without contacts has an empty list and no control.contact
    d = load_text(tmp_path, deck(parts="", contacts=""))
    assert d.data["contacts"] == []
    assert "contact" not in d.data["control"]


def test_orthotropic_friction_and_units(tmp_path):
    text = deck(contacts="""\
contacts:
  - slave: plate
    master: punch
    friction: {along: 0.1, across: 0.3, static_ratio: 1.5, decay: "2 s/m"}
    penalty: 0.05
    damping: 0
  - slave: plate
    master: punch2
    friction: {along: 0.25, decay: 0.5}
""", rest="control: {end_time: 10, contact: {margin: '0.5 mm', depth: '0.2 cm'}}\n")
    text = text.replace("contacts:", """\
  punch2:
    rigid: {surface: {rectangle: {size: "0.2 m", h: "5 mm"}},
            motion: {ux: {curve: down, scale: "1 cm"}}}
contacts:""")
    data = load_text(tmp_path, text).data
    f0, f1 = data["contacts"][0]["friction"], data["contacts"][1]["friction"]
    # 2 s/m = 2e3 ms / 1e3 mm = 2 ms/mm
    assert f0 == {"along": 0.1, "across": 0.3, "static_ratio": 1.5,
                  "decay": pytest.approx(2.0)}
    assert f1 == {"along": 0.25, "across": 0.25, "static_ratio": 1.0, "decay": 0.5}
    assert data["contacts"][0]["penalty"] == 0.05 and data["contacts"][0]["damping"] == 0
    assert data["control"]["contact"] == {"margin": pytest.approx(0.5),
                                          "depth": pytest.approx(2.0)}
    p2 = data["parts"]["punch2"]["rigid"]
    assert p2["surface"]["rectangle"]["size"] == [pytest.approx(200.0)] * 2
    assert p2["surface"]["rectangle"]["h"] == pytest.approx(5.0)
    assert p2["motion"]["ux"]["scale"] == pytest.approx(10.0)


def test_decay_in_other_unit_system(tmp_path):
    text = deck(contacts="contacts:\n  - {slave: plate, master: punch, friction: {along: 0.2, "
                "decay: '2 ms/mm'}}\n").replace("afpform: 1\n",
                                                "afpform: 1\nunits: {length: m, time: s}\n")
    f = load_text(tmp_path, text).data["contacts"][0]["friction"]
    assert f["decay"] == pytest.approx(2.0)   # 2 ms/mm = 2 s/m
    err = raises(tmp_path, text.replace("'2 ms/mm'", "'2'"))
    assert "has no units" in err.message and "s/m" in err.message


MINIMAL = {
    "rectangle": "{size: [100, 50], h: 5}",
    "hemisphere_punch": "{radius: 50, h: 5}",
    "die": "{cavity_radius: 52, die_radius: 8, outer_size: 200, h: 5}",
    "annular_blankholder": "{inner_radius: 60, outer_size: 200, h: 5}",
    "double_sine": "{wavelength: 159.59, amplitude: 12.7, size: 300, h: 5}",
    "double_sine_die": "{wavelength: 159.59, amplitude: 12.7, size: 300, h: 5}",
    "double_sine_blankholder": "{wavelength: 159.59, amplitude: 12.7, size: 300, h: 5}",
    "cylinder_segment": "{radius: 100, length: 200, angle: 90, h: 5}",
    "curved_flange_tool": "{}",
    "file": "{path: square.vtk}",
}

FILLED = {
    "rectangle": {"size": [100.0, 50.0], "h": 5.0, "origin": [0.0, 0.0, 0.0], "normal": "+z"},
    "hemisphere_punch": {"radius": 50.0, "h": 5.0, "origin": [0.0, 0.0, 0.0], "skirt": 0.0,
                         "direction": "up"},
    "die": {"cavity_radius": 52.0, "die_radius": 8.0, "outer_size": 200.0, "h": 5.0,
            "origin": [0.0, 0.0, 0.0], "depth": 0.0},
    "annular_blankholder": {"inner_radius": 60.0, "outer_size": 200.0, "h": 5.0,
                            "origin": [0.0, 0.0, 0.0]},
    "double_sine": {"wavelength": 159.59, "amplitude": 12.7, "size": [300.0, 300.0], "h": 5.0,
                    "origin": [0.0, 0.0, 0.0], "form": "sum", "peak_at_origin": False,
                    "normal": "up", "clearance": 0.0, "radius": None},
    "double_sine_die": {"wavelength": 159.59, "amplitude": 12.7, "size": [300.0, 300.0],
                        "h": 5.0, "origin": [0.0, 0.0, 0.0], "form": "sum",
                        "peak_at_origin": False, "clearance": 0.0},
    "double_sine_blankholder": {"wavelength": 159.59, "amplitude": 12.7,
                                "size": [300.0, 300.0], "h": 5.0, "origin": [0.0, 0.0, 0.0],
                                "form": "sum", "peak_at_origin": False, "inner_radius": None,
                                "clearance": 0.0},
    "cylinder_segment": {"radius": 100.0, "length": 200.0, "angle": 90.0, "h": 5.0,
                         "origin": [0.0, 0.0, 0.0], "axis": "y", "outward": True},
    "curved_flange_tool": {"radius_bottom": 254.0, "radius_top": 285.8, "height": 31.75,
                           "flange_width": 25.4, "fillet_radius": 6.35, "length_angle": 30.0,
                           "h": 2.0, "origin": [0.0, 0.0, 0.0], "bottom_flange_width": None,
                           "bottom_fillet_radius": None, "side": "up"},
}


def test_every_surface_kind_is_tested():
    assert set(MINIMAL) == set(SURFACES)


@pytest.mark.parametrize("kind", list(SURFACES))
def test_surface_kinds_with_minimal_keys(tmp_path, kind):
    (tmp_path / "square.vtk").write_bytes((FIX / "square.vtk").read_bytes())
    parts = f"  tool:\n    rigid:\n      surface:\n        {kind}: {MINIMAL[kind]}\n"
    d = load_text(tmp_path, deck(parts=parts, contacts="contacts: [{slave: plate, master: "
                                 "tool}]\n"))
    r = d.data["parts"]["tool"]["rigid"]
    assert list(r["surface"]) == [kind]
    assert r["motion"] == {"ux": None, "uy": None, "uz": None, "rotation": None}
    surf = r["surface"][kind]
    if kind == "file":
        assert surf == {"path": str((tmp_path / "square.vtk").resolve()), "scale": 1.0,
                        "translate": [0.0, 0.0, 0.0], "flip_normals": False}
    else:
        assert surf == FILLED[kind]
    # the resolved deck loads again to the same data
    again = load_text(tmp_path, d.resolved_yaml(), name="again.yaml")
    assert again.data["parts"] == d.data["parts"]
    assert again.data["contacts"] == d.data["contacts"]


def test_surface_defaults_in_other_unit_system(tmp_path):
    """curved_flange_tool defaults are lengths in mm whatever the deck's units."""
    text = (BASE.replace("afpform: 1\n", "afpform: 1\nunits: {length: m}\n")
            + "  tool: {rigid: {surface: {curved_flange_tool: {side: down}}}}\n"
            + "control: {end_time: 10}\n")
    s = load_text(tmp_path, text).data["parts"]["tool"]["rigid"]["surface"]["curved_flange_tool"]
    assert s["radius_bottom"] == pytest.approx(0.254) and s["h"] == pytest.approx(0.002)
    assert s["length_angle"] == 30.0 and s["side"] == "down"


def test_surface_keys_map_onto_tools(tmp_path):
    """Every surface key (but file's) is a parameter of the generator in model/tools.py."""
    import inspect

    from afpform.model import tools

    rename = {"angle": "angle_deg", "length_angle": "length_angle_deg"}
    for kind, filled in FILLED.items():
        params = set(inspect.signature(getattr(tools, kind)).parameters)
        keys = {rename.get(k, k) for k in filled}
        assert keys == params, kind


@pytest.mark.parametrize("surface, message", [
    ("{rectangle: {size: [100, 0], h: 5}}", "size[1] must be > 0"),
    ("{rectangle: {size: 100, h: 5, normal: z}}", "expected one of +x, -x, +y, -y, +z, -z"),
    ("{cylinder_segment: {radius: 1, length: 2, angle: 400, h: 1}}", "angle must be <= 360"),
    ("{hemisphere_punch: {radius: 5}}", "missing required key 'h'"),
    ("{annular_blankholder: {inner_radius: 100, outer_size: 200, h: 5}}",
     "inner_radius = 100 must be below outer_size / 2 = 100"),
    ("{double_sine_blankholder: {wavelength: 100, amplitude: 5, size: [100, 200], h: 5}}",
     "needs a square size"),
    ("{double_sine: {wavelength: 100, amplitude: 5, size: 100, h: 5, form: sine}}",
     "expected one of sum, product"),
    ("{}", "surface needs exactly one of rectangle, hemisphere_punch"),
    ("{file: {path: nowhere.stl}}", "mesh file not found: 'nowhere.stl'"),
])
def test_bad_surfaces(tmp_path, surface, message):
    err = raises(tmp_path, deck(parts=f"  tool: {{rigid: {{surface: {surface}}}}}\n",
                                contacts=""))
    assert message in err.message, err.message


def test_contact_cross_references(tmp_path):
    err = raises(tmp_path, deck(contacts="contacts:\n  - {slave: punch, master: plate}\n"))
    assert err.message.startswith("'punch' is a rigid part; slave must be a deformable part")
    err = raises(tmp_path, deck(contacts="contacts:\n  - {slave: plat, master: punch}\n"))
    assert "part 'plat' is not defined (did you mean 'plate'?)" in err.message
    err = raises(tmp_path, deck(contacts="contacts:\n  - {slave: plate, master: punch}\n"
                                "  - {slave: plate, master: punch}\n"))
    assert "is given twice" in err.message and err.keypath == ("contacts", 1, "master")
    err = raises(tmp_path, deck(contacts="contacts:\n  - {slave: plate}\n"))
    assert "missing required key 'master'" in err.message
    err = raises(tmp_path, deck(contacts="contacts:\n  - {slave: plate, master: punch, "
                                "normal: smooth_max}\n"))
    assert "smooth_max is for ply contact" in err.message
    assert err.keypath == ("contacts", 0, "normal") and err.line == 17 and err.col > 1
    err = raises(tmp_path, deck(contacts="contacts:\n  - {slave: plate, master: punch, "
                                "normal: smooth}\n"))
    assert "expected one of closest, smooth_max" in err.message


def test_rigid_parts_and_other_sections(tmp_path):
    rest = ("sets:\n  all: {select: {all: true}}\n  edge: {part: plate, select: {edge: xmin}}\n"
            "boundary: [{set: edge, fix: all}]\nloads:\n  damping: [{q: 0.1}]\n"
            "control: {end_time: 10}\n")
    d = load_text(tmp_path, deck(rest=rest))
    # damping defaults to the deformable parts only
    assert d.data["loads"]["damping"][0]["parts"] == ["plate"]
    err = raises(tmp_path, deck(rest=rest.replace("[{q: 0.1}]", "[{q: 0.1, parts: [punch]}]")))
    assert "'punch' is a rigid part; a damped part must be a deformable part" in err.message
    err = raises(tmp_path, deck(rest=rest.replace("part: plate", "part: punch")))
    assert err.keypath == ("sets", "edge", "part") and "rigid part" in err.message


def test_rigid_and_mesh_together(tmp_path):
    parts = PUNCH + "    mesh: {plate: {size: [1, 1], elements: [1, 1]}}\n"
    err = raises(tmp_path, deck(parts=parts))
    assert "exactly one of mesh, rigid" in err.message or "not allowed in a rigid part" in \
        err.message


def test_override_switches_friction_and_motion(tmp_path):
    d = load_text(tmp_path, deck(), ["contacts.0.friction=0.3",
                                     "parts.punch.rigid.motion.uz.scale=30 mm"])
    assert d.data["contacts"][0]["friction"] == {"along": 0.3, "across": 0.3,
                                                 "static_ratio": 1.0, "decay": 0.0}
    assert d.data["parts"]["punch"]["rigid"]["motion"]["uz"]["scale"] == pytest.approx(30.0)
    d = load_text(tmp_path, deck(), ["contacts.0.friction={along: 0.3, across: 0.1}"])
    assert d.data["contacts"][0]["friction"] == {"along": 0.3, "across": 0.1,
                                                 "static_ratio": 1.0, "decay": 0.0}


def test_schema_has_rigid_and_contacts():
    from jsonschema import Draft202012Validator

    schema = deck_json_schema()
    Draft202012Validator.check_schema(schema)
    part = schema["properties"]["parts"]["additionalProperties"]
    assert {"mesh", "section", "hourglass", "damping", "rigid"} == set(part["properties"])
    assert schema["properties"]["contacts"]["default"] == []
    example = yaml.safe_load(deck())
    assert not list(Draft202012Validator(schema).iter_errors(example))


CROP = "      crop: {min: [-20, -20, -10], max: [120, 120, 10]}\n"


def test_crop_keeps_the_facets_whose_centres_lie_in_the_box_and_the_plate_feels_no_change(
        tmp_path):
    """A punch of 200 x 200 mm (5 mm facets) centred on the 100 x 100 plate's centre, cropped to
    a box reaching 20 mm past the plate: the model keeps (140 / 5)^2 quads (2 triangles each),
    and pressing the plate against it gives the same contact force history as the whole
    punch (the plate never reaches the facets taken away)."""
    from afpform.solver.integrator import Integrator
    from afpform.solver.setup import build_model

    whole = build_model(load_text(tmp_path, deck(), name="whole.yaml"))
    crop = build_model(load_text(tmp_path, deck(parts=PUNCH + CROP), name="crop.yaml"))
    assert len(whole.rig_tri) == 2 * 40 * 40
    assert len(crop.rig_tri) == 2 * 28 * 28
    c = crop.rig_x0[crop.rig_tri].mean(axis=1)
    assert c[:, :2].min() > -20 and c[:, :2].max() < 120
    runs = []
    for m in (whole, crop):
        it = Integrator(m)
        f = []
        for t in (0.5, 1.0, 1.5):
            it.advance(t)
            f.append(it.energies()["external"])
        runs.append(np.array(f))
    assert runs[0][-1] > 0
    assert runs[1] == pytest.approx(runs[0], rel=1e-9, abs=1e-15)


@pytest.mark.parametrize("crop, message", [
    ("{min: [0, 0, 0], max: [100, 0, 10]}", "crop max y = 0 must exceed min y = 0"),
    ("{min: [500, 500, -10], max: [600, 600, 10]}", "keeps none of the 1600 facets"),
    ("{min: [0, 0, 0]}", "max"),
])
def test_bad_crops(tmp_path, crop, message):
    text = deck(parts=PUNCH + f"      crop: {crop}\n")
    p = tmp_path / "deck.yaml"
    p.write_text(text)
    from afpform.solver.setup import build_model
    with pytest.raises(DeckError) as info:
        build_model(load_deck(p))
    assert message in str(info.value), str(info.value)


def test_tool_damping_needs_free_axes_and_a_known_curve(tmp_path):
    """Damping of a tool without free axes, or with an unknown curve, is an error at its key."""
    e = raises(tmp_path, deck(parts=PUNCH + "      damping: {q: 0.1}\n"))
    assert "has none" in str(e) and "parts.punch.rigid.damping" in str(e), str(e)
    free = PUNCH.replace("      motion:\n        uz: {curve: down, scale: 20}\n",
                         "      free: [uz]\n      mass: 1\n")
    e = raises(tmp_path, deck(parts=free + "      damping: {q: 0.1, curve: nope}\n"))
    assert "parts.punch.rigid.damping.curve" in str(e) and "nope" in str(e), str(e)
    ok = load_text(tmp_path, deck(parts=free + "      damping: {q: 0.1, curve: down}\n"))
    assert ok.data["parts"]["punch"]["rigid"]["damping"] == {"q": 0.1, "curve": "down"}
