"""Penalty contact of shell nodes against rigid triangulated tool surfaces, with friction.

Slave nodes (of deformable shell parts) against master facets of rigid tools
(triangles; the normal n = (x2 - x1) x (x3 - x1) points to the contact side).
Each tool moves rigidly: x = c + u(t) + R(theta(t)) (X - c), u = scale * curve(t) per
axis, theta = scale * curve(t) a rotation about a fixed axis through its reference
point c (place_tools fills the current vertex positions rig_x once per step).

Per slave node s in contact with facet f (closest point q, distance along n
d = (x_s - q) . n), with the shell's half thickness h (the contact surface sits
at h below the mid-surface node):
  penetration p = h - d > 0 (and d > -depth, so nodes far behind a facet are ignored);
                where q lies on the facet's edge and the node is more beside the facet than
                behind it, p = h - |x_s - q| along (x_s - q) / |x_s - q| (the node's ball
                against the edge: smooth over convex edges, no push by a free edge)
  normal force  f_n = max(f_s(p) - 2 zeta sqrt(k m_s) v_n, 0), k = alpha m_s / dt^2 (m_s the
                node's mass: the contact spring never shortens the stable step for
                alpha < 1; zeta damps the contact vibration); f_s = k p (linear) or, with a
                reference penetration p_r, k p (1 + p / p_r) whose tangent is capped at
                KCAP m_s / dt^2 (stiffening with penetration, still stable)
  friction      elastic-slip Coulomb: trial f_t <- f_t - k v_t dt (v_t the tangential
                velocity relative to the tool); if |f_t| > mu f_n it slides at mu f_n.
  mu            mu_a,b(theta) (1 + (s - 1) exp(-c |v_t|)) m_v(|v_t|) m_p(p_c) m_H(eta |v_t| / p_c):
                elliptic between along (mu_a) and across (mu_b) the slave's fibres (theta:
                angle of the slip direction to the fibre), static/dynamic ratio s decaying
                with slip rate c, and multiplier curves of the slip speed, the contact
                pressure p_c = f_n / A_s and the Hersey number (Stribeck curve); all combine.
Forces on slaves are added to fext (so they count as external work of the deformable
body); the reaction on each tool is summed per pair (force and moment about c + u).
Initial penetrations of a pair in "ignore" mode are stored as an offset p0 that the
penetration must exceed; p0 shrinks as the node moves out (never pushes).

Search: facets binned by centroid into a hashed uniform grid (cell >= largest facet +
2 margin), each slave node checks the 27 cells around it; candidates (up to KMAX per
node) are kept until the travel since the last search exceeds the margin. Cost O(n).

Far entries: an entry that found no contact, whose candidates' planes all lie D > h in front
of the node (D the smallest signed distance (x_s - q) . n over its candidates, h the half
thickness), is not evaluated again until the search travel (the bound on the motion of any
slave node relative to its pair's tool since the last search) has grown by half of D - h:
touching needs d < h, and d is at least the plane distance, which changes by no more than
the relative motion (tools that only translate; entries of a rotating tool are evaluated in
every step). The forces are those of evaluating every entry in every step (tests); only such
an entry's gap (AUX_GAP, the frames' contact gap) is the one of its last evaluation. The
search resets it (its candidates change there). Same idea as contact_shell's "far entries".

Arrays: rig_x0 (nm,3) tool vertices at t = 0, rig_x (nm,3) current; rig_vtool (nm,) and
rig_ftool (nf,) tool of each vertex / facet; rig_tri (nf,3); rig_curve, rig_scale (ntool,3);
rig_ref (ntool,3) reference points; rig_rot (ntool,4) rotation axis (unit), scale [rad];
rig_rot_curve (ntool,) int64 its curve id (-1: the tool does not rotate);
cs_node (ns,) slave nodes; cs_half, cs_area (ns,) half thickness and area share; cs_pair
(ns,) pair index; cp_tool (np,); cp_fric (np,NFRIC) pair rows (FR_* columns), cp_code
(np,NCODE) int64 their curve ids and switches (PC_* columns). State: ct_ft
(ns,3) tangential force, ct_fn (ns,) normal force, ct_aux (ns,NAUX) gap, accumulated slip,
p0, contact normal; ct_cand (ns,KMAX), ct_ncand (ns,); cs_fib (ns,3) fibre at the node;
cp_force (np,3); cp_acc (np,NACC): sum f_n, sum friction (3), dissipation, moment (3).
"""

from collections import namedtuple

import numpy as np
from numba import prange

from .curves import curve_slope, curve_value
from .jit import kernel

KMAX = 24
HASH_P1, HASH_P2, HASH_P3, HASH_P4 = 73856093, 19349663, 83492791, 2654435761
# hash group offset of the coarse level (hash_facets): keys no pair or tool id reaches (odd,
# so the offset reaches the low bits that pick the bucket)
COARSE_KEY = 1000003
# pair row columns (cp_fric and the shell pairs' sp_fric; friction_row): the values
(FR_MUA, FR_MUB, FR_STATIC, FR_DECAY, FR_ALPHA, FR_ZETA, FR_TACK, FR_ETA, FR_PREF,
 FR_TSHEAR) = range(10)
NFRIC = 10
# and its integer codes (cp_code and sp_code, int64): the ids of the friction multiplier curves
# of slip speed, pressure and Hersey number (-1: none), and the switches (0 / 1) rebond, self
# contact, ignore initial penetration, smooth maximum
PC_CV, PC_CP, PC_CH, PC_REBOND, PC_SELF, PC_IGNORE, PC_SMOOTH = range(7)
NCODE = 7
# a pair's row and codes, as friction_row makes them
PairRow = namedtuple("PairRow", ["fric", "code"])
# ply contact's normal: smooth_max (contact_shell "several"): the exponent of the smooth maximum
# P = (sum p_i^Q)^(1/Q), and the factor on its penalty: over a vertex of six triangles P is
# 6^(1/Q) p and its gradient 6^(1/Q) long, the contact 6^(2/Q) stiffer than over a facet;
# with alpha times 6^(-2/Q) the stiffest point has the closest facet's stiffness
SMOOTH_Q = 8.0     # (contact_shell writes its powers p^8 and w = (p / P)^7 out)
SMOOTH_K = 6.0 ** (-2.0 / SMOOTH_Q)
# per-entry auxiliary state: gap, accumulated slip, ignored initial penetration, normal (3),
# and the search travel up to which the entry is too far to touch (AUX_SKIP: such entries are
# not evaluated, "Far entries" above and contact_shell; < 0: evaluate)
AUX_GAP, AUX_SLIP, AUX_P0, AUX_N, AUX_SKIP = 0, 1, 2, 3, 6
NAUX = 7
# per-pair accumulators: sum f_n, sum friction force (3), dissipation, moment (3)
ACC_FN, ACC_FT, ACC_DISS, ACC_M = 0, 1, 4, 5
NACC = 8
# The force loops run their entries in R ranges in parallel (R = cbuf.shape[0], the thread
# count when the state was made, at most RMAX; the ranges take blocks of entries in turn,
# range_entry); each range sums into its own
# buffers, so no two threads write one place and the sums do not depend on the scheduling:
# cbuf (R,n,3) nodal forces, tacc (R,npair+1,NTACC) pair sums (ACC_* and, for the tools, the
# force on the tool at NACC..NACC+2; the spare row and the padding keep two ranges' rows off
# one cache line), tsc (R,NRED) scalars (dissipation, released cohesive energy, speed, entries
# skipped as too far to touch)
RED_DISS, RED_COH, RED_VMAX, RED_SKIP = 0, 1, 2, 3
NRED = 4
NTACC = 16
RMAX = 16
# fewer entries than this: one range, serially (a parallel launch costs more than it saves)
SERIAL_ENTRIES = 1024
# entries per block of a parallel force loop (range_entry)
ENTRY_BLOCK = 64
# tangent of a stiffening penalty spring is capped at KCAP m / dt^2 (central differences
# stay stable for a node whose element stiffness already uses ~80 % of 4 m / dt^2)
KCAP = 0.5


@kernel
def entry_ranges(nbuf, ns):
    """Ranges of a force loop over ns entries with nbuf buffers: nbuf, or 1 (serial) below
    SERIAL_ENTRIES entries."""
    return 1 if ns < SERIAL_ENTRIES else nbuf


@kernel
def range_entry(i, t, nr):
    """The i-th entry (i = 0, 1, ..) of range t of nr: the ranges take the blocks of
    ENTRY_BLOCK entries in turn (range t the blocks t, t + nr, ..), so that each holds a
    share of every pair. (Contiguous ranges split the pairs in their order: the first
    thread took the top ply against the punch, mostly clear of it, and the second the
    bottom ply lying on the die, and the tool contact ran no faster on 2 threads than on
    1.) The caller stops at the first entry >= ns; with nr = 1 the entry is i."""
    return (t + (i // ENTRY_BLOCK) * nr) * ENTRY_BLOCK + i % ENTRY_BLOCK


@kernel
def clear_reductions(tacc, tsc, nr, npair):
    """Zero the per-range pair sums and scalars of nr ranges (npair pairs)."""
    for t in range(nr):
        for p in range(npair):
            for q in range(tacc.shape[2]):
                tacc[t, p, q] = 0.0
        for q in range(tsc.shape[1]):
            tsc[t, q] = 0.0


@kernel(parallel=True)
def add_node_buffers(touch, cbuf, nr, fext):
    """fext[n, :3] += the forces of ranges 0..nr-1 in cbuf[t, n] for every node n in touch
    (the nodes that can take a force), in range order; the buffers are zeroed again."""
    if nr == 1 or touch.shape[0] < SERIAL_ENTRIES:
        for i in range(touch.shape[0]):
            _add_node_buffer(touch[i], cbuf, nr, fext)
    else:
        for i in prange(touch.shape[0]):
            _add_node_buffer(touch[i], cbuf, nr, fext)


@kernel
def _add_node_buffer(n, cbuf, nr, fext):
    """fext[n, :3] += cbuf[0..nr-1, n]; the buffers of n zeroed."""
    for t in range(nr):
        for d in range(3):
            fext[n, d] += cbuf[t, n, d]
            cbuf[t, n, d] = 0.0


@kernel
def facet_normals(rig_x, rig_tri, rig_ftool, rig_rot_curve, rig_n, every):
    """Unit normals rig_n (nf,3) of the tool facets at the vertices rig_x: of every facet
    (every True), or only of the facets of tools that rotate (the others keep theirs)."""
    for f in range(rig_tri.shape[0]):
        if not every and rig_rot_curve[rig_ftool[f]] < 0:
            continue
        i1 = rig_tri[f, 0]
        i2 = rig_tri[f, 1]
        i3 = rig_tri[f, 2]
        ux = rig_x[i2, 0] - rig_x[i1, 0]
        uy = rig_x[i2, 1] - rig_x[i1, 1]
        uz = rig_x[i2, 2] - rig_x[i1, 2]
        wx = rig_x[i3, 0] - rig_x[i1, 0]
        wy = rig_x[i3, 1] - rig_x[i1, 1]
        wz = rig_x[i3, 2] - rig_x[i1, 2]
        nx = uy * wz - uz * wy
        ny = uz * wx - ux * wz
        nz = ux * wy - uy * wx
        nn = np.sqrt(nx * nx + ny * ny + nz * nz)
        rig_n[f, 0] = nx / nn
        rig_n[f, 1] = ny / nn
        rig_n[f, 2] = nz / nn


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


@kernel
def _cell(p, h):
    return int(np.floor(p / h))


@kernel
def _hash(i, j, k, g, T):
    """Bucket of grid cell (i, j, k) for facets of group g (a pair or tool): the group is
    part of the key, so a node's lookup meets (hash collisions aside) only its own group's
    facets, however many other groups share the cell (36 plies of a laminate, each with its
    own copy of the bladder's facets: before, every lookup scanned all of them)."""
    return ((i * HASH_P1) ^ (j * HASH_P2) ^ (k * HASH_P3) ^ (g * HASH_P4)) & (T - 1)


@kernel
def penalty_spring(p, k, kcap, pref):
    """Spring force of penetration p (negative p: opening, linear): k p, or with pref > 0
    k p (1 + p / pref) up to the penetration where its tangent reaches kcap, linear beyond."""
    if pref <= 0.0 or p <= 0.0 or kcap <= k:
        return k * p
    pc = 0.5 * pref * (kcap / k - 1.0)
    if p <= pc:
        return k * p * (1.0 + p / pref)
    return k * pc * (1.0 + pc / pref) + kcap * (p - pc)


@kernel
def friction_update(fric, code, fn, area, k, m, ft, s, fib, nx, ny, nz, vtx, vty, vtz, dt, cx, cy,
                    coff, hold):
    """Elastic-slip Coulomb friction of one contact node (shared by both contact kinds).

    The tangential force is capped at mu max(fn, 0) + hold: hold (force, >= 0) is what the
    interface holds in shear whatever its normal force (a tack bond's shear strength times
    the node's area, contact_shell "tack"; 0 for plain friction).

    fric: pair row (FR_* columns), code its codes (PC_* columns); area the node's contact
    area (for the pressure of the multiplier curves); ft (ns,3) stored tangential spring force of entry s (updated); fib
    (ns,3) fibre direction; n the unit normal, vt the tangential velocity relative to the
    master. Returns the applied tangential force (fx, fy, fz) and the energy dissipated in
    the step.
    """
    # previous tangential force, kept in the current tangent plane, plus the trial increment
    ftn = ft[s, 0] * nx + ft[s, 1] * ny + ft[s, 2] * nz
    fx = ft[s, 0] - ftn * nx - k * vtx * dt
    fy = ft[s, 1] - ftn * ny - k * vty * dt
    fz = ft[s, 2] - ftn * nz - k * vtz * dt
    fm = np.sqrt(fx * fx + fy * fy + fz * fz)
    vt = np.sqrt(vtx * vtx + vty * vty + vtz * vtz)
    # coefficient: elliptic in the force direction relative to the (projected) fibres
    mua = fric[FR_MUA]
    mub = fric[FR_MUB]
    mu = mua
    if mua != mub and fm > 0.0:
        fdn = fib[s, 0] * nx + fib[s, 1] * ny + fib[s, 2] * nz
        ax = fib[s, 0] - fdn * nx
        ay = fib[s, 1] - fdn * ny
        az = fib[s, 2] - fdn * nz
        an = np.sqrt(ax * ax + ay * ay + az * az)
        if an > 0.0:
            cth = (fx * ax + fy * ay + fz * az) / (fm * an)
            mu = np.sqrt((mua * cth) ** 2 + (mub * mub) * max(0.0, 1.0 - cth * cth))
    if fric[FR_STATIC] != 1.0:
        mu *= 1.0 + (fric[FR_STATIC] - 1.0) * np.exp(-fric[FR_DECAY] * vt)
    # multiplier curves (id -1: 1) of slip speed, contact pressure and Hersey number
    if code[PC_CV] >= 0:
        mu *= curve_value(cx, cy, coff, code[PC_CV], vt)
    if code[PC_CP] >= 0 or code[PC_CH] >= 0:
        pc = max(fn, 0.0) / area
        if code[PC_CP] >= 0:
            mu *= curve_value(cx, cy, coff, code[PC_CP], pc)
        if code[PC_CH] >= 0:
            mu *= curve_value(cx, cy, coff, code[PC_CH], fric[FR_ETA] * vt / max(pc, 1e-300))
    lim = mu * max(fn, 0.0) + hold
    # while sticking, the tangential spring is damped like the normal one
    cd = 2.0 * fric[FR_ZETA] * np.sqrt(k * m)
    hx = fx - cd * vtx
    hy = fy - cd * vty
    hz = fz - cd * vtz
    hm = np.sqrt(hx * hx + hy * hy + hz * hz)
    if hm > lim:
        scl = lim / hm if hm > 0.0 else 0.0
        ft[s, 0] = hx * scl
        ft[s, 1] = hy * scl
        ft[s, 2] = hz * scl
        return hx * scl, hy * scl, hz * scl, -(hx * vtx + hy * vty + hz * vtz) * scl * dt
    ft[s, 0] = fx
    ft[s, 1] = fy
    ft[s, 2] = fz
    return hx, hy, hz, cd * vt * vt * dt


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
    to 5-9x their width: facets of 19 mm against 2.9 mm cells) is binned instead on a coarse
    level of cell size H, the largest such reach plus margin over those facets (their own
    keys in the same table: no extra storage), which the lookup scans too. Without it, a
    node over the far part of such a facet would not see it, and would take its whole
    penetration in one step when it came near the centroid: a push from nowhere that breaks
    the tool-supply law.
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
            facet_hash[f] = _hash(_cell(cxf, cell_h), _cell(cyf, cell_h), _cell(czf, cell_h),
                                  fgroup[f], T)
    if big_h > 0.0:
        for f in range(tri.shape[0]):
            if facet_hash[f] == -1:
                a, b, c = tri[f, 0], tri[f, 1], tri[f, 2]
                cxf = (xv[a, 0] + xv[b, 0] + xv[c, 0]) / 3.0
                cyf = (xv[a, 1] + xv[b, 1] + xv[c, 1]) / 3.0
                czf = (xv[a, 2] + xv[b, 2] + xv[c, 2]) / 3.0
                facet_hash[f] = _hash(_cell(cxf, big_h), _cell(cyf, big_h), _cell(czf, big_h),
                                      fgroup[f] + COARSE_KEY, T)
    fill_grid(facet_hash, grid_count, grid_start, grid_facets)
    return big_h


@kernel
def gather_candidates(x, n, skip, group, fgroup, xv, tri, cell_h, big_h, margin, grid_start,
                      grid_facets, T, cand, s):
    """Candidate facets of slave entry s (node n at x[n]): facets in the 27 cells around the
    node (and in the 27 coarse cells, big_h > 0: hash_facets) whose group fgroup[f] equals
    group, that do not contain vertex skip (-1: none), and whose bounding box grown by margin
    holds the node. Fills cand[s, :], returns their number."""
    nc = _gather_level(x, n, skip, group, group, fgroup, xv, tri, cell_h, margin, grid_start,
                       grid_facets, T, cand, s, 0)
    if big_h > 0.0:
        nc = _gather_level(x, n, skip, group, group + COARSE_KEY, fgroup, xv, tri, big_h,
                           margin, grid_start, grid_facets, T, cand, s, nc)
    return nc


@kernel
def _gather_level(x, n, skip, group, key, fgroup, xv, tri, cell_h, margin, grid_start,
                  grid_facets, T, cand, s, nc):
    """gather_candidates on one level (cells of size cell_h, hash group key), appending to
    cand[s, nc:]; returns the new count."""
    i0 = _cell(x[n, 0], cell_h)
    j0 = _cell(x[n, 1], cell_h)
    k0 = _cell(x[n, 2], cell_h)
    for di in range(-1, 2):
        for dj in range(-1, 2):
            for dk in range(-1, 2):
                hsh = _hash(i0 + di, j0 + dj, k0 + dk, key, T)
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


@kernel(parallel=True)
def search(x, cs_node, cs_pair, cp_tool, rig_x, rig_tri, rig_ftool, cell_h, margin,
           grid_count, grid_start, grid_facets, facet_hash, ct_cand, ct_ncand, ct_aux):
    """Rebuild the candidate facets of every slave entry: facets of its pair's tool only
    (preallocated buffers only; the entries in parallel, each writing its own row); every
    entry is evaluated again at the next force call (ct_aux[:, AUX_SKIP] = -1)."""
    big_h = hash_facets(rig_x, rig_tri, rig_ftool, cell_h, margin, facet_hash, grid_count,
                        grid_start, grid_facets)
    T = grid_count.shape[0]
    for s in prange(cs_node.shape[0]):
        # skip -1: tool vertex ids are not shell node ids
        ct_ncand[s] = gather_candidates(x, cs_node[s], -1, cp_tool[cs_pair[s]], rig_ftool, rig_x,
                                        rig_tri, cell_h, big_h, margin, grid_start, grid_facets,
                                        T, ct_cand, s)
        ct_aux[s, AUX_SKIP] = -1.0


@kernel
def _offset_from(px, py, pz, qx, qy, qz, nx, ny, nz):
    """Offset r = p - q of a node p from its closest point q on a facet of unit normal n:
    (rx, ry, rz, d = r . n, |r|, lat = the in-plane part of |r|, 0 when p projects inside)."""
    rx = px - qx
    ry = py - qy
    rz = pz - qz
    d = rx * nx + ry * ny + rz * nz
    dist = np.sqrt(rx * rx + ry * ry + rz * rz)
    return rx, ry, rz, d, dist, np.sqrt(max(dist * dist - d * d, 0.0))


@kernel
def _closest_on_triangle(px, py, pz, ax, ay, az, bx, by, bz, cx_, cy_, cz_):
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


@kernel(parallel=True)
def contact_forces(nodes, tools, tc, tables, dt, init, travel, tstep):
    """Normal and friction forces of all slave nodes (bundles physics.bundles Nodes, Tools,
    ToolContact, Tables; the penalties from the build's masses cmass); returns (friction and damping
    dissipation of the step, largest slave speed relative to a tool, entries skipped as too
    far to touch). travel: the search travel now (>= 0; < 0 evaluates every entry), tstep:
    the bound on the relative motion of the step, see "Far entries" above. cp_force (np,3)
    receives the force on each pair's tool, cp_acc (np,NACC) the pair sums (dissipation
    accumulates over the run). init: first evaluation (records ignored penetrations).
    The entries run in parallel in ranges (range_entry), each summing into its own buffers
    (cbuf, tacc, tsc: see RED_*); the slave nodes' buffers (cs_touch: the
    distinct slave nodes) are then added to fext in parallel, the pair sums in range order."""
    x, v, mass, fext = nodes.x, nodes.v, nodes.cmass, nodes.fext
    rig_x, rig_tri, rig_n, rig_ftool = tools.rig_x, tools.rig_tri, tools.rig_n, tools.rig_ftool
    rig_ref, rig_rot_curve = tools.rig_ref, tools.rig_rot_curve
    tool_u, tool_v, tool_w = tools.tool_u, tools.tool_v, tools.tool_w
    cs_node, cs_half, cs_area, cs_pair, cs_fib = tc.cs_node, tc.cs_half, tc.cs_area, tc.cs_pair, tc.cs_fib
    cp_tool, cp_fric, cp_force, cp_acc, cs_touch = tc.cp_tool, tc.cp_fric, tc.cp_force, tc.cp_acc, tc.cs_touch
    cp_code = tc.cp_code
    ct_cand, ct_ncand, ct_ft, ct_fn, ct_aux = tc.ct_cand, tc.ct_ncand, tc.ct_ft, tc.ct_fn, tc.ct_aux
    depth, cbuf, tacc, tsc = tc.contact_depth, tc.cbuf, tc.tacc, tc.tsc
    cx, cy, coff = tables.cx, tables.cy, tables.coff
    ns = cs_node.shape[0]
    nr = entry_ranges(cbuf.shape[0], ns)
    npair = cp_force.shape[0]
    clear_reductions(tacc, tsc, nr, npair)
    if nr == 1:
        _tool_range(1, ns, 0, x, v, mass, cs_node, cs_half, cs_area, cs_pair, cs_fib, cp_tool,
                    cp_fric, cp_code, rig_x, rig_tri, rig_n, rig_ftool, rig_ref, tool_u, tool_v, tool_w,
                    ct_cand, ct_ncand, ct_ft, ct_fn, ct_aux, dt, depth, init, cx, cy, coff, cbuf,
                    tacc, tsc, rig_rot_curve, travel, tstep)
    else:
        for t in prange(nr):
            _tool_range(nr, ns, t, x, v, mass, cs_node, cs_half,
                        cs_area, cs_pair, cs_fib, cp_tool, cp_fric, cp_code, rig_x, rig_tri, rig_n,
                        rig_ftool, rig_ref, tool_u, tool_v, tool_w, ct_cand, ct_ncand, ct_ft,
                        ct_fn, ct_aux, dt, depth, init, cx, cy, coff, cbuf, tacc, tsc, rig_rot_curve,
                        travel, tstep)
    add_node_buffers(cs_touch, cbuf, nr, fext)
    for p in range(npair):
        for d in range(3):
            cp_force[p, d] = 0.0
        cp_acc[p, ACC_FN] = 0.0
        for d in range(3):
            cp_acc[p, ACC_FT + d] = 0.0
            cp_acc[p, ACC_M + d] = 0.0
        for t in range(nr):
            for q in range(NACC):
                cp_acc[p, q] += tacc[t, p, q]
            for d in range(3):
                cp_force[p, d] += tacc[t, p, NACC + d]
    diss = 0.0
    vmax = 0.0
    nskip = 0.0
    for t in range(nr):
        diss += tsc[t, RED_DISS]
        vmax = max(vmax, tsc[t, RED_VMAX])
        nskip += tsc[t, RED_SKIP]
    return diss, vmax, nskip


@kernel
def _tool_range(nr, ns, t, x, v, mass, cs_node, cs_half, cs_area, cs_pair, cs_fib, cp_tool,
                cp_fric, cp_code, rig_x, rig_tri, rig_n, rig_ftool, rig_ref, tool_u, tool_v, tool_w, ct_cand,
                ct_ncand, ct_ft, ct_fn, ct_aux, dt, depth, init, cx, cy, coff, cbuf, tacc, tsc,
                rig_rot_curve, travel, tstep):
    """The contact entries of range t of nr (range_entry) of contact_forces, ns in all, their
    forces into the buffers of range t (the speed and energy sums into tsc[t] at the end)."""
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
            ax = rig_x[i1, 0]
            ay = rig_x[i1, 1]
            az = rig_x[i1, 2]
            bx = rig_x[i2, 0]
            by = rig_x[i2, 1]
            bz = rig_x[i2, 2]
            cx_ = rig_x[i3, 0]
            cy_ = rig_x[i3, 1]
            cz_ = rig_x[i3, 2]
            nx = rig_n[f, 0]
            ny = rig_n[f, 1]
            nz = rig_n[f, 2]
            qx, qy, qz = _closest_on_triangle(x[n, 0], x[n, 1], x[n, 2], ax, ay, az, bx, by, bz,
                                              cx_, cy_, cz_)
            rx, ry, rz, d, dist, lat = _offset_from(x[n, 0], x[n, 1], x[n, 2], qx, qy, qz,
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
                ct_aux[s, AUX_SKIP] = (_skip_until(travel, dpmin, h)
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
        # normal damping: a fraction of critical 2 sqrt(k m)
        fsp = penalty_spring(pen, k, KCAP * mass[n] / (dt * dt), cp_fric[pr, FR_PREF])
        fd = -2.0 * cp_fric[pr, FR_ZETA] * np.sqrt(k * mass[n]) * vn
        fn = max(fsp + fd, 0.0)
        dn = -(fn - fsp) * vn * dt if fn > 0.0 else 0.0
        ct_fn[s] = fn
        vtx = rvx - vn * bnx
        vty = rvy - vn * bny
        vtz = rvz - vn * bnz
        fx, fy, fz, dd = friction_update(cp_fric[pr], cp_code[pr], fn, cs_area[s], k, mass[n],
                                         ct_ft, s, cs_fib, bnx, bny, bnz, vtx, vty, vtz, dt, cx,
                                         cy, coff, 0.0)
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


@kernel
def _skip_until(travel, dmin, hsum):
    """The search travel up to which an entry whose nearest candidate lies dmin away cannot
    touch (touching needs a distance below hsum, 1 + 1e-6 for rounding): half of the clearance
    on top of the travel now (-1: evaluate it next step). Shared with contact_shell."""
    clear = dmin - hsum * (1.0 + 1e-6)
    if clear > 0.0:
        return travel + 0.5 * clear
    return -1.0


def friction_row(mu_along, mu_across=None, static_ratio=1.0, decay=0.0, penalty=0.1,
                 damping=0.2, *, tack=0.0, rebond=False, curve_velocity=-1, curve_pressure=-1,
                 curve_hersey=-1, viscosity=0.0, penetration_ref=0.0, self_contact=False,
                 ignore_initial=False, smooth_max=False, tack_shear=0.0) -> PairRow:
    """A pair's row (NFRIC,) (FR_* columns) and codes (NCODE,) int64 (PC_* columns).
    The row: mu along / across the fibres, static/dynamic ratio, its decay with slip rate
    [time/length], penalty factor alpha (k = alpha m / dt^2; with smooth_max times SMOOTH_K),
    normal damping (fraction of critical), tack separation stress (0: none), the viscosity of
    the Hersey number, reference penetration of the stiffening penalty (0: linear), the
    shear strength of a tack bond (0: a bond holds in the normal direction only).
    The codes: ids of the multiplier curves of slip speed / contact pressure / Hersey number
    (-1: none); rebond, self contact, ignore initial penetration, and (ply contact) the normal
    force of several penetrated facets as the smooth maximum (contact_shell "several
    facets") instead of the closest facet and the pocket walls."""
    row = np.zeros(NFRIC)
    row[FR_MUA] = mu_along
    row[FR_MUB] = mu_along if mu_across is None else mu_across
    row[FR_STATIC] = static_ratio
    row[FR_DECAY] = decay
    row[FR_ALPHA] = penalty * (SMOOTH_K if smooth_max else 1.0)
    row[FR_ZETA] = damping
    row[FR_TACK] = tack
    row[FR_ETA] = viscosity
    row[FR_PREF] = penetration_ref
    row[FR_TSHEAR] = tack_shear
    code = np.zeros(NCODE, np.int64)
    code[PC_CV] = curve_velocity
    code[PC_CP] = curve_pressure
    code[PC_CH] = curve_hersey
    code[PC_REBOND] = 1 if rebond else 0
    code[PC_SELF] = 1 if self_contact else 0
    code[PC_IGNORE] = 1 if ignore_initial else 0
    code[PC_SMOOTH] = 1 if smooth_max else 0
    return PairRow(row, code)
