"""`make bench` (forming part): where the time of a forming step goes, on the shipped
hemisphere deck (decks/validation/hemisphere.yaml: 4 plies of 2 mm shells, 9e4 shells).

The step time is measured for the deck with its contacts removed (elements, materials,
time integration: "elements"), with only the tool contacts ("+ tool contact": search and
forces of the ply nodes against punch, die and blankholder) and with everything ("+ ply
contact": the three ply-ply interfaces), at 1 and 2 threads, after 0.3 ms of forming
(search lists built). The cost of one frame (forming fields and the VTU file) is timed too.
Results go to benchmarks/results/forming_<stamp>.json and forming_latest.json.
`python benchmarks/bench_forming.py --short` runs it on 10 mm shells (quick check).
"""

from __future__ import annotations

import datetime as _dt
import json
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from afpform.deck import load_deck  # noqa: E402
from afpform.model.build import build_model  # noqa: E402
from afpform.solver import fields  # noqa: E402
from afpform.solver.forming_fields import FormingFields  # noqa: E402
from afpform.solver.integrator import Integrator  # noqa: E402

DECK = ROOT / "decks" / "validation" / "hemisphere.yaml"
TOOLS = ("[{slave: ply4, master: punch, friction: 0.22}, {slave: ply4, master: blankholder, "
         "friction: 0.22}, {slave: ply1, master: die, friction: 0.22}]")


def _model(sets):
    return build_model(load_deck(DECK, list(sets)))


def _per_step(model, threads: int, steps: int) -> float:
    numba.set_num_threads(threads)
    it = Integrator(model)
    it.advance(0.3)
    best = np.inf
    for _ in range(2):
        t0 = time.perf_counter()
        s0 = it.steps
        it.advance(it.time + 1e3, steps)
        best = min(best, (time.perf_counter() - t0) / max(it.steps - s0, 1))
    return best


def main():
    short = "--short" in sys.argv
    mesh = [f"parts.ply{k}.mesh.plate.elements=[{n}, {n}]"
            for k, n in zip(range(1, 5), (30, 29, 31, 30), strict=True)] if short else []
    steps = 200 if short else 100
    cases = {"elements": ["contacts=[]"], "+ tool contact": [f"contacts={TOOLS}"],
             "+ ply contact": []}
    out = {"date": _dt.datetime.now().isoformat(timespec="seconds"), "deck": DECK.name,
           "short": short, "cases": {}}
    models = {name: _model(mesh + extra) for name, extra in cases.items()}
    full = models["+ ply contact"]
    out["shells"] = int(full.n_elems)
    out["tool_entries"] = int(len(full.cs_node))
    out["ply_entries"] = int(len(full.sh_node))
    for threads in (1, 2):
        row = {name: 1e3 * _per_step(m, threads, steps) for name, m in models.items()}
        out["cases"][f"{threads}_threads"] = row
        e, t, p = row["elements"], row["+ tool contact"], row["+ ply contact"]
        print(f"hemisphere deck, {full.n_elems} shells, {threads} thread(s): step {p:.2f} ms = "
              f"elements {e:.2f} ({1e6 * e / 1e3 / full.n_elems:.3f} us/shell) + tool contact "
              f"{t - e:.2f} ({len(full.cs_node)} entries) + ply contact {p - t:.2f} "
              f"({len(full.sh_node)} entries)")
    it = Integrator(full)
    it.advance(0.05)
    ff = FormingFields(full, 30.0)
    from afpform.output import FrameWriter
    with tempfile.TemporaryDirectory() as tmp:
        fw = FrameWriter(Path(tmp), "bench", full.conn)
        t0 = time.perf_counter()
        pd, cd = fields.frame_fields(full, it.state, ff)
        t1 = time.perf_counter()
        fw.write(it.time, it.state.x, pd, cd)
        t2 = time.perf_counter()
    out["frame_fields_s"], out["frame_write_s"] = t1 - t0, t2 - t1
    print(f"one frame: fields {t1 - t0:.2f} s (wrinkle {ff.rings} rings), VTU write {t2 - t1:.2f} s")
    res = ROOT / "benchmarks" / "results"
    res.mkdir(parents=True, exist_ok=True)
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    for name in (f"forming_{stamp}.json", "forming_latest.json"):
        (res / name).write_text(json.dumps(out, indent=2))
    print(f"written: benchmarks/results/forming_{stamp}.json")


if __name__ == "__main__":
    main()
