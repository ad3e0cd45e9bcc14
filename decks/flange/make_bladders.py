"""Write the bladder meshes of the flange decks (run from this folder:
../../.venv/bin/python make_bladders.py).

Each bladder is a sheet extruded along y from a polyline in the (x, z) plane: a slope from
its inner edge (low, over the inner end of the tool) up to just above the laminate, then
flat over the laminate to its outer edge. The sheet lies above the laminate and the tool
everywhere; the deck holds its edge (select: boundary) and fills it with air.
"""

from pathlib import Path

import meshio
import numpy as np

HERE = Path(__file__).parent
# (x, z) corners of each bladder's profile and its width along y (mm)
PROFILES = {
    # Z: inner edge over the bottom flange, up to 1 mm above the 6.41 mm laminate at its
    # inner edge (x = 235, z = 31.75 + 6.41), flat to beyond the outer edge (313.5)
    "z": ([(205.0, 4.0), (233.0, 39.2), (325.0, 39.2)], 110.0),
    # L: inner edge beyond the web's foot, up over the laminate's inner edge (x = 267)
    "l": ([(245.0, 4.0), (265.0, 39.2), (320.0, 39.2)], 110.0),
}


def sheet(corners, width, h):
    pts = [np.array(corners[0], float)]
    for a, b in zip(corners[:-1], corners[1:], strict=True):
        a, b = np.array(a, float), np.array(b, float)
        n = max(1, int(round(np.linalg.norm(b - a) / h)))
        for k in range(1, n + 1):
            pts.append(a + (b - a) * k / n)
    xz = np.array(pts)
    ny = max(1, int(round(width / h)))
    y = np.linspace(-width / 2, width / 2, ny + 1)
    X = np.array([[p[0], yy, p[1]] for yy in y for p in xz])
    m = len(xz)
    cells = []
    for j in range(ny):
        for i in range(m - 1):
            a = j * m + i
            # the gas is above the sheet (between it and the lid it is sealed to): the
            # normals point down, out of the gas, towards the laminate
            cells.append([a, a + m, a + m + 1, a + 1])
    return X, np.array(cells)


if __name__ == "__main__":
    for name, (corners, width) in PROFILES.items():
        for h in (3.0, 6.0):
            X, cells = sheet(corners, width, h)
            path = HERE / f"bladder_{name}_{h:.0f}mm.vtu"
            meshio.write(path, meshio.Mesh(X, [("quad", cells)]))
            print(f"{path.name}: {len(X)} nodes, {len(cells)} quads")
