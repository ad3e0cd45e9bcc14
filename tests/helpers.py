"""Small canonical models shared by the tests (built without decks)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np

from afpform.model.build import add_constraints, shell_model
from afpform.model.mesh import plate_mesh

STEEL = {"type": "elastic", "density": 7.85e-6, "E": 210.0, "nu": 0.3}


def distorted_patch(seed: int = 0, n: int = 4, size: float = 10.0, amp: float = 0.18):
    """An n x n plate whose interior nodes are moved randomly (by amp * h): (x (k,3), conn (e,4))."""
    m = plate_mesh((size, size), elements=(n, n))
    x = m.x.copy()
    h = size / n
    rng = np.random.default_rng(seed)
    inner = (x[:, 0] > 1e-9) & (x[:, 0] < size - 1e-9) & (x[:, 1] > 1e-9) & (x[:, 1] < size - 1e-9)
    x[inner, :2] += rng.uniform(-amp * h, amp * h, size=(inner.sum(), 2))
    return x, m.conn.copy()


def strip(length, width, nx, ny, card, thickness, **kw):
    """Cantilever strip along x clamped at x = 0: (model, mesh, root nodes, tip nodes)."""
    m = plate_mesh((length, width), elements=(nx, ny))
    model = shell_model(m.x, m.conn, card, thickness, **kw)
    root = np.flatnonzero(np.isclose(m.x[:, 0], 0.0))
    tip = np.flatnonzero(np.isclose(m.x[:, 0], length))
    add_constraints(model, root, ["ux", "uy", "uz", "rx", "ry", "rz"], group="root")
    return model, m, root, tip


def set_damping(model, q, curve=-1, dofs=0):
    """One mass-proportional damping item of rate q on every node (dofs: physics.loads.DQ_*)."""
    model.dq = np.full((model.n_nodes, 1), float(q))
    model.dq_curve = np.array([curve], dtype=np.int64)
    model.dq_dof = np.array([dofs], dtype=np.int64)


def set_point_loads(model, nodes, values, curve=-1):
    nodes = np.asarray(nodes, dtype=np.int64)
    model.pl_node = nodes
    model.pl_val = np.tile(np.asarray(values, float), (len(nodes), 1))
    model.pl_curve = np.full(len(nodes), curve, dtype=np.int64)


def diamond_strip(m: int, n: int, h: float):
    """Strip [0, 2 m h] x [0, 2 n h] meshed with element edges at +-45 degrees to its length.

    Nodes on the lattice (i h, j h) with i + j even; interior cells are diamonds
    centred at i + j odd, cut in half (triangles) along the four sides.
    Returns (x (k,3), conn (e,4)) with triangles as degenerate quads.
    """
    ids = {}
    pts = []
    for j in range(2 * n + 1):
        for i in range(2 * m + 1):
            if (i + j) % 2 == 0:
                ids[i, j] = len(pts)
                pts.append((i * h, j * h, 0.0))
    cells = []
    for j in range(2 * n + 1):
        for i in range(2 * m + 1):
            if (i + j) % 2 == 0:
                continue
            ring = [(i, j - 1), (i + 1, j), (i, j + 1), (i - 1, j)]   # counter-clockwise
            inside = [p for p in ring if p in ids]
            if len(inside) == 4:
                cells.append([ids[p] for p in ring])
            elif len(inside) == 3:
                tri = [ids[p] for p in inside]
                cells.append(tri + [tri[-1]])
    return np.array(pts, float), np.array(cells, dtype=np.int64)


def run_deck(deck: Path, out: Path, threads: int = 1) -> Path:
    """afpform run deck --out out in a subprocess (as a user would); asserts it exits 0."""
    res = subprocess.run([sys.executable, "-m", "afpform.cli", "run", str(deck), "--out",
                          str(out), "--no-progress", "--threads", str(threads)],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
    return out
