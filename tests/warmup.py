"""Compile the kernel specialisations most of the suite shares, once, before the test workers
start (tests/conftest.py, under pytest-xdist).

Each worker of `make test` compiles what its tests need on first use and stores it in the
kernel cache. With an empty cache the workers would compile the same specialisations of the
step kernel side by side (numba has no lock between processes), so the cost of the shared
ones would be paid twice. Here two processes (one per core) run short versions of shipped decks,
each group touching its own features (the plain shells and the tool contact in one, the ply
contact in the other), and the workers then load the compiled code from the cache.
Correctness never depends on this: a kernel missing from the cache is compiled where needed.

    python -m tests.warmup GROUP      (GROUP 0 or 1; the conftest runs both side by side)
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# (deck, overrides): a few steps of each, the features in the comment
GROUPS = (
    (("decks/examples/cantilever_plate.yaml", ["control.end_time=0.05"]),        # shells
     ("decks/examples/friction_sled.yaml", ["control.end_time=0.5"]),            # tools, tool contact
     ("decks/characterization/picture_frame.yaml", ["control.end_time=0.05"]),   # tools, ties
     ("decks/examples/balloon_inflation.yaml", ["control.end_time=0.05"]),       # fluid cells
     ("tests/deck_fixtures/square_membrane.yaml", ["control.end_time=0.05"])),   # tools, fluid
    (("decks/examples/tack_peel.yaml", ["control.end_time=0.05"]),               # ply contact
     ("decks/validation/hemisphere_quarter.yaml", ["control.end_time=0.05"]),    # tools, both contacts
     ("decks/flange/l_flange.yaml", ["control.end_time=0.05"])),                 # and fluid cells
)


def main(group: int) -> int:
    sys.path.insert(0, str(ROOT))
    from afpform.deck import load_deck
    from afpform.solver.run import run_deck
    failed = 0
    for deck, sets in GROUPS[group]:
        # a few steps: the energy balance is not yet meaningful
        sets = [*sets, "control.energy_error_limit=1e6"]
        with tempfile.TemporaryDirectory() as out:
            try:
                run_deck(load_deck(ROOT / deck, overrides=sets), out, threads=1, progress=False)
            except Exception as exc:         # the tests themselves report what is wrong
                print(f"warm-up {deck}: {exc}", file=sys.stderr)
                failed += 1
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main(int(sys.argv[1])))
