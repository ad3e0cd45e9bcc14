"""Forming results of a laminate: wrinkle indicator, draw-in, ply-to-ply slip, delamination.

All three are written into every frame of a model with shells (the last two only where
they exist) and are plain numpy on the state; the one search (the initial material point
of every ply node on its neighbour ply) runs once per model in a numba kernel.

- ``wrinkle`` (e,) [deg]: the angle between an element's normal and the normal of its
  smoothed neighbourhood (element normals averaged to the nodes and back, ``rings`` times,
  area weighted, within its part). A smooth surface (plane, sphere, cylinder, the tool the
  ply lies on) gives ~0 at any curvature, since the mean normal of a symmetric patch is the
  centre normal; a wave of amplitude a and wavelength lambda gives up to atan(2 pi a /
  lambda) when lambda is well below the wrinkle length L. Each ring is a diffusion step
  (a wave of wave number k keeps cos^2(k h / 2) of itself per ring, h the element size),
  so ``rings_for(L, h)`` = 0.121 (L/h)^2 rings keep 30 % of a wave of length L and remove
  > 99 % of one of L / 2. It measures waviness relative to the shape the ply follows, with
  no tool needed.
- ``draw_in`` (n,) [length]: at the nodes of a part's free boundary, the in-plane
  displacement toward the inside of the part, -u . m with m the outward in-plane normal of
  the boundary in the reference configuration; NaN inside the part.
- ``ply_slip`` (n,) [length]: for the nodes of a ply in a ply-ply contact, the relative
  tangential displacement to the neighbour ply at the material point the node started over
  (its initial closest point on the other ply, fixed in that ply's material):
  |P (u_node - sum_i w_i u_i)|, P the projector off the current normal of that triangle;
  largest over the node's neighbour plies; NaN for nodes in no ply-ply pair.
- ``delamination`` (n,) [length]: the opening between a ply node and its neighbour plies at
  the current positions, distance to the nearest triangle of the other ply minus both half
  thicknesses (0 in contact), largest over the node's pairs; NaN beyond the search depth,
  and beside the other ply's edge (where the nearest point is on that edge).
  The largest per pair is the history ``contact/<a>-<b>/gap_max``.
- ``tow_angle``, ``tow_rotation`` (e,) [deg]: for the plies listed in
  output.frames.tow_rotation, the fibre angle relative to a reference ply at the same place
  now, and its change since the start (TowAngles).
"""

from __future__ import annotations

import numpy as np
from numba import prange

from ..physics.contact.geometry import closest_on_facet, closest_on_triangle
from ..physics.contact.grid import (
    COARSE_KEY,
    cell_index,
    gather_candidates,
    hash_facets,
    neighbour_bucket,
)
from ..physics.jit import kernel

WRINKLE_RINGS = 3
MAX_RINGS = 400


def rings_for(length: float, h: float) -> int:
    """Smoothing rings for the wrinkle length L (waves up to L count as wrinkles) at element
    size h: Gaussian width sigma = 0.246 L, rings = 2 sigma^2 / h^2."""
    return int(min(MAX_RINGS, max(1, np.ceil(0.121 * (length / h) ** 2))))


def element_normals_now(x, conn):
    """Unit normals (e,3) and areas (e,) of the current elements (diagonal cross product)."""
    d = np.cross(x[conn[:, 2]] - x[conn[:, 0]], x[conn[:, 3]] - x[conn[:, 1]])
    tri = conn[:, 3] == conn[:, 2]
    if tri.any():
        d[tri] = np.cross(x[conn[tri, 1]] - x[conn[tri, 0]], x[conn[tri, 2]] - x[conn[tri, 0]])
    a = np.linalg.norm(d, axis=1)
    return d / np.maximum(a, 1e-300)[:, None], 0.5 * a


def wrinkle_indicator(x, conn, rings: int = WRINKLE_RINGS) -> np.ndarray:
    """Angle [deg] (e,) between each element normal and its smoothed neighbourhood normal."""
    n_e, area = element_normals_now(x, conn)
    nn = x.shape[0]
    flat = conn.reshape(-1)
    cnt = np.bincount(flat, minlength=nn).astype(float)
    s = n_e * area[:, None]
    for _ in range(max(1, int(rings))):
        node = np.zeros((nn, 3))
        np.add.at(node, flat, np.repeat(s, 4, axis=0))
        node /= np.maximum(cnt, 1.0)[:, None]
        s = node[conn].mean(axis=1)
    smooth = s / np.maximum(np.linalg.norm(s, axis=1), 1e-300)[:, None]
    c = np.clip(np.abs(np.einsum("ij,ij->i", n_e, smooth)), 0.0, 1.0)
    return np.degrees(np.arccos(c))


def boundary_normals(x0, conn, mirror=None):
    """Free-boundary nodes of every part and their outward in-plane normals (reference).

    Returns (nodes (b,), normals (b,3)): edges used by one element are boundary edges (parts
    share no nodes), except those along a mirror plane (mirror (n,) int64: Model.node_mirror,
    both nodes on the same plane); a node's normal is the sum over its boundary edges of
    edge x element normal, turned away from the element, normalised."""
    n_e, _ = element_normals_now(x0, conn)
    e = np.concatenate([conn[:, [a, (a + 1) % 4]] for a in range(4)])
    own = np.tile(np.arange(len(conn)), 4)
    keep = e[:, 0] != e[:, 1]                      # the collapsed edge of a triangle
    edges, owner = e[keep], own[keep]
    key = np.sort(edges, axis=1)
    _, inv, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    free = cnt[inv.ravel()] == 1
    if mirror is not None and len(mirror):
        free &= (mirror[edges[:, 0]] & mirror[edges[:, 1]]) == 0
    fe, fo = edges[free], owner[free]
    t = x0[fe[:, 1]] - x0[fe[:, 0]]
    m = np.cross(t, n_e[fo])                       # outward for counter-clockwise elements
    centre = x0[conn[fo]].mean(axis=1)
    mid = 0.5 * (x0[fe[:, 0]] + x0[fe[:, 1]])
    flip = np.einsum("ij,ij->i", m, mid - centre) < 0
    m[flip] *= -1.0
    acc = np.zeros_like(x0)
    np.add.at(acc, fe[:, 0], m)
    np.add.at(acc, fe[:, 1], m)
    nodes = np.unique(fe.ravel())
    nrm = acc[nodes]
    nrm /= np.maximum(np.linalg.norm(nrm, axis=1), 1e-300)[:, None]
    return nodes, nrm


@kernel
def _initial_points(x, nodes, ngroup, fgroup, tri, cell_h, margin, facet_hash, grid_count,
                    grid_start, grid_facets, cand, best_f, best_p):
    """For each node, the closest point best_p (k,3) on the facets of its group and the facet
    best_f (k,) (-1: none within margin of the facets' boxes)."""
    big_h = hash_facets(x, tri, fgroup, cell_h, margin, facet_hash, grid_count, grid_start,
                        grid_facets)
    for s in range(nodes.shape[0]):
        n = nodes[s]
        nc = gather_candidates(x, n, -1, ngroup[s], fgroup, x, tri, cell_h, big_h, margin,
                               grid_start, grid_facets, cand, s)
        dbest = 1e300
        best_f[s] = -1
        for r in range(nc):
            f = cand[s, r]
            a, b, c = tri[f, 0], tri[f, 1], tri[f, 2]
            px, py, pz = closest_on_facet(x, n, a, b, c)
            d = (px - x[n, 0]) ** 2 + (py - x[n, 1]) ** 2 + (pz - x[n, 2]) ** 2
            if d < dbest:
                dbest = d
                best_f[s] = f
                best_p[s, 0] = px
                best_p[s, 1] = py
                best_p[s, 2] = pz


@kernel
def _nearest_on_level(p, s, g, key, x, tri, fgroup, cell_h, grid_start, grid_facets, best):
    """The squared distance and facet (best, f) of the facet of group g nearest to p[s]
    among the 27 cells (size cell_h, hash group key) around it, if nearer than best (f = -1:
    none nearer)."""
    T = grid_start.shape[0] - 1
    i0 = cell_index(p[s, 0], cell_h)
    j0 = cell_index(p[s, 1], cell_h)
    k0 = cell_index(p[s, 2], cell_h)
    bf = -1
    for cc in range(27):
        hsh = neighbour_bucket(i0, j0, k0, cc, key, T)
        for q in range(grid_start[hsh], grid_start[hsh + 1]):
            f = grid_facets[q]
            if fgroup[f] != g:
                continue
            a, b, c = tri[f, 0], tri[f, 1], tri[f, 2]
            px, py, pz = closest_on_triangle(p[s, 0], p[s, 1], p[s, 2], x[a, 0], x[a, 1],
                                             x[a, 2], x[b, 0], x[b, 1], x[b, 2], x[c, 0],
                                             x[c, 1], x[c, 2])
            d = (px - p[s, 0]) ** 2 + (py - p[s, 1]) ** 2 + (pz - p[s, 2]) ** 2
            if d < best:
                best = d
                bf = f
    return best, bf


@kernel(parallel=True)
def _nearest_facets(p, pgroup, x, tri, fgroup, cell_h, big_h, grid_start, grid_facets,
                    best_f, best_d):
    """best_f (k,), best_d (k,): the facet of tri nearest to each point p (k,3) and its
    distance, among the facets with fgroup[f] == pgroup[s] in the 27 grid cells around it
    and (big_h > 0) in the 27 coarse cells (the grid hashed with fgroup by hash_facets, which
    returned big_h). Hashed with margin r, every facet within r of the point is in those
    cells, so the nearest is found wherever it lies within r. best_f = -1, best_d = inf:
    none there."""
    for s in prange(p.shape[0]):
        g = pgroup[s]
        best, bf = _nearest_on_level(p, s, g, g, x, tri, fgroup, cell_h, grid_start,
                                     grid_facets, np.inf)
        if big_h > 0.0:
            best, bc = _nearest_on_level(p, s, g, g + COARSE_KEY, x, tri, fgroup, big_h,
                                         grid_start, grid_facets, best)
            if bc >= 0:
                bf = bc
        best_f[s] = bf
        best_d[s] = np.sqrt(best)


class TowAngles:
    """Fibre angle of each element of a ply relative to a reference ply at the same place
    (the element of the reference ply under its centre now: the nearest of its triangles),
    signed about the element normal, folded into (-90, 90] deg: ``tow_angle``; and its
    change since the start, ``tow_rotation`` (deg). pairs: {ply: reference ply}."""

    def __init__(self, model, pairs: dict | None):
        self.model = model
        self.pairs = []
        for ply, ref in (pairs or {}).items():
            e = np.flatnonzero(model.epart == model.part_names.index(ply))
            r = np.flatnonzero(model.epart == model.part_names.index(ref))
            c = model.conn[r]
            tri_ = c[:, 3] == c[:, 2]
            tri = np.ascontiguousarray(np.concatenate([c[:, [0, 1, 2]], c[~tri_][:, [0, 2, 3]]]))
            owner = np.concatenate([r, r[~tri_]])
            edges = np.linalg.norm(model.x0[c] - np.roll(model.x0[c], -1, axis=1), axis=2)
            nf = len(tri)
            T = 1 << max(6, int(np.ceil(np.log2(2 * nf))))
            self.pairs.append(dict(elems=e, tri=tri, owner=owner, cell=2.0 * float(edges.max()),
                                   fh=np.zeros(nf, np.int64), gc=np.zeros(T, np.int64),
                                   gs=np.zeros(T + 1, np.int64), gf=np.zeros(nf, np.int64),
                                   best=np.zeros(len(e), np.int64), dist=np.zeros(len(e)),
                                   any=np.full(max(len(e), nf), -1, np.int64)))
        self.initial = None

    def _angles(self, x, fibre) -> np.ndarray:
        m = self.model
        out = np.full(m.n_elems, np.nan)
        if not self.pairs:
            return out
        n_e, _ = element_normals_now(x, m.conn)
        centre = x[m.conn].mean(axis=1)
        for pr in self.pairs:
            # the nearest triangle is found wherever it lies within half a cell (the largest
            # reference edge), however far the reference ply's facets stretch
            big_h = hash_facets(x, pr["tri"], pr["any"], pr["cell"], 0.5 * pr["cell"], pr["fh"],
                                pr["gc"], pr["gs"], pr["gf"])
            e = pr["elems"]
            _nearest_facets(np.ascontiguousarray(centre[e]), pr["any"], x, pr["tri"], pr["any"],
                            pr["cell"], big_h, pr["gs"], pr["gf"], pr["best"], pr["dist"])
            ok = pr["best"] >= 0
            a = fibre[e[ok]]
            b = fibre[pr["owner"][pr["best"][ok]]]
            nrm = n_e[e[ok]]
            b = b - np.einsum("ij,ij->i", b, nrm)[:, None] * nrm
            ang = np.degrees(np.arctan2(np.einsum("ij,ij->i", np.cross(b, a), nrm),
                                        np.einsum("ij,ij->i", a, b)))
            out[e[ok]] = (ang + 90.0) % 180.0 - 90.0      # a fibre has no sign
            out[e[ok][out[e[ok]] == -90.0]] = 90.0
        return out

    def cell_data(self, x, fibre) -> dict:
        """{'tow_angle', 'tow_rotation'} (e,) [deg], NaN outside the listed plies."""
        if not self.pairs:
            return {}
        if self.initial is None:
            f0 = self.model.fibre0
            n0, _ = element_normals_now(self.model.x0, self.model.conn)
            f0 = f0 - np.einsum("ij,ij->i", f0, n0)[:, None] * n0
            self.initial = self._angles(self.model.x0, f0 / np.linalg.norm(f0, axis=1)[:, None])
        now = self._angles(x, fibre)
        return {"tow_angle": now, "tow_rotation": (now - self.initial + 90.0) % 180.0 - 90.0}


def _barycentric(p, a, b, c):
    """Barycentric weights (k,3) of points p (k,3) in triangles abc (each (k,3))."""
    v0, v1, v2 = b - a, c - a, p - a
    d00 = np.einsum("ij,ij->i", v0, v0)
    d01 = np.einsum("ij,ij->i", v0, v1)
    d11 = np.einsum("ij,ij->i", v1, v1)
    d20 = np.einsum("ij,ij->i", v2, v0)
    d21 = np.einsum("ij,ij->i", v2, v1)
    den = np.where(np.abs(d00 * d11 - d01 * d01) > 0, d00 * d11 - d01 * d01, 1.0)
    v = (d11 * d20 - d01 * d21) / den
    w = (d00 * d21 - d01 * d20) / den
    return np.stack([1.0 - v - w, v, w], axis=1)


def ply_pair_entries(model) -> np.ndarray:
    """Mask (ns,) of the shell-contact entries between plies: not self contact, and not a
    pair with a fluid cell's shells (a bladder: its distance to a ply is no delamination,
    its sliding no ply slip)."""
    from ..physics.contact.pairs import PC_SELF
    if not len(model.sh_node):
        return np.zeros(0, bool)
    use = model.sp_code[model.sh_pair, PC_SELF] == 0
    if len(model.fc_node):
        bag = np.zeros(len(model.shell_pair_names), bool)
        bag[model.sh_pair[np.isin(model.sh_node, model.fc_node)]] = True
        bag[model.sh_fpair[np.isin(model.sh_tri, model.fc_node).any(axis=1)]] = True
        use &= ~bag[model.sh_pair]
    return use


def ply_slip_points(model) -> dict:
    """Initial material points of ply nodes on their neighbour plies: {'node' (k,), 'tri'
    (k,3) master triangle vertices, 'w' (k,3) weights}, one entry per node and ordered
    ply-ply pass (self contact is skipped); empty arrays without ply-ply contact."""
    empty = {"node": np.zeros(0, np.int64), "tri": np.zeros((0, 3), np.int64),
             "w": np.zeros((0, 3))}
    if not len(model.sh_node):
        return empty
    use = ply_pair_entries(model)
    nodes = np.ascontiguousarray(model.sh_node[use])
    if not len(nodes):
        return empty
    group = np.ascontiguousarray(model.sh_pair[use])
    tri = np.ascontiguousarray(model.sh_tri)
    nf = len(tri)
    T = 1 << max(6, int(np.ceil(np.log2(2 * nf))))
    fh = np.zeros(nf, np.int64)
    gc = np.zeros(T, np.int64)
    gs = np.zeros(T + 1, np.int64)
    gf = np.zeros(nf, np.int64)
    cand = np.zeros((len(nodes), 64), np.int64)
    bf = np.zeros(len(nodes), np.int64)
    bp = np.zeros((len(nodes), 3))
    margin = float(model.shell_depth)
    _initial_points(model.x0, nodes, group, np.ascontiguousarray(model.sh_fpair), tri,
                    float(model.shell_cell) + 2.0 * margin, margin, fh, gc, gs, gf, cand, bf, bp)
    ok = bf >= 0
    t = tri[bf[ok]]
    x0 = model.x0
    w = _barycentric(bp[ok], x0[t[:, 0]], x0[t[:, 1]], x0[t[:, 2]])
    return {"node": nodes[ok], "tri": t, "w": w}


def ply_slip(model, x, pts: dict) -> np.ndarray:
    """Ply-to-ply slip magnitude (n,) [length] at the current positions x (NaN: no pair)."""
    out = np.full(model.n_nodes, np.nan)
    if not len(pts["node"]):
        return out
    u = x - model.x0
    t, w, n = pts["tri"], pts["w"], pts["node"]
    rel = u[n] - np.einsum("kj,kjd->kd", w, u[t])
    nrm = np.cross(x[t[:, 1]] - x[t[:, 0]], x[t[:, 2]] - x[t[:, 0]])
    nrm /= np.maximum(np.linalg.norm(nrm, axis=1), 1e-300)[:, None]
    rel -= np.einsum("kd,kd->k", rel, nrm)[:, None] * nrm
    mag = np.linalg.norm(rel, axis=1)
    val = np.full(model.n_nodes, -1.0)
    np.maximum.at(val, n, mag)
    out[val >= 0] = val[val >= 0]
    return out


def draw_in(model, x, bnd) -> np.ndarray:
    """Inward in-plane displacement (n,) of the free-boundary nodes (NaN inside)."""
    nodes, m = bnd
    out = np.full(model.n_nodes, np.nan)
    if len(nodes):
        out[nodes] = -np.einsum("ij,ij->i", x[nodes] - model.x0[nodes], m)
    return out


class DelaminationSearch:
    """Openings between neighbour plies at the current positions: for every node of a
    ply-ply pass (self contact left out) the distance to the nearest triangle of the other
    ply minus both half thicknesses, searched within ``depth``."""

    def __init__(self, model, depth: float | None = None):
        self.model = model
        use = ply_pair_entries(model)
        self.nodes = np.ascontiguousarray(model.sh_node[use]) if len(model.sh_node) else \
            np.zeros(0, np.int64)
        if not len(self.nodes):
            return
        self.half = np.ascontiguousarray(model.sh_half[use])
        self.group = np.ascontiguousarray(model.sh_pair[use])
        hmax = float(model.sh_half.max() + model.sh_fhalf.max())
        self.depth = float(depth) if depth is not None else max(float(model.shell_depth),
                                                                 10.0 * hmax)
        edges = np.linalg.norm(model.x0[model.sh_tri] - np.roll(model.x0[model.sh_tri], -1,
                                                                 axis=1), axis=2)
        # a facet's reach from its centroid (<= 2/3 of its longest edge) plus the depth stays
        # under the cell while the mesh is undeformed: one grid level until facets stretch
        self.cell = max(float(edges.max()) + self.depth, 2.0 * self.depth)
        nf = len(model.sh_tri)
        T = 1 << max(6, int(np.ceil(np.log2(2 * nf))))
        self.fh = np.zeros(nf, np.int64)
        self.gc = np.zeros(T, np.int64)
        self.gs = np.zeros(T + 1, np.int64)
        self.gf = np.zeros(nf, np.int64)
        self.gap = np.zeros(len(self.nodes))
        self.best = np.zeros(len(self.nodes), np.int64)

    def __call__(self, x) -> tuple[np.ndarray, np.ndarray]:
        """(opening per node (n,), largest opening per shell pair (npairs,)): the node's
        largest positive opening over its pairs (0 in contact); NaN where nothing was found
        within the depth (and for nodes and pairs without ply-ply contact)."""
        m = self.model
        node = np.full(m.n_nodes, np.nan)
        pair = np.full(len(m.shell_pair_names), np.nan)
        if not len(self.nodes):
            return node, pair
        tri = m.sh_tri
        # hashed with the depth as margin: every facet within the depth of a node is found
        # (a split row's stretched facets on the coarse level)
        big_h = hash_facets(x, tri, m.sh_fpair, self.cell, self.depth, self.fh, self.gc,
                            self.gs, self.gf)
        _nearest_facets(np.ascontiguousarray(x[self.nodes]), self.group, x, tri, m.sh_fpair,
                        self.cell, big_h, self.gs, self.gf, self.best, self.gap)
        # the opening: distance minus both half thicknesses, within the depth, and only where
        # the nearest point lies across the other ply (the distance to its triangle's plane
        # is nearly the whole distance); beside a ply's edge (plies slid past each other)
        # the nearest point is on the edge and the distance is no opening
        far = ~(self.gap <= self.depth)
        f = np.maximum(self.best, 0)
        t = tri[f]
        nrm = np.cross(x[t[:, 1]] - x[t[:, 0]], x[t[:, 2]] - x[t[:, 0]])
        nrm /= np.maximum(np.linalg.norm(nrm, axis=1), 1e-300)[:, None]
        dn = np.abs(np.einsum("ij,ij->i", x[self.nodes] - x[t[:, 0]], nrm))
        beside = self.gap > 1.05 * dn + 1e-9 * self.depth
        self.gap -= self.half + m.sh_fhalf[f]
        self.gap[far | beside] = np.inf
        ok = np.isfinite(self.gap)
        if ok.any():
            node[np.unique(self.nodes[ok])] = 0.0
            np.maximum.at(node, self.nodes[ok], np.maximum(self.gap[ok], 0.0))
            pair[np.unique(self.group[ok])] = -np.inf
            np.maximum.at(pair, self.group[ok], self.gap[ok])
        return node, pair


class FormingFields:
    """The forming results of one model (the fixed searches done once, at construction)."""

    def __init__(self, model, wrinkle_length: float | None = None,
                 delamination_depth: float | None = None, tow_rotation: dict | None = None):
        """wrinkle_length: the longest wave counted as a wrinkle (length; None: 10 x the
        median element edge); delamination_depth: how far the opening between plies is
        searched (length; None: 10 x the largest pair of half thicknesses, at least the
        contact depth); tow_rotation: {ply: reference ply} for TowAngles."""
        self.model = model
        x0, c = model.x0, model.conn
        h = float(np.median(np.linalg.norm(x0[c[:, 1]] - x0[c[:, 0]], axis=1)))
        self.wrinkle_length = 10.0 * h if wrinkle_length is None else float(wrinkle_length)
        self.rings = rings_for(self.wrinkle_length, h)
        self.boundary = boundary_normals(model.x0, model.conn, model.node_mirror)
        self.points = ply_slip_points(model)
        self.delamination = DelaminationSearch(model, delamination_depth)
        self.tows = TowAngles(model, tow_rotation)

    def point_data(self, x) -> dict:
        out = {"draw_in": draw_in(self.model, x, self.boundary)}
        if len(self.points["node"]):
            out["ply_slip"] = ply_slip(self.model, x, self.points)
            out["delamination"] = self.delamination(x)[0]
        return out

    def cell_data(self, x, fibre=None) -> dict:
        """fibre (e,3): the current fibre directions (for the tow angles)."""
        out = {"wrinkle": wrinkle_indicator(x, self.model.conn, self.rings)}
        if fibre is not None:
            out.update(self.tows.cell_data(x, fibre))
        return out
