"""The registries of material laws and tool surfaces: one declaration each, read by the deck
schema, the model build, `afpform drape` and the docs; a new law is its own module plus one
name in the registry (shown by adding a test-only law to a copy of the package)."""
import inspect
import re
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path
from types import SimpleNamespace

import pytest

from afpform.model.surfaces import ARG_NAMES, SURFACES
from afpform.physics import materials

ROOT = Path(__file__).resolve().parents[2]
DECK_FORMAT = ROOT / "docs" / "deck-format.md"


def test_the_docs_table_of_material_types_is_the_registry():
    text = DECK_FORMAT.read_text()
    assert materials.docs_table() in text, (
        "docs/deck-format.md's table of material types differs from the registry; print the "
        "new one with: python -c 'from afpform.physics.materials import docs_table; "
        "print(docs_table())'")
    # and every type of the registry is in the schema's enum
    from afpform.deck.schema import build_schema
    card = build_schema()["properties"]["materials"]["additionalProperties"]
    assert card["properties"]["type"]["enum"] == list(materials.LAWS)


def test_a_type_declared_twice_is_refused():
    law = materials.LAWS["elastic"]
    twice = [SimpleNamespace(LAWS=(law,)), SimpleNamespace(LAWS=(law,))]
    with pytest.raises(ValueError, match="'elastic' is declared twice"):
        materials._registry(twice)
    # two types of one kernel share its id, the next kernel gets the next
    laws, kernels = materials._registry([SimpleNamespace(LAWS=(law, materials.LAWS["orthotropic"])),
                                         SimpleNamespace(LAWS=(materials.LAWS["afp_ud"],))])
    assert [v.law_id for v in laws.values()] == [0, 0, 1] and len(kernels) == 2


@pytest.mark.parametrize("kind", list(SURFACES))
def test_a_surface_kinds_deck_keys_are_its_generators_parameters(kind):
    decl = SURFACES[kind]
    params = inspect.signature(decl.generator).parameters
    assert {ARG_NAMES.get(k, k) for k in decl.keys()} == set(params)
    # a required key is a parameter without a default, and back
    assert {ARG_NAMES.get(k, k) for k in decl.required()} == {
        n for n, p in params.items() if p.default is inspect.Parameter.empty}


def test_the_docs_and_drape_know_every_surface_kind():
    from afpform.drape.surfaces import surface_kinds, surface_params
    rows = re.findall(r"^\| `(\w+)` \| .* \| .* \|$", DECK_FORMAT.read_text().split(
        "**Normals convention**", 1)[1].split("\n\n", 2)[1], re.M)
    assert rows == list(SURFACES)
    assert set(SURFACES) <= set(surface_kinds())
    assert surface_params("die") == set(SURFACES["die"].keys()) | {"triangulated"}


# A test-only law: an isotropic membrane linear in the engineering strain F_sym - I (not
# objective; a law for this test, no deck uses it). Its module is all it needs.
TEST_LAW = '''
"""Test-only law: N = t0 Q (F_sym - I), isotropic plane-stress Q, no history."""
import numpy as np

from ...deck.schema_builders import obj, quantity
from ..jit import kernel
from .law import Law
from .slots import CWAVE, EHG, G13, G23, NPROP, RHO, RUPT

Q11, Q12 = 12, 13


def pack(card, ctx):
    E, nu = float(card["E"]), float(card["nu"])
    row = np.zeros(NPROP)
    row[RHO] = float(card["density"])
    row[Q11] = E / (1.0 - nu * nu)
    row[Q12] = nu * row[Q11]
    row[CWAVE] = row[EHG] = row[Q11]
    row[G13] = row[G23] = 0.5 * E / (1.0 + nu)
    row[RUPT] = np.inf
    return row


@kernel
def linear_membrane(props, cx, cy, coff, F11, F12, F21, F22, ca, sa, t0, hist, dt):
    e11, e22, e12 = F11 - 1.0, F22 - 1.0, 0.5 * (F12 + F21)
    q11, q12 = props[Q11], props[Q12]
    return (t0 * (q11 * e11 + q12 * e22), t0 * (q12 * e11 + q11 * e22),
            t0 * (q11 - q12) * e12, t0, 1.0)


def schema():
    return obj("Test-only linear membrane.",
               {"density": quantity("density", "Mass density (> 0).", exclusiveMinimum=0),
                "E": quantity("stress", "Young's modulus (> 0).", exclusiveMinimum=0),
                "nu": quantity("dimensionless", "Poisson's ratio.", default=0.25)},
               required=["density", "E"])


LAWS = (Law("linear_membrane", linear_membrane, pack, schema, "test-only linear membrane"),)
'''

CHECK = '''
import numpy as np
from afpform.deck import load_deck
from afpform.errors import DeckError
from afpform.physics.materials import LAWS, PackContext, docs_table, membrane_resultant
deck = load_deck("deck.yaml")
card = deck.data["materials"]["film"]
law = LAWS[card["type"]]
row = law.pack(card, PackContext())
z = np.zeros(1)
N = membrane_resultant(law.law_id, row, z, z, np.zeros(1, np.int64), 1.02, 0.0, 0.0, 0.99,
                       1.0, 0.0, 0.5, z, 0.0)
print(law.law_id, card["nu"], *N[:3])
print("linear_membrane" in docs_table())
try:
    load_deck("bad.yaml")
except DeckError as exc:
    print(exc.line, exc.message)
'''

DECK = '''afpform: 1
materials:
  film: {type: linear_membrane, density: 1.0e-6, E: 2.0}
parts:
  film_strip:
    mesh: {plate: {size: [12, 4], elements: [3, 1]}}
    section: {material: film, thickness: 0.5}
control: {end_time: 1.0}
'''


def test_a_new_law_is_its_module_and_one_registry_name(tmp_path):
    pkg = tmp_path / "afpform"
    shutil.copytree(ROOT / "afpform", pkg, ignore=shutil.ignore_patterns("__pycache__"))
    (pkg / "physics" / "materials" / "linear_membrane.py").write_text(TEST_LAW)
    init = pkg / "physics" / "materials" / "__init__.py"
    old = '("elastic", "afp_ud", "neo_hookean")'
    assert init.read_text().count(old) == 1
    init.write_text(init.read_text().replace(old, old[:-1] + ', "linear_membrane")'))
    (tmp_path / "deck.yaml").write_text(DECK)
    (tmp_path / "bad.yaml").write_text(DECK.replace("E: 2.0}", "E: 2.0, G: 1}"))
    env = {"PATH": "/usr/bin:/bin", "PYTHONPATH": str(tmp_path),
           "NUMBA_CACHE_DIR": str(tmp_path / "cache"), "HOME": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", textwrap.dedent(CHECK)], capture_output=True,
                         text=True, cwd=tmp_path, env=env, timeout=600)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    law_id, nu, n11, n22, n12 = lines[0].split()
    # the next id after the three built-in kernels; the default nu filled by the schema
    assert (int(law_id), float(nu)) == (3, 0.25)
    q11 = 2.0 / (1.0 - 0.25 ** 2)
    expected = (0.5 * (q11 * 0.02 - 0.25 * q11 * 0.01), 0.5 * (0.25 * q11 * 0.02 - q11 * 0.01), 0.0)
    assert [float(v) for v in (n11, n22, n12)] == pytest.approx(expected, rel=1e-12)
    assert lines[1] == "True"
    assert lines[2].startswith("3 ") and "'G'" in lines[2]


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path, modules: set | None = None) -> set[str]:
    """The afpform modules a source file imports, inside functions too (`from a import b`:
    a.b when that is a module, else a). A package's __init__ counts with its module-level
    imports only: its functions are lazy accessors that run after it is imported."""
    import ast
    name = _module_name(path)
    pkg = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    tree = ast.parse(path.read_text())
    nodes = tree.body if path.name == "__init__.py" else ast.walk(tree)
    out = set()
    for node in nodes:
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = ".".join(pkg[:len(pkg) - node.level + 1])
                mod = f"{base}.{node.module}" if node.module else base
            else:
                mod = node.module or ""
            if mod.startswith("afpform"):
                out |= {f"{mod}.{a.name}" if modules and f"{mod}.{a.name}" in modules else mod
                        for a in node.names}
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("afpform")}
    return out


def test_no_import_cycle():
    # the module graph of afpform, function-level imports included, with the packages that
    # an import runs first (importing a.b.c imports a.b) and the law modules that the
    # registry imports by name: no module may reach itself
    paths = {_module_name(p): p for p in sorted((ROOT / "afpform").rglob("*.py"))}
    graph = {}
    for name, path in paths.items():
        targets = set()
        for t in _imports(path, set(paths)):
            parts = t.split(".")
            targets |= {".".join(parts[:k]) for k in range(2, len(parts) + 1)}
        graph[name] = {t for t in targets if t in paths and t != name
                       and not name.startswith(t + ".")}
    graph["afpform.physics.materials"] |= {m.__name__ for m in materials.LAW_MODULES}
    cycles, state = [], {}

    def visit(v, stack):
        state[v] = "open"
        for w in sorted(graph[v]):
            if state.get(w) == "open":
                cycles.append(stack[stack.index(w):] + [w])
            elif w not in state:
                visit(w, stack + [w])
        state[v] = "done"

    for v in sorted(graph):
        if v not in state:
            visit(v, [v])
    assert not cycles, "import cycles: " + "; ".join(" -> ".join(c) for c in cycles[:5])


def test_the_model_layer_is_assembly_only():
    # model/ imports nothing of solver/ (not even inside a function): the kernel-run setup
    # of a build (initial penetrations) is solver.setup's, and the state is solver.state's
    for path in sorted((ROOT / "afpform" / "model").glob("*.py")):
        bad = {m for m in _imports(path) if m.startswith("afpform.solver")}
        assert not bad, f"{path.name} imports {sorted(bad)}"
    # and the deck layer nothing of the solver or the output
    for path in sorted((ROOT / "afpform" / "deck").glob("*.py")):
        bad = {m for m in _imports(path) if m.startswith(("afpform.solver", "afpform.output"))}
        assert not bad, f"{path.name} imports {sorted(bad)}"
