"""Point-triangle geometry of the contact search and laws (lengths in the deck's unit)."""

import numpy as np

from ..jit import kernel


@kernel
def unit_normal(x, a, b, c):
    """Unit normal (nx, ny, nz) of the triangle of vertices a, b, c (rows of x (n,3)):
    (x_b - x_a) x (x_c - x_a) / |..| (counter-clockwise vertices seen from its tip)."""
    abx = x[b, 0] - x[a, 0]
    aby = x[b, 1] - x[a, 1]
    abz = x[b, 2] - x[a, 2]
    acx = x[c, 0] - x[a, 0]
    acy = x[c, 1] - x[a, 1]
    acz = x[c, 2] - x[a, 2]
    nx = aby * acz - abz * acy
    ny = abz * acx - abx * acz
    nz = abx * acy - aby * acx
    nn = np.sqrt(nx * nx + ny * ny + nz * nz)
    return nx / nn, ny / nn, nz / nn


@kernel
def offset_from(px, py, pz, qx, qy, qz, nx, ny, nz):
    """Offset r = p - q of a node p from its closest point q on a facet of unit normal n:
    (rx, ry, rz, d = r . n, |r|, lat = the in-plane part of |r|, 0 when p projects inside)."""
    rx = px - qx
    ry = py - qy
    rz = pz - qz
    d = rx * nx + ry * ny + rz * nz
    dist = np.sqrt(rx * rx + ry * ry + rz * rz)
    return rx, ry, rz, d, dist, np.sqrt(max(dist * dist - d * d, 0.0))


@kernel
def closest_on_triangle(px, py, pz, ax, ay, az, bx, by, bz, cx_, cy_, cz_):
    """Closest point on triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5)."""
    abx, aby, abz = bx - ax, by - ay, bz - az
    acx, acy, acz = cx_ - ax, cy_ - ay, cz_ - az
    apx, apy, apz = px - ax, py - ay, pz - az
    d1 = abx * apx + aby * apy + abz * apz
    d2 = acx * apx + acy * apy + acz * apz
    if d1 <= 0.0 and d2 <= 0.0:
        return ax, ay, az
    bpx, bpy, bpz = px - bx, py - by, pz - bz
    d3 = abx * bpx + aby * bpy + abz * bpz
    d4 = acx * bpx + acy * bpy + acz * bpz
    if d3 >= 0.0 and d4 <= d3:
        return bx, by, bz
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        return ax + v * abx, ay + v * aby, az + v * abz
    cpx, cpy, cpz = px - cx_, py - cy_, pz - cz_
    d5 = abx * cpx + aby * cpy + abz * cpz
    d6 = acx * cpx + acy * cpy + acz * cpz
    if d6 >= 0.0 and d5 <= d6:
        return cx_, cy_, cz_
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        return ax + w * acx, ay + w * acy, az + w * acz
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return bx + w * (cx_ - bx), by + w * (cy_ - by), bz + w * (cz_ - bz)
    den = 1.0 / (va + vb + vc)
    v = vb * den
    w = vc * den
    return ax + abx * v + acx * w, ay + aby * v + acy * w, az + abz * v + acz * w


@kernel
def closest_on_facet(x, n, a, b, c):
    """Closest point (qx, qy, qz) to node n on the triangle of nodes a, b, c (rows of x)."""
    return closest_on_triangle(x[n, 0], x[n, 1], x[n, 2], x[a, 0], x[a, 1], x[a, 2],
                               x[b, 0], x[b, 1], x[b, 2], x[c, 0], x[c, 1], x[c, 2])


@kernel
def barycentric(x, a, b, c, qx, qy, qz):
    """Barycentric weights (wa, wb, wc) of the point q in the triangle of nodes a, b, c."""
    abx = x[b, 0] - x[a, 0]
    aby = x[b, 1] - x[a, 1]
    abz = x[b, 2] - x[a, 2]
    acx = x[c, 0] - x[a, 0]
    acy = x[c, 1] - x[a, 1]
    acz = x[c, 2] - x[a, 2]
    px = qx - x[a, 0]
    py = qy - x[a, 1]
    pz = qz - x[a, 2]
    d00 = abx * abx + aby * aby + abz * abz
    d01 = abx * acx + aby * acy + abz * acz
    d11 = acx * acx + acy * acy + acz * acz
    d20 = px * abx + py * aby + pz * abz
    d21 = px * acx + py * acy + pz * acz
    den = d00 * d11 - d01 * d01
    wb = (d11 * d20 - d01 * d21) / den
    wc = (d00 * d21 - d01 * d20) / den
    return 1.0 - wb - wc, wb, wc
