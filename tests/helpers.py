"""Small canonical models shared by the tests (built without decks)."""

from __future__ import annotations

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


def set_damping(model, q, curve=-1):
    model.dq = np.full((model.n_nodes, 1), float(q))
    model.dq_curve = np.array([curve], dtype=np.int64)


def set_point_loads(model, nodes, values, curve=-1):
    nodes = np.asarray(nodes, dtype=np.int64)
    model.pl_node = nodes
    model.pl_val = np.tile(np.asarray(values, float), (len(nodes), 1))
    model.pl_curve = np.full(len(nodes), curve, dtype=np.int64)
