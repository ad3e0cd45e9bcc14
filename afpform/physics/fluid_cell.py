"""Fluid cells (kernels): closed gas volumes bounded by shells and rigid walls.

A cell's boundary is a set of shell elements and rigid-tool triangles whose normals,
times their sign, point out of the gas. The enclosed volume is the flux of x / 3,

    V = 1/3 sum_faces c . S,   c = mean of the face's nodes,  S = (d13 x d24) / 2,

which is exact for bilinear quads (x = c + a xi + b eta + d xi eta gives
int x . (x_xi x x_eta) = 4 c . (a x b) and S = 4 a x b) and for flat triangles. The
pressure acts as the follower load consistent with that volume, f_i = p dV/dx_i:

    quad:      f_i = p (a x b + xi_i/3 a x d + eta_i/3 d x b)   (int N_i n dA, exact)
    triangle:  f_i = p S / 3

so the work the gas does on the shells is exactly sum p dV (second order in time).

Pressure (gauge, p - p_ambient, in the deck's stress unit) comes from one of:
  prescribed   p = value * curve(t)
  isothermal   p_abs = m R T / V                       (T fixed)
  adiabatic    p_abs = (gamma - 1) U / V,  dU = mdot c_p T_in dt - p_abs dV
               (U the gas's internal energy, c_p = gamma R / (gamma - 1); with no inflow
               this is p V^gamma = const); the update is trapezoidal in p and exact in U
with the gas mass m(t) = m0 + int mdot dt, mdot = rate * curve(t), cut while the gauge
pressure is at or above max_pressure (a regulator). An open cell (its free edge held) has
the volume initial_volume + the volume its shells sweep (FP_VOFF = initial_volume - the
flux volume at the start): a bladder fed from a reservoir.

Time levels: the state in fc_st always belongs to the current positions; the loop updates
it at the end of each step (update_cells, x^{n+1}, t^{n+1}) and the next step loads the
shells with it (apply_cell_pressure); the build sets the initial state.

Arrays (deck units):
  fc_elem (k,) int64 shell elements, fc_esign (k,) +-1, fc_ecell (k,) int64 cell
  fc_tri (j,) int64 rigid triangles (rows of rig_tri), fc_tsign (j,), fc_tcell (j,)
  fc_node (m,) int64 nodes of each cell's shells, fc_ncell (m,) their cell
  fc_par (nc, NFP) FP_* parameters, fc_code (nc, NFC) int64 FC_* codes (the law and the
  curve ids, -1: none); fc_st (nc, NFS) FS_* state (updated in the loop)
"""

import numpy as np

from .curves import curve_value
from .jit import kernel
from .loads import area_vector

MODE_PRESCRIBED, MODE_ISOTHERMAL, MODE_ADIABATIC = 0, 1, 2
(FP_VALUE, FP_PAMB, FP_R, FP_T, FP_GAMMA, FP_RATE, FP_VOFF, FP_PMAX) = range(8)
NFP = 8
# the law (MODE_*), the pressure's curve and the inflow's curve
FC_MODE, FC_CURVE, FC_RCURVE = range(3)
NFC = 3
(FS_V, FS_P, FS_M, FS_U, FS_W, FS_MDOT, FS_PABS, FS_VSHELL, FS_OMEGA2) = range(9)
NFS = 9


@kernel
def face_flux(x, i1, i2, i3, i4):
    """c . S of one face (3 V contributed), S = (d13 x d24)/2, c the mean of its nodes."""
    sx, sy, sz = area_vector(x, i1, i2, i3, i4)
    cx = 0.25 * (x[i1, 0] + x[i2, 0] + x[i3, 0] + x[i4, 0])
    cy = 0.25 * (x[i1, 1] + x[i2, 1] + x[i3, 1] + x[i4, 1])
    cz = 0.25 * (x[i1, 2] + x[i2, 2] + x[i3, 2] + x[i4, 2])
    return cx * sx + cy * sy + cz * sz


@kernel
def cell_volumes(conn, x, rig_tri, rig_x, fc_elem, fc_esign, fc_ecell, fc_tri, fc_tsign,
                 fc_tcell, vol, vshell):
    """vol (nc,) = enclosed volume of each cell; vshell (nc,) = the shells' share of it."""
    for c in range(vol.shape[0]):
        vol[c] = 0.0
        vshell[c] = 0.0
    for k in range(fc_elem.shape[0]):
        e = fc_elem[k]
        f = fc_esign[k] * face_flux(x, conn[e, 0], conn[e, 1], conn[e, 2], conn[e, 3]) / 3.0
        vol[fc_ecell[k]] += f
        vshell[fc_ecell[k]] += f
    for k in range(fc_tri.shape[0]):
        t = fc_tri[k]
        i1 = rig_tri[t, 0]
        i2 = rig_tri[t, 1]
        i3 = rig_tri[t, 2]
        vol[fc_tcell[k]] += fc_tsign[k] * face_flux(rig_x, i1, i2, i3, i3) / 3.0


@kernel
def gas_pressure(fc_par, fc_code, fc_st, vol, vshell, cx, cy, coff, t, dt):
    """Advance each cell's gas from t - dt to t for the new volumes vol (nc,): mass,
    internal energy, gauge pressure and the work int p dV (see the module docstring)."""
    for c in range(fc_par.shape[0]):
        mode = fc_code[c, FC_MODE]
        v_new = vol[c]
        v_old = fc_st[c, FS_V]
        p_old = fc_st[c, FS_P]
        if mode == MODE_PRESCRIBED:
            p = fc_par[c, FP_VALUE] * curve_value(cx, cy, coff, fc_code[c, FC_CURVE], t)
            fc_st[c, FS_PABS] = p + fc_par[c, FP_PAMB]
        else:
            mdot = fc_par[c, FP_RATE] * curve_value(cx, cy, coff, fc_code[c, FC_RCURVE], t)
            if fc_par[c, FP_PMAX] > 0.0 and p_old >= fc_par[c, FP_PMAX]:
                mdot = 0.0                     # the regulator closes
            dm = 0.5 * (fc_st[c, FS_MDOT] + mdot) * dt
            fc_st[c, FS_MDOT] = mdot
            fc_st[c, FS_M] += dm
            R = fc_par[c, FP_R]
            T = fc_par[c, FP_T]
            if mode == MODE_ISOTHERMAL:
                pabs = fc_st[c, FS_M] * R * T / v_new
            else:
                g = fc_par[c, FP_GAMMA]
                dv = v_new - v_old
                cp = g * R / (g - 1.0)
                # U_new = U_old + dm cp T - (p_old + p_new)/2 dV, p_new = (g - 1) U_new / V
                u = (fc_st[c, FS_U] + dm * cp * T - 0.5 * fc_st[c, FS_PABS] * dv) / (
                    1.0 + 0.5 * (g - 1.0) * dv / v_new)
                fc_st[c, FS_U] = u
                pabs = (g - 1.0) * u / v_new
            fc_st[c, FS_PABS] = pabs
            p = pabs - fc_par[c, FP_PAMB]
        fc_st[c, FS_W] += 0.5 * (p_old + p) * (v_new - v_old)
        fc_st[c, FS_P] = p
        fc_st[c, FS_V] = v_new
        fc_st[c, FS_VSHELL] = vshell[c]


@kernel
def face_load(conn, x, e, p, f):
    """Add p dV/dx of the face of element e to f (n,>=3) (see the module docstring)."""
    i1 = conn[e, 0]
    i2 = conn[e, 1]
    i3 = conn[e, 2]
    i4 = conn[e, 3]
    if i4 == i3:                          # a triangle: S / 3 on each corner
        sx, sy, sz = area_vector(x, i1, i2, i3, i3)
        fx = p * sx / 3.0
        fy = p * sy / 3.0
        fz = p * sz / 3.0
        for i in (i1, i2, i3):
            f[i, 0] += fx
            f[i, 1] += fy
            f[i, 2] += fz
        return
    # x = c + a xi + b eta + d xi eta over [-1, 1]^2
    a = 0.25 * (x[i2] + x[i3] - x[i1] - x[i4])
    b = 0.25 * (x[i3] + x[i4] - x[i1] - x[i2])
    d = 0.25 * (x[i1] - x[i2] + x[i3] - x[i4])
    ab = np.cross(a, b)
    ad = np.cross(a, d) / 3.0
    db = np.cross(d, b) / 3.0
    nodes = (i1, i2, i3, i4)
    for j in range(4):
        xi = -1.0 if (j == 0 or j == 3) else 1.0
        eta = -1.0 if j < 2 else 1.0
        n = nodes[j]
        for q in range(3):
            f[n, q] += p * (ab[q] + xi * ad[q] + eta * db[q])


@kernel
def apply_cell_pressure(conn, x, fc_elem, fc_esign, fc_ecell, fc_st, fext):
    """Add p dV/dx of every boundary shell to fext (n,6)."""
    for k in range(fc_elem.shape[0]):
        p = fc_esign[k] * fc_st[fc_ecell[k], FS_P]
        if p != 0.0:
            face_load(conn, x, fc_elem[k], p, fext)


@kernel
def gas_frequencies(conn, x, mass, fc_elem, fc_esign, fc_ecell, fc_node, fc_ncell, fc_par,
                    fc_code, fc_st, g):
    """fc_st[:, FS_OMEGA2] = the square of the highest frequency the gas adds, for the time
    step: the gas stiffness K = (gamma p / V) dV/dx dV/dx^T has rank one, so the largest
    eigenvalue of M^-1 K is (gamma p / V) sum_i |dV/dx_i|^2 / m_i (gamma = 1 for the
    isothermal law, 0 for a prescribed pressure). g (n,3) is scratch."""
    for c in range(fc_par.shape[0]):
        mode = fc_code[c, FC_MODE]
        fc_st[c, FS_OMEGA2] = 0.0
        if mode == MODE_PRESCRIBED:
            continue
        for k in range(fc_node.shape[0]):
            if fc_ncell[k] == c:
                n = fc_node[k]
                g[n, 0] = 0.0
                g[n, 1] = 0.0
                g[n, 2] = 0.0
        for k in range(fc_elem.shape[0]):
            if fc_ecell[k] == c:
                face_load(conn, x, fc_elem[k], fc_esign[k], g)
        s = 0.0
        for k in range(fc_node.shape[0]):
            if fc_ncell[k] == c:
                n = fc_node[k]
                if mass[n] > 0.0:
                    s += (g[n, 0] ** 2 + g[n, 1] ** 2 + g[n, 2] ** 2) / mass[n]
        gam = fc_par[c, FP_GAMMA] if mode == MODE_ADIABATIC else 1.0
        fc_st[c, FS_OMEGA2] = gam * fc_st[c, FS_PABS] / fc_st[c, FS_V] * s


@kernel
def update_cells(fluid, nodes, conn, tables, t, dt):
    """The cells at the end of a step (x and rig_x at t): volumes, the gas from t - dt and
    its frequency. The next step loads the shells with the pressure stored here."""
    x, mass = nodes.x, nodes.mass
    rig_tri, rig_x = fluid.rig_tri, fluid.rig_x
    fc_elem, fc_esign, fc_ecell, fc_tri, fc_tsign = (fluid.fc_elem, fluid.fc_esign, fluid.fc_ecell,
                                                     fluid.fc_tri, fluid.fc_tsign)
    fc_tcell, fc_node, fc_ncell, fc_par, fc_st = (fluid.fc_tcell, fluid.fc_node, fluid.fc_ncell,
                                                  fluid.fc_par, fluid.fc_st)
    fc_code = fluid.fc_code
    fc_vol, fc_vsh, fc_g = fluid.fc_vol, fluid.fc_vsh, fluid.fc_g
    cx, cy, coff = tables.cx, tables.cy, tables.coff
    cell_volumes(conn, x, rig_tri, rig_x, fc_elem, fc_esign, fc_ecell, fc_tri, fc_tsign,
                 fc_tcell, fc_vol, fc_vsh)
    for c in range(fc_vol.shape[0]):
        fc_vol[c] += fc_par[c, FP_VOFF]
    gas_pressure(fc_par, fc_code, fc_st, fc_vol, fc_vsh, cx, cy, coff, t, dt)
    gas_frequencies(conn, x, mass, fc_elem, fc_esign, fc_ecell, fc_node, fc_ncell, fc_par,
                    fc_code, fc_st, fc_g)


def empty_cells() -> dict:
    """Model arrays of a model without fluid cells."""
    zi, zf = np.zeros(0, np.int64), np.zeros(0)
    return dict(fc_elem=zi, fc_esign=zf, fc_ecell=zi, fc_tri=zi, fc_tsign=zf, fc_tcell=zi,
                fc_node=zi, fc_ncell=zi, fc_par=np.zeros((0, NFP)),
                fc_code=np.zeros((0, NFC), np.int64))
