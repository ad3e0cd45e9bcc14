"""The contact laws shared by tool and ply contact: the normal law and the friction law.

Per contact node of mass m_s (the build's mass: the penalty never depends on mass scaling),
penetration p and speed v_n along the contact normal:
  normal force  f_n = f_s(p) - 2 zeta sqrt(k m_s) v_n, k = alpha m_s / dt^2 (the contact
                spring never shortens the stable step for alpha < 1; zeta damps the contact
                vibration); f_s = k p (linear) or, with a reference penetration p_r,
                k p (1 + p / p_r) whose tangent is capped at KCAP m_s / dt^2 (stiffening with
                penetration, still stable). The callers clip f_n at 0 (or at the tack bond's
                strength, contact.ply).
  friction      elastic-slip Coulomb: trial f_t <- f_t - k v_t dt (v_t the tangential
                velocity relative to the master); if |f_t| > mu f_n + hold it slides there.
  mu            mu_a,b(theta) (1 + (s - 1) exp(-c |v_t|)) m_v(|v_t|) m_p(p_c) m_H(eta |v_t| / p_c):
                elliptic between along (mu_a) and across (mu_b) the slave's fibres (theta:
                angle of the slip direction to the fibre), static/dynamic ratio s decaying
                with slip rate c, and multiplier curves of the slip speed, the contact
                pressure p_c = f_n / A_s and the Hersey number (Stribeck curve); all combine.
The pair's parameters are its row and codes (contact.pairs).
"""

import numpy as np

from ..curves import curve_value
from ..jit import kernel
from .pairs import FR_DECAY, FR_ETA, FR_MUA, FR_MUB, FR_STATIC, FR_ZETA, PC_CH, PC_CP, PC_CV

# tangent of a stiffening penalty spring is capped at KCAP m / dt^2 (central differences
# stay stable for a node whose element stiffness already uses ~80 % of 4 m / dt^2)
KCAP = 0.5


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
def damping_rate(zeta, k, m):
    """The contact's damping coefficient: the fraction zeta of critical, 2 zeta sqrt(k m)
    (force per speed) for a spring k on a node of mass m."""
    return 2.0 * zeta * np.sqrt(k * m)


@kernel
def normal_force(p, vn, k, kcap, pref, zeta, m):
    """The normal law's spring and damping forces (f_s(p), -2 zeta sqrt(k m) vn) of
    penetration p and normal speed vn (module docstring; the caller clips their sum)."""
    return penalty_spring(p, k, kcap, pref), -damping_rate(zeta, k, m) * vn


@kernel
def friction_update(fric, code, fn, area, k, m, ft, s, fib, nrm, vt3, dt, curves, hold):
    """Elastic-slip Coulomb friction of one contact node (module docstring).

    The tangential force is capped at mu max(fn, 0) + hold: hold (force, >= 0) is what the
    interface holds in shear whatever its normal force (a tack bond's shear strength times
    the node's area, contact.ply "tack"; 0 for plain friction).

    fric: pair row (FR_* columns), code its codes (PC_* columns); area the node's contact
    area (for the pressure of the multiplier curves); ft (ns,3) stored tangential spring
    force of entry s (updated); fib (ns,3) fibre direction; nrm = (nx, ny, nz) the unit
    normal, vt3 = (vtx, vty, vtz) the tangential velocity relative to the master; curves =
    (cx, cy, coff) the curve table (physics.curves). Returns the applied tangential force
    (fx, fy, fz) and the energy dissipated in the step.
    """
    nx, ny, nz = nrm
    vtx, vty, vtz = vt3
    cx, cy, coff = curves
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
    cd = damping_rate(fric[FR_ZETA], k, m)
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
