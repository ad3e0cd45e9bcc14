"""Fuzzing of the deck path: seeded mutations of the shipped decks through ``afpform check``.

Each mutation changes one place of a shipped deck (its includes merged in, its paths made
absolute, so that it can be written anywhere): a value replaced by NaN, a negative number,
zero, a huge number, a string or a list, or a key deleted or duplicated. ``afpform check``
(the click command in-process: the loader, the model builder and the CLI's error handling
to exit 2) must then end with exit 0 or 2, by sys.exit and never by an exception (a
traceback), within a time limit. ``make test`` runs 200 mutations of the small decks;
``make regress`` 2000 of every shipped deck.
"""

from __future__ import annotations

import math
import random
import re
import signal
import time
import traceback
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner

from afpform.cli import main
from afpform.deck.loader import _Loader
from tests.helpers import ROOT

DECKS = ROOT / "decks"
#: the shipped decks with models of at most a few thousand shells (make test)
SMALL = sorted(DECKS.glob("examples/*.yaml")) + [
    DECKS / "characterization" / f"{n}.yaml"
    for n in ("bending_0", "bending_90", "friction", "picture_frame",
              "picture_frame_calibrated", "picture_frame_wrinkles", "tensile")]
#: and the big ones (make regress)
ALL = SMALL + sorted(DECKS.glob("validation/*_quarter.yaml")) + [
    DECKS / "validation" / "hemisphere.yaml", DECKS / "validation" / "double_sine.yaml",
    DECKS / "flange" / "l_flange.yaml", DECKS / "flange" / "z_flange.yaml"]

#: seconds one check may take: the slowest small deck checks in well under 1 s; a big deck
#: in 2-5 s, but a valid mutation can make its ply contact search slow (plies 1e9 mm long:
#: every facet in one search cell, 45 s), which is no hang
TIME_LIMIT_S = 20
TIME_LIMIT_BIG_S = 120
OPS = ("nan", "negative", "zero", "huge", "string", "list", "delete", "duplicate")
HUGE = (1e30, 1e300, 10 ** 20, 1.0e9)
STRINGS = ("abc", "", "1 furlong", "-1 mm", "nan GPa", "1e400 GPa")
PATH_KEYS = ("csv", "path")


def merged_deck(path: Path) -> dict:
    """The deck's data with its includes merged (as the loader merges them) and every file
    path absolute (relative to the file that gave it)."""
    ld = _Loader(path.resolve())
    data, ld.marks = ld.load_file(ld.path, (), None, ())

    def fix(v, kp):
        if isinstance(v, dict):
            for k, x in v.items():
                if k in PATH_KEYS and isinstance(x, str):
                    v[k] = str((ld.base_dir(kp + (k,)) / x).resolve())
                else:
                    fix(x, kp + (k,))
        elif isinstance(v, list):
            for i, x in enumerate(v):
                fix(x, kp + (i,))
    fix(data, ())
    return data


def _places(v, kp=()):
    """Key paths of every value below the root."""
    if isinstance(v, dict):
        for k, x in v.items():
            yield kp + (k,)
            yield from _places(x, kp + (k,))
    elif isinstance(v, list):
        for i, x in enumerate(v):
            yield kp + (i,)
            yield from _places(x, kp + (i,))


def _get(data, kp):
    for k in kp:
        data = data[k]
    return data


def mutate(data: dict, rng: random.Random) -> tuple[str, str]:
    """(YAML text of one mutation of data, what it did). data is changed in place."""
    places = list(_places(data))
    kp = rng.choice(places)
    op = rng.choice(OPS)
    parent, key = _get(data, kp[:-1]), kp[-1]
    old = parent[key]
    what = f"{op} at {'.'.join(map(str, kp))} (was {str(old)[:40]!r})"
    if op == "delete":
        del parent[key]
    elif op != "duplicate":
        if op == "nan":
            new = rng.choice([math.nan, math.inf, -math.inf])
        elif op == "negative":
            new = -old if isinstance(old, (int, float)) and not isinstance(old, bool) and old \
                else -1
        elif op == "zero":
            new = rng.choice([0, 0.0])
        elif op == "huge":
            new = rng.choice(HUGE)
        elif op == "string":
            new = rng.choice(STRINGS)
        else:
            new = rng.choice([[1, 2], [], [old, old], [[0, 1]]])
        parent[key] = new
        what += f" -> {new!r}"
    text = yaml.safe_dump(data, sort_keys=False, default_flow_style=False, width=10 ** 6)
    if op == "duplicate":
        text = _duplicate_a_key(text, rng)
    return text, what


def _duplicate_a_key(text: str, rng: random.Random) -> str:
    """The text with one mapping entry (a 'key:' line and its indented block) repeated."""
    lines = text.splitlines()
    keys = [i for i, ln in enumerate(lines) if re.match(r"^\s*[A-Za-z_][\w-]*:", ln)]
    i = rng.choice(keys)
    indent = len(lines[i]) - len(lines[i].lstrip())
    opens = lines[i].rstrip().endswith(":")   # its value is the block below
    j = i + 1
    while j < len(lines):
        ind = len(lines[j]) - len(lines[j].lstrip())
        # the block: deeper lines, and the items of a list value (safe_dump writes them
        # at the key's own indentation)
        if ind > indent or (opens and ind == indent and lines[j].lstrip().startswith("- ")):
            j += 1
        else:
            break
    return "\n".join(lines[:j] + lines[i:j] + lines[j:]) + "\n"


class _Hang(Exception):
    pass


def _alarm(signum, frame):
    raise _Hang()


def check_in_process(path: Path, limit_s: int = TIME_LIMIT_S):
    """(exit code, output, traceback text or None, seconds) of `afpform check path`."""
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(limit_s)
    t0 = time.perf_counter()
    try:
        res = CliRunner().invoke(main, ["check", str(path)], catch_exceptions=True)
    except _Hang:
        return None, "", "hang", time.perf_counter() - t0
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    dt = time.perf_counter() - t0
    tb = None
    if res.exception is not None and not isinstance(res.exception, SystemExit):
        tb = "".join(traceback.format_exception(*res.exc_info))
        if isinstance(res.exception, _Hang):
            tb = "hang"
    return res.exit_code, res.output, tb, dt


def fuzz(decks, n: int, seed: int, tmp_path: Path):
    rng = random.Random(seed)
    bases = {p: yaml.safe_dump(merged_deck(p), sort_keys=False) for p in decks}
    failures, codes = [], {0: 0, 2: 0}
    for i in range(n):
        deck = rng.choice(decks)
        data = yaml.safe_load(bases[deck])
        text, what = mutate(data, rng)
        p = tmp_path / f"m{i:04d}_{deck.stem}.yaml"
        p.write_text(text)
        code, out, tb, dt = check_in_process(p, TIME_LIMIT_S if deck in SMALL
                                             else TIME_LIMIT_BIG_S)
        label = f"#{i} {deck.relative_to(ROOT)}: {what} (seed {seed})"
        if tb is not None or code not in (0, 2) or "Traceback" in out:
            failures.append(f"{label}: exit {code}, {dt:.1f} s\n{tb or out[-2000:]}")
        else:
            codes[code] += 1
            p.unlink()
    return failures, codes


@pytest.fixture(scope="module", autouse=True)
def compiled_check_kernels():
    """`afpform check` of a deck with contacts compiles the kernels of its initial-penetration
    report on a fresh numba cache (over 20 s under load, once per cache): check every small
    deck once, untimed, so that the timed checks below measure the check and not the compile
    (in make test's order this file runs before the tests that used to compile them)."""
    for deck in SMALL:
        CliRunner().invoke(main, ["check", str(deck)])


def test_mutations_round_trip_unchanged_decks(tmp_path):
    """The merged, path-fixed shipped decks check with exit 0: failures of the mutations
    are theirs, not of the way the fuzzer writes decks."""
    for deck in SMALL:
        p = tmp_path / f"{deck.stem}.yaml"
        p.write_text(yaml.safe_dump(merged_deck(deck), sort_keys=False))
        code, out, tb, _ = check_in_process(p)
        assert code == 0 and tb is None, f"{deck}: exit {code}\n{tb or out}"


def test_fuzz_check_small_decks(tmp_path):
    """200 seeded mutations of the small shipped decks: exit 0 or 2, no traceback, no hang."""
    t0 = time.perf_counter()
    failures, codes = fuzz(SMALL, 200, seed=39, tmp_path=tmp_path)
    assert not failures, f"{len(failures)} of 200 mutations failed:\n\n" + "\n\n".join(
        failures[:5])
    # the mutations reach beyond the first error: both outcomes occur
    assert codes[0] > 0 and codes[2] > 0, codes
    assert time.perf_counter() - t0 < 60
