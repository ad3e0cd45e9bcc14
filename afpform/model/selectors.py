"""Node and element selections for deck `sets` (pure numpy, vectorised).

Every selector returns a sorted, unique, int64 array of 0-based indices. An
empty result raises SelectionError (unless ``allow_empty=True``) whose message
gives the model's bounding box and the nodes/elements that came nearest, so
that the deck loader can turn it into a useful deck error.

Boxes are closed (a point on the box surface is inside); planes select
|(p - point)·n̂| <= tol. Element selections use the element centre
(centroid of its distinct nodes).
"""

from __future__ import annotations

import numpy as np

from .mesh import Mesh, element_centres

__all__ = [
    "SelectionError",
    "all_elements",
    "all_nodes",
    "boundary_elements",
    "boundary_nodes",
    "by_ids",
    "elements_in_box",
    "elements_on_plane",
    "nodes_in_box",
    "nodes_on_plane",
    "plate_edge_elements",
    "plate_edge_nodes",
]

EDGES = ("xmin", "xmax", "ymin", "ymax")
EDGE_TOL = 1e-6   # relative to the larger plate side


class SelectionError(ValueError):
    """A selection that is empty or cannot be made."""


# --------------------------------------------------------------------------- helpers

def _points(x, name: str = "x") -> np.ndarray:
    p = np.asarray(x, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3:
        raise SelectionError(f"{name} must be an (n, 3) array of coordinates, got shape {p.shape}")
    return p


def _vec(v, name: str) -> np.ndarray:
    try:
        a = np.asarray(v, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise SelectionError(f"{name} must be 3 numbers, got {v!r}") from exc
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise SelectionError(f"{name} must be 3 finite numbers, got {v!r}")
    return a


def _fmt(v) -> str:
    return "[" + ", ".join(f"{float(c):.6g}" for c in v) + "]"


def _bbox_text(p: np.ndarray, what: str) -> str:
    if p.shape[0] == 0:
        return f"there are no {what}"
    return f"the {what} span min {_fmt(p.min(0))} max {_fmt(p.max(0))}"


def _nearest_text(dist: np.ndarray, p: np.ndarray, what: str, how: str) -> str:
    """'3 nodes come nearest, 0.5 <how>, e.g. at [..]' for the minimum of dist."""
    if dist.size == 0:
        return ""
    d = float(dist.min())
    near = np.flatnonzero(dist <= d + 1e-9 * max(d, 1e-300) + 1e-12 * _span(p))
    one = what[:-1] if what.endswith("s") else what
    count = f"{near.size} {what if near.size > 1 else one}"
    verb = "come" if near.size > 1 else "comes"
    return f"; nearest: {count} {verb} within {d:.6g} {how}, e.g. at {_fmt(p[near[0]])}"


def _span(p: np.ndarray) -> float:
    return float(np.linalg.norm(p.max(0) - p.min(0))) if p.shape[0] else 0.0


def _result(mask: np.ndarray) -> np.ndarray:
    return np.flatnonzero(mask).astype(np.int64)


def _box(lo, hi) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = _vec(lo, "box min"), _vec(hi, "box max")
    if np.any(lo > hi):
        raise SelectionError(f"box min {_fmt(lo)} must not exceed box max {_fmt(hi)} "
                             f"in any coordinate")
    return lo, hi


def _plane(point, normal, tol) -> tuple[np.ndarray, np.ndarray, float]:
    point, normal = _vec(point, "plane point"), _vec(normal, "plane normal")
    length = float(np.linalg.norm(normal))
    if not length > 0.0:
        raise SelectionError("plane normal must not be the zero vector")
    tol = float(tol)
    if not (np.isfinite(tol) and tol >= 0.0):
        raise SelectionError(f"plane tol must be a finite length >= 0, got {tol!r}")
    return point, normal / length, tol


def _box_select(p: np.ndarray, lo, hi, what: str, allow_empty: bool) -> np.ndarray:
    lo, hi = _box(lo, hi)
    inside = np.all((p >= lo) & (p <= hi), axis=1)
    out = _result(inside)
    if out.size == 0 and not allow_empty:
        gap = np.maximum(np.maximum(lo - p, p - hi), 0.0)
        dist = np.linalg.norm(gap, axis=1)
        raise SelectionError(
            f"no {what} inside the box min {_fmt(lo)} max {_fmt(hi)}; "
            f"{_bbox_text(p, what)}{_nearest_text(dist, p, what, 'of the box')}")
    return out


def _plane_select(p: np.ndarray, point, normal, tol, what: str, allow_empty: bool):
    point, n, tol = _plane(point, normal, tol)
    dist = np.abs((p - point) @ n)
    out = _result(dist <= tol)
    if out.size == 0 and not allow_empty:
        raise SelectionError(
            f"no {what} within tol {tol:.6g} of the plane through {_fmt(point)} with normal "
            f"{_fmt(n)}; {_bbox_text(p, what)}{_nearest_text(dist, p, what, 'of the plane')}")
    return out


# --------------------------------------------------------------------------- nodes

def all_nodes(mesh: Mesh) -> np.ndarray:
    return np.arange(mesh.x.shape[0], dtype=np.int64)


def all_elements(mesh: Mesh) -> np.ndarray:
    return np.arange(mesh.conn.shape[0], dtype=np.int64)


def nodes_in_box(x, lo, hi, *, allow_empty: bool = False) -> np.ndarray:
    """Nodes with lo <= x <= hi in every coordinate (closed box)."""
    return _box_select(_points(x), lo, hi, "nodes", allow_empty)


def nodes_on_plane(x, point, normal, tol, *, allow_empty: bool = False) -> np.ndarray:
    """Nodes with |(x - point)·n̂| <= tol, n̂ = normal / |normal|."""
    return _plane_select(_points(x), point, normal, tol, "nodes", allow_empty)


def _edge_mask(mesh: Mesh, which: str) -> np.ndarray:
    if which not in EDGES:
        raise SelectionError(f"edge must be one of {', '.join(EDGES)}, got {which!r}")
    info = getattr(mesh, "plate", None)
    if info is None:
        raise SelectionError(f"edge: {which} needs a generated plate (mesh: plate); "
                             f"this mesh has no plate frame (use box or plane instead)")
    uv = info.local_coordinates(mesh.x)
    lx, ly = info.size
    tol = EDGE_TOL * max(lx, ly)
    col = 0 if which[0] == "x" else 1
    target = 0.0 if which.endswith("min") else (lx, ly)[col]
    return np.abs(uv[:, col] - target) <= tol


def plate_edge_nodes(mesh: Mesh, which: str, *, allow_empty: bool = False) -> np.ndarray:
    """Nodes on edge 'xmin' | 'xmax' | 'ymin' | 'ymax' of a generated plate, in its own frame."""
    mask = _edge_mask(mesh, which)
    out = _result(mask)
    if out.size == 0 and not allow_empty:
        raise SelectionError(f"no nodes on plate edge {which}; "
                             f"{_bbox_text(mesh.x, 'nodes')}")
    return out


# --------------------------------------------------------------------------- elements

def elements_in_box(x, conn, lo, hi, *, allow_empty: bool = False) -> np.ndarray:
    """Elements whose centre lies in the closed box lo..hi."""
    c = element_centres(_points(x), np.asarray(conn))
    return _box_select(c, lo, hi, "element centres", allow_empty)


def elements_on_plane(x, conn, point, normal, tol, *, allow_empty: bool = False) -> np.ndarray:
    """Elements whose centre c has |(c - point)·n̂| <= tol."""
    c = element_centres(_points(x), np.asarray(conn))
    return _plane_select(c, point, normal, tol, "element centres", allow_empty)


def plate_edge_elements(mesh: Mesh, which: str, *, allow_empty: bool = False) -> np.ndarray:
    """Elements with at least one node on the given edge of a generated plate."""
    node_mask = _edge_mask(mesh, which)
    out = _result(np.any(node_mask[mesh.conn], axis=1))
    if out.size == 0 and not allow_empty:
        raise SelectionError(f"no elements touch plate edge {which}; "
                             f"{_bbox_text(mesh.x, 'nodes')}")
    return out


# --------------------------------------------------------------------------- ids

def free_edges(conn) -> np.ndarray:
    """(k,2) edges (sorted node pairs) used by one element only."""
    c = np.asarray(conn, dtype=np.int64)
    e = np.concatenate([c[:, [0, 1]], c[:, [1, 2]], c[:, [2, 3]], c[:, [3, 0]]])
    e = np.sort(e[e[:, 0] != e[:, 1]], axis=1)
    u, cnt = np.unique(e, axis=0, return_counts=True)
    return u[cnt == 1]


def boundary_nodes(conn, *, allow_empty: bool = False) -> np.ndarray:
    """Nodes on the free boundary of the mesh (edges used by one element only)."""
    out = np.unique(free_edges(conn))
    if not len(out) and not allow_empty:
        raise SelectionError("the mesh has no free boundary (it is closed)")
    return out.astype(np.int64)


def boundary_elements(conn, *, allow_empty: bool = False) -> np.ndarray:
    """Elements with a node on the free boundary."""
    nodes = boundary_nodes(conn, allow_empty=allow_empty)
    return _result(np.isin(np.asarray(conn), nodes).any(axis=1))


def by_ids(ids_1based, original_ids, *, what: str = "node") -> np.ndarray:
    """0-based indices of the entities numbered ids_1based in original_ids (1-based numbers).

    ``original_ids`` is Mesh.original_node_ids or Mesh.original_cell_ids
    (position k holds the user-facing number of entity k). Repeated ids are
    allowed; unknown ids raise SelectionError listing up to 10 of them.
    """
    orig = np.asarray(original_ids)
    if orig.ndim != 1 or not np.issubdtype(orig.dtype, np.integer):
        raise SelectionError("original ids must be a 1-D integer array")
    raw = np.asarray(ids_1based).reshape(-1) if not np.isscalar(ids_1based) \
        else np.asarray([ids_1based])
    if raw.size == 0:
        raise SelectionError(f"ids: the list of {what} numbers is empty")
    if raw.dtype == bool or not (np.issubdtype(raw.dtype, np.integer)
                                 or (np.issubdtype(raw.dtype, np.floating)
                                     and np.all(np.isfinite(raw))
                                     and np.all(raw == np.round(raw)))):
        raise SelectionError(f"ids: {what} numbers must be integers, got {ids_1based!r}")
    want = raw.astype(np.int64)
    order = np.argsort(orig, kind="stable")
    sorted_ids = orig[order].astype(np.int64)
    pos = np.minimum(np.searchsorted(sorted_ids, want), max(sorted_ids.size - 1, 0))
    found = sorted_ids[pos] == want if sorted_ids.size else np.zeros(want.shape, dtype=bool)
    if not np.all(found):
        unknown = np.unique(want[~found])
        shown = ", ".join(str(int(i)) for i in unknown[:10])
        more = f" (and {unknown.size - 10} more)" if unknown.size > 10 else ""
        have = (f"the mesh numbers its {orig.size} {what}s from {int(sorted_ids[0])} "
                f"to {int(sorted_ids[-1])}" if sorted_ids.size else f"the mesh has no {what}s")
        if sorted_ids.size and sorted_ids[-1] - sorted_ids[0] + 1 != sorted_ids.size:
            have += " with gaps"
        raise SelectionError(f"ids: {unknown.size} unknown {what} number(s): {shown}{more}; "
                             f"{have}")
    return np.unique(order[pos]).astype(np.int64)
