"""Write the bladder meshes of the flange decks (run from this folder:
../../.venv/bin/python make_bladders.py).

Each bladder is a sheet over the laminate, sealed to the tool all round: across the
laminate (|y| up to 2 mm beyond its side edges) its cross-section is a polyline in the
(x, z) plane, a slope from its inner edge (low, over the inner end of the tool) up to just
above the laminate, then flat over the laminate to its outer edge; beyond that it falls to
1 mm above the tool surface at its side edges (y = +-55). The sheet lies above the laminate
and the tool everywhere; the deck holds its edge (select: boundary) and fills it with air.
Sealed only at the height of the tent (the first version), the sheet could not come down
round the laminate's side edges, which were left free over the radii (docs/flange.md).
"""

import sys
from pathlib import Path

import meshio
import numpy as np

from afpform.model.tools import _flange_profile

HERE = Path(__file__).parent
OUT = Path(sys.argv[1]) if len(sys.argv) > 1 else HERE
# the decks' tools: radius_bottom, radius_top, height, top and bottom flange widths, fillet
TOOLS = {"z": (254.0, 285.8, 31.75, 30.0, 50.0, 6.35), "l": (254.0, 285.8, 31.75, 25.4, 0.0, 6.35)}
HALF_WIDTH = 38.1                    # the laminates' half width along y
# (x, z) corners of each bladder's profile and its width along y (mm)
PROFILES = {
    # Z: inner edge over the bottom flange, up to 1 mm above the 6.41 mm laminate at its
    # inner edge (x = 235, z = 31.75 + 6.41), flat to beyond the outer edge (313.5)
    "z": ([(205.0, 4.0), (233.0, 39.2), (325.0, 39.2)], 110.0),
    # L: inner edge beyond the web's foot, up over the laminate's inner edge (x = 267)
    "l": ([(245.0, 4.0), (265.0, 39.2), (320.0, 39.2)], 110.0),
}


def tool_height(name, r):
    """z of the tool surface at radius r (the cross-section, as a function of r)."""
    rb, rt, H, wt, wb, rho = TOOLS[name]
    pr, pz = _flange_profile(rb, rt, H, wt, wb, rho, rho, 0.2)
    return np.interp(r, pr, pz)


def sheet(name, corners, width, h):
    pts = [np.array(corners[0], float)]
    for a, b in zip(corners[:-1], corners[1:], strict=True):
        a, b = np.array(a, float), np.array(b, float)
        n = max(1, int(round(np.linalg.norm(b - a) / h)))
        for k in range(1, n + 1):
            pts.append(a + (b - a) * k / n)
    xz = np.array(pts)
    ny = max(1, int(round(width / h)))
    y = np.linspace(-width / 2, width / 2, ny + 1)
    X = []
    y0 = HALF_WIDTH + 2.0
    for yy in y:
        for p in xz:
            z = p[1]
            if abs(yy) > y0:
                # down to 1 mm above the tool at the side edge (a smooth blend)
                s_ = (abs(yy) - y0) / (width / 2 - y0)
                w = 0.5 - 0.5 * np.cos(np.pi * s_)
                zt = tool_height(name, np.hypot(p[0], yy)) + 1.0
                z = (1 - w) * z + w * min(z, zt)
            X.append([p[0], yy, z])
    X = np.array(X)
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
            X, cells = sheet(name, corners, width, h)
            path = OUT / f"bladder_{name}_{h:.0f}mm.vtu"
            meshio.write(path, meshio.Mesh(X, [("quad", cells)]))
            print(f"{path.name}: {len(X)} nodes, {len(cells)} quads")
