"""The explicit central-difference loop, entirely in numba.

Time levels: positions x^n and forces at t^n, velocities at half steps.
  v^{n+1/2} = [(1 - q dta/2) v^{n-1/2} + dta (f_ext - f_int)/m] / (1 + q dta/2),  dta = (dt^{n-1/2} + dt^{n+1/2})/2
  x^{n+1}   = x^n + dt^{n+1/2} v^{n+1/2}
(mass-proportional damping f = -m q v taken semi-implicitly; rotations alike with
the nodal rotational inertia). Work terms use the trapezoid rule over the step,
f^n . (dt^{n-1/2} v^{n-1/2} + dt^{n+1/2} v^{n+1/2}) / 2, and the kinetic energy at
t^n is m v^{n-1/2} . v^{n+1/2} / 2, which makes the balance second-order accurate.

Scalars live in ``sc`` (float64 array, SC_* slots) so ``advance`` can stop and
resume without Python holding any state.
"""

import numpy as np
from numba import prange

from ..physics.contact_rigid import (
    ACC_M,
    apply_ties,
    contact_forces,
    facet_normals,
    place_tools,
    search,
    tool_motion,
)
from ..physics.contact_shell import shell_contact_forces, shell_search
from ..physics.curves import curve_value
from ..physics.fluid_cell import FS_OMEGA2, apply_cell_pressure, update_cells
from ..physics.jit import kernel
from ..physics.loads import apply_constraints, apply_point_loads, apply_pressure, damping_per_node
from ..physics.mass_scaling import add_element_mass, follow_area
from ..physics.materials.slots import CWOUT, TEXP
from ..physics.nonlocal_shear import average_shear
from ..physics.selective_mass import selective_mass_update
from ..physics.shell_bt import REF_T0, area_ratio, shell_forces
from .clock import cycles

(SC_T, SC_DTP, SC_WINT, SC_WEXT, SC_WDAMP, SC_EHG, SC_KE, SC_STEP, SC_DT0, SC_DTMIN, SC_WREAC, SC_E0,
 SC_DTS, SC_WFRIC, SC_TRAVEL, SC_WGROSS, SC_STRAVEL, SC_WCOH, SC_NSEARCH, SC_NSSEARCH,
 SC_VMAX) = range(21)
# SC_NSEARCH / SC_NSSEARCH: how many tool / shell contact searches ran (diagnostics);
# SC_VMAX: the largest node speed at the last update
# phase timers: cycles spent in each phase of the steps (SC_CLK + PH_*), and in whole steps
SC_CLK = 21
PH_ELEMENTS, PH_TOOL_SEARCH, PH_TOOL_CONTACT, PH_PLY_SEARCH, PH_PLY_CONTACT, PH_NODES = range(6)
PHASES = ("elements", "tool_search", "tool_contact", "ply_search", "ply_contact", "nodes")
SC_CLK_STEP = SC_CLK + len(PHASES)
# kinetic energy taken out by mass added during the run (physics.mass_scaling)
SC_WMS = SC_CLK_STEP + 1
# SC_FULL_CONTACT: 1 evaluates every contact entry in every step (0, the default: entries
# too far to touch wait, physics.contact_shell "far entries", physics.contact_rigid "Far
# entries"; tests compare the two);
# SC_NSKIP / SC_NTSKIP: ply- / tool-contact entry evaluations skipped so far (diagnostics)
SC_FULL_CONTACT = SC_WMS + 1
SC_NSKIP = SC_WMS + 2
# selective mass scaling (physics.selective_mass): conjugate-gradient iterations in all, and
# the most in one step
SC_SMS_IT = SC_WMS + 3
SC_SMS_MAX = SC_WMS + 4
SC_SMS_CLK = SC_WMS + 5          # cycles of the solve (part of the 'nodes' phase)
SC_NTSKIP = SC_WMS + 6
# work of the rigid tools on the model (contact forces and moments on the tools times the
# tools' velocities, with the sign of the work done on the model; friction included), and of
# gravity on the nodes (part of SC_WEXT): with no other loads or reactions that do work,
# SC_WTOOL + SC_WGRAV = SC_WEXT + SC_WFRIC + SC_WCOH + the penalty energy stored in the
# contacts (Integrator.energies, "supplied")
SC_WTOOL = SC_WMS + 7
SC_WGRAV = SC_WMS + 8

# the step may fall at once but grow by at most this fraction per step: a step that
# follows the oscillating size of a distorting element pumps energy into the modes
# near the stability limit (seen in a ply localising under transverse tension)
DT_GROWTH = 1e-4
NSC = 38
# the non-local shear angle is averaged every NL_EVERY steps: on the 2 mm quarter hemisphere
# (34 neighbours an element) an average costs 1.3 ms on one thread, a quarter of the element
# pass; the angles move by about 1e-5 rad a step, so 8 steps lag it by about 1e-4 rad
NL_EVERY = 8

ST_TARGET, ST_MAXSTEPS, ST_NAN, ST_INVERTED, ST_COLLAPSE, ST_SOLVE = 0, 1, 2, 3, 4, 5


@kernel
def _gather_node(node_ptr, node_elem, node_slot, fe, fint, n):
    """fint[n] = the sum of node n's element forces fe[e, slot] (node->element CSR)."""
    f0 = 0.0
    f1 = 0.0
    f2 = 0.0
    f3 = 0.0
    f4 = 0.0
    f5 = 0.0
    for k in range(node_ptr[n], node_ptr[n + 1]):
        e = node_elem[k]
        a = node_slot[k]
        f0 += fe[e, a, 0]
        f1 += fe[e, a, 1]
        f2 += fe[e, a, 2]
        f3 += fe[e, a, 3]
        f4 += fe[e, a, 4]
        f5 += fe[e, a, 5]
    fint[n, 0] = f0
    fint[n, 1] = f1
    fint[n, 2] = f2
    fint[n, 3] = f3
    fint[n, 4] = f4
    fint[n, 5] = f5


@kernel
def tool_power(cp_tool, cp_force, cp_acc, tool_v, tool_w):
    """Power of the rigid tools on the model at t^n (kN mm/ms): minus the sum over the tool
    pairs of the force on the tool (cp_force (np,3)) times its velocity (tool_v (ntool,3))
    and the moment about its reference point (cp_acc[:, ACC_M:ACC_M+3]) times its angular
    velocity (tool_w (ntool,3))."""
    p = 0.0
    for q in range(cp_tool.shape[0]):
        k = cp_tool[q]
        for d in range(3):
            p -= cp_force[q, d] * tool_v[k, d] + cp_acc[q, ACC_M + d] * tool_w[k, d]
    return p


@kernel(parallel=True)
def gather_and_update_velocity(node_ptr, node_elem, node_slot, fe, fext, mass, mphys, inertia,
                               grav, gs, qnode, dt, dt_prev, v, w, vold, wold, fint, gathered):
    """Sum element forces onto nodes (race-free gather over the node->element CSR; skipped
    when gathered: the elements added them to fint themselves), then the damped velocity
    update. fint (n,6) keeps the internal force for the work terms."""
    nn = mass.shape[0]
    dta = 0.5 * (dt + dt_prev)
    for n in prange(nn):
        if not gathered:
            _gather_node(node_ptr, node_elem, node_slot, fe, fint, n)
        hq = 0.5 * qnode[n, 0] * dta
        den = 1.0 / (1.0 + hq)
        m = mass[n]
        if m > 0.0:
            gm = mphys[n] * gs
            im = dta / m
            for d in range(3):
                vo = v[n, d]
                vold[n, d] = vo
                v[n, d] = ((1.0 - hq) * vo + im * (fext[n, d] + gm * grav[d] - fint[n, d])) * den
        ii = inertia[n]
        if ii > 0.0:
            hq = 0.5 * qnode[n, 1] * dta
            den = 1.0 / (1.0 + hq)
            im = dta / ii
            for d in range(3):
                wo = w[n, d]
                wold[n, d] = wo
                w[n, d] = ((1.0 - hq) * wo + im * (fext[n, 3 + d] - fint[n, 3 + d])) * den


@kernel(parallel=True)
def update_positions_and_work(mass, mphys, inertia, grav, gs, qnode, dt, dt_prev, v, w, vold,
                              wold, fint, fext, x, rot):
    """x += dt v, rot += dt w; returns (dW_int, dW_ext, dW_damp, KE, number of non-finite
    values, sum over nodes of |external work| of the step (the scale of the energy balance),
    largest node speed, gravity's work of the step (part of dW_ext))."""
    nn = mass.shape[0]
    gross = 0.0
    v2max = 0.0
    dwi = 0.0
    dwe = 0.0
    dwd = 0.0
    dwg = 0.0
    ke = 0.0
    nbad = 0
    for n in prange(nn):
        m = mass[n]
        ii = inertia[n]
        q = qnode[n, 0]
        qr = qnode[n, 1]
        gm = mphys[n] * gs
        wi = 0.0
        we = 0.0
        wd = 0.0
        wg = 0.0
        kn = 0.0
        bad = 0
        for d in range(3):
            vn = v[n, d]
            vo = vold[n, d]
            dx = 0.5 * (dt_prev * vo + dt * vn)
            x[n, d] += dt * vn
            wi += fint[n, d] * dx
            wg += gm * grav[d] * dx
            we += (fext[n, d] + gm * grav[d]) * dx
            wd += m * q * 0.5 * (vo + vn) * dx
            kn += 0.5 * m * vo * vn
            wn = w[n, d]
            wo = wold[n, d]
            dr = 0.5 * (dt_prev * wo + dt * wn)
            rot[n, d] += dt * wn
            wi += fint[n, 3 + d] * dr
            we += fext[n, 3 + d] * dr
            wd += ii * qr * 0.5 * (wo + wn) * dr
            kn += 0.5 * ii * wo * wn
            if not (np.isfinite(vn) and np.isfinite(wn)):
                bad = 1
        dwi += wi
        dwe += we
        dwg += wg
        gross += abs(we)
        dwd += wd
        ke += kn
        nbad += bad
        v2max = max(v2max, v[n, 0] * v[n, 0] + v[n, 1] * v[n, 1] + v[n, 2] * v[n, 2])
    return dwi, dwe, dwd, ke, nbad, gross, np.sqrt(v2max), dwg


@kernel
def free_tools(rig_free, rig_mass, cp_tool, cp_force, grav, gs, dt, dt_prev, free_u, free_v,
               cx, cy, coff, t, rig_curve, rig_scale):
    """Central-difference update of the free axes of rigid tools: m a = contact forces of this
    step (cp_force at t^n, summed over the tool's pairs) + m g (the shells' gravity curve)
    - m q(t) v^{n-1/2} + F (rig_free (ntool,8): flags of ux, uy, uz, damping rate q, its
    curve, the constant force F (3), rigid.force).
    A free axis with a curve (rig_curve >= 0: its carrier, rigid.carrier) cannot get ahead
    of u_c = rig_scale curve(t) in the direction of the scale's sign: an update that would
    is put back onto the carrier, u^{n+1} = u_c(t^{n+1}), v^{n+1/2} = (u^{n+1} - u^n) / dt (the
    tool rides on it; the carrier's force is what that takes).
    free_u, free_v (ntool,3) hold u^{n+1} and v^{n+1/2}; the loop copies them into the tool
    motion at the start of the next step."""
    dta = 0.5 * (dt + dt_prev)
    for k in range(rig_free.shape[0]):
        q = rig_free[k, 3]
        if q > 0.0:
            q *= curve_value(cx, cy, coff, int(rig_free[k, 4]), t)
        for d in range(3):
            if rig_free[k, d] == 0.0:
                continue
            f = rig_mass[k] * (gs * grav[d] - q * free_v[k, d]) + rig_free[k, 5 + d]
            for p in range(cp_tool.shape[0]):
                if cp_tool[p] == k:
                    f += cp_force[p, d]
            u0 = free_u[k, d]
            free_v[k, d] += dta * f / rig_mass[k]
            free_u[k, d] += dt * free_v[k, d]
            c = rig_curve[k, d]
            if c >= 0:
                uc = rig_scale[k, d] * curve_value(cx, cy, coff, c, t + dt)
                if (free_u[k, d] - uc) * rig_scale[k, d] > 0.0:
                    free_u[k, d] = uc
                    free_v[k, d] = (uc - u0) / dt


@kernel
def position_tools(rig_x0, rig_vtool, rig_ref, rig_rot, rig_curve, rig_scale, rig_free,
                   tool_free_u, tool_free_v, cx, cy, coff, t, tool_u, tool_v, tool_th, tool_w,
                   rig_x, place, rig_tri, rig_ftool, rig_n):
    """Tool motion at t (prescribed axes from their curves, free axes from the integrated
    state); place: also move the tool vertices rig_x there (and turn the facet normals
    rig_n of the tools that rotate)."""
    tool_motion(rig_curve, rig_scale, rig_rot, cx, cy, coff, t, tool_u, tool_v, tool_th, tool_w)
    for k in range(rig_free.shape[0]):
        for d in range(3):
            if rig_free[k, d] != 0.0:
                tool_u[k, d] = tool_free_u[k, d]
                tool_v[k, d] = tool_free_v[k, d]
    if place:
        place_tools(rig_x0, rig_vtool, rig_ref, rig_rot, tool_u, tool_th, rig_x)
        facet_normals(rig_x, rig_tri, rig_ftool, rig_rot, rig_n, False)


@kernel
def node_fibres(conn, x, eref, Fst, node_ptr, node_elem, cs_node, cs_fib):
    """Current fibre direction (3D, unit) at each slave node: mean over its elements."""
    for s in range(cs_node.shape[0]):
        n = cs_node[s]
        ax = 0.0
        ay = 0.0
        az = 0.0
        for k in range(node_ptr[n], node_ptr[n + 1]):
            e = node_elem[k]
            i1 = conn[e, 0]
            i2 = conn[e, 1]
            i3 = conn[e, 2]
            i4 = conn[e, 3]
            d13 = x[i3] - x[i1]
            d24 = x[i4] - x[i2]
            e3 = np.cross(d13, d24)
            e3 /= np.linalg.norm(e3)
            sv = x[i2] + x[i3] - x[i1] - x[i4]
            sv -= np.dot(sv, e3) * e3
            e1 = sv / np.linalg.norm(sv)
            e2 = np.cross(e3, e1)
            ca = eref[e, 9]
            sa = eref[e, 10]
            fx = Fst[e, 0] * ca + Fst[e, 1] * sa
            fy = Fst[e, 2] * ca + Fst[e, 3] * sa
            a = fx * e1 + fy * e2
            a /= np.linalg.norm(a)
            if ax * a[0] + ay * a[1] + az * a[2] < 0.0:    # a fibre has no sign
                a = -a
            ax += a[0]
            ay += a[1]
            az += a[2]
        nn = np.sqrt(ax * ax + ay * ay + az * az)
        if nn > 0.0:
            cs_fib[s, 0] = ax / nn
            cs_fib[s, 1] = ay / nn
            cs_fib[s, 2] = az / nn


@kernel
def advance(t_target, max_steps, sc, dt_scale, dt_fixed, dt_floor,
            conn, x0, eref, emat, mprops, mlaw, epart, phg, node_ptr, node_elem, node_slot,
            chunk_ptr, direct, mass, mphys, inertia,
            cx, cy, coff, grav, grav_curve, pr_elem, pr_val, pr_curve, pl_node, pl_val, pl_curve,
            dq, dq_dof, dq_curve, bc_node, bc_dof, bc_type, bc_curve, bc_scale, bc_group, bc_vprev,
            tie_node, tie_tool, tie_dir, tie_group, tie_vprev,
            x, v, w, rot, hist, Nm, mom, qs, hgq, Fst, thick, fe, dte, fext, fint, vold, wold,
            qnode, reac,
            rig_x0, rig_tri, rig_ftool, rig_vtool, rig_ref, rig_rot, rig_curve, rig_scale,
            rig_free, rig_mass, rig_x, rig_n, tool_th, tool_w, tool_free_u, tool_free_v, cs_node,
            cs_half, cs_area, cs_pair, cp_tool,
            cp_fric, contact_margin, contact_cell, contact_depth, tool_u, tool_v, ct_ft, ct_fn,
            ct_aux, ct_cand, ct_ncand, cs_fib, cp_force, cp_acc, cs_touch, grid_count, grid_start,
            grid_facets, facet_hash,
            sh_node, sh_half, sh_area, sh_pair, sh_tri, sh_fhalf, sh_fpair, sp_fric, shell_margin,
            shell_cell, shell_depth, st_ft, st_fn, st_side, st_bond, st_aux, sp_acc, sh_touch,
            cbuf, tacc, tsc, st_cand,
            st_ncand, sh_fib, sgrid_count, sgrid_start, sgrid_facets, sfacet_hash,
            fc_elem, fc_esign, fc_ecell, fc_tri, fc_tsign, fc_tcell, fc_node, fc_ncell, fc_par,
            fc_st, fc_vol, fc_vsh, fc_g, ms_dt, ms_added, cmass, ai, ecand, chunk_red,
            sms_beta, sms_tol, sms_maxit, sms_fix, sms_ptr, sms_elem, sms_buf, sms_dvec,
            sms_pbar, nl_ptr, nl_idx, nl_w, nl_elem):
    """Run explicit steps until t reaches t_target (landing on it exactly) or max_steps.

    ms_dt > 0: mass scaling during the run (physics.mass_scaling) to keep dt >= ms_dt,
    ms_added (npart,) the mass it added to `mass` (the integration's nodal masses); cmass
    (n,): the build's nodal masses, which set the contact penalties (k = alpha m / dt^2: a
    slave node made heavier during the run would otherwise press with a spring too stiff
    for the master facet's lighter nodes; its 2 mm hemisphere run inverted an element).
    ai (e,): the area of each element's share of the rotational inertia (physics.mass_scaling.
    follow_area). ecand (e,) int64, chunk_red (chunks,3): the element loop's candidates for
    the serial pass of the step and its smallest step per chunk (physics.shell_bt.shell_forces).

    sms_*: selective mass scaling (physics.selective_mass; sms_beta 0: off): the
    translations' velocity update solves the coupled mass, the rotational inertia's area arm is
    (1 + sms_beta) A/8 (rfac of follow_area and add_element_mass); dt_scale then includes
    sqrt(1 + sms_beta) (solver.integrator). A solve that does not converge stops the run
    (ST_SOLVE).

    nl_*: the non-local shear angle (physics.nonlocal_shear; nl_elem empty: none), averaged
    from the last element pass's angles before every NL_EVERY-th element pass (part of the
    elements phase).

    reac (ngroups,6) holds the reaction forces of the last step. Returns
    (status, index): status ST_*; index is the offending element for
    ST_INVERTED/ST_COLLAPSE, -1 otherwise (NaN nodes are located by the caller).
    """
    steps = 0
    rfac = 1.0 + sms_beta
    while steps < max_steps:
        t = sc[SC_T]
        if t >= t_target:
            return ST_TARGET, -1
        dt_prev = sc[SC_DTP]
        c0 = cycles()
        if nl_elem.shape[0] > 0 and int(sc[SC_STEP]) % NL_EVERY == 0:
            average_shear(nl_ptr, nl_idx, nl_w, nl_elem, hist)
        dehg, nbad = shell_forces(conn, x, v, w, eref, emat, mprops, mlaw, epart, phg, hist,
                                  dt_prev, cx, cy, coff, Nm, mom, qs, hgq, Fst, thick, fe, dte,
                                  chunk_ptr, fint, direct, ai, ms_dt, dt_scale, ecand, chunk_red)
        sc[SC_EHG] += dehg
        if nbad > 0:
            for e in range(dte.shape[0]):
                if dte[e] == 0.0:
                    return ST_INVERTED, e
        if dt_fixed > 0.0:
            dt = dt_fixed
        else:
            # the serial pass: only the candidates that the element loop listed, per chunk in
            # element order (the same updates, in the same order, as a pass over every element)
            emin = 0
            dmin = np.inf
            for k in range(chunk_ptr.shape[0] - 1):
                for i in range(chunk_ptr[k], chunk_ptr[k] + int(chunk_red[k, 0])):
                    e = ecand[i]
                    mt = emat[e]
                    if mprops[mt, CWOUT] > 0.0 and thick[e] > 0.0 and mprops[mt, TEXP] > 0.0:
                        # the rotational inertia follows a spreading element's area
                        j = area_ratio(eref[e, REF_T0], thick[e], mprops[mt, TEXP])
                        sc[SC_WMS] += follow_area(e, j, conn, eref, inertia, w, ai, rfac)
                    if ms_dt > 0.0 and dt_scale * dte[e] < ms_dt:
                        sc[SC_WMS] += add_element_mass(e, (ms_dt / (dt_scale * dte[e])) ** 2,
                                                       conn, eref, epart, mass, inertia, v, w,
                                                       ms_added, ai, rfac)
                        dte[e] = ms_dt / dt_scale
                if chunk_red[k, 1] < dmin:
                    dmin = chunk_red[k, 1]
                    emin = int(chunk_red[k, 2])
            # a gas stiffens the shells: 1/dt^2 = 1/dt_elem^2 + omega_gas^2/4 (the sum of
            # the stiffnesses bounds the highest frequency)
            for c in range(fc_par.shape[0]):
                if fc_st[c, FS_OMEGA2] > 0.0:
                    dmin = min(dmin, 1.0 / np.sqrt(1.0 / (dmin * dmin)
                                                   + 0.25 * fc_st[c, FS_OMEGA2]))
            dt = dt_scale * dmin
            if sc[SC_DT0] == 0.0:
                sc[SC_DT0] = dt
            if dt < dt_floor:
                sc[SC_DTMIN] = dt
                return ST_COLLAPSE, emin
            if sc[SC_DTS] > 0.0 and dt > sc[SC_DTS] * (1.0 + DT_GROWTH):
                dt = sc[SC_DTS] * (1.0 + DT_GROWTH)
            sc[SC_DTS] = dt
        if dt < sc[SC_DTMIN] or sc[SC_DTMIN] == 0.0:
            sc[SC_DTMIN] = dt
        # land exactly on t_target with uniform steps over the whole interval
        # (rem / ceil(rem / dt)): abrupt changes of the step size, even by 10 %,
        # pump energy into modes close to the stability limit of central differences
        rem = t_target - t
        if rem <= dt * (1.0 + 1e-9):
            dt = rem
        else:
            dt = rem / np.ceil(rem / dt - 1e-9)
        c1 = cycles()
        sc[SC_CLK + PH_ELEMENTS] += c1 - c0
        # external loads at t^n
        fext[:, :] = 0.0
        apply_pressure(conn, x, pr_elem, pr_val, pr_curve, cx, cy, coff, t, fext)
        apply_point_loads(pl_node, pl_val, pl_curve, cx, cy, coff, t, fext)
        if rig_x0.shape[0] > 0:
            position_tools(rig_x0, rig_vtool, rig_ref, rig_rot, rig_curve, rig_scale, rig_free,
                           tool_free_u, tool_free_v, cx, cy, coff, t, tool_u, tool_v, tool_th,
                           tool_w, rig_x, cs_node.shape[0] > 0 or fc_tri.shape[0] > 0, rig_tri,
                           rig_ftool, rig_n)
        if fc_par.shape[0] > 0:
            apply_cell_pressure(conn, x, fc_elem, fc_esign, fc_ecell, fc_st, fext)
        if cs_node.shape[0] > 0:
            if sc[SC_TRAVEL] >= contact_margin or sc[SC_STEP] == 0.0:
                c2 = cycles()
                search(x, cs_node, cs_pair, cp_tool, rig_x, rig_tri, rig_ftool, contact_cell,
                       2.0 * contact_margin,
                       grid_count, grid_start, grid_facets, facet_hash, ct_cand, ct_ncand, ct_aux)
                node_fibres(conn, x, eref, Fst, node_ptr, node_elem, cs_node, cs_fib)
                sc[SC_TRAVEL] = 0.0
                sc[SC_NSEARCH] += 1.0
                sc[SC_CLK + PH_TOOL_SEARCH] += cycles() - c2
            c2 = cycles()
            ttravel = sc[SC_TRAVEL]
            if sc[SC_FULL_CONTACT] != 0.0:
                ttravel = -1.0
            # the step's relative motion of a node and a tool: at most the largest node speed
            # (at the last update) and the fastest tool's, twice (as the ply contact's)
            vtool = 0.0
            for k in range(tool_v.shape[0]):
                vtool = max(vtool, np.sqrt(tool_v[k, 0] ** 2 + tool_v[k, 1] ** 2
                                           + tool_v[k, 2] ** 2))
            dfric, vmax, ntskip = contact_forces(
                x, v, cmass, cs_node, cs_half, cs_area, cs_pair, cs_fib, cp_tool, cp_fric, rig_x,
                rig_tri, rig_n, rig_ftool, rig_ref, tool_u, tool_v, tool_w, ct_cand, ct_ncand,
                ct_ft, ct_fn, ct_aux, dt, contact_depth, sc[SC_STEP] == 0.0, cx, cy, coff, fext,
                cp_force, cp_acc, cs_touch, cbuf, tacc, tsc, rig_rot, ttravel,
                2.0 * (sc[SC_VMAX] + vtool) * dt)
            sc[SC_NTSKIP] += ntskip
            sc[SC_WFRIC] += dfric
            sc[SC_WTOOL] += tool_power(cp_tool, cp_force, cp_acc, tool_v, tool_w) * 0.5 * (
                dt + dt_prev)
            sc[SC_TRAVEL] += vmax * dt
            sc[SC_CLK + PH_TOOL_CONTACT] += cycles() - c2
            free_tools(rig_free, rig_mass, cp_tool, cp_force, grav,
                       curve_value(cx, cy, coff, grav_curve, t), dt, dt_prev, tool_free_u,
                       tool_free_v, cx, cy, coff, t, rig_curve, rig_scale)
        if sh_node.shape[0] > 0:
            if sc[SC_STRAVEL] >= shell_margin or sc[SC_STEP] == 0.0:
                c2 = cycles()
                shell_search(x, sh_node, sh_pair, sh_tri, sh_fpair, shell_cell, 2.0 * shell_margin,
                             sgrid_count, sgrid_start, sgrid_facets, sfacet_hash, st_cand, st_ncand,
                             st_aux)
                node_fibres(conn, x, eref, Fst, node_ptr, node_elem, sh_node, sh_fib)
                sc[SC_STRAVEL] = 0.0
                sc[SC_NSSEARCH] += 1.0
                sc[SC_CLK + PH_PLY_SEARCH] += cycles() - c2
            c2 = cycles()
            travel = sc[SC_STRAVEL]
            if sc[SC_FULL_CONTACT] != 0.0:
                travel = -1.0
            dfric, dcoh, vmax, nskip = shell_contact_forces(
                x, x0, v, cmass, sh_node, sh_half, sh_area, sh_pair, sh_fib, sh_tri, sh_fhalf,
                sp_fric, st_cand, st_ncand, st_side, st_bond, st_ft, st_fn, st_aux, dt,
                shell_depth, sc[SC_STEP] == 0.0, cx, cy, coff, fext, sp_acc, sh_touch, cbuf, tacc,
                tsc, travel, 2.0 * sc[SC_VMAX] * dt)
            sc[SC_NSKIP] += nskip
            sc[SC_WFRIC] += dfric
            sc[SC_WCOH] += dcoh
            # relative motion of two plies is at most twice the largest speed: of the slave
            # nodes, and of all nodes at the last update (a one-way pair's master nodes are
            # no slaves)
            sc[SC_STRAVEL] += 2.0 * max(vmax, sc[SC_VMAX]) * dt
            sc[SC_CLK + PH_PLY_CONTACT] += cycles() - c2
        damping_per_node(dq, dq_dof, dq_curve, cx, cy, coff, t, qnode)
        gs = curve_value(cx, cy, coff, grav_curve, t)
        gather_and_update_velocity(node_ptr, node_elem, node_slot, fe, fext, mass, mphys, inertia,
                                   grav, gs, qnode, dt, dt_prev, v, w, vold, wold, fint, direct)
        if sms_beta > 0.0:
            c2 = cycles()
            its = selective_mass_update(conn, eref, sms_ptr, sms_elem, sms_beta,
                                        sms_tol, sms_maxit, mass, qnode, dt, dt_prev, vold, v,
                                        sms_fix, bc_node, bc_dof, bc_type, bc_curve, bc_scale,
                                        cx, cy, coff, t, x, x0, rot, sms_buf, sms_dvec,
                                        sms_pbar, sc[SC_STEP] == 0.0 or ms_dt > 0.0)
            sc[SC_SMS_IT] += abs(its)
            sc[SC_SMS_MAX] = max(sc[SC_SMS_MAX], abs(its))
            sc[SC_SMS_CLK] += cycles() - c2
            if its < 0:
                return ST_SOLVE, -1
        reac[:, :] = 0.0
        sc[SC_WREAC] += apply_constraints(bc_node, bc_dof, bc_type, bc_curve, bc_scale, bc_group,
                                          bc_vprev, cx, cy, coff, t, dt, dt_prev, mass, inertia,
                                          qnode, x, x0, v, w, rot, reac)
        if tie_node.shape[0] > 0:
            sc[SC_WREAC] += apply_ties(tie_node, tie_tool, tie_dir, tie_group, tie_vprev, rig_ref,
                                       rig_rot, rig_curve, rig_scale, cx, cy, coff, t, dt,
                                       dt_prev, mass, qnode, x0, x, v, reac)
        dwi, dwe, dwd, ke, nnan, gross, vall, dwg = update_positions_and_work(
            mass, mphys, inertia, grav, gs, qnode, dt, dt_prev, v, w, vold, wold, fint, fext, x,
            rot)
        if fc_par.shape[0] > 0:
            if fc_tri.shape[0] > 0:       # walls where they are at t + dt
                position_tools(rig_x0, rig_vtool, rig_ref, rig_rot, rig_curve, rig_scale,
                               rig_free, tool_free_u, tool_free_v, cx, cy, coff, t + dt, tool_u,
                               tool_v, tool_th, tool_w, rig_x, True, rig_tri, rig_ftool, rig_n)
            update_cells(conn, x, mass, rig_tri, rig_x, fc_elem, fc_esign, fc_ecell, fc_tri,
                         fc_tsign, fc_tcell, fc_node, fc_ncell, fc_par, fc_st, fc_vol, fc_vsh,
                         fc_g, cx, cy, coff, t + dt, dt)
        sc[SC_WGROSS] += gross
        sc[SC_VMAX] = vall
        sc[SC_WINT] += dwi
        sc[SC_WEXT] += dwe
        sc[SC_WGRAV] += dwg
        sc[SC_WDAMP] += dwd
        sc[SC_KE] = ke
        sc[SC_T] = t + dt
        sc[SC_DTP] = dt
        sc[SC_STEP] += 1.0
        # whole steps (the 'nodes' phase, loads, tools, gather, constraints, update and fluid
        # cells, is the rest: Integrator.phase_times)
        sc[SC_CLK_STEP] += cycles() - c0
        steps += 1
        if nnan > 0:
            return ST_NAN, -1
    return ST_MAXSTEPS, -1
