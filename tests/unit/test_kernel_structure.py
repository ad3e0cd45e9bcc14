"""The kernels' structure: typed bundles, absent features compiled out, few arguments, the
contact laws written once."""

import ast

from afpform.deck import load_deck
from afpform.solver import kernels as K
from afpform.solver.bundles import step_bundles
from afpform.solver.integrator import Integrator
from afpform.solver.setup import build_model
from tests.helpers import ROOT

OPTIONAL = ("tools", "ties", "tc", "pc", "fluid", "sms", "nl", "fb")
# the step kernel and the drivers it calls with bundles
DRIVERS = {"advance", "shell_forces", "_chunk_forces", "contact_forces", "shell_contact_forces",
           "apply_constraints", "apply_ties", "selective_mass_update", "update_cells",
           "gather_and_update_velocity", "update_positions_and_work", "free_tools",
           "position_tools"}


def test_a_plate_without_contact_compiles_the_step_without_the_features_it_does_not_use():
    """The cantilever plate has no tools, contact, fluid cells, selective mass or non-local
    shear: its bundles are None and the step kernel it runs is typed with NoneType there
    (numba prunes `if bundle is not None` before typing, so that code is never compiled)."""
    deck = load_deck(ROOT / "decks" / "examples" / "cantilever_plate.yaml",
                     ["control.end_time=0.01"])
    model = build_model(deck)
    b = step_bundles(model, Integrator(model).state)
    assert all(getattr(b, name) is None for name in OPTIONAL)
    it = Integrator(model)
    it.advance(0.01)
    sigs = [s for s in K.advance.signatures
            if all(str(t) == "none" for t in s[2 + len(b) - len(OPTIONAL):])]
    assert sigs, K.advance.signatures


def _kernels():
    """(module path, function node) of every @kernel function of the package."""
    for p in (ROOT / "afpform").rglob("*.py"):
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, ast.FunctionDef) and any(
                    (isinstance(d, ast.Call) and getattr(d.func, "id", "") == "kernel")
                    or getattr(d, "id", "") == "kernel" for d in node.decorator_list):
                yield p.relative_to(ROOT / "afpform").as_posix(), node


def test_every_kernel_takes_at_most_15_arguments():
    found = {(p, f.name): len(f.args.args) for p, f in _kernels()}
    assert {name for _, name in found} >= DRIVERS
    assert len(found) > 80
    over = {k: n for k, n in found.items() if n > 15}
    assert not over, over


def test_the_contact_laws_the_facet_normal_and_the_grid_scan_are_written_once():
    """Tool and ply contact share one normal law, one friction law, one facet normal and one
    scan of the grid's 27 cells (physics/contact): each is defined once, and no other
    contact or solver kernel writes out the damping 2 zeta sqrt(k m), a facet normal or
    the triple loop over the neighbour cells."""
    defs = {}
    for p, f in _kernels():
        defs.setdefault(f.name, []).append(p)
    assert defs["normal_force"] == ["physics/contact/laws.py"]
    assert defs["damping_rate"] == ["physics/contact/laws.py"]
    assert defs["penalty_spring"] == ["physics/contact/laws.py"]
    assert defs["friction_update"] == ["physics/contact/laws.py"]
    assert defs["unit_normal"] == ["physics/contact/geometry.py"]
    assert defs["neighbour_bucket"] == ["physics/contact/grid.py"]
    for p in (ROOT / "afpform").rglob("*.py"):
        text = p.read_text()
        rel = p.relative_to(ROOT / "afpform").as_posix()
        if rel != "physics/contact/laws.py":
            assert "np.sqrt(k * m" not in text, rel
        assert "for dk in range(-1, 2)" not in text, rel
        if rel != "physics/contact/geometry.py" and rel.startswith(
                ("physics/contact/", "physics/rigid_tools", "solver/")):
            # (the shells' element normal, d13 x d24 of a quad, is another quantity)
            assert "nn = np.sqrt(nx * nx + ny * ny + nz * nz)" not in text, rel


def test_kernel_cache_folder_follows_numba_cache_dir_and_the_jitted_sources(monkeypatch,
                                                                           tmp_path):
    """The cache lives under $NUMBA_CACHE_DIR (else the user cache), one folder per version
    and hash of the jitted modules: kernels and their constants in, the run driver out."""
    from afpform.physics import jit
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    d = jit.kernel_cache_dir()
    assert d.parent == tmp_path and d.name.startswith("afpform-")
    names = {p.relative_to(ROOT / "afpform").as_posix() for p in jit.jitted_sources()}
    assert {"physics/shell_bt.py", "physics/bundles.py", "physics/materials/slots.py",
            "solver/kernels.py", "solver/clock.py"} <= names
    assert not names & {"solver/run.py", "solver/integrator.py", "solver/bundles.py"}
    monkeypatch.delenv("NUMBA_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert jit.kernel_cache_dir().parent == tmp_path / "xdg" / "afpform"
