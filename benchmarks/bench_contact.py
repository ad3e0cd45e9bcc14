"""`make bench` (contact part): cost of contact per slave node and cycle.

A 4-ply stack (n x n shells per ply, 0.23 mm T800-like plies) on a rigid plane,
pressed by a follower pressure on the top ply; ply-on-ply contacts between
neighbours (each a symmetric pair) and the bottom ply on the plane. The contact
cost is the step time with contact minus the step time of the same model with
its contacts removed, divided by the number of slave entries. Run at n = 100
and n = 200 (4x the nodes): the ratio of the per-node costs shows whether the
search and force loops grow linearly (target <= 1.25). Then n = 100 with the ply pairs'
normal: smooth_max (every node over a vertex of the master's: the most facets per node,
so the dearest case of its two extra passes over the candidates). Results are appended to
the JSON written by bench_shell.py (benchmarks/results/contact_*.json).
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
from afpform.solver.integrator import Integrator  # noqa: E402
from afpform.solver.setup import build_model  # noqa: E402

DECK = """
afpform: 1
curves:
  press: {{x: [0, 0.5], y: [0, 1]}}
materials:
  ply: {{type: elastic, density: 1.193e-6, E: 20, nu: 0.3}}
parts:
{parts}
  base:
    rigid: {{surface: {{rectangle: {{size: {big}, h: {hb}, origin: [{c}, {c}, -0.115]}}}}}}
sets:
  top: {{kind: elements, part: ply3, select: {{all: true}}}}
loads:
  pressure: [{{set: top, value: "-1 MPa", curve: press}}]
  damping: [{{q: 1.0}}]
contacts:
  - {{slave: ply0, master: base, friction: 0.22}}
  - {{slave: ply1, master: ply0, friction: 1.37{ply}}}
  - {{slave: ply2, master: ply1, friction: 1.37{ply}}}
  - {{slave: ply3, master: ply2, friction: 1.37{ply}}}
control: {{end_time: 1.0}}
"""


def stack_model(n: int, with_contact: bool = True, normal: str = "closest"):
    h = 1.0
    parts = "\n".join(
        f"  ply{k}:\n    mesh: {{plate: {{size: [{n * h}, {n * h}], elements: [{n}, {n}], "
        f"origin: [0, 0, {0.23 * k + 1e-4 * k}]}}}}\n    section: {{material: ply, thickness: 0.23}}"
        for k in range(4))
    text = DECK.format(parts=parts, big=n * h * 1.2, hb=n * h / 20, c=n * h / 2,
                       ply=f", normal: {normal}")
    if not with_contact:
        text = text.split("contacts:")[0] + "control: {end_time: 1.0}\n"
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "stack.yaml"
        p.write_text(text)
        return build_model(load_deck(p))


def per_step(model, steps: int) -> float:
    it = Integrator(model)
    it.advance(1e30, 20)                 # compile, search, settle
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        it.advance(1e30, steps)
        best = min(best, (time.perf_counter() - t0) / steps)
    return best


def main():
    numba.set_num_threads(1)
    out = {"date": _dt.datetime.now().isoformat(timespec="seconds"), "threads": 1, "cases": []}
    for n in (100, 200):
        steps = 200 if n == 100 else 50
        with_c = stack_model(n, True)
        without = stack_model(n, False)
        tc = per_step(with_c, steps)
        t0 = per_step(without, steps)
        if n == 100:
            t100 = t0
        ns = len(with_c.cs_node) + len(with_c.sh_node)
        us = 1e6 * (tc - t0) / ns
        out["cases"].append({"n": n, "shells": with_c.n_elems, "slave_entries": ns,
                             "step_ms_with_contact": 1e3 * tc, "step_ms_without": 1e3 * t0,
                             "us_per_contact_node_cycle": us})
        print(f"4-ply stack {n}x{n} ({with_c.n_elems} shells, {ns} slave entries): step "
              f"{1e3 * tc:.2f} ms with contact, {1e3 * t0:.2f} ms without -> "
              f"{us:.4f} us per contact node-cycle (1 thread)")
    sm = stack_model(100, True, "smooth_max")
    ts = per_step(sm, 200)
    us_s = 1e6 * (ts - t100) / (len(sm.cs_node) + len(sm.sh_node))
    out["smooth_max_100"] = {"step_ms_with_contact": 1e3 * ts, "us_per_contact_node_cycle": us_s}
    print(f"4-ply stack 100x100, ply pairs normal: smooth_max: step {1e3 * ts:.2f} ms -> "
          f"{us_s:.4f} us per contact node-cycle (1 thread)")
    r = out["cases"][1]["us_per_contact_node_cycle"] / out["cases"][0]["us_per_contact_node_cycle"]
    out["ratio_4x_nodes"] = r
    print(f"per-node cost at 4x the nodes: {r:.2f}x (target <= 1.25: linear search)")
    res = ROOT / "benchmarks" / "results"
    res.mkdir(parents=True, exist_ok=True)
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    for name in (f"contact_{stamp}.json", "contact_latest.json"):
        (res / name).write_text(json.dumps(out, indent=2))
    print(f"written: benchmarks/results/contact_{stamp}.json")


if __name__ == "__main__":
    main()
