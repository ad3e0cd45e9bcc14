"""Deck fuzzing at full size (make regress): the mutations of tests/cli/test_deck_fuzz.py
on every shipped deck, the big ones included."""

import pytest

from tests.cli.test_deck_fuzz import ALL, fuzz


@pytest.mark.regress
@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_fuzz_check_all_decks(tmp_path, seed):
    """500 seeded mutations of every shipped deck per seed (make regress)."""
    failures, codes = fuzz(ALL, 500, seed=seed, tmp_path=tmp_path)
    assert not failures, f"{len(failures)} of 500 mutations failed:\n\n" + "\n\n".join(
        failures[:5])
