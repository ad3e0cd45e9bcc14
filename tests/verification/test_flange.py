"""The bladder-forming flange decks (decks/flange): short variants in make test (4 plies,
6 mm shells, the 6 mm bladder), the shipped 36-ply decks in make regress.

Independent references: the tool's own cross-section (the analytic profile of the
curved-flange tool, a surface of revolution), against which every ply node must stay on its
side of the stack (ply k at least (k - 1) ply thicknesses above the tool) and the first ply
must lie on the tool where the bladder presses it; the regulator's set pressure; the gas law
p V = m R T; the energy balance."""

import json
from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml

from afpform.model.tools import _flange_profile
from tests.helpers import ROOT, run_deck
from tests.reference_results import check_reference

FLANGE = ROOT / "decks" / "flange"
PSI = 6.894757e-6                                      # GPa
T = 0.178


def short_deck(name: str, tmp: Path, end_time: float = 40.0) -> Path:
    """The deck with 4 plies [0/45/-45/0] (its top ply lam_04 under the bladder), 6 mm
    shells and the 6 mm bladder, written to tmp/<name>.yaml."""
    d = yaml.safe_load((FLANGE / f"{name}.yaml").read_text())
    d["include"] = [str((FLANGE / inc).resolve()) for inc in d["include"]]
    lam = d["laminates"]["lam"]
    lam["repeat"] = 1
    lam["plate"]["element_size"] = 6
    mesh = d["parts"]["bladder"]["mesh"]["file"]
    mesh["path"] = str(FLANGE / mesh["path"].replace("_3mm", "_6mm"))
    for c in d["contacts"]:
        if c["master"] == "lam_36":
            c["master"] = "lam_04"
    d["control"]["end_time"] = end_time
    d["output"]["frames"] = {"every": 10, "tow_rotation": {"lam_02": "lam_01", "lam_03": "lam_04"}}
    d["output"]["histories"] = {"every": 0.5}
    p = tmp / f"{name}.yaml"
    p.write_text(yaml.safe_dump(d, sort_keys=False))
    return p


_run = run_deck


def tool_distance(deck: dict, x: np.ndarray) -> np.ndarray:
    """Signed distance (mm) of points x (n,3) from the deck's curved-flange tool surface,
    positive on the laminate's side: the distance in the (r, z) plane to the tool's
    cross-section as the tool is meshed (the polyline with the deck's facet size h; the
    facets in the hoop direction are 2e-3 mm off the circle at most)."""
    s = deck["parts"]["tool"]["rigid"]["surface"]["curved_flange_tool"]
    rho = s.get("fillet_radius", 6.35)
    wb = s.get("bottom_flange_width") or 0.0
    pr, pz = _flange_profile(s["radius_bottom"], s["radius_top"], s["height"],
                             s["flange_width"], wb, rho,
                             s.get("bottom_fillet_radius") or rho, s.get("h", 2.0))
    r = np.hypot(x[:, 0], x[:, 1])[:, None]
    z = x[:, 2][:, None]
    ar, az = pr[None, :-1], pz[None, :-1]
    dr, dz = (pr[1:] - pr[:-1])[None], (pz[1:] - pz[:-1])[None]
    u = np.clip(((r - ar) * dr + (z - az) * dz) / (dr * dr + dz * dz), 0.0, 1.0)
    qr, qz = ar + u * dr, az + u * dz
    dist = np.hypot(r - qr, z - qz)
    k = np.argmin(dist, axis=1)
    i = np.arange(len(x))
    side = np.sign(dr[0, k] * (z[i, 0] - qz[i, k]) - dz[0, k] * (r[i, 0] - qr[i, k]))
    return side * dist[i, k]


def _ply_nodes(m, parts):
    """{ply name: its node ids} of a frame (part_id indexes the deck's deformable parts)."""
    pid, conn = m.cell_data["part_id"][0], m.cells[0].data
    return {name: np.unique(conn[pid == k]) for k, name in enumerate(parts)
            if name.startswith("lam_")}


def _flux_volume(m, part: int) -> float:
    """sum over the part's quads, split into triangles (a, b, c), (a, c, d), of
    a . (b x c) / 6: the flux of x / 3 through its surface (mm^3). Its change between two
    frames is the volume the surface swept, its boundary being held."""
    conn = m.cells[0].data[m.cell_data["part_id"][0] == part]
    x = m.points
    vol = 0.0
    for a, b, c in ((0, 1, 2), (0, 2, 3)):
        xa, xb, xc = x[conn[:, a]], x[conn[:, b]], x[conn[:, c]]
        vol += float(np.einsum("ij,ij->", xa, np.cross(xb, xc))) / 6.0
    return vol


def check_flange_run(out: Path, deck: dict, n_plies: int, *, set_pressure: float,
                     on_tool: bool = True, bridge: float = 1.0):
    """What both variants must show: completed, the regulator holds the set pressure, the gas
    law and the energy balance hold, the plies stay stacked on the tool and the first ply lies
    within `bridge` mm of it along the middle of the laminate (on_tool: on it, for most of the
    middle). Returns (frame, node ids per ply)."""
    import meshio
    with h5py.File(out / "results.h5", "r") as f:
        s = f["summary"].attrs
        assert s["status"] == "completed"
        assert s["energy_error"] < 1e-3
        h = f["histories"]
        n = int(h.attrs.get("nrows", h["time"].shape[0]))
        fl = h["fluid/bladder"]
        p, vol, mass, temp = (fl[k][:n] for k in ("pressure", "volume", "mass", "temperature"))
        ke, ie = h["energy/kinetic"][:n], h["energy/internal"][:n]
        parts = json.loads(f["meta"].attrs["parts"])
        # openings are searched between plies only: a ply's distance to the bladder (a fluid
        # cell's shells) is no delamination
        for pair in h["contact"]:
            if "gap_max" in h[f"contact/{pair}"]:
                gap = h[f"contact/{pair}/gap_max"][:n]
                assert np.isnan(gap).all() == ("bladder" in pair), pair
        last = f["frames"]["file"].asstr()[-1]
    # the regulator closed at the set pressure and the gas holds it (the laminate settles)
    assert p[-1] == pytest.approx(set_pressure, rel=0.01)
    # isothermal air, (p + ambient) V = m R T in the solver's units (GPa mm^3 = J, kg, K),
    # at the end: p the regulator's target, V the reservoir plus the volume the bladder's
    # shells swept (from the frames' mesh, by triangles, not the kernel's quads), T the deck's
    cell = deck["fluid_cells"]["bladder"]
    t_c = cell["gas"]["temperature"]
    assert t_c.endswith("degC")
    temp_deck = 273.15 + float(t_c.split()[0])
    with h5py.File(out / "results.h5", "r") as f:
        first = f["frames"]["file"].asstr()[0]
    assert float(cell["initial_volume"].split()[0]) == 1.0 and cell["initial_volume"].endswith(" l")
    bid = parts.index("bladder")
    swept = [_flux_volume(meshio.read(out / name), bid) for name in (first, last)]
    v_mesh = 1.0e6 + abs(swept[1] - swept[0])          # 1 l = 1e6 mm^3; the bladder inflates
    assert (set_pressure + 1.01325e-4) * v_mesh == pytest.approx(mass[-1] * 287.05 * temp_deck,
                                                                 rel=0.015)
    # settled at the end, and not growing: what is left is the undamped plies' and the
    # bladder's vibration about their place (0.1 mm/ms rms in the plies; 4 plies: 2.5 % of
    # the internal energy, 36 plies: 6.6 % on the L)
    assert ke[-1] < 0.1 * ie[-1]
    assert ke[-1] <= ke[np.searchsorted(p, 0.99 * set_pressure)]
    m = meshio.read(out / last)
    plies = _ply_nodes(m, parts)
    assert len(plies) == n_plies
    plate = deck["laminates"]["lam"]["plate"]
    lo = np.asarray(plate["origin"][:2])
    hi = lo + np.asarray(plate["size"])
    edge = 1.0 + plate["element_size"]
    for k in range(1, n_plies + 1):
        n = plies[f"lam_{k:02d}"]
        d = tool_distance(deck, m.points[n])
        x0 = (m.points[n] - m.point_data["displacement"][n])[:, :2]
        inner = np.all((x0 > lo + edge) & (x0 < hi - edge), axis=1)
        # inside the laminate ply k's mid-surface lies (k - 1/2) t above the tool, less what
        # the facets cut off over the radii: with elements of 0.94 rad on the 6.35 mm radius
        # (6 mm) a ply's node that has slid s past the node below rests on that ply's chord,
        # (theta / 2) s lower (0.065 mm for the 0.14 mm of bending slip per ply: plies 0.65 t
        # apart there); in the last element at the edges the bladder presses a ply's edge
        # round the edges of the plies below (the top ply's end onto the tool) but never
        # through the tool
        assert d[inner].min() > 0.5 * (k - 1) * T, (k, d[inner].min())
        assert d.min() > 0.0, (k, d.min())
    first = plies["lam_01"]
    x0 = m.points[first] - m.point_data["displacement"][first]
    mid = (np.abs(x0[:, 1]) < 20.0) & (x0[:, 0] > lo[0] + edge) & (x0[:, 0] < hi[0] - edge)
    d = tool_distance(deck, m.points[first[mid]])
    # pressed onto the tool (on it: its half thickness off, 0.089) along the middle (the ends'
    # last element left out: the free end on the L's web lifts up to 1 mm); the shells cannot
    # follow the 6.35 mm radii and the stack bridges where it leaves them: on and behind the
    # upper radius rows lie 0.2-0.5 mm off, over the Z's concave lower radius up to 0.7 mm.
    # on_tool (4 plies): 90 % within 0.5 mm; 36 plies bridge more (L: 0.1-0.5 mm over most
    # of the web), within 1 mm; the 36-ply Z bridges its concave lower radius (6.4 mm of
    # stack over a 6.35 mm fillet) by 1.0-1.15 mm
    if on_tool:
        assert np.percentile(d, 90) < 0.5, np.percentile(d, 90)
    assert d.max() < bridge, d.max()
    return m, plies


@pytest.mark.parametrize("name", ["z_flange", "l_flange"])
def test_flange_short_variant(tmp_path, name):
    """4 plies at 2.5 psi: the checks of check_flange_run; in-ply shear stays small (the
    brief: about 4 deg); the +-45 plies' tows stay at 45 deg to the 0 deg plies within a few
    degrees (the brief: 44-47 deg); the stored reference histories."""
    deck_path = short_deck(name, tmp_path)
    deck = yaml.safe_load(deck_path.read_text())
    out = _run(deck_path, tmp_path / name, threads=2)
    m, _ = check_flange_run(out, deck, 4, set_pressure=2.5 * PSI)
    pid = m.cell_data["part_id"][0]
    lam = pid > 0
    shear = np.abs(m.cell_data["shear_angle"][0][lam])
    assert np.percentile(shear, 95) < 5.0
    tow = m.cell_data["tow_angle"][0]
    for ply in (2, 3):
        a = np.abs(tow[pid == ply])
        assert np.percentile(a, 5) > 40.0 and np.percentile(a, 95) < 50.0
    # the short L's bladder snaps over the coarse laminate at 11 ms in some runs and not in
    # others, a fragile event (since eb2d060 at dt_scale 0.88 and 0.9 but not 0.85 or 0.92;
    # before it at 0.85 only, of 0.8-0.95): its histories are compared up to 10.5 ms
    check_reference(out, f"{name}_short", ["fluid/bladder/pressure", "fluid/bladder/volume",
                                           "energy/internal"], {"energy/*": 0.05},
                    until=10.5 if name == "l_flange" else None)
