"""External loads and kinematic constraints (kernels).

Arrays (deck system of units):
  pressure: pr_elem (k,) int64 element, pr_val (k,) pressure, pr_curve (k,) curve id
  point:    pl_node (k,) int64, pl_val (k,6) force and moment, pl_curve (k,)
  gravity:  grav (3,) acceleration, grav_curve (scalar id) - applied to the physical mass
  damping:  dq (n, nd) per-node q of each damping entry, dq_curve (nd,) curve ids
  constraints: bc_node (k,), bc_dof (k,) 0..5 = ux,uy,uz,rx,ry,rz, bc_type (k,)
            (0 fixed, 1 velocity, 2 displacement), bc_curve (k,), bc_scale (k,),
            bc_group (k,) reaction group, bc_vprev (k,) velocity of the last step
"""

import numpy as np

from .curves import curve_value
from .jit import kernel

BC_FIXED, BC_VELOCITY, BC_DISPLACEMENT = 0, 1, 2


@kernel
def area_vector(x, i1, i2, i3, i4):
    """(d13 x d24) / 2 = A n of the face i1..i4 (a triangle repeats i3): (sx, sy, sz)."""
    ax = x[i3, 0] - x[i1, 0]
    ay = x[i3, 1] - x[i1, 1]
    az = x[i3, 2] - x[i1, 2]
    bx = x[i4, 0] - x[i2, 0]
    by = x[i4, 1] - x[i2, 1]
    bz = x[i4, 2] - x[i2, 2]
    return 0.5 * (ay * bz - az * by), 0.5 * (az * bx - ax * bz), 0.5 * (ax * by - ay * bx)


@kernel
def apply_pressure(conn, x, pr_elem, pr_val, pr_curve, cx, cy, coff, t, fext):
    """Follower pressure p * A * n on each element, lumped to its nodes, added to fext (n,6)."""
    for k in range(pr_elem.shape[0]):
        e = pr_elem[k]
        p = pr_val[k] * curve_value(cx, cy, coff, pr_curve[k], t)
        i1 = conn[e, 0]
        i2 = conn[e, 1]
        i3 = conn[e, 2]
        i4 = conn[e, 3]
        nx, ny, nz = area_vector(x, i1, i2, i3, i4)
        if i4 == i3:
            w = p / 3.0
            for i in (i1, i2, i3):
                fext[i, 0] += w * nx
                fext[i, 1] += w * ny
                fext[i, 2] += w * nz
        else:
            w = 0.25 * p
            for i in (i1, i2, i3, i4):
                fext[i, 0] += w * nx
                fext[i, 1] += w * ny
                fext[i, 2] += w * nz


@kernel
def apply_point_loads(pl_node, pl_val, pl_curve, cx, cy, coff, t, fext):
    """Nodal forces and moments scaled by their curves, added to fext (n,6)."""
    for k in range(pl_node.shape[0]):
        s = curve_value(cx, cy, coff, pl_curve[k], t)
        n = pl_node[k]
        for d in range(6):
            fext[n, d] += s * pl_val[k, d]


@kernel
def constraint_velocity(k, bc_node, bc_dof, bc_type, bc_curve, bc_scale, cx, cy, coff, t, dt, x,
                        x0, rot):
    """The half-step velocity (t + dt/2) that constraint k imposes on its DOF: 0 (fixed), the
    curve's (velocity), or the one that carries the DOF onto u(t + dt) (displacement)."""
    typ = bc_type[k]
    if typ == BC_FIXED:
        return 0.0
    if typ == BC_VELOCITY:
        return bc_scale[k] * curve_value(cx, cy, coff, bc_curve[k], t + 0.5 * dt)
    n = bc_node[k]
    d = bc_dof[k]
    u_now = x[n, d] - x0[n, d] if d < 3 else rot[n, d - 3]
    ut = bc_scale[k] * curve_value(cx, cy, coff, bc_curve[k], t + dt)
    return (ut - u_now) / dt if dt > 0.0 else 0.0


@kernel
def apply_constraints(cons, nodes, tables, t, dt, dt_prev):
    """Impose constrained DOFs on the freshly integrated half-step velocities
    (before positions are updated).

    For each constraint, the free velocity vf from the integrator is replaced by
    the target vt. Reaction R = m (vt - vf)(1 + q dt_avg/2)/dt_avg
    (the force the support adds, consistent with the damped update) is summed
    into reac (ngroups, 6). Returns the work done by the reactions in this step.
    """
    bc_node, bc_dof, bc_type, bc_curve = cons.bc_node, cons.bc_dof, cons.bc_type, cons.bc_curve
    bc_scale, bc_group, bc_vprev, reac = cons.bc_scale, cons.bc_group, cons.bc_vprev, cons.reac
    mass, inertia, qnode, x, x0 = nodes.mass, nodes.inertia, nodes.qnode, nodes.x, nodes.x0
    v, w, rot = nodes.v, nodes.w, nodes.rot
    cx, cy, coff = tables.cx, tables.cy, tables.coff
    dta = 0.5 * (dt + dt_prev)
    work = 0.0
    for k in range(bc_node.shape[0]):
        n = bc_node[k]
        d = bc_dof[k]
        if d < 3:
            vf = v[n, d]
            m = mass[n]
        else:
            vf = w[n, d - 3]
            m = inertia[n]
        vt = constraint_velocity(k, bc_node, bc_dof, bc_type, bc_curve, bc_scale, cx, cy, coff,
                                 t, dt, x, x0, rot)
        dv = vt - vf
        if d < 3:
            v[n, d] = vt
        else:
            w[n, d - 3] = vt
        r = m * dv * (1.0 + 0.5 * qnode[n, 0 if d < 3 else 1] * dta) / dta if dta > 0.0 else 0.0
        reac[bc_group[k], d] += r
        work += r * 0.5 * (dt_prev * bc_vprev[k] + dt * vt)
        bc_vprev[k] = vt
    return work


DQ_ALL, DQ_TRANSLATIONS, DQ_ROTATIONS = 0, 1, 2     # dq_dof: the DOFs a damping item acts on


@kernel
def damping_per_node(dq, dq_dof, dq_curve, cx, cy, coff, t, qnode):
    """qnode (n,2) = sum_j dq[:, j] * curve_j(t) over the items j that act on the translations
    (column 0) and on the rotations (column 1) (dq_dof (nd,): DQ_*): mass-proportional damping
    rates [1/time] of the nodal velocities v and spins w."""
    nd = dq.shape[1]
    if nd == 0:
        return
    for n in range(dq.shape[0]):
        qnode[n, 0] = 0.0
        qnode[n, 1] = 0.0
    for j in range(nd):
        s = curve_value(cx, cy, coff, dq_curve[j], t)
        for c in range(2):
            if dq_dof[j] == DQ_ALL or dq_dof[j] == (DQ_TRANSLATIONS if c == 0 else DQ_ROTATIONS):
                for n in range(dq.shape[0]):
                    qnode[n, c] += dq[n, j] * s


def zeros_like_loads():
    """Empty load arrays (no pressure, no point loads)."""
    return dict(pr_elem=np.zeros(0, np.int64), pr_val=np.zeros(0), pr_curve=np.zeros(0, np.int64),
                pl_node=np.zeros(0, np.int64), pl_val=np.zeros((0, 6)),
                pl_curve=np.zeros(0, np.int64))
