"""Shared fixtures of the test suite.

Layout: tests/unit (components against facts), tests/verification (against closed forms or
independently computed references), tests/cli (the command line and the deck input),
tests/regress (the long decks: `make regress`); the data folders bad_decks/, cli_decks/,
deck_fixtures/ and reference/ beside this file (tests.helpers names them). The deck texts
(STEEL_PLATE_DECK, afp_ply, ...), the loaders (write_text, load_text, build_text) and the
small laminate model (ply_stack) are plain functions in tests/helpers.py, importable at
module level where a constant or a parametrize list needs them; the fixtures here bind
them to a test's tmp_path."""

from __future__ import annotations

import os
from pathlib import Path

# Under pytest-xdist (make test: one worker per core) each worker runs its kernels on one
# thread: two workers on two cores with two threads each would make every parallel loop
# wait for a thread the other worker holds (a small model's step then takes a scheduler
# time slice). numba reads NUMBA_NUM_THREADS when it is imported, so this precedes every
# import of afpform; a test that needs more threads runs its own process with them.
if os.environ.get("PYTEST_XDIST_WORKER"):
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import pytest

from tests import helpers

REGRESS = Path(__file__).resolve().parent / "regress"


def pytest_sessionstart(session):
    """Under pytest-xdist over the whole suite (make test), compile the shared kernel
    specialisations once, two processes side by side, before the workers start
    (tests/warmup.py; a warm cache makes this a few seconds). AFPFORM_TEST_WARMUP=0 skips it.
    It runs before xdist starts its workers: xdist's own sessionstart is trylast."""
    config = session.config
    workers = getattr(config.option, "numprocesses", None) or 0
    if (os.environ.get("PYTEST_XDIST_WORKER") or workers < 2
            or os.environ.get("AFPFORM_TEST_WARMUP", "1") == "0"
            or [Path(a).resolve() for a in config.args] != [Path(__file__).resolve().parent]):
        return
    import subprocess
    import sys
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    root = Path(__file__).resolve().parents[1]
    procs = [subprocess.Popen([sys.executable, "-m", "tests.warmup", str(g)], cwd=root, env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
             for g in range(2)]
    for p in procs:
        p.wait()


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    """Every test under tests/regress is a regress test (deselected by make test's
    `-m 'not regress'` even where a file forgets the mark)."""
    for item in items:
        if REGRESS in Path(str(item.fspath)).resolve().parents:
            item.add_marker(pytest.mark.regress)


@pytest.fixture
def load_text(tmp_path):
    """load_text(text, overrides=(), name="deck.yaml") -> the Deck of text (in tmp_path)."""
    return lambda text, overrides=(), name="deck.yaml": helpers.load_text(tmp_path, text,
                                                                           overrides, name)
