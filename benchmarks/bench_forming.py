"""`make bench` (forming part): where the time of a forming step goes, on the shipped
hemisphere deck (decks/validation/hemisphere.yaml: 4 plies of 2 mm shells, 9e4 shells).

The step time is measured for the deck with its contacts removed (elements, materials,
time integration: "elements"), with only the tool contacts ("+ tool contact": search and
forces of the ply nodes against punch, die and blankholder) and with everything ("+ ply
contact": the three ply-ply interfaces), at 1 and 2 threads, after 0.3 ms of forming
(search lists built). The cost of one frame (forming fields and the VTU file) is timed too.

Formed state: the same deck on 5 mm shells, formed for 30 ms (a quarter of the time, the
plies in contact; about 11 000 steps, 1-2 min), then each kernel of a step timed on its own
on 2 threads (shell elements with the material law, tool contact forces and search, ply
contact forces and search, nodal gather and update), the searches per step counted over
the run (run/searches), and the per-shell and per-entry costs scaled to the 2 mm deck.
The "+ ply contact" deck is also timed with selective mass scaling (beta 8: its step
sqrt(9) = 3 times longer, the cost of its solve in every step).
Results go to benchmarks/results/forming_<stamp>.json and forming_latest.json.
`python benchmarks/bench_forming.py --short` runs it on 10 mm shells (quick check, no
formed state).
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
from afpform.solver import fields  # noqa: E402
from afpform.solver import kernels as K  # noqa: E402
from afpform.solver.forming_fields import FormingFields  # noqa: E402
from afpform.solver.integrator import Integrator  # noqa: E402
from afpform.solver.setup import build_model  # noqa: E402

DECK = ROOT / "decks" / "validation" / "hemisphere.yaml"
TOOLS = ("[{slave: ply4, master: punch, friction: 0.22}, {slave: ply4, master: blankholder, "
         "friction: 0.22}, {slave: ply1, master: die, friction: 0.22}]")


def _model(sets):
    return build_model(load_deck(DECK, list(sets)))


SMS_BETA = 8.0
SMS_CASE = "+ selective mass"
sm_iterations: dict = {}


def _per_step(model, threads: int, steps: int) -> float:
    numba.set_num_threads(threads)
    it = Integrator(model)
    it.advance(0.3)
    best = np.inf
    for _ in range(2):
        t0 = time.perf_counter()
        s0, i0 = it.steps, it.state.sc[K.SC_SMS_IT]
        it.advance(it.time + 1e3, steps)
        best = min(best, (time.perf_counter() - t0) / max(it.steps - s0, 1))
        if model.sms_beta > 0.0:
            sm_iterations[threads] = (it.state.sc[K.SC_SMS_IT] - i0) / max(it.steps - s0, 1)
    return best


def _best_ms(f, reps: int = 20) -> float:
    """Best mean wall time of f() over 5 batches of reps calls [ms]."""
    f()
    best = np.inf
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(reps):
            f()
        best = min(best, 1e3 * (time.perf_counter() - t0) / reps)
    return best


def formed_state(t_formed: float = 30.0, threads: int = 2) -> dict:
    """Kernel costs of a step of the 5 mm deck after t_formed ms of forming [ms/step]."""
    from afpform.physics import bundles as B
    from afpform.physics.contact import ply as CS
    from afpform.physics.contact import tool as CR
    from afpform.physics.shell_bt import shell_forces
    from afpform.solver.bundles import fill, ply_contact_args, shell_force_args, tool_contact_args
    numba.set_num_threads(threads)
    m = _model([f"parts.ply{k}.mesh.plate.elements=[{n}, {n}]"
                for k, n in zip(range(1, 5), (60, 59, 61, 60), strict=True)])
    it = Integrator(m)
    s = it.state
    t0 = time.perf_counter()
    it.advance(t_formed)
    run_s = time.perf_counter() - t0
    steps = it.steps
    full = _best_ms(lambda: it.advance(1e9, 20), 5) / 20
    dt = it.dt
    fext = np.zeros_like(s.fext)
    v, w, vo, wo = s.v.copy(), s.w.copy(), s.vold.copy(), s.wold.copy()
    parts = {
        "elements_and_material": lambda: shell_forces(*shell_force_args(m, s, dt, True)),
        "tool_contact_forces": lambda: CR.contact_forces(*tool_contact_args(m, s, dt, False,
                                                                             fext)),
        "ply_contact_forces": lambda: CS.shell_contact_forces(*ply_contact_args(m, s, dt, False,
                                                                                fext)),
        "gather_and_update": lambda: (
            K.gather_and_update_velocity(fill(B.Nodes, m, s, mass=m.mass, inertia=m.inertia, v=v,
                                              w=w, vold=vo, wold=wo, fint=s.fint.copy()),
                                         s.fe, m.grav, 1.0, dt, dt, m.direct),
            K.update_positions_and_work(fill(B.Nodes, m, s, mass=m.mass, inertia=m.inertia, v=v,
                                             w=w, vold=vo, wold=wo, x=s.x.copy(),
                                             rot=s.rot.copy()), m.grav, 1.0, dt, dt)),
    }
    row = {k: _best_ms(f) for k, f in parts.items()}
    search = _best_ms(lambda: CR.search(s.x, fill(B.Tools, m, s), fill(B.ToolContact, m, s)), 3)
    ssearch = _best_ms(lambda: CS.shell_search(s.x, fill(B.PlyContact, m, s)), 3)
    row["tool_search"] = search * s.sc[K.SC_NSEARCH] / steps
    row["ply_search"] = ssearch * s.sc[K.SC_NSSEARCH] / steps
    row["rest"] = full - sum(row.values())
    res = {"shells": int(m.n_elems), "tool_entries": int(len(m.cs_node)),
           "ply_entries": int(len(m.sh_node)), "steps": int(steps), "run_s": run_s,
           "step_ms": full, "searches": [int(s.sc[K.SC_NSEARCH]), int(s.sc[K.SC_NSSEARCH])],
           "search_call_ms": [search, ssearch], "ms_per_step": row}
    print(f"formed state (5 mm shells, {m.n_elems} shells, {t_formed:g} ms: {steps} steps in "
          f"{run_s:.0f} s, {threads} threads): step {full:.2f} ms = "
          + ", ".join(f"{k.replace('_', ' ')} {v:.2f}" for k, v in row.items()))
    print(f"   searches: tool {res['searches'][0]} ({search:.1f} ms each), ply "
          f"{res['searches'][1]} ({ssearch:.1f} ms each) in {steps} steps; entries tool "
          f"{res['tool_entries']}, ply {res['ply_entries']}")
    return res


def main():
    short = "--short" in sys.argv
    mesh = [f"parts.ply{k}.mesh.plate.elements=[{n}, {n}]"
            for k, n in zip(range(1, 5), (30, 29, 31, 30), strict=True)] if short else []
    steps = 200 if short else 100
    cases = {"elements": ["contacts=[]"], "+ tool contact": [f"contacts={TOOLS}"],
             "+ ply contact": [], SMS_CASE: [f"control.selective_mass_scaling={{beta: {SMS_BETA}}}"]}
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
        sm = models[SMS_CASE]
        its = float(sm_iterations.get(threads, np.nan))
        print(f"   with selective mass scaling (beta {SMS_BETA}): step {row[SMS_CASE]:.2f} ms "
              f"({row[SMS_CASE] - p:+.2f}: the solve, {its:.1f} iterations a step), the step "
              f"sqrt(1 + beta) = {np.sqrt(1 + SMS_BETA):.2f} times longer: "
              f"{row[SMS_CASE] / np.sqrt(1 + SMS_BETA):.2f} ms per lumped step's time "
              f"({sm.n_nodes} nodes)")
    if not short:
        out["formed_5mm_30ms"] = formed_state()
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
