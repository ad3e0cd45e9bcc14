"""The deck limits of docs/deck-format.md, "Limits": finite numbers, parser bounds, the
memory estimate, the initial-step guard; as the command line meets them (exit 2, one
message, no traceback, quickly)."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from afpform.cli import main
from afpform.deck import load_deck, yaml_marks
from afpform.errors import DeckError, SolverError
from afpform.model.memory import estimate_deck, machine_memory
from afpform.solver.setup import build_model
from tests.helpers import ROOT, STEEL_HEAD

EXAMPLE = ROOT / "decks" / "examples" / "cantilever_plate.yaml"


def afpform(*args, cwd=None) -> tuple[subprocess.CompletedProcess, float]:
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    t0 = time.monotonic()
    r = subprocess.run([sys.executable, "-m", "afpform.cli", *map(str, args)],
                       capture_output=True, text=True, env=env, cwd=cwd, timeout=60)
    return r, time.monotonic() - t0


def nested_title_deck(tmp_path: Path) -> Path:
    p = tmp_path / "nested.yaml"
    p.write_text("afpform: 1\ntitle: " + "[" * 5000 + "\ncontrol: {end_time: 1}\n")
    return p


# the rows of the issue: (arguments after the deck, message)
ROWS = {
    "huge_mesh": (["--set", "parts.plate.mesh.plate.elements=[200000,200000]"],
                  "error at parts.plate.mesh.plate.elements: the model would need about "),
    "nan_density": (["--set", "materials.steel.density=.nan"],
                    "error at materials.steel.density: expected a finite number, found nan"),
    "inf_modulus": (["--set", "materials.steel.E=.inf"],
                    "error at materials.steel.E: expected a finite number, found inf"),
}


@pytest.mark.parametrize("command", ["check", "run"])
@pytest.mark.parametrize("row", list(ROWS) + ["nested_title"])
def test_issue_rows_exit_2_quickly(row, command, tmp_path):
    if row == "nested_title":
        deck, extra = nested_title_deck(tmp_path), []
        msg = "nested.yaml:2:57: error at title[0]"
    else:
        deck, (extra, msg) = EXAMPLE, ROWS[row]
    args = [command, deck, *extra]
    if command == "run":
        args += ["--out", tmp_path / "out", "--no-progress"]
    r, dt = afpform(*args, cwd=tmp_path)
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "Traceback" not in r.stderr + r.stdout
    first = r.stderr.splitlines()[0]
    assert msg in first, r.stderr
    if row == "huge_mesh":
        assert f"this machine has {machine_memory() / 2 ** 30:.3g} GiB" in first, first
    if row == "nested_title":
        assert "nesting too deep: more than 50 levels" in first
    assert dt < 5.0, f"{dt:.1f} s"
    assert not (tmp_path / "out" / "results.h5").exists()


def test_check_prints_the_memory_estimate():
    res = CliRunner().invoke(main, ["check", str(EXAMPLE)])
    assert res.exit_code == 0, res.output
    line = next(ln for ln in res.output.splitlines() if ln.startswith("memory estimate"))
    assert line.startswith("memory estimate about ") and "this machine has" in line, line


def test_memory_estimate_grows_with_the_mesh_and_outputs():
    """The estimate is of the model's size: 4 x the shells about 4 x the memory, and
    finer history output adds its time list."""
    def total(*sets):
        return estimate_deck(load_deck(EXAMPLE, list(sets))).total
    a = total("parts.plate.mesh.plate.elements=[400,40]")
    b = total("parts.plate.mesh.plate.elements=[800,80]")
    assert 3.5 < b / a < 4.2
    assert total("output.histories.every=1e-7") > total() + 8 * 4e8 * 0.99


def test_max_memory_refuses_and_accepts(tmp_path):
    bigger = "parts.plate.mesh.plate.elements=[200,100]"
    with pytest.raises(DeckError, match=r"control.max_memory is 10 MiB") as info:
        build_model(load_deck(EXAMPLE, [bigger, 'control.max_memory="10 MiB"']))
    assert info.value.keypath == ("parts", "plate", "mesh", "plate", "elements")
    m = build_model(load_deck(EXAMPLE, [bigger, "control.max_memory=1"]))   # 1 GiB
    assert m.n_elems == 20000


def test_memory_of_a_mesh_file_is_counted_once_read(tmp_path):
    """A mesh file is counted with its real size before the shells are assembled."""
    n = 120
    pts = [(i, j, 0.0) for j in range(n + 1) for i in range(n + 1)]
    quads = [(j * (n + 1) + i, j * (n + 1) + i + 1, (j + 1) * (n + 1) + i + 1,
              (j + 1) * (n + 1) + i) for j in range(n) for i in range(n)]
    obj = tmp_path / "sheet.obj"
    obj.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in pts)
                   + "".join("f " + " ".join(str(k + 1) for k in q) + "\n" for q in quads))
    deck = tmp_path / "d.yaml"
    deck.write_text(f"""{STEEL_HEAD}parts:
  sheet:
    mesh: {{file: {{path: {obj.name}}}}}
    section: {{material: steel, thickness: 1.0}}
control: {{end_time: 1, max_memory: "10 MiB"}}
""")
    with pytest.raises(DeckError, match=r"1\.44e\+04 shells, 1\.46e\+04 nodes of part sheet"):
        build_model(load_deck(deck))
    assert build_model(load_deck(deck, ["control.max_memory=null"])).n_elems == n * n


def test_mesh_file_with_a_nan_coordinate(tmp_path):
    obj = tmp_path / "bad.obj"
    obj.write_text("v 0 0 0\nv 1 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3 4\n")
    deck = tmp_path / "d.yaml"
    deck.write_text(f"""{STEEL_HEAD}parts:
  sheet:
    mesh: {{file: {{path: {obj.name}}}}}
    section: {{material: steel, thickness: 1.0}}
control: {{end_time: 1}}
""")
    with pytest.raises(DeckError, match=r"node 3 has coordinates \[1.0, nan, 0.0\]: expected "
                                        r"finite numbers") as info:
        build_model(load_deck(deck))
    assert info.value.keypath == ("parts", "sheet", "mesh")


@pytest.mark.parametrize("override, message", [
    ("control.end_time=.inf", "control.end_time: expected a finite number, found inf"),
    ("loads.point.0.force.2=-.inf", "loads.point[0].force[2]: expected a finite number, "
                                    "found -inf"),
    ("curves.ramp.y.1=.nan", "curves.ramp.y[1]: expected a finite number, found nan"),
    ('materials.steel.E="1e308 TPa"', "materials.steel.E: '1e308 TPa' is not a finite value"),
    ("curves.ramp={x: [0, 1e300], y: [0, 1], x_scale: 1e10}",
     "curves.ramp.x[1]: expected a finite number, found inf"),
])
def test_non_finite_numbers_are_deck_errors(override, message):
    with pytest.raises(DeckError) as info:
        load_deck(EXAMPLE, [override])
    assert message in str(info.value), str(info.value)


def test_parser_limits(tmp_path, monkeypatch):
    deep = "title: " + "{a: " * 60 + "1" + "}" * 60
    with pytest.raises(DeckError, match="nesting too deep") as info:
        yaml_marks.parse_yaml(deep, "d.yaml")
    # the root mapping is level 1, the k-th "{" level k + 1: the 50th is one too many
    assert (info.value.line, info.value.col) == (1, 8 + 4 * 49)
    assert info.value.keypath[:3] == ("title", "a", "a")
    # an alias nested below an alias: deep only after expansion
    inner = "[" * 30 + "1" + "]" * 30
    with pytest.raises(DeckError, match=r"nesting too deep: .*\(after alias expansion\)"):
        yaml_marks.parse_yaml(f"a: &x {inner}\nb: " + "[" * 25 + "*x" + "]" * 25, "d.yaml")
    with pytest.raises(DeckError, match="document too large: 1,048,577 characters"):
        yaml_marks.parse_yaml("#" * (1 << 20) + "\n", "d.yaml")
    monkeypatch.setattr(yaml_marks, "MAX_NODES", 1000)
    with pytest.raises(DeckError, match="document too large: more than 1,000 values") as info:
        yaml_marks.parse_yaml("x: [" + ", ".join(["1"] * 2000) + "]", "d.yaml")
    assert info.value.line == 1 and info.value.col > 1000
    # --set values meet the same limits
    with pytest.raises(DeckError, match="nesting too deep"):
        load_deck(EXAMPLE, ["title=" + "[" * 100])


def test_long_source_lines_are_cut_in_excerpts():
    ex = yaml_marks.make_excerpt("x: " + "a" * 3000 + "!" + "b" * 3000, 1, 3004)
    src, caret = ex.splitlines()
    assert len(src) < 130 and src.index("!") == caret.index("^")


def test_initial_step_guard():
    with pytest.raises(DeckError, match=r"the fixed time step 1e-15 is below end_time / 1e\+10"):
        build_model(load_deck(EXAMPLE, ["control.dt_fixed=1e-15"]))
    with pytest.raises(DeckError, match=r"initial stable time step is 3.11e-151, below end_time "
                                        r"/ 1e\+10 = 4e-09 .*density 1e-300"):
        build_model(load_deck(EXAMPLE, ["materials.steel.density=1e-300"]))
    # a deck's own floor, and one that lets a step of 1e-6 ms through
    with pytest.raises(DeckError, match="below control.dt_floor = 0.001"):
        build_model(load_deck(EXAMPLE, ["control.dt_floor=1e-3"]))
    assert build_model(load_deck(EXAMPLE, ["control.dt_floor=1e-6"])).n_elems == 40


def test_integrator_refuses_a_nan_step():
    """A model built around the deck layer (with a NaN density) stops before the first
    step instead of stepping with a NaN step."""
    from afpform.solver.integrator import Integrator
    m = build_model(load_deck(EXAMPLE))
    m.dt_elem0 = m.dt_elem0.copy()
    m.dt_elem0[7] = np.nan
    with pytest.raises(SolverError, match=r"initial stable time step is nan .*element 7 of "
                                          r"part plate"):
        Integrator(m)
