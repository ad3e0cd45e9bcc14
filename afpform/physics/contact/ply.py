"""Penalty contact between deformable shells (ply on ply, self contact), with friction and tack.

One pass per ordered pair (slave nodes of part A against facets of part B; a
symmetric contact lists both orders). Facets are the triangles of the master
elements (quads split along d13), moving with their nodes. Both shells are
two-sided: the contact surfaces sit at the slave's and the master's half
thickness. The side is where the node is while it is not touching, and while it touches the
side its last push came from when the closest facet is turned by less than 60 degrees from that
push and that side gives a gap within half the thickness sum of the last step's (or the node
was pushed past the mid-surface), so a node can never be pulled through a ply. Otherwise the
node, less deep than the mid-surface, is on the side where it is: when the closest facet
changes to one turned by more (the other wall of a sharp crease or groove of a folded ply: at
90 degrees the push's sign is rounding, and a tack-bonded node in a 2 mm Double Sine fold was
put behind the facet and launched at 60 mm/ms), or to a facet of another layer of a folded
ply whose back the node touches (the push's side made the gap jump from -0.001 to -0.46 mm
in one step there). A node that goes round the ply's edge changes side.

  gap      g = |x_s - c| - (h_s + h_m) along (x_s - c) / |x_s - c| on the node's side (c the
           closest point: the contact surface is the offset of the master's mid-surface,
           rounded round its edges), g = side * (x_s - c) . n - (h_s + h_m) along side * n
           for a node behind the mid-surface (n the facet normal); a node that goes round the
           master's edge (more beside the facet than behind it) changes side
  normal   f_n = k (-g) - 2 zeta sqrt(k m_s) v_n, k = alpha m_s / dt^2; f_n >= 0 unless bonded
  tack     a node that touched is bonded: it resists opening with f_n down to -sigma_sep A_s
           (A_s the node's share of its shell area), then releases (or re-bonds on the next
           touch when rebond is set); the spring energy at release, k g_last g / 2 (g_last
           the gap of the last step it held at, g the breaking one), is the cohesive
           energy dissipated
  friction elastic-slip Coulomb as in contact.tool (elliptic along/across the slave's fibres,
           static ratio, multiplier curves), stiffening penalty and ignored initial
           penetrations as there
  pocket   a node pressed into its closest facet (g < 0) is also pushed by up to POCKET_WALLS
           other candidate facets it penetrates, the nearest first, whose push
           (x_s - c) / |x_s - c| is turned by more than 60 degrees from the closest facet's and
           from each other (the other walls of a groove, the other leg of a hairpin fold):
           the normal law along that push, no friction, no tack. With the closest facet
           alone, a node in a pocket got one wall per step, the wall changing from step to
           step, and jittered (16 mm/ms in the closing folds of the 2 mm Double Sine, where
           the contact's damping took out 2.4 J that the switching force put in)
  several  (normal: smooth_max, pair code PC_SMOOTH) a node pressed into more than one
           candidate facet, not behind the closest one's mid-surface, is pushed by all of
           them as the gradient of one potential W(P) of their smooth maximum penetration
           P = (sum p_i^Q)^(1/Q), Q = SMOOTH_Q (_smooth_max_push), instead of the closest facet
           and the pocket walls, whose angle thresholds make the force jump where the chosen
           facet changes (the closing pockets of the 2 mm Double Sine still pumped with them);
           friction at the closest facet with the sum of the normal forces; the pair's
           penalty factor is alpha SMOOTH_K (contact.pairs.friction_row)
  self     (a part against its own shells, folds) a facet counts only where the surfaces
           have come together: the current distance to it is below SELF_RATIO times the
           distance in the reference configuration (a flat or smoothly curved sheet never
           touches itself; the node's own facets are excluded by the search)
The force on the slave is balanced by forces on the facet's three nodes with the
barycentric weights of c, so momentum is conserved exactly.

  far entries  an entry that does not touch, is not bonded and whose nearest candidate lies
           D > R = (h_s + largest h_m of its candidates) from it is not evaluated again until
           the search travel (the bound on the relative motion of any two nodes since the
           last search, solver.kernels) has grown by half of D - R (D is 1-Lipschitz in the
           positions of the node and of the facet's nodes, and touching needs D < R). The
           forces are exactly those of evaluating every entry in every step (tests); only
           the gap of such an entry (AUX_GAP, the frames' contact gap) is the one of its last
           evaluation. The search resets it (its candidates change there).

Arrays: sh_node (ns,) slave nodes, sh_half (ns,) slave half thickness, sh_area (ns,),
sh_pair (ns,), sh_tri (nf,3) master facets (node ids), sh_fhalf (nf,) master half
thickness, sh_fpair (nf,) pair of each facet; pair rows sp_fric (np,NFRIC) and codes sp_code
(np,NCODE) as contact.tool's (FR_TACK the separation stress, 0: no tack; PC_REBOND 0/1).
State: st_ft (ns,3), st_fn (ns,), st_side (ns,) (+1/-1 of the last step), st_bond (ns,)
(1 bonded, -1 released for good), st_aux (ns,NAUX) as ct_aux, st_cand (ns,KMAX),
st_ncand (ns,); sp_acc (np,NACC) pair sums as cp_acc (no moment).
"""

import numpy as np
from numba import prange

from ..jit import kernel
from .geometry import barycentric, closest_on_facet, closest_on_triangle, offset_from, unit_normal
from .grid import gather_candidates, hash_facets
from .laws import KCAP, damping_rate, friction_update, normal_force, penalty_spring
from .pairs import (
    FR_ALPHA,
    FR_PREF,
    FR_TACK,
    FR_TSHEAR,
    FR_ZETA,
    PC_IGNORE,
    PC_REBOND,
    PC_SELF,
    PC_SMOOTH,
    SMOOTH_Q,
)
from .ranges import (
    ACC_DISS,
    ACC_FN,
    ACC_FT,
    AUX_GAP,
    AUX_N,
    AUX_P0,
    AUX_SKIP,
    AUX_SLIP,
    RED_COH,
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

SELF_RATIO = 0.5
# the closest facet turned by less than acos(SIDE_COS) = 60 deg from a touching node's last push
# keeps the side of that push (see 'side' in the module docstring)
SIDE_COS = 0.5
# at most this many walls of a pocket besides the closest facet push a node (see 'pocket')
POCKET_WALLS = 2
# the candidate loop looks for pocket walls only when two penetrated candidates push more than
# acos(POCKET_SCREEN_COS) = 30 deg apart from the first one (then any two are within 60 deg)
POCKET_SCREEN_COS = 0.8660254037844387


@kernel(parallel=True)
def shell_search(x, pc):
    """Candidate facets of each slave node (same pair, not containing the node), within twice
    the ply contact's margin (bundle physics.bundles PlyContact; the entries in parallel: each
    writes only its own candidate row); every entry is evaluated again at the next force call
    (st_aux[:, AUX_SKIP] = -1)."""
    sh_node, sh_pair, sh_tri, sh_fpair = pc.sh_node, pc.sh_pair, pc.sh_tri, pc.sh_fpair
    st_cand, st_ncand, st_aux = pc.st_cand, pc.st_ncand, pc.st_aux
    grid_start, grid_facets = pc.sgrid_start, pc.sgrid_facets
    cell_h = pc.shell_cell
    margin = 2.0 * pc.shell_margin
    big_h = hash_facets(x, sh_tri, sh_fpair, cell_h, margin, pc.sfacet_hash, pc.sgrid_count,
                        grid_start, grid_facets)
    for s in prange(sh_node.shape[0]):
        st_ncand[s] = gather_candidates(x, sh_node[s], sh_node[s], sh_pair[s], sh_fpair, x, sh_tri,
                                        cell_h, big_h, margin, grid_start, grid_facets, st_cand, s)
        st_aux[s, AUX_SKIP] = -1.0


@kernel(parallel=True)
def shell_contact_forces(nodes, pc, tables, dt, init, travel, tstep):
    """Contact forces between shells, added to fext on slaves and masters (bundles
    physics.bundles Nodes, PlyContact, Tables; the penalties from the build's masses cmass).

    travel: the search travel now (>= 0; < 0 evaluates every entry), tstep: the bound on the
    relative motion of the step (2 v_max dt), see "far entries" above.
    Returns (friction + damping dissipation, cohesive energy released, largest speed,
    entries skipped as too far to touch).
    The entries run in parallel in R ranges (R = cbuf.shape[0], blocks dealt in turn:
    contact.ranges.range_entry); range t adds its nodal forces into its own buffer cbuf[t] (R,n,3) and its
    pair sums into tacc[t] (R,npair,NACC), tsc[t] (R,NRED), so there are no races and the
    result does not depend on the scheduling; then the buffers of the nodes that can take a
    force (sh_touch: slave and master nodes) are added to fext in parallel and zeroed.
    """
    cbuf, tacc, tsc, sp_acc = pc.cbuf, pc.tacc, pc.tsc, pc.sp_acc
    ns = pc.sh_node.shape[0]
    nr = entry_ranges(cbuf.shape[0], ns)
    clear_reductions(tacc, tsc, nr, sp_acc.shape[0])
    # the range loop's arrays, in small tuples (a kernel that takes a whole bundle compiles
    # code for every one of its arrays)
    mesh = (nodes.x, nodes.x0, nodes.v, nodes.cmass)
    ent = (pc.sh_node, pc.sh_half, pc.sh_area, pc.sh_pair, pc.sh_fib, pc.sh_tri, pc.sh_fhalf,
           pc.sp_fric, pc.sp_code, pc.shell_depth)
    st = (pc.st_cand, pc.st_ncand, pc.st_side, pc.st_bond, pc.st_ft, pc.st_fn, pc.st_aux, cbuf,
          tacc, tsc)
    curves = (tables.cx, tables.cy, tables.coff)
    if nr == 1:
        _shell_range(1, ns, 0, mesh, ent, st, curves, dt, init, travel, tstep)
    else:
        for t in prange(nr):
            _shell_range(nr, ns, t, mesh, ent, st, curves, dt, init, travel, tstep)
    add_node_buffers(pc.sh_touch, cbuf, nr, nodes.fext)
    sum_pair_sums(tacc, nr, sp_acc)
    return sum_range_scalars(tsc, nr)


@kernel
def _shell_range(nr, ns, t, mesh, ent, st, curves, dt, init, travel, tstep):
    """The contact entries of range t of nr (contact.ranges.range_entry) of
    shell_contact_forces, ns in all, their forces into the buffers of range t (the speed and
    energy sums into tsc[t] at the end). mesh, ent, st, curves: the tuples of arrays that
    shell_contact_forces makes."""
    x, x0, v, mass = mesh
    sh_node, sh_half, sh_area, sh_pair, sh_fib, sh_tri, sh_fhalf, sp_fric, sp_code, depth = ent
    st_cand, st_ncand, st_side, st_bond, st_ft, st_fn, st_aux, cbuf, tacc, tsc = st
    geo = (sh_half, sh_fhalf, sh_tri, st_cand, st_ncand)
    vmax = 0.0
    diss = 0.0
    coh = 0.0
    nskip = 0
    for i in range(ns):
        s = range_entry(i, t, nr)
        if s >= ns:
            break
        n = sh_node[s]
        vmax = max(vmax, np.sqrt(v[n, 0] ** 2 + v[n, 1] ** 2 + v[n, 2] ** 2))
        if travel >= 0.0 and travel + tstep < st_aux[s, AUX_SKIP]:
            nskip += 1          # too far to touch (see "far entries"): its st_fn, st_ft are 0
            continue
        pr = sh_pair[s]
        selfc = sp_code[pr, PC_SELF] != 0
        best = -1
        bdist = 1e300
        bqx = 0.0
        bqy = 0.0
        bqz = 0.0
        dmin = np.inf            # the nearest candidate, any (before the self-contact filter)
        hfmax = 0.0              # the thickest candidate's half thickness
        npen = 0                 # candidates the node penetrates, the first one's push u0
        u0x = 0.0
        u0y = 0.0
        u0z = 0.0
        spread = False           # one of them pushes more than 30 deg away from u0
        nsev = 0                 # those that pass the self-contact filter
        ssum = 0.0
        for r in range(st_ncand[s]):
            f = st_cand[s, r]
            a = sh_tri[f, 0]
            b = sh_tri[f, 1]
            c = sh_tri[f, 2]
            qx, qy, qz = closest_on_triangle(x[n, 0], x[n, 1], x[n, 2], x[a, 0], x[a, 1], x[a, 2],
                                             x[b, 0], x[b, 1], x[b, 2], x[c, 0], x[c, 1], x[c, 2])
            rx = x[n, 0] - qx
            ry = x[n, 1] - qy
            rz = x[n, 2] - qz
            dist = np.sqrt(rx * rx + ry * ry + rz * rz)
            dmin = min(dmin, dist)
            hfmax = max(hfmax, sh_fhalf[f])
            pen = dist < sh_half[s] + sh_fhalf[f] and dist > 1e-9
            if pen:
                # penetrated candidates: do their pushes spread (see _pocket_walls)?
                if npen == 0:
                    u0x = rx / dist
                    u0y = ry / dist
                    u0z = rz / dist
                elif rx * u0x + ry * u0y + rz * u0z < POCKET_SCREEN_COS * dist:
                    spread = True
                npen += 1
            if selfc and (pen or dist < bdist) and not _came_together(x0, n, a, b, c, dist):
                continue         # self contact: a neighbour on the same sheet, not a fold
            if pen:
                nsev += 1        # and their smooth maximum's sum (see _smooth_max_push)
                pq = sh_half[s] + sh_fhalf[f] - dist
                pq *= pq
                pq *= pq
                ssum += pq * pq
            if dist < bdist:
                bdist = dist
                best = f
                bqx = qx
                bqy = qy
                bqz = qz
        if best < 0 or bdist > depth:
            if st_bond[s] == 1.0:
                st_bond[s] = 0.0
            st_fn[s] = 0.0
            st_ft[s, 0] = 0.0
            st_ft[s, 1] = 0.0
            st_ft[s, 2] = 0.0
            st_aux[s, AUX_GAP] = np.inf
            st_aux[s, AUX_P0] = 0.0
            if travel >= 0.0:
                st_aux[s, AUX_SKIP] = skip_until(travel, dmin, sh_half[s] + hfmax)
            continue
        f = best
        a = sh_tri[f, 0]
        b = sh_tri[f, 1]
        c = sh_tri[f, 2]
        nx, ny, nz = unit_normal(x, a, b, c)
        qx = bqx                  # the closest point, kept from the candidate loop
        qy = bqy
        qz = bqz
        rx, ry, rz, d, dist, lat = offset_from(x[n, 0], x[n, 1], x[n, 2], qx, qy, qz, nx, ny, nz)
        push = nx * st_aux[s, AUX_N] + ny * st_aux[s, AUX_N + 1] + nz * st_aux[s, AUX_N + 2]
        hs = sh_half[s] + sh_fhalf[f]
        gprev = st_aux[s, AUX_GAP]
        if (st_fn[s] != 0.0 or st_bond[s] == 1.0) and (
                gprev < -hs or (push >= SIDE_COS and (d >= 0.0 or d - hs >= gprev - 0.5 * hs))):
            # in contact last step (AUX_N and AUX_GAP still hold its push and gap), and either
            # past the mid-surface, or the facet is turned by less than acos(SIDE_COS) from
            # the push and the push's side gives a gap within hs/2 of the last one: the side
            # its push came from, so a node pushed past the mid-surface is never pulled through
            sd = 1.0 if push >= 0.0 else -1.0
        elif st_fn[s] != 0.0 or st_bond[s] == 1.0:
            # in contact, but the closest facet is turned by more than that (the other wall
            # of a sharp crease or groove: at 90 deg the push's sign is rounding, beyond it
            # names the wrong side), or the push's side would put the node deeper by more
            # than hs/2 in one step (a facet of another layer of a folded ply, whose back the
            # node touches): a node less deep than the mid-surface is where it is
            sd = 1.0 if d >= 0.0 else -1.0
        else:
            # not touching: it is on the side where it is (a step moves it far less than
            # the thickness, so a node that comes into contact has not passed through)
            sd = 1.0 if d >= 0.0 else -1.0
        if d * sd < 0.0 and lat > -d * sd:
            # across the mid-plane but beside the facet more than behind it: the node has
            # gone round the master's edge, which is allowed (only passing through is not)
            sd = -sd
        st_side[s] = sd
        hsum = sh_half[s] + sh_fhalf[f]
        if d * sd >= 0.0 and lat > 1e-6 * hsum:
            # distance to the mid-surface: the offset faces, rounded (radius hsum) round the
            # master's edges, so a node beside an edge is pushed away from the edge, never
            # along the facet normal by the full thickness (which launched it)
            nx = rx / dist
            ny = ry / dist
            nz = rz / dist
            gap = dist - hsum
        else:
            # over the facet (the same as the distance), or behind the mid-surface (passing
            # through): along the facet normal
            nx *= sd
            ny *= sd
            nz *= sd
            gap = d * sd - hsum
        st_aux[s, AUX_GAP] = gap
        st_aux[s, AUX_N] = nx
        st_aux[s, AUX_N + 1] = ny
        st_aux[s, AUX_N + 2] = nz
        if sp_code[pr, PC_IGNORE] != 0:
            if init:
                st_aux[s, AUX_P0] = max(-gap, 0.0)
            elif -gap < st_aux[s, AUX_P0]:
                st_aux[s, AUX_P0] = max(-gap, 0.0)
            gap += st_aux[s, AUX_P0]
        wa, wb, wc = barycentric(x, a, b, c, qx, qy, qz)
        sigma = sp_fric[pr, FR_TACK]
        if gap >= 0.0 and not (st_bond[s] == 1.0 and sigma > 0.0):
            st_fn[s] = 0.0
            st_ft[s, 0] = 0.0
            st_ft[s, 1] = 0.0
            st_ft[s, 2] = 0.0
            if travel >= 0.0 and st_bond[s] != 1.0 and sp_code[pr, PC_IGNORE] == 0:
                st_aux[s, AUX_SKIP] = skip_until(travel, dmin, sh_half[s] + hfmax)
            continue
        k = sp_fric[pr, FR_ALPHA] * mass[n] / (dt * dt)
        kcap = KCAP * mass[n] / (dt * dt)
        # velocity of the slave relative to the facet point
        rvx = v[n, 0] - (wa * v[a, 0] + wb * v[b, 0] + wc * v[c, 0])
        rvy = v[n, 1] - (wa * v[a, 1] + wb * v[b, 1] + wc * v[c, 1])
        rvz = v[n, 2] - (wa * v[a, 2] + wb * v[b, 2] + wc * v[c, 2])
        vn = rvx * nx + rvy * ny + rvz * nz
        if gap < 0.0 and sigma > 0.0 and st_bond[s] == 0.0:
            st_bond[s] = 1.0
        several = (sp_code[pr, PC_SMOOTH] != 0 and nsev > 1 and gap < 0.0 and d * sd >= 0.0
                   and sp_code[pr, PC_IGNORE] == 0)
        if several:
            # pressed into more than one candidate, none passed: the normal force of all of
            # them, the gradient of one potential (see "several facets"), scattered there
            fn, dn = _smooth_max_push(n, s, f, ssum, selfc, mesh, geo,
                                      (k, kcap, sp_fric[pr, FR_PREF], sp_fric[pr, FR_ZETA], dt),
                                      cbuf, t)
        else:
            fspring, fdamp = normal_force(-gap, vn, k, kcap, sp_fric[pr, FR_PREF],
                                          sp_fric[pr, FR_ZETA], mass[n])
            fn = fspring + fdamp
            if fn < 0.0:
                if st_bond[s] == 1.0:
                    lim = sigma * sh_area[s]
                    if -fn > lim:
                        # the bond breaks, releasing its spring energy as the run's work
                        # accounting stored it (force of step n times the centred
                        # displacement): 1/2 k g_last g, g_last the gap of the last step it
                        # held at (1/2 k g^2 would also count the step's overshoot past the
                        # strength gap, large when a bond is pulled past it in one step)
                        glast = gprev
                        if sp_code[pr, PC_IGNORE] != 0:
                            glast += st_aux[s, AUX_P0]
                        coh += 0.5 * k * gap * min(max(glast, 0.0), gap)
                        st_bond[s] = 0.0 if sp_code[pr, PC_REBOND] != 0 else -1.0
                        fn = 0.0
                else:
                    fn = 0.0
            dn = -fdamp * vn * dt if fn != 0.0 else 0.0
        st_fn[s] = fn
        # friction (only in compression)
        vtx = rvx - vn * nx
        vty = rvy - vn * ny
        vtz = rvz - vn * nz
        # a bond holds in shear too, up to its shear strength (FR_TSHEAR; 0: normal only)
        hold = sp_fric[pr, FR_TSHEAR] * sh_area[s] if st_bond[s] == 1.0 else 0.0
        fx, fy, fz, dd = friction_update(sp_fric[pr], sp_code[pr], fn, sh_area[s], k, mass[n],
                                         st_ft, s, sh_fib, (nx, ny, nz), (vtx, vty, vtz), dt,
                                         curves, hold)
        if fn > 0.0:
            st_aux[s, AUX_SLIP] += np.sqrt(vtx * vtx + vty * vty + vtz * vtz) * dt
        fb = 0.0 if several else fn         # (the normal forces of several are scattered)
        gx = fb * nx + fx
        gy = fb * ny + fy
        gz = fb * nz + fz
        tacc[t, pr, ACC_FN] += fn
        tacc[t, pr, ACC_FT] += fx
        tacc[t, pr, ACC_FT + 1] += fy
        tacc[t, pr, ACC_FT + 2] += fz
        tacc[t, pr, ACC_DISS] += dn + dd
        diss += dn + dd
        _scatter_to_facet(cbuf, t, n, a, b, c, wa, wb, wc, gx, gy, gz)
        if gap < 0.0 and sp_code[pr, PC_IGNORE] == 0 and (
                d * sd < 0.0 or (spread and sp_code[pr, PC_SMOOTH] == 0)):
            # a node pressed into the closest facet: the other walls of its pocket too (when
            # all penetrated candidates push within 30 deg of u0, any two within 60 deg, and
            # the push, one of them unless the node is behind the mid-surface, has no other
            # wall: the search is skipped, the forces are the same); with the smooth maximum
            # only for a node pushed behind the mid-surface
            fw, dw = _pocket_walls(n, s, f, (nx, ny, nz), selfc, mesh, geo,
                                   (k, kcap, sp_fric[pr, FR_PREF], sp_fric[pr, FR_ZETA], dt),
                                   cbuf, t)
            tacc[t, pr, ACC_FN] += fw
            tacc[t, pr, ACC_DISS] += dw
            diss += dw
    tsc[t, RED_VMAX] = vmax
    tsc[t, RED_DISS] = diss
    tsc[t, RED_COH] = coh
    tsc[t, RED_SKIP] = nskip


@kernel
def _came_together(x0, n, a, b, c, dist):
    """Self contact: is node n, at distance dist (mm) from the facet of nodes a, b, c now, a
    fold's partner of it (closer than SELF_RATIO times its distance in the reference
    configuration x0 (N,3)), not just a neighbour on the same sheet?"""
    px, py, pz = closest_on_facet(x0, n, a, b, c)
    dref = np.sqrt((x0[n, 0] - px) ** 2 + (x0[n, 1] - py) ** 2 + (x0[n, 2] - pz) ** 2)
    return dist < SELF_RATIO * dref


@kernel
def _scatter_to_facet(cbuf, t, n, a, b, c, wa, wb, wc, gx, gy, gz):
    """Add the contact force g (kN) on node n into range t's buffer cbuf (R,N,3), and its
    reaction on the facet's nodes a, b, c by their barycentric weights."""
    cbuf[t, n, 0] += gx
    cbuf[t, n, 1] += gy
    cbuf[t, n, 2] += gz
    cbuf[t, a, 0] -= wa * gx
    cbuf[t, a, 1] -= wa * gy
    cbuf[t, a, 2] -= wa * gz
    cbuf[t, b, 0] -= wb * gx
    cbuf[t, b, 1] -= wb * gy
    cbuf[t, b, 2] -= wb * gz
    cbuf[t, c, 0] -= wc * gx
    cbuf[t, c, 1] -= wc * gy
    cbuf[t, c, 2] -= wc * gz


@kernel
def _smooth_max_push(n, s, best, ssum, selfc, mesh, geo, law, cbuf, t):
    """The normal force of node n (entry s) pressed into several candidate facets (distance
    d_i below the thickness sum h_i, the self filter passed; best the closest): the gradient
    of the potential W(P), W' = penalty_spring, of their smooth maximum penetration
    P = (sum p_i^Q)^(1/Q), p_i = h_i - d_i (mm). Facet i pushes the node along
    u_i = (x_n - c_i) / d_i (c_i its closest point) with
        f_i = W'(P) w_i - 2 zeta sqrt(k m_n) w_i v_i,   w_i = dP/dp_i = (p_i / P)^(Q-1)
    (v_i the node's speed along u_i relative to c_i; compression only), balanced on the
    facet's nodes by the barycentric weights of c_i (the exact gradient: d_i is the distance
    to the closest point). ssum: sum p_i^Q (from the candidate loop); mesh = (x, x0, v, mass),
    geo = (sh_half, sh_fhalf, sh_tri, st_cand, st_ncand), law = (k, kcap, pref, zeta, dt) of
    contact.laws. Returns (sum of the f_i (kN), energy their damping dissipated in the step
    (J)); the forces go into cbuf[t]."""
    x, x0, v, mass = mesh
    sh_half, sh_fhalf, sh_tri, st_cand, st_ncand = geo
    k, kcap, pref, zeta, dt = law
    pmax = ssum ** (1.0 / SMOOTH_Q)
    fs = penalty_spring(pmax, k, kcap, pref)
    c = damping_rate(zeta, k, mass[n])
    ftot = 0.0
    diss = 0.0
    for r in range(st_ncand[s]):
        p, f, qx, qy, qz = _penetration(n, s, r, best, x, x0, sh_half, sh_fhalf, sh_tri, st_cand,
                                        selfc)
        if p <= 0.0:
            continue
        q = p / pmax
        q2 = q * q
        w = q2 * q2 * q2 * q
        a = sh_tri[f, 0]
        b = sh_tri[f, 1]
        cc = sh_tri[f, 2]
        dist = sh_half[s] + sh_fhalf[f] - p
        ux = (x[n, 0] - qx) / dist
        uy = (x[n, 1] - qy) / dist
        uz = (x[n, 2] - qz) / dist
        wa, wb, wc = barycentric(x, a, b, cc, qx, qy, qz)
        vn = ((v[n, 0] - (wa * v[a, 0] + wb * v[b, 0] + wc * v[cc, 0])) * ux
              + (v[n, 1] - (wa * v[a, 1] + wb * v[b, 1] + wc * v[cc, 1])) * uy
              + (v[n, 2] - (wa * v[a, 2] + wb * v[b, 2] + wc * v[cc, 2])) * uz)
        fdamp = -c * w * vn
        fn = fs * w + fdamp
        if fn <= 0.0:
            continue
        diss -= fdamp * vn * dt
        ftot += fn
        _scatter_to_facet(cbuf, t, n, a, b, cc, wa, wb, wc, fn * ux, fn * uy, fn * uz)
    return ftot, diss


@kernel
def _penetration(n, s, r, best, x, x0, sh_half, sh_fhalf, sh_tri, st_cand, selfc):
    """Penetration p (mm; <= 0: none or filtered out) of node n (entry s) into its candidate r:
    the thickness sum less the distance to the facet's closest point, for a distance above
    1e-9 mm and (self contact) a facet the node came together with (best, the closest facet,
    passed). Returns (p, the facet, the closest point)."""
    f = st_cand[s, r]
    a = sh_tri[f, 0]
    b = sh_tri[f, 1]
    c = sh_tri[f, 2]
    qx, qy, qz = closest_on_triangle(x[n, 0], x[n, 1], x[n, 2], x[a, 0], x[a, 1], x[a, 2],
                                     x[b, 0], x[b, 1], x[b, 2], x[c, 0], x[c, 1], x[c, 2])
    dist = np.sqrt((x[n, 0] - qx) ** 2 + (x[n, 1] - qy) ** 2 + (x[n, 2] - qz) ** 2)
    p = sh_half[s] + sh_fhalf[f] - dist
    if dist <= 1e-9 or (selfc and f != best and p > 0.0
                        and not _came_together(x0, n, a, b, c, dist)):
        p = 0.0
    return p, f, qx, qy, qz


@kernel
def _pocket_walls(n, s, best, push, selfc, mesh, geo, law, cbuf, t):
    """The other walls of a pocket that node n (entry s) is pressed into, besides its closest
    facet best, whose push is the unit vector push = p1: up to POCKET_WALLS candidate
    facets, the nearest first, that the node penetrates (distance below the thickness sum)
    and that push it along a direction turned by more than acos(SIDE_COS) from p1 and from
    each other (so another facet of the same wall, or the two facets at a convex crease,
    never counts twice). Each pushes along (x_n - c) / |x_n - c| with the normal law (spring
    and damping, compression only), balanced on its three nodes into cbuf[t]; no friction,
    no tack. mesh, geo, law as _smooth_max_push's. Returns (sum of their normal forces,
    energy their damping dissipated in the step)."""
    x, x0, v, mass = mesh
    sh_half, sh_fhalf, sh_tri, st_cand, st_ncand = geo
    p1x, p1y, p1z = push
    k, kcap, pref, zeta, dt = law
    ftot = 0.0
    diss = 0.0
    w1x = 0.0
    w1y = 0.0
    w1z = 0.0
    for wall in range(POCKET_WALLS):
        bw = -1
        bd = 1e300
        cqx = 0.0
        cqy = 0.0
        cqz = 0.0
        for r in range(st_ncand[s]):
            f = st_cand[s, r]
            if f == best:
                continue
            a = sh_tri[f, 0]
            b = sh_tri[f, 1]
            c = sh_tri[f, 2]
            qx, qy, qz = closest_on_triangle(x[n, 0], x[n, 1], x[n, 2], x[a, 0], x[a, 1], x[a, 2],
                                             x[b, 0], x[b, 1], x[b, 2], x[c, 0], x[c, 1], x[c, 2])
            rx = x[n, 0] - qx
            ry = x[n, 1] - qy
            rz = x[n, 2] - qz
            dist = np.sqrt(rx * rx + ry * ry + rz * rz)
            if dist >= sh_half[s] + sh_fhalf[f] or dist >= bd or dist < 1e-9:
                continue
            if (rx * p1x + ry * p1y + rz * p1z) >= SIDE_COS * dist:
                continue                  # the closest facet's own wall
            if wall > 0 and (rx * w1x + ry * w1y + rz * w1z) >= SIDE_COS * dist:
                continue                  # the wall already taken
            if selfc and not _came_together(x0, n, a, b, c, dist):
                continue
            bw = f
            bd = dist
            cqx = qx
            cqy = qy
            cqz = qz
        if bw < 0:
            break
        a = sh_tri[bw, 0]
        b = sh_tri[bw, 1]
        c = sh_tri[bw, 2]
        ux = (x[n, 0] - cqx) / bd
        uy = (x[n, 1] - cqy) / bd
        uz = (x[n, 2] - cqz) / bd
        w1x = ux
        w1y = uy
        w1z = uz
        wa, wb, wc = barycentric(x, a, b, c, cqx, cqy, cqz)
        vn = ((v[n, 0] - (wa * v[a, 0] + wb * v[b, 0] + wc * v[c, 0])) * ux
              + (v[n, 1] - (wa * v[a, 1] + wb * v[b, 1] + wc * v[c, 1])) * uy
              + (v[n, 2] - (wa * v[a, 2] + wb * v[b, 2] + wc * v[c, 2])) * uz)
        fspring, fdamp = normal_force(sh_half[s] + sh_fhalf[bw] - bd, vn, k, kcap, pref, zeta,
                                      mass[n])
        fn = fspring + fdamp
        if fn <= 0.0:
            continue
        diss -= fdamp * vn * dt
        ftot += fn
        gx = fn * ux
        gy = fn * uy
        gz = fn * uz
        _scatter_to_facet(cbuf, t, n, a, b, c, wa, wb, wc, gx, gy, gz)
    return ftot, diss
