"""Selective mass scaling: mass added to the shells' deformation modes, not to their rigid
translation (Olovsson, Simonsson & Unosson 2005, IJNME 63:1436; control.selective_mass_scaling).

Each element e (n_e = 4 nodes, 3 for a triangle) adds, for each translation direction, the
n_e x n_e matrix

    Lambda_e = c_e (I - J / n_e),    c_e = beta m_e / n_e,    m_e = rho_e t0 A0

(I the identity, J all ones; rho_e the element's density after any conventional mass scaling).
A uniform translation of the element is in its null space: the laminate carried by the punch
keeps its own mass, its momentum and its kinetic energy 1/2 m v^2. Every other motion of the
element's nodes (orthogonal to the translation) has the mass (1 + beta) m_e / n_e per node,
so the element's frequencies, which its stiffness gives to those motions only, fall by
sqrt(1 + beta), and with them the element bound of the stable step (the solver multiplies
dt_scale by sqrt(1 + beta)). The BT shell's rotational inertia m (A/8) is a numerical one; it
is scaled by (1 + beta) too (model.build, physics.mass_scaling), so that the rotation mode of
the transverse shear keeps pace.

The velocity update solves, for the translations of all nodes at once,

    ((1 + h) M + Lambda) dv = b,    b = dta F - 2 h M v_old,    h = q dta / 2

(M the lumped masses, q the mass-proportional damping rate; the damping acts on M only), by
conjugate gradients preconditioned with the diagonal. The lumped update has just run
(solver.kernels.gather_and_update_velocity), so b = (1 + h) m (v - v_old) node by node.
A constrained translation is a Dirichlet row: its dv is the constraint's (physics.loads.
constraint_velocity), the others feel it through Lambda, and the reaction
R = (((1 + h) M + Lambda) dv - b)_c / dta is handed to physics.loads.apply_constraints as the
free velocity it would have computed (v_c = v_t - R dta / ((1 + h) m)), which then imposes v_t
and sums R and its work as in the lumped case.

Arrays: conn (e,4) int64 (a triangle repeats node 3), eref (e,NREF), sms_ptr / sms_elem the
node -> element CSR with each element once per node (node_elements), mass (n,), qnode (n,2),
v / vold (n,3), fix (n,3) int8 (1: the translation is constrained, or the node carries no
mass), buf (6,n,3) (rows X, R, Z, P, Q, W), dvec (2,n) and pbar (e,4) (c_e and c_e times the
element means) scratch (State.sms_buf, sms_dvec, sms_pbar).
"""

from __future__ import annotations

import numpy as np
from numba import prange

from .jit import kernel
from .loads import constraint_velocity
from .shell_bt import REF_A0, REF_RHO, REF_T0

X, R, Z, P, Q, W = range(6)    # rows of buf: dv, residual, preconditioned residual, direction,
                               # A p, the preconditioner (1 / diagonal; 0 at the fixed DOFs)


@kernel
def element_coefficient(e, conn, eref, beta):
    """c_e = beta m_e / n_e of element e (Lambda_e = c_e (I - J / n_e))."""
    share = 1.0 / 3.0 if conn[e, 3] == conn[e, 2] else 0.25
    return beta * eref[e, REF_RHO] * eref[e, REF_T0] * eref[e, REF_A0] * share


@kernel(parallel=True)
def _element_means(conn, eref, beta, p, z, gamma, pbar, first):
    """pbar[e, 1:4] = c_e times the mean over element e's nodes of z + gamma p (n,3) (the next
    search direction, formed on the fly); first: also pbar[e, 0] = c_e (from eref)."""
    for e in prange(conn.shape[0]):
        i4 = conn[e, 3]
        tri = i4 == conn[e, 2]
        if first:
            pbar[e, 0] = element_coefficient(e, conn, eref, beta)
        c = pbar[e, 0] * (1.0 / 3.0 if tri else 0.25)
        for d in range(3):
            s = (z[conn[e, 0], d] + gamma * p[conn[e, 0], d] + z[conn[e, 1], d]
                 + gamma * p[conn[e, 1], d] + z[conn[e, 2], d] + gamma * p[conn[e, 2], d])
            if not tri:
                s += z[i4, d] + gamma * p[i4, d]
            pbar[e, 1 + d] = c * s


@kernel(parallel=True)
def _apply(sms_ptr, sms_elem, dvec, p, z, gamma, pbar, out):
    """p = z + gamma p, then out = ((1 + h) M + Lambda) p at every node (dvec[1] = (1 + h) m +
    sum of the node's c_e; pbar from _element_means with the same z, gamma); returns p . out
    (the fixed DOFs' p is 0)."""
    pq = 0.0
    for n in prange(dvec.shape[1]):
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        for k in range(sms_ptr[n], sms_ptr[n + 1]):
            e = sms_elem[k]
            a0 += pbar[e, 1]
            a1 += pbar[e, 2]
            a2 += pbar[e, 3]
        d0 = dvec[1, n]
        p0 = z[n, 0] + gamma * p[n, 0]
        p1 = z[n, 1] + gamma * p[n, 1]
        p2 = z[n, 2] + gamma * p[n, 2]
        p[n, 0] = p0
        p[n, 1] = p1
        p[n, 2] = p2
        q0 = d0 * p0 - a0
        q1 = d0 * p1 - a1
        q2 = d0 * p2 - a2
        out[n, 0] = q0
        out[n, 1] = q1
        out[n, 2] = q2
        pq += p0 * q0 + p1 * q1 + p2 * q2
    return pq


@kernel
def apply_matrix(sms_ptr, sms_elem, conn, eref, beta, dm, p, pbar, out):
    """out = ((1 + h) M + Lambda) p (tests; dm (n,) = (1 + h) m); returns p . out."""
    dvec = np.zeros((2, dm.shape[0]))
    _element_means(conn, eref, beta, p, p, 0.0, pbar, True)
    for n in range(dm.shape[0]):
        c = 0.0
        for k in range(sms_ptr[n], sms_ptr[n + 1]):
            c += pbar[sms_elem[k], 0]
        dvec[0, n] = dm[n]
        dvec[1, n] = dm[n] + c
    q = p.copy()
    return _apply(sms_ptr, sms_elem, dvec, q, p, 0.0, pbar, out)


@kernel(parallel=True)
def _setup(sms_ptr, sms_elem, conn, pbar, mass, qnode, dta, vold, v, fix, buf, dvec):
    """b = (1 + h) m (v - v_old) into R; dvec = ((1 + h) m, (1 + h) m + sum of c_e); the
    preconditioner W = 1 / diagonal (0 at the fixed DOFs) and the first guess X = W b at the
    free DOFs; returns b . W b."""
    bb = 0.0
    for n in prange(mass.shape[0]):
        dm = (1.0 + 0.5 * qnode[n, 0] * dta) * mass[n]
        c = 0.0
        cd = 0.0
        for k in range(sms_ptr[n], sms_ptr[n + 1]):
            e = sms_elem[k]
            ce = pbar[e, 0]
            c += ce
            cd += ce * (2.0 / 3.0 if conn[e, 3] == conn[e, 2] else 0.75)
        dvec[0, n] = dm
        dvec[1, n] = dm + c
        for d in range(3):
            b = dm * (v[n, d] - vold[n, d])
            buf[R, n, d] = b
            wi = 0.0 if fix[n, d] != 0 else 1.0 / (dm + cd)
            buf[W, n, d] = wi
            if fix[n, d] == 0:
                buf[X, n, d] = b * wi
            bb += b * b * wi
    return bb


@kernel(parallel=True)
def _residual(buf):
    """R = b - A X (R holds b, Q = A X), Z = W R, P = Z; returns R . Z (the fixed DOFs give 0)."""
    rz = 0.0
    for n in prange(buf.shape[1]):
        for d in range(3):
            r = buf[R, n, d] - buf[Q, n, d]
            z = buf[W, n, d] * r
            buf[R, n, d] = r
            buf[Z, n, d] = z
            buf[P, n, d] = z
            rz += r * z
    return rz


@kernel(parallel=True)
def _cg_update(alpha, buf):
    """X += alpha P, R -= alpha Q, Z = W R; returns the new R . Z."""
    rz = 0.0
    for n in prange(buf.shape[1]):
        for d in range(3):
            buf[X, n, d] += alpha * buf[P, n, d]
            r = buf[R, n, d] - alpha * buf[Q, n, d]
            z = buf[W, n, d] * r
            buf[R, n, d] = r
            buf[Z, n, d] = z
            rz += r * z
    return rz


@kernel(parallel=True)
def _finish(fix, mass, vold, v, buf, dvec):
    """v = v_old + X at the free DOFs; at the fixed ones (Q = A X, R = b there) the free
    velocity that gives apply_constraints the reaction: v_t - (Q - b) / ((1 + h) m)."""
    for n in prange(fix.shape[0]):
        for d in range(3):
            if fix[n, d] == 0:
                v[n, d] = vold[n, d] + buf[X, n, d]
            elif mass[n] > 0.0:
                v[n, d] = (vold[n, d] + buf[X, n, d]
                           - (buf[Q, n, d] - buf[R, n, d]) / dvec[0, n])


@kernel
def selective_mass_update(sms, nodes, cons, shells, tables, t, dt, dt_prev, refresh):
    """Replace the lumped half-step velocities v (n,3) by the solution of the selectively
    scaled mass (module docstring), to the residual tol relative to the larger of b's and the
    first guess's residual, in the norm of the preconditioner (at most maxit iterations; the
    first guess W b; the last step's dv as first guess saves no iterations). refresh: recompute the c_e (pbar[:, 0])
    from eref (the first step, and every step when mass scaling changes the densities).
    Returns the number of iterations, negated when maxit ran out first."""
    conn, eref = shells.conn, shells.eref
    sms_ptr, sms_elem, beta, tol, maxit = sms.sms_ptr, sms.sms_elem, sms.sms_beta, sms.sms_tol, sms.sms_maxit
    fix, buf, dvec, pbar = sms.sms_fix, sms.sms_buf, sms.sms_dvec, sms.sms_pbar
    mass, qnode, vold, v, x, x0, rot = (nodes.mass, nodes.qnode, nodes.vold, nodes.v, nodes.x,
                                        nodes.x0, nodes.rot)
    bc_node, bc_dof, bc_type, bc_curve, bc_scale = (cons.bc_node, cons.bc_dof, cons.bc_type,
                                                    cons.bc_curve, cons.bc_scale)
    cx, cy, coff = tables.cx, tables.cy, tables.coff
    dta = 0.5 * (dt + dt_prev)
    # the constrained translations: their dv is the constraint's (the last entry of a DOF wins,
    # as in apply_constraints); nodes without mass keep theirs (0: their W and P are 0)
    for k in range(bc_node.shape[0]):
        d = bc_dof[k]
        if d < 3:
            n = bc_node[k]
            buf[X, n, d] = constraint_velocity(k, bc_node, bc_dof, bc_type, bc_curve, bc_scale,
                                               cx, cy, coff, t, dt, x, x0, rot) - vold[n, d]
    # c_e; b, the diagonal and X0; the means of X0, then R = b - A X0 (Q = A X0; _apply copies
    # X0 into Z's row, its p with gamma 0)
    if refresh:
        _element_means(conn, eref, beta, buf[X], buf[X], 0.0, pbar, True)
    bb = _setup(sms_ptr, sms_elem, conn, pbar, mass, qnode, dta, vold, v, fix, buf, dvec)
    _element_means(conn, eref, beta, buf[X], buf[X], 0.0, pbar, False)
    _apply(sms_ptr, sms_elem, dvec, buf[Z], buf[X], 0.0, pbar, buf[Q])
    rz = _residual(buf)
    ref = tol * tol * max(bb, rz)
    it = 0
    ok = rz <= ref
    gamma = 0.0
    while not ok and it < maxit:
        _element_means(conn, eref, beta, buf[P], buf[Z], gamma, pbar, False)
        pq = _apply(sms_ptr, sms_elem, dvec, buf[P], buf[Z], gamma, pbar, buf[Q])
        if not pq > 0.0:
            break
        rz_new = _cg_update(rz / pq, buf)
        it += 1
        ok = rz_new <= ref
        gamma = rz_new / rz
        rz = rz_new
    # reactions of the constrained rows: b there again, and Q = A X at them alone
    for k in range(bc_node.shape[0]):
        d = bc_dof[k]
        if d < 3:
            n = bc_node[k]
            buf[R, n, d] = dvec[0, n] * (v[n, d] - vold[n, d])
            q = dvec[1, n] * buf[X, n, d]
            for j in range(sms_ptr[n], sms_ptr[n + 1]):
                e = sms_elem[j]
                tri = conn[e, 3] == conn[e, 2]
                sx = buf[X, conn[e, 0], d] + buf[X, conn[e, 1], d] + buf[X, conn[e, 2], d]
                if not tri:
                    sx += buf[X, conn[e, 3], d]
                q -= pbar[e, 0] * sx * (1.0 / 3.0 if tri else 0.25)
            buf[Q, n, d] = q
    _finish(fix, mass, vold, v, buf, dvec)
    return it if ok else -it


@kernel(parallel=True)
def relative_kinetic_energy(conn, eref, beta, va, vb):
    """1/2 va^T Lambda vb (va, vb (n,3)): the kinetic energy the added mass carries (with va =
    v_old, vb = v the mid-step product of solver.kernels.update_positions_and_work)."""
    ke = 0.0
    for e in prange(conn.shape[0]):
        tri = conn[e, 3] == conn[e, 2]
        nn = 3 if tri else 4
        inv = 1.0 / nn
        c = element_coefficient(e, conn, eref, beta)
        s = 0.0
        for d in range(3):
            sa = 0.0
            sb = 0.0
            sab = 0.0
            for a in range(nn):
                i = conn[e, a]
                sa += va[i, d]
                sb += vb[i, d]
                sab += va[i, d] * vb[i, d]
            s += sab - sa * sb * inv
        ke += 0.5 * c * s
    return ke


def node_elements(conn, n):
    """The node -> element CSR of the solve (sms_ptr (n+1,), sms_elem (4e,) int64): each element
    once per node (a triangle's repeated node 3 once)."""
    conn = np.asarray(conn)
    tri = conn[:, 3] == conn[:, 2]
    elem = np.repeat(np.arange(conn.shape[0]), 4).reshape(-1, 4)
    keep = np.ones(conn.shape, bool)
    keep[tri, 3] = False
    nodes, elem = conn[keep], elem[keep]
    order = np.argsort(nodes, kind="stable")
    ptr = np.zeros(n + 1, np.int64)
    np.cumsum(np.bincount(nodes, minlength=n), out=ptr[1:])
    return ptr, elem[order].astype(np.int64)


def fixed_translations(n, bc_node, bc_dof, mass) -> np.ndarray:
    """fix (n,3) int8: 1 at the translations that a constraint holds and at nodes without mass."""
    fix = np.zeros((n, 3), np.int8)
    sel = bc_dof < 3
    fix[bc_node[sel], bc_dof[sel]] = 1
    fix[~(mass > 0.0)] = 1
    return fix
