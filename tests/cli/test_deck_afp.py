"""Tests of the `afp_ud` material of the deck layer and of the T800/3900-2 material deck."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest
import yaml

from afpform.deck import deck_json_schema, load_deck
from afpform.errors import DeckError
from tests.helpers import ROOT, STEEL_CARD, TESTS, afp_ply, materials_yaml, plate_part
from tests.helpers import write_text as write

BAD = TESTS / "bad_decks"
MATERIAL_DECK = ROOT / "decks" / "materials" / "t800-3900-2.yaml"

# The brief's measured card (shared/reference/afp-forming-brief.md), T800/3900-2 at 65.5 degC.
TRANSVERSE = [(0, 0), (0.02, 2.1e-5), (0.04, 3.1e-5), (0.06, 3.7e-5), (0.08, 3.8e-5),
              (0.10, 3.7e-5), (0.15, 3.1e-5), (0.20, 2.7e-5), (0.30, 2.5e-5)]
SHEAR_SPOTS = {0: 0, 0.000707: 5.0e-6, 0.00283: 8.0e-6, 0.014192: 1.2e-5, 0.017756: 1.2e-5,
               0.057369: 1.5e-5, 0.108879: 1.5e-5, 0.223382: 1.3e-5, 0.2628: 1.1e-5,
               0.384803: 4.0e-6, 0.426721: 1.0e-9, 0.645685: 1.0e-9}

PLY_PART = """\
parts:
  ply:
    mesh: {plate: {size: [200, 30], element_size: 5}}
    section: {material: t800_3900_2, thickness: 0.23}
control: {end_time: 10}
"""

MINIMAL = ("afpform: 1\ncurves:\n  trans: {x: [0, 0.08, 0.3], y: [0, 3.8e-5, 2.5e-5]}\n"
           + materials_yaml(afp_ply(E1=20, transverse="{curve: trans}", shear="\n      bilinear:"
                                    " {G: 1.5e-5, G_lock: 1.5e-4, gamma_lock: 30}"))
           + "parts:\n" + plate_part("plate", (100, 10), (20, 2), "ply", 0.23)
           + "control: {end_time: 10}\n")


def material_deck_user(tmp_path: Path) -> Path:
    """A small deck in tmp_path that includes the material deck (by a relative path)."""
    rel = os.path.relpath(MATERIAL_DECK, tmp_path)
    return write(tmp_path, f"afpform: 1\ninclude: [{rel}]\n" + PLY_PART)


def _raises(path, overrides=()) -> DeckError:
    with pytest.raises(DeckError) as info:
        load_deck(path, overrides)
    return info.value


CARD_KEYS = ["type", "density", "kinematics", "coupled", "rupture_strain",
             "transverse_shear_factor", "fibre", "transverse", "shear", "bending", "separation"]
FIBRE_KEYS = ["E1", "curve", "compression_modulus"]
TRANSVERSE_KEYS = ["curve", "scale", "compression_modulus", "compression_limit"]
SHEAR_KEYS = ["curve", "reference_table", "bilinear", "scale", "poisson", "viscosity",
              "nonlocal_length"]
VISCOSITY_KEYS = ["model", "eta", "K", "n", "lambda", "eta_inf", "modulus"]
BENDING_KEYS = ["E1", "E2", "B1", "B2", "G12", "nu12"]
SEPARATION_KEYS = ["mode", "strain"]


def assert_card_structure(m: dict) -> None:
    assert list(m) == CARD_KEYS
    assert list(m["fibre"]) == FIBRE_KEYS
    assert list(m["transverse"]) == TRANSVERSE_KEYS
    assert list(m["shear"]) == SHEAR_KEYS
    assert list(m["shear"]["viscosity"]) == VISCOSITY_KEYS
    assert list(m["bending"]) == BENDING_KEYS
    assert list(m["separation"]) == SEPARATION_KEYS


# ================================================================================ material deck

def test_material_deck_loads_through_include(tmp_path):
    d = load_deck(material_deck_user(tmp_path))
    m = d.data["materials"]["t800_3900_2"]
    assert_card_structure(m)
    assert m["type"] == "afp_ud"
    assert m["density"] == pytest.approx(1.193e-6)
    assert m["kinematics"] == "ud" and m["coupled"] is False
    assert m["rupture_strain"] == pytest.approx(0.10)
    assert m["transverse_shear_factor"] == 1.0
    assert m["fibre"] == {"E1": pytest.approx(20.0), "curve": None, "compression_modulus": None}
    # the transverse curve is a named deck curve: the name stays, the curve is normalised
    assert m["transverse"] == {"curve": "t800_3900_2_transverse", "scale": 1.0,
                               "compression_modulus": None, "compression_limit": None}
    c = d.data["curves"]["t800_3900_2_transverse"]
    assert c["x"] == pytest.approx([p[0] for p in TRANSVERSE])
    assert c["y"] == pytest.approx([p[1] for p in TRANSVERSE])
    assert c["y"][c["x"].index(0.08)] == pytest.approx(3.8e-5)       # the peak
    sh = m["shear"]
    assert sh["curve"] is None and sh["bilinear"] is None
    assert sh["scale"] == 1.0 and sh["poisson"] == pytest.approx(0.3)
    rt = sh["reference_table"]
    assert len(rt["cos_phi"]) == len(rt["G_cos_phi"]) == 32
    assert rt["cos_phi"] == sorted(rt["cos_phi"]) and all(0 <= v < 1 for v in rt["cos_phi"])
    table = dict(zip(rt["cos_phi"], rt["G_cos_phi"], strict=True))
    for cphi, g in SHEAR_SPOTS.items():
        assert table[cphi] == pytest.approx(g, rel=1e-12), cphi
    assert all(isinstance(v, float) for v in rt["cos_phi"] + rt["G_cos_phi"])
    assert sh["viscosity"] == {"model": "none", "eta": None, "K": None, "n": None,
                               "lambda": None, "eta_inf": 0.0, "modulus": None}
    assert m["bending"] == {"E1": pytest.approx(1.727), "E2": pytest.approx(7.19e-4),
                            "B1": None, "B2": None, "G12": None, "nu12": 0.0}
    assert m["separation"] == {"mode": "none", "strain": pytest.approx(0.3)}
    # the ply thickness is a section value
    assert d.data["parts"]["ply"]["section"]["thickness"] == pytest.approx(0.23)
    assert d.where(("materials", "t800_3900_2", "density")).split(":")[0].endswith(
        "t800-3900-2.yaml")


def _brief() -> Path | None:
    for base in (ROOT / "shared", ROOT.parent / "shared"):
        p = base / "reference" / "afp-forming-brief.md"
        if p.is_file():
            return p
    return None


@pytest.mark.skipif(_brief() is None, reason="the reference brief is not in this checkout")
def test_material_deck_tables_equal_the_brief(tmp_path):
    text = _brief().read_text()
    # transverse table: rows "| eps | sigma |" after the heading line
    sec = text[text.index("Transverse (direction 2)"):text.index("Shear modulus curve")]
    rows = re.findall(r"^\|\s*([0-9][0-9.e-]*)\s*\|\s*([0-9][0-9.e-]*)\s*\|\s*$", sec, re.M)
    brief_tr = [(float(a), float(b)) for a, b in rows]
    sec = text[text.index("Shear modulus curve"):text.index("Validation forming showed")]
    pairs = []
    for line in sec.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 6 and re.match(r"^[0-9.]", cells[0]):
            pairs += [(float(cells[i]), float(cells[i + 1])) for i in (0, 2, 4) if cells[i]]
    brief_sh = sorted(pairs)
    assert len(brief_tr) == 9 and len(brief_sh) == 32
    d = load_deck(material_deck_user(tmp_path))
    c = d.data["curves"]["t800_3900_2_transverse"]
    assert list(zip(c["x"], c["y"], strict=True)) == brief_tr
    rt = d.data["materials"]["t800_3900_2"]["shear"]["reference_table"]
    assert list(zip(rt["cos_phi"], rt["G_cos_phi"], strict=True)) == brief_sh


def test_material_deck_overrides(tmp_path):
    deck = material_deck_user(tmp_path)
    d = load_deck(deck, ["materials.t800_3900_2.shear.scale=2",
                         'materials.t800_3900_2.shear.viscosity={model: constant, '
                         'eta: "1e-3 MPa*s"}'])
    sh = d.data["materials"]["t800_3900_2"]["shear"]
    assert sh["scale"] == 2.0 and isinstance(sh["scale"], float)
    assert sh["viscosity"]["model"] == "constant"
    assert sh["viscosity"]["eta"] == pytest.approx(1e-3)        # GPa*ms
    assert sh["viscosity"]["eta_inf"] == 0.0
    # switching the shear form by --set: the measured table off, a bilinear law on
    d = load_deck(deck, ["materials.t800_3900_2.shear.reference_table=null",
                         "materials.t800_3900_2.shear.bilinear={G: 1.5e-5, G_lock: 1.5e-4, "
                         "gamma_lock: 30}"])
    sh = d.data["materials"]["t800_3900_2"]["shear"]
    assert sh["reference_table"] is None and sh["bilinear"]["gamma_lock"] == 30.0
    err = _raises(deck, ["materials.t800_3900_2.shear.scale=0"])
    assert err.file == "--set" and "scale must be > 0" in err.message


def test_error_in_material_deck_names_the_included_file(tmp_path):
    lib = write(tmp_path, MATERIAL_DECK.read_text().replace(
        "0.001769, 0.002122", "0.002122, 0.001769"), "lib/mat.yaml")
    main = write(tmp_path, "afpform: 1\ninclude: [lib/mat.yaml]\n" + PLY_PART)
    err = _raises(main)
    assert Path(err.file).name == "mat.yaml" and Path(err.file).parent.name == "lib"
    assert "cos_phi must be strictly increasing: cos_phi[4] = 0.001769" in err.message
    assert err.line == next(i for i, t in enumerate(lib.read_text().splitlines(), 1)
                            if "0.002122, 0.001769" in t)
    assert "is included from" in str(err)


# ================================================================================ defaults

def test_minimal_card_defaults(tmp_path):
    d = load_deck(write(tmp_path, MINIMAL))
    m = d.data["materials"]["ply"]
    assert_card_structure(m)
    assert m == {
        "type": "afp_ud", "density": 1.193e-6, "kinematics": "ud", "coupled": False,
        "rupture_strain": 0.1, "transverse_shear_factor": 1.0,
        "fibre": {"E1": 20.0, "curve": None, "compression_modulus": None},
        "transverse": {"curve": "trans", "scale": 1.0, "compression_modulus": None,
                       "compression_limit": None},
        "shear": {"curve": None, "reference_table": None,
                  "bilinear": {"G": 1.5e-5, "G_lock": 1.5e-4, "gamma_lock": 30.0},
                  "scale": 1.0, "poisson": 0.3,
                  "viscosity": {"model": "none", "eta": None, "K": None, "n": None,
                                "lambda": None, "eta_inf": 0.0, "modulus": None},
                  "nonlocal_length": None},
        "bending": {"E1": 1.727, "E2": 7.19e-4, "B1": None, "B2": None, "G12": None,
                    "nu12": 0.0},
        "separation": {"mode": "none", "strain": 0.3},
    }
    floats = [m["fibre"]["E1"], m["transverse"]["scale"], m["shear"]["scale"],
              m["shear"]["bilinear"]["gamma_lock"], m["bending"]["nu12"]]
    assert all(type(v) is float for v in floats)


def test_given_values_are_kept(tmp_path):
    d = load_deck(write(tmp_path, MINIMAL.replace("    density: 1.193e-6\n", """\
    density: 1.193e-6
    kinematics: fabric
    coupled: true
    rupture_strain: "12 %"
    transverse_shear_factor: 0.5
    separation: {mode: zero_transverse}
""").replace("fibre: {E1: 20}", "fibre: {E1: 20, compression_modulus: 0.2}").replace(
        "transverse: {curve: trans}", "transverse: {curve: trans, scale: 2, "
        "compression_modulus: 1e-4}").replace(
        "bending: {E1: 1.727, E2: 7.19e-4}", "bending: {E1: 1.727, E2: 7.19e-4, G12: 3e-4, "
        "nu12: 0.1}")))
    m = d.data["materials"]["ply"]
    assert m["kinematics"] == "fabric" and m["coupled"] is True
    assert m["rupture_strain"] == pytest.approx(0.12)
    assert m["transverse_shear_factor"] == 0.5
    assert m["separation"] == {"mode": "zero_transverse", "strain": 0.3}
    assert m["fibre"]["compression_modulus"] == 0.2
    assert m["transverse"] == {"curve": "trans", "scale": 2.0, "compression_modulus": 1e-4,
                               "compression_limit": None}
    assert m["bending"]["G12"] == 3e-4 and m["bending"]["nu12"] == 0.1


def test_other_material_types_unchanged(tmp_path):
    d = load_deck(write(tmp_path, MINIMAL.replace("materials:\n", """\
""" + materials_yaml(STEEL_CARD) + """  cf: {type: orthotropic, density: 1.5e-6, E1: 130, E2: 9, nu12: 0.3, G12: 5}
""")))
    mats = d.data["materials"]
    assert mats["steel"] == {"type": "elastic", "density": 7.85e-6, "E": 210.0, "nu": 0.3}
    assert mats["cf"] == {"type": "orthotropic", "density": 1.5e-6, "E1": 130.0, "E2": 9.0,
                          "nu12": 0.3, "G12": 5.0, "G13": 5.0, "G23": 5.0}
    err = _raises(write(tmp_path, MINIMAL.replace("    type: afp_ud\n", "    type: elastic\n")))
    assert "unknown key 'fibre'; allowed keys: type, density, E, nu" in err.message


# ================================================================================ curve-refs

def test_inline_and_named_curve_refs(tmp_path):
    write(tmp_path, "# gamma [deg], G [GPa]\n0 1.2e-5\n20 1.5e-5\n40 1e-9\n", "data/g.csv")
    d = load_deck(write(tmp_path, MINIMAL.replace("fibre: {E1: 20}", """\
fibre:
      E1: 20
      curve: {points: [[0, 0], [0.01, 0.2], [0.02, 0.4]], scale: 10, x_scale: 0.5}""").replace(
        "transverse: {curve: trans}", "transverse: {curve: {x: [0, 0.08, 0.3], y: [0, 3.8e-5, "
        "2.5e-5]}}").replace(
        "      bilinear: {G: 1.5e-5, G_lock: 1.5e-4, gamma_lock: 30}\n",
        "      curve: {csv: data/g.csv}\n")))
    m = d.data["materials"]["ply"]
    assert m["fibre"]["curve"] == {"x": [0.0, 0.005, 0.01], "y": [0.0, 2.0, 4.0]}
    assert m["transverse"]["curve"] == {"x": [0.0, 0.08, 0.3], "y": [0.0, 3.8e-5, 2.5e-5]}
    assert m["shear"]["curve"] == {"x": [0.0, 20.0, 40.0], "y": [1.2e-5, 1.5e-5, 1e-9]}
    for ref in (m["fibre"]["curve"], m["transverse"]["curve"], m["shear"]["curve"]):
        assert all(type(v) is float for v in ref["x"] + ref["y"])
    # named references stay names
    d = load_deck(write(tmp_path, MINIMAL.replace(
        "      bilinear: {G: 1.5e-5, G_lock: 1.5e-4, gamma_lock: 30}\n",
        "      curve: g\n").replace("curves:\n", "curves:\n  g: {x: [0, 30], y: [1e-5, 2e-5]}\n")
        .replace("fibre: {E1: 20}", "fibre: {E1: 20, curve: trans}")))
    m = d.data["materials"]["ply"]
    assert m["shear"]["curve"] == "g" and m["fibre"]["curve"] == "trans"
    assert m["transverse"]["curve"] == "trans"
    assert d.data["curves"]["g"] == {"x": [0.0, 30.0], "y": [1e-5, 2e-5]}


@pytest.mark.parametrize("old, new, message", [
    ("fibre: {E1: 20}", "fibre: {E1: 20, curve: tran}",
     "curve 'tran' is not defined (did you mean 'trans'?); defined curves: trans"),
    ("      bilinear: {G: 1.5e-5, G_lock: 1.5e-4, gamma_lock: 30}\n", "      curve: nope\n",
     "curve 'nope' is not defined; defined curves: trans"),
    ("transverse: {curve: trans}", "transverse: {curve: {points: [[0, 0], [0, 1]]}}",
     "x must be strictly increasing: x[1] = 0 is not greater than x[0] = 0"),
    ("transverse: {curve: trans}", "transverse: {curve: {x: [0, 1], y: [0]}}",
     "x and y must have the same length: x has 2 values, y has 1"),
    ("transverse: {curve: trans}", "transverse: {curve: {x: [0, 1]}}",
     "'x' needs 'y' too: missing key 'y' in curve"),
    ("transverse: {curve: trans}", "transverse: {curve: {x: [0, 1], y: [0, 1], skale: 2}}",
     "unknown key 'skale' (did you mean 'scale'?)"),
    ("transverse: {curve: trans}", "transverse: {curve: {csv: missing.csv}}",
     "csv file not found: 'missing.csv'"),
    ("transverse: {curve: trans}", "transverse: {scale: 2}",
     "missing required key 'curve' in transverse"),
    ("transverse: {curve: trans}", "transverse: {curve: null}",
     "expected a curve name or an inline curve {x: [...], y: [...]} or {points: [[x, y], "
     "...]}, found an empty value (null)"),
])
def test_curve_ref_errors(tmp_path, old, new, message):
    assert old in MINIMAL
    err = _raises(write(tmp_path, MINIMAL.replace(old, new)))
    assert message in err.message
    assert err.line is not None and err.file.endswith("deck.yaml")


# ================================================================================ units

def test_unit_strings_in_afp_card(tmp_path):
    d = load_deck(write(tmp_path, MINIMAL.replace("density: 1.193e-6", 'density: "1.193 g/cm^3"')
                        .replace("fibre: {E1: 20}", 'fibre: {E1: "20 GPa"}')
                        .replace("bending: {E1: 1.727, E2: 7.19e-4}",
                                 'bending: {B1: "11.06 N*mm^2/mm", B2: "4.95e-3 N*mm^2/mm"}')
                        .replace("      bilinear: {G: 1.5e-5, G_lock: 1.5e-4, gamma_lock: 30}\n",
                                 """\
      bilinear: {G: "15 kPa", G_lock: "0.15 MPa", gamma_lock: "0.5 rad"}
      viscosity: {model: cross, eta: "1e-3 MPa*s", n: 0.5, lambda: "2 s", eta_inf: "1 Pa*s",
                  modulus: "1 MPa"}
""")))
    m = d.data["materials"]["ply"]
    assert m["density"] == pytest.approx(1.193e-6)
    assert m["fibre"]["E1"] == pytest.approx(20.0)
    assert m["bending"]["B1"] == pytest.approx(11.06e-3)      # N*mm -> kN*mm
    assert m["bending"]["B2"] == pytest.approx(4.95e-6)
    assert m["bending"]["E1"] is None and m["bending"]["E2"] is None
    bl = m["shear"]["bilinear"]
    assert bl["G"] == pytest.approx(1.5e-5) and bl["G_lock"] == pytest.approx(1.5e-4)
    assert bl["gamma_lock"] == pytest.approx(28.64788975654116)  # rad -> deg
    v = m["shear"]["viscosity"]
    assert v["eta"] == pytest.approx(1e-3)                       # MPa*s -> GPa*ms
    assert v["lambda"] == pytest.approx(2000.0)                  # s -> ms
    assert v["eta_inf"] == pytest.approx(1e-6)                   # Pa*s -> GPa*ms
    assert v["modulus"] == pytest.approx(1e-3)
    assert v["n"] == 0.5 and v["K"] is None
    assert d.units["viscosity"] == "GPa*ms"


def test_bending_moduli_as_unit_strings_and_power_law(tmp_path):
    d = load_deck(write(tmp_path, MINIMAL.replace(
        "bending: {E1: 1.727, E2: 7.19e-4}", 'bending: {E1: "1.727 GPa", E2: "0.719 MPa"}')
        .replace("      bilinear: {G: 1.5e-5, G_lock: 1.5e-4, gamma_lock: 30}\n", """\
      reference_table: {cos_phi: [0, 0.1, 0.5], G_cos_phi: [0, "15 kPa", 1e-9]}
      viscosity: {model: power_law, K: 2, n: 1}
""")))
    m = d.data["materials"]["ply"]
    assert m["bending"]["E1"] == pytest.approx(1.727) and m["bending"]["E2"] == pytest.approx(
        7.19e-4)
    assert m["shear"]["reference_table"] == {"cos_phi": [0.0, 0.1, 0.5],
                                             "G_cos_phi": [0.0, pytest.approx(1.5e-5), 1e-9]}
    v = m["shear"]["viscosity"]
    assert v["K"] == 2.0 and v["n"] == 1.0 and type(v["K"]) is float and type(v["n"]) is float


def test_viscosity_in_other_unit_systems(tmp_path):
    text = MINIMAL.replace("afpform: 1", "afpform: 1\nunits: {length: m, time: s, mass: kg}")
    text = text.replace("      bilinear: {G: 1.5e-5, G_lock: 1.5e-4, gamma_lock: 30}\n", """\
      bilinear: {G: 1.5e4, G_lock: 1.5e5, gamma_lock: 30}
      viscosity: {model: constant, eta: "1e-3 MPa*s"}
""")
    d = load_deck(write(tmp_path, text))
    assert d.data["materials"]["ply"]["shear"]["viscosity"]["eta"] == pytest.approx(1e3)
    assert d.units["viscosity"] == "Pa*s"
    err = _raises(write(tmp_path, MINIMAL.replace(
        "bending: {E1: 1.727, E2: 7.19e-4}", 'bending: {B1: "11.06 N", B2: 1e-6}')))
    assert "expected units of moment" in err.message and "'11.06 N' which is a force" in \
        err.message


# ================================================================================ errors

@pytest.mark.parametrize("old, new, message", [
    ("      bilinear: {G: 1.5e-5, G_lock: 1.5e-4, gamma_lock: 30}\n",
     "      curve: trans\n      reference_table: {cos_phi: [0, 0.5], G_cos_phi: [0, 1e-5]}\n"
     "      bilinear: {G: 1.5e-5, G_lock: 1.5e-4, gamma_lock: 30}\n",
     "give exactly one of curve, reference_table, bilinear in shear, found both 'curve' and "
     "'reference_table'"),
    ("bending: {E1: 1.727, E2: 7.19e-4}", "bending: {B2: 1e-6, G12: 1e-4}",
     "'B2' needs 'B1' too: missing key 'B1' in bending (give exactly one of the pairs (E1, E2) "
     "or (B1, B2))"),
    ("bending: {E1: 1.727, E2: 7.19e-4}", "bending: {E1: 1.727, B2: 1e-6}",
     "give exactly one of the pairs (E1, E2) or (B1, B2) in bending, found both 'E1' and 'B2'"),
    ("bending: {E1: 1.727, E2: 7.19e-4}", "bending: {nu12: 0.1}",
     "bending needs exactly one of the pairs (E1, E2) or (B1, B2), found none"),
    ("bending: {E1: 1.727, E2: 7.19e-4}", "bending: {E1: 1.727, E2: 7.19e-4, nu12: 0.5}",
     "nu12 must be < 0.5, found 0.5"),
    ("      bilinear: {G: 1.5e-5, G_lock: 1.5e-4, gamma_lock: 30}\n",
     "      bilinear: {G: 1.5e-5, gamma_lock: 30}\n",
     "missing required key 'G_lock' in bilinear"),
    ("      bilinear: {G: 1.5e-5, G_lock: 1.5e-4, gamma_lock: 30}\n",
     "      bilinear: {G: 1.5e-5, G_lock: 1.5e-4, gamma_lock: 90}\n",
     "gamma_lock must be < 90, found 90"),
    ("      bilinear: {G: 1.5e-5, G_lock: 1.5e-4, gamma_lock: 30}\n",
     "      reference_table: {cos_phi: [0.5], G_cos_phi: [1e-5]}\n",
     "cos_phi needs at least 2 items"),
    ("      bilinear: {G: 1.5e-5, G_lock: 1.5e-4, gamma_lock: 30}\n",
     "      reference_table: {cos_phi: [-0.1, 0.5], G_cos_phi: [0, 1e-5]}\n",
     "cos_phi[0] must be >= 0, found -0.1"),
    ("      bilinear: {G: 1.5e-5, G_lock: 1.5e-4, gamma_lock: 30}\n",
     "      reference_table: {cos_phi: [0, 0.5], G_cos_phi: [0, -1e-5]}\n",
     "G_cos_phi[1] must be >= 0, found -1e-05"),
    ("      bilinear: {G: 1.5e-5, G_lock: 1.5e-4, gamma_lock: 30}\n",
     "      curve: trans\n      viscosity: {model: constant, eta: null}\n",
     "expected a number or a string with units of viscosity (viscosity model 'constant' needs "
     "eta), found an empty value (null)"),
    ("      bilinear: {G: 1.5e-5, G_lock: 1.5e-4, gamma_lock: 30}\n",
     "      curve: trans\n      viscosity: {model: power_law, n: 0.5}\n",
     "missing required key 'K' in viscosity: viscosity model 'power_law' needs K and n"),
    ("      bilinear: {G: 1.5e-5, G_lock: 1.5e-4, gamma_lock: 30}\n",
     "      curve: trans\n      viscosity: {model: cross, eta: 1e-3, lambda: 1}\n",
     "missing required key 'n' in viscosity: viscosity model 'cross' needs eta, n and lambda"),
    ("      bilinear: {G: 1.5e-5, G_lock: 1.5e-4, gamma_lock: 30}\n",
     "      curve: trans\n      viscosity: {model: carreau}\n",
     "expected one of none, constant, power_law, cross, found string 'carreau'"),
    ("      bilinear: {G: 1.5e-5, G_lock: 1.5e-4, gamma_lock: 30}\n",
     "      curve: trans\n      poisson: 0.5\n", "poisson must be < 0.5, found 0.5"),
    ("    type: afp_ud\n", "    type: afp-ud\n",
     "expected one of elastic, orthotropic, afp_ud, neo_hookean, found string 'afp-ud' (did you mean "
     "'afp_ud'?)"),
    ("    density: 1.193e-6\n", "    density: 1.193e-6\n    E: 20\n",
     "unknown key 'E'; allowed keys: type, density, kinematics, coupled, rupture_strain"),
    ("    density: 1.193e-6\n", "    density: 1.193e-6\n    coupled: 1\n",
     "expected true or false, found number 1"),
    ("    density: 1.193e-6\n", "    density: 1.193e-6\n    rupture_strain: 0\n",
     "rupture_strain must be > 0, found 0"),
    ("    density: 1.193e-6\n", "    density: 1.193e-6\n    separation: {strain: -1}\n",
     "strain must be > 0, found -1"),
    ("    fibre: {E1: 20}\n", "", "missing required key 'fibre' in ply"),
    ("fibre: {E1: 20}", "fibre: {E1: 0}", "E1 must be > 0, found 0"),
    ("fibre: {E1: 20}", "fibre: {E1: 20, curve: trans, E2: 1}",
     "unknown key 'E2'; allowed keys: E1, curve, compression_modulus"),
    ("fibre: {E1: 20}", "fibre: {E1: 20, compresion_modulus: 1}",
     "unknown key 'compresion_modulus' (did you mean 'compression_modulus'?)"),
])
def test_afp_errors(tmp_path, old, new, message):
    assert old in MINIMAL
    err = _raises(write(tmp_path, MINIMAL.replace(old, new)))
    assert message in err.message, err.message
    assert err.file.endswith("deck.yaml") and err.line is not None
    assert err.exit_code == 2


def test_bad_deck_corpus_has_afp_decks():
    afp = sorted(BAD.glob("[0-9][0-9]_afp_*.yaml"))
    assert len(afp) >= 10
    for p in afp:
        assert p.read_text().startswith("# expect: ")
        assert re.match(r"^\d\d_afp_[a-z0-9_]+\.yaml$", p.name)


# ================================================================================ schema

def test_schema_has_afp_ud_and_round_trips(tmp_path):
    from jsonschema import Draft202012Validator

    schema = deck_json_schema()
    Draft202012Validator.check_schema(schema)
    mat = schema["properties"]["materials"]["additionalProperties"]
    assert "afp_ud" in mat["properties"]["type"]["enum"]
    afp = next(b["then"] for b in mat["allOf"]
               if b["if"]["properties"]["type"]["const"] == "afp_ud")
    assert list(afp["properties"]) == CARD_KEYS
    visc = afp["properties"]["shear"]["properties"]["viscosity"]
    assert visc["properties"]["eta"]["x-dim"] == "viscosity"
    assert afp["properties"]["bending"]["properties"]["B1"]["x-dim"] == "moment"
    # the loaded (resolved) deck validates against the schema and loads again unchanged
    for deck in (material_deck_user(tmp_path), write(tmp_path, MINIMAL, "minimal.yaml")):
        d = load_deck(deck, ["materials.t800_3900_2.shear.viscosity.model=power_law",
                             "materials.t800_3900_2.shear.viscosity.K=1",
                             "materials.t800_3900_2.shear.viscosity.n=0.5"]
                      if deck.name == "deck.yaml" else ())
        assert not list(Draft202012Validator(schema).iter_errors(yaml.safe_load(
            d.resolved_yaml()))), deck
        again = load_deck(write(tmp_path, d.resolved_yaml(), "resolved.yaml"))
        assert again.data["materials"] == d.data["materials"]
        assert again.data["curves"] == d.data["curves"]


def _doc_section() -> str:
    doc = (ROOT / "docs" / "deck-format.md").read_text()
    start = doc.index("### type: afp_ud")
    return doc[start:doc.index("## parts", start)]


def test_docs_document_every_afp_key():
    doc = _doc_section()
    for key in (CARD_KEYS + FIBRE_KEYS + TRANSVERSE_KEYS + SHEAR_KEYS + VISCOSITY_KEYS
                + BENDING_KEYS + SEPARATION_KEYS + ["cos_phi", "G_cos_phi", "G_lock",
                                                    "gamma_lock"]):
        assert f"`{key}`" in doc, key
    assert "cos φ = sin γ" in doc and "G = G_cos_phi / cos_phi" in doc and "τ = G(γ) tan γ" in doc
    assert "t800-3900-2.yaml" in doc and "--set materials.t800_3900_2.shear.scale=2" in doc


def test_docs_example_card_matches_the_loader(tmp_path):
    doc = _doc_section()
    m = re.search(r"Example \(the loaded card.*?```yaml\n(.*?)```", doc, re.S)
    card = yaml.safe_load(m.group(1))["ply"]
    text = (MINIMAL.replace("transverse: {curve: trans}",
                            "transverse: {curve: {x: [0, 0.08, 0.3], y: [0, 3.8e-5, 2.5e-5]}}")
            .replace("gamma_lock: 30}\n", "gamma_lock: 30}\n      viscosity: {model: constant, "
                     "eta: 1e-3}\n"))
    d = load_deck(write(tmp_path, text))
    assert d.data["materials"]["ply"] == card
    m = re.search(r"### Material deck.*?```yaml\n(.*?)```", doc, re.S)
    (tmp_path / "examples").mkdir()
    rel = os.path.relpath(MATERIAL_DECK, tmp_path / "examples")
    p = write(tmp_path, m.group(1).replace("../materials/t800-3900-2.yaml", rel),
              "examples/ply.yaml")
    assert load_deck(p).data["materials"]["t800_3900_2"]["type"] == "afp_ud"
