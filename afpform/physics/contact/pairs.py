"""A contact pair's parameters: a float row (FR_* columns) and integer codes (PC_* columns).

Tool pairs (cp_fric (np,NFRIC), cp_code (np,NCODE) int64) and ply pairs (sp_fric, sp_code)
share the layout; friction_row makes both from the deck's values.
"""

from collections import namedtuple

import numpy as np

# the row's values
(FR_MUA, FR_MUB, FR_STATIC, FR_DECAY, FR_ALPHA, FR_ZETA, FR_TACK, FR_ETA, FR_PREF,
 FR_TSHEAR) = range(10)
NFRIC = 10
# the codes: the ids of the friction multiplier curves of slip speed, pressure and Hersey
# number (-1: none), and the switches (0 / 1) rebond, self contact, ignore initial
# penetration, smooth maximum
PC_CV, PC_CP, PC_CH, PC_REBOND, PC_SELF, PC_IGNORE, PC_SMOOTH = range(7)
NCODE = 7
# a pair's row and codes, as friction_row makes them
PairRow = namedtuple("PairRow", ["fric", "code"])
# ply contact's normal: smooth_max (contact.ply "several"): the exponent of the smooth maximum
# P = (sum p_i^Q)^(1/Q), and the factor on its penalty: over a vertex of six triangles P is
# 6^(1/Q) p and its gradient 6^(1/Q) long, the contact 6^(2/Q) stiffer than over a facet;
# with alpha times 6^(-2/Q) the stiffest point has the closest facet's stiffness
SMOOTH_Q = 8.0     # (contact.ply writes its powers p^8 and w = (p / P)^7 out)
SMOOTH_K = 6.0 ** (-2.0 / SMOOTH_Q)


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
    force of several penetrated facets as the smooth maximum (contact.ply "several facets")
    instead of the closest facet and the pocket walls."""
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
