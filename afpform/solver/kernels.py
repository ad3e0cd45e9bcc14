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

from ..physics.contact.ply import shell_contact_forces, shell_search
from ..physics.contact.ranges import ACC_M
from ..physics.contact.tool import contact_forces, search
from ..physics.curves import curve_value
from ..physics.fibre_bending import fibre_hinge_forces
from ..physics.fluid_cell import FS_OMEGA2, apply_cell_pressure, update_cells
from ..physics.jit import kernel
from ..physics.loads import apply_constraints, apply_point_loads, apply_pressure, damping_per_node
from ..physics.mass_scaling import add_element_mass, follow_area
from ..physics.materials.slots import CWOUT, TEXP
from ..physics.nonlocal_shear import average_shear
from ..physics.rigid_tools import apply_ties, facet_normals, place_tools, tool_motion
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
# too far to touch wait, physics.contact.ranges.skip_until; tests compare the two);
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
# the non-local shear angle is averaged every NL_EVERY steps: with some 30 neighbours an
# element an average costs about a quarter of the element pass; the angles move by about
# 1e-5 rad a step, so 8 steps lag it by about 1e-4 rad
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
def gather_and_update_velocity(nodes, fe, grav, gs, dt, dt_prev, gathered):
    """Sum element forces onto nodes (race-free gather over the node->element CSR; skipped
    when gathered: the elements added them to fint themselves), then the damped velocity
    update. fint (n,6) keeps the internal force for the work terms."""
    node_ptr, node_elem, node_slot = nodes.node_ptr, nodes.node_elem, nodes.node_slot
    fext, fint, qnode = nodes.fext, nodes.fint, nodes.qnode
    mass, mphys, inertia = nodes.mass, nodes.mphys, nodes.inertia
    v, w, vold, wold = nodes.v, nodes.w, nodes.vold, nodes.wold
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
def update_positions_and_work(nodes, grav, gs, dt, dt_prev):
    """x += dt v, rot += dt w; returns (dW_int, dW_ext, dW_damp, KE, number of non-finite
    values, sum over nodes of |external work| of the step (the scale of the energy balance),
    largest node speed, gravity's work of the step (part of dW_ext))."""
    mass, mphys, inertia, qnode = nodes.mass, nodes.mphys, nodes.inertia, nodes.qnode
    v, w, vold, wold = nodes.v, nodes.w, nodes.vold, nodes.wold
    fint, fext, x, rot = nodes.fint, nodes.fext, nodes.x, nodes.rot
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
def free_tools(tools, tc, grav, gs, dt, dt_prev, tables, t):
    """Central-difference update of the free axes of rigid tools: m a = contact forces of this
    step (cp_force at t^n, summed over the tool's pairs) + m g (the shells' gravity curve)
    - m q(t) v^{n-1/2} + F (rig_free (ntool,4) int64: flags of ux, uy, uz and the curve of the
    damping rate; rig_free_load (ntool,4): the damping rate q and the constant force F (3),
    rigid.force).
    A free axis with a curve (rig_curve >= 0: its carrier, rigid.carrier) cannot get ahead
    of u_c = rig_scale curve(t) in the direction of the scale's sign: an update that would
    is put back onto the carrier, u^{n+1} = u_c(t^{n+1}), v^{n+1/2} = (u^{n+1} - u^n) / dt (the
    tool rides on it; the carrier's force is what that takes).
    free_u, free_v (ntool,3) hold u^{n+1} and v^{n+1/2}; the loop copies them into the tool
    motion at the start of the next step."""
    rig_free, rig_mass, rig_curve, rig_scale = (tools.rig_free, tools.rig_mass, tools.rig_curve,
                                                tools.rig_scale)
    rig_free_load = tools.rig_free_load
    free_u, free_v = tools.tool_free_u, tools.tool_free_v
    cp_tool, cp_force = tc.cp_tool, tc.cp_force
    cx, cy, coff = tables.cx, tables.cy, tables.coff
    dta = 0.5 * (dt + dt_prev)
    for k in range(rig_free.shape[0]):
        q = rig_free_load[k, 0]
        if q > 0.0:
            q *= curve_value(cx, cy, coff, rig_free[k, 3], t)
        for d in range(3):
            if rig_free[k, d] == 0:
                continue
            f = rig_mass[k] * (gs * grav[d] - q * free_v[k, d]) + rig_free_load[k, 1 + d]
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
def position_tools(tools, tables, t, place):
    """Tool motion at t (prescribed axes from their curves, free axes from the integrated
    state); place: also move the tool vertices rig_x there (and turn the facet normals
    rig_n of the tools that rotate)."""
    tl = tools
    tool_motion(tl.rig_curve, tl.rig_scale, tl.rig_rot, tl.rig_rot_curve, tables.cx, tables.cy,
                tables.coff, t,
                tl.tool_u, tl.tool_v, tl.tool_th, tl.tool_w)
    for k in range(tl.rig_free.shape[0]):
        for d in range(3):
            if tl.rig_free[k, d] != 0:
                tl.tool_u[k, d] = tl.tool_free_u[k, d]
                tl.tool_v[k, d] = tl.tool_free_v[k, d]
    if place:
        place_tools(tl.rig_x0, tl.rig_vtool, tl.rig_ref, tl.rig_rot, tl.tool_u, tl.tool_th, tl.rig_x)
        facet_normals(tl.rig_x, tl.rig_tri, tl.rig_ftool, tl.rig_rot_curve, tl.rig_n, False)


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
def advance(sc, ctl, nodes, shells, tables, loads, cons, tools, ties, tc, pc, fluid, sms, nl,
            fb):
    """Run explicit steps until t reaches ctl.t_target (landing on it exactly) or ctl.max_steps.

    The bundles are physics.bundles' (StepControl, Nodes, Shells, Tables, Loads, Constraints,
    Tools, Ties, ToolContact, PlyContact, FluidCells, SelectiveMass, NonlocalShear,
    FibreBending); a feature the model does not use is None and its branch is compiled out.

    shells.ms_dt > 0: mass scaling during the run (physics.mass_scaling) to keep dt >= ms_dt,
    shells.ms_added (npart,) the mass it added to nodes.mass (the integration's nodal masses);
    nodes.cmass (n,): the build's nodal masses, which set the contact penalties (k = alpha m /
    dt^2: a slave node made heavier during the run would otherwise press with a spring too
    stiff for the master facet's lighter nodes and can invert its elements).
    shells.ai (e,): the area of each element's share of the rotational inertia
    (physics.mass_scaling.follow_area). shells.ecand (e,) int64, shells.chunk_red (chunks,3):
    the element loop's candidates for the serial pass of the step and its smallest step per
    chunk (physics.shell_bt.shell_forces).

    sms: selective mass scaling (physics.selective_mass): the translations' velocity update
    solves the coupled mass, the rotational inertia's area arm is (1 + sms_beta) A/8 (rfac of
    follow_area and add_element_mass); ctl.dt_scale then includes sqrt(1 + sms_beta)
    (solver.integrator). A solve that does not converge stops the run (ST_SOLVE).

    nl: the non-local shear angle (physics.nonlocal_shear), averaged from the last element
    pass's angles before every NL_EVERY-th element pass (part of the elements phase).

    cons.reac (ngroups,6) holds the reaction forces of the last step. Returns
    (status, index): status ST_*; index is the offending element for
    ST_INVERTED/ST_COLLAPSE, -1 otherwise (NaN nodes are located by the caller).
    """
    t_target, max_steps = ctl.t_target, ctl.max_steps
    dt_scale, dt_fixed, dt_floor = ctl.dt_scale, ctl.dt_fixed, ctl.dt_floor
    conn, eref, emat, epart = shells.conn, shells.eref, shells.emat, shells.epart
    x, v, w, fext = nodes.x, nodes.v, nodes.w, nodes.fext
    mass, inertia, qnode = nodes.mass, nodes.inertia, nodes.qnode
    node_ptr, node_elem = nodes.node_ptr, nodes.node_elem
    mprops, cx, cy, coff = tables.mprops, tables.cx, tables.cy, tables.coff
    chunk_ptr, dte, thick, Fst = shells.chunk_ptr, shells.dte, shells.thick, shells.Fst
    ecand, chunk_red, ai, ms_dt, ms_added = (shells.ecand, shells.chunk_red, shells.ai,
                                             shells.ms_dt, shells.ms_added)
    grav, grav_curve = loads.grav, loads.grav_curve
    rfac = 1.0
    if sms is not None:
        rfac = 1.0 + sms.sms_beta
    steps = 0
    while steps < max_steps:
        t = sc[SC_T]
        if t >= t_target:
            return ST_TARGET, -1
        dt_prev = sc[SC_DTP]
        c0 = cycles()
        if nl is not None:
            if int(sc[SC_STEP]) % NL_EVERY == 0:
                average_shear(nl.nl_ptr, nl.nl_idx, nl.nl_w, nl.nl_elem, shells.hist)
        dehg, nbad = shell_forces(nodes, shells, tables, dt_prev, dt_scale)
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
            if fluid is not None:
                for c in range(fluid.fc_par.shape[0]):
                    if fluid.fc_st[c, FS_OMEGA2] > 0.0:
                        dmin = min(dmin, 1.0 / np.sqrt(1.0 / (dmin * dmin)
                                                       + 0.25 * fluid.fc_st[c, FS_OMEGA2]))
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
        apply_pressure(conn, x, loads.pr_elem, loads.pr_val, loads.pr_curve, cx, cy, coff, t,
                       fext)
        apply_point_loads(loads.pl_node, loads.pl_val, loads.pl_curve, cx, cy, coff, t, fext)
        if fb is not None:
            fibre_hinge_forces(fb, nodes, conn)
        if tools is not None:
            if tools.rig_x0.shape[0] > 0:
                # the vertices move where a contact or a fluid cell's wall reads them
                place = False
                if tc is not None:
                    place = True
                if fluid is not None:
                    if fluid.fc_tri.shape[0] > 0:
                        place = True
                position_tools(tools, tables, t, place)
        if fluid is not None:
            apply_cell_pressure(conn, x, fluid.fc_elem, fluid.fc_esign, fluid.fc_ecell,
                                fluid.fc_st, fext)
        if tc is not None:
            if sc[SC_TRAVEL] >= tc.contact_margin or sc[SC_STEP] == 0.0:
                c2 = cycles()
                search(x, tools, tc)
                node_fibres(conn, x, eref, Fst, node_ptr, node_elem, tc.cs_node, tc.cs_fib)
                sc[SC_TRAVEL] = 0.0
                sc[SC_NSEARCH] += 1.0
                sc[SC_CLK + PH_TOOL_SEARCH] += cycles() - c2
            c2 = cycles()
            ttravel = sc[SC_TRAVEL]
            if sc[SC_FULL_CONTACT] != 0.0:
                ttravel = -1.0
            # the step's relative motion of a node and a tool: at most the largest node speed
            # (at the last update) and the fastest tool's, twice (as the ply contact's)
            tool_v = tools.tool_v
            vtool = 0.0
            for k in range(tool_v.shape[0]):
                vtool = max(vtool, np.sqrt(tool_v[k, 0] ** 2 + tool_v[k, 1] ** 2
                                           + tool_v[k, 2] ** 2))
            dfric, vmax, ntskip = contact_forces(nodes, tools, tc, tables, dt,
                                                 sc[SC_STEP] == 0.0, ttravel,
                                                 2.0 * (sc[SC_VMAX] + vtool) * dt)
            sc[SC_NTSKIP] += ntskip
            sc[SC_WFRIC] += dfric
            sc[SC_WTOOL] += tool_power(tc.cp_tool, tc.cp_force, tc.cp_acc, tool_v,
                                       tools.tool_w) * 0.5 * (dt + dt_prev)
            sc[SC_TRAVEL] += vmax * dt
            sc[SC_CLK + PH_TOOL_CONTACT] += cycles() - c2
            free_tools(tools, tc, grav, curve_value(cx, cy, coff, grav_curve, t), dt, dt_prev,
                       tables, t)
        if pc is not None:
            if sc[SC_STRAVEL] >= pc.shell_margin or sc[SC_STEP] == 0.0:
                c2 = cycles()
                shell_search(x, pc)
                node_fibres(conn, x, eref, Fst, node_ptr, node_elem, pc.sh_node, pc.sh_fib)
                sc[SC_STRAVEL] = 0.0
                sc[SC_NSSEARCH] += 1.0
                sc[SC_CLK + PH_PLY_SEARCH] += cycles() - c2
            c2 = cycles()
            travel = sc[SC_STRAVEL]
            if sc[SC_FULL_CONTACT] != 0.0:
                travel = -1.0
            dfric, dcoh, vmax, nskip = shell_contact_forces(nodes, pc, tables, dt,
                                                            sc[SC_STEP] == 0.0, travel,
                                                            2.0 * sc[SC_VMAX] * dt)
            sc[SC_NSKIP] += nskip
            sc[SC_WFRIC] += dfric
            sc[SC_WCOH] += dcoh
            # relative motion of two plies is at most twice the largest speed: of the slave
            # nodes, and of all nodes at the last update (a one-way pair's master nodes are
            # no slaves)
            sc[SC_STRAVEL] += 2.0 * max(vmax, sc[SC_VMAX]) * dt
            sc[SC_CLK + PH_PLY_CONTACT] += cycles() - c2
        damping_per_node(loads.dq, loads.dq_dof, loads.dq_curve, cx, cy, coff, t, qnode)
        gs = curve_value(cx, cy, coff, grav_curve, t)
        gather_and_update_velocity(nodes, shells.fe, grav, gs, dt, dt_prev, shells.direct)
        if sms is not None:
            c2 = cycles()
            its = selective_mass_update(sms, nodes, cons, shells, tables, t, dt, dt_prev,
                                        sc[SC_STEP] == 0.0 or ms_dt > 0.0)
            sc[SC_SMS_IT] += abs(its)
            sc[SC_SMS_MAX] = max(sc[SC_SMS_MAX], abs(its))
            sc[SC_SMS_CLK] += cycles() - c2
            if its < 0:
                return ST_SOLVE, -1
        cons.reac[:, :] = 0.0
        sc[SC_WREAC] += apply_constraints(cons, nodes, tables, t, dt, dt_prev)
        if ties is not None:
            sc[SC_WREAC] += apply_ties(ties, tools, nodes, cons, tables, t, dt, dt_prev)
        dwi, dwe, dwd, ke, nnan, gross, vall, dwg = update_positions_and_work(
            nodes, grav, gs, dt, dt_prev)
        if fluid is not None:
            if tools is not None:
                if fluid.fc_tri.shape[0] > 0:       # walls where they are at t + dt
                    position_tools(tools, tables, t + dt, True)
            update_cells(fluid, nodes, conn, tables, t + dt, dt)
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
