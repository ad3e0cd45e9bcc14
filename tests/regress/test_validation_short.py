"""Snapshots of the short stamping variants (make regress): their histories against the
stored tests/reference/{hemisphere,double_sine}_short.h5. These coarse decks are chaotic
once their flanges snap, so the comparison stops at 80 ms of forming, and even before it
the figures move by a few % under rounding-level changes of the code (the summation order
of forces, one more kernel argument): a regression alarm, not a physical check. make test
runs the same decks against physical invariants (energy balance, the tool-supply law, the
taut-path draw-in, the positions on the tools: tests/verification/test_validation.py);
`make references` rewrites these references."""

from tests.helpers import run_deck
from tests.reference_results import check_reference
from tests.verification.test_validation import DS_SETTLE, SHORT_UNTIL, short_deck


def test_hemisphere_short_reference(tmp_path):
    """Within 2 % to 80 ms in past runs; after it the coarse flange snaps and the deck moved
    4-7 % under rounding-level changes of the code."""
    out = run_deck(short_deck("hemisphere", tmp_path), tmp_path / "hemi")
    check_reference(out, "hemisphere_short", ["energy/internal", "energy/external",
                                              "nodes/top_*/draw_in"],
                    {"energy/*": 0.05, "nodes/*/draw_in": {"abs": 2.0}}, until=SHORT_UNTIL)


def test_double_sine_short_reference(tmp_path):
    """The external work of this coarse deck moved 5.8 %, 5.9 % and 16.9 % under
    rounding-level changes of the code, all after 90 ms where its flanges snap: compared
    to 80 ms of the stroke (within 1.8 % there), the external work within 10 %."""
    out = run_deck(short_deck("double_sine", tmp_path), tmp_path / "ds")
    check_reference(out, "double_sine_short", ["energy/internal", "energy/external",
                                               "nodes/top_*/draw_in"],
                    {"energy/internal": 0.05, "energy/external": 0.10,
                     "nodes/*/draw_in": {"abs": 2.0}}, until=DS_SETTLE + SHORT_UNTIL)
