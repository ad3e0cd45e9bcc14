"""The shipped 36-ply flange decks (decks/flange; make regress): the checks of their short
variants in tests/verification/test_flange.py (check_flange_run) and the stored reference
histories."""

import pytest
import yaml

from tests.reference_results import check_reference
from tests.verification.test_flange import FLANGE, PSI, _run, check_flange_run


@pytest.mark.regress
@pytest.mark.parametrize("name", ["z_flange", "l_flange"])
def test_full_flange_deck(tmp_path, name):
    """The shipped 36-ply decks (make regress; on two threads about 5 min for the L, 10 for
    the Z): the checks of check_flange_run and the stored reference histories."""
    deck_path = FLANGE / f"{name}.yaml"
    deck = yaml.safe_load(deck_path.read_text())
    out = _run(deck_path, tmp_path / name, threads=2)
    check_flange_run(out, deck, 36, set_pressure=2.5 * PSI, on_tool=False,
                     bridge=1.5 if name == "z_flange" else 1.0)
    check_reference(out, f"{name}_full", ["fluid/bladder/pressure", "fluid/bladder/volume",
                                          "energy/internal"], {"energy/*": 0.05})
