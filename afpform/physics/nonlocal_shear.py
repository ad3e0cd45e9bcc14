"""Non-local shear angle of a UD ply: the regularisation of its softening shear (afp_ud).

The measured shear curve of an AFP ply softens: tau = G(gamma) tan(gamma) peaks near 8-10 deg
and falls to nothing by 25 deg (the tows slide past each other). A local law then shears in a
band one element wide, and the band, and the fibre angles in and beside it, change with the
mesh. An AFP ply is made of tows (6.35 mm wide): their slip cannot localise below the tow
scale. With `shear.nonlocal_length` l the law evaluates its secant modulus at the shear
angle averaged over the element's neighbourhood of radius l (integral non-local model,
Pijaudier-Cabot & Bazant 1987, J. Eng. Mech. 113:1512), tau_e = G(gbar_e) tan(gamma_e):

  gbar_e = sum_j w_ej |gamma_j|,  w_ej = A_j (1 - r_ej^2 / l^2)^2 / sum_k (...),  r_ej < l

r_ej the distance of the element centres in the reference configuration, j over the
elements of the same part (a ply), e included. A homogeneous shear gives gbar = |gamma|,
the local law (the picture-frame calibration holds as it is); a band narrower than l sees
the larger secant modulus of its less sheared neighbourhood and spreads, so the band's width
is set by l, not by the elements. Per element the tangent G(gbar) / cos^2(gamma) stays
positive, so the stable step is the local law's.

Arrays: nl_elem (m,) int64 the regularised elements; nl_ptr (m+1,) int64, nl_idx (nnz,)
int64, nl_w (nnz,) the weights of element nl_elem[i]'s neighbours nl_idx[nl_ptr[i]:
nl_ptr[i+1]] (element ids); the law's history columns gamma [rad] and gbar (afp_ud.H_GAM,
H_GBAR).
"""

from __future__ import annotations

import numpy as np
from numba import prange

from .jit import kernel
from .materials.afp_ud import H_GAM, H_GBAR


@kernel(parallel=True)
def average_shear(nl_ptr, nl_idx, nl_w, nl_elem, hist):
    """hist[e, H_GBAR] = sum_j w_ej |hist[j, H_GAM]| for every regularised element e (the
    averages read the angles of the last element pass, write only their own column)."""
    for i in prange(nl_elem.shape[0]):
        s = 0.0
        for k in range(nl_ptr[i], nl_ptr[i + 1]):
            s += nl_w[k] * abs(hist[nl_idx[k], H_GAM])
        hist[nl_elem[i], H_GBAR] = s


@kernel
def _neighbour_pass(xc, area, group, length, elems, order, skeys, cmin, ncell, hcell, ptr, idx,
                    w, fill):
    """One pass over the regularised elements: counts (fill False, into ptr[i + 1]) or writes
    (fill True) the neighbours within length[e] in the same group, weights normalised."""
    for i in range(elems.shape[0]):
        e = elems[i]
        le = length[e]
        c = np.empty(3, np.int64)
        for d in range(3):
            c[d] = int(np.floor((xc[e, d] - cmin[d]) / hcell))
        k = ptr[i] if fill else 0
        k0 = k
        for dx in range(-1, 2):
            for dy in range(-1, 2):
                for dz in range(-1, 2):
                    cx = c[0] + dx
                    cy = c[1] + dy
                    cz = c[2] + dz
                    if (cx < 0 or cy < 0 or cz < 0 or cx >= ncell[0] or cy >= ncell[1]
                            or cz >= ncell[2]):
                        continue
                    key = (cx * ncell[1] + cy) * ncell[2] + cz
                    lo = np.searchsorted(skeys, key, side="left")
                    hi = np.searchsorted(skeys, key, side="right")
                    for p in range(lo, hi):
                        j = order[p]
                        if group[j] != group[e]:
                            continue
                        r2 = ((xc[j, 0] - xc[e, 0]) ** 2 + (xc[j, 1] - xc[e, 1]) ** 2
                              + (xc[j, 2] - xc[e, 2]) ** 2)
                        q = 1.0 - r2 / (le * le)
                        if q <= 0.0:
                            continue
                        if fill:
                            idx[k] = j
                            w[k] = area[j] * q * q
                        k += 1
        if fill:
            tot = 0.0
            for m in range(k0, k):
                tot += w[m]
            for m in range(k0, k):
                w[m] /= tot
        else:
            ptr[i + 1] = k


def neighbourhoods(xc: np.ndarray, area: np.ndarray, group: np.ndarray, length: np.ndarray):
    """The averaging weights of the elements with length > 0.

    xc (e,3) element centres and area (e,) in the reference configuration, group (e,) int
    (elements average only within their group: the part), length (e,) the radius (0: not
    regularised). Returns (nl_elem, nl_ptr, nl_idx, nl_w) as in the module docstring; every
    element is its own neighbour, so no row is empty.
    """
    length = np.asarray(length, float)
    elems = np.flatnonzero(length > 0.0).astype(np.int64)
    if len(elems) == 0:
        return (np.zeros(0, np.int64), np.zeros(1, np.int64), np.zeros(0, np.int64),
                np.zeros(0))
    xc = np.ascontiguousarray(xc, float)
    hcell = float(length[elems].max())
    cmin = xc.min(axis=0) - 1e-9 * hcell
    ncell = (np.floor((xc.max(axis=0) - cmin) / hcell).astype(np.int64) + 1)
    cell = np.floor((xc - cmin) / hcell).astype(np.int64)
    keys = (cell[:, 0] * ncell[1] + cell[:, 1]) * ncell[2] + cell[:, 2]
    order = np.argsort(keys, kind="stable").astype(np.int64)
    skeys = keys[order]
    group = np.asarray(group, np.int64)
    area = np.asarray(area, float)
    ptr = np.zeros(len(elems) + 1, np.int64)
    dummy_i, dummy_w = np.zeros(0, np.int64), np.zeros(0)
    _neighbour_pass(xc, area, group, length, elems, order, skeys, cmin, ncell, hcell, ptr,
                    dummy_i, dummy_w, False)
    ptr = np.cumsum(ptr)
    idx = np.zeros(ptr[-1], np.int64)
    w = np.zeros(ptr[-1])
    _neighbour_pass(xc, area, group, length, elems, order, skeys, cmin, ncell, hcell, ptr, idx,
                    w, True)
    return elems, ptr, idx, w
