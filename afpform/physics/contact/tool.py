"""Penalty contact of shell nodes against rigid triangulated tool surfaces, with friction.

Slave nodes (of deformable shell parts) against master facets of rigid tools (triangles;
the normal n = (x2 - x1) x (x3 - x1) points to the contact side; the tools' motion:
physics.rigid_tools). Per slave node s in contact with facet f (closest point q, distance
along n d = (x_s - q) . n), with the shell's half thickness h (the contact surface sits at h
below the mid-surface node):
  penetration p = h - d > 0 (and d > -depth, so nodes far behind a facet are ignored);
                where q lies on the facet's edge and the node is more beside the facet than
                behind it, p = h - |x_s - q| along (x_s - q) / |x_s - q| (the node's ball
                against the edge: smooth over convex edges, no push by a free edge)
  forces        the normal law max(f_s(p) - 2 zeta sqrt(k m_s) v_n, 0) and friction of
                contact.laws, with v the velocity relative to the tool point q.
Forces on slaves are added to fext (so they count as external work of the deformable
body); the reaction on each tool is summed per pair (force and moment about c + u).
Initial penetrations of a pair in "ignore" mode are stored as an offset p0 that the
penetration must exceed; p0 shrinks as the node moves out (never pushes).

Far entries (contact.ranges.skip_until): an entry that found no contact, whose candidates'
planes all lie D > h in front of the node (D the smallest signed distance (x_s - q) . n
over its candidates), waits; touching needs d < h, and d is at least the plane distance.
Entries of a rotating tool are evaluated in every step.

Arrays (bundles physics.bundles Tools, ToolContact): cs_node (ns,) slave nodes; cs_half,
cs_area (ns,) half thickness and area share; cs_pair (ns,) pair index; cp_tool (np,);
cp_fric (np,NFRIC), cp_code (np,NCODE) int64 the pair rows (contact.pairs). State: ct_ft
(ns,3) tangential force, ct_fn (ns,) normal force, ct_aux (ns,NAUX), ct_cand (ns,KMAX),
ct_ncand (ns,) (contact.ranges); cs_fib (ns,3) fibre at the node; cp_force (np,3);
cp_acc (np,NACC).
"""

import numpy as np
from numba import prange

from ..jit import kernel
from .geometry import closest_on_triangle, offset_from
from .grid import gather_candidates, hash_facets
from .laws import KCAP, friction_update, normal_force
from .pairs import FR_ALPHA, FR_PREF, FR_ZETA, PC_IGNORE
from .ranges import (
    ACC_DISS,
    ACC_FN,
    ACC_FT,
    ACC_M,
    AUX_GAP,
    AUX_N,
    AUX_P0,
    AUX_SKIP,
    AUX_SLIP,
    NACC,
    RED_DISS,
    RED_SKIP,
    RED_VMAX,
    add_node_buffers,
    clear_reductions,
    entry_ranges,
    range_entry,
    skip_until,
    sum_pair_sums,
    sum_range_scalars,
)


@kernel(parallel=True)
def search(x, tools, tc):
    """Rebuild the candidate facets of every slave entry: facets of its pair's tool only,
    within twice the contact margin (preallocated buffers only; the entries in parallel,
    each writing its own row); every entry is evaluated again at the next force call
    (ct_aux[:, AUX_SKIP] = -1). Bundles physics.bundles Tools, ToolContact."""
    rig_x, rig_tri, rig_ftool = tools.rig_x, tools.rig_tri, tools.rig_ftool
    cs_node, cs_pair, cp_tool = tc.cs_node, tc.cs_pair, tc.cp_tool
    ct_cand, ct_ncand, ct_aux = tc.ct_cand, tc.ct_ncand, tc.ct_aux
    grid_start, grid_facets = tc.grid_start, tc.grid_facets
    cell_h = tc.contact_cell
    margin = 2.0 * tc.contact_margin
    big_h = hash_facets(rig_x, rig_tri, rig_ftool, cell_h, margin, tc.facet_hash,
                        tc.grid_count, grid_start, grid_facets)
    for s in prange(cs_node.shape[0]):
        # skip -1: tool vertex ids are not shell node ids
        ct_ncand[s] = gather_candidates(x, cs_node[s], -1, cp_tool[cs_pair[s]], rig_ftool, rig_x,
                                        rig_tri, cell_h, big_h, margin, grid_start, grid_facets,
                                        ct_cand, s)
        ct_aux[s, AUX_SKIP] = -1.0


@kernel(parallel=True)
def contact_forces(nodes, tools, tc, tables, dt, init, travel, tstep):
    """Normal and friction forces of all slave nodes (bundles physics.bundles Nodes, Tools,
    ToolContact, Tables; the penalties from the build's masses cmass); returns (friction and
    damping dissipation of the step, largest slave speed relative to a tool, entries skipped
    as too far to touch). travel: the search travel now (>= 0; < 0 evaluates every entry),
    tstep: the bound on the relative motion of the step ("Far entries" above). cp_force
    (np,3) receives the force on each pair's tool, cp_acc (np,NACC) the pair sums
    (dissipation accumulates over the run). init: first evaluation (records ignored
    penetrations). The entries run in parallel in ranges (contact.ranges), each summing into
    its own buffers; the slave nodes' buffers (cs_touch: the distinct slave nodes) are then
    added to fext in parallel, the pair sums in range order."""
    cp_force, cp_acc, cbuf, tacc, tsc = tc.cp_force, tc.cp_acc, tc.cbuf, tc.tacc, tc.tsc
    ns = tc.cs_node.shape[0]
    nr = entry_ranges(cbuf.shape[0], ns)
    npair = cp_force.shape[0]
    clear_reductions(tacc, tsc, nr, npair)
    # the range loop's arrays, in small tuples (a kernel that takes a whole bundle compiles
    # code for every one of its arrays)
    mesh = (nodes.x, nodes.v, nodes.cmass)
    tool = (tools.rig_x, tools.rig_tri, tools.rig_n, tools.rig_ftool, tools.rig_ref,
            tools.rig_rot_curve, tools.tool_u, tools.tool_v, tools.tool_w)
    ent = (tc.cs_node, tc.cs_half, tc.cs_area, tc.cs_pair, tc.cs_fib, tc.cp_tool, tc.cp_fric,
           tc.cp_code, tc.contact_depth)
    st = (tc.ct_cand, tc.ct_ncand, tc.ct_ft, tc.ct_fn, tc.ct_aux, cbuf, tacc, tsc)
    curves = (tables.cx, tables.cy, tables.coff)
    if nr == 1:
        _tool_range(1, ns, 0, mesh, tool, ent, st, curves, dt, init, travel, tstep)
    else:
        for t in prange(nr):
            _tool_range(nr, ns, t, mesh, tool, ent, st, curves, dt, init, travel, tstep)
    add_node_buffers(tc.cs_touch, cbuf, nr, nodes.fext)
    sum_pair_sums(tacc, nr, cp_acc)
    for p in range(npair):
        for d in range(3):
            cp_force[p, d] = 0.0
        for t in range(nr):
            for d in range(3):
                cp_force[p, d] += tacc[t, p, NACC + d]
    diss, _, vmax, nskip = sum_range_scalars(tsc, nr)
    return diss, vmax, nskip


@kernel
def _tool_range(nr, ns, t, mesh, tool, ent, st, curves, dt, init, travel, tstep):
    """The contact entries of range t of nr (contact.ranges.range_entry) of contact_forces,
    ns in all, their forces into the buffers of range t (the speed and energy sums into
    tsc[t] at the end). mesh, tool, ent, st, curves: the tuples of arrays that
    contact_forces makes."""
    x, v, mass = mesh
    rig_x, rig_tri, rig_n, rig_ftool, rig_ref, rig_rot_curve, tool_u, tool_v, tool_w = tool
    cs_node, cs_half, cs_area, cs_pair, cs_fib, cp_tool, cp_fric, cp_code, depth = ent
    ct_cand, ct_ncand, ct_ft, ct_fn, ct_aux, cbuf, tacc, tsc = st
    vmax = 0.0
    diss = 0.0
    nskip = 0
    for i in range(ns):
        s = range_entry(i, t, nr)
        if s >= ns:
            break
        n = cs_node[s]
        h = cs_half[s]
        pr = cs_pair[s]
        tk0 = cp_tool[pr]
        sp = np.sqrt((v[n, 0] - tool_v[tk0, 0]) ** 2 + (v[n, 1] - tool_v[tk0, 1]) ** 2
                     + (v[n, 2] - tool_v[tk0, 2]) ** 2)
        vmax = max(vmax, sp)
        if travel >= 0.0 and travel + tstep < ct_aux[s, AUX_SKIP]:
            nskip += 1          # too far to touch ("Far entries"): its ct_fn, ct_ft are 0
            continue
        best = -1
        bd = 0.0
        br = 1e300
        bnx = 0.0
        bny = 0.0
        bnz = 0.0
        bqx = 0.0
        bqy = 0.0
        bqz = 0.0
        gmin = np.inf
        dpmin = np.inf           # the nearest candidate plane in front of the node
        for r in range(ct_ncand[s]):
            f = ct_cand[s, r]
            i1 = rig_tri[f, 0]
            i2 = rig_tri[f, 1]
            i3 = rig_tri[f, 2]
            nx = rig_n[f, 0]
            ny = rig_n[f, 1]
            nz = rig_n[f, 2]
            qx, qy, qz = closest_on_triangle(x[n, 0], x[n, 1], x[n, 2], rig_x[i1, 0],
                                             rig_x[i1, 1], rig_x[i1, 2], rig_x[i2, 0],
                                             rig_x[i2, 1], rig_x[i2, 2], rig_x[i3, 0],
                                             rig_x[i3, 1], rig_x[i3, 2])
            rx, ry, rz, d, dist, lat = offset_from(x[n, 0], x[n, 1], x[n, 2], qx, qy, qz,
                                                   nx, ny, nz)
            dpmin = min(dpmin, d)
            if lat > 1e-6 * h and (d >= 0.0 or lat > -d):
                # beside the facet (over a convex edge between facets, or by a free edge of
                # the tool, more beside than behind): the node's ball of radius h touches the
                # edge, along r / |r|; along n it would be pushed by up to h, which launched
                # nodes level with a tool's edge
                d = dist
                nx = rx / dist
                ny = ry / dist
                nz = rz / dist
            if d > -depth and lat <= h and d - h < gmin:
                gmin = d - h
            if d < h and d > -depth and lat <= h and dist < br:
                best = f
                bd = d
                br = dist
                bnx = nx
                bny = ny
                bnz = nz
                bqx = qx
                bqy = qy
                bqz = qz
        ct_aux[s, AUX_GAP] = gmin
        if best < 0:
            ct_aux[s, AUX_P0] = 0.0
        else:
            ct_aux[s, AUX_N] = bnx
            ct_aux[s, AUX_N + 1] = bny
            ct_aux[s, AUX_N + 2] = bnz
        pen = h - bd
        if best >= 0 and cp_code[pr, PC_IGNORE] != 0:
            # ignored initial penetration: recorded once, then only ever reduced
            if init:
                ct_aux[s, AUX_P0] = max(pen, 0.0)
            elif pen < ct_aux[s, AUX_P0]:
                ct_aux[s, AUX_P0] = max(pen, 0.0)
            pen -= ct_aux[s, AUX_P0]
        if best < 0 or pen <= 0.0:
            ct_fn[s] = 0.0
            ct_ft[s, 0] = 0.0
            ct_ft[s, 1] = 0.0
            ct_ft[s, 2] = 0.0
            if travel >= 0.0:
                ct_aux[s, AUX_SKIP] = (skip_until(travel, dpmin, h)
                                       if best < 0 and rig_rot_curve[tk0] < 0 else -1.0)
            continue
        ct_aux[s, AUX_SKIP] = -1.0
        tk = rig_ftool[best]
        k = cp_fric[pr, FR_ALPHA] * mass[n] / (dt * dt)
        # relative velocity to the tool point q (translation + rotation about c + u)
        ox = bqx - rig_ref[tk, 0] - tool_u[tk, 0]
        oy = bqy - rig_ref[tk, 1] - tool_u[tk, 1]
        oz = bqz - rig_ref[tk, 2] - tool_u[tk, 2]
        rvx = v[n, 0] - tool_v[tk, 0] - (tool_w[tk, 1] * oz - tool_w[tk, 2] * oy)
        rvy = v[n, 1] - tool_v[tk, 1] - (tool_w[tk, 2] * ox - tool_w[tk, 0] * oz)
        rvz = v[n, 2] - tool_v[tk, 2] - (tool_w[tk, 0] * oy - tool_w[tk, 1] * ox)
        vn = rvx * bnx + rvy * bny + rvz * bnz
        fsp, fd = normal_force(pen, vn, k, KCAP * mass[n] / (dt * dt), cp_fric[pr, FR_PREF],
                               cp_fric[pr, FR_ZETA], mass[n])
        fn = max(fsp + fd, 0.0)
        dn = -(fn - fsp) * vn * dt if fn > 0.0 else 0.0
        ct_fn[s] = fn
        vtx = rvx - vn * bnx
        vty = rvy - vn * bny
        vtz = rvz - vn * bnz
        fx, fy, fz, dd = friction_update(cp_fric[pr], cp_code[pr], fn, cs_area[s], k, mass[n],
                                         ct_ft, s, cs_fib, (bnx, bny, bnz), (vtx, vty, vtz),
                                         dt, curves, 0.0)
        ct_aux[s, AUX_SLIP] += np.sqrt(vtx * vtx + vty * vty + vtz * vtz) * dt
        gx = fn * bnx + fx
        gy = fn * bny + fy
        gz = fn * bnz + fz
        cbuf[t, n, 0] += gx
        cbuf[t, n, 1] += gy
        cbuf[t, n, 2] += gz
        tacc[t, pr, NACC] -= gx
        tacc[t, pr, NACC + 1] -= gy
        tacc[t, pr, NACC + 2] -= gz
        tacc[t, pr, ACC_FN] += fn
        tacc[t, pr, ACC_FT] += fx
        tacc[t, pr, ACC_FT + 1] += fy
        tacc[t, pr, ACC_FT + 2] += fz
        tacc[t, pr, ACC_DISS] += dn + dd
        diss += dn + dd
        # moment of the force on the tool (-g at q) about its reference point c + u
        tacc[t, pr, ACC_M] -= oy * gz - oz * gy
        tacc[t, pr, ACC_M + 1] -= oz * gx - ox * gz
        tacc[t, pr, ACC_M + 2] -= ox * gy - oy * gx
    tsc[t, RED_VMAX] = vmax
    tsc[t, RED_DISS] = diss
    tsc[t, RED_SKIP] = nskip
