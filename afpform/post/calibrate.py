"""``afpform calibrate calib.yaml``: the reverse approach as one command.

A calibration file names a characterization deck (one with a ``test`` section), the
input to adjust and what the simulated test must match:

```yaml
deck: ../characterization/bending_0.yaml     # relative to this file
out: results/calibrate_bending_0             # relative to this file
parameter:
  path: materials.t800_3900_2.bending.E1     # a scalar (deck units, GPa): secant iteration
  start: 1.718                               # optional; default: the deck's value
  # or: curve: t800_3900_2_transverse        # a whole input curve: point-wise correction
  # or: table: materials.t800_3900_2.shear.reference_table   # the (cos phi, G cos phi) table,
  #     corrected as G(gamma), gamma = asin(cos phi) in degrees, and written back as the table
target:
  scalar: chord_angle                        # a scalar of `afpform post` (scalar parameters)
  value: 41.5                                # default: the test's experiment value
tolerance: 0.001                             # relative error to stop at
range: [5, 70]                               # curves: test-curve x range compared (default all)
max_iterations: 10
damping: 1.0                                 # curves: exponent of the point-wise correction
set: {}                                      # fixed overrides of every run
workers: 2                                   # parallel runs (the two secant starts)
write: calibrated.yaml                       # the card decks can include (in `out`)
```

Scalar: runs p0 and p1 = p0 (1 + step) (in parallel), then secant steps
p_{k+1} = p_k - e_k (p_k - p_{k-1}) / (e_k - e_{k-1}) on e = q(p) - target, until
|e| / |target| < tolerance. Curve: at every point x_i of the input curve where the
simulated test curve and the experiment exist, y_i <- y_i (exp(g_i) / sim(g_i))^damping,
g_i = x_i for a uniform test; for a localising tensile test g_i is the global strain at
which the most strained element reaches x_i (the input acts at the material point, not at
the global strain: correcting at the global strain diverged after the peak);
y stays >= 0 and the first point is kept; stops when the largest relative error at those
points is below the tolerance. For the picture frame the test gives x_local = the frame's
shear angle gamma(d) [deg] and gain = dF_m/dG = V tan(gamma) dgamma/dd (the virtual work of
a uniformly sheared specimen of volume V, tau = G tan gamma): the correction is additive,
G_i <- G_i + damping (exp - sim) / gain at d(gamma_i), which also lifts points that start
at (almost) zero, where a ratio cannot. Each iteration's runs go to ``out/iterNN[a|b]``; the
history is written as ``iterations.csv`` and ``iterations.png``, the result as a YAML
card (``write``) holding only the calibrated value (includable by decks).
"""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import click
import numpy as np
import yaml

from ..errors import DeckError, InputError

KEYS = {"deck", "out", "parameter", "target", "tolerance", "max_iterations", "damping", "set",
        "workers", "write", "step", "threads", "range"}


class CalibrationError(InputError):
    """A calibration file or run that cannot go on (exit 2, one line)."""


@dataclass
class Calibration:
    path: Path
    deck: Path
    out: Path
    param_path: str | None
    curve: str | None
    table: str | None
    start: float | None
    scalar: str | None
    target_value: float | None
    tolerance: float = 1e-3
    max_iterations: int = 10
    damping: float = 1.0
    overrides: dict = field(default_factory=dict)
    workers: int = 2
    threads: int = 1
    write: str = "calibrated.yaml"
    step: float = 0.05
    x_range: tuple[float, float] | None = None


def load_calibration(path) -> Calibration:
    """Read and check a calibration file (CalibrationError with file:line for bad input)."""
    from ..deck.yaml_marks import parse_yaml
    p = Path(path)
    if not p.is_file():
        raise CalibrationError(f"calibration file not found: {p}")
    data, marks = parse_yaml(p.read_text(), str(p))

    def where(*keys):
        try:
            m, _ = marks.lookup(tuple(keys), prefer="key")
            return f"{p}:{m.line}:{m.col}" if m is not None and m.line else str(p)
        except Exception:
            return str(p)

    if not isinstance(data, dict):
        raise CalibrationError(f"{p}: expected a mapping with deck, parameter, target")
    for k in data:
        if k not in KEYS:
            raise CalibrationError(f"{where(k)}: unknown key '{k}' (expected one of "
                                   f"{', '.join(sorted(KEYS))})")
    for k in ("deck", "parameter"):
        if k not in data:
            raise CalibrationError(f"{p}: missing required key '{k}'")
    deck = (p.parent / str(data["deck"])).resolve()
    if not deck.is_file():
        raise CalibrationError(f"{where('deck')}: deck not found: {data['deck']} (looked for "
                               f"{deck})")
    par = data["parameter"]
    if not isinstance(par, dict) or sum(k in par for k in ("path", "curve", "table")) != 1:
        raise CalibrationError(f"{where('parameter')}: parameter needs exactly one of 'path' "
                               "(a scalar), 'curve' (a curve name) and 'table' (the key path "
                               "of a shear reference_table)")
    tgt = data.get("target") or {}
    if "path" in par and not tgt.get("scalar"):
        raise CalibrationError(f"{where('target') if 'target' in data else p}: a scalar "
                               "parameter needs target.scalar (a scalar of afpform post, e.g. "
                               "chord_angle)")

    def num(key, default, cast=float):
        v = data.get(key, default)
        try:
            return cast(v)
        except (TypeError, ValueError):
            raise CalibrationError(f"{where(key)}: {key} must be a number, got {v!r}") from None

    rng = data.get("range")
    if rng is not None:
        ok = (isinstance(rng, list) and len(rng) == 2 and all(isinstance(v, (int, float))
                                                               for v in rng))
        if not ok or not rng[0] < rng[1]:
            raise CalibrationError(f"{where('range')}: range must be [xmin, xmax] with xmin < "
                                   f"xmax (the test curve's x compared), got {rng!r}")
    out = (p.parent / str(data.get("out") or f"results/{p.stem}")).resolve()
    return Calibration(
        path=p, deck=deck, out=out, param_path=par.get("path"), curve=par.get("curve"),
        table=par.get("table"),
        start=None if par.get("start") is None else float(par["start"]),
        scalar=tgt.get("scalar"), target_value=None if tgt.get("value") is None
        else float(tgt["value"]), tolerance=num("tolerance", 1e-3),
        max_iterations=num("max_iterations", 10, int), damping=num("damping", 1.0),
        overrides=dict(data.get("set") or {}), workers=num("workers", 2, int),
        threads=num("threads", 1, int), write=str(data.get("write") or "calibrated.yaml"),
        step=num("step", 0.05), x_range=None if rng is None else (float(rng[0]), float(rng[1])))


def _flow(value) -> str:
    return yaml.safe_dump(value, default_flow_style=True, width=10 ** 6).strip()


def run_case(cal: Calibration, name: str, extra: dict):
    """Run the deck with the fixed and the extra overrides into out/name; returns the
    TestCurve of afpform post (CalibrationError if the run failed)."""
    from .characterization import measure
    out = cal.out / name
    out.mkdir(parents=True, exist_ok=True)
    args = [sys.executable, "-m", "afpform.cli", "run", str(cal.deck), "--out", str(out),
            "--no-progress", "--threads", str(cal.threads)]
    for k, v in {**cal.overrides, **extra}.items():
        args += ["--set", f"{k}={_flow(v)}"]
    env = dict(os.environ, NUMBA_NUM_THREADS=str(cal.threads))
    with open(out / "run.log", "w") as log:
        rc = subprocess.run(args, stdout=log, stderr=subprocess.STDOUT, env=env).returncode
    if rc != 0:
        tail = (out / "run.log").read_text().strip().splitlines()[-3:]
        raise CalibrationError(f"run {name} failed (exit {rc}): " + " | ".join(tail))
    return measure(out)


def _deck_value(cal: Calibration):
    from ..deck import load_deck
    d = load_deck(cal.deck, [f"{k}={_flow(v)}" for k, v in cal.overrides.items()])
    if cal.param_path:
        cur = d.data
        for seg in cal.param_path.split("."):
            if not isinstance(cur, dict) or seg not in cur:
                raise CalibrationError(f"{cal.path}: parameter.path {cal.param_path} is not in "
                                       f"the deck {cal.deck}")
            cur = cur[seg]
        return float(cur), d
    if cal.table:
        cur = d.data
        for seg in cal.table.split("."):
            cur = cur.get(seg) if isinstance(cur, dict) else None
        if not isinstance(cur, dict) or "cos_phi" not in cur:
            raise CalibrationError(f"{cal.path}: parameter.table {cal.table} is not a shear "
                                   f"reference_table (cos_phi, G_cos_phi) of the deck {cal.deck}")
        from ..physics.materials.afp_ud import reference_table_to_G
        return reference_table_to_G(cur["cos_phi"], cur["G_cos_phi"]), d
    c = d.data["curves"].get(cal.curve)
    if c is None:
        raise CalibrationError(f"{cal.path}: parameter.curve '{cal.curve}' is not a curve of "
                               f"the deck (curves: {', '.join(d.data['curves'])})")
    return (np.asarray(c["x"], float), np.asarray(c["y"], float)), d


def calibrate(cal: Calibration, echo=print) -> dict:
    """Iterate until the simulated test matches; returns the summary dict."""
    cal.out.mkdir(parents=True, exist_ok=True)
    value, deck = _deck_value(cal)
    history = []
    if cal.param_path:
        target = cal.target_value
        if target is None:
            exp = (deck.data.get("test") or {}).get("experiment") or {}
            if exp.get("value") is None:
                raise CalibrationError(f"{cal.path}: give target.value (the deck's test has no "
                                       "experiment value)")
            target = float(exp["value"])
        p0 = cal.start if cal.start is not None else value
        p1 = p0 * (1.0 + cal.step)

        def q(curve):
            if cal.scalar not in curve.scalars:
                raise CalibrationError(f"{cal.path}: target.scalar '{cal.scalar}' is not a "
                                       f"result of the {curve.test} test (have: "
                                       f"{', '.join(curve.scalars)})")
            return float(curve.scalars[cal.scalar])

        with ThreadPoolExecutor(max_workers=max(1, min(2, cal.workers))) as ex:
            c0, c1 = ex.map(lambda a: run_case(cal, a[0], {cal.param_path: a[1]}),
                            [("iter00a", p0), ("iter00b", p1)])
        pts = [(p0, q(c0), c0), (p1, q(c1), c1)]
        for p_, q_, c_ in pts:
            history.append({"iteration": 0, "parameter": p_, "quantity": q_,
                            "error": (q_ - target) / target, "curve": c_})
            echo(f"iteration 0: {cal.param_path} = {p_:.6g} -> {cal.scalar} = {q_:.6g} "
                 f"(error {100 * (q_ - target) / target:+.3f} %)")
        best = min(pts, key=lambda r: abs(r[1] - target))
        it = 0
        while abs(best[1] - target) > cal.tolerance * abs(target) and it < cal.max_iterations:
            it += 1
            (pa, qa, _), (pb, qb, _) = pts[-2], pts[-1]
            if qb == qa:
                break
            pn = pb - (qb - target) * (pb - pa) / (qb - qa)
            pn = max(pn, 0.2 * pb) if pb > 0 else pn          # keep the sign of a modulus
            cn = run_case(cal, f"iter{it:02d}", {cal.param_path: pn})
            qn = q(cn)
            pts.append((pn, qn, cn))
            history.append({"iteration": it, "parameter": pn, "quantity": qn,
                            "error": (qn - target) / target, "curve": cn})
            echo(f"iteration {it}: {cal.param_path} = {pn:.6g} -> {cal.scalar} = {qn:.6g} "
                 f"(error {100 * (qn - target) / target:+.3f} %)")
            best = min(pts, key=lambda r: abs(r[1] - target))
        result = {"parameter": cal.param_path, "value": best[0], "quantity": best[1],
                  "target": target, "converged": abs(best[1] - target) <= cal.tolerance
                  * abs(target), "iterations": it, "start": p0}
        card = _nested(cal.param_path, float(best[0]))
    else:
        (cx, cy) = value
        cy = cy.copy()
        it = 0
        while True:
            c = run_case(cal, f"iter{it:02d}", _curve_override(cal, cx, cy))
            gx = cx
            if c.x_local is not None:
                # input point x_i acts where the material point is at x_i: compare the test
                # at the x of that row (tensile: where the most strained element reaches x_i)
                if c.gain is None:       # a localising test: the element goes further as
                    cx, cy = _extend_curve(cx, cy, c)         # the curve rises
                gx = np.interp(cx, c.x_local, c.x, left=np.nan, right=np.nan)
                gx[cx > c.x_local.max()] = np.nan
            sim = np.interp(gx, c.x, c.y, left=np.nan, right=np.nan)
            exp = np.interp(gx, c.x, c.experiment, left=np.nan, right=np.nan)
            ok = np.isfinite(sim) & np.isfinite(exp) & (np.abs(exp) > 0) & (np.abs(sim) > 0)
            if cal.x_range is not None:
                ok &= in_range(gx, cal.x_range)
            ok[0] = False                                     # the first point is kept
            rel = np.abs(sim[ok] - exp[ok]) / np.abs(exp[ok]) if ok.any() else np.array([np.inf])
            err = float(rel.max())
            history.append({"iteration": it, "parameter": cy.tolist(), "quantity": err,
                            "error": err, "curve": c})
            echo(f"iteration {it}: largest relative error of the test curve at the "
                 f"{int(ok.sum())} curve points: {100 * err:.3f} %")
            if err <= cal.tolerance or it >= cal.max_iterations:
                break
            cy = _corrected(cy, ok, sim, exp, gx, c, cal.damping)
            it += 1
        result = {"curve": cal.curve or cal.table, "x": cx.tolist(), "y": cy.tolist(),
                  "error": err, "converged": err <= cal.tolerance, "iterations": it}
        card = (_nested(cal.table, _curve_override(cal, cx, cy)[cal.table]) if cal.table else
                {"curves": {cal.curve: {"x": cx.tolist(), "y": cy.tolist()}}})
    _write_history(cal, history)
    card_path = cal.out / cal.write
    with open(card_path, "w") as fh:
        fh.write(f"# calibrated by afpform calibrate {cal.path.name} against {cal.deck.name}\n")
        fh.write(f"# {json.dumps({k: v for k, v in result.items() if k not in ('x', 'y')})}\n")
        yaml.safe_dump(card, fh, sort_keys=False)
    result["card"] = str(card_path)
    return result


def in_range(x, x_range) -> np.ndarray:
    """x within [lo, hi] with a margin of 1e-3 of the span at both ends (NaN: outside). The
    picture frame's table points sit at d = 5, 10, ..., 80 mm, and their d interpolated in
    the simulated rows landed 3e-5 mm past 70 and 5e-5 short of 5: without the margin
    neither end point of range [5, 70] was ever corrected."""
    lo, hi = x_range
    eps = 1e-3 * (hi - lo)
    with np.errstate(invalid="ignore"):
        return (x >= lo - eps) & (x <= hi + eps)


def _curve_override(cal: Calibration, cx, cy) -> dict:
    """The --set override that puts the curve (x, y) into a run: a named curve, or a shear
    reference_table from (gamma [deg], G)."""
    if cal.table:
        c = np.sin(np.radians(cx))
        return {cal.table: {"cos_phi": c.tolist(), "G_cos_phi": (cy * c).tolist()}}
    return {f"curves.{cal.curve}": {"x": cx.tolist(), "y": cy.tolist()}}


def _corrected(cy, ok, sim, exp, gx, c, damping):
    """One damped point-wise correction of the curve values cy at the compared points ok:
    multiplicative y (exp/sim)^damping, or additive y + damping (exp - sim)/gain where the
    test gives its sensitivity dy/dvalue (picture frame). Points past the last compared one
    follow it (same factor or same increment); earlier uncompared ones are kept."""
    new = cy.copy()
    if not ok.any():
        return new
    if c.gain is not None:
        g = np.interp(gx[ok], c.x, c.gain)
        inc = np.zeros_like(cy)
        inc[ok] = damping * (exp[ok] - sim[ok]) / np.where(g > 0, g, np.inf)
        last = int(np.flatnonzero(ok)[-1])
        inc[last + 1:] = inc[last]
        new = cy + inc
    else:
        fac = np.ones_like(cy)
        fac[ok] = (exp[ok] / sim[ok]) ** damping
        last = int(np.flatnonzero(ok)[-1])
        fac[last + 1:] = fac[last]
        new = cy * fac
    new[0] = cy[0]
    return np.maximum(new, 0.0)


def _extend_curve(cx, cy, c, n=8):
    """Input points for the whole range of a localising test: past the peak the most
    strained element runs far beyond the global strain (to ~1.5 at eps_ln = 0.3), so the
    input curve's last point controls only the start of the softening. Adds points at the
    element strains reached at n global strains between the one the last input point maps
    to and the end of the experiment (values from the current curve: its constant
    extrapolation)."""
    have = np.isfinite(c.experiment)
    if not have.any():
        return cx, cy
    g_last = float(np.interp(cx[-1], c.x_local, c.x))
    g_end = float(c.x[have].max())
    if not g_end > g_last:
        return cx, cy
    gs = np.linspace(g_last, g_end, n + 1)[1:]
    xs = np.interp(gs, c.x, c.x_local)
    # and a margin beyond the largest element strain: corrections push it further, and the
    # curve is constant past its last point
    xs = np.append(xs, 1.3 * float(c.x_local.max()))
    new = xs[xs > cx[-1] * 1.05]
    if not len(new):
        return cx, cy
    new = np.unique(np.round(new, 6))
    return np.concatenate([cx, new]), np.concatenate([cy, np.interp(new, cx, cy)])


def _nested(path: str, value):
    out = value
    for seg in reversed(path.split(".")):
        out = {seg: out}
    return out


def _write_history(cal: Calibration, history: list) -> None:
    with open(cal.out / "iterations.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["iteration", "parameter", "quantity", "relative_error"])
        for h in history:
            par = h["parameter"]
            w.writerow([h["iteration"], json.dumps(par) if isinstance(par, list) else par,
                        h["quantity"], h["error"]])
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .characterization import experiment_legend
    fig, ax = plt.subplots(figsize=(6, 4))
    for h in history:
        c = h["curve"]
        ax.plot(c.x, c.y, label=f"iteration {h['iteration']}")
    last = history[-1]["curve"]
    if np.isfinite(last.experiment).any():
        ax.plot(last.x, last.experiment, "k--", label=experiment_legend(last))
    ax.set_xlabel(last.x_label or last.x_name)
    ax.set_ylabel(last.y_label or last.y_name)
    what = cal.param_path or cal.curve or cal.table or "the parameter"
    ax.set_title(f"calibration of {what}: {cal.deck.name}\n{last.title}", fontsize=8)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(cal.out / "iterations.png", dpi=100)
    plt.close(fig)


@click.command("calibrate")
@click.argument("calib_path", metavar="CALIB.yaml", type=click.Path(dir_okay=False))
def calibrate_command(calib_path):
    """Calibrate a material input against a characterization test (the reverse approach)."""
    try:
        cal = load_calibration(calib_path)
        res = calibrate(cal, echo=click.echo)
    except DeckError as exc:
        click.echo(f"afpform: {exc}", err=True)
        sys.exit(2)
    state = "converged" if res["converged"] else "NOT converged"
    if "value" in res:
        click.echo(f"{state}: {res['parameter']} = {res['value']:.6g} (start {res['start']:.6g})"
                   f" gives {res['quantity']:.6g} against {res['target']:.6g}")
    else:
        click.echo(f"{state}: curve {res['curve']} after {res['iterations']} corrections, "
                   f"largest error {100 * res['error']:.3f} %")
    click.echo(f"calibrated card: {res['card']} (iterations.csv, iterations.png beside it)")
    sys.exit(0 if res["converged"] else 1)
