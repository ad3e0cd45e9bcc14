"""The full stamping validation decks (decks/validation; make regress): the 2 mm, 4-ply
hemisphere and Double Sine, full and quarter, against the same independent references as
their short variants in tests/verification/test_validation.py (energy balance, the
tool-supply law, the taut-path draw-in, the centre fibre on the die's section) and their
stored reference histories."""

import h5py
import numpy as np
import pytest

from tests.helpers import run_deck as _run
from tests.reference_results import check_reference
from tests.verification.test_validation import (
    VAL,
    _series,
    assert_tools_supply,
    sine_path_position,
    taut_path_draw_in,
)


def _top_draw_in(f, axis: str) -> float:
    """Mean final draw-in of the top ply's edge-midpoint sets across `axis` (x or y): the
    two of the full deck, the one of a quarter deck."""
    names = [k for k in f["histories/nodes"] if k.startswith(f"top_{axis}")]
    return float(np.mean([_series(f, f"nodes/{k}/draw_in")[-1].mean() for k in names]))


@pytest.mark.regress
@pytest.mark.parametrize("name", ["hemisphere", "hemisphere_quarter"])
def test_full_hemisphere_deck(tmp_path, name):
    """The shipped decks (2 mm shells, 4 plies; make regress; on 2 threads the quarter about
    133 000 steps in 25-35 min, the full deck 148 987 steps in 114 min): the
    same checks as the short variant against the
    taut-path draw-in of the top ply (over a stack of four plies at the entry radius), and
    their stored reference histories."""
    out = _run(VAL / f"{name}.yaml", tmp_path / "hemi", threads=2)
    with h5py.File(out / "results.h5", "r") as f:
        assert f["summary"].attrs["status"] == "completed"
        assert f["summary"].attrs["energy_error"] < 0.01
        dx = _top_draw_in(f, "x")
    ref = taut_path_draw_in(63.5, 0.15, 10.0, 77.5, -10.0, 0.115, 0.115 + 3 * 0.23)
    assert dx == pytest.approx(ref, rel=0.10), (dx, ref)
    check_reference(out, f"{name}_full", ["energy/internal", "energy/external",
                                          "nodes/top_*/draw_in"],
                    {"energy/*": 0.05, "nodes/*/draw_in": {"abs": 2.0}})
    with h5py.File(out / "results.h5", "r") as f:        # last: the checks above report first
        assert_tools_supply(f)


@pytest.mark.regress
@pytest.mark.parametrize("name", ["double_sine", "double_sine_quarter"])
def test_full_double_sine_deck(tmp_path, name):
    """The shipped Double Sine decks (make regress): energy balance, the centre fibre of the
    top ply on the die's centre section in the punch zone (within 0.6 mm), and their stored
    reference histories."""
    import meshio
    out = _run(VAL / f"{name}.yaml", tmp_path / "ds", threads=2)
    with h5py.File(out / "results.h5", "r") as f:
        assert f["summary"].attrs["status"] == "completed"
        assert f["summary"].attrs["energy_error"] < 0.01
        last = f["frames"]["file"].asstr()[-1]
    m = meshio.read(out / last)
    pid, conn = m.cell_data["part_id"][0], m.cells[0].data
    top = np.unique(conn[pid == 3])
    X = m.points[top] - m.point_data["displacement"][top]
    line = np.flatnonzero((np.abs(X[:, 1]) < 0.5) & (X[:, 0] >= 0) & (X[:, 0] < 106))
    assert len(line) >= 20
    for i in line:
        assert m.points[top[i], 0] == pytest.approx(
            sine_path_position(159.59, 12.7, X[i, 0]), abs=0.6)
    check_reference(out, f"{name}_full", ["energy/internal", "energy/external",
                                          "nodes/top_*/draw_in"],
                    {"energy/*": 0.05, "nodes/*/draw_in": {"abs": 2.0}})
    # last, so the checks above report first: with the closest facet the 2 mm quarter's
    # closing (213-220 ms) broke it, its ply pairs dissipating 0.1-0.3 J against a supply of
    # 0.14 J (docs/validation.md, "What the tools supply"); with smooth_max (6b1c2b0) used -
    # supplied stays <= 0 to the end
    with h5py.File(out / "results.h5", "r") as f:
        assert_tools_supply(f)
