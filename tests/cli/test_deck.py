"""Tests of the deck layer (afpform.deck): bad-deck corpus and good-deck behaviour."""

from __future__ import annotations

import math
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from afpform.deck import deck_json_schema, load_deck
from afpform.errors import DeckError
from tests.helpers import ROOT, STEEL_PLATE_DECK, TESTS, load_text
from tests.helpers import write_text as write

BAD = TESTS / "bad_decks"
FIX = TESTS / "deck_fixtures"
BAD_DECKS = sorted(BAD.glob("*.yaml"))

BASE = STEEL_PLATE_DECK


def example_deck_text() -> str:
    doc = (ROOT / "docs" / "deck-format.md").read_text()
    m = re.search(r"## Example\s*```yaml\n(.*?)```", doc, re.S)
    assert m, "docs/deck-format.md has no example deck"
    return m.group(1)


# ================================================================================ bad decks

_EXPECT = re.compile(r"^# expect: (?:(?P<file>[^\s:]+):)?(?P<line>\d+):(?P<col>\d+) (?P<msg>.+)$")


def test_bad_deck_corpus_is_large_enough():
    assert len(BAD_DECKS) >= 32
    names = [p.name for p in BAD_DECKS]
    assert all(re.match(r"^\d{2,3}_[a-z0-9_]+\.yaml$", n) for n in names), names


@pytest.mark.parametrize("path", BAD_DECKS, ids=[p.stem for p in BAD_DECKS])
def test_bad_deck(path: Path):
    first = path.read_text().splitlines()[0]
    m = _EXPECT.match(first)
    assert m, f"{path.name}: first line must be '# expect: [file:]line:col message'"
    with pytest.raises(DeckError) as info:
        load_deck(path)
    err = info.value
    text = str(err)
    where_file = (path.parent / m["file"]).resolve() if m["file"] else path.resolve()
    assert Path(err.file).resolve() == where_file, text
    assert (err.line, err.col) == (int(m["line"]), int(m["col"])), text
    assert m["msg"] in text, text
    assert path.name in text, text
    assert err.exit_code == 2


def test_error_excerpt_has_caret_under_column():
    err = _raises(BAD / "04_unknown_section_key.yaml")
    src, caret = err.excerpt.splitlines()
    assert src.endswith("      thicknes: 1.0")
    assert caret.index("^") == src.index("thicknes")
    assert err.keypath == ("parts", "plate", "section", "thicknes")
    assert str(err).startswith(f"{err.file}:10:7: error at parts.plate.section.thicknes: ")


def test_include_cycle_names_the_chain():
    err = _raises(BAD / "28_include_cycle.yaml")
    assert re.search(r"28_include_cycle\.yaml -> .*cycle_b\.yaml -> .*28_include_cycle\.yaml",
                     err.message)


def test_missing_deck_file(tmp_path):
    with pytest.raises(DeckError, match="deck file not found"):
        load_deck(tmp_path / "nope.yaml")


def _raises(path, overrides=()) -> DeckError:
    with pytest.raises(DeckError) as info:
        load_deck(path, overrides)
    return info.value


# ================================================================================ units

def test_unit_strings_convert_to_mm_ms_kg(tmp_path):
    d = load_text(tmp_path, """\
afpform: 1
curves: {ramp: {x: [0, 1], y: [0, 1]}}
materials:
  steel: {type: elastic, density: "7.85 g/cm^3", E: "210 GPa", nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: ["0.1 m", 10], element_size: "0.2 in", rotation: "0.5 rad"}}
    section: {material: steel, thickness: "0.23 mm", fibre_angle: "45 deg"}
    damping: {q: "50 1/s"}
sets:
  all: {kind: elements, select: {all: true}}
  tip: {part: plate, select: {edge: xmax}}
boundary:
  - set: tip
    prescribe: {dof: ux, type: velocity, curve: ramp, scale: "200 mm/min"}
  - set: tip
    prescribe: {dof: rx, type: displacement, curve: ramp, scale: "90 deg"}
  - set: tip
    prescribe: {dof: ry, type: velocity, curve: ramp, scale: "2 rad/s"}
  - set: tip
    prescribe: {dof: uz, type: displacement, curve: ramp, scale: "1 cm"}
loads:
  gravity: {acceleration: [0, 0, "-9.81 m/s^2"]}
  pressure: [{set: all, value: "1.5 psi"}]
  point: [{set: tip, force: ["1 N", 0, 0], moment: [0, "2 N*m", 0]}]
control: {end_time: "10 ms", dt_fixed: "1 us"}
output: {frames: {every: "0.5 ms"}}
""")
    data = d.data
    assert data["materials"]["steel"]["E"] == pytest.approx(210.0)
    assert data["materials"]["steel"]["density"] == pytest.approx(7.85e-6)
    mesh = data["parts"]["plate"]["mesh"]["plate"]
    assert mesh["size"] == pytest.approx([100.0, 10.0])
    assert mesh["element_size"] == pytest.approx(5.08)
    assert mesh["rotation"] == pytest.approx(math.degrees(0.5))   # angle -> degrees
    sec = data["parts"]["plate"]["section"]
    assert sec["thickness"] == pytest.approx(0.23)
    assert sec["fibre_angle"] == pytest.approx(45.0)
    assert data["parts"]["plate"]["damping"]["q"] == pytest.approx(0.05)
    scales = [bc["prescribe"]["scale"] for bc in data["boundary"]]
    assert scales[0] == pytest.approx(200 / 60000)        # mm/min -> mm/ms
    assert scales[1] == pytest.approx(math.pi / 2)        # rotation -> radians
    assert scales[2] == pytest.approx(2e-3)               # rad/s -> 1/ms
    assert scales[3] == pytest.approx(10.0)               # cm -> mm
    assert data["loads"]["gravity"]["acceleration"] == pytest.approx([0, 0, -9.81e-3])
    assert data["loads"]["pressure"][0]["value"] == pytest.approx(1.0342135939752545e-05)
    assert data["loads"]["point"][0]["force"] == pytest.approx([1e-3, 0, 0])       # kN
    assert data["loads"]["point"][0]["moment"] == pytest.approx([0, 2.0, 0])       # kN*mm
    assert data["control"]["end_time"] == pytest.approx(10.0)
    assert data["control"]["dt_fixed"] == pytest.approx(1e-3)
    assert data["output"]["frames"]["every"] == pytest.approx(0.5)
    assert isinstance(data["materials"]["steel"]["nu"], float)
    assert d.units["force"] == "kN" and d.units["stress"] == "GPa"
    assert d.units["energy"] == "J" and d.units["density"] == "kg/mm^3"
    assert d.units["velocity"] == "mm/ms" and d.units["length"] == "mm"


def test_unit_strings_in_m_s_kg_deck(tmp_path):
    d = load_text(tmp_path, BASE.replace("E: 210", 'E: "210 GPa"').replace(
        "afpform: 1", "afpform: 1\nunits: {length: m, time: s, mass: kg}"))
    assert d.data["materials"]["steel"]["E"] == pytest.approx(2.1e11)
    assert d.units == {**d.units, "length": "m", "time": "s", "mass": "kg", "force": "N",
                       "stress": "Pa", "energy": "J"}


def test_unit_names_of_other_systems(tmp_path):
    d = load_text(tmp_path, BASE.replace("afpform: 1", "afpform: 1\nunits: {length: mm, time: s, "
                                         "mass: t}").replace("E: 210", 'E: "210 GPa"'))
    assert d.units["force"] == "N" and d.units["stress"] == "MPa" and d.units["energy"] == "mJ"
    assert d.data["materials"]["steel"]["E"] == pytest.approx(210e3)
    d = load_text(tmp_path, BASE.replace("afpform: 1", "afpform: 1\nunits: {length: in, time: s, "
                                         "mass: lb}"))
    assert d.units["force"] == "lb*in/s^2"


def test_bare_numbers_stay_in_deck_units(tmp_path):
    d = load_text(tmp_path, BASE.replace("thickness: 1.0", "thickness: 2, fibre_angle: 30"))
    sec = d.data["parts"]["plate"]["section"]
    assert sec["thickness"] == 2.0 and isinstance(sec["thickness"], float)
    assert sec["fibre_angle"] == 30.0


def test_exponent_floats_without_point(tmp_path):
    d = load_text(tmp_path, BASE.replace("density: 7.85e-6", "density: 8e-6").replace(
        "control: {end_time: 10}", "control: {end_time: 1E1, dt_collapse: 1e-4}"))
    assert d.data["materials"]["steel"]["density"] == pytest.approx(8e-6)
    assert d.data["control"]["end_time"] == 10.0
    assert d.data["control"]["dt_collapse"] == pytest.approx(1e-4)


def test_bad_units_messages(tmp_path):
    err = _raises(write(tmp_path, BASE.replace("thickness: 1.0", 'thickness: "1 kg"')))
    assert "expected units of length" in err.message and "'1 kg' which is a mass" in err.message
    err = _raises(write(tmp_path, BASE.replace("thickness: 1.0", 'thickness: "1 mm mm +"')))
    assert "cannot understand the units of '1 mm mm +'" in err.message
    err = _raises(write(tmp_path, BASE.replace("thickness: 1.0", 'thickness: "thin"')))
    assert "expected a number or a string with units of length, found string 'thin'" in err.message


# ================================================================================ includes

def test_includes_merge_and_marks(tmp_path):
    lib = FIX / "library.yaml"
    main = write(tmp_path, f"""\
afpform: 1
include: [{lib}]
materials:
  steel: {{E: 210}}
parts:
  plate:
    mesh: {{plate: {{size: [100, 10], elements: [20, 2]}}}}
    section: {{material: alu, thickness: 1.0}}
sets:
  a: {{part: plate, select: {{edge: xmin}}}}
  b: {{part: plate, select: {{edge: xmax}}}}
boundary:
  - {{set: b, fix: [uz]}}
control: {{end_time: 10}}
""")
    d = load_deck(main)
    mats = d.data["materials"]
    assert mats["alu"]["E"] == pytest.approx(70.0)            # from the included file
    assert mats["alu"]["density"] == pytest.approx(2.7e-6)
    assert mats["steel"]["E"] == 210.0                        # including file wins ...
    assert mats["steel"]["nu"] == 0.3                         # ... key by key
    assert d.data["control"] == {**d.data["control"], "end_time": 10.0, "dt_scale": 0.5}
    assert d.data["boundary"] == [{"set": "b", "fix": ["uz"]}]  # lists are replaced
    assert "include" not in d.data
    # nested include: relative to the included file; csv relative to the file that names it
    assert d.data["curves"]["table"] == {"x": [0.0, 1.0, 2.0], "y": [0.0, 1.0, 2.0]}
    # marks point into the file that gave the key
    lib_lines = lib.read_text().splitlines()
    w = d.where(("materials", "alu", "E"))
    line = next(i for i, t in enumerate(lib_lines, 1) if t.strip().startswith("E: \"70 GPa\""))
    assert w.endswith(f"library.yaml:{line}:5"), w
    assert d.where(("materials", "steel", "E")).endswith("deck.yaml:4:11")
    assert d.where(("materials", "steel", "nu")).split(":")[0].endswith("library.yaml")
    assert d.where(("boundary", 0, "set")).endswith("deck.yaml:13:6")
    assert d.where(("boundary", 1)).endswith("deck.yaml:12:1")   # stale marks dropped
    assert "more.yaml" in d.where(("curves", "table"))
    err = d.error(("materials", "alu", "E"), "too soft")
    assert err.file.endswith("library.yaml") and err.line == line and err.col == 8
    assert '"70 GPa"' in err.excerpt


def test_null_over_an_included_mapping_removes_it(tmp_path):
    """A deck that includes another drops one of its sets with `name: null` (the quarter
    model decks drop the full model's edge sets); a null over a scalar stays a null."""
    write(tmp_path, """\
afpform: 1
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: m, thickness: 1.0}
materials:
  m: {type: elastic, E: 70, nu: 0.3, density: 2.7e-6}
sets:
  a: {part: plate, select: {edge: xmin}}
  b: {part: plate, select: {edge: xmax}}
control: {end_time: 10}
""", "full.yaml")
    d = load_text(tmp_path, "include: [full.yaml]\nsets:\n  a: null\n  c: {part: plate, "
                  "select: {edge: ymin}}\n")
    assert sorted(d.data["sets"]) == ["b", "c"]
    assert d.where(("sets", "b")).split(":")[0].endswith("full.yaml")
    err = _raises(write(tmp_path, "include: [full.yaml]\nboundary:\n  - {set: a, fix: [uz]}\n"
                        "sets: {a: null}\n"))
    assert "set 'a' is not defined" in err.message and err.file.endswith("deck.yaml")


def test_diamond_include_is_not_a_cycle(tmp_path):
    write(tmp_path, "title: shared\n", "common.yaml")
    write(tmp_path, "include: [common.yaml]\n", "a.yaml")
    write(tmp_path, "include: [common.yaml]\n", "b.yaml")
    d = load_text(tmp_path, BASE + "include: [a.yaml, b.yaml]\n")
    assert d.data["title"] == "shared"


def test_include_must_be_list_of_paths(tmp_path):
    err = _raises(write(tmp_path, BASE + "include: [1]\n"))
    assert err.line == 9 and err.col == 11 and "expected a file path" in err.message


# ================================================================================ overrides

def test_overrides(tmp_path):
    text = BASE + """\
curves:
  g: {x: [0, 1], y: [0, 1]}
sets:
  root: {part: plate, select: {edge: xmin}}
  tip: {part: plate, select: {edge: xmax}}
boundary:
  - {set: root, fix: all}
"""
    d = load_text(tmp_path, text, [
        "control.end_time=5", "curves.g.scale=2", "boundary.0.set=tip",
        'materials.steel.E="100 GPa"', "output.name=run2", "loads.gravity.acceleration=[0, 0, -1]",
        "boundary.1={set: root, fix: [ux]}", "control.dt_collapse = 5e-3",
    ])
    assert d.data["control"]["end_time"] == 5.0
    assert d.data["curves"]["g"]["y"] == [0.0, 2.0]
    assert d.data["boundary"][0]["set"] == "tip"
    assert d.data["boundary"][1] == {"set": "root", "fix": ["ux"]}
    assert d.data["materials"]["steel"]["E"] == pytest.approx(100.0)
    assert d.data["output"]["name"] == "run2"
    assert d.data["loads"]["gravity"]["acceleration"] == [0.0, 0.0, -1.0]
    assert d.data["control"]["dt_collapse"] == 5e-3
    assert d.where(("control", "end_time")) == "--set control.end_time=5"
    assert d.where(("boundary", 1, "fix", 0)) == "--set boundary.1={set: root, fix: [ux]}"
    assert d.where(("boundary", 0, "fix")).endswith("deck.yaml:15:17")
    err = d.error(("control", "end_time"), "too long")
    assert err.file == "--set" and err.line is None and "control.end_time=5" in err.message


@pytest.mark.parametrize("override, message", [
    ("control.end_time", "malformed --set 'control.end_time'"),
    ("control..end_time=1", "empty part"),
    ("=3", "empty part"),
    ("boundary.x.set=a", "is a list, so 'x' must be an item number"),
    ("boundary.3.set=a", "item 3 is out of range"),
    ("control.end_time.x=1", "cannot set 'x' inside control.end_time"),
    ("control.end_time=[1, 2", "cannot read the value"),
    ("include=[x.yaml]", "include cannot be changed"),
])
def test_bad_override_syntax(tmp_path, override, message):
    err = _raises(write(tmp_path, BASE + "boundary: []\n"), [override])
    assert err.file == "--set" and err.line is None and err.col is None
    assert message in str(err)


def test_override_value_errors_name_the_override(tmp_path):
    err = _raises(write(tmp_path, BASE), ["control.end_time=abc"])
    assert err.file == "--set" and err.line is None
    assert err.keypath == ("control", "end_time")
    assert "expected a number or a string with units of time, found string 'abc'" in err.message
    assert "--set control.end_time=abc" in str(err)
    err = _raises(write(tmp_path, BASE), ["parts.plate.section.thicknes=2"])
    assert "unknown key 'thicknes'" in err.message and "--set parts.plate" in err.message


# ================================================================================ defaults

def test_defaults_filled(tmp_path):
    d = load_text(tmp_path, BASE.replace("nu: 0.3}", "nu: 0.3}\n  cf: {type: orthotropic, "
                                         "density: 1.5e-6, E1: 130, E2: 9, nu12: 0.3, G12: 5}")
                  + "sets:\n  s: {select: {all: true}}\nloads:\n  damping: [{q: 0.1}]\n",
                  name="my_run.yaml")
    data = d.data
    for s in ("curves", "materials", "parts", "sets", "loads", "control", "output"):
        assert isinstance(data[s], dict)
    assert data["boundary"] == []
    assert data["title"] == ""
    assert data["units"] == {"length": "mm", "time": "ms", "mass": "kg"}
    part = data["parts"]["plate"]
    assert part["section"]["fibre_angle"] == 0.0
    assert part["section"]["shear_factor"] == pytest.approx(5 / 6)
    assert part["hourglass"] == {"type": "stiffness", "membrane": 0.05, "bending": 0.05,
                                 "rotation": 0.05}
    assert part["damping"] is None
    assert part["mesh"]["plate"]["origin"] == [0.0, 0.0, 0.0]
    assert part["mesh"]["plate"]["rotation"] == 0.0 and part["mesh"]["plate"]["mesh_angle"] == 0.0
    assert data["materials"]["cf"]["G13"] == 5.0 and data["materials"]["cf"]["G23"] == 5.0
    assert data["sets"]["s"]["kind"] == "nodes" and data["sets"]["s"]["part"] is None
    ctl = data["control"]
    assert ctl == {"end_time": 10.0, "dt_scale": 0.9, "dt_fixed": None,
                   "mass_scaling": None, "selective_mass_scaling": None, "dt_collapse": 1e-3,
                   "energy_error_limit": 0.10,
                   "threads": 0, "dt_floor": None, "max_memory": None}
    out = data["output"]
    assert out["dir"] == "results/my_run" and out["name"] == "my_run"
    assert out["histories"] == {"every": pytest.approx(10 / 200), "nodes": [], "elements": []}
    assert out["frames"]["every"] == pytest.approx(10 / 20)
    assert out["progress"] is True
    loads = data["loads"]
    assert loads["gravity"] is None and loads["pressure"] == [] and loads["point"] == []
    assert loads["damping"] == [{"q": 0.1, "curve": None, "dofs": "all", "parts": ["plate"]}]


def test_empty_sections_and_integer_floats(tmp_path):
    d = load_text(tmp_path, BASE.replace("elements: [20, 2]", "elements: [20.0, 2]")
                  + "sets:\ncurves:\nboundary:\n")
    assert d.data["sets"] == {} and d.data["curves"] == {} and d.data["boundary"] == []
    elements = d.data["parts"]["plate"]["mesh"]["plate"]["elements"]
    assert elements == [20, 2] and all(type(n) is int for n in elements)


def test_defaults_in_lists_and_history_fields(tmp_path):
    d = load_text(tmp_path, BASE + """\
sets:
  tip: {part: plate, select: {edge: xmax}}
  els: {kind: elements, part: plate, select: {box: {min: [0, 0, -1], max: [10, 10, 1]}}}
  mid: {select: {plane: {point: [0, 0, 0], normal: [1, 0, 0]}}}
boundary:
  - set: tip
    prescribe: {dof: uz, type: displacement, curve: c}
curves:
  c: {x: [0], y: [1]}
loads:
  point: [{set: tip, force: [0, 0, 1]}]
output:
  histories:
    nodes: [{set: tip}]
    elements: [{set: els, fields: [stress]}]
""")
    data = d.data
    assert data["boundary"][0]["prescribe"]["scale"] == 1.0
    assert data["loads"]["point"][0]["moment"] == [0.0, 0.0, 0.0]
    assert data["loads"]["point"][0]["curve"] is None
    assert data["sets"]["mid"]["select"]["plane"]["tol"] is None
    hist = data["output"]["histories"]
    assert hist["nodes"][0]["fields"] == ["displacement", "velocity", "position", "force"]
    assert hist["elements"][0]["fields"] == ["stress"]


# ================================================================================ curves

def test_curve_normalisation(tmp_path):
    d = load_text(tmp_path, BASE + f"""\
curves:
  lists: {{x: [0, 1, 2], y: [0, 1, 4]}}
  pts: {{points: [[0, 1], [2, 3]], scale: 2, x_scale: 10}}
  table: {{csv: {FIX / 'curve.csv'}, x_scale: 0.5}}
  late: {{x: [0, 1], y: [0, 1], x_scale: 120, x_shift: 40}}
""")
    c = d.data["curves"]
    assert c["lists"] == {"x": [0.0, 1.0, 2.0], "y": [0.0, 1.0, 4.0]}
    assert c["pts"] == {"x": [0.0, 20.0], "y": [2.0, 6.0]}
    assert c["table"] == {"x": [0.0, 0.5, 1.0], "y": [0.0, 0.5, 1.0]}
    assert c["late"] == {"x": [40.0, 160.0], "y": [0.0, 1.0]}          # x * x_scale + x_shift
    assert all(isinstance(v, float) for v in c["lists"]["x"] + c["lists"]["y"])


def test_relative_csv_and_mesh_paths(tmp_path):
    write(tmp_path, "0 1\n1 2\n", "fixtures/c.csv")
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "m.vtk").write_text((FIX / "square.vtk").read_text())
    d = load_text(tmp_path, BASE.replace("mesh: {plate: {size: [100, 10], elements: [20, 2]}}",
                                         "mesh: {file: {path: meshes/m.vtk, scale: 1000}}")
                  + "curves:\n  rel: {csv: fixtures/c.csv}\n")
    f = d.data["parts"]["plate"]["mesh"]["file"]
    assert f == {"path": str((tmp_path / "meshes" / "m.vtk").resolve()), "scale": 1000.0,
                 "translate": [0.0, 0.0, 0.0]}
    assert d.data["curves"]["rel"] == {"x": [0.0, 1.0], "y": [1.0, 2.0]}


# ================================================================================ schema

def test_json_schema_is_valid_and_accepts_the_doc_example(tmp_path):
    from jsonschema import Draft202012Validator

    schema = deck_json_schema()
    Draft202012Validator.check_schema(schema)
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    example = yaml.safe_load(example_deck_text())
    errors = list(Draft202012Validator(schema).iter_errors(example))
    assert not errors, [e.message for e in errors]
    d = load_text(tmp_path, example_deck_text(), name="cantilever.yaml")
    assert d.data["materials"]["steel"]["E"] == pytest.approx(210.0)
    assert d.data["output"]["histories"]["every"] == 0.05


def _walk(s, path=()):
    if isinstance(s, dict):
        yield path, s
        for k, v in s.items():
            yield from _walk(v, path + (k,))
    elif isinstance(s, list):
        for i, v in enumerate(s):
            yield from _walk(v, path + (i,))


def test_schema_annotations():
    schema = deck_json_schema()
    dims = set()
    for path, s in _walk(schema):
        if "properties" in s and isinstance(s["properties"], dict) and path[-1:] != ("if",):
            for k, sub in s["properties"].items():
                assert "description" in sub, (path, k)
        if s.get("type") == "object" and "properties" in s and path[-1:] != ("if",):
            assert s.get("additionalProperties") is False, path
        if "x-dim" in s:
            dims.add(s["x-dim"])
            assert "number" in s["type"] and "string" in s["type"], path
    assert {"length", "time", "density", "stress", "force", "moment", "velocity|length|rate|rotation", "acceleration",
            "rate", "angle", "dimensionless"} <= dims
    sec = schema["properties"]["parts"]["additionalProperties"]["properties"]["section"]
    assert sec["properties"]["thickness"]["x-dim"] == "length"
    assert sec["properties"]["shear_factor"]["default"] == pytest.approx(5 / 6)


def test_resolved_yaml_round_trip(tmp_path):
    d = load_text(tmp_path, example_deck_text())
    again = load_text(tmp_path, d.resolved_yaml(), name="resolved.yaml")
    data = dict(again.data)
    data["output"] = {**data["output"], "dir": d.data["output"]["dir"],
                      "name": d.data["output"]["name"]}
    assert data == d.data
    from jsonschema import Draft202012Validator
    assert not list(Draft202012Validator(deck_json_schema()).iter_errors(d.data))


# ================================================================================ misc

def test_deck_attributes_and_error(tmp_path):
    p = write(tmp_path, BASE)
    d = load_deck(str(p))
    assert d.path == p.resolve() and d.text == BASE
    assert d.where(("parts", "plate", "section", "thickness")).endswith("deck.yaml:7:32")
    assert d.where(("parts", "plate", "no_such", "key")).endswith("deck.yaml:5:3")
    err = d.error(("parts", "plate"), "selects no nodes")
    assert (err.line, err.col, err.keypath) == (5, 3, ("parts", "plate"))
    assert "selects no nodes" in str(err) and "^" in err.excerpt
    err = d.error(("parts", "plate", "section", "thickness"), "too thin")
    assert (err.line, err.col) == (7, 43)


def test_first_error_is_the_most_relevant(tmp_path):
    # a misspelt required key: the unknown key is reported, not the missing one
    err = _raises(write(tmp_path, BASE.replace("section:", "sectoin:")))
    assert "unknown key 'sectoin' (did you mean 'section'?)" in err.message
    # several errors: the first one in the file
    err = _raises(write(tmp_path, BASE.replace("nu: 0.3", "nu: 2").replace("1.0}", "-1}")))
    assert err.line == 3 and "nu must be < 0.5" in err.message


def test_loading_compiles_no_kernel_and_does_not_import_pint():
    # the schema is built from the material laws' modules, which declare their kernels:
    # loading imports numba but compiles nothing, and pint only once a unit string is met
    code = ("import sys; from afpform.deck import load_deck; "
            f"load_deck({str(BAD.parent / 'deck_fixtures' / 'plain.yaml')!r}); "
            "from afpform.physics.materials import KERNELS; "
            "print(sum(len(k.signatures) for k in KERNELS), 'pint' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, check=True).stdout.split()
    assert out == ["0", "False"]
