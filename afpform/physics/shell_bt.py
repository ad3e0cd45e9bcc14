"""Belytschko-Tsay 4-node shell: co-rotational frame, one-point quadrature.

References: Belytschko, Lin & Tsay (1984) CMAME 42:225; Hallquist, LS-DYNA
Theory Manual, ch. 7; Flanagan & Belytschko (1981) for the hourglass vectors.

Per element, at the centre:
  frame   e3 = d13 x d24 / |.|, e1 = in-plane part of (x2 + x3 - x1 - x4), e2 = e3 x e1
  B       bx_I = dN_I/dx, by_I = dN_I/dy of the bilinear element at its centre
          (exact constant-strain triangle for a degenerate quad, conn[3] == conn[2])
  membrane  total Lagrangian in the co-rotational frame: F = sum_I x_I (x) B0_I with
          B0 the reference gradients, so rigid rotations are exact and the
          material sees F (objective through F^T F); N from the material law.
  bending  rate form: kappa_xx = bx.thy, kappa_yy = -by.thx, 2kappa_xy = by.thy - bx.thx,
          m += D kappa dt with D orthotropic in the current fibre frame.
  tr. shear  2e_xz = bx.vz + thy/4 sum, 2e_yz = by.vz - thx/4 sum; q += k G t gamma dt.
  hourglass  gamma_I = (h_I - (h.x) bx_I - (h.y) by_I)/4, h = (1,-1,1,-1); modes in-plane
          x/y, out-of-plane w and two rotations; stiffness (Q += k qdot dt) or viscous
          (Q = c qdot, a fraction of critical damping of the mode); none on triangles.

Arrays (e elements, n nodes), units of the deck system:
  conn (e,4) int64; x, v, w (n,3) positions, velocities, angular velocities;
  eref (e,NREF) reference data (REF_* slots below); emat (e,) material index;
  mprops (nmat,NPROP); mlaw (nmat,) law ids; epart (e,) part index; hist (e,k)
  material history (slot 0: element status, 2 = eroded); cx, cy, coff packed curves;
  phg (npart,4): hourglass type (0 stiffness, 1 viscous), membrane, bending, rotation coefficients;
  ai (e,) the area the element's share of the rotational inertia was made for (State.ai).
  State written: Nm (e,3) membrane force/length (xx,yy,xy, current element frame);
  mom (e,3) moment/length; qs (e,2) shear force/length; hgq (e,5); Fst (e,4) F11,F12,F21,F22;
  thick (e,) current thickness; fe (e,4,6) internal nodal forces and moments (global);
  dte (e,) stable step of each element.
"""

import numpy as np
from numba import prange

from .jit import kernel
from .materials import membrane_resultant
from .materials.slots import (
    CWAVE,
    CWIN,
    CWOUT,
    DB11,
    DB12,
    DB22,
    DB66,
    EHG,
    EHG1,
    G13,
    G23,
    ST_ERODED,
    TEXP,
)

# reference data slots in eref
REF_B0X = 0      # 0..3 dN/dX at the centre, reference element frame
REF_B0Y = 4      # 4..7 dN/dY
REF_A0 = 8       # reference area
REF_CA = 9       # cos of the fibre angle in the reference element frame
REF_SA = 10      # sin
REF_T0 = 11      # reference thickness
REF_RHO = 12     # density used for the time step (mass scaled)
REF_SHEAR = 13   # transverse shear factor
NREF = 16

# physics.mass_scaling.follow_area acts when an element's area has grown by this fraction since
# its last update: without a threshold the rounding-level breathing of every element
# (A/A0 - 1 ~ 1e-8) would ratchet ai up at about a third of the elements in each step, with
# four node updates each, a large share of a step. The step estimate uses A / ai, so the lag
# is in the stable step.
AREA_FOLLOW_STEP = 1e-4


def reference_frame_data(x0, conn):
    """Reference B0 (e,4)x2, area (e,), frame e1 (e,3), e2 (e,3), e3 (e,3) with the kernel's frame rule."""
    x1, x2, x3, x4 = (x0[conn[:, i]] for i in range(4))
    n = np.cross(x3 - x1, x4 - x2)
    e3 = n / np.linalg.norm(n, axis=1)[:, None]
    s = x2 + x3 - x1 - x4
    s -= np.sum(s * e3, axis=1)[:, None] * e3
    e1 = s / np.linalg.norm(s, axis=1)[:, None]
    e2 = np.cross(e3, e1)
    xl = np.stack([np.sum((xi - x1) * e1, axis=1) for xi in (x1, x2, x3, x4)], axis=1)
    yl = np.stack([np.sum((xi - x1) * e2, axis=1) for xi in (x1, x2, x3, x4)], axis=1)
    a2 = (xl[:, 2] - xl[:, 0]) * (yl[:, 3] - yl[:, 1]) - (xl[:, 3] - xl[:, 1]) * (yl[:, 2] - yl[:, 0])
    bx = np.stack([yl[:, 1] - yl[:, 3], yl[:, 2] - yl[:, 0], yl[:, 3] - yl[:, 1], yl[:, 0] - yl[:, 2]], 1)
    by = np.stack([xl[:, 3] - xl[:, 1], xl[:, 0] - xl[:, 2], xl[:, 1] - xl[:, 3], xl[:, 2] - xl[:, 0]], 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        bx = bx / a2[:, None]
        by = by / a2[:, None]
    return bx, by, 0.5 * a2, e1, e2, e3


@kernel(parallel=True)
def shell_forces(nodes, shells, tables, dt_prev, dt_scale):
    """Internal forces of all shells at the current configuration (bundles physics.bundles
    Nodes, Shells, Tables).

    Rates (bending, shear, hourglass) use v, w (the half-step velocities that
    carried the mesh here) over dt_prev. The elements run in contiguous chunks
    (chunk_ptr (c+1,) element ranges), the even chunks in parallel, then the odd ones
    (one chunk: serially).
    direct: the nodal forces are added straight into fint (n,6) (zeroed here; race-free
    because chunks of one parity share no node, see model.build.element_chunks);
    otherwise they go to fe (e,4,6), summed per node by the gather. Returns (hourglass
    energy increment, number of inverted elements; their dte is 0).

    The step's serial pass (solver.kernels.advance) gets its work from here, so that it need
    not visit every element: per chunk k, chunk_red[k] = (number of candidates, smallest
    element step, its element) and ecand[chunk_ptr[k]:][:number] the candidates in element
    order: elements whose step dt_scale dte falls below ms_dt (> 0: mass scaling during the
    run; they count with the step ms_dt / dt_scale it gives them) and quads of a directional
    law whose area (from the thickness law) passed ai (1 + AREA_FOLLOW_STEP).
    """
    fint, chunk_ptr, direct = nodes.fint, shells.chunk_ptr, shells.direct
    nck = chunk_ptr.shape[0] - 1
    dehg = 0.0
    nbad = 0
    if direct:
        if nck == 1:
            _zero_rows(fint)
        else:
            for n in prange(fint.shape[0]):
                for d in range(6):
                    fint[n, d] = 0.0
    # the element loop of a chunk is a kernel of its own: the parallel loop around it stays
    # small, which numba's parallel transform compiles in seconds (inline: about 50 s)
    for parity in range(2 if nck > 1 else 1):
        for ci in prange((nck - parity + 1) // 2):
            k = 2 * ci + parity
            dh, nb = _chunk_forces(k, nodes, shells, tables, dt_prev, dt_scale)
            dehg += dh
            nbad += nb
    return dehg, nbad


@kernel
def _chunk_forces(k, nodes, shells, tables, dt_prev, dt_scale):
    """shell_forces over the elements of chunk k; returns (hourglass energy increment, number
    of inverted elements), and the chunk's candidates and smallest step in shells.ecand and
    shells.chunk_red[k]."""
    x, v, w, fint = nodes.x, nodes.v, nodes.w, nodes.fint
    conn, eref, emat, epart, phg = shells.conn, shells.eref, shells.emat, shells.epart, shells.phg
    hist, Nm, mom, qs, hgq = shells.hist, shells.Nm, shells.mom, shells.qs, shells.hgq
    Fst, thick, fe, dte, ai = shells.Fst, shells.thick, shells.fe, shells.dte, shells.ai
    chunk_ptr, direct, ecand, chunk_red = (shells.chunk_ptr, shells.direct, shells.ecand,
                                           shells.chunk_red)
    ms_dt = shells.ms_dt
    mprops, mlaw, cx, cy, coff = tables.mprops, tables.mlaw, tables.cx, tables.cy, tables.coff
    dehg = 0.0
    nbad = 0
    nk = 0
    dk = np.inf
    ek = -1
    for e in range(chunk_ptr[k], chunk_ptr[k + 1]):
        if hist[e, 0] >= ST_ERODED:
            # eroded by the material law: no forces, never limits the time step
            dte[e] = np.inf
            if not direct:
                for a in range(4):
                    for b in range(6):
                        fe[e, a, b] = 0.0
            continue
        i1 = conn[e, 0]
        i2 = conn[e, 1]
        i3 = conn[e, 2]
        i4 = conn[e, 3]
        tri = i4 == i3
        # ---- co-rotational frame
        d13x = x[i3, 0] - x[i1, 0]
        d13y = x[i3, 1] - x[i1, 1]
        d13z = x[i3, 2] - x[i1, 2]
        d24x = x[i4, 0] - x[i2, 0]
        d24y = x[i4, 1] - x[i2, 1]
        d24z = x[i4, 2] - x[i2, 2]
        nx = d13y * d24z - d13z * d24y
        ny = d13z * d24x - d13x * d24z
        nz = d13x * d24y - d13y * d24x
        nn = np.sqrt(nx * nx + ny * ny + nz * nz)
        if not nn > 0.0:
            nbad += 1
            dte[e] = 0.0
            if not direct:
                for a in range(4):
                    for b in range(6):
                        fe[e, a, b] = 0.0
            continue
        e3x = nx / nn
        e3y = ny / nn
        e3z = nz / nn
        sx = x[i2, 0] + x[i3, 0] - x[i1, 0] - x[i4, 0]
        sy = x[i2, 1] + x[i3, 1] - x[i1, 1] - x[i4, 1]
        sz = x[i2, 2] + x[i3, 2] - x[i1, 2] - x[i4, 2]
        sd = sx * e3x + sy * e3y + sz * e3z
        sx -= sd * e3x
        sy -= sd * e3y
        sz -= sd * e3z
        sn = np.sqrt(sx * sx + sy * sy + sz * sz)
        e1x = sx / sn
        e1y = sy / sn
        e1z = sz / sn
        e2x = e3y * e1z - e3z * e1y
        e2y = e3z * e1x - e3x * e1z
        e2z = e3x * e1y - e3y * e1x
        # ---- local in-plane coordinates (origin node 1)
        r2x = x[i2, 0] - x[i1, 0]
        r2y = x[i2, 1] - x[i1, 1]
        r2z = x[i2, 2] - x[i1, 2]
        r4x = x[i4, 0] - x[i1, 0]
        r4y = x[i4, 1] - x[i1, 1]
        r4z = x[i4, 2] - x[i1, 2]
        xl2 = r2x * e1x + r2y * e1y + r2z * e1z
        yl2 = r2x * e2x + r2y * e2y + r2z * e2z
        xl3 = d13x * e1x + d13y * e1y + d13z * e1z
        yl3 = d13x * e2x + d13y * e2y + d13z * e2z
        xl4 = r4x * e1x + r4y * e1y + r4z * e1z
        yl4 = r4x * e2x + r4y * e2y + r4z * e2z
        a2 = xl3 * (yl4 - yl2) - (xl4 - xl2) * yl3
        if not a2 > 0.0:
            nbad += 1
            dte[e] = 0.0
            if not direct:
                for a in range(4):
                    for b in range(6):
                        fe[e, a, b] = 0.0
            continue
        area = 0.5 * a2
        ia2 = 1.0 / a2
        bx1 = (yl2 - yl4) * ia2
        bx2 = yl3 * ia2
        bx3 = (yl4 - yl2) * ia2
        bx4 = -yl3 * ia2
        by1 = (xl4 - xl2) * ia2
        by2 = -xl3 * ia2
        by3 = (xl2 - xl4) * ia2
        by4 = xl3 * ia2
        # ---- deformation gradient from the reference gradients (x1 local = 0)
        F11 = xl2 * eref[e, 1] + xl3 * eref[e, 2] + xl4 * eref[e, 3]
        F12 = xl2 * eref[e, 5] + xl3 * eref[e, 6] + xl4 * eref[e, 7]
        F21 = yl2 * eref[e, 1] + yl3 * eref[e, 2] + yl4 * eref[e, 3]
        F22 = yl2 * eref[e, 5] + yl3 * eref[e, 6] + yl4 * eref[e, 7]
        Fst[e, 0] = F11
        Fst[e, 1] = F12
        Fst[e, 2] = F21
        Fst[e, 3] = F22
        m = emat[e]
        props = mprops[m]
        ca = eref[e, REF_CA]
        sa = eref[e, REF_SA]
        t0 = eref[e, REF_T0]
        N11, N22, N12, tcur, cfac = membrane_resultant(mlaw[m], props, cx, cy, coff, F11, F12, F21,
                                                       F22, ca, sa, t0, hist[e], dt_prev)
        Nm[e, 0] = N11
        Nm[e, 1] = N22
        Nm[e, 2] = N12
        thick[e] = tcur
        # fibre coverage of a ply whose tows spread apart (a directional law, area A > A0
        # by its thickness law): the tows keep their thickness t0 and cover A0 / A of
        # the element, so its out-of-plane stiffness (bending, transverse shear) and its
        # hourglass resistance are the tows' times A0 / A, and the element's total stays
        # that of its tows. With t0 over the whole area they grew as A / A0 against the
        # nodes' fixed masses: a tow spread 18x would have about 1/2 of the step
        # estimate's critical step (tests/test_afp_ud.py)
        cover = 1.0
        if props[CWOUT] > 0.0 and props[TEXP] > 0.0 and tcur > 0.0:
            jarea = area_ratio(t0, tcur, props[TEXP])
            if jarea > 1.0:
                cover = 1.0 / jarea
        # ---- local nodal velocities and spins
        v1x = v[i1, 0] * e1x + v[i1, 1] * e1y + v[i1, 2] * e1z
        v2x = v[i2, 0] * e1x + v[i2, 1] * e1y + v[i2, 2] * e1z
        v3x = v[i3, 0] * e1x + v[i3, 1] * e1y + v[i3, 2] * e1z
        v4x = v[i4, 0] * e1x + v[i4, 1] * e1y + v[i4, 2] * e1z
        v1y = v[i1, 0] * e2x + v[i1, 1] * e2y + v[i1, 2] * e2z
        v2y = v[i2, 0] * e2x + v[i2, 1] * e2y + v[i2, 2] * e2z
        v3y = v[i3, 0] * e2x + v[i3, 1] * e2y + v[i3, 2] * e2z
        v4y = v[i4, 0] * e2x + v[i4, 1] * e2y + v[i4, 2] * e2z
        v1z = v[i1, 0] * e3x + v[i1, 1] * e3y + v[i1, 2] * e3z
        v2z = v[i2, 0] * e3x + v[i2, 1] * e3y + v[i2, 2] * e3z
        v3z = v[i3, 0] * e3x + v[i3, 1] * e3y + v[i3, 2] * e3z
        v4z = v[i4, 0] * e3x + v[i4, 1] * e3y + v[i4, 2] * e3z
        w1x = w[i1, 0] * e1x + w[i1, 1] * e1y + w[i1, 2] * e1z
        w2x = w[i2, 0] * e1x + w[i2, 1] * e1y + w[i2, 2] * e1z
        w3x = w[i3, 0] * e1x + w[i3, 1] * e1y + w[i3, 2] * e1z
        w4x = w[i4, 0] * e1x + w[i4, 1] * e1y + w[i4, 2] * e1z
        w1y = w[i1, 0] * e2x + w[i1, 1] * e2y + w[i1, 2] * e2z
        w2y = w[i2, 0] * e2x + w[i2, 1] * e2y + w[i2, 2] * e2z
        w3y = w[i3, 0] * e2x + w[i3, 1] * e2y + w[i3, 2] * e2z
        w4y = w[i4, 0] * e2x + w[i4, 1] * e2y + w[i4, 2] * e2z
        # ---- bending and transverse shear rates
        kxx = bx1 * w1y + bx2 * w2y + bx3 * w3y + bx4 * w4y
        kyy = -(by1 * w1x + by2 * w2x + by3 * w3x + by4 * w4x)
        kxy = (by1 * w1y + by2 * w2y + by3 * w3y + by4 * w4y
               - bx1 * w1x - bx2 * w2x - bx3 * w3x - bx4 * w4x)
        gxz = (bx1 * v1z + bx2 * v2z + bx3 * v3z + bx4 * v4z
               + 0.25 * (w1y + w2y + w3y + w4y))
        gyz = (by1 * v1z + by2 * v2z + by3 * v3z + by4 * v4z
               - 0.25 * (w1x + w2x + w3x + w4x))
        # current fibre direction in the element frame: a = F a0 / |F a0|
        fx = F11 * ca + F12 * sa
        fy = F21 * ca + F22 * sa
        fn = np.sqrt(fx * fx + fy * fy)
        c = fx / fn
        s = fy / fn
        cc = c * c
        ss = s * s
        cs = c * s
        # bending: rotate the curvature increment to the fibre frame, D there, back
        dt3 = dt_prev * t0 * t0 * t0 / 12.0 * cover
        k1 = cc * kxx + ss * kyy + cs * kxy
        k2 = ss * kxx + cc * kyy - cs * kxy
        k12 = -2.0 * cs * kxx + 2.0 * cs * kyy + (cc - ss) * kxy
        m1 = dt3 * (props[DB11] * k1 + props[DB12] * k2)
        m2 = dt3 * (props[DB12] * k1 + props[DB22] * k2)
        m12 = dt3 * props[DB66] * k12
        mom[e, 0] += cc * m1 + ss * m2 - 2.0 * cs * m12
        mom[e, 1] += ss * m1 + cc * m2 + 2.0 * cs * m12
        mom[e, 2] += cs * (m1 - m2) + (cc - ss) * m12
        # transverse shear in the fibre frame
        kst = eref[e, REF_SHEAR] * t0 * dt_prev * cover
        g1 = c * gxz + s * gyz
        g2 = -s * gxz + c * gyz
        q1 = kst * props[G13] * g1
        q2 = kst * props[G23] * g2
        qs[e, 0] += c * q1 - s * q2
        qs[e, 1] += s * q1 + c * q2
        mxx = mom[e, 0]
        myy = mom[e, 1]
        mxy = mom[e, 2]
        qx = qs[e, 0]
        qy = qs[e, 1]
        # ---- hourglass
        Q1 = 0.0
        Q2 = 0.0
        Q3 = 0.0
        Q4 = 0.0
        Q5 = 0.0
        ga1 = 0.0
        ga2 = 0.0
        ga3 = 0.0
        ga4 = 0.0
        if not tri:
            hx = -xl2 + xl3 - xl4
            hy = -yl2 + yl3 - yl4
            ga1 = 0.25 * (1.0 - hx * bx1 - hy * by1)
            ga2 = 0.25 * (-1.0 - hx * bx2 - hy * by2)
            ga3 = 0.25 * (1.0 - hx * bx3 - hy * by3)
            ga4 = 0.25 * (-1.0 - hx * bx4 - hy * by4)
            qd1 = ga1 * v1x + ga2 * v2x + ga3 * v3x + ga4 * v4x
            qd2 = ga1 * v1y + ga2 * v2y + ga3 * v3y + ga4 * v4y
            qd3 = ga1 * v1z + ga2 * v2z + ga3 * v3z + ga4 * v4z
            qd4 = ga1 * w1x + ga2 * w2x + ga3 * w3x + ga4 * w4x
            qd5 = ga1 * w1y + ga2 * w2y + ga3 * w3y + ga4 * w4y
            bb = (bx1 * bx1 + bx2 * bx2 + bx3 * bx3 + bx4 * bx4
                  + by1 * by1 + by2 * by2 + by3 * by3 + by4 * by4)
            p = epart[e]
            ehg = props[EHG]
            km = phg[p, 1] * ehg * t0 * area * bb * 0.125 * cover
            kw = phg[p, 2] * eref[e, REF_SHEAR] * props[G13] * t0 * t0 * t0 * bb / 12.0 * cover
            # rotation modes are bending-like: their stiffness follows the bending moduli
            # (for elastic laws the same as EHG; for an AFP ply the fibre bending modulus,
            # not the soft matrix one, which left a hanging tow free to sag in hourglass)
            kr = (phg[p, 3] * max(props[DB11], props[DB22]) * t0 * t0 * t0 * area * bb / 192.0
                  * cover)
            Q1 = hgq[e, 0]
            Q2 = hgq[e, 1]
            Q3 = hgq[e, 2]
            Q4 = hgq[e, 3]
            Q5 = hgq[e, 4]
            # membrane modes: along the fibre with EHG1 (when the law gives one), across with EHG
            kf = (phg[p, 1] * props[EHG1] * t0 * area * bb * 0.125 * cover if props[EHG1] > 0.0
                  else km)
            fca = eref[e, REF_CA]
            fsa = eref[e, REF_SA]
            qf = fca * qd1 + fsa * qd2
            qt = fca * qd2 - fsa * qd1
            if phg[p, 0] == 0.0:
                hgq[e, 0] += (fca * kf * qf - fsa * km * qt) * dt_prev
                hgq[e, 1] += (fsa * kf * qf + fca * km * qt) * dt_prev
                hgq[e, 2] += kw * qd3 * dt_prev
                hgq[e, 3] += kr * qd4 * dt_prev
                hgq[e, 4] += kr * qd5 * dt_prev
            else:
                # viscous: a fraction (the coefficient) of critical damping 2 sqrt(k m)
                mn = 0.25 * eref[e, REF_RHO] * t0 * area
                inn = mn * (0.125 * area + t0 * t0 / 12.0)
                cf = 2.0 * np.sqrt(kf * phg[p, 1] * mn) * qf
                cm = 2.0 * np.sqrt(km * phg[p, 1] * mn) * qt
                hgq[e, 0] = fca * cf - fsa * cm
                hgq[e, 1] = fsa * cf + fca * cm
                hgq[e, 2] = 2.0 * np.sqrt(kw * phg[p, 2] * mn) * qd3
                hgq[e, 3] = 2.0 * np.sqrt(kr * phg[p, 3] * inn) * qd4
                hgq[e, 4] = 2.0 * np.sqrt(kr * phg[p, 3] * inn) * qd5
            if phg[p, 0] == 0.0:
                # stiffness form: work of the mean force over the step (exact spring energy)
                dehg += 0.5 * ((Q1 + hgq[e, 0]) * qd1 + (Q2 + hgq[e, 1]) * qd2 + (Q3 + hgq[e, 2]) * qd3
                               + (Q4 + hgq[e, 3]) * qd4 + (Q5 + hgq[e, 4]) * qd5) * dt_prev
            Q1 = hgq[e, 0]
            Q2 = hgq[e, 1]
            Q3 = hgq[e, 2]
            Q4 = hgq[e, 3]
            Q5 = hgq[e, 4]
            if phg[p, 0] != 0.0:
                dehg += (Q1 * qd1 + Q2 * qd2 + Q3 * qd3 + Q4 * qd4 + Q5 * qd5) * dt_prev
        # ---- internal nodal forces (local) and scatter to the element force array
        for a in range(4):
            if a == 0:
                bxa, bya, ga = bx1, by1, ga1
            elif a == 1:
                bxa, bya, ga = bx2, by2, ga2
            elif a == 2:
                bxa, bya, ga = bx3, by3, ga3
            else:
                bxa, bya, ga = bx4, by4, ga4
            fxl = area * (bxa * N11 + bya * N12) + Q1 * ga
            fyl = area * (bya * N22 + bxa * N12) + Q2 * ga
            fzl = area * (bxa * qx + bya * qy) + Q3 * ga
            mxl = area * (-bya * myy - bxa * mxy - 0.25 * qy) + Q4 * ga
            myl = area * (bxa * mxx + bya * mxy + 0.25 * qx) + Q5 * ga
            g0 = fxl * e1x + fyl * e2x + fzl * e3x
            g1 = fxl * e1y + fyl * e2y + fzl * e3y
            g2 = fxl * e1z + fyl * e2z + fzl * e3z
            g3 = mxl * e1x + myl * e2x
            g4 = mxl * e1y + myl * e2y
            g5 = mxl * e1z + myl * e2z
            if direct:
                na = conn[e, a]
                fint[na, 0] += g0
                fint[na, 1] += g1
                fint[na, 2] += g2
                fint[na, 3] += g3
                fint[na, 4] += g4
                fint[na, 5] += g5
            else:
                fe[e, a, 0] = g0
                fe[e, a, 1] = g1
                fe[e, a, 2] = g2
                fe[e, a, 3] = g3
                fe[e, a, 4] = g4
                fe[e, a, 5] = g5
        # ---- stable time step: characteristic length / plane-stress wave speed
        l1 = xl2 * xl2 + yl2 * yl2
        l2 = (xl3 - xl2) ** 2 + (yl3 - yl2) ** 2
        l3 = (xl4 - xl3) ** 2 + (yl4 - yl3) ** 2
        l4 = xl4 * xl4 + yl4 * yl4
        lmax = np.sqrt(max(max(l1, l2), max(l3, l4)))
        lc = a2 / lmax if tri else area / lmax
        if tri or props[CWOUT] <= 0.0:
            dte[e] = lc * np.sqrt(eref[e, REF_RHO] / (props[CWAVE] * cfac))
        else:
            # one stiff direction: the fibre term's own eigenvalue, which a shear of
            # the tows along the fibres leaves as it is (see slots.CWIN)
            sf = ((bx1 * c + by1 * s) ** 2 + (bx2 * c + by2 * s) ** 2
                  + (bx3 * c + by3 * s) ** 2 + (bx4 * c + by4 * s) ** 2)
            # out of plane, the transverse shear: a w mode (kappa G lambda_max(sum b b^T))
            # and the rotation mode (2 kappa G A / (A0 ai): its stiffness kappa G t0 A
            # grows with the current area, its nodal inertias m ai / 8 with ai, which
            # advance raises as the element spreads), which add up in the mode that
            # moves both (measured up to 2.7: the 3)
            sxx = bx1 * bx1 + bx2 * bx2 + bx3 * bx3 + bx4 * bx4
            syy = by1 * by1 + by2 * by2 + by3 * by3 + by4 * by4
            sxy = bx1 * by1 + bx2 * by2 + bx3 * by3 + bx4 * by4
            lw = 0.5 * (sxx + syy) + np.sqrt(0.25 * (sxx - syy) ** 2 + sxy * sxy)
            xout = props[CWOUT] * eref[e, REF_SHEAR] * (
                lw + 3.0 * cover * area / (eref[e, REF_A0] * ai[e]))
            xin = (props[CWAVE] * cfac * sf + props[CWIN] / (lc * lc)
                   + phg[epart[e], 1] * max(props[EHG1], props[EHG]) * (sxx + syy) * 0.03125)
            dte[e] = np.sqrt(eref[e, REF_RHO] / max(xin, xout))
        # ---- the serial pass's candidates (see the docstring) and the chunk's step
        de = dte[e]
        cand = False
        if ms_dt > 0.0 and dt_scale * de < ms_dt:
            cand = True
            de = ms_dt / dt_scale
        if not tri and props[CWOUT] > 0.0 and tcur > 0.0 and props[TEXP] > 0.0:
            if (area_ratio(t0, tcur, props[TEXP]) * eref[e, REF_A0]
                    > ai[e] * (1.0 + AREA_FOLLOW_STEP)):
                cand = True
        if cand:
            ecand[chunk_ptr[k] + nk] = e
            nk += 1
        if de < dk:
            dk = de
            ek = e
    chunk_red[k, 0] = nk
    chunk_red[k, 1] = dk
    chunk_red[k, 2] = ek
    return dehg, nbad


@kernel
def area_ratio(t0, t, texp):
    """A / A0 of an element from its thickness t by the law t = t0 (A / A0)^-texp (texp > 0)."""
    j = t0 / t
    if texp != 1.0:          # (afp_ud: 1; no pow in the time loop)
        j = j ** (1.0 / texp)
    return j


@kernel
def _zero_rows(a):
    """a[:, :] = 0 as a plain loop (an array expression in a parallel kernel is a parallel
    launch)."""
    for i in range(a.shape[0]):
        for j in range(a.shape[1]):
            a[i, j] = 0.0
