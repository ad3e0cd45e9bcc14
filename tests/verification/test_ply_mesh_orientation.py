"""Per-ply mesh orientation: a plate meshed along rotated lines (mesh_angle) and a ply mesh
draped along its own fibres (afpform drape), used with section.fibre_reference: mesh.

References: the rectangle's area and edges; the rotated lines' direction; the fishnet's own
fibre-1 direction of each cell (cell data written by write_mesh) against the fibre the model
puts on each element."""

import math

import numpy as np
import pytest

from afpform.deck import load_deck
from afpform.drape import drape, surface_from_spec, write_mesh
from afpform.model.mesh import element_areas, element_normals, plate_mesh
from afpform.solver.setup import build_model

LX, LY = 100.0, 60.0


@pytest.mark.parametrize("angle", [45.0, -45.0, 30.0, 1.0, 90.0])
def test_rotated_plate_mesh_fills_the_rectangle_along_the_lines(angle):
    m = plate_mesh((LX, LY), elements=(20, 12), mesh_angle_deg=angle, origin=(5, -3, 2),
                   rotation_deg=10.0)
    h = 5.0
    loc = m.plate.local_coordinates(m.x)
    assert np.all(loc >= -1e-9) and np.all(loc[:, 0] <= LX + 1e-9) and np.all(loc[:, 1] <= LY + 1e-9)
    A = element_areas(m.x, m.conn)
    assert A.sum() == pytest.approx(LX * LY, rel=1e-12)
    assert A.min() > 0.2 * h * h                          # no slivers
    assert np.allclose(element_normals(m.x, m.conn), [0, 0, 1])
    line = np.radians(10.0 + angle)
    assert np.allclose(m.fibre, [math.cos(line), math.sin(line), 0.0])
    # interior elements are the grid's parallelograms, first edge along the lines
    full = np.isclose(A, h * h, rtol=1e-9)
    e = m.x[m.conn[full, 1]] - m.x[m.conn[full, 0]]
    e /= np.linalg.norm(e, axis=1)[:, None]
    assert full.sum() > 0.5 * len(A)
    assert np.allclose(np.abs(e @ m.fibre[0]), 1.0)
    # a quad mesh: triangles only at the border
    tri = m.conn[:, 2] == m.conn[:, 3]
    assert tri.sum() < 0.25 * len(A)
    # the plate's edges are straight and complete
    for axis, bound in ((0, 0.0), (0, LX), (1, 0.0), (1, LY)):
        on = np.isclose(loc[:, axis], bound, atol=1e-9)
        assert on.sum() >= 3


DECK = """afpform: 1
materials:
  ud: {{type: elastic, density: 1.5e-6, E: 100, nu: 0.3}}
parts:
  ply:
    mesh: {mesh}
    section: {{material: ud, thickness: 0.2, fibre_angle: {beta}, fibre_reference: {ref}}}
control: {{end_time: 1}}
"""


def _fibres(tmp_path, mesh, beta=0.0, ref="mesh"):
    p = tmp_path / "ply.yaml"
    p.write_text(DECK.format(mesh=mesh, beta=beta, ref=ref))
    return build_model(load_deck(p)).fibre0


def test_fibre_reference_mesh_follows_the_rotated_lines(tmp_path):
    plate = "{plate: {size: [100, 60], elements: [20, 12], mesh_angle: 45}}"
    f = _fibres(tmp_path, plate)
    assert np.allclose(f, [math.sqrt(0.5), math.sqrt(0.5), 0])
    f = _fibres(tmp_path, plate, beta=-90.0)               # the cross direction
    assert np.allclose(f, [math.sqrt(0.5), -math.sqrt(0.5), 0])
    f = _fibres(tmp_path, plate, beta=45.0, ref="axis")    # same lines, angle from x
    assert np.allclose(f, [math.sqrt(0.5), math.sqrt(0.5), 0])


def test_draped_ply_mesh_carries_the_fishnet_fibres(tmp_path):
    """A +-45 ply draped on a hemisphere: each element's fibre is the net's fibre 1."""
    s = surface_from_spec("hemisphere_punch", {"radius": 50.0, "h": 5.0})
    r = drape(s, 2.5, seed=[0.0, 0.0], angles=[45, 135], cells=12)
    path = write_mesh(r, tmp_path / "net.vtu")
    import meshio
    ref = meshio.read(path).cell_data["fibre1"][0]
    f = _fibres(tmp_path, "{file: {path: net.vtu}}")
    assert len(f) == len(ref)
    assert np.min(np.abs(np.einsum("ij,ij->i", f, ref))) > 0.999
    # the projected x axis rotated by 45 deg is a different field off the pole
    g = _fibres(tmp_path, "{file: {path: net.vtu}}", beta=45.0, ref="axis")
    assert np.min(np.abs(np.einsum("ij,ij->i", g, ref))) < 0.99
