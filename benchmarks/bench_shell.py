"""`make bench`: cost of the explicit shell loop per element-cycle.

Cases: square elastic plates of 100 x 100 and 200 x 200 Belytschko-Tsay shells
(one integration point through the thickness), one edge clamped, an initial
velocity field so that every kernel does real work. For 1 and 2 threads it
prints microseconds per element-cycle of the whole step (element + material +
assembly + integration + constraints), the share of each kernel, and the cold
compile time of the kernels (measured in a fresh process with an empty numba
cache). Results go to stdout and benchmarks/results/shell_<date>.json
(+ shell_latest.json).

Peer (issue 2): OpenRadioss on this machine, 10,000 BT shells: 0.22 us on one
thread, 0.14 us on two.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from afpform.model.build import add_constraints, shell_model  # noqa: E402
from afpform.model.mesh import plate_mesh  # noqa: E402
from afpform.physics import bundles as B  # noqa: E402
from afpform.physics.shell_bt import shell_forces  # noqa: E402
from afpform.solver import kernels as K  # noqa: E402
from afpform.solver.bundles import fill, shell_force_args  # noqa: E402
from afpform.solver.integrator import Integrator  # noqa: E402

STEEL = {"type": "elastic", "density": 7.85e-6, "E": 210.0, "nu": 0.3}
# the brief's T800/3900-2 ply (transverse curve and shear table abbreviated to a few points)
AFP = {
    "type": "afp_ud", "density": 1.193e-6, "kinematics": "ud", "coupled": False,
    "rupture_strain": 0.10, "transverse_shear_factor": 1.0,
    "fibre": {"E1": 20.0, "curve": None, "compression_modulus": None},
    "transverse": {"curve": {"x": [0, 0.02, 0.04, 0.06, 0.08, 0.1, 0.15, 0.2, 0.3],
                             "y": [0, 2.1e-5, 3.1e-5, 3.7e-5, 3.8e-5, 3.7e-5, 3.1e-5, 2.7e-5, 2.5e-5]},
                   "scale": 1.0, "compression_modulus": None},
    "shear": {"curve": {"x": [0, 2, 5, 10, 20, 30, 60], "y": [7e-3, 4e-3, 3e-3, 1.5e-3, 6e-4, 1e-9, 1e-9]},
              "reference_table": None, "bilinear": None, "scale": 2.0, "poisson": 0.3,
              "viscosity": {"model": "constant", "eta": 1e-3, "modulus": None}},
    "bending": {"E1": 1.727, "E2": 7.19e-4, "B1": None, "B2": None, "G12": None, "nu12": 0.0},
    "separation": {"mode": "none", "strain": 0.3},
}
MATERIALS = {"elastic": STEEL, "afp_ud": AFP}


def plate_case(n: int, material: str = "elastic"):
    m = plate_mesh((float(n), float(n)), elements=(n, n))
    model = shell_model(m.x, m.conn, MATERIALS[material], 0.5)
    add_constraints(model, np.flatnonzero(m.x[:, 0] < 1e-9), ["ux", "uy", "uz", "rx", "ry", "rz"],
                    group="root")
    it = Integrator(model)
    x, y = m.x[:, 0] / n, m.x[:, 1] / n
    it.state.v[:, 2] = 1e-3 * np.sin(np.pi * x / 2) * (1 + 0.3 * np.sin(3 * np.pi * y))
    it.state.v[:, 0] = 1e-4 * np.sin(2 * np.pi * y)
    return model, it


def time_steps(it: Integrator, steps: int, repeats: int = 3) -> float:
    """Best wall time per step over repeats."""
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        it.advance(1e30, steps)
        best = min(best, (time.perf_counter() - t0) / steps)
    return best


def kernel_shares(model, it: Integrator, reps: int = 20) -> dict:
    """Time of the element kernel and of the nodal part per step (us per element)."""
    s = it.state
    args = shell_force_args(model, s, 1e-6)
    shell_forces(*args)
    t0 = time.perf_counter()
    for _ in range(reps):
        shell_forces(*args)
    t_el = (time.perf_counter() - t0) / reps
    nodes = fill(B.Nodes, model, s)
    g = (nodes, s.fe, model.grav, 1.0, 1e-9, 1e-9, False)
    K.gather_and_update_velocity(*g)
    t0 = time.perf_counter()
    for _ in range(reps):
        K.gather_and_update_velocity(*g)
    t_ga = (time.perf_counter() - t0) / reps
    p = (nodes, model.grav, 1.0, 0.0, 0.0)
    K.update_positions_and_work(*p)
    t0 = time.perf_counter()
    for _ in range(reps):
        K.update_positions_and_work(*p)
    t_up = (time.perf_counter() - t0) / reps
    ne = model.n_elems
    return {"element_material_us": 1e6 * t_el / ne, "gather_velocity_us": 1e6 * t_ga / ne,
            "positions_work_us": 1e6 * t_up / ne}


COLD = """
import time, sys
sys.path.insert(0, {root!r})
t0 = time.perf_counter()
from benchmarks.bench_shell import plate_case
model, it = plate_case(4)
t1 = time.perf_counter()
it.advance(1e30, 2)
print(t1 - t0, time.perf_counter() - t1)
"""


def compile_time() -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, NUMBA_CACHE_DIR=tmp)
        out = {}
        for label in ("cold", "cached"):
            r = subprocess.run([sys.executable, "-c", COLD.format(root=str(ROOT))], env=env,
                               capture_output=True, text=True, check=True)
            imp, first = (float(v) for v in r.stdout.split())
            out[f"{label}_first_step_s"] = first
            out[f"{label}_import_build_s"] = imp
        return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[100, 200])
    ap.add_argument("--steps", type=int, default=0, help="steps per timing (default: ~2e7 element-cycles)")
    ap.add_argument("--no-compile", action="store_true", help="skip the cold-compile measurement")
    args = ap.parse_args()
    maxthreads = numba.config.NUMBA_NUM_THREADS
    results = {"date": _dt.datetime.now().isoformat(timespec="seconds"), "machine": platform.node(),
               "cpu_count": os.cpu_count(), "numba": numba.__version__,
               "threading_layer": None, "cases": []}
    print(f"afpform shell benchmark: numba {numba.__version__}, {maxthreads} threads available")
    if not args.no_compile:
        ct = compile_time()
        results["compile"] = ct
        print(f"compile: cold first step {ct['cold_first_step_s']:.1f} s, "
              f"cached first step {ct['cached_first_step_s']:.2f} s")
    for n, material in [(n, "elastic") for n in args.sizes] + [(args.sizes[0], "afp_ud")]:
        model, it = plate_case(n, material)
        it.advance(1e30, 5)
        steps = args.steps or max(50, int(2e7 / model.n_elems))
        case = {"material": material, "elements": model.n_elems, "nodes": model.n_nodes,
                "steps": steps, "threads": {}}
        for th in sorted({1, min(2, maxthreads)}):
            numba.set_num_threads(th)
            per_step = time_steps(it, steps)
            us = 1e6 * per_step / model.n_elems
            shares = kernel_shares(model, it)
            case["threads"][th] = {"us_per_element_cycle": us, "step_ms": 1e3 * per_step, **shares}
            print(f"{material} {n}x{n} ({model.n_elems} shells), {th} thread(s): {us:.4f} us/element-cycle "
                  f"(element+material {shares['element_material_us']:.4f}, gather+velocity "
                  f"{shares['gather_velocity_us']:.4f}, positions+work {shares['positions_work_us']:.4f})")
        if 2 in case["threads"]:
            sp = case["threads"][1]["us_per_element_cycle"] / case["threads"][2]["us_per_element_cycle"]
            case["speedup_2_threads"] = sp
            print(f"   speed-up on 2 threads: {sp:.2f}x   (peer OpenRadioss: 0.22 us, 0.14 us, 1.5x)")
        results["cases"].append(case)
        numba.set_num_threads(maxthreads)
    el = next(c for c in results["cases"] if c["material"] == "elastic" and c["elements"] == args.sizes[0] ** 2)
    afp = next(c for c in results["cases"] if c["material"] == "afp_ud")
    ratio = afp["threads"][1]["us_per_element_cycle"] / el["threads"][1]["us_per_element_cycle"]
    results["afp_over_elastic_1_thread"] = ratio
    print(f"afp_ud / elastic cost on one thread: {ratio:.2f}x (target <= 1.5x)")
    results["threading_layer"] = numba.threading_layer()
    out = ROOT / "benchmarks" / "results"
    out.mkdir(parents=True, exist_ok=True)
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    for name in (f"shell_{stamp}.json", "shell_latest.json"):
        (out / name).write_text(json.dumps(results, indent=2))
    print(f"written: benchmarks/results/shell_{stamp}.json")


if __name__ == "__main__":
    main()
