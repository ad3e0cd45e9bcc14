"""Shared fixtures of the test suite.

Layout: tests/unit (components against facts), tests/verification (against closed forms or
independently computed references), tests/cli (the command line and the deck input),
tests/regress (the long decks: `make regress`); the data folders bad_decks/, cli_decks/,
deck_fixtures/ and reference/ beside this file (tests.helpers names them). The deck texts
and loaders are plain functions in tests/helpers.py (importable at module level, where a
parametrize list needs them); the fixtures here bind them to a test's tmp_path."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests import helpers

REGRESS = Path(__file__).resolve().parent / "regress"


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    """Every test under tests/regress is a regress test (deselected by make test's
    `-m 'not regress'` even where a file forgets the mark)."""
    for item in items:
        if REGRESS in Path(str(item.fspath)).resolve().parents:
            item.add_marker(pytest.mark.regress)


@pytest.fixture
def write_deck(tmp_path):
    """write_deck(text, name="deck.yaml") -> the path of text written in tmp_path."""
    return lambda text, name="deck.yaml": helpers.write_text(tmp_path, text, name)


@pytest.fixture
def load_text(tmp_path):
    """load_text(text, overrides=(), name="deck.yaml") -> the Deck of text (in tmp_path)."""
    return lambda text, overrides=(), name="deck.yaml": helpers.load_text(tmp_path, text,
                                                                           overrides, name)


@pytest.fixture
def build_text(tmp_path):
    """build_text(text, overrides=(), name="deck.yaml") -> the Model of the deck text."""
    return lambda text, overrides=(), name="deck.yaml": helpers.build_text(tmp_path, text,
                                                                            overrides, name)


@pytest.fixture
def steel_plate_deck():
    """The steel plate deck text (100 x 10 mm, 20 x 2 shells, 1 mm thick, 10 ms)."""
    return helpers.STEEL_PLATE_DECK
