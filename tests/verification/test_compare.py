"""Tests of afpform.post (fibre angles projected onto the tool plane, axial means, area
selection) and of the ``afpform compare`` command. Every reference is independent of the code
under test: closed-form projections of rotated or sheared directions, brute-force loops for
the area counts, meshio for reading the written VTU back."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import meshio
import numpy as np
import pytest
from click.testing import CliRunner

from afpform.output import FrameWriter, HistoryWriter
from afpform.post import fibre_angles as fa
from afpform.post.compare import compare, compare_results, read_measured


# ----------------------------------------------------------------------------- helpers
def grid(nx, ny, lx, ly, z=0.0, first=0):
    """nx*ny quads on [0,lx]x[0,ly] at height z: (points (n,3), conn (e,4) offset by first)."""
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")

    def nid(a, b):
        return first + a * (ny + 1) + b

    conn = np.stack([nid(i, j), nid(i + 1, j), nid(i + 1, j + 1), nid(i, j + 1)], -1)
    x, y = np.meshgrid(np.linspace(0, lx, nx + 1), np.linspace(0, ly, ny + 1), indexing="ij")
    pts = np.stack([x.ravel(), y.ravel(), np.full(x.size, z)], -1)
    return pts, conn.reshape(-1, 4)


def ref_fold(a):
    """Fold one angle into (-90, 90] by explicit steps (reference for fold_axial)."""
    while a > 90.0:
        a -= 180.0
    while a <= -90.0:
        a += 180.0
    return a


def ref_centre(pts, row):
    """Mean of the distinct nodes of one element, by a Python loop."""
    nodes = list(row[:3]) + ([row[3]] if row[3] != row[2] else [])
    return [sum(pts[n][k] for n in nodes) / len(nodes) for k in range(3)]


def rot_y(alpha):
    c, s = math.cos(alpha), math.sin(alpha)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


# ----------------------------------------------------------------------------- folding
def test_fold_axial_values():
    vals = [0.0, 45.0, 90.0, -90.0, 90.5, -90.5, 179.0, 180.0, -180.0, 270.0, -270.0, 360.0,
            -89.999, 89.999, 1000.3, -1000.3]
    got = fa.fold_axial(np.array(vals))
    for v, g in zip(vals, got, strict=True):
        assert -90.0 < g <= 90.0
        assert g == pytest.approx(ref_fold(v), abs=1e-9)
    assert fa.fold_axial(-90.0) == 90.0 and fa.fold_axial(90.0) == 90.0
    assert np.isnan(fa.fold_axial(np.nan))


# ----------------------------------------------------------------------------- tilted plate
BETAS = [0.0, 15.0, 30.0, -45.0, 60.0, 89.0, 89.9, 89.999, -89.9, -89.999, 90.0, -90.0, 120.0,
         -150.0]


@pytest.mark.parametrize("beta", BETAS)
def test_tilted_plate_projected_angle(beta, tmp_path):
    """A flat plate rotated by alpha = 30 deg about y, fibres at beta in the plate.

    The fibre (cos b, sin b, 0) becomes R_y(a) (cos b, sin b, 0) = (cos b cos a, sin b,
    -cos b sin a); on the x-y plane it is (cos b cos a, sin b), so tan(theta) = tan(b) / cos(a),
    theta = atan(tan b / cos a) in (-90, 90), and exactly 90 for b = +-90.
    """
    alpha = math.radians(30.0)
    pts, conn = grid(4, 3, 10.0, 6.0)
    conn[5, 3] = conn[5, 2]  # one triangle
    R = rot_y(alpha)
    x = pts @ R.T + np.array([3.0, -2.0, 7.0])
    b = math.radians(beta)
    f = np.tile(R @ np.array([math.cos(b), math.sin(b), 0.0]), (len(conn), 1))

    if abs(abs(beta) - 90.0) < 1e-12:
        theta = 90.0
    else:
        theta = math.degrees(math.atan(math.tan(b) / math.cos(alpha)))
    basis = fa.plane_basis((0, 0, 1))
    got = fa.projected_angles(f, basis)
    assert np.all(got > -90.0) and np.all(got <= 90.0)
    np.testing.assert_allclose(got, theta, rtol=0, atol=1e-9)
    # relative to the y axis and to an axis at 30 deg: theta - axis, folded
    np.testing.assert_allclose(fa.projected_angles(f, basis, 90.0), ref_fold(theta - 90.0),
                               rtol=0, atol=1e-9)
    np.testing.assert_allclose(fa.projected_angles(f, basis, 30.0), ref_fold(theta - 30.0),
                               rtol=0, atol=1e-9)
    # the opposite fibre sense is the same fibre
    np.testing.assert_allclose(fa.projected_angles(-f, basis), theta, rtol=0, atol=1e-9)
    # projected onto the plate's own plane (normal R e_z), the angle is beta itself
    np.testing.assert_allclose(fa.projected_angles(f, fa.plane_basis(R[:, 2])), ref_fold(beta),
                               rtol=0, atol=1e-9)
    # the same through a results folder and compare_results (one area over the whole plate,
    # centred at the projected plate centre (3 + 5 cos a, 1, ...))
    h = HistoryWriter(tmp_path / "results.h5", {"parts": json.dumps(["plate"])})
    fw = FrameWriter(tmp_path, "tilt", conn)
    h.add_frame(1.0, fw.write(1.0, x, cell_data={"fibre1": f, "part_id": np.zeros(len(conn),
                                                                                  np.int32)}))
    h.close()
    (tmp_path / "m.csv").write_text(f"name,x,y,size,ply,axis,measured\n"
                                    f"all,{3 + 5 * math.cos(alpha)!r},1,12,plate,x,0\n")
    rep = compare_results(tmp_path, tmp_path / "m.csv")
    assert rep.rows[0].n_elements == len(conn)
    assert abs(ref_fold(rep.rows[0].mean - theta)) < 1e-9
    assert rep.rows[0].std == pytest.approx(0.0, abs=1e-6)


def test_tilted_plate_areas_and_centres():
    """Projected areas of a plate tilted by 30 deg: cos(30 deg) times the true areas (a quad
    5 x 2, a triangle half of it); centres: the rotated mean of the distinct nodes."""
    alpha = math.radians(30.0)
    pts, conn = grid(4, 3, 20.0, 6.0)
    conn[[2, 7], 3] = conn[[2, 7], 2]
    R = rot_y(alpha)
    x = pts @ R.T
    basis = fa.plane_basis()
    areas = fa.projected_areas(x, conn, basis)
    ref = np.full(len(conn), 5.0 * 2.0 * math.cos(alpha))
    ref[[2, 7]] *= 0.5
    np.testing.assert_allclose(areas, ref, rtol=1e-12)
    c = fa.element_centres(x, conn)
    for e in range(len(conn)):
        np.testing.assert_allclose(c[e], R @ np.array(ref_centre(pts, conn[e])), atol=1e-12)
    # fibre along the plane normal: no projected angle
    assert np.isnan(fa.projected_angles(np.array([[0.0, 0.0, 1.0]]), basis)[0])


def test_plane_basis_tilted_normal():
    n = np.array([1.0, 0.0, 1.0])
    e1, e2, nn = fa.plane_basis(n)
    np.testing.assert_allclose(nn, n / math.sqrt(2), atol=1e-15)
    np.testing.assert_allclose(e1, [1 / math.sqrt(2), 0.0, -1 / math.sqrt(2)], atol=1e-15)
    np.testing.assert_allclose(e2, [0.0, 1.0, 0.0], atol=1e-15)
    # normal along x: axis 1 from global y
    e1, e2, nn = fa.plane_basis((2.0, 0.0, 0.0))
    np.testing.assert_allclose(e1, [0.0, 1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(e2, [0.0, 0.0, 1.0], atol=1e-15)
    with pytest.raises(ValueError):
        fa.plane_basis((0.0, 0.0, 0.0))


# ----------------------------------------------------------------------------- sheared mesh
@pytest.mark.parametrize("k", [0.5, -0.5, 2.0, -3.0, 0.0])
def test_sheared_mesh_angles(k):
    """Simple shear x' = x + k y, F = [[1, k], [0, 1]]: F e_x = e_x (0 deg); F e_y = (k, 1), at
    atan2(1, k), which is > 90 for k < 0 and must fold to atan2(1, k) - 180."""
    pts, conn = grid(5, 4, 10.0, 8.0)
    x = pts.copy()
    x[:, 0] += k * pts[:, 1]
    F = np.array([[1.0, k, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    basis = fa.plane_basis()
    for a0_deg, ref in ((0.0, 0.0), (90.0, math.degrees(math.atan2(1.0, k)))):
        a0 = np.array([math.cos(math.radians(a0_deg)), math.sin(math.radians(a0_deg)), 0.0])
        d = F @ a0
        f = np.tile(d / np.linalg.norm(d), (len(conn), 1))
        got = fa.projected_angles(f, basis)
        exp = ref if ref <= 90.0 else ref - 180.0
        assert -90.0 < exp <= 90.0
        np.testing.assert_allclose(got, exp, rtol=0, atol=1e-9)
    # shear keeps areas (det F = 1) and moves centres affinely
    np.testing.assert_allclose(fa.projected_areas(x, conn, basis), 4.0, rtol=1e-12)
    c0 = fa.element_centres(pts, conn)
    np.testing.assert_allclose(fa.element_centres(x, conn), c0 @ F.T, atol=1e-12)


def test_axial_mean_near_plus_minus_90():
    """Angles at 90 +- 1 and 90 +- 1.5, written as 89, -89, 88.5, -88.5: the axial mean is 90
    (an arithmetic mean would give 0); the spread is the RMS deviation, sqrt(1.625) deg, to
    within the O(d^3) difference of the circular std."""
    mean, std, n = fa.axial_mean([89.0, -89.0, 88.5, -88.5])
    assert n == 4
    assert abs(ref_fold(mean - 90.0)) < 1e-9 and mean > 0
    assert std == pytest.approx(math.sqrt(1.625), rel=1e-3)
    # weights 3:1 on 89 and -89: doubled angles 178 (w 3) and -178 (w 1) sum to
    # (-4 cos 2, 2 sin 2); half its angle is 90 - atan(tan(2 deg) / 2) / 2
    mean, _, _ = fa.axial_mean([89.0, -89.0], [3.0, 1.0])
    assert mean == pytest.approx(90.0 - 0.5 * math.degrees(math.atan(math.tan(math.radians(2))
                                                                       / 2)), abs=1e-9)
    # the set on the sheared mesh: half the elements at +89, half at -89 (fibres (cos, sin))
    f = np.array([[math.cos(math.radians(a)), math.sin(math.radians(a)), 0.0]
                  for a in (89.0, -89.0) * 5])
    m, s, n = fa.axial_mean(fa.projected_angles(f, fa.plane_basis()))
    assert n == 10 and m == pytest.approx(90.0, abs=1e-9) and s == pytest.approx(1.0, rel=1e-3)
    # one direction: std 0; NaN entries ignored; empty set
    assert fa.axial_mean([30.0, 30.0, np.nan]) == pytest.approx((30.0, 0.0, 2), abs=1e-6)
    m, s, n = fa.axial_mean([])
    assert n == 0 and math.isnan(m) and math.isnan(s)


# ----------------------------------------------------------------------------- areas
def _points():
    rng = np.random.default_rng(7)
    lattice = np.stack(np.meshgrid(np.arange(-3, 3.01, 0.5), np.arange(-3, 3.01, 0.5)),
                       -1).reshape(-1, 2)  # hits the edges of the areas below exactly
    return np.vstack([lattice + [1.0, -1.0], rng.uniform(-4, 5, size=(2000, 2))])


def test_area_selection_square_and_circle():
    xy = _points()
    cx, cy, size = 1.0, -1.0, 4.0
    sq = fa.area_mask(xy, (cx, cy), size, "square")
    ci = fa.area_mask(xy, (cx, cy), size, "circle")
    ref_sq = ref_ci = 0
    for (x, y), s, c in zip(xy, sq, ci, strict=True):
        in_sq = cx - 2.0 <= x <= cx + 2.0 and cy - 2.0 <= y <= cy + 2.0
        in_ci = math.hypot(x - cx, y - cy) <= 2.0
        assert s == in_sq and c == in_ci
        ref_sq += in_sq
        ref_ci += in_ci
    assert sq.sum() == ref_sq and ci.sum() == ref_ci
    assert ref_sq > ref_ci > 100
    # the 13 x 13 lattice (step 0.5) has 9 x 9 points in the closed square |d| <= 2
    lat = xy[:169]
    assert fa.area_mask(lat, (cx, cy), size, "square").sum() == 81


@pytest.mark.parametrize("shape", ["square", "circle"])
def test_area_split(shape):
    xy = _points()
    cx, cy, size, nx, ny = 1.0, -1.0, 4.0, 3, 2
    inside = fa.area_mask(xy, (cx, cy), size, shape)
    ij = fa.split_index(xy, (cx, cy), size, nx, ny)
    hx, hy = size / nx, size / ny
    x0, y0 = cx - size / 2, cy - size / 2
    total = 0
    for i in range(nx):
        for j in range(ny):
            sub = inside & (ij[:, 0] == i) & (ij[:, 1] == j)
            ref = 0
            for (x, y), ins in zip(xy, inside, strict=True):
                if not ins:
                    continue
                okx = x0 + i * hx <= x < x0 + (i + 1) * hx or (i == nx - 1 and x == x0 + size)
                oky = y0 + j * hy <= y < y0 + (j + 1) * hy or (j == ny - 1 and y == y0 + size)
                ref += okx and oky
            assert sub.sum() == ref
            total += ref
    assert total == inside.sum()  # every point of the area in exactly one sub-area


# ----------------------------------------------------------------------------- end to end
def theta0(x):
    """In-plane fibre angle [deg] of ply ud0 at the final frame, linear in x."""
    return 10.0 + 0.2 * x


@pytest.fixture(scope="module")
def results_dir(tmp_path_factory):
    """Two plies on [0,100] x [0,50] with 5 x 5 elements: ud0 (part 0, z = 0, fibre angle
    theta0(x_centre)) and ud45 (part 1, z = 0.5, 45 deg, triangles for x > 80). Frame 0 has
    all fibres at 0 deg, frame 1 the final state."""
    out = tmp_path_factory.mktemp("res")
    p0, c0 = grid(20, 10, 100.0, 50.0, z=0.0)
    p1, c1 = grid(20, 10, 100.0, 50.0, z=0.5, first=len(p0))
    xc1 = p1[c1 - len(p0)][:, :, 0].mean(axis=1)
    c1[xc1 > 80.0, 3] = c1[xc1 > 80.0, 2]
    pts = np.vstack([p0, p1])
    conn = np.vstack([c0, c1])
    part = np.r_[np.zeros(len(c0)), np.ones(len(c1))].astype(np.int32)
    cen = np.array([ref_centre(pts, r) for r in conn])
    ang = np.where(part == 0, theta0(cen[:, 0]), 45.0)
    f1 = np.stack([np.cos(np.radians(ang)), np.sin(np.radians(ang)), 0 * ang], -1)
    f2 = np.stack([-f1[:, 1], f1[:, 0], 0 * ang], -1)
    zero = np.tile([1.0, 0.0, 0.0], (len(conn), 1))
    h = HistoryWriter(out / "results.h5", {"parts": json.dumps(["ud0", "ud45"]),
                                            "units": {"length": "mm", "time": "ms"}})
    fw = FrameWriter(out, "plies", conn)
    for t, fib in ((0.0, zero), (2.0, f1)):
        cd = {"fibre1": fib, "fibre2": f2, "part_id": part, "shear_angle": 0 * ang}
        h.add_frame(t, fw.write(t, pts, {"displacement": 0 * pts}, cd))
    h.write_summary({"status": "completed"})
    h.close()
    return out, pts, conn, part


MEASURED = """\
# measured fibre angles, deg
name, x, y, size, ply, axis, measured, shape, std, split, frame
A1, 50, 25, 20, ud0, x, 19.0, , 0.5, ,
A2, 50, 25, 20, ud45, y, -40, square, 2, ,
A3, 90, 25, 10, 1, 30, 10, circle, , ,
A4, 25, 25, 20, ud0, x, 15, , , 2x2,
A5, 500, 500, 10, ud0, x, 0, , , ,
A6, 50, 25, 20, ud0, x, 2, , , , 0
"""


def test_compare_end_to_end(results_dir, tmp_path):
    out, pts, conn, part = results_dir
    csv_path = tmp_path / "areas.csv"
    csv_path.write_text(MEASURED)
    dest = tmp_path / "cmp"
    r = CliRunner().invoke(compare, [str(out), "--measured", str(csv_path), "--out", str(dest)])
    assert r.exit_code == 0, r.output
    assert "Traceback" not in r.output

    # brute-force count of the circle A3 (ply 1, centre (90, 25), diameter 10)
    cen = [ref_centre(pts, row) for row in conn]
    n_a3 = sum(1 for c, p in zip(cen, part, strict=True)
               if p == 1 and math.hypot(c[0] - 90.0, c[1] - 25.0) <= 5.0)
    assert n_a3 > 0
    # expected: (name, n, simulated mean, deviation); theta0 is linear and the selections are
    # symmetric about their centres with equal element areas, so the mean is theta0(centre)
    exp = {
        "A1": (16, theta0(50.0), theta0(50.0) - 19.0),
        "A2": (16, -45.0, -5.0),
        "A3": (n_a3, 15.0, 5.0),
        "A4/1,1": (4, theta0(20.0), theta0(20.0) - 15.0),
        "A4/1,2": (4, theta0(20.0), theta0(20.0) - 15.0),
        "A4/2,1": (4, theta0(30.0), theta0(30.0) - 15.0),
        "A4/2,2": (4, theta0(30.0), theta0(30.0) - 15.0),
        "A5": (0, math.nan, math.nan),
        "A6": (16, 0.0, -2.0),
    }
    with open(dest / "compare.csv", newline="") as fh:
        rows = {row["area"]: row for row in csv.DictReader(fh)}
    assert list(rows) == list(exp)
    for name, (n, mean, dev) in exp.items():
        row = rows[name]
        assert int(row["n_elements"]) == n, name
        if n == 0:
            assert row["simulated_mean"] == "nan" and row["abs_deviation"] == "nan"
            continue
        assert float(row["simulated_mean"]) == pytest.approx(mean, abs=1e-9), name
        assert float(row["deviation"]) == pytest.approx(dev, abs=1e-9), name
        assert float(row["abs_deviation"]) == pytest.approx(abs(dev), abs=1e-9), name
        # spread: ud45, A6 (frame 0) uniform; A1 four columns at theta0 = 18.5 ... 21.5 (RMS
        # sqrt(1.25)); each A4 sub-area two columns 1 deg apart (RMS 0.5); the circular std
        # equals the RMS to 1e-3 at these spreads
        std = {"A1": math.sqrt(1.25), "A2": 0.0, "A3": 0.0, "A6": 0.0}.get(name, 0.5)
        assert float(row["simulated_std"]) == pytest.approx(std, rel=1e-3, abs=1e-6), name
    assert rows["A2"]["ply"] == "ud45" and rows["A3"]["ply"] == "ud45"
    assert rows["A6"]["frame"] == "0" and rows["A1"]["frame"] == "1"
    assert float(rows["A2"]["simulated_std"]) == pytest.approx(0.0, abs=1e-6)
    assert float(rows["A1"]["measured_std"]) == 0.5

    # printed table and summary
    devs = [abs(d) for n, _, d in exp.values() if n]
    text = r.stdout
    for name in exp:
        assert name in text
    line_a1 = next(li for li in text.splitlines() if li.startswith("A1 "))
    assert line_a1.split() == ["A1", "ud0", "16", "19.00", "0.50", "20.00",
                               f"{float(rows['A1']['simulated_std']):.2f}", "1.00", "1.00",
                               "50.0", "25.0", "nan", "0.0"]
    # unmoved: the material lies where it lay, unsheared; no wrinkle field in these frames
    assert float(rows["A1"]["fibre_coverage"]) == pytest.approx(1.0, rel=1e-12)  # flat, as laid
    # A1: 4 columns at 18.5, 19.5, 20.5, 21.5 deg: RMS spread sqrt(1.25)
    assert float(rows["A1"]["simulated_std"]) == pytest.approx(math.sqrt(1.25), rel=1e-3)
    assert f"mean |deviation|: {np.mean(devs):.2f} deg over {len(devs)} areas" in text
    assert "1 empty area" in text
    assert "warning: area 'A5'" in r.stderr

    # compare.vtu: the last frame with the new cell fields, in element order
    m = meshio.read(dest / "compare.vtu")
    cd = {k: np.concatenate(v) for k, v in m.cell_data.items()}
    for k in ("fibre_angle", "angle_deviation", "compare_area", "fibre1", "part_id"):
        assert k in cd
    assert len(m.cells) > 1  # quads and triangles, in several blocks
    cen = np.array(cen)
    ref_ang = np.where(part == 0, theta0(cen[:, 0]), 45.0)
    np.testing.assert_allclose(cd["fibre_angle"], ref_ang, atol=1e-9)
    in_a1 = ((part == 0) & (np.abs(cen[:, 0] - 50) <= 10) & (np.abs(cen[:, 1] - 25) <= 10))
    order = list(exp)
    a1 = cd["compare_area"] == order.index("A1")
    assert np.array_equal(a1, in_a1)
    np.testing.assert_allclose(cd["angle_deviation"][a1], theta0(cen[a1, 0]) - 19.0, atol=1e-9)
    untouched = cd["compare_area"] == -1
    assert untouched.sum() > 0 and np.all(np.isnan(cd["angle_deviation"][untouched]))
    assert m.field_data["TimeValue"][0] == 2.0
    # the row on frame 0 gets its own file
    m0 = meshio.read(dest / "compare_frame0.vtu")
    cd0 = {k: np.concatenate(v) for k, v in m0.cell_data.items()}
    np.testing.assert_allclose(cd0["fibre_angle"], 0.0, atol=1e-12)
    assert (cd0["compare_area"] == order.index("A6")).sum() == 16


def test_compare_options(results_dir, tmp_path):
    """--frame, the .h5 path as RESULTS, --weight count, and the function API."""
    out, *_ = results_dir
    csv_path = tmp_path / "a.csv"
    csv_path.write_text("name,x,y,size,ply,axis,measured\nB,50,25,20,ud0,x,1\n")
    r = CliRunner().invoke(compare, [str(out / "results.h5"), "--measured", str(csv_path),
                                     "--frame", "0", "--weight", "count", "--out",
                                     str(tmp_path)])
    assert r.exit_code == 0, r.output
    with open(tmp_path / "compare.csv", newline="") as fh:
        (row,) = list(csv.DictReader(fh))
    assert row["frame"] == "0" and float(row["simulated_mean"]) == pytest.approx(0.0, abs=1e-9)
    assert float(row["abs_deviation"]) == pytest.approx(1.0, abs=1e-9)
    # a plane normal along -z mirrors the view: e1 = x, e2 = -y, so the area's y and the
    # angles change sign
    csv_path.write_text("name,x,y,size,ply,axis,measured\nB,50,-25,20,ud0,x,1\n")
    rep = compare_results(out, csv_path, normal=(0, 0, -1))
    assert rep.rows[0].mean == pytest.approx(-theta0(50.0), abs=1e-9)
    assert rep.rows[0].n_elements == 16


BAD = [
    ("name,x,y,size,ply,axis,measured\nA,1,2,3,ud0,x,10\nB,1,2,3,ud0,x,abc\n",
     ["areas.csv:3", "'measured'", "abc"]),
    ("# c\nname,x,y,size,ply,measured\nA,1,2,3,ud0,10\n",
     ["areas.csv:2", "missing column 'axis'"]),
    ("name,x,y,size,ply,axis,measured\nA,1,2,3,ud90,x,10\n",
     ["areas.csv:2", "'ply'", "ud90", "ud0, ud45"]),
    ("name,x,y,size,ply,axis,measured\nA,1,2,3,7,x,10\n", ["areas.csv:2", "'ply'", "out of range"]),
    ("name,x,y,size,ply,axis,measured,split\nA,1,2,3,ud0,x,10,2by2\n",
     ["areas.csv:2", "'split'", "2by2"]),
    ("name,x,y,size,ply,axis,measured,frame\nA,1,2,3,ud0,x,10,9\n",
     ["areas.csv:2", "'frame'", "out of range"]),
    ("name,x,y,size,ply,axis,measured\nA,1,2,-3,ud0,x,10\n", ["areas.csv:2", "'size'"]),
    ("name,x,y,size,ply,axis,measured\nA,1,2,3,ud0,z,10\n", ["areas.csv:2", "'axis'"]),
    ("name,x,y,size,ply,axis,measured\nA,1,2,3,ud0,x\n", ["areas.csv:2", "6 fields"]),
    ("name,x,y,size,ply,axis,measured,colour\n", ["areas.csv:1", "unknown column 'colour'"]),
    ("name,x,y,size,ply,axis,measured\nA,1,2,3,ud0,x,1\nA,1,2,3,ud0,x,1\n",
     ["areas.csv:3", "already used on line 2"]),
]


@pytest.mark.parametrize("text,needles", BAD)
def test_compare_bad_csv(results_dir, tmp_path, text, needles):
    out, *_ = results_dir
    p = tmp_path / "areas.csv"
    p.write_text(text)
    r = CliRunner().invoke(compare, [str(out), "--measured", str(p), "--out", str(tmp_path)])
    assert r.exit_code == 2
    assert isinstance(r.exception, SystemExit)
    assert "Traceback" not in r.output
    for s in needles:
        assert s in r.stderr, (s, r.stderr)
    assert not (tmp_path / "compare.csv").exists()


def test_compare_bad_paths(results_dir, tmp_path):
    out, *_ = results_dir
    p = tmp_path / "areas.csv"
    p.write_text("name,x,y,size,ply,axis,measured\nA,1,2,3,ud0,x,10\n")
    cases = [
        ([str(out), "--measured", str(tmp_path / "nope.csv")], ["nope.csv", "not found"]),
        ([str(tmp_path / "nores"), "--measured", str(p)], ["nores", "not found"]),
        ([str(tmp_path), "--measured", str(p)], ["no results.h5"]),
        ([str(out), "--measured", str(p), "--normal", "0,0"], ["--normal", "three numbers"]),
        ([str(out), "--measured", str(p), "--frame", "5"], ["--frame", "out of range"]),
    ]
    for args, needles in cases:
        r = CliRunner().invoke(compare, args)
        assert r.exit_code == 2, (args, r.output)
        assert isinstance(r.exception, SystemExit) and "Traceback" not in r.output
        for s in needles:
            assert s in r.stderr, (s, r.stderr)


def test_read_measured_defaults(tmp_path):
    p = tmp_path / "m.csv"
    p.write_text("\ufeffName,X,Y,Size,Ply,Axis,Measured,split\n# comment\n\n"
                 "a,1,2,3,ud0,-30.5,10,3\n")
    (a,) = read_measured(p)
    assert (a.shape, a.split, a.frame, a.axis_deg, a.line) == ("square", (3, 3), None, -30.5, 4)
    assert math.isnan(a.std)
    assert Path(a.file) == p


def test_table_number_format():
    from afpform.post.compare import _fmt

    assert _fmt(-1e-15) == "0.00" and _fmt(-0.004) == "0.00" and _fmt(float("nan")) == "nan"
    assert _fmt(-89.999999, axial=True) == "90.00" and _fmt(-89.99, axial=True) == "-89.99"
    assert _fmt(-89.999999) == "-90.00"


# ----------------------------------------------------------------------------- overlap weights
def test_clip_area_closed_forms():
    sq = fa.area_polygon((0.0, 0.0), 1.0)                      # [-0.5, 0.5]^2
    diamond = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])   # |x| + |y| <= 1
    assert fa.clip_area(diamond, [sq]) == pytest.approx(1.0, abs=1e-14)   # the square inside
    assert fa.clip_area(diamond, [fa.rectangle((0, 0), (1, 1))]) == pytest.approx(0.5, abs=1e-14)
    assert fa.clip_area(diamond[::-1], [fa.rectangle((0, 0), (1, 1))]) == pytest.approx(0.5)
    assert fa.clip_area(diamond + 5.0, [sq]) == 0.0
    # the square against the circle of diameter 1: all of the 128-gon inscribed in it
    n = fa.CIRCLE_SIDES
    ci = fa.area_polygon((0.0, 0.0), 1.0, "circle")
    assert fa.clip_area(2 * sq, [ci]) == pytest.approx(0.5 * n * 0.25 * math.sin(2 * math.pi / n),
                                                      rel=1e-13)
    assert fa.clip_area(2 * sq, [ci]) == pytest.approx(math.pi / 4, rel=5e-4)
    # a triangle clipped by a square and a rectangle at once: x, y >= 0, x + y <= 1 in [0, .5]^2
    tri = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    assert fa.clip_area(tri, [sq, fa.rectangle((0, 0), (9, 9))]) == pytest.approx(0.25)


def test_overlap_areas_partition_the_area_and_match_sampling():
    """A sheared, rotated and tilted mesh covering an area: its overlaps add up to the area
    (each point of the area lies in exactly one element), and one element's overlap matches a
    Monte-Carlo estimate."""
    pts, conn = grid(12, 10, 60.0, 50.0)
    pts[:, 0] += 0.4 * pts[:, 1] + 0.05 * pts[:, 1] ** 1.5          # shear, curved
    c, s = math.cos(0.3), math.sin(0.3)
    pts[:, :2] = pts[:, :2] @ np.array([[c, s], [-s, c]]) - 10.0
    pts[:, 2] = 0.2 * pts[:, 0]                                     # tilted: projection counts
    basis = fa.plane_basis()
    n = fa.CIRCLE_SIDES
    circle = 0.5 * n * 64.0 * math.sin(2 * math.pi / n)      # the 128-gon in r = 8
    for shape, ref in (("square", 16.0 ** 2), ("circle", circle)):
        poly = fa.area_polygon((25.0, 25.0), 16.0, shape)
        w = fa.overlap_areas(pts, conn, basis, [poly])
        assert w.sum() == pytest.approx(ref, rel=1e-12)
        assert (w > 0).sum() > 10 and np.all(w >= 0.0)
        assert np.all(w <= fa.projected_areas(pts, conn, basis) * (1 + 1e-12))
    # one element cut by the square, against 4e5 random points of its bounding box
    poly = fa.area_polygon((25.0, 25.0), 16.0)
    w = fa.overlap_areas(pts, conn, basis, [poly])
    k = int(np.flatnonzero((w > 0) & (w < 0.9 * fa.projected_areas(pts, conn, basis)))[0])
    q = pts[conn[k], :2]
    rng = np.random.default_rng(3)
    lo, hi = q.min(axis=0), q.max(axis=0)
    p = lo + (hi - lo) * rng.random((400_000, 2))
    inside_el = np.ones(len(p), bool)
    d1, d2 = q[1] - q[0], q[2] - q[0]
    orient = np.sign(d1[0] * d2[1] - d1[1] * d2[0])
    for a in range(4):
        e = q[(a + 1) % 4] - q[a]
        inside_el &= orient * (e[0] * (p[:, 1] - q[a, 1]) - e[1] * (p[:, 0] - q[a, 0])) >= 0
    in_sq = np.all(np.abs(p - [25.0, 25.0]) <= 8.0, axis=1)
    box = np.prod(hi - lo)
    frac = np.mean(inside_el & in_sq)
    est, sig = box * frac, box * math.sqrt(frac * (1 - frac) / len(p))
    assert abs(w[k] - est) < 4 * sig


def test_compare_overlap_weights(results_dir, tmp_path):
    """--weight overlap on an area that cuts element columns: the mean is the axial mean of
    the piecewise-constant angle field over the area, with the overlaps worked out by hand."""
    out, pts, conn, part = results_dir
    csv_path = tmp_path / "a.csv"
    # [41, 61] x [16, 36] on ud0 (5 mm elements): columns x in [40,45] .. [60,65] are covered
    # 4/5, 1, 1, 1, 1/5; rows y in [15,20] .. [35,40] 4/5, 1, 1, 1, 1/5
    csv_path.write_text("name,x,y,size,ply,axis,measured,split\nC,51,26,20,ud0,x,0,\n"
                        "D,51,26,20,ud0,x,0,2x1\nE,200,26,4,ud0,x,0,\n")
    r = CliRunner().invoke(compare, [str(out), "--measured", str(csv_path), "--weight",
                                     "overlap", "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert "mean weighted by fibre content of the elements' overlap" in r.output
    assert "no element of this ply overlaps it" in r.stderr
    rows = {row.name: row for row in compare_results(out, csv_path, weight="overlap").rows}
    cover = [0.8, 1.0, 1.0, 1.0, 0.2]
    xs = [42.5, 47.5, 52.5, 57.5, 62.5]

    def axial(ws, angs):
        sn = sum(w * math.sin(math.radians(2 * a)) for w, a in zip(ws, angs, strict=True))
        cs = sum(w * math.cos(math.radians(2 * a)) for w, a in zip(ws, angs, strict=True))
        return 0.5 * math.degrees(math.atan2(sn, cs))

    ws = [25.0 * cx * cy for cx in cover for cy in cover]
    angs = [theta0(x) for x in xs for _ in cover]
    assert rows["C"].n_elements == 25
    assert rows["C"].mean == pytest.approx(axial(ws, angs), abs=1e-9)
    assert rows["C"].mean == pytest.approx(theta0(51.0), abs=0.01)   # ~ the field at the centre
    # the left half [41, 51]: columns 4/5, 1, 1/5 (x = 42.5, 47.5, 52.5)
    wl = [25.0 * cx * cy for cx in (0.8, 1.0, 0.2) for cy in cover]
    al = [theta0(x) for x in (42.5, 47.5, 52.5) for _ in cover]
    assert rows["D/1,1"].n_elements == 15
    assert rows["D/1,1"].mean == pytest.approx(axial(wl, al), abs=1e-9)
    assert rows["E"].n_elements == 0 and math.isnan(rows["E"].mean)
    # with centres, the same area holds the 16 elements whose centres are in [41, 61]^2 - ...
    assert compare_results(out, csv_path).rows[0].n_elements == 16


def test_overlap_weights_count_a_spread_tow_with_its_own_fibres(tmp_path):
    """Three elements in a row, the middle one a tow spread to 10x its width (log strain
    e_xx = ln 10) at 30 deg: over the area [0.6, 11.4] (x) it weighs its reference area (1),
    not the 10 of its overlap, beside 0.4 of each neighbour; the mean is
    1/2 atan2(sin 60, 0.8 + cos 60) = 16.8 deg."""
    pts = np.array([[x, y, 0.0] for x in (0.0, 1.0, 11.0, 12.0) for y in (0.0, 1.0)])
    conn = np.array([[0, 2, 3, 1], [2, 4, 5, 3], [4, 6, 7, 5]])
    ang = np.radians([0.0, 30.0, 0.0])
    f1 = np.stack([np.cos(ang), np.sin(ang), 0 * ang], -1)
    strain = np.array([[0.0, 0.0, 0.0], [math.log(10.0), 0.0, 0.0], [0.0, 0.0, 0.0]])
    h = HistoryWriter(tmp_path / "results.h5", {"parts": json.dumps(["tow"])})
    fw = FrameWriter(tmp_path, "row", conn)
    h.add_frame(1.0, fw.write(1.0, pts, {}, {"fibre1": f1, "part_id": np.zeros(3, np.int32),
                                               "strain": strain}))
    h.close()
    csv_path = tmp_path / "a.csv"
    csv_path.write_text("name,x,y,size,ply,axis,measured,shape\nR,6,0.5,10.8,tow,x,0,square\n")
    (row,) = compare_results(tmp_path, csv_path, weight="overlap").rows
    assert row.n_elements == 3
    ref = 0.5 * math.degrees(math.atan2(math.sin(math.radians(60)),
                                        0.8 + math.cos(math.radians(60))))
    assert row.mean == pytest.approx(ref, abs=1e-9) and ref == pytest.approx(16.83, abs=0.01)
    # by centres only the middle element is inside, and it counts alone
    (row,) = compare_results(tmp_path, csv_path).rows
    assert row.n_elements == 1 and row.mean == pytest.approx(30.0, abs=1e-9)
    # the fibre coverage is the weighting's own: fibres 0.4 + 10 / 10 + 0.4 on 10.8 of surface
    for wgt in ("overlap", "area", "count"):
        (row,) = compare_results(tmp_path, csv_path, weight=wgt).rows
        assert row.coverage == pytest.approx(1.8 / 10.8, rel=1e-12), wgt


@pytest.mark.parametrize("beta", [0.0, 50.0])
def test_fibre_coverage_of_a_ply_spread_across_its_fibres(tmp_path, beta):
    """A 20 x 20 plate of 2 x 2 elements (fibres along x) stretched s = 4 across the fibres
    (log strain ln 4 in the frame's strain field) and tilted by beta about the fibres: its tows
    cover 1/s of its surface wherever an area lies on it, whatever the tilt (the projection
    scales the overlap and the surface alike); the unstretched plate covers 1. The command
    warns below one half and writes the column."""
    s = 4.0
    pts, conn = grid(10, 10, 20.0, 20.0 * s)
    c, sn = math.cos(math.radians(beta)), math.sin(math.radians(beta))
    pts = pts @ np.array([[1.0, 0.0, 0.0], [0.0, c, sn], [0.0, -sn, c]])
    ne = conn.shape[0]
    f1 = np.tile([1.0, 0.0, 0.0], (ne, 1))
    for name, ln in (("spread", math.log(s)), ("laid", 0.0)):
        out = tmp_path / name
        out.mkdir()
        h = HistoryWriter(out / "results.h5", {"parts": json.dumps(["tow"])})
        fw = FrameWriter(out, "plate", conn)
        h.add_frame(1.0, fw.write(1.0, pts, {}, {"fibre1": f1, "part_id": np.zeros(ne, np.int32),
                                                   "strain": np.tile([0.0, ln, 0.0], (ne, 1))}))
        h.close()
    csv_path = tmp_path / "a.csv"
    y = 40.0 * c                                    # the plate's projected centre line
    csv_path.write_text(f"name,x,y,size,ply,axis,measured\nA,10,{y!r},7,tow,x,0\n"
                        f"B,3.3,{0.3 * y!r},5,tow,x,0\n")
    for wgt in ("overlap", "area"):
        spread = compare_results(tmp_path / "spread", csv_path, weight=wgt).rows
        laid = compare_results(tmp_path / "laid", csv_path, weight=wgt).rows
        for r, q in zip(spread, laid, strict=True):
            assert r.coverage == pytest.approx(1.0 / s, rel=1e-9), (wgt, r.name)
            assert q.coverage == pytest.approx(1.0, rel=1e-9), (wgt, q.name)
    r = CliRunner().invoke(compare, [str(tmp_path / "spread"), "--measured", str(csv_path),
                                     "--out", str(tmp_path / "cmp")])
    assert r.exit_code == 0, r.output
    assert "the ply's tows cover 25 % of its surface there (tow gaps)" in r.stderr
    assert "cover" in r.output.splitlines()[2]
    with open(tmp_path / "cmp" / "compare.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [float(row["fibre_coverage"]) for row in rows] == pytest.approx([0.25, 0.25])
    r = CliRunner().invoke(compare, [str(tmp_path / "laid"), "--measured", str(csv_path),
                                     "--out", str(tmp_path / "cmp")])
    assert r.exit_code == 0 and "tow gaps" not in r.stderr


def test_compare_plot_maps_the_plys_fibre_angles_and_writes_the_values(results_dir, tmp_path):
    """compare --plot: compare.png, one panel per ply of the areas; the panel's polygons
    carry the elements' projected fibre angles (theta0 of their centres for ud0) and each
    area its measured and simulated means."""
    import matplotlib.image as mpimg

    from afpform.post.compare_plot import plot_report
    out, pts, conn, part = results_dir
    csv_path = tmp_path / "areas.csv"
    csv_path.write_text(MEASURED)
    r = CliRunner().invoke(compare, [str(out), "--measured", str(csv_path), "--out",
                                     str(tmp_path / "cmp"), "--plot"])
    assert r.exit_code == 0, r.output
    img = mpimg.imread(tmp_path / "cmp" / "compare.png")
    assert img.shape[0] > 500 and img.shape[1] > 1500       # two panels side by side
    rep = compare_results(out, csv_path)
    fig = plot_report(rep, tmp_path / "again.png")
    ax0 = fig.axes[0]
    cen = np.array([ref_centre(pts, row) for row in conn])
    np.testing.assert_allclose(ax0.collections[0].get_array(), theta0(cen[part == 0, 0]),
                               atol=1e-9)
    texts = [t.get_text() for t in ax0.texts]
    a1 = next(t for t in texts if t.startswith("A1\n"))
    assert a1 == f"A1\nmeas 19.0\nsim {theta0(50.0):.1f}"
    # the axes in the results' length unit, the time in its time unit
    assert ax0.get_xlabel() == "e1 [mm]" and ax0.get_ylabel() == "e2 [mm]"
    assert ax0.get_title().endswith("t = 2 ms")


def test_material_origin_of_a_moved_ply(tmp_path):
    """A 10 x 10 plate moved by (3, -7, 2) as a rigid body and turned about z by 20 deg: an
    area at its current centre reports the reference centre (5, 5), and a square of side 4
    at current point q the reference point R^T (q - c) + (5, 5) of its centre, within the
    elements' discretisation (the square covers whole elements, centred, on the 1 mm
    grid); a frame without displacement gives NaN."""
    pts0, conn = grid(10, 10, 10.0, 10.0)
    th = math.radians(20.0)
    rot = np.array([[math.cos(th), -math.sin(th), 0.0], [math.sin(th), math.cos(th), 0.0],
                    [0.0, 0.0, 1.0]])
    centre0 = np.array([5.0, 5.0, 0.0])
    shift = np.array([3.0, -7.0, 2.0])
    pts = (pts0 - centre0) @ rot.T + centre0 + shift
    ne = conn.shape[0]
    f1 = np.tile([math.cos(th), math.sin(th), 0.0], (ne, 1))
    for name, pdata in (("moved", {"displacement": pts - pts0}), ("bare", {})):
        out = tmp_path / name
        out.mkdir()
        h = HistoryWriter(out / "results.h5", {"parts": json.dumps(["ply"])})
        fw = FrameWriter(out, "plate", conn)
        h.add_frame(1.0, fw.write(1.0, pts, pdata, {"fibre1": f1,
                                                     "part_id": np.zeros(ne, np.int32)}))
        h.close()
    c = centre0 + shift
    # the reference point of element (2, 7)'s centre (2.5, 7.5), where it lies now
    q = (np.array([2.5, 7.5, 0.0]) - centre0) @ rot.T + c
    csv_path = tmp_path / "a.csv"
    csv_path.write_text(f"name,x,y,size,ply,axis,measured\nC,{float(c[0])!r},{float(c[1])!r},3,ply,"
                        f"x,20\nQ,{float(q[0])!r},{float(q[1])!r},0.9,ply,x,20\n")
    for wgt in ("area", "overlap"):
        rc, rq = compare_results(tmp_path / "moved", csv_path, weight=wgt).rows
        assert (rc.origin_x, rc.origin_y) == pytest.approx((5.0, 5.0), abs=1e-9), wgt
        assert rc.mean == pytest.approx(20.0, abs=1e-9)     # the fibres turned with the ply
        if wgt == "area":       # the one element whose centre lies in the small square
            assert rq.n_elements == 1
            assert (rq.origin_x, rq.origin_y) == pytest.approx((2.5, 7.5), abs=1e-9)
    (rb, _) = compare_results(tmp_path / "bare", csv_path).rows
    assert math.isnan(rb.origin_x) and math.isnan(rb.origin_y)


def test_area_means_of_the_wrinkle_indicator_and_the_shear_angle(tmp_path):
    """The wrinkle and shear columns are the area's weighted means of the frame's fields (the
    shear angle's magnitude): a 10 x 10 plate with 3 deg on its left half and 7 on its right
    (shear -4 and +8 deg) gives 5 and 6 over the whole plate with equal weights, 3 and 4 over
    a square inside the left half; a frame without the fields gives NaN."""
    pts, conn = grid(10, 10, 10.0, 10.0)
    ne = conn.shape[0]
    left = pts[conn].mean(axis=1)[:, 0] < 5.0
    f1 = np.tile([1.0, 0.0, 0.0], (ne, 1))
    fields = {"wrinkle": np.where(left, 3.0, 7.0), "shear_angle": np.where(left, -4.0, 8.0)}
    for name, extra in (("with", fields), ("bare", {})):
        out = tmp_path / name
        out.mkdir()
        h = HistoryWriter(out / "results.h5", {"parts": json.dumps(["ply"])})
        fw = FrameWriter(out, "plate", conn)
        h.add_frame(1.0, fw.write(1.0, pts, {}, {"fibre1": f1, "part_id": np.zeros(ne, np.int32),
                                                 **extra}))
        h.close()
    csv_path = tmp_path / "a.csv"
    csv_path.write_text("name,x,y,size,ply,axis,measured\nall,5,5,10,ply,x,0\n"
                        "left,2.5,5,4,ply,x,0\n")
    for wgt in ("area", "overlap"):
        whole, part = compare_results(tmp_path / "with", csv_path, weight=wgt).rows
        assert (whole.wrinkle, whole.shear) == pytest.approx((5.0, 6.0), rel=1e-12), wgt
        assert (part.wrinkle, part.shear) == pytest.approx((3.0, 4.0), rel=1e-12), wgt
    bare = compare_results(tmp_path / "bare", csv_path).rows[0]
    assert math.isnan(bare.wrinkle) and math.isnan(bare.shear)
