"""The stamping validation decks (decks/validation): short variants in make test (15 mm
shells, 2 plies), the full decks in make regress.

Independent references: the energy balance; the draw-in of the fibres through the pole,
which for inextensible fibres is the length of the taut path over the punch, across the
clearance and over the die's entry radius minus the plan distance it covers (computed here
from the tool geometry); the position of the formed laminate at the pole (the punch's)."""

from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml

from tests.helpers import ROOT, run_deck

SHORT_UNTIL = 80.0     # ms: the short variants' reference histories end here (see their tests)
DS_SETTLE = 100.0      # ms: the Double Sine's settling stage before its stroke
VAL = ROOT / "decks" / "validation"


def short_deck(name: str, tmp: Path, plies: int = 2, h: float = 15.0, counts=None,
               **extra) -> Path:
    """The deck with `plies` plies (the lower ones; sets, contacts and the upper tools moved
    down to the new top ply, ply pairs two-way) and about h mm shells (n, n - 1, ... a side,
    as the deck's, or `counts` elements a side, one per ply), written to tmp/name.yaml;
    extra: dotted key paths set to values."""
    d = yaml.safe_load((VAL / f"{name}.yaml").read_text())
    d["include"] = [str((VAL / inc).resolve()) for inc in d["include"]]
    drop = [f"ply{k}" for k in range(plies + 1, 5)]
    top = f"ply{plies}"
    dz = -0.5 * (4 - plies)                            # the top ply sits that much lower
    for p in drop:
        del d["parts"][p]
    n = int(round(300.0 / h))
    shift = [0, -1, 1, 0][4 - plies:]                  # as the deck's, the top ply even
    for k in range(1, plies + 1):
        m = n + shift[k - 1] if counts is None else counts[k - 1]
        d["parts"][f"ply{k}"]["mesh"]["plate"]["elements"] = [m, m]
    for s in d["sets"].values():
        s["part"] = top if s["part"] in drop + ["ply4"] else s["part"]
    kept = []
    for c in d["contacts"]:
        if c["slave"] == "ply4" and c["master"] in ("punch", "blankholder"):
            kept.append(dict(c, slave=top))
        elif c["slave"] not in drop and c["master"] not in drop:
            # ply on ply: two-way on the coarse short mesh (a 15 mm facet sags 0.44 mm over
            # the punch, more than the gap between the plies; the full deck's are one-way)
            kept.append(dict(c, two_way=True) if c["master"].startswith("ply") else c)
    d["contacts"] = kept
    for tool in ("punch", "blankholder"):
        surf = next(iter(d["parts"][tool]["rigid"]["surface"].values()))
        if "clearance" in surf:                        # double sine: a thinner closed tool
            surf["clearance"] = surf["clearance"] + dz
        else:                                          # hemisphere: the same end position
            o = list(surf.get("origin", [0, 0, 0]))
            surf["origin"] = [o[0], o[1], o[2] + dz]
            if tool == "punch":
                uz = d["parts"]["punch"]["rigid"]["motion"]["uz"]
                uz["scale"] = uz["scale"] - dz
    for k, v in extra.items():
        cur = d
        keys = k.split(".")
        for key in keys[:-1]:
            cur = cur[key]
        cur[keys[-1]] = v
    p = tmp / f"{name}.yaml"
    p.write_text(yaml.safe_dump(d, sort_keys=False))
    return p


def quarter_deck(name: str, full: Path, tmp: Path) -> Path:
    """The shipped quarter deck `name` (decks/validation) over the deck `full` (a short
    variant from short_deck, even element counts): its plies (those of `full`) on the quarter
    x, y >= 0 with half the elements, its sets, mirror conditions and histories, written to
    tmp/name.yaml."""
    q = yaml.safe_load((VAL / f"{name}.yaml").read_text())
    f = yaml.safe_load(full.read_text())
    q["include"] = [str(full.resolve())]
    plies = [p for p in f["parts"] if p.startswith("ply")]
    for p in [p for p in q["parts"] if p.startswith("ply")]:
        del q["parts"][p]
    for p in plies:
        plate = f["parts"][p]["mesh"]["plate"]
        m = plate["elements"][0]
        assert m % 2 == 0, "the quarter needs a node row on each mirror plane"
        q["parts"][p] = {"mesh": {"plate": {"size": [150, 150], "elements": [m // 2, m // 2],
                                            "origin": [0, 0, plate["origin"][2]]}}}
    for s in q["sets"].values():
        if s and s.get("part") == "ply4":
            s["part"] = plies[-1]
    p = tmp / f"{name}.yaml"
    p.write_text(yaml.safe_dump(q, sort_keys=False))
    return p


_run = run_deck


def _series(f, name):
    h = f["histories"]
    n = int(h.attrs.get("nrows", h[name].shape[0]))
    return np.asarray(h[name][:n])


def assert_tools_supply(f, until: float | None = None) -> float:
    """The work that the rigid tools and gravity supply (energy/tools + energy/gravity; the
    decks have no other loads, and their constraints do no work) is what the external work
    counts plus what the contacts took out on the way (contact dissipation, released tack):
    a conservation law, computed from the tools' motion on one side and the nodes' on the
    other. The difference is the penalty energy stored in the contacts, never negative, plus
    the discretisation's: the used part may exceed the supplied one by at most 1 % of the
    largest supply at any output time (a contact whose switching forces do net work breaks
    it: the 2 mm Double Sine quarter's closing pockets on d2c7686 dissipated 2.41 J in the
    ply pairs against 0.08 J of external work). until: the rows up to that time only.
    Returns the largest (used - supplied) / supply."""
    keep = _series(f, "time") <= (np.inf if until is None else until + 1e-9)
    sup = (_series(f, "energy/tools") + _series(f, "energy/gravity"))[keep]
    used = (_series(f, "energy/external") + _series(f, "energy/contact_dissipation")
            + _series(f, "energy/cohesive"))[keep]
    scale = np.abs(sup).max()
    over = float((used - sup).max() / scale)
    assert over < 0.01, over
    return over


def taut_path_draw_in(R_punch, z_centre, r_fillet, x_fillet, z_fillet, a_off, b_off):
    """Draw-in of an inextensible fibre in the plane y = 0 at full depth: the taut path from
    the pole under the punch circle A (centre (0, z_centre), radius a = R + a_off), along the
    inner tangent to the die's entry circle B (centre (x_fillet, z_fillet), radius
    b = r_fillet + b_off), over B to its top (x = x_fillet), then flat. Leaving A at the
    angle tA (from the pole, direction (cos tA, sin tA)), the path turns back by tA over B:
    length (a + b) tA + s (s the free span); draw-in = length - x_fillet, the plan distance
    those pieces cover."""
    from scipy.optimize import brentq
    a, b = R_punch + a_off, r_fillet + b_off
    c1, c2 = np.array([0.0, z_centre]), np.array([x_fillet, z_fillet])

    def side(tA):                   # signed distance of B's centre right of the line, minus b
        p = c1 + a * np.array([np.sin(tA), -np.cos(tA)])
        t = np.array([np.cos(tA), np.sin(tA)])
        w = c2 - p
        return -(t[0] * w[1] - t[1] * w[0]) - b
    tA = brentq(side, 1e-9, np.pi / 2 + 0.1)        # the wall leans at most a little back
    p = c1 + a * np.array([np.sin(tA), -np.cos(tA)])
    s = (c2 - p) @ np.array([np.cos(tA), np.sin(tA)])
    return (a + b) * tA + s - x_fillet


def test_taut_path_with_a_vertical_wall():
    """Geometry check of the reference: punch A (R 50 about the origin) and entry circle B
    (r 10 about (60, 20)) share the vertical tangent x = 50: the path is a quarter of A, the
    20 mm wall and a quarter of B, covering 60 mm in plan."""
    d = taut_path_draw_in(50.0, 0.0, 10.0, 60.0, 20.0, 0.0, 0.0)
    assert d == pytest.approx(np.pi * 60.0 / 2 + 20.0 - 60.0, rel=1e-6)


def test_hemisphere_short_variant_forms_to_full_depth(tmp_path):
    """15 mm shells, 2 plies: the energy balances; the top ply reaches the punch's pole; the
    fibres through the pole draw in as inextensible fibres over the tools would (within
    10 %), far more than across the fibres; the forming fields are in the frames; afpform
    compare on the shipped areas gives the symmetric angles."""
    import meshio
    out = _run(short_deck("hemisphere", tmp_path), tmp_path / "hemi")
    with h5py.File(out / "results.h5", "r") as f:
        assert f["summary"].attrs["status"] == "completed"
        assert f["summary"].attrs["energy_error"] < 0.01
        dx = 0.5 * (_series(f, "nodes/top_xmin/draw_in")[-1].mean()
                    + _series(f, "nodes/top_xmax/draw_in")[-1].mean())
        dy = 0.5 * (_series(f, "nodes/top_ymin/draw_in")[-1].mean()
                    + _series(f, "nodes/top_ymax/draw_in")[-1].mean())
        last = f["frames"]["file"].asstr()[-1]
        # to 80 ms, where this coarse deck is reproducible (as its reference histories):
        # supplied - used never below 0; 1.3e-3 J of 0.078 J at 56 ms, 0.012 J at 57 ms while
        # the punch's force jumps from 3.7 to 13 N (stored in the contact), 2.0e-3 J at 80 ms.
        # After it the coarse flange snaps: under rounding-level changes of the code the law
        # held to the end (1.2 % of 0.536 J) in one run and broke by 5.9 % at 109 ms in another
        # (used 0.027 J over supplied: a contact pump in the snap; docs/validation.md)
        assert_tools_supply(f, until=SHORT_UNTIL)
    # top ply of two: 0.115 from the punch; at the fillet 0.115 + 0.23 above the die
    # full depth: the pole at 1.85 - 65.2 = -63.35, the punch centre at z = 0.15; the top
    # ply (of two) 0.115 from the punch and 0.115 + 0.23 above the die's entry radius
    ref = taut_path_draw_in(63.5, 0.15, 10.0, 77.5, -10.0, 0.115, 0.345)
    assert dx == pytest.approx(ref, rel=0.10), (dx, ref)
    assert dy < 0.7 * dx
    m = meshio.read(out / last)
    for k in ("wrinkle", "shear_angle", "eps2"):
        assert k in m.cell_data
    for k in ("draw_in", "ply_slip", "contact_gap"):
        assert k in m.point_data
    top = np.unique(m.cells[0].data[m.cell_data["part_id"][0] == 1])
    pole = top[np.argmin(np.linalg.norm(m.points[top, :2], axis=1))]
    assert m.points[pole, 2] == pytest.approx(1.85 - 65.2 - 0.115, abs=0.3)
    # the shipped areas (on the top ply, 40 mm squares for 15 mm shells): the model is
    # mirror symmetric about x = 0 and y = 0, so on those lines the projected fibre stays
    # along x (0 deg; the drift of the blank along the fibres breaks it a little); at 45 deg
    # to the fibres it turns the way the kinematic draping does (negative), further out more
    from afpform.post.compare import compare_results
    areas = (VAL / "hemisphere_areas.csv").read_text().replace(", 8, ply4", ", 40, ply2")
    (tmp_path / "areas.csv").write_text(areas)
    rows = {r.name: r for r in compare_results(out, tmp_path / "areas.csv").rows}
    for name, r in rows.items():
        if r.n_elements and (name.endswith("_f0") or name.endswith("_f90")):
            assert abs(r.mean) < 3.0, (name, r.mean)
    assert rows["p54_f45"].mean < rows["p36_f45"].mean < 0.0
    # its stored reference histories (a snapshot of this coarse, chaotic deck): make regress,
    # tests/regress/test_validation_short.py


def test_hemisphere_quarter_deck_forms_as_the_full_deck(tmp_path):
    """hemisphere_quarter.yaml over the short variant (15 and 13.6 mm shells, 2 plies, even
    counts so that both plies have node rows on the mirror planes), to 70 ms of the 120 (58 %
    of the stroke): its top ply draws in as far as the full model's along and across the
    fibres, and its energies are a quarter of the full model's (the full model is mirror
    symmetric up to the rounding of its sums; the mirror conditions are the only
    difference). On this coarse mesh the two part later, when the flange wrinkles: the
    quarter's wrinkles must be mirror symmetric, the full model's need not (at 120 ms the
    edges across the fibres moved out 3.5 mm in the full model, 10 mm in the quarter; on 5 mm
    shells both forms agree to the end, docs/validation.md "Quarter model"). The draw-in at
    the corner of a mirror edge and the free edge is the free edge's (mirror edges are no
    free boundary)."""
    full = short_deck("hemisphere", tmp_path, counts=(22, 20), **{"control.end_time": 70})
    (tmp_path / "q").mkdir()
    quarter = quarter_deck("hemisphere_quarter", full, tmp_path / "q")
    out_f = _run(full, tmp_path / "full")
    out_q = _run(quarter, tmp_path / "quarter")
    with h5py.File(out_f / "results.h5", "r") as f, h5py.File(out_q / "results.h5", "r") as g:
        assert g["summary"].attrs["status"] == "completed"
        assert g["summary"].attrs["energy_error"] < 0.01
        dx_f = [_series(f, f"nodes/top_{e}/draw_in")[-1].mean() for e in ("xmin", "xmax")]
        dy_f = [_series(f, f"nodes/top_{e}/draw_in")[-1].mean() for e in ("ymin", "ymax")]
        dx_q = _series(g, "nodes/top_xmax/draw_in")[-1]
        dy_q = _series(g, "nodes/top_ymax/draw_in")[-1]
        ux_q = _series(g, "nodes/top_xmax/displacement")[-1][:, 0]
        ie_f, ie_q = (_series(h, "energy/internal")[-1] for h in (f, g))
        we_f, we_q = (_series(h, "energy/external")[-1] for h in (f, g))
    assert dx_q == pytest.approx(-ux_q, abs=1e-9)          # the corner node too
    assert np.mean(dx_f) > 8.0
    assert dx_q.mean() == pytest.approx(np.mean(dx_f), abs=0.5), (dx_q, dx_f)
    assert dy_q.mean() == pytest.approx(np.mean(dy_f), abs=0.5), (dy_q, dy_f)
    assert 4 * ie_q == pytest.approx(ie_f, rel=0.05)
    assert 4 * we_q == pytest.approx(we_f, rel=0.05)


def sine_arc(wavelength, amplitude, x):
    """Arc length of the double sine die's centre section z = A cos kx (+ const) from 0 to x."""
    from scipy.integrate import quad
    k = 2 * np.pi / wavelength
    return quad(lambda t: np.sqrt(1 + (amplitude * k * np.sin(k * t)) ** 2), 0, x, limit=200)[0]


def sine_path_position(wavelength, amplitude, s):
    """Where (x) a point of an inextensible fibre on the centre section ends, s its initial
    distance from the centre: sine_arc(x) = s."""
    from scipy.optimize import brentq
    return brentq(lambda x: sine_arc(wavelength, amplitude, x) - s, 0.0, s) if s > 0 else 0.0


def test_double_sine_short_variant_follows_the_tool(tmp_path):
    """15 mm shells, 2 plies on the Double Sine (the punch's clearance the 2-ply stack): the
    energy balances and the tools supply what the run used; in the punch zone (r < 112) the
    laminate lies on the die (vertical gap of the bottom ply's nodes 0.115 +- 0.5); the
    top ply's nodes on the centre fibre, out to the edge under the blankholder, end where
    an inextensible fibre on the die's centre section would (the taut path: within 0.6 mm,
    4 % of an element), and so the edges' draw-in histories are that fibre's draw-in, less
    the centre fibre's elongation (from its deformed length in the last frame), within the
    same 0.6 mm."""
    import meshio
    out = _run(short_deck("double_sine", tmp_path), tmp_path / "ds")
    lam, A = 159.59, 12.7
    with h5py.File(out / "results.h5", "r") as f:
        assert f["summary"].attrs["status"] == "completed"
        assert f["summary"].attrs["energy_error"] < 0.01
        dx = 0.5 * (_series(f, "nodes/top_xmin/draw_in")[-1].mean()
                    + _series(f, "nodes/top_xmax/draw_in")[-1].mean())
        last = f["frames"]["file"].asstr()[-1]
        # to 180 ms (the reproducible part, as its reference histories): used - supplied at
        # most 0.2 % of the supply, the settling stage within 0.3 %; when the tools close
        # (200-220 ms) the squeezed stack stored 0.027 J (12 % of 0.227 J) in one run
        assert_tools_supply(f, until=DS_SETTLE + SHORT_UNTIL)
    ref = 150.0 - sine_path_position(lam, A, 150.0)
    m = meshio.read(out / last)
    pid, conn = m.cell_data["part_id"][0], m.cells[0].data
    # an inextensible fibre on the die's centre section draws in ref at the edge; the
    # blankholder holds the outer zone on the die, so the top ply's centre fibre does, less
    # its elongation (the mean fibre strain of the element rows beside it times 150 mm; a
    # chord polyline through the nodes would read the chords' shortfall on the curved die,
    # about 0.2 mm, as a shortening)
    Xc = (m.points - m.point_data["displacement"])[conn].mean(axis=1)
    row = (pid == 1) & (np.abs(Xc[:, 1]) < 15.0) & (Xc[:, 0] > 0)
    eps1 = float(m.cell_data["eps1"][0][row].mean())
    assert abs(eps1) < 0.01, eps1                               # nearly inextensible fibres
    assert dx == pytest.approx(ref - eps1 * 150.0, abs=0.6), (dx, ref, eps1)
    top = np.unique(conn[pid == 1])
    X = m.points[top] - m.point_data["displacement"][top]
    fibre = np.flatnonzero((np.abs(X[:, 1]) < 1.0) & (X[:, 0] > 0))
    assert X[fibre, 0].max() == pytest.approx(150.0, abs=1e-6)  # out to the edge
    k = 2 * np.pi / lam
    bottom = np.unique(conn[pid == 0])
    x = m.points[bottom]
    inner = np.hypot(x[:, 0], x[:, 1]) < 100.0
    gap = x[inner, 2] - A * (np.cos(k * x[inner, 0]) + np.cos(k * x[inner, 1]))
    assert np.abs(gap - 0.115).max() < 0.5
    assert len(fibre) >= 10                         # the punch zone and the outer zone
    for i in fibre:
        assert m.points[top[i], 0] == pytest.approx(sine_path_position(lam, A, X[i, 0]),
                                                    abs=0.6), X[i, 0]
    # its stored reference histories (a snapshot of this coarse, chaotic deck): make regress,
    # tests/regress/test_validation_short.py
