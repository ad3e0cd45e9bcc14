"""Laminate results against closed forms: the wrinkle indicator (zero on smooth surfaces of
any curvature, the slope angle atan(2 pi a / lambda) of a short wave), draw-in of a rigidly
moved and of a uniformly contracted plate, and ply-to-ply slip of sliding plies."""

import numpy as np
import pytest

from afpform.model.build import add_shell_contact
from afpform.model.mesh import add_imperfection, plate_mesh, remove_elements
from afpform.physics.contact.pairs import friction_row
from afpform.solver.forming_fields import (
    FormingFields,
    boundary_normals,
    draw_in,
    rings_for,
    wrinkle_indicator,
)
from tests.helpers import STEEL_HEAD, UD_HEAD, ply_stack


def _plate(n=40, size=80.0):
    m = plate_mesh((size, size), elements=(n, n), origin=(-size / 2, -size / 2, 0.0))
    return m.x.copy(), m.conn


def test_wrinkle_indicator_is_zero_on_smooth_surfaces_of_any_curvature():
    x, conn = _plate()
    assert wrinkle_indicator(x, conn).max() < 1e-10                     # flat
    for R in (63.5, 200.0):                                             # a spherical cap
        xs = x.copy()
        xs[:, 2] = np.sqrt(R * R - x[:, 0] ** 2 - x[:, 1] ** 2)
        w = wrinkle_indicator(xs, conn)
        inner = np.linalg.norm(xs[conn].mean(axis=1)[:, :2], axis=1) < 30.0   # off the rim
        # the element normals themselves turn by h / R = 1.8 deg between neighbours; what is
        # left is the asymmetry of the plan grid on the flanks (28 deg slope at r = 30)
        assert w[inner].max() < 0.1 * np.degrees(2.0 / R), (R, w[inner].max())
    xc = x.copy()                                                       # a cylinder R 63.5
    xc[:, 2] = np.sqrt(63.5 ** 2 - x[:, 0] ** 2)
    inner = np.abs(xc[conn].mean(axis=1)[:, :2]).max(axis=1) < 30.0
    assert wrinkle_indicator(xc, conn)[inner].max() < 0.1 * np.degrees(2.0 / 63.5)


@pytest.mark.parametrize("amp", [0.05, 0.2])
def test_wrinkle_indicator_of_a_short_wave_is_its_slope_angle(amp):
    """z = a sin(2 pi x / lambda), lambda = 8 elements, wrinkle length 2 lambda: the smoothed
    normal is the mean normal (vertical), so the indicator is the wave's slope angle,
    largest at the zero crossings: the steepest element chord slope (10 % below
    atan(2 pi a / lambda) at 8 elements per wave). A wave three times longer than the wrinkle length counts
    as shape (12 % of its slope)."""
    x, conn = _plate(n=64)
    h = 80.0 / 64
    lam = 8 * h
    x[:, 2] = amp * np.sin(2 * np.pi * x[:, 0] / lam)
    w = wrinkle_indicator(x, conn, rings=rings_for(2 * lam, h))
    ref = np.degrees(np.arctan(2 * np.pi * amp / lam))
    z = x[conn, 2]                                 # the steepest element chord slope
    chord = np.degrees(np.arctan(np.abs(z[:, 1] - z[:, 0]).max() / h))
    assert w.max() == pytest.approx(chord, rel=0.03)
    assert chord == pytest.approx(ref, rel=0.12)        # 8 elements per wave: chord vs tangent
    long = 40.0                                                    # 32 elements
    x[:, 2] = amp * np.sin(2 * np.pi * x[:, 0] / long)
    inner = np.abs(x[conn].mean(axis=1)[:, 0]) < 20.0
    w = wrinkle_indicator(x, conn, rings=rings_for(long / 3, h))
    # Gaussian filter: a wave 3 L long keeps 1 - exp(-(0.246 x 2 pi / 3)^2 / 2) = 12 %
    assert w[inner].max() < 0.15 * np.degrees(np.arctan(2 * np.pi * amp / long))


def test_draw_in_of_a_translated_and_of_a_contracted_plate():
    m = plate_mesh((100.0, 60.0), elements=(20, 12))
    bnd = boundary_normals(m.x, m.conn)
    assert len(bnd[0]) == 2 * (20 + 12)

    class _M:                                 # draw_in needs only x0 and the node count
        x0 = m.x
        n_nodes = len(m.x)
    x = m.x + np.array([2.0, 0.0, 0.0])      # moved +x by 2
    d = draw_in(_M, x, bnd)
    xmin = np.isclose(m.x[:, 0], 0) & (m.x[:, 1] > 1) & (m.x[:, 1] < 59)
    xmax = np.isclose(m.x[:, 0], 100) & (m.x[:, 1] > 1) & (m.x[:, 1] < 59)
    ymid = np.isclose(m.x[:, 1], 0) & (m.x[:, 0] > 1) & (m.x[:, 0] < 99)
    assert np.allclose(d[xmin], 2.0) and np.allclose(d[xmax], -2.0)
    assert np.allclose(d[ymid], 0.0, atol=1e-12)
    corner = np.flatnonzero(np.isclose(m.x[:, 0], 0) & np.isclose(m.x[:, 1], 0))[0]
    assert d[corner] == pytest.approx(2.0 / np.sqrt(2.0))
    assert np.isnan(d[~np.isin(np.arange(len(m.x)), bnd[0])]).all()
    c = np.array([50.0, 30.0, 0.0])                                    # 10 % contraction
    d = draw_in(_M, c + 0.9 * (m.x - c), bnd)
    assert np.allclose(d[xmin], 5.0) and np.allclose(d[ymid], 3.0)


def test_mirror_edges_are_no_free_boundary():
    """A quarter plate with mirror planes x = 0 and y = 0 (node_mirror bits 1 and 2): only
    the edges x = 100 and y = 60 are free, and their corner nodes on a mirror plane keep the
    free edge's normal (a contraction about the origin draws them in by the full amount)."""
    m = plate_mesh((100.0, 60.0), elements=(20, 12))
    mirror = np.zeros(len(m.x), np.int64)
    mirror[np.isclose(m.x[:, 0], 0)] |= 1
    mirror[np.isclose(m.x[:, 1], 0)] |= 2
    nodes, nrm = boundary_normals(m.x, m.conn, mirror)
    assert len(nodes) == 21 + 13 - 1
    on_x = np.isclose(m.x[nodes, 0], 100.0) & ~np.isclose(m.x[nodes, 1], 60.0)
    on_y = np.isclose(m.x[nodes, 1], 60.0) & ~np.isclose(m.x[nodes, 0], 100.0)
    assert np.allclose(nrm[on_x], [1, 0, 0]) and np.allclose(nrm[on_y], [0, 1, 0])
    assert on_x.sum() == 12 and on_y.sum() == 20

    class _M:
        x0 = m.x
        n_nodes = len(m.x)
    d = draw_in(_M, 0.9 * m.x, (nodes, nrm))
    assert np.allclose(d[nodes[on_x]], 10.0) and np.allclose(d[nodes[on_y]], 6.0)


def test_deck_mirror_planes_fix_their_dofs_and_meet_at_one_node(tmp_path):
    """fix: xsymm / ysymm fix (ux, ry, rz) / (uy, rx, rz) and mark the nodes' mirror bits;
    where the planes meet, rz fixed twice is fixed once (its reaction in the first group);
    a prescribed motion over a fixed DOF stays an error."""
    from afpform.deck import load_deck
    from afpform.errors import DeckError
    from afpform.solver.setup import build_model
    text = STEEL_HEAD + """curves:
  pull: {x: [0, 1], y: [0, 1]}
parts:
  plate:
    mesh: {plate: {size: [40, 20], elements: [4, 2]}}
    section: {material: steel, thickness: 1.0}
sets:
  mx: {select: {plane: {point: [0, 0, 0], normal: [1, 0, 0]}}}
  my: {select: {plane: {point: [0, 0, 0], normal: [0, 1, 0]}}}
boundary:
  - {set: mx, fix: xsymm}
  - {set: my, fix: ysymm}
control: {end_time: 1}
"""
    p = tmp_path / "deck.yaml"
    p.write_text(text)
    model = build_model(load_deck(p))
    x = model.x0
    on_x, on_y = np.isclose(x[:, 0], 0), np.isclose(x[:, 1], 0)
    assert np.array_equal(model.node_mirror, on_x * 1 + on_y * 2)
    assert len(model.bc_node) == 3 * 3 + 3 * 5 - 1                 # rz of the corner once
    corner = int(np.flatnonzero(on_x & on_y)[0])
    at = model.bc_node == corner
    got = sorted(zip(model.bc_dof[at].tolist(), model.bc_group[at].tolist(), strict=True))
    assert got == [(0, 0), (1, 1), (3, 1), (4, 0), (5, 0)]
    p.write_text(text.replace("control:", "  - {set: my, prescribe: {dof: uy, type: velocity, "
                              "curve: pull}}\ncontrol:"))
    with pytest.raises(DeckError, match="uy of node .* is already constrained"):
        build_model(load_deck(p))


def test_ply_slip_is_the_relative_tangential_displacement_of_stacked_plies():
    model, nodes, elems = ply_stack(2, size=6.0, ne=6)
    add_shell_contact(model, nodes[1], elems[0], friction_row(0.3), name="1-0")
    add_shell_contact(model, nodes[0], elems[1], friction_row(0.3), name="0-1")
    ff = FormingFields(model)
    assert len(ff.points["node"]) == len(nodes[0]) + len(nodes[1])
    x = model.x0.copy()
    x[nodes[1]] += [0.3, -0.4, 0.0]                 # the top ply slides by 0.5
    x[nodes[0]] += [0.0, 0.0, -0.1]                 # the bottom one moves away (normal)
    s = ff.point_data(x)["ply_slip"]
    assert np.allclose(s[nodes[1]], 0.5) and np.allclose(s[nodes[0]], 0.5)
    x = model.x0 + [1.0, 2.0, 3.0]                  # rigid translation: no slip
    assert np.allclose(ff.point_data(x)["ply_slip"], 0.0, atol=1e-12)
    assert ff.cell_data(x)["wrinkle"].max() < 1e-10


def test_remove_elements_and_imperfection():
    m = plate_mesh((10.0, 10.0), elements=(10, 10))
    c = m.centres()
    r = remove_elements(m, (c[:, 0] < 2) & (c[:, 1] < 2))
    assert r.n_elements == 96 and r.n_nodes == 121 - 4          # the 2 x 2 corner: 4 private nodes
    assert np.allclose(r.centres(), c[~((c[:, 0] < 2) & (c[:, 1] < 2))])
    w = add_imperfection(m, 0.01, 4.0, seed=2)
    assert np.abs(w.x[:, 2]).max() == pytest.approx(0.01)
    assert np.allclose(w.x[:, :2], m.x[:, :2])                  # along the normal (z) only
    assert np.allclose(add_imperfection(m, 0.01, 4.0, seed=2).x, w.x)


def test_remove_everything_is_an_error():
    from afpform.model.mesh import MeshError
    m = plate_mesh((10.0, 10.0), elements=(2, 2))
    with pytest.raises(MeshError, match="takes away all 4 elements"):
        remove_elements(m, np.ones(4, bool))


DELAM_DECK = UD_HEAD + """curves:
  lift: {x: [0, 1, 2], y: [0, 1, 1]}
parts:
  bottom:
    mesh: {plate: {size: [24, 30], elements: [4, 6]}}
    section: {material: ud, thickness: 0.23}
  top:
    mesh: {plate: {size: [30, 30], elements: [6, 6], origin: [0, 0, 0.3]}}
    section: {material: ud, thickness: 0.23}
sets:
  base: {part: bottom, select: {all: true}}
  top_all: {part: top, select: {all: true}}
  top_left: {part: top, select: {box: {min: [-1, -1, -1], max: [14, 31, 1]}}}
  top_right: {part: top, select: {box: {min: [14, -1, -1], max: [31, 31, 1]}}}
boundary:
  - {set: base, fix: all}
  - {set: top_all, fix: [ux, uy, rx, ry, rz]}
  - {set: top_left, fix: [uz]}
  - {set: top_right, prescribe: {dof: uz, type: displacement, curve: lift, scale: 0.4}}
contacts:
  - {slave: top, master: bottom, friction: 0.2}
control: {end_time: 2}
output:
  frames: {every: 2}
  histories: {every: 0.5}
  progress: false
"""


def test_delamination_is_the_opening_between_plies(tmp_path):
    """Top ply lifted by 0.4 mm on one side: the opening is the mid-surface distance minus
    the two half thicknesses, 0.07 mm where it rests and 0.47 mm where it is lifted; where the
    top ply reaches beyond the bottom one (x > 24) there is no opening (NaN)."""
    import h5py
    import meshio

    from afpform.deck import load_deck
    from afpform.solver.run import run_deck
    p = tmp_path / "delam.yaml"
    p.write_text(DELAM_DECK)
    res = run_deck(load_deck(p), tmp_path / "out", progress=False)
    assert res.status == "completed"
    with h5py.File(tmp_path / "out" / "results.h5") as f:
        gmax = f["histories/contact/top-bottom/gap_max"][:]
        gmax_b = f["histories/contact/bottom-top/gap_max"][:]
        last = f["frames/file"][-1].decode()
    assert gmax[0] == pytest.approx(0.07, abs=1e-9)
    assert gmax[-1] == pytest.approx(0.47, abs=1e-6)
    assert gmax_b[-1] == pytest.approx(0.47, abs=1e-6)
    m = meshio.read(tmp_path / "out" / last)
    d = m.point_data["delamination"]
    x0 = m.points - m.point_data["displacement"]
    top = x0[:, 2] > 0.1
    right = top & (x0[:, 0] > 14) & (x0[:, 0] < 24.5)
    assert np.allclose(d[right], 0.47, atol=1e-6)
    assert np.all(np.isnan(d[top & (x0[:, 0] > 24.5)]))
    assert np.allclose(d[top & (x0[:, 0] < 14)], 0.07, atol=1e-6)
    # the cross-section through that frame: the top ply's faces where it rests and is lifted
    import csv

    from click.testing import CliRunner

    from afpform.cli import main
    r = CliRunner().invoke(main, ["section", str(tmp_path / "out"), "--point", "0,15,0",
                                  "--normal", "0,1,0", "--out", str(tmp_path / "cut")])
    assert r.exit_code == 0, r.output
    assert "6 lines through 2 plies (bottom, top)" in r.output
    rows = list(csv.DictReader(open(tmp_path / "cut" / "section.csv")))
    bot = [row for row in rows if row["ply"] == "top" and row["surface"] == "bottom"]
    z = {round(float(row["x"]), 6): float(row["z"]) for row in bot}
    assert z[0.0] == pytest.approx(0.3 - 0.115) and z[30.0] == pytest.approx(0.7 - 0.115)
    assert (tmp_path / "cut" / "section.vtu").exists()
    bad = CliRunner().invoke(main, ["section", str(tmp_path / "out"), "--point", "0,15",
                                    "--normal", "0,1,0"])
    assert bad.exit_code == 2 and "three finite numbers" in bad.output


TOW_DECK = UD_HEAD + """parts:
  p0:
    mesh: {plate: {size: [30, 30], elements: [6, 6]}}
    section: {material: ud, thickness: 0.2}
  p45:
    mesh: {plate: {size: [30, 30], elements: [6, 6], origin: [0, 0, 0.3], mesh_angle: 45}}
    section: {material: ud, thickness: 0.2, fibre_reference: mesh}
control: {end_time: 1}
output:
  frames: {tow_rotation: {p45: p0}}
"""


def test_tow_angle_of_a_45_ply_over_a_0_ply(tmp_path):
    """+45 ply over a 0 ply: tow angle 45 deg; turn the 45 ply by 3 deg about z (and the 0 ply
    by -1 deg) and the angle is 49 deg, its change 4 deg; a 0 ply has no field (NaN)."""
    from afpform.deck import load_deck
    from afpform.solver import fields
    from afpform.solver.forming_fields import FormingFields
    from afpform.solver.setup import build_model
    from afpform.solver.state import init_state
    p = tmp_path / "tow.yaml"
    p.write_text(TOW_DECK)
    deck = load_deck(p)
    model = build_model(deck)
    forming = FormingFields(model, None, None, deck.data["output"]["frames"]["tow_rotation"])
    state = init_state(model)
    _, cell = fields.frame_fields(model, state, forming)
    top = model.epart == 1
    assert np.allclose(cell["tow_angle"][top], 45.0) and np.all(np.isnan(cell["tow_angle"][~top]))
    assert np.allclose(cell["tow_rotation"][top], 0.0, atol=1e-9)

    def turn(x, deg):
        c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
        xc = x - [15.0, 15.0, 0.0]
        return np.stack([c * xc[:, 0] - s * xc[:, 1], s * xc[:, 0] + c * xc[:, 1], xc[:, 2]],
                        1) + [15.0, 15.0, 0.0]
    x = model.x0.copy()
    on_top = model.node_part == 1
    x[on_top] = turn(x[on_top], 3.0)
    x[~on_top] = turn(x[~on_top], -1.0)
    state.x[:] = x
    _, cell = fields.frame_fields(model, state, forming)
    assert np.allclose(cell["tow_angle"][top], 49.0, atol=1e-9)
    assert np.allclose(cell["tow_rotation"][top], 4.0, atol=1e-9)
