"""Characterization tests from a results file: the test's own measured quantity.

The deck's ``test`` section says which test it simulates (friction, tensile, bending,
picture_frame) and where to measure; ``measure(results)`` returns a ``TestCurve``:

  friction      mu = |friction force| / normal force of the pair versus slide distance
                (mean displacement of the sled's nodes along the pull);
  tensile       sigma_T = F / (b t), t = t0 l0 / l, versus eps_ln = ln((l0 + d) / l0), F the
                reaction of the pulled grip along the pull, d its mean displacement;
  bending       chord angle clamp-to-tip [deg] versus time; the scalar is the final angle,
                with B = F_l l^3 / 8 (F_l = g m / l the weight per length) and Peirce's
                B = F_l l^3 cos(theta/2) / (8 tan theta) at the simulated angle theta;
  picture_frame machine force F_m = dW/dd (virtual work of the ties, W the external work)
                versus the head displacement d of the pulled bar; shear angle
                theta = pi/2 - 2 acos((sqrt(2) l + d) / (2 l)).

Everything is in the deck's consistent units (mm, ms, kg: force kN, stress GPa). The
experiment (``test.experiment``: value, table, CSV or polynomial pieces, times ``scale``)
is evaluated at the simulated abscissae.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np
import yaml

from ..errors import InputError


class PostError(InputError):
    """A results file that cannot be post-processed (exit 2, one line)."""


@dataclass
class TestCurve:
    """A test's measured quantity: y (n,) versus x (n,), the experiment at x (NaN where it
    has none), and scalar results."""
    test: str
    x_name: str
    y_name: str
    x: np.ndarray
    y: np.ndarray
    experiment: np.ndarray
    scalars: dict = field(default_factory=dict)
    # tensile: the largest element strain at each point (the material point of a localised
    # test); None where the results do not have it
    x_local: np.ndarray | None = None
    # picture frame: x_local is the frame's shear angle gamma [deg] at each point and gain
    # dy/dG (kN per GPa) of a uniformly sheared specimen; None for the other tests
    gain: np.ndarray | None = None
    # plot labels with units in the deck's unit system, the plot title and the experiment's
    # source (label_curve fills them from the deck)
    x_label: str = ""
    y_label: str = ""
    title: str = ""
    experiment_source: str = ""

    def rows(self) -> list[list[float]]:
        return [[float(a), float(b), float(c)] for a, b, c in zip(self.x, self.y, self.experiment,
                                                                  strict=True)]


def results_file(path) -> Path:
    p = Path(path)
    if p.is_dir():
        p = p / "results.h5"
    if not p.is_file():
        raise PostError(f"results file not found: {p}")
    return p


def _deck(f) -> dict:
    try:
        text = f["meta/deck_resolved"].asstr()[()]
    except KeyError:
        raise PostError("the results file has no resolved deck (/meta/deck_resolved)") from None
    return yaml.safe_load(text)


def _series(f, name: str) -> np.ndarray:
    h = f["histories"]
    n = int(h.attrs["nrows"])
    if name not in h:
        raise PostError(f"the results have no history '{name}' (rerun with this afpform "
                        "version: the test section adds the series it needs)")
    return h[name][:n]


def experiment_at(spec: dict | None, x: np.ndarray) -> np.ndarray:
    """The experiment of a test section evaluated at x (NaN outside a table's range)."""
    x = np.asarray(x, float)
    if not spec:
        return np.full_like(x, np.nan)
    scale = float(spec.get("scale", 1.0) or 1.0)
    if spec.get("value") is not None:
        return np.full_like(x, float(spec["value"]) * scale)
    if spec.get("table"):
        tx, ty = np.asarray(spec["table"]["x"], float), np.asarray(spec["table"]["y"], float)
        return scale * np.interp(x, tx, ty, left=np.nan, right=np.nan)
    if spec.get("csv"):
        c = spec["csv"]
        with open(c["path"], newline="") as fh:
            rows = list(csv.DictReader(fh))
        if not rows or c["x"] not in rows[0] or c["y"] not in rows[0]:
            raise PostError(f"{c['path']}: needs columns '{c['x']}' and '{c['y']}'")
        tx = np.array([float(r[c["x"]]) for r in rows])
        ty = np.array([float(r[c["y"]]) for r in rows])
        return scale * np.interp(x, tx, ty, left=np.nan, right=np.nan)
    out = np.full_like(x, np.nan)
    lo = -np.inf
    for piece in spec["polynomial"]:
        hi = np.inf if piece.get("upto") is None else float(piece["upto"])
        sel = (x > lo) & (x <= hi) if np.isfinite(lo) else (x <= hi)
        a = np.asarray(piece["coefficients"], float)
        out[sel] = scale * np.polynomial.polynomial.polyval(x[sel], a)
        lo = hi
    return out


def measure(path) -> TestCurve:
    """The test's quantity from a results file or folder."""
    p = results_file(path)
    with h5py.File(p, "r", locking=False) as f:
        deck = _deck(f)
        test = deck.get("test")
        if not test:
            raise PostError(f"{p}: the deck has no 'test' section (friction, tensile, bending "
                            "or picture_frame), so there is nothing to post-process")
        kind = test["type"]
        fn = {"friction": _friction, "tensile": _tensile, "bending": _bending,
              "picture_frame": _picture_frame}[kind]
        curve = label_curve(fn(f, deck, test), deck, test)
    curve.experiment = experiment_at(test.get("experiment"), curve.x)
    ok = np.isfinite(curve.experiment) & np.isfinite(curve.y)
    if kind == "friction" and len(curve.x):       # the steady slide, as for mu_mean
        ok &= curve.x >= curve.x.min() + 0.1 * (curve.x.max() - curve.x.min())
    if ok.any() and kind != "bending":
        # relative to the experiment, floored at 5 % of its largest value (near-zero starts)
        e = curve.experiment[ok]
        rel = np.abs(curve.y[ok] - e) / np.maximum(np.abs(e), 0.05 * np.abs(e).max() + 1e-300)
        curve.scalars["max_relative_deviation"] = float(rel.max())
    return curve


AXES = {"x": 0, "y": 1, "z": 2}

# test -> (x quantity, x dimension, y quantity, y dimension) of its curve, for the plot axes
QUANTITIES = {
    "friction": ("slide distance", "length", "friction coefficient mu", "dimensionless"),
    "tensile": ("log strain eps_ln", "dimensionless", "true stress sigma_T", "stress"),
    "bending": ("time", "time", "chord angle", "angle"),
    "picture_frame": ("head displacement", "length", "machine force F_m", "force"),
}


def axis_label(quantity: str, dim: str, units: dict | None) -> str:
    """'quantity [unit]' with the deck unit of `dim` ('[-]' for a dimensionless one)."""
    from ..deck.units import DEFAULT_UNITS, UnitSystem
    u = UnitSystem(**{**DEFAULT_UNITS, **(units or {})})
    name = u.name(dim)
    return f"{quantity} [{'-' if name == '1' else name}]"


def label_curve(curve: TestCurve, deck: dict, test: dict) -> TestCurve:
    """Fill the plot labels, title and experiment source of a test's curve from its deck."""
    qx, dx, qy, dy = QUANTITIES[curve.test]
    units = deck.get("units")
    curve.x_label, curve.y_label = axis_label(qx, dx, units), axis_label(qy, dy, units)
    title = deck.get("title") or ""
    curve.title = f"{title} ({curve.test.replace('_', ' ')} test)" if title else curve.test
    curve.experiment_source = str((test.get("experiment") or {}).get("source") or "")
    return curve


def _friction(f, deck, test) -> TestCurve:
    pair = test["contact"]
    fn = _series(f, f"contact/{pair}/normal")
    ft = _series(f, f"contact/{pair}/tangential")
    disp = _series(f, f"nodes/{test['set']}/displacement").mean(axis=1)
    slide = np.linalg.norm(disp[:, :2], axis=1)
    sliding = (fn > 0.0) & (np.gradient(slide) > 1e-12 * max(float(slide.max()), 1e-300))
    mu = np.where(fn > 0.0, ft / np.where(fn > 0.0, fn, 1.0), np.nan)
    x, y = slide[sliding], mu[sliding]
    sc = {}
    if len(y):
        # skip the first 10 % of the slide (the start of sliding)
        steady = x >= x.min() + 0.1 * (x.max() - x.min())
        m = float(np.mean(y[steady])) if steady.any() else float(np.mean(y))
        sc = {"mu_mean": m, "oscillation_amplitude": float((y[steady].max() - y[steady].min()) / 2)
              if steady.any() else 0.0, "slide_distance": float(x.max() - x.min())}
    return TestCurve("friction", "slide distance", "mu", x, y, np.full_like(x, np.nan), sc)


def _tensile(f, deck, test) -> TestCurve:
    a = AXES[test.get("direction") or "x"]
    force = _series(f, f"reaction/{test['set']}/force")[:, a]
    d = _series(f, f"nodes/{test['set']}/displacement")[:, :, a].mean(axis=1)
    l0, b, t0 = float(test["length"]), float(test["width"]), float(test["thickness"])
    eps = np.log((l0 + d) / l0)
    t = t0 * l0 / (l0 + d)
    sigma = np.abs(force) / (b * t)
    keep = eps > 0.0
    x, y = eps[keep], sigma[keep]
    sc = {}
    if len(y):
        k = int(np.argmax(y))
        sc = {"peak_stress": float(y[k]), "strain_at_peak": float(x[k]), "max_strain": float(x.max())}
    local = (np.maximum.accumulate(_series(f, "test/eps2_max")[keep])
             if "test/eps2_max" in f["histories"] else None)
    return TestCurve("tensile", "eps_ln", "sigma_T", x, y, np.full_like(x, np.nan), sc, local)


def _bending(f, deck, test) -> TestCurve:
    t = _series(f, "time")
    pc = _series(f, f"nodes/{test['clamp']}/position").mean(axis=1)
    pt = _series(f, f"nodes/{test['tip']}/position").mean(axis=1)
    grav = np.asarray(((deck.get("loads") or {}).get("gravity") or {}).get("acceleration")
                      or [0.0, 0.0, 0.0], float)
    g = float(np.linalg.norm(grav))
    down = grav / g if g > 0 else np.array([0.0, 0.0, -1.0])
    chord = pt - pc
    drop = chord @ down
    horiz = np.linalg.norm(chord - drop[:, None] * down, axis=1)
    angle = np.degrees(np.arctan2(drop, horiz))
    length = float(test["length"])
    masses = (json.loads(f["summary"].attrs.get("physical_mass_per_part", "{}"))
              if "summary" in f else {})
    sc = {"chord_angle": float(angle[-1])}
    if masses:
        fl = g * sum(masses.values()) / length
        th = math.radians(angle[-1])
        sc["weight_per_length"] = fl
        sc["B_at_41.5deg"] = fl * length ** 3 / 8.0
        if th > 0:
            sc["B_peirce"] = fl * length ** 3 * math.cos(th / 2) / (8.0 * math.tan(th))
    return TestCurve("bending", "time", "chord_angle", t, angle, np.full_like(t, np.nan), sc)


def _picture_frame(f, deck, test) -> TestCurve:
    """Machine force by virtual work: F_m = dW/dd, W the work of the ties (the external work
    of a deck without other loads), d the pulled bar's displacement."""
    a = AXES[test.get("direction") or "y"]
    d = np.abs(_series(f, f"tool/{test['tool']}/displacement")[:, a])
    w = _series(f, "energy/external")
    keep = np.concatenate([[False], np.diff(d) > 1e-12 * max(float(d.max()), 1e-300)])
    d, w = d[keep], w[keep]
    force = np.gradient(w, d) if len(d) > 1 else np.zeros_like(d)
    L = float(test["length"])
    cos_a = np.clip((np.sqrt(2) * L + d) / (2 * L), -1, 1)
    theta = np.pi / 2 - 2 * np.arccos(cos_a)
    # virtual work of a uniform shear: F = V tau(theta) dtheta/dd, tau = G tan(theta),
    # dtheta/dd = 1 / (L sin a): the sensitivity dF/dG at fixed theta
    vol = float(test["width"]) * L * float(test["thickness"])
    sin_a = np.sqrt(np.maximum(1.0 - cos_a ** 2, 1e-30))
    gain = vol * np.tan(theta) / (L * sin_a)
    sc = {"max_shear_angle_deg": float(np.degrees(theta).max()) if len(d) else 0.0,
          "max_machine_force": float(force.max()) if len(d) else 0.0}
    return TestCurve("picture_frame", "head displacement", "machine force", d, force,
                     np.full(len(d), np.nan), sc, np.degrees(theta), gain)


def experiment_legend(curve: TestCurve) -> str:
    return f"experiment ({curve.experiment_source})" if curve.experiment_source else "experiment"


def write_outputs(curve: TestCurve, out_dir) -> tuple[Path, Path]:
    """<test>.csv and <test>.png (simulated against experiment) in out_dir."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    csv_path = out / f"{curve.test}.csv"
    with open(csv_path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([curve.x_name, curve.y_name, "experiment"])
        w.writerows(curve.rows())
    png = out / f"{curve.test}.png"
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(curve.x, curve.y, label="afpform")
    if np.isfinite(curve.experiment).any():
        ax.plot(curve.x, curve.experiment, "--", label=experiment_legend(curve))
    ax.set_xlabel(curve.x_label or curve.x_name)
    ax.set_ylabel(curve.y_label or curve.y_name)
    ax.set_title(curve.title or curve.test, fontsize=9)
    ax.legend()
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    plt.close(fig)
    return csv_path, png
