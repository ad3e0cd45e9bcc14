"""Cold compile time of the kernels a deck uses: the top ten, from numba's compile events.

Runs `afpform run DECK` in this process with an empty numba cache (a fresh temporary
NUMBA_CACHE_DIR) and records numba's "numba:compile" events. A kernel's inclusive time is
from its compile's start to its end (callees compiled on the way included); its own time
is that minus the inclusive times of the compiles nested in it. Prints the total, the
wall time of the whole run and the ten kernels of largest own time, and writes them to
benchmarks/results/compile_<deck>_<date>.json (+ compile_<deck>_latest.json).

    python benchmarks/compile_report.py [DECK] [--set key=value ...]
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_DECK = ROOT / "decks" / "examples" / "cantilever_plate.yaml"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("deck", nargs="?", default=str(DEFAULT_DECK))
    ap.add_argument("--set", dest="sets", action="append", default=[])
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args(argv)
    cache = tempfile.mkdtemp(prefix="afpform-numba-cold-")
    os.environ["NUMBA_CACHE_DIR"] = cache          # before numba is imported: an empty cache
    sys.path.insert(0, str(ROOT))
    import numba.core.event as ev

    from afpform.deck import load_deck
    from afpform.solver.run import run_deck

    t0 = time.perf_counter()
    with ev.install_recorder("numba:compile") as rec:
        deck = load_deck(args.deck, overrides=args.sets)
        with tempfile.TemporaryDirectory() as out:
            run_deck(deck, out, threads=args.threads, progress=False)
    wall = time.perf_counter() - t0
    stack, spans = [], []                     # spans: [name, inclusive, nested]
    for ts, e in rec.buffer:
        name = e.data["dispatcher"].py_func.__module__.split("afpform.")[-1] + "." + \
            e.data["dispatcher"].py_func.__qualname__
        if e.is_start:
            stack.append([name, ts, 0.0])
        else:
            nm, t_start, nested = stack.pop()
            incl = ts - t_start
            spans.append({"kernel": nm, "inclusive_s": incl, "own_s": incl - nested})
            if stack:
                stack[-1][2] += incl
    own: dict[str, float] = {}
    for s in spans:
        own[s["kernel"]] = own.get(s["kernel"], 0.0) + s["own_s"]
    total = sum(own.values())
    top = sorted(own.items(), key=lambda kv: -kv[1])[:10]
    print(f"deck {args.deck}: wall {wall:.1f} s, compiling {total:.1f} s "
          f"({len(own)} kernels, {len(spans)} compiles)")
    for k, v in top:
        print(f"  {v:7.2f} s  {k}")
    res = {"date": _dt.date.today().isoformat(), "deck": str(args.deck), "sets": args.sets,
           "wall_s": wall, "compile_s": total, "kernels": len(own),
           "top": [{"kernel": k, "own_s": v} for k, v in top]}
    d = ROOT / "benchmarks" / "results"
    d.mkdir(parents=True, exist_ok=True)
    stem = Path(args.deck).stem
    for name in (f"compile_{stem}_{res['date']}.json", f"compile_{stem}_latest.json"):
        (d / name).write_text(json.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
