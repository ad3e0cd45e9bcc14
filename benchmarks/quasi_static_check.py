"""Does a forming run give today's answer? The half-speed tolerances of the forming issues.

    python benchmarks/quasi_static_check.py REFERENCE RUN [--measured AREAS.csv]

REFERENCE and RUN are output folders (results.h5 and frames) of the same deck, e.g. the
deck as shipped and the same deck at half the speed, with mass scaling, or with any change
that should not move the result. Compared at the last frame and the last history row:

- the area means of `afpform compare` (overlap weights) against AREAS.csv
  (decks/validation/hemisphere_areas.csv by default): every area within 1 deg;
- the draw-in of every `nodes/*/draw_in` history set, the mean over its nodes: within 1 mm;
- the internal energy: within 5 %.

Prints each quantity for both runs and PASS or FAIL per criterion; exits 1 on a FAIL.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

ANGLE_TOL = 1.0         # deg, per area
DRAW_IN_TOL = 1.0       # length (mm), per set
ENERGY_TOL = 0.05       # relative, internal energy


def _histories(folder: Path) -> dict:
    from afpform.output.hdf5 import read_histories
    return read_histories(folder / "results.h5")


def _areas(folder: Path, measured: Path) -> dict:
    from afpform.post.compare import compare_results
    return {r.name: r.mean for r in compare_results(folder, measured, weight="overlap").rows}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("reference", type=Path)
    ap.add_argument("run", type=Path)
    ap.add_argument("--measured", type=Path,
                    default=ROOT / "decks" / "validation" / "hemisphere_areas.csv")
    args = ap.parse_args(argv)
    ok = True

    a, b = _areas(args.reference, args.measured), _areas(args.run, args.measured)
    worst = 0.0
    print(f"{'area':10s} {'reference':>10s} {'run':>10s} {'change':>8s}")
    for name in a:
        d = abs(((b[name] - a[name]) + 90.0) % 180.0 - 90.0)
        worst = max(worst, d) if math.isfinite(d) else math.inf
        print(f"{name:10s} {a[name]:10.2f} {b[name]:10.2f} {d:8.2f}")
    good = worst <= ANGLE_TOL
    ok &= good
    print(f"area means: largest change {worst:.2f} deg (<= {ANGLE_TOL}): "
          f"{'PASS' if good else 'FAIL'}")

    ha, hb = _histories(args.reference), _histories(args.run)
    sets = sorted(k for k in ha if k.endswith("/draw_in") and k in hb)
    worst = 0.0
    for k in sets:
        da, db = float(np.nanmean(ha[k][-1])), float(np.nanmean(hb[k][-1]))
        worst = max(worst, abs(db - da))
        print(f"{k}: {da:.3f} / {db:.3f}")
    good = worst <= DRAW_IN_TOL
    ok &= good
    print(f"draw-in: largest change {worst:.3f} over {len(sets)} sets (<= {DRAW_IN_TOL}): "
          f"{'PASS' if good else 'FAIL'}")

    ea, eb = float(ha["energy/internal"][-1]), float(hb["energy/internal"][-1])
    rel = abs(eb - ea) / abs(ea)
    good = rel <= ENERGY_TOL
    ok &= good
    print(f"internal energy: {ea:.5g} / {eb:.5g}, change {100 * rel:.1f} % "
          f"(<= {100 * ENERGY_TOL:.0f} %): {'PASS' if good else 'FAIL'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
