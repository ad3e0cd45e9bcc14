"""Rigid tools: their motion, their facets' normals, and the nodes tied to them.

Each tool moves rigidly: x = c + u(t) + R(theta(t)) (X - c), u = scale * curve(t) per axis,
theta = scale * curve(t) a rotation about a fixed axis through its reference point c
(place_tools fills the current vertex positions rig_x once per step). Contact against the
tools: physics.contact.tool.

Arrays (bundle physics.bundles Tools): rig_x0 (nm,3) tool vertices at t = 0, rig_x (nm,3)
current; rig_vtool (nm,) and rig_ftool (nf,) tool of each vertex / facet; rig_tri (nf,3);
rig_n (nf,3) unit facet normals; rig_curve, rig_scale (ntool,3); rig_ref (ntool,3)
reference points; rig_rot (ntool,4) rotation axis (unit), scale [rad]; rig_rot_curve
(ntool,) int64 its curve id (-1: the tool does not rotate).
"""

import numpy as np

from .contact.geometry import unit_normal
from .curves import curve_slope, curve_value
from .jit import kernel


@kernel
def facet_normals(rig_x, rig_tri, rig_ftool, rig_rot_curve, rig_n, every):
    """Unit normals rig_n (nf,3) of the tool facets at the vertices rig_x: of every facet
    (every True), or only of the facets of tools that rotate (the others keep theirs)."""
    for f in range(rig_tri.shape[0]):
        if not every and rig_rot_curve[rig_ftool[f]] < 0:
            continue
        rig_n[f, 0], rig_n[f, 1], rig_n[f, 2] = unit_normal(rig_x, rig_tri[f, 0], rig_tri[f, 1],
                                                            rig_tri[f, 2])


@kernel
def tool_motion(rig_curve, rig_scale, rig_rot, rig_rot_curve, cx, cy, coff, t, u, vel, th, om):
    """Translation u (ntool,3), velocity vel (ntool,3), rotation angle th (ntool,) and
    angular velocity om (ntool,3) of every tool at time t."""
    for k in range(rig_curve.shape[0]):
        for d in range(3):
            c = rig_curve[k, d]
            if c < 0:
                u[k, d] = 0.0
                vel[k, d] = 0.0
            else:
                u[k, d] = rig_scale[k, d] * curve_value(cx, cy, coff, c, t)
                vel[k, d] = rig_scale[k, d] * curve_slope(cx, cy, coff, c, t)
        c = rig_rot_curve[k]
        if c < 0:
            th[k] = 0.0
            om[k, 0] = 0.0
            om[k, 1] = 0.0
            om[k, 2] = 0.0
        else:
            th[k] = rig_rot[k, 3] * curve_value(cx, cy, coff, c, t)
            wr = rig_rot[k, 3] * curve_slope(cx, cy, coff, c, t)
            om[k, 0] = wr * rig_rot[k, 0]
            om[k, 1] = wr * rig_rot[k, 1]
            om[k, 2] = wr * rig_rot[k, 2]


@kernel
def rotate(rig_rot, k, a, rx, ry, rz):
    """r rotated by angle a about tool k's unit axis rig_rot[k, :3] (Rodrigues' formula)."""
    if a == 0.0:
        return rx, ry, rz
    ax = rig_rot[k, 0]
    ay = rig_rot[k, 1]
    az = rig_rot[k, 2]
    ca = np.cos(a)
    sa = np.sin(a)
    dot = (ax * rx + ay * ry + az * rz) * (1.0 - ca)
    return (rx * ca + (ay * rz - az * ry) * sa + ax * dot,
            ry * ca + (az * rx - ax * rz) * sa + ay * dot,
            rz * ca + (ax * ry - ay * rx) * sa + az * dot)


@kernel
def place_tools(rig_x0, rig_vtool, rig_ref, rig_rot, tool_u, th, rig_x):
    """Current tool vertices rig_x (nm,3) = c + u + R(th) (X - c)."""
    for i in range(rig_x0.shape[0]):
        k = rig_vtool[i]
        rx, ry, rz = rotate(rig_rot, k, th[k], rig_x0[i, 0] - rig_ref[k, 0],
                            rig_x0[i, 1] - rig_ref[k, 1], rig_x0[i, 2] - rig_ref[k, 2])
        rig_x[i, 0] = rig_ref[k, 0] + tool_u[k, 0] + rx
        rig_x[i, 1] = rig_ref[k, 1] + tool_u[k, 1] + ry
        rig_x[i, 2] = rig_ref[k, 2] + tool_u[k, 2] + rz


@kernel
def apply_ties(ties, tools, nodes, cons, tables, t, dt, dt_prev):
    """Nodes tied to a rigid tool: after the velocity update, the velocity that carries each
    node onto its tool position at t + dt, x = c + u + R (X0 + s a0 - c) (all components, or
    all but the one along the free direction tie_dir[:, 0:3] rotated with the tool; a zero
    free direction ties all). A gripped tie (grip force tie_dir[:, 6] > 0) holds along its
    slip direction a0 = tie_dir[:, 3:6] (rotated with the tool) only up to the grip: a
    larger reaction along it is capped there, and the node's slip s (tie_vprev[:, 3], length
    along a0 in the tool's frame) takes up the difference (rigid-plastic). The reaction
    m dv (1 + q dt/2) / dt is summed into reac[tie_group] (force, columns 0..2) as for
    constraints. tie_vprev[:, 0:3]: the node velocity of the previous step. Returns the work
    of the reactions in the step."""
    tie_node, tie_tool, tie_dir, tie_group, tie_vprev = (ties.tie_node, ties.tie_tool, ties.tie_dir,
                                                         ties.tie_group, ties.tie_vprev)
    rig_ref, rig_rot, rig_curve, rig_scale = tools.rig_ref, tools.rig_rot, tools.rig_curve, tools.rig_scale
    rig_rot_curve = tools.rig_rot_curve
    mass, qnode, x0, x, v = nodes.mass, nodes.qnode, nodes.x0, nodes.x, nodes.v
    reac = cons.reac
    cx, cy, coff = tables.cx, tables.cy, tables.coff
    dta = 0.5 * (dt + dt_prev)
    work = 0.0
    tn = t + dt
    for k in range(tie_node.shape[0]):
        n = tie_node[k]
        tk = tie_tool[k]
        u0 = 0.0
        u1 = 0.0
        u2 = 0.0
        if rig_curve[tk, 0] >= 0:
            u0 = rig_scale[tk, 0] * curve_value(cx, cy, coff, rig_curve[tk, 0], tn)
        if rig_curve[tk, 1] >= 0:
            u1 = rig_scale[tk, 1] * curve_value(cx, cy, coff, rig_curve[tk, 1], tn)
        if rig_curve[tk, 2] >= 0:
            u2 = rig_scale[tk, 2] * curve_value(cx, cy, coff, rig_curve[tk, 2], tn)
        a = 0.0
        if rig_rot_curve[tk] >= 0:
            a = rig_rot[tk, 3] * curve_value(cx, cy, coff, rig_rot_curve[tk], tn)
        sl = tie_vprev[k, 3]
        rx, ry, rz = rotate(rig_rot, tk, a, x0[n, 0] + sl * tie_dir[k, 3] - rig_ref[tk, 0],
                            x0[n, 1] + sl * tie_dir[k, 4] - rig_ref[tk, 1],
                            x0[n, 2] + sl * tie_dir[k, 5] - rig_ref[tk, 2])
        d0 = (rig_ref[tk, 0] + u0 + rx - x[n, 0]) / dt - v[n, 0]
        d1 = (rig_ref[tk, 1] + u1 + ry - x[n, 1]) / dt - v[n, 1]
        d2 = (rig_ref[tk, 2] + u2 + rz - x[n, 2]) / dt - v[n, 2]
        if tie_dir[k, 0] != 0.0 or tie_dir[k, 1] != 0.0 or tie_dir[k, 2] != 0.0:
            ex, ey, ez = rotate(rig_rot, tk, a, tie_dir[k, 0], tie_dir[k, 1], tie_dir[k, 2])
            p = d0 * ex + d1 * ey + d2 * ez
            d0 -= p * ex
            d1 -= p * ey
            d2 -= p * ez
        f = mass[n] * (1.0 + 0.5 * qnode[n, 0] * dta) / dta if dta > 0.0 else 0.0
        if tie_dir[k, 6] > 0.0 and f > 0.0:
            ax, ay, az = rotate(rig_rot, tk, a, tie_dir[k, 3], tie_dir[k, 4], tie_dir[k, 5])
            p = d0 * ax + d1 * ay + d2 * az
            cap = tie_dir[k, 6] / f
            if abs(p) > cap:
                pc = cap if p > 0.0 else -cap
                d0 -= (p - pc) * ax
                d1 -= (p - pc) * ay
                d2 -= (p - pc) * az
                tie_vprev[k, 3] = sl - (p - pc) * dt
        v[n, 0] += d0
        v[n, 1] += d1
        v[n, 2] += d2
        g = tie_group[k]
        reac[g, 0] += f * d0
        reac[g, 1] += f * d1
        reac[g, 2] += f * d2
        work += f * (d0 * 0.5 * (dt_prev * tie_vprev[k, 0] + dt * v[n, 0])
                     + d1 * 0.5 * (dt_prev * tie_vprev[k, 1] + dt * v[n, 1])
                     + d2 * 0.5 * (dt_prev * tie_vprev[k, 2] + dt * v[n, 2]))
        tie_vprev[k, 0] = v[n, 0]
        tie_vprev[k, 1] = v[n, 1]
        tie_vprev[k, 2] = v[n, 2]
    return work
