"""Cross-section cuts (afpform section) against exact geometry: a cylinder cut across its
axis (a closed polygon inscribed in the circle), a stack of flat plies (their mid-surfaces
and faces at the known heights), and the command on a run's frame."""

import numpy as np
import pytest

from afpform.model.mesh import plate_mesh
from afpform.post.cross_section import cut_triangles, section_lines


def test_cylinder_cut_across_its_axis_is_the_inscribed_polygon():
    R, n, L = 20.0, 36, 30.0
    th = np.linspace(0, 2 * np.pi, n, endpoint=False)
    z = np.linspace(0, L, 7)
    T, Z = np.meshgrid(th, z, indexing="ij")
    x = np.stack([R * np.cos(T).ravel(), R * np.sin(T).ravel(), Z.ravel()], 1)
    idx = np.arange(n * 7).reshape(n, 7)
    tri = []
    for i in range(n):
        for j in range(6):
            a, b, c, d = idx[i, j], idx[(i + 1) % n, j], idx[(i + 1) % n, j + 1], idx[i, j + 1]
            tri += [(a, b, c), (a, c, d)]
    lines = cut_triangles(x, np.array(tri), (0, 0, 12.3), (0, 0, 1))
    assert len(lines) == 1
    p, _ = lines[0]
    assert np.allclose(p[0], p[-1])                          # closed
    r = np.hypot(p[:, 0], p[:, 1])
    assert np.all(r <= R + 1e-9) and np.all(r >= R * np.cos(np.pi / n) - 1e-9)
    assert np.allclose(p[:, 2], 12.3)
    # the cut's length is the perimeter between the inscribed polygon and the circle
    length = np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1))
    assert 2 * n * R * np.sin(np.pi / n) * 0.99 < length < 2 * np.pi * R


def test_stack_of_plies_gives_mid_surfaces_and_faces():
    parts, pts, conns, thick = [], [], [], []
    off = 0
    for k, (z, t) in enumerate([(0.0, 0.2), (0.5, 0.3)]):
        m = plate_mesh((10.0, 6.0), elements=(5, 3), origin=(0, 0, z), mesh_angle_deg=30.0 * k)
        pts.append(m.x)
        conns.append(m.conn + off)
        parts.append(np.full(len(m.conn), k))
        thick.append(np.full(len(m.conn), t))
        off += len(m.x)
    lines = section_lines(np.concatenate(pts), np.concatenate(conns), np.concatenate(parts),
                          np.concatenate(thick), ["p0", "p1"], (3.3, 0, 0), (1, 0, 0))
    assert len(lines) == 6
    want = {("p0", "mid"): 0.0, ("p0", "top"): 0.1, ("p0", "bottom"): -0.1,
            ("p1", "mid"): 0.5, ("p1", "top"): 0.65, ("p1", "bottom"): 0.35}
    for ln in lines:
        assert np.allclose(ln.points[:, 2], want[ln.ply, ln.surface], atol=1e-12)
        assert np.allclose(ln.points[:, 0], 3.3)
        assert ln.arc_length[-1] == pytest.approx(6.0, rel=1e-12)
        assert np.allclose(ln.thickness, 0.2 if ln.ply == "p0" else 0.3)
