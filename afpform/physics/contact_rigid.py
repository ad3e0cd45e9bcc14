"""Penalty contact of shell nodes against rigid triangulated tool surfaces, with friction.

Slave nodes (of deformable shell parts) against master facets of rigid tools
(triangles; the normal n = (x2 - x1) x (x3 - x1) points to the contact side).
Each tool translates as u(t) = scale * curve(t) per axis.

Per slave node s in contact with facet f (closest point c, distance along n
d = (x_s - c) . n), with the shell's half thickness h (the contact surface sits
at h below the mid-surface node):
  penetration p = h - d > 0 (and d > -depth, so nodes far behind a facet are ignored)
  normal force  f_n = max(k p - 2 zeta sqrt(k m_s) v_n, 0), k = alpha m_s / dt^2 (m_s the
                node's mass: the contact spring never shortens the stable step for
                alpha < 1; zeta damps the contact vibration)
  friction      elastic-slip Coulomb: trial f_t <- f_t - k v_t dt (v_t the tangential
                velocity relative to the tool); if |f_t| > mu f_n it slides at mu f_n.
  mu            mu(theta, v) = sqrt((mu_a cos theta)^2 + (mu_b sin theta)^2)
                * (1 + (s - 1) exp(-c |v_t|)): elliptic between along (mu_a) and across
                (mu_b) the slave's fibres (theta: angle of the slip direction to the
                fibre), static/dynamic ratio s decaying with slip rate c.
Forces on slaves are added to fext (so they count as external work of the deformable
body); the reaction on each tool is summed per pair.

Search: facets binned by centroid into a hashed uniform grid (cell >= largest facet +
2 margin), each slave node checks the 27 cells around it; candidates (up to KMAX per
node) are kept until the travel since the last search exceeds the margin. Cost O(n).

Arrays: rig_x0 (nm,3) tool nodes at t = 0; rig_tri (nf,3); rig_ftool (nf,) tool of
each facet; rig_curve, rig_scale (ntool,3); cs_node (ns,) slave nodes; cs_half (ns,);
cs_pair (ns,) pair index; cp_tool (np,); cp_fric (np,6): mu_a, mu_b, static ratio,
decay c, penalty alpha, normal damping ratio; state ct_ft (ns,3) tangential force, ct_fn (ns,) normal
force, ct_cand (ns,KMAX), ct_ncand (ns,), cs_fib (ns,3) fibre direction at the node.
"""

import numpy as np

from .curves import curve_slope, curve_value
from .jit import kernel

KMAX = 24
HASH_P1, HASH_P2, HASH_P3 = 73856093, 19349663, 83492791


@kernel
def tool_motion(rig_curve, rig_scale, cx, cy, coff, t, u, vel):
    """Translation u (ntool,3) and velocity vel (ntool,3) of every tool at time t."""
    for k in range(rig_curve.shape[0]):
        for d in range(3):
            c = rig_curve[k, d]
            if c < 0:
                u[k, d] = 0.0
                vel[k, d] = 0.0
            else:
                u[k, d] = rig_scale[k, d] * curve_value(cx, cy, coff, c, t)
                vel[k, d] = rig_scale[k, d] * curve_slope(cx, cy, coff, c, t)


@kernel
def _cell(p, h):
    return int(np.floor(p / h))


@kernel
def _hash(i, j, k, T):
    return ((i * HASH_P1) ^ (j * HASH_P2) ^ (k * HASH_P3)) & (T - 1)


@kernel
def friction_update(fric, fn, k, m, ft, s, fib, nx, ny, nz, vtx, vty, vtz, dt):
    """Elastic-slip Coulomb friction of one contact node (shared by both contact kinds).

    fric: pair row (mu_a, mu_b, static ratio, decay, alpha, zeta, ...); ft (ns,3) stored
    tangential spring force of node s (updated); fib (ns,3) fibre direction; n the unit
    normal, vt the tangential velocity relative to the master. Returns the applied
    tangential force (fx, fy, fz) and the energy dissipated in the step.
    """
    # previous tangential force, kept in the current tangent plane, plus the trial increment
    ftn = ft[s, 0] * nx + ft[s, 1] * ny + ft[s, 2] * nz
    fx = ft[s, 0] - ftn * nx - k * vtx * dt
    fy = ft[s, 1] - ftn * ny - k * vty * dt
    fz = ft[s, 2] - ftn * nz - k * vtz * dt
    fm = np.sqrt(fx * fx + fy * fy + fz * fz)
    vt = np.sqrt(vtx * vtx + vty * vty + vtz * vtz)
    # coefficient: elliptic in the force direction relative to the (projected) fibres
    mua = fric[0]
    mub = fric[1]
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
    mu *= 1.0 + (fric[2] - 1.0) * np.exp(-fric[3] * vt)
    lim = mu * max(fn, 0.0)
    # while sticking, the tangential spring is damped like the normal one
    cd = 2.0 * fric[5] * np.sqrt(k * m)
    hx = fx - cd * vtx
    hy = fy - cd * vty
    hz = fz - cd * vtz
    hm = np.sqrt(hx * hx + hy * hy + hz * hz)
    if hm > lim:
        scl = lim / hm if hm > 0.0 else 0.0
        ft[s, 0] = hx * scl
        ft[s, 1] = hy * scl
        ft[s, 2] = hz * scl
        return hx * scl, hy * scl, hz * scl, lim * vt * dt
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
def search(x, cs_node, cs_pair, cp_tool, rig_x0, rig_tri, rig_ftool, tool_u, cell_h, margin,
           grid_count, grid_start, grid_facets, facet_hash, ct_cand, ct_ncand):
    """Rebuild the candidate facets of every slave entry: facets of its pair's tool only
    (preallocated buffers only)."""
    nf = rig_tri.shape[0]
    T = grid_count.shape[0]
    for f in range(nf):
        tk = rig_ftool[f]
        cxf = 0.0
        cyf = 0.0
        czf = 0.0
        for a in range(3):
            cxf += rig_x0[rig_tri[f, a], 0] + tool_u[tk, 0]
            cyf += rig_x0[rig_tri[f, a], 1] + tool_u[tk, 1]
            czf += rig_x0[rig_tri[f, a], 2] + tool_u[tk, 2]
        facet_hash[f] = _hash(_cell(cxf / 3.0, cell_h), _cell(cyf / 3.0, cell_h),
                              _cell(czf / 3.0, cell_h), T)
    fill_grid(facet_hash, grid_count, grid_start, grid_facets)
    for s in range(cs_node.shape[0]):
        n = cs_node[s]
        i0 = _cell(x[n, 0], cell_h)
        j0 = _cell(x[n, 1], cell_h)
        k0 = _cell(x[n, 2], cell_h)
        nc = 0
        for di in range(-1, 2):
            for dj in range(-1, 2):
                for dk in range(-1, 2):
                    hsh = _hash(i0 + di, j0 + dj, k0 + dk, T)
                    for q in range(grid_start[hsh], grid_start[hsh + 1]):
                        f = grid_facets[q]
                        # bounding box of the facet, grown by the margin
                        tk = rig_ftool[f]
                        if tk != cp_tool[cs_pair[s]]:
                            continue
                        inside = True
                        for d in range(3):
                            lo = 1e300
                            hi = -1e300
                            for a in range(3):
                                c = rig_x0[rig_tri[f, a], d] + tool_u[tk, d]
                                lo = min(lo, c)
                                hi = max(hi, c)
                            if x[n, d] < lo - margin or x[n, d] > hi + margin:
                                inside = False
                        if not inside:
                            continue
                        dup = False
                        for r in range(nc):
                            if ct_cand[s, r] == f:
                                dup = True
                        if not dup and nc < ct_cand.shape[1]:
                            ct_cand[s, nc] = f
                            nc += 1
        ct_ncand[s] = nc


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


@kernel
def contact_forces(x, v, mass, cs_node, cs_half, cs_pair, cs_fib, cp_tool, cp_fric, rig_x0,
                   rig_tri, rig_ftool, tool_u, tool_v, ct_cand, ct_ncand, ct_ft, ct_fn, dt, depth,
                   fext, cp_force):
    """Normal and friction forces of all slave nodes; returns (friction dissipation of the
    step, largest slave speed relative to a tool). cp_force (np,3) receives the force on
    each pair's tool."""
    for p in range(cp_force.shape[0]):
        cp_force[p, 0] = 0.0
        cp_force[p, 1] = 0.0
        cp_force[p, 2] = 0.0
    diss = 0.0
    vmax = 0.0
    for s in range(cs_node.shape[0]):
        n = cs_node[s]
        h = cs_half[s]
        tk0 = cp_tool[cs_pair[s]]
        sp = np.sqrt((v[n, 0] - tool_v[tk0, 0]) ** 2 + (v[n, 1] - tool_v[tk0, 1]) ** 2
                     + (v[n, 2] - tool_v[tk0, 2]) ** 2)
        vmax = max(vmax, sp)
        best = -1
        bd = 0.0
        br = 1e300
        bnx = 0.0
        bny = 0.0
        bnz = 0.0
        for r in range(ct_ncand[s]):
            f = ct_cand[s, r]
            tk = rig_ftool[f]
            i1 = rig_tri[f, 0]
            i2 = rig_tri[f, 1]
            i3 = rig_tri[f, 2]
            ax = rig_x0[i1, 0] + tool_u[tk, 0]
            ay = rig_x0[i1, 1] + tool_u[tk, 1]
            az = rig_x0[i1, 2] + tool_u[tk, 2]
            bx = rig_x0[i2, 0] + tool_u[tk, 0]
            by = rig_x0[i2, 1] + tool_u[tk, 1]
            bz = rig_x0[i2, 2] + tool_u[tk, 2]
            cx_ = rig_x0[i3, 0] + tool_u[tk, 0]
            cy_ = rig_x0[i3, 1] + tool_u[tk, 1]
            cz_ = rig_x0[i3, 2] + tool_u[tk, 2]
            nx = (by - ay) * (cz_ - az) - (bz - az) * (cy_ - ay)
            ny = (bz - az) * (cx_ - ax) - (bx - ax) * (cz_ - az)
            nz = (bx - ax) * (cy_ - ay) - (by - ay) * (cx_ - ax)
            nn = np.sqrt(nx * nx + ny * ny + nz * nz)
            nx /= nn
            ny /= nn
            nz /= nn
            qx, qy, qz = _closest_on_triangle(x[n, 0], x[n, 1], x[n, 2], ax, ay, az, bx, by, bz,
                                              cx_, cy_, cz_)
            rx = x[n, 0] - qx
            ry = x[n, 1] - qy
            rz = x[n, 2] - qz
            d = rx * nx + ry * ny + rz * nz
            dist = np.sqrt(rx * rx + ry * ry + rz * rz)
            # in-plane offset from the facet (0 when the node projects inside it); up to h
            # is accepted so that nodes over convex edges between facets still touch
            lat = np.sqrt(max(dist * dist - d * d, 0.0))
            if d < h and d > -depth and lat <= h and dist < br:
                best = f
                bd = d
                br = dist
                bnx = nx
                bny = ny
                bnz = nz
        if best < 0:
            ct_fn[s] = 0.0
            ct_ft[s, 0] = 0.0
            ct_ft[s, 1] = 0.0
            ct_ft[s, 2] = 0.0
            continue
        pr = cs_pair[s]
        tk = rig_ftool[best]
        k = cp_fric[pr, 4] * mass[n] / (dt * dt)
        # relative velocity to the tool; normal damping: a fraction of critical 2 sqrt(k m)
        rvx = v[n, 0] - tool_v[tk, 0]
        rvy = v[n, 1] - tool_v[tk, 1]
        rvz = v[n, 2] - tool_v[tk, 2]
        vn = rvx * bnx + rvy * bny + rvz * bnz
        fd = -2.0 * cp_fric[pr, 5] * np.sqrt(k * mass[n]) * vn
        fn = max(k * (h - bd) + fd, 0.0)
        diss -= (fn - k * (h - bd)) * vn * dt if fn > 0.0 else 0.0
        ct_fn[s] = fn
        vtx = rvx - vn * bnx
        vty = rvy - vn * bny
        vtz = rvz - vn * bnz
        fx, fy, fz, dd = friction_update(cp_fric[pr], fn, k, mass[n], ct_ft, s, cs_fib, bnx, bny,
                                         bnz, vtx, vty, vtz, dt)
        diss += dd
        gx = fn * bnx + fx
        gy = fn * bny + fy
        gz = fn * bnz + fz
        fext[n, 0] += gx
        fext[n, 1] += gy
        fext[n, 2] += gz
        p_ = cs_pair[s]
        cp_force[p_, 0] -= gx
        cp_force[p_, 1] -= gy
        cp_force[p_, 2] -= gz
    return diss, vmax


def friction_row(mu_along, mu_across=None, static_ratio=1.0, decay=0.0, penalty=0.1,
                 damping=0.2):
    """cp_fric row (6,): mu along / across the fibres, static/dynamic ratio, its decay with
    slip rate [time/length], penalty factor alpha (k = alpha m / dt^2), normal damping
    (fraction of critical)."""
    return np.array([mu_along, mu_along if mu_across is None else mu_across, static_ratio, decay,
                     penalty, damping], dtype=float)
