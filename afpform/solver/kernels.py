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

from ..physics.curves import curve_value
from ..physics.jit import kernel
from ..physics.loads import apply_constraints, apply_point_loads, apply_pressure, damping_per_node
from ..physics.shell_bt import shell_forces

SC_T, SC_DTP, SC_WINT, SC_WEXT, SC_WDAMP, SC_EHG, SC_KE, SC_STEP, SC_DT0, SC_DTMIN, SC_WREAC, SC_E0, SC_DTS = range(13)

# the step may fall at once but grow by at most this fraction per step: a step that
# follows the oscillating size of a distorting element pumps energy into the modes
# near the stability limit (seen in a ply localising under transverse tension)
DT_GROWTH = 1e-4
NSC = 16

ST_TARGET, ST_MAXSTEPS, ST_NAN, ST_INVERTED, ST_COLLAPSE = 0, 1, 2, 3, 4


@kernel(parallel=True)
def gather_and_update_velocity(node_ptr, node_elem, node_slot, fe, fext, mass, mphys, inertia,
                               grav, gs, qnode, dt, dt_prev, v, w, vold, wold, fint):
    """Sum element forces onto nodes (race-free gather over the node->element CSR),
    then the damped velocity update. fint (n,6) keeps the internal force for the work terms."""
    nn = mass.shape[0]
    dta = 0.5 * (dt + dt_prev)
    for n in prange(nn):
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
        hq = 0.5 * qnode[n] * dta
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
            im = dta / ii
            for d in range(3):
                wo = w[n, d]
                wold[n, d] = wo
                w[n, d] = ((1.0 - hq) * wo + im * (fext[n, 3 + d] - fint[n, 3 + d])) * den


@kernel(parallel=True)
def update_positions_and_work(mass, mphys, inertia, grav, gs, qnode, dt, dt_prev, v, w, vold,
                              wold, fint, fext, x, rot):
    """x += dt v, rot += dt w; returns (dW_int, dW_ext, dW_damp, KE, number of non-finite values)."""
    nn = mass.shape[0]
    dwi = 0.0
    dwe = 0.0
    dwd = 0.0
    ke = 0.0
    nbad = 0
    for n in prange(nn):
        m = mass[n]
        ii = inertia[n]
        q = qnode[n]
        gm = mphys[n] * gs
        wi = 0.0
        we = 0.0
        wd = 0.0
        kn = 0.0
        bad = 0
        for d in range(3):
            vn = v[n, d]
            vo = vold[n, d]
            dx = 0.5 * (dt_prev * vo + dt * vn)
            x[n, d] += dt * vn
            wi += fint[n, d] * dx
            we += (fext[n, d] + gm * grav[d]) * dx
            wd += m * q * 0.5 * (vo + vn) * dx
            kn += 0.5 * m * vo * vn
            wn = w[n, d]
            wo = wold[n, d]
            dr = 0.5 * (dt_prev * wo + dt * wn)
            rot[n, d] += dt * wn
            wi += fint[n, 3 + d] * dr
            we += fext[n, 3 + d] * dr
            wd += ii * q * 0.5 * (wo + wn) * dr
            kn += 0.5 * ii * wo * wn
            if not (np.isfinite(vn) and np.isfinite(wn)):
                bad = 1
        dwi += wi
        dwe += we
        dwd += wd
        ke += kn
        nbad += bad
    return dwi, dwe, dwd, ke, nbad


@kernel
def advance(t_target, max_steps, sc, dt_scale, dt_fixed, dt_floor,
            conn, x0, eref, emat, mprops, mlaw, epart, phg, node_ptr, node_elem, node_slot,
            mass, mphys, inertia,
            cx, cy, coff, grav, grav_curve, pr_elem, pr_val, pr_curve, pl_node, pl_val, pl_curve,
            dq, dq_curve, bc_node, bc_dof, bc_type, bc_curve, bc_scale, bc_group, bc_vprev,
            x, v, w, rot, hist, Nm, mom, qs, hgq, Fst, thick, fe, dte, fext, fint, vold, wold,
            qnode, reac):
    """Run explicit steps until t reaches t_target (landing on it exactly) or max_steps.

    reac (ngroups,6) holds the reaction forces of the last step. Returns
    (status, index): status ST_*; index is the offending element for
    ST_INVERTED/ST_COLLAPSE, -1 otherwise (NaN nodes are located by the caller).
    """
    steps = 0
    while steps < max_steps:
        t = sc[SC_T]
        if t >= t_target:
            return ST_TARGET, -1
        dt_prev = sc[SC_DTP]
        dehg, nbad = shell_forces(conn, x, v, w, eref, emat, mprops, mlaw, epart, phg, hist,
                                  dt_prev, cx, cy, coff, Nm, mom, qs, hgq, Fst, thick, fe, dte)
        sc[SC_EHG] += dehg
        if nbad > 0:
            for e in range(dte.shape[0]):
                if dte[e] == 0.0:
                    return ST_INVERTED, e
        if dt_fixed > 0.0:
            dt = dt_fixed
        else:
            emin = 0
            dmin = np.inf
            for e in range(dte.shape[0]):
                if dte[e] < dmin:
                    dmin = dte[e]
                    emin = e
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
        # external loads at t^n
        fext[:, :] = 0.0
        apply_pressure(conn, x, pr_elem, pr_val, pr_curve, cx, cy, coff, t, fext)
        apply_point_loads(pl_node, pl_val, pl_curve, cx, cy, coff, t, fext)
        damping_per_node(dq, dq_curve, cx, cy, coff, t, qnode)
        gs = curve_value(cx, cy, coff, grav_curve, t)
        gather_and_update_velocity(node_ptr, node_elem, node_slot, fe, fext, mass, mphys, inertia,
                                   grav, gs, qnode, dt, dt_prev, v, w, vold, wold, fint)
        reac[:, :] = 0.0
        sc[SC_WREAC] += apply_constraints(bc_node, bc_dof, bc_type, bc_curve, bc_scale, bc_group,
                                          bc_vprev, cx, cy, coff, t, dt, dt_prev, mass, inertia,
                                          qnode, x, x0, v, w, rot, reac)
        dwi, dwe, dwd, ke, nnan = update_positions_and_work(mass, mphys, inertia, grav, gs, qnode,
                                                            dt, dt_prev, v, w, vold, wold, fint,
                                                            fext, x, rot)
        sc[SC_WINT] += dwi
        sc[SC_WEXT] += dwe
        sc[SC_WDAMP] += dwd
        sc[SC_KE] = ke
        sc[SC_T] = t + dt
        sc[SC_DTP] = dt
        sc[SC_STEP] += 1.0
        steps += 1
        if nnan > 0:
            return ST_NAN, -1
    return ST_MAXSTEPS, -1
