"""AFP ply law `afp_ud`: fibre phase + shear "parent sheet" + decoupled bending.

Kinematics from the in-plane deformation gradient F (current element frame <-
reference element frame) and the reference fibre frame a0 = (ca, sa),
b0 = (-sa, ca), so large rotations are exact and nothing is integrated in rate
form (no locking at any shear angle, no drift away from the input curves):

  fibre          lambda1 = |F a0|, a = F a0 / lambda1 (convected fibre direction)
  ud             QR of F [a0 b0] = [a b] [[lambda1, k], [0, lambda2]]: b is a turned by
                 90 deg (direction 2 stays perpendicular to the fibres), lambda2 the
                 stretch of the fibre spacing, shear angle gamma = atan(k / lambda2)
  fabric         both directions convected: b = F b0 / lambda2, gamma = asin(a . b)
  strains        eps1 = ln lambda1, eps2 = ln lambda2; thickness t = t0 / det F

Cauchy stresses in the fibre frame:
  sigma1 = E1 eps1 (or the fibre curve) in tension, Ec1 eps1 in compression
  sigma2 = curve(eps2) in tension (secant unloading to the origin once past the
           peak: damage of the tow bond), Ec2 eps2 in compression, or with a
           compression limit sc: sc tanh(Ec2 eps2 / sc) (the sheet wrinkles below the
           mesh scale instead of carrying more, docs/model.md)
  tau    = G(gamma) tan(gamma) [+ Maxwell viscous part]: the shear stress *work-conjugate
           to the shear angle* (power tau dgamma/dt per volume, the picture-frame
           definition F_m dd/dt = F_s l cos(gamma) dgamma/dt, tau = F_s / (l t)); the
           ply is incompressible (t = t0 / det F), so per current and per initial
           volume agree. Stresses follow from a stored energy W_s(gamma), W_s' = tau:
           ud (gamma = atan(k / lambda2)):
             sigma = s1 a(x)a + s2 b(x)b + tau [cos^2 (a(x)b + b(x)a) + sin cos (a(x)a - b(x)b)]
             (simple shear at fixed spacing: Cauchy sigma_ab = tau cos^2 gamma)
           fabric (gamma = asin(a . b)):
             sigma = s1 a(x)a + s2 b(x)b + tau/cos [a(x)b + b(x)a - sin (a(x)a + b(x)b)]
           Both are exactly conservative: a Cauchy shear of G tan(gamma) at fixed
           fibre spacing (the first version) pumped energy into a localised row
           whose spacing oscillated.
  coupled: true adds the isotropic parent sheet's normal stresses
           E_ps/(1-nu^2) (eps1 + nu eps2), ... with E_ps = 2 G0 (1 + nu) (the
           reference code's parasitic coupling, for comparison only)
Membrane force per current length N = t sigma.

History (hist[e, :]): 0 status (0 intact, 1 transverse separated, 2 eroded),
1 eps1, 2 eps2, 3 gamma [rad], 4 sigma1, 5 sigma2, 6 tau, 7 viscous tau (Maxwell),
8 gamma of the last step, 9 largest eps2 so far, 10 the non-local shear angle gbar [rad]
(physics.nonlocal_shear; with shear.nonlocal_length G is G(gbar)), 11 the element's tow-boundary
weakness 1 - s (section.tows, set when the state is made: sigma2 in tension is s times the
card's curve on an element that a tow boundary crosses; 0 elsewhere).
"""

from __future__ import annotations

import copy

import numpy as np

from ...deck.schema_builders import (
    array,
    curve_ref,
    enum,
    exactly_one_of,
    expected_phrase,
    nullable_number,
    number,
    obj,
    quantity,
)
from ..curves import curve_slope, curve_value
from ..jit import kernel
from .law import Law
from .slots import (
    CFAC0,
    CWAVE,
    CWIN,
    CWOUT,
    DB11,
    DB12,
    DB22,
    DB66,
    EHG,
    EHG1,
    KINEM,
    NPROP,
    RHO,
    RUPT,
    ST_ERODED,
    ST_SEPARATED,
    TEXP,
)
from .slots import G13 as sG13
from .slots import G23 as sG23

NHIST = 12
(H_STATUS, H_E1, H_E2, H_GAM, H_S1, H_S2, H_TAU, H_TAUV, H_GPREV, H_E2MAX, H_GBAR,
 H_TOWW) = range(NHIST)

# law slots
(P_E1, P_E1C, P_C1, P_C1S, P_C2, P_C2S, P_E2C, P_E2PEAK, P_SHMODE, P_CG, P_GS, P_GB, P_GLOCK,
 P_GAMLOCK, P_COUPLED, P_NU, P_G0, P_VMODEL, P_ETA, P_N, P_LAMBDA, P_ETAINF, P_GV, P_SEPMODE,
 P_SEPSTRAIN, P_BIMOD, P_E2T, P_E2CLIM, P_NLOC) = range(12, 41)
VISC = {"none": 0, "constant": 1, "power_law": 2, "cross": 3}   # VISCOSITY_MODELS -> code
SEP = {"none": 0, "zero_transverse": 1, "erode": 2}


def reference_table_to_G(cos_phi, g_cos_phi):
    """Convert the reference code's (cos phi, G cos phi) table to (gamma [deg], G).

    cos phi = sin gamma, so gamma = asin(cos phi) and G = (G cos phi) / cos phi; at
    cos phi = 0 the ratio is undefined and takes the value of the next point.
    """
    c = np.asarray(cos_phi, dtype=float)
    gc = np.asarray(g_cos_phi, dtype=float)
    gam = np.degrees(np.arcsin(c))
    G = np.empty_like(c)
    nz = c > 0
    G[nz] = gc[nz] / c[nz]
    if not nz.all():
        first = np.flatnonzero(nz)[0]
        G[~nz] = G[first]
    return gam, G


E1_BAND = 1e-4     # strain band of the fibre's tension/compression transition
E2_BAND = 1e-3     # strain band of the transverse tension/compression transition


def pack(card: dict, ctx) -> np.ndarray:
    """afp_ud card (validated deck dict) -> props row; ctx registers curves (see PackContext)."""
    row = np.zeros(NPROP)
    fib, tr, sh, be = card["fibre"], card["transverse"], card["shear"], card["bending"]
    E1 = float(fib["E1"])
    row[RHO] = float(card["density"])
    row[P_E1] = E1
    row[P_E1C] = float(fib.get("compression_modulus") or 0.01 * E1)
    row[P_C1] = ctx.curve(fib.get("curve")) if fib.get("curve") is not None else -1
    row[P_C1S] = 1.0
    # Time-step factor for a bimodular fibre: central differences over a force with a
    # stiffness kink (E1 in tension, Ec1 << E1 in compression) went unstable at 0.9 of
    # the nominal step in a localising ply and stayed stable at <= 0.79, so such a law
    # asks for a step shorter by 1/sqrt(1.3) (the wave modulus is scaled by 1.3).
    row[P_BIMOD] = 1.3 if row[P_E1C] < 0.5 * E1 else 1.0
    row[CFAC0] = row[P_BIMOD]
    # transverse curve (stress vs log strain)
    x2, y2 = ctx.curve_xy(tr["curve"])
    y2 = y2 * float(tr.get("scale", 1.0))
    row[P_C2] = ctx.add(x2, y2)
    row[P_C2S] = 1.0
    slope0 = (y2[1] - y2[0]) / (x2[1] - x2[0]) if len(x2) > 1 and x2[0] <= 0.0 else (
        y2[0] / x2[0] if x2[0] > 0 else 0.0)
    row[P_E2C] = float(tr.get("compression_modulus") or slope0)
    row[P_E2T] = slope0
    row[P_E2CLIM] = float(tr.get("compression_limit") or 0.0)
    row[P_E2PEAK] = float(x2[int(np.argmax(y2))])
    # shear
    gscale = float(sh.get("scale", 1.0))
    if sh.get("bilinear"):
        bl = sh["bilinear"]
        row[P_SHMODE] = 1
        row[P_GB] = float(bl["G"]) * gscale
        row[P_GLOCK] = float(bl["G_lock"]) * gscale
        row[P_GAMLOCK] = np.radians(float(bl["gamma_lock"]))
        G0 = row[P_GB]
    else:
        if sh.get("reference_table"):
            rt = sh["reference_table"]
            gdeg, G = reference_table_to_G(rt["cos_phi"], rt["G_cos_phi"])
        else:
            gdeg, G = ctx.curve_xy(sh["curve"])
        G = np.asarray(G, float) * gscale
        row[P_SHMODE] = 0
        row[P_CG] = ctx.add(np.radians(gdeg), G)
        G0 = float(G[0])
    row[P_GS] = 1.0
    row[P_G0] = G0
    row[P_COUPLED] = 1.0 if card.get("coupled") else 0.0
    row[P_NU] = float(sh.get("poisson", 0.3))
    visc = sh.get("viscosity") or {}
    row[P_VMODEL] = VISC[visc.get("model") or "none"]
    row[P_ETA] = float(visc.get("eta") or visc.get("K") or 0.0)
    row[P_N] = float(visc.get("n") or 1.0)
    row[P_LAMBDA] = float(visc.get("lambda") or 0.0)
    row[P_ETAINF] = float(visc.get("eta_inf") or 0.0)
    row[P_GV] = float(visc.get("modulus") or 10.0 * max(G0, 1e-30))
    row[P_NLOC] = float(sh.get("nonlocal_length") or 0.0)
    sep = card.get("separation") or {}
    row[P_SEPMODE] = SEP[sep.get("mode") or "none"]
    row[P_SEPSTRAIN] = float(sep.get("strain") or 0.3)
    # common slots: time step and hourglass from the stiffest in-plane modulus
    e2max = float(np.max(np.diff(y2) / np.diff(x2))) if len(x2) > 1 else row[P_E2C]
    row[CWAVE] = max(E1, e2max, row[P_E2C], 2.0 * G0 * (1 + row[P_NU]) if row[P_COUPLED] else 0.0)
    row[EHG] = max(e2max, row[P_E2C], G0)     # hourglass across the fibres: the matrix
    # along them: the geometric mean of fibre and matrix moduli. With the matrix value a
    # hanging tow buckled into membrane hourglass; with the fibre value the picture frame
    # locked (hourglass took 30 % of the work, 4x the machine force)
    row[EHG1] = np.sqrt(E1 * row[EHG])
    # bending in the fibre frame
    t = ctx.thickness
    if be.get("E1") is not None:
        Eb1, Eb2 = float(be["E1"]), float(be["E2"])
    else:
        Eb1, Eb2 = 12.0 * float(be["B1"]) / t ** 3, 12.0 * float(be["B2"]) / t ** 3
    nub = float(be.get("nu12") or 0.0)
    row[DB11], row[DB22] = Eb1, Eb2
    row[DB12] = nub * Eb2
    # Twisting and transverse shear default to the along-fibre bending modulus / 2:
    # with matrix-level values (E2 / 2) the one-point shell has near-free twist and
    # transverse-shear modes, and a self-weight cantilever sways sideways and sags
    # ~40 % too far (tests/test_afp_ud.py); the user can set bending.G12.
    row[DB66] = float(be.get("G12") or 0.5 * Eb1)
    f = float(card.get("transverse_shear_factor", 1.0))
    row[sG13] = f * Eb1 / 2.0
    row[sG23] = f * Eb1 / 2.0
    # the step must also hold the transverse-shear / rotation modes: with E1 near the
    # transverse shear modulus the in-plane step is too long for them (kappa G13 / E1 of
    # about 0.7 is unstable); with 2 G13 in the wave modulus it holds (tests/test_afp_ud.py).
    # The card's E1 (20 GPa) and the decks' 2.5 GPa are above 2 G13: their step is unchanged
    row[CWAVE] = max(row[CWAVE], 2.0 * max(row[sG13], row[sG23]))
    # directional step (slots.CWIN): the fibre term apart from the rest, whose in-plane moduli
    # are the matrix's and whose out-of-plane modes are the transverse shear's. The fibre term
    # keeps its eigenvalue when the tows shear along the fibres; the altitude estimate of
    # CWAVE alone fell as cos(gamma) (tests/test_afp_ud.py)
    row[CWIN] = max(e2max, row[P_E2C], G0, 2.0 * G0 * (1 + row[P_NU]) if row[P_COUPLED] else 0.0)
    row[CWOUT] = max(row[sG13], row[sG23], np.finfo(float).tiny)   # > 0: directional
    row[TEXP] = 1.0                      # incompressible: t = t0 / det F
    row[KINEM] = 1.0 if card.get("kinematics") == "fabric" else 0.0
    row[RUPT] = float(card.get("rupture_strain", 0.10))
    return row


@kernel
def _step_weight(e, band):
    """(1 + tanh(e / band)) / 2, the smooth step from 0 to 1 over |e| ~ band, written as the
    logistic 1 / (1 + exp(-2 e / band)): the same function, one exp instead of a tanh (a
    third of the cost; exp overflows to inf for e << -band, which gives 0 exactly)."""
    return 1.0 / (1.0 + np.exp(-2.0 * e / band))


@kernel
def _shear_modulus(props, cx, cy, coff, gam):
    """G(|gamma|) from the curve (x in rad) or the bilinear law."""
    g = abs(gam)
    if props[P_SHMODE] == 1.0:
        return props[P_GB] if g <= props[P_GAMLOCK] else props[P_GLOCK]
    return props[P_GS] * curve_value(cx, cy, coff, int(props[P_CG]), g)


@kernel
def _transverse_compression(props, e2):
    """Compressive sigma2 [stress] of the log strain e2 < 0: Ec2 e2, or with a compression
    limit sc > 0 the saturating sc tanh(Ec2 e2 / sc) (slope Ec2 at 0, |sigma2| < sc; a
    function of e2 alone, so conservative)."""
    sc = props[P_E2CLIM]
    if sc > 0.0:
        return sc * np.tanh(props[P_E2C] * e2 / sc)
    return props[P_E2C] * e2


@kernel
def _viscosity(props, rate):
    """Shear viscosity eta(rate) of the Maxwell branch [stress * time]."""
    m = props[P_VMODEL]
    r = abs(rate)
    if m == 1.0:
        return props[P_ETA]
    if m == 2.0:
        return props[P_ETA] * max(r, 1e-30) ** (props[P_N] - 1.0)
    if m == 3.0:
        return props[P_ETAINF] + (props[P_ETA] - props[P_ETAINF]) / (
            1.0 + (props[P_LAMBDA] * r) ** (1.0 - props[P_N]))
    return 0.0


@kernel
def afp_membrane(props, cx, cy, coff, F11, F12, F21, F22, ca, sa, t0, h, dt):
    """Membrane force per current length (N11, N22, N12), thickness, time-step factor."""
    ax = F11 * ca + F12 * sa
    ay = F21 * ca + F22 * sa
    l1 = np.sqrt(ax * ax + ay * ay)
    ux = ax / l1
    uy = ay / l1
    bx = -F11 * sa + F12 * ca
    by = -F21 * sa + F22 * ca
    fabric = props[KINEM] == 1.0
    if fabric:
        l2 = np.sqrt(bx * bx + by * by)
        vx = bx / l2
        vy = by / l2
        sg = ux * vx + uy * vy                 # cos of the fibre angle = sin(gamma)
        gam = np.arcsin(min(1.0, max(-1.0, sg)))
        cg = np.sqrt(max(1.0 - sg * sg, 1e-12))
        tg = np.tan(gam)
        sgam = sg
    else:
        k = bx * ux + by * uy
        l2 = -bx * uy + by * ux
        vx = -uy
        vy = ux
        # cos, sin and tan of gamma from the triangle (k, l2): no trigonometric calls;
        # l2 = J / l1 > 0 in an element that is not inverted, where atan(k / l2) is
        # atan2(k, l2) at half its cost
        rg = np.sqrt(k * k + l2 * l2)
        cg = l2 / rg
        sgam = k / rg
        tg = k / l2
        gam = np.arctan(tg) if l2 > 0.0 else np.arctan2(k, l2)
        sg = 0.0
    J = F11 * F22 - F12 * F21
    e1 = np.log(l1)
    e2 = np.log(l2)
    status = h[H_STATUS]
    # fibre phase
    c1 = int(props[P_C1])
    if c1 < 0:
        # the tension/compression kink smoothed over |e1| ~ E1_BAND: s1 = E(e1) e1 with E
        # blending Ec1 -> E1 (a sharp kink pumped energy into a hanging tow whose fibres
        # chatter about zero strain)
        wgt = _step_weight(e1, E1_BAND)
        s1 = (props[P_E1C] + (props[P_E1] - props[P_E1C]) * wgt) * e1
    elif e1 >= 0.0:
        s1 = curve_value(cx, cy, coff, c1, e1)
    else:
        s1 = props[P_E1C] * e1
    # transverse: curve in tension with secant unloading once past the peak
    e2max = max(h[H_E2MAX], e2)
    h[H_E2MAX] = e2max
    c2 = int(props[P_C2])
    if props[P_SEPMODE] > 0.0 and status == 0.0 and e2 > props[P_SEPSTRAIN]:
        status = ST_SEPARATED if props[P_SEPMODE] == 1.0 else ST_ERODED
        h[H_STATUS] = status
    if e2 >= 0.0:
        if status >= ST_SEPARATED:
            s2 = 0.0
        elif e2 < e2max and e2max > props[P_E2PEAK]:
            s2 = curve_value(cx, cy, coff, c2, e2max) * e2 / e2max
        else:
            s2 = curve_value(cx, cy, coff, c2, e2)
        s2 *= 1.0 - h[H_TOWW]                     # a tow boundary crosses the element
    else:
        s2 = props[P_E2T] * e2                    # the curve's initial slope continued
    if e2 < 8.0 * E2_BAND:
        # a compression modulus above the curve's initial slope (a compacted laminate)
        # joins the tension curve smoothly over |e2| ~ E2_BAND (as the fibre kink: a sharp
        # one feeds energy into plies whose matrix strain chatters about zero); with the
        # default compression modulus (that slope) nothing changes
        wgt = _step_weight(e2, E2_BAND)
        s2 = wgt * s2 + (1.0 - wgt) * _transverse_compression(props, e2)
    # shear: elastic part from the total angle, Maxwell viscous part from its rate
    # the secant modulus at the neighbourhood's mean angle (physics.nonlocal_shear) when the
    # card has a nonlocal_length, else at the element's own
    gmod = h[H_GBAR] if props[P_NLOC] > 0.0 else gam
    tau = _shear_modulus(props, cx, cy, coff, gmod) * tg
    tv = h[H_TAUV]
    if props[P_VMODEL] > 0.0 and dt > 0.0:
        rate = (gam - h[H_GPREV]) / dt
        eta = _viscosity(props, rate)
        if eta > 0.0:
            trel = eta / props[P_GV]
            dec = np.exp(-dt / trel)
            tv = tv * dec + eta * rate * (1.0 - dec)
        else:
            tv = 0.0
    h[H_TAUV] = tv
    h[H_GPREV] = gam
    tau += tv
    if props[P_COUPLED] == 1.0:
        nu = props[P_NU]
        eps = 2.0 * props[P_G0] * (1.0 + nu) / (1.0 - nu * nu)
        s1 += eps * (e1 + nu * e2)
        s2 += eps * (e2 + nu * e1)
    h[H_E1] = e1
    h[H_E2] = e2
    h[H_GAM] = gam
    h[H_S1] = s1
    h[H_S2] = s2
    h[H_TAU] = tau
    t = t0 / J
    # sigma in the element frame
    uu11 = ux * ux
    uu22 = uy * uy
    uu12 = ux * uy
    vv11 = vx * vx
    vv22 = vy * vy
    vv12 = vx * vy
    uv11 = 2.0 * ux * vx
    uv22 = 2.0 * uy * vy
    uv12 = ux * vy + vx * uy
    if fabric:
        tf = tau / cg
        S11 = s1 * uu11 + s2 * vv11 + tf * (uv11 - sg * (uu11 + vv11))
        S22 = s1 * uu22 + s2 * vv22 + tf * (uv22 - sg * (uu22 + vv22))
        S12 = s1 * uu12 + s2 * vv12 + tf * (uv12 - sg * (uu12 + vv12))
    else:
        # conservative UD shear: W_s'(gamma) = tau with gamma = atan(k / lambda2) gives
        # sigma_ab = tau cos^2, sigma_aa = +tau sin cos, sigma_bb = -tau sin cos
        sc = tau * sgam * cg
        ts = tau * cg * cg
        S11 = (s1 + sc) * uu11 + (s2 - sc) * vv11 + ts * uv11
        S22 = (s1 + sc) * uu22 + (s2 - sc) * vv22 + ts * uv22
        S12 = (s1 + sc) * uu12 + (s2 - sc) * vv12 + ts * uv12
    cfac = props[P_BIMOD]
    if c1 >= 0 and e1 > 0.0:
        cfac = max(cfac, curve_slope(cx, cy, coff, c1, e1) / props[CWAVE])
    if status == ST_ERODED:
        return 0.0, 0.0, 0.0, t, 1.0
    return t * S11, t * S22, t * S12, t, cfac


# ------------------------------------------------------------------------------ the card

VISCOSITY_MODELS = {  # model -> keys it needs (not null)
    "none": [],
    "constant": ["eta"],
    "power_law": ["K", "n"],
    "cross": ["eta", "n", "lambda"],
}
VISCOSITY_FORMULAS = {
    "constant": "tau_v = eta * rate",
    "power_law": "eta = K * rate^(n-1)",
    "cross": "eta(rate) = eta_inf + (eta - eta_inf) / (1 + (lambda * rate)^(1-n)), eta the "
             "zero-rate viscosity",
}


def schema() -> dict:
    """The `afp_ud` card: one shell layer = one AFP ply (docs/deck-format.md, "type: afp_ud")."""
    fibre = obj(
        "Fibre direction 1 (nearly inextensible).",
        {
            "E1": quantity("stress", "Tensile modulus along the fibres (> 0).",
                           exclusiveMinimum=0),
            "curve": curve_ref("sigma1 [stress] versus log strain 1 (tension); null: linear "
                                "E1.", nullable=True),
            "compression_modulus": quantity("stress", "Modulus in fibre compression (> 0); "
                                            "null: 0.01 * E1.", nullable=True,
                                            exclusiveMinimum=0),
        },
        required=["E1"],
    )
    transverse = obj(
        "Transverse (matrix) direction 2.",
        {
            "curve": curve_ref("sigma2 [stress] versus log strain 2 (tension; may soften "
                                "after a peak)."),
            "scale": quantity("dimensionless", "Multiplies the curve's stresses (> 0).",
                              default=1, exclusiveMinimum=0),
            "compression_modulus": quantity("stress", "Modulus in transverse compression "
                                            "(> 0); null: the initial slope of the curve.",
                                            nullable=True, exclusiveMinimum=0),
            "compression_limit": quantity("stress", "Largest transverse compressive stress "
                                          "(> 0): sigma2 = s tanh(Ec2 eps2 / s); null: "
                                          "none (linear Ec2).", nullable=True,
                                          exclusiveMinimum=0),
        },
        required=["curve"],
    )
    reference_table = obj(
        "Shear modulus table in the PAM-FORM convention: cos(phi) (phi = frame angle = 90 deg "
        "- gamma, so cos(phi) = sin(gamma)) and G*cos(phi); G = G_cos_phi / cos_phi; null: not "
        "this form.",
        {
            "cos_phi": array("cos(phi) = sin(gamma), in [0, 1), strictly increasing; same "
                             "length as G_cos_phi.",
                             number("a cos(phi) value (0 <= cos_phi < 1)", minimum=0,
                                    exclusiveMaximum=1), minItems=2),
            "G_cos_phi": array("G*cos(phi) (stress, >= 0); same length as cos_phi.",
                               quantity("stress", "a G*cos(phi) value (stress, >= 0)",
                                        minimum=0), minItems=2),
        },
        required=["cos_phi", "G_cos_phi"],
        nullable=True,
    )
    bilinear = obj(
        "Bilinear shear modulus: G up to the locking angle, G_lock beyond; null: not this "
        "form.",
        {
            "G": quantity("stress", "Shear modulus below gamma_lock (> 0).", exclusiveMinimum=0),
            "G_lock": quantity("stress", "Shear modulus beyond gamma_lock (> 0).",
                               exclusiveMinimum=0),
            "gamma_lock": quantity("angle", "Locking shear angle (0 < gamma_lock < 90 deg).",
                                   exclusiveMinimum=0, exclusiveMaximum=90),
        },
        required=["G", "G_lock", "gamma_lock"],
        nullable=True,
    )
    visc_props = {
        "model": enum(list(VISCOSITY_MODELS), "Viscosity model.", default="none"),
        "eta": quantity("viscosity", "Viscosity (> 0): constant eta, or the zero-rate eta0 of "
                        "the Cross model. Needed by constant and cross.", nullable=True,
                        exclusiveMinimum=0),
        "K": nullable_number("Power-law consistency (> 0), eta = K * rate^(n-1), a plain "
                              "number in deck units. Needed by power_law.", exclusiveMinimum=0),
        "n": nullable_number("Rate exponent (>= 0) of power_law and cross. Needed by both.",
                              minimum=0),
        "lambda": quantity("time", "Cross time constant (> 0), eta = eta_inf + (eta0 - eta_inf)"
                           " / (1 + (lambda * rate)^(1-n)). Needed by cross.", nullable=True,
                           exclusiveMinimum=0),
        "eta_inf": quantity("viscosity", "Infinite-rate viscosity of the Cross model (>= 0).",
                            default=0, minimum=0),
        "modulus": quantity("stress", "Maxwell spring modulus in series with the dashpot "
                            "(> 0); null: the builder's default.", nullable=True,
                            exclusiveMinimum=0),
    }
    visc_rules = []
    for model, keys in VISCOSITY_MODELS.items():
        if not keys:
            continue
        props = {}
        for k in keys:
            sub = copy.deepcopy(visc_props[k])
            sub["type"] = [t for t in sub["type"] if t != "null"]
            sub["description"] = f"Needed by viscosity model '{model}'. " + sub["description"]
            base = expected_phrase(sub)
            sub["x-expected"] = f"{base} (viscosity model '{model}' needs {k})"
            props[k] = sub
        need = keys[0] if len(keys) == 1 else ", ".join(keys[:-1]) + " and " + keys[-1]
        note = f"viscosity model '{model}' needs {need} ({VISCOSITY_FORMULAS[model]})"
        visc_rules.append({
            "if": {"properties": {"model": {"const": model}}, "required": ["model"]},
            "then": {"required": list(keys), "properties": props, "x-required-note": note},
        })
    viscosity = obj(
        "Shear viscosity (a Maxwell branch in parallel with the elastic shear); model none: "
        "no viscosity.",
        visc_props,
        default={"model": "none", "eta": None, "K": None, "n": None, "lambda": None,
                 "eta_inf": 0, "modulus": None},
        allOf=visc_rules,
    )
    shear = obj(
        "In-plane shear: exactly one of curve, reference_table, bilinear gives G(gamma); "
        "tau = G(gamma) tan(gamma).",
        {
            "curve": curve_ref("G [stress] versus shear angle gamma [deg]; null: not this "
                                "form.", nullable=True),
            "reference_table": reference_table,
            "bilinear": bilinear,
            "scale": quantity("dimensionless", "Multiplies G (> 0).", default=1,
                              exclusiveMinimum=0),
            "poisson": quantity("dimensionless", "Poisson's ratio of the parent sheet "
                                "(-1 < nu < 0.5).", default=0.3, exclusiveMinimum=-1,
                                exclusiveMaximum=0.5),
            "viscosity": viscosity,
            "nonlocal_length": quantity(
                "length", "Regularisation of the softening shear (> 0; e.g. the tow width, "
                "6.35 mm): G is evaluated at the shear angle averaged over the element's "
                "neighbourhood of this radius in its part (reference configuration), so a slip "
                "band cannot be narrower than about this length and does not follow the mesh; "
                "null: the element's own angle (local).", nullable=True, exclusiveMinimum=0),
        },
        **exactly_one_of(["curve", "reference_table", "bilinear"]),
    )
    bending = obj(
        "Bending, decoupled from the membrane: exactly one of the pairs (E1, E2) (bending "
        "moduli) or (B1, B2) (bending stiffness per unit width, B = E t^3 / 12).",
        {
            "E1": quantity("stress", "Bending modulus along the fibres (> 0).", nullable=True,
                           exclusiveMinimum=0),
            "E2": quantity("stress", "Bending modulus across the fibres (> 0).", nullable=True,
                           exclusiveMinimum=0),
            "B1": quantity("moment", "Bending stiffness per unit width along the fibres, "
                           "B = E t^3 / 12 (> 0; force * length^2 / length = force * length, "
                           "the dimension of a moment: e.g. '1.742 N*mm^2/mm').", nullable=True,
                           exclusiveMinimum=0),
            "B2": quantity("moment", "Bending stiffness per unit width across the fibres (> 0; "
                           "force * length).", nullable=True, exclusiveMinimum=0),
            "G12": quantity("stress", "Twisting modulus (> 0); null: E2 / 2.", nullable=True,
                            exclusiveMinimum=0),
            "nu12": quantity("dimensionless", "Bending Poisson's ratio (0 <= nu12 < 0.5).",
                             default=0, minimum=0, exclusiveMaximum=0.5),
        },
        **exactly_one_of([["E1", "E2"], ["B1", "B2"]]),
    )
    separation = obj(
        "Tow separation: what happens when the log strain in direction 2 reaches strain.",
        {
            "mode": enum(["none", "zero_transverse", "erode"], "none: nothing; "
                         "zero_transverse: the transverse stress drops to zero; erode: the "
                         "element is removed.", default="none"),
            "strain": quantity("dimensionless", "Log strain in direction 2 at which tows "
                               "separate (> 0).", default=0.3, exclusiveMinimum=0),
        },
        default={"mode": "none", "strain": 0.3},
    )
    return obj(
        "AFP ply (one shell layer = one ply): fibre phase, transverse and shear curves, "
        "decoupled bending.",
        {
            "density": quantity("density", "Mass density (> 0).", exclusiveMinimum=0),
            "kinematics": enum(["ud", "fabric"], "ud: direction 2 stays perpendicular to the "
                               "fibres (tows slip past each other); fabric: both directions "
                               "convected (non-orthogonal).", default="ud"),
            "coupled": {"description": "Add the parent sheet's normal stresses (the reference "
                                       "code's parasitic coupling, for comparison).",
                        "type": "boolean", "default": False},
            "rupture_strain": quantity("dimensionless", "Output indicator threshold on the log "
                                       "strain in direction 2 (> 0).", default=0.10,
                                       exclusiveMinimum=0),
            "transverse_shear_factor": quantity("dimensionless", "Multiplies the transverse "
                                                "shear moduli (> 0).", default=1,
                                                exclusiveMinimum=0),
            "fibre": fibre,
            "transverse": transverse,
            "shear": shear,
            "bending": bending,
            "separation": separation,
        },
        required=["density", "fibre", "transverse", "shear", "bending"],
    )


LAWS = (Law("afp_ud", afp_membrane, pack, schema,
            "AFP ply: fibre phase, transverse and shear curves, decoupled bending", NHIST),)
