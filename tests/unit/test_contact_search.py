"""The contact searches against brute force: the hashed grid (facets keyed by cell and by
their pair or tool) must return, for every slave entry, exactly the facets of its own group
whose bounding box grown by the margin holds the node (and that do not contain the node),
however many other groups share the cells."""

import numpy as np
import pytest

from afpform.physics import bundles as B
from afpform.physics.contact.ply import shell_search
from afpform.physics.contact.ranges import AUX_SKIP, KMAX, NAUX
from afpform.physics.contact.tool import search
from tests.helpers import partial_bundle


def _ply_search(x, nodes, pair, tri, fpair, cell, margin, gc, gs, gf, fh, cand, ncand, aux):
    """shell_search of slave nodes (pair of each) against the facets tri (pair fpair of
    each), within margin, into the given buffers."""
    shell_search(x, partial_bundle(B.PlyContact, sh_node=nodes, sh_pair=pair, sh_tri=tri,
                                   sh_fpair=fpair, shell_cell=cell, shell_margin=0.5 * margin,
                                   sgrid_count=gc, sgrid_start=gs, sgrid_facets=gf,
                                   sfacet_hash=fh, st_cand=cand, st_ncand=ncand, st_aux=aux))


def _stacked_sheets(n_sheets=6, n=8, h=2.0, gap=0.2, seed=3):
    """n_sheets perturbed triangulated n x n sheets of cell h stacked gap apart in z (all in
    the same grid cells): vertices (nv,3), triangles (nf,3), sheet of each triangle (nf,)."""
    rng = np.random.default_rng(seed)
    xs, tris, sheet = [], [], []
    for k in range(n_sheets):
        g = np.stack(np.meshgrid(np.arange(n + 1) * h, np.arange(n + 1) * h, indexing="ij"),
                     axis=-1).reshape(-1, 2)
        p = np.column_stack([g, np.full(len(g), k * gap)]) + rng.normal(0, 0.1 * h, (len(g), 3))
        base = sum(len(a) for a in xs)
        xs.append(p)
        for i in range(n):
            for j in range(n):
                a = base + i * (n + 1) + j
                b, c, d = a + (n + 1), a + (n + 1) + 1, a + 1
                tris += [[a, b, c], [a, c, d]]
                sheet += [k, k]
    return np.concatenate(xs), np.array(tris, np.int64), np.array(sheet, np.int64)


def _brute(x, node, group, tri, fgroup, margin, skip_own):
    out = []
    for f in range(len(tri)):
        if fgroup[f] != group or (skip_own and node in tri[f]):
            continue
        lo, hi = x[tri[f]].min(axis=0) - margin, x[tri[f]].max(axis=0) + margin
        if np.all(x[node] >= lo) and np.all(x[node] <= hi):
            out.append(f)
    return sorted(out)


def _buffers(x, tri, margin, n_entries):
    """Cell size (largest facet + 4 margins, as the model builds it) and the search buffers:
    (cell, grid count, grid start, grid facets, facet hash, candidates, candidate counts)."""
    edges = np.linalg.norm(x[tri] - np.roll(x[tri], -1, axis=1), axis=2)
    nf = len(tri)
    T = 1 << int(np.ceil(np.log2(2 * nf)))
    return (float(edges.max()) + 4 * margin, np.zeros(T, np.int64), np.zeros(T + 1, np.int64),
            np.zeros(nf, np.int64), np.zeros(nf, np.int64),
            np.zeros((n_entries, KMAX), np.int64), np.zeros(n_entries, np.int64))


def test_shell_search_returns_the_own_pairs_facets_only():
    x, tri, sheet = _stacked_sheets()
    # pair p: the nodes of sheet p + 1 against the facets of sheet p (each facet belongs to
    # one pair), all pairs in the same cells
    fpair = sheet.copy()
    nodes = np.unique(tri[sheet >= 1])
    node_sheet = np.array([sheet[np.flatnonzero((tri == v).any(axis=1))[0]] for v in nodes])
    pair = node_sheet - 1
    margin = 0.3
    cell, gc, gs, gf, fh, cand, ncand = _buffers(x, tri, margin, len(nodes))
    aux = np.zeros((len(nodes), NAUX))
    _ply_search(x, nodes, pair, tri, fpair, cell, margin, gc, gs, gf, fh, cand, ncand, aux)
    assert (aux[:, AUX_SKIP] < 0).all()           # every entry is evaluated after a search
    assert ncand.max() < KMAX
    assert ncand.sum() > len(nodes)              # the sheets are in reach of each other
    for s in range(len(nodes)):
        got = sorted(cand[s, :ncand[s]].tolist())
        assert got == _brute(x, nodes[s], pair[s], tri, fpair, margin, True), s


def _tool_search_checked(x, tri, sheet, pts, rng, margin, cell=None):
    """The tool search of slave points pts, each against a random one of the tools (sheets),
    checked entry by entry against brute force; cell None: the model's (largest facet + 4
    margins). Returns the candidate lists."""
    nodes = np.arange(len(pts), dtype=np.int64)
    ntools = int(sheet.max()) + 1
    cs_pair = rng.integers(0, ntools, len(pts)).astype(np.int64)
    cp_tool = np.arange(ntools, dtype=np.int64)
    cell0, gc, gs, gf, fh, cand, ncand = _buffers(x, tri, margin, len(nodes))
    aux = np.zeros((len(nodes), NAUX))
    tools = partial_bundle(B.Tools, rig_x=x, rig_tri=tri, rig_ftool=sheet)
    search(pts, tools, partial_bundle(B.ToolContact, cs_node=nodes, cs_pair=cs_pair,
                                      cp_tool=cp_tool, contact_cell=cell0 if cell is None else cell,
                                      contact_margin=0.5 * margin, grid_count=gc, grid_start=gs,
                                      grid_facets=gf, facet_hash=fh, ct_cand=cand, ct_ncand=ncand,
                                      ct_aux=aux))
    assert ncand.max() < KMAX and ncand.sum() > len(nodes)
    assert (aux[:, AUX_SKIP] == -1.0).all()          # every entry evaluated at the next call
    allx = np.concatenate([pts, x])              # brute force on one vertex array
    out = []
    for s in range(len(nodes)):
        got = sorted(cand[s, :ncand[s]].tolist())
        assert got == _brute(allx, s, cs_pair[s], tri + len(pts), sheet, margin, False), s
        out.append(got)
    return out


def test_tool_search_returns_the_own_tools_facets_only():
    x, tri, sheet = _stacked_sheets(n_sheets=4, seed=5)
    rng = np.random.default_rng(7)
    # slave nodes scattered through the stack, each against one of the four tools (sheets)
    pts = np.column_stack([rng.uniform(0, 16, 300), rng.uniform(0, 16, 300),
                           rng.uniform(-0.3, 0.9, 300)])
    _tool_search_checked(x, tri, sheet, pts, rng, 0.25)


def test_shell_search_finds_facets_stretched_past_the_cell():
    """A ply's split row: the tows spread to many times their width, so a row of facets
    grows to 20 mm while the cell stays what the undeformed mesh gave (2 mm facets + 4
    margins). Nodes over the far parts of those facets lie more than a cell from their
    centroids; the 27 cells around them hold no such facet's centroid, and the grid missed
    them (the 2 mm quarter hemisphere at 84 ms: 304 missed, 51 of them penetrated; each
    node took its whole penetration in one step when it reached the centroid's cells)."""
    x, tri, sheet = _stacked_sheets(n_sheets=3, n=10, seed=11)
    margin = 0.3
    cell, gc, gs, gf, fh, cand, ncand = _buffers(x, tri, margin, 1)
    # the row of elements between y = 8 and 10 becomes 20 mm wide (+ a random tilt)
    x = x.copy()
    far = x[:, 1] > 9.0
    x[far, 1] += 18.0
    x[far, 2] += 0.5 * np.sin(x[far, 0])
    fpair = sheet.copy()
    nodes = np.unique(tri[sheet >= 1])
    node_sheet = np.array([sheet[np.flatnonzero((tri == v).any(axis=1))[0]] for v in nodes])
    pair = node_sheet - 1
    # slave nodes of the upper sheets, plus probes spread over the stretched row
    rng = np.random.default_rng(2)
    probes = np.column_stack([rng.uniform(0, 20, 400), rng.uniform(8, 28, 400),
                              rng.uniform(-0.5, 0.9, 400)])
    allx = np.concatenate([x, probes])
    nodes = np.concatenate([nodes, len(x) + np.arange(len(probes))])
    pair = np.concatenate([pair, rng.integers(0, 2, len(probes))]).astype(np.int64)
    cand = np.zeros((len(nodes), KMAX), np.int64)
    ncand = np.zeros(len(nodes), np.int64)
    aux = np.zeros((len(nodes), NAUX))
    reach = np.abs(allx[tri] - allx[tri].mean(axis=1)[:, None, :]).max(axis=(1, 2)) + margin
    assert (reach >= cell).sum() >= 20            # the stretched row: past the cell
    _ply_search(allx, nodes, pair, tri, fpair, cell, margin, gc, gs, gf, fh, cand, ncand, aux)
    assert ncand.max() < KMAX
    found_big = 0
    for s in range(len(nodes)):
        got = sorted(cand[s, :ncand[s]].tolist())
        ref = _brute(allx, nodes[s], pair[s], tri, fpair, margin, True)
        assert got == ref, s
        found_big += sum(reach[f] >= cell for f in got)
    assert found_big > 100


def test_tool_search_finds_facets_larger_than_the_cell():
    """The same for a tool search whose cell is smaller than some facets (a coarse flat
    region of a tool mesh beside a fine one)."""
    x, tri, sheet = _stacked_sheets(n_sheets=2, n=10, seed=13)
    x = x.copy()
    far = x[:, 0] > 13.0
    x[far, 0] += 25.0                             # the last row of elements 27 mm long
    rng = np.random.default_rng(17)
    pts = np.column_stack([rng.uniform(0, 45, 500), rng.uniform(0, 20, 500),
                           rng.uniform(-0.3, 0.5, 500)])
    cell = 4.0                                    # the fine facets' (2 mm + margins)
    found = _tool_search_checked(x, tri, sheet, pts, rng, 0.25, cell=cell)
    n_big = sum(any(np.ptp(x[tri[f], 0]) > cell for f in got) for got in found)
    assert n_big > 50


def _point_triangle_distance(p, a, b, c):
    """Distance from p (3,) to the triangle abc: inside its projection the distance to the
    plane, else the nearest of its three edges (written apart from the kernel's Voronoi
    regions)."""
    n = np.cross(b - a, c - a)
    n /= np.linalg.norm(n)
    q = p - np.dot(p - a, n) * n
    inside = all(np.dot(np.cross(v1 - v0, q - v0), n) >= 0 for v0, v1 in ((a, b), (b, c), (c, a)))
    if inside:
        return abs(np.dot(p - a, n))
    best = np.inf
    for v0, v1 in ((a, b), (b, c), (c, a)):
        t = np.clip(np.dot(p - v0, v1 - v0) / np.dot(v1 - v0, v1 - v0), 0.0, 1.0)
        best = min(best, np.linalg.norm(p - (v0 + t * (v1 - v0))))
    return best


def test_nearest_facet_lookup_finds_stretched_facets_within_its_radius():
    """The output fields' nearest-facet lookup (delamination opening, tow angles) on a split
    row: hashed with radius r as the margin, it must return for every point the distance to
    the nearest facet of its group wherever that lies within r (brute force over all
    facets). One level (the lookup before) missed the stretched facets' far parts."""
    from afpform.physics.contact.grid import hash_facets
    from afpform.solver.forming_fields import _nearest_facets

    x, tri, sheet = _stacked_sheets(n_sheets=3, n=10, seed=19)
    r = 1.0
    cell, gc, gs, gf, fh, _, _ = _buffers(x, tri, 0.0, 1)
    cell += r                                     # as DelaminationSearch sizes it
    x = x.copy()
    far = x[:, 1] > 9.0
    x[far, 1] += 18.0                             # the row between y = 8 and 10: 20 mm wide
    x[far, 2] += 0.5 * np.sin(x[far, 0])
    rng = np.random.default_rng(23)
    k = 300
    p = np.column_stack([rng.uniform(0, 20, k), rng.uniform(8, 28, k), rng.uniform(-1, 1.4, k)])
    group = rng.integers(0, 3, k).astype(np.int64)
    # the lookup before: every facet on the fine level (no reach counts past the cell)
    assert hash_facets(x, tri, sheet, cell, -1e30, fh, gc, gs, gf) == 0.0
    fine_f, fine_d = np.zeros(k, np.int64), np.zeros(k)
    _nearest_facets(p, group, x, tri, sheet, cell, 0.0, gs, gf, fine_f, fine_d)
    big_h = hash_facets(x, tri, sheet, cell, r, fh, gc, gs, gf)
    assert big_h > cell
    best_f, best_d = np.zeros(k, np.int64), np.zeros(k)
    _nearest_facets(p, group, x, tri, sheet, cell, big_h, gs, gf, best_f, best_d)
    within, missed_fine = 0, 0
    for s in range(k):
        own = np.flatnonzero(sheet == group[s])
        d = np.array([_point_triangle_distance(p[s], *x[tri[f]]) for f in own])
        ref = d.min()
        if best_f[s] >= 0:                        # whatever it returns is a facet's distance
            assert best_d[s] == pytest.approx(_point_triangle_distance(p[s], *x[tri[best_f[s]]]),
                                              abs=1e-9)
            assert sheet[best_f[s]] == group[s]
        if ref <= r:
            within += 1
            assert best_d[s] == pytest.approx(ref, abs=1e-9), s
            missed_fine += not fine_d[s] <= ref + 1e-9
    assert within > 150
    assert missed_fine > 15                       # 24 of 256 here
