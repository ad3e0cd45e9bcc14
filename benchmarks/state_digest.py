"""sha1 of the end state (positions and velocities) of the shipped example decks and the
short regression variants: a structural change of the kernels must leave them unchanged.

Each deck runs as `afpform run --threads 1` with a restart file written at the end; the
digest is sha1 over the bytes of State.x and State.v in that file. Prints one line per deck
(digest, steps, wall time) and, with --write FILE, stores them as JSON; with --check FILE,
compares with a stored set and exits 1 on any difference.

    python benchmarks/state_digest.py --write before.json
    python benchmarks/state_digest.py --check before.json

benchmarks/state_digests.json holds the digests of the code as it stands (threads 1, this
machine's numba and LLVM): a change meant to keep the results checks against it, and a
change of the physics rewrites it (--write) in the same commit.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

EX = ROOT / "decks" / "examples"
CHAR = ROOT / "decks" / "characterization"


def cases(tmp: Path) -> dict[str, tuple[Path, list[str]]]:
    """name -> (deck, --set overrides): the example decks and the tests' short variants."""
    from tests.verification.test_characterization import (
        BENDING_SHORT,
        FRICTION_SHORT,
        PF_SHORT,
        TENSILE_SHORT,
    )
    from tests.verification.test_validation import short_deck
    c = {p.stem: (p, []) for p in sorted(EX.glob("*.yaml"))}
    c["friction_short"] = (CHAR / "friction.yaml", FRICTION_SHORT)
    c["tensile_short"] = (CHAR / "tensile.yaml", TENSILE_SHORT)
    c["bending_90_short"] = (CHAR / "bending_90.yaml", BENDING_SHORT)
    c["picture_frame_short"] = (CHAR / "picture_frame_calibrated.yaml", PF_SHORT)
    for name in ("hemisphere", "double_sine"):
        sub = tmp / name
        sub.mkdir()
        c[f"{name}_short"] = (short_deck(name, sub), [])
    return c


def digest(deck: Path, sets: list[str], out: Path) -> tuple[str, int, float]:
    args = [sys.executable, "-m", "afpform.cli", "run", str(deck), "--out", str(out),
            "--no-progress", "--threads", "1", "--set", "output.restart.write=true"]
    for s in sets:
        args += ["--set", s]
    t0 = time.perf_counter()
    # this tree's package, whichever one the interpreter has installed
    res = subprocess.run(args, capture_output=True, text=True, cwd=ROOT)
    wall = time.perf_counter() - t0
    if res.returncode != 0:
        return f"failed (exit {res.returncode}): {res.stderr[-300:]}", 0, wall
    with np.load(out / "restart.npz") as z:
        h = hashlib.sha1(np.ascontiguousarray(z["x"]).tobytes())
        h.update(np.ascontiguousarray(z["v"]).tobytes())
        info = json.loads(str(z["__info__"]))
    return h.hexdigest(), int(info["step"]), wall


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write")
    ap.add_argument("--check")
    ap.add_argument("-k", dest="only", help="only the cases whose name contains this")
    a = ap.parse_args(argv)
    found = {}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for name, (deck, sets) in cases(tmp).items():
            if a.only and a.only not in name:
                continue
            d, steps, wall = digest(deck, sets, tmp / f"out_{name}")
            found[name] = d
            print(f"{name:28s} {d}  {steps:7d} steps  {wall:6.1f} s", flush=True)
    if a.write:
        Path(a.write).write_text(json.dumps(found, indent=1))
    if a.check:
        want = json.loads(Path(a.check).read_text())
        bad = [k for k in found if want.get(k) != found[k]]
        for k in bad:
            print(f"DIFFERENT: {k}: {found[k]} (was {want.get(k)})")
        print("all identical" if not bad else f"{len(bad)} of {len(found)} differ")
        return 1 if bad else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
