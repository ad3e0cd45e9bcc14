"""In-plane bending of the fibres (section.fibre_bending): hinge springs on the fibre lines.

A UD tape resists the in-plane (geodesic) curvature of its fibres: a fibre line bent within
the surface stores W = 1/2 D kappa_g^2 per area, D (force) the in-plane flexural rigidity
per width (docs/model.md, "Fibre in-plane bending"). On a ply meshed along its fibres each
node i with a neighbour before (p) and after (q) it along the fibre is a hinge: with n the
node's normal (the mean of its elements' d13 x d24), a' and b' the chords a = x_i - x_p and
b = x_q - x_i projected on the plane normal to n, the hinge angle is
    phi = atan2((a' x b') . n, a' . b'),
the in-plane turn of the fibre at the node, and its energy 1/2 k phi^2 with
k = D A_i / l0^2 (A_i the node's reference area, l0 the mean reference chord) is
1/2 D kappa^2 A_i for kappa = phi / l0. A fibre bent out of the surface (over a dome) has
both chords symmetric about the tangent plane: phi = 0, no force. With n held fixed,
    F_p = -k phi (n x a') / |a'|^2,   F_q = -k phi (n x b') / |b'|^2,   F_i = -(F_p + F_q),
which balance in force and in moment about n. The forces are loads (nodes.fext): their
work is part of the external work, the energy the hinges store is negative external work.
"""

import numpy as np

from .jit import kernel


@kernel
def fibre_hinge_forces(fb, nodes, conn):
    """Add the hinge forces of bundle fb (physics.bundles.FibreBending: fb_node (h,3) int64
    rows p, i, q; fb_k (h,) stiffness, force x length) at the positions nodes.x into
    nodes.fext; returns the hinges' energy (1/2 k phi^2 summed)."""
    x, fext = nodes.x, nodes.fext
    node_ptr, node_elem = nodes.node_ptr, nodes.node_elem
    hinge, kh = fb.fb_node, fb.fb_k
    energy = 0.0
    for h in range(hinge.shape[0]):
        p = hinge[h, 0]
        i = hinge[h, 1]
        q = hinge[h, 2]
        nx = 0.0
        ny = 0.0
        nz = 0.0
        for j in range(node_ptr[i], node_ptr[i + 1]):
            e = node_elem[j]
            i1 = conn[e, 0]
            i2 = conn[e, 1]
            i3 = conn[e, 2]
            i4 = conn[e, 3]
            ux = x[i3, 0] - x[i1, 0]
            uy = x[i3, 1] - x[i1, 1]
            uz = x[i3, 2] - x[i1, 2]
            vx = x[i4, 0] - x[i2, 0]
            vy = x[i4, 1] - x[i2, 1]
            vz = x[i4, 2] - x[i2, 2]
            nx += uy * vz - uz * vy
            ny += uz * vx - ux * vz
            nz += ux * vy - uy * vx
        nn = np.sqrt(nx * nx + ny * ny + nz * nz)
        if not nn > 0.0:
            continue
        nx /= nn
        ny /= nn
        nz /= nn
        ax = x[i, 0] - x[p, 0]
        ay = x[i, 1] - x[p, 1]
        az = x[i, 2] - x[p, 2]
        bx = x[q, 0] - x[i, 0]
        by = x[q, 1] - x[i, 1]
        bz = x[q, 2] - x[i, 2]
        an = ax * nx + ay * ny + az * nz
        ax -= an * nx
        ay -= an * ny
        az -= an * nz
        bn = bx * nx + by * ny + bz * nz
        bx -= bn * nx
        by -= bn * ny
        bz -= bn * nz
        aa = ax * ax + ay * ay + az * az
        bb = bx * bx + by * by + bz * bz
        if not (aa > 0.0 and bb > 0.0):
            continue
        sn = (ay * bz - az * by) * nx + (az * bx - ax * bz) * ny + (ax * by - ay * bx) * nz
        cs = ax * bx + ay * by + az * bz
        phi = np.arctan2(sn, cs)
        c = kh[h] * phi
        energy += 0.5 * c * phi
        # n x a', n x b'
        fpx = -c * (ny * az - nz * ay) / aa
        fpy = -c * (nz * ax - nx * az) / aa
        fpz = -c * (nx * ay - ny * ax) / aa
        fqx = -c * (ny * bz - nz * by) / bb
        fqy = -c * (nz * bx - nx * bz) / bb
        fqz = -c * (nx * by - ny * bx) / bb
        fext[p, 0] += fpx
        fext[p, 1] += fpy
        fext[p, 2] += fpz
        fext[q, 0] += fqx
        fext[q, 1] += fqy
        fext[q, 2] += fqz
        fext[i, 0] -= fpx + fqx
        fext[i, 1] -= fpy + fqy
        fext[i, 2] -= fpz + fqz
    return energy


def fibre_hinges(x: np.ndarray, conn: np.ndarray, fibre: np.ndarray, rigidity: float,
                 cos_min: float = np.cos(np.radians(10.0))) -> tuple[np.ndarray, np.ndarray]:
    """The hinges of one ply mesh: x (n,3) reference nodes, conn (e,4) (triangles with
    conn[:, 3] == conn[:, 2]), fibre (e,3) reference fibre of each element, rigidity D
    (force). A node is a hinge where its element edges hold a neighbour along +a and one
    along -a within acos(cos_min) of its mean fibre a. Returns (node rows (h,3) p, i, q;
    stiffness (h,) D A_i / l0^2)."""
    n = x.shape[0]
    tri = conn[:, 3] == conn[:, 2]
    e1 = np.c_[conn[:, 0], conn[:, 1], conn[:, 2], np.where(tri, conn[:, 2], conn[:, 3])]
    e2 = np.c_[conn[:, 1], conn[:, 2], np.where(tri, conn[:, 0], conn[:, 3]), conn[:, 0]]
    edges = np.unique(np.r_[np.c_[e1.ravel(), e2.ravel()], np.c_[e2.ravel(), e1.ravel()]],
                      axis=0)
    edges = edges[edges[:, 0] != edges[:, 1]]
    # node fibre (axial mean of its elements' fibres) and reference area (a quarter or a
    # third of each element's)
    a_node = np.zeros((n, 3))
    area = np.zeros(n)
    d13 = x[conn[:, 2]] - x[conn[:, 0]]
    d24 = x[conn[:, 3]] - x[conn[:, 1]]
    quad_area = 0.5 * np.linalg.norm(np.cross(d13, d24), axis=1)
    tri_area = 0.5 * np.linalg.norm(np.cross(x[conn[:, 1]] - x[conn[:, 0]], d13), axis=1)
    ea = np.where(tri, tri_area, quad_area)
    # a fibre has no sign: each element's is turned to agree with the first element's
    ref = fibre * np.where(fibre @ fibre[0] < 0.0, -1.0, 1.0)[:, None]
    for c in range(4):
        share = np.where(tri, 1.0 / 3.0 if c < 3 else 0.0, 0.25)
        np.add.at(area, conn[:, c], share * ea)
        np.add.at(a_node, conn[:, c], ref)
    a_node /= np.maximum(np.linalg.norm(a_node, axis=1), 1e-300)[:, None]
    d = x[edges[:, 1]] - x[edges[:, 0]]
    length = np.linalg.norm(d, axis=1)
    cos = np.einsum("ek,ek->e", d, a_node[edges[:, 0]]) / length
    nxt = np.full(n, -1)
    prv = np.full(n, -1)
    best_n = np.full(n, cos_min)
    best_p = np.full(n, -cos_min)
    for (i, j), c in zip(edges, cos, strict=True):
        if c > best_n[i]:
            best_n[i], nxt[i] = c, j
        if c < best_p[i]:
            best_p[i], prv[i] = c, j
    ok = (nxt >= 0) & (prv >= 0)
    i = np.flatnonzero(ok)
    rows = np.c_[prv[i], i, nxt[i]].astype(np.int64)
    l0 = 0.5 * (np.linalg.norm(x[i] - x[prv[i]], axis=1) + np.linalg.norm(x[nxt[i]] - x[i], axis=1))
    return rows, rigidity * area[i] / l0 ** 2
