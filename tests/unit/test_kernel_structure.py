"""The step kernel's structure: typed bundles, absent features compiled out, few arguments."""

import ast

from afpform.deck import load_deck
from afpform.model.build import build_model
from afpform.solver import kernels as K
from afpform.solver.bundles import step_bundles
from afpform.solver.integrator import Integrator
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


def test_the_step_kernel_and_its_drivers_take_at_most_15_arguments():
    found = {}
    for p in (ROOT / "afpform").rglob("*.py"):
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, ast.FunctionDef) and node.name in DRIVERS:
                found[node.name] = len(node.args.args)
    assert set(found) == DRIVERS
    assert max(found.values()) <= 15, found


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
