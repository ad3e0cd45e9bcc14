"""The hashed uniform grid of facets and the candidate search around a node.

Facets are binned by centroid into a hashed uniform grid (cell >= largest facet + 2 margin),
with the group of the facet (a pair or a tool) in the key; a node's lookup scans the 27
cells around it (neighbour_bucket: the one scan of the grid) and keeps the facets of its
group whose box grown by margin holds it, up to KMAX. Candidates are kept until the travel
since the last search exceeds the margin. Cost O(n).

Arrays: facet_hash (nf,) bucket of each facet, grid_count (T,) and grid_start (T+1,) the
buckets' counts and starts (T a power of two), grid_facets (nf,) the facets by bucket.
"""

import numpy as np

from ..jit import kernel

HASH_P1, HASH_P2, HASH_P3, HASH_P4 = 73856093, 19349663, 83492791, 2654435761
# hash group offset of the coarse level (hash_facets): keys no pair or tool id reaches (odd,
# so the offset reaches the low bits that pick the bucket)
COARSE_KEY = 1000003


@kernel
def cell_index(p, h):
    """The grid cell (along one axis) of coordinate p in cells of size h."""
    return int(np.floor(p / h))


@kernel
def bucket(i, j, k, g, T):
    """Bucket of grid cell (i, j, k) for facets of group g (a pair or tool): the group is
    part of the key, so a node's lookup meets (hash collisions aside) only its own group's
    facets, however many other groups share the cell (36 plies of a laminate, each with its
    own copy of the bladder's facets, would otherwise each scan all of them)."""
    return ((i * HASH_P1) ^ (j * HASH_P2) ^ (k * HASH_P3) ^ (g * HASH_P4)) & (T - 1)


@kernel
def neighbour_bucket(i0, j0, k0, c, key, T):
    """Bucket of the c-th (0..26) of the 27 cells around cell (i0, j0, k0), hash group key:
    the cells in the order of i, then j, then k from -1 to +1."""
    return bucket(i0 + c // 9 - 1, j0 + (c // 3) % 3 - 1, k0 + c % 3 - 1, key, T)


@kernel
def fill_grid(facet_hash, grid_count, grid_start, grid_facets):
    """Counting sort of the facets by hash bucket (facet_hash filled by the caller)."""
    T = grid_count.shape[0]
    for b in range(T):
        grid_count[b] = 0
    for f in range(facet_hash.shape[0]):
        grid_count[facet_hash[f]] += 1
    grid_start[0] = 0
    for b in range(T):
        grid_start[b + 1] = grid_start[b] + grid_count[b]
        grid_count[b] = 0
    for f in range(facet_hash.shape[0]):
        hsh = facet_hash[f]
        grid_facets[grid_start[hsh] + grid_count[hsh]] = f
        grid_count[hsh] += 1


@kernel
def hash_facets(xv, tri, fgroup, cell_h, margin, facet_hash, grid_count, grid_start,
                grid_facets):
    """Bin the facets tri (nf,3) (vertices in xv) by centroid and group fgroup (nf,) into
    the hashed grid of cell size cell_h, and return the coarse cell size (0: none).

    A node's lookup scans the 27 cells around it, which holds every facet whose box grown
    by margin holds the node only while no vertex lies cell_h - margin or more from the
    centroid along an axis. A facet stretched past that (a ply's split row, its tows spread
    to 5-9x their width) is binned instead on a coarse level of cell size H, the largest
    such reach plus margin over those facets (their own keys in the same table: no extra
    storage), which the lookup scans too. Without it, a node over the far part of such a
    facet would not see it, and would take its whole penetration in one step when it came
    near the centroid: a push from nowhere.
    A nearest-facet lookup (forming_fields._nearest_facets) hashed with margin r finds every
    facet within r of its point the same way."""
    T = grid_count.shape[0]
    big_h = 0.0
    for f in range(tri.shape[0]):
        a, b, c = tri[f, 0], tri[f, 1], tri[f, 2]
        cxf = (xv[a, 0] + xv[b, 0] + xv[c, 0]) / 3.0
        cyf = (xv[a, 1] + xv[b, 1] + xv[c, 1]) / 3.0
        czf = (xv[a, 2] + xv[b, 2] + xv[c, 2]) / 3.0
        reach = max(max(abs(xv[a, 0] - cxf), abs(xv[b, 0] - cxf)), abs(xv[c, 0] - cxf))
        reach = max(reach, max(max(abs(xv[a, 1] - cyf), abs(xv[b, 1] - cyf)),
                               abs(xv[c, 1] - cyf)))
        reach = max(reach, max(max(abs(xv[a, 2] - czf), abs(xv[b, 2] - czf)),
                               abs(xv[c, 2] - czf)))
        reach += margin
        if reach >= cell_h:
            big_h = max(big_h, reach * (1.0 + 1e-9))
            facet_hash[f] = -1
        else:
            facet_hash[f] = bucket(cell_index(cxf, cell_h), cell_index(cyf, cell_h),
                                   cell_index(czf, cell_h), fgroup[f], T)
    if big_h > 0.0:
        for f in range(tri.shape[0]):
            if facet_hash[f] == -1:
                a, b, c = tri[f, 0], tri[f, 1], tri[f, 2]
                cxf = (xv[a, 0] + xv[b, 0] + xv[c, 0]) / 3.0
                cyf = (xv[a, 1] + xv[b, 1] + xv[c, 1]) / 3.0
                czf = (xv[a, 2] + xv[b, 2] + xv[c, 2]) / 3.0
                facet_hash[f] = bucket(cell_index(cxf, big_h), cell_index(cyf, big_h),
                                       cell_index(czf, big_h), fgroup[f] + COARSE_KEY, T)
    fill_grid(facet_hash, grid_count, grid_start, grid_facets)
    return big_h


@kernel
def gather_candidates(x, n, skip, group, fgroup, xv, tri, cell_h, big_h, margin, grid_start,
                      grid_facets, cand, s):
    """Candidate facets of slave entry s (node n at x[n]): facets in the 27 cells around the
    node (and in the 27 coarse cells, big_h > 0: hash_facets) whose group fgroup[f] equals
    group, that do not contain vertex skip (-1: none), and whose bounding box grown by margin
    holds the node. Fills cand[s, :], returns their number."""
    nc = _gather_level(x, n, skip, group, group, fgroup, xv, tri, cell_h, margin, grid_start,
                       grid_facets, cand, s, 0)
    if big_h > 0.0:
        nc = _gather_level(x, n, skip, group, group + COARSE_KEY, fgroup, xv, tri, big_h,
                           margin, grid_start, grid_facets, cand, s, nc)
    return nc


@kernel
def _gather_level(x, n, skip, group, key, fgroup, xv, tri, cell_h, margin, grid_start,
                  grid_facets, cand, s, nc):
    """gather_candidates on one level (cells of size cell_h, hash group key), appending to
    cand[s, nc:]; returns the new count."""
    T = grid_start.shape[0] - 1
    i0 = cell_index(x[n, 0], cell_h)
    j0 = cell_index(x[n, 1], cell_h)
    k0 = cell_index(x[n, 2], cell_h)
    for c in range(27):
        hsh = neighbour_bucket(i0, j0, k0, c, key, T)
        for q in range(grid_start[hsh], grid_start[hsh + 1]):
            f = grid_facets[q]
            if fgroup[f] != group:
                continue
            if tri[f, 0] == skip or tri[f, 1] == skip or tri[f, 2] == skip:
                continue
            inside = True
            for d in range(3):
                lo = min(xv[tri[f, 0], d], min(xv[tri[f, 1], d], xv[tri[f, 2], d]))
                hi = max(xv[tri[f, 0], d], max(xv[tri[f, 1], d], xv[tri[f, 2], d]))
                if x[n, d] < lo - margin or x[n, d] > hi + margin:
                    inside = False
            if not inside:
                continue
            dup = False
            for r in range(nc):
                if cand[s, r] == f:
                    dup = True
            if not dup and nc < cand.shape[1]:
                cand[s, nc] = f
                nc += 1
    return nc
