"""Cells of a frame above a threshold: their area and the connected regions they form.

Used by the sweep summary (`reduce: count_above | area_above | regions_above`) to turn a
cell field such as the wrinkle indicator into "how much" and "how many": a wrinkle is a
connected region of cells whose indicator exceeds the threshold, cells being connected
when they share a node (so the cells of a crest that runs diagonally to the mesh still form
one region).

Arrays: points (n,3) current node positions; conn (e,k) node indices of the cells, k = 3
(triangles) or 4 (quads, a degenerate quad with conn[:, 3] == conn[:, 2] is a triangle);
mask (e,) bool, the cells above the threshold.
"""

from __future__ import annotations

import numpy as np


def cell_areas(points: np.ndarray, conn: np.ndarray) -> np.ndarray:
    """Area of each cell (e,) in the current configuration [length^2].

    Quads: half the norm of the diagonals' cross product (exact for a flat quad, the
    area of the mean plane's projection for a warped one); triangles: half the edges'
    cross product."""
    x = np.asarray(points, dtype=np.float64)
    conn = np.asarray(conn)
    if conn.shape[1] == 3:
        n = np.cross(x[conn[:, 1]] - x[conn[:, 0]], x[conn[:, 2]] - x[conn[:, 0]])
    elif conn.shape[1] == 4:
        n = np.cross(x[conn[:, 2]] - x[conn[:, 0]], x[conn[:, 3]] - x[conn[:, 1]])
    else:
        raise ValueError(f"cells of {conn.shape[1]} nodes: expected triangles or quads")
    return 0.5 * np.linalg.norm(n, axis=1)


def region_labels(conn: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Region of each cell (e,) int: -1 where mask is False, else 0, 1, ... numbered in the
    order of each region's first cell; two masked cells are in one region when a chain of
    masked cells, each sharing a node with the next, joins them.

    Label propagation: every masked cell starts with its own index, then cells and nodes
    take the smallest label around them until nothing changes (as many sweeps as the
    longest chain of a region is long; the sweeps touch the masked cells only)."""
    conn = np.asarray(conn)
    mask = np.asarray(mask, dtype=bool)
    out = np.full(conn.shape[0], -1, dtype=np.int64)
    sel = np.flatnonzero(mask)
    if sel.size == 0:
        return out
    c = conn[sel]
    lab = np.arange(sel.size, dtype=np.int64)
    big = sel.size
    node = np.full(int(conn.max()) + 1, big, dtype=np.int64)
    while True:
        node[c.ravel()] = big
        np.minimum.at(node, c.ravel(), np.repeat(lab, c.shape[1]))
        new = node[c].min(axis=1)
        if np.array_equal(new, lab):
            break
        lab = new
    _, first, inv = np.unique(lab, return_index=True, return_inverse=True)
    order = np.argsort(np.argsort(first))        # regions numbered by their first cell
    out[sel] = order[inv]
    return out


def regions_above(conn: np.ndarray, values: np.ndarray, threshold: float,
                  min_cells: int = 1) -> int:
    """Number of connected regions (region_labels) of cells with values > threshold that
    hold at least min_cells cells (NaN is never above)."""
    v = np.asarray(values, dtype=np.float64)
    with np.errstate(invalid="ignore"):
        lab = region_labels(conn, v > threshold)
    if lab.max(initial=-1) < 0:
        return 0
    sizes = np.bincount(lab[lab >= 0])
    return int(np.count_nonzero(sizes >= min_cells))
