"""Linear elastic shell materials, isotropic and orthotropic.

Large-strain extension: St. Venant-Kirchhoff in the reference fibre frame,
    E = (F^T F - I)/2,  S = Q : E  (plane-stress Q in the fibre frame),
    N = t0 F S F^T / J  (membrane force per current length, J = det F).
This is exact linear elasticity for small strain and objective for any
rotation, because only F^T F enters the stress. The law also returns the
factor by which its spatial tangent has stiffened (lambda_max^4 / J, at least
1), which shortens the stable time step under large stretch.
"""

from __future__ import annotations

import numpy as np

from ...deck.schema_builders import obj, quantity
from ..jit import kernel
from .law import Law
from .slots import CWAVE, DB11, DB12, DB22, DB66, EHG, KINEM, NPROP, RHO, RUPT, TEXP
from .slots import G13 as sG13
from .slots import G23 as sG23

# law-specific slots (after the common slots 0-9 of the registry)
Q11, Q22, Q12, Q66 = 12, 13, 14, 15


def _common(row, rho, Q, G13, G23, texp):
    q11, q22, q12, q66 = Q
    row[RHO] = rho
    # largest in-plane modulus over all directions (at 45 deg it is (Q11+Q22+2Q12+4Q66)/4)
    row[CWAVE] = max(q11, q22, 0.25 * (q11 + q22 + 2.0 * q12 + 4.0 * q66))
    row[EHG] = max(q11, q22)
    row[sG13] = G13
    row[sG23] = G23
    row[DB11], row[DB22], row[DB12], row[DB66] = q11, q22, q12, q66
    row[TEXP] = texp
    row[RUPT] = np.inf
    row[KINEM] = 1.0     # a continuum: both material directions convect (for output)
    row[Q11], row[Q22], row[Q12], row[Q66] = q11, q22, q12, q66


def pack_isotropic(card: dict, ctx=None) -> np.ndarray:
    """Card {density, E, nu} -> props row (units: the deck system)."""
    E, nu = float(card["E"]), float(card["nu"])
    row = np.zeros(NPROP)
    q = E / (1.0 - nu * nu)
    G = E / (2.0 * (1.0 + nu))
    _common(row, float(card["density"]), (q, q, nu * q, G), G, G, nu / (1.0 - nu))
    return row


def pack_orthotropic(card: dict, ctx=None) -> np.ndarray:
    """Card {density, E1, E2, nu12, G12, G13?, G23?} -> props row."""
    E1, E2, nu12, G12 = (float(card[k]) for k in ("E1", "E2", "nu12", "G12"))
    G13 = float(card.get("G13") or G12)
    G23 = float(card.get("G23") or G12)
    nu21 = nu12 * E2 / E1
    d = 1.0 - nu12 * nu21
    if d <= 0.0:
        raise ValueError(f"orthotropic card is not positive definite: 1 - nu12*nu21 = {d:.3g} <= 0")
    row = np.zeros(NPROP)
    _common(row, float(card["density"]), (E1 / d, E2 / d, nu12 * E2 / d, G12), G13, G23,
            nu12 / (1.0 - nu12))
    return row


@kernel
def svk_membrane(props, cx, cy, coff, F11, F12, F21, F22, ca, sa, t0, hist, dt):
    """St. Venant-Kirchhoff membrane resultant; see the module docstring (the curves, the
    history and the step are not used)."""
    # Green-Lagrange strain in the reference element frame
    E11 = 0.5 * (F11 * F11 + F21 * F21 - 1.0)
    E22 = 0.5 * (F12 * F12 + F22 * F22 - 1.0)
    E12 = 0.5 * (F11 * F12 + F21 * F22)
    # to the fibre frame f1 = (ca, sa), f2 = (-sa, ca)
    cc, ss, cs = ca * ca, sa * sa, ca * sa
    f11 = cc * E11 + ss * E22 + 2.0 * cs * E12
    f22 = ss * E11 + cc * E22 - 2.0 * cs * E12
    f12 = -cs * E11 + cs * E22 + (cc - ss) * E12
    s11 = props[Q11] * f11 + props[Q12] * f22
    s22 = props[Q12] * f11 + props[Q22] * f22
    s12 = props[Q66] * 2.0 * f12
    # second Piola-Kirchhoff stress back in the reference element frame
    S11 = cc * s11 + ss * s22 - 2.0 * cs * s12
    S22 = ss * s11 + cc * s22 + 2.0 * cs * s12
    S12 = cs * (s11 - s22) + (cc - ss) * s12
    J = F11 * F22 - F12 * F21
    # N = t0 F S F^T / J
    a11 = F11 * S11 + F12 * S12
    a12 = F11 * S12 + F12 * S22
    a21 = F21 * S11 + F22 * S12
    a22 = F21 * S12 + F22 * S22
    k = t0 / J
    N11 = k * (a11 * F11 + a12 * F12)
    N22 = k * (a21 * F21 + a22 * F22)
    N12 = k * (a11 * F21 + a12 * F22)
    t = t0 * J ** (-props[TEXP])
    # stiffening of the spatial tangent (~ lambda_max^4 / J) for the stable time step
    c11 = F11 * F11 + F21 * F21
    c22 = F12 * F12 + F22 * F22
    c12 = F11 * F12 + F21 * F22
    lmax2 = 0.5 * (c11 + c22) + np.sqrt(0.25 * (c11 - c22) ** 2 + c12 * c12)
    return N11, N22, N12, t, max(1.0, lmax2 * lmax2 / J)


def _density() -> dict:
    return quantity("density", "Mass density (> 0).", exclusiveMinimum=0)


def isotropic_schema() -> dict:
    return obj(
        "Isotropic linear elastic material.",
        {
            "density": _density(),
            "E": quantity("stress", "Young's modulus (> 0).", exclusiveMinimum=0),
            "nu": quantity("dimensionless", "Poisson's ratio (-1 < nu < 0.5).",
                           exclusiveMinimum=-1, exclusiveMaximum=0.5),
        },
        required=["density", "E", "nu"],
    )


def orthotropic_schema() -> dict:
    return obj(
        "Orthotropic linear elastic material in the section's fibre frame (1: fibre direction).",
        {
            "density": _density(),
            "E1": quantity("stress", "Modulus in the fibre direction 1 (> 0).", exclusiveMinimum=0),
            "E2": quantity("stress", "Modulus in the transverse direction 2 (> 0).",
                           exclusiveMinimum=0),
            "nu12": quantity("dimensionless", "Major Poisson's ratio nu12."),
            "G12": quantity("stress", "In-plane shear modulus (> 0).", exclusiveMinimum=0),
            "G13": quantity("stress", "Transverse shear modulus 1-3 (> 0); default G12.",
                            exclusiveMinimum=0),
            "G23": quantity("stress", "Transverse shear modulus 2-3 (> 0); default G12.",
                            exclusiveMinimum=0),
        },
        required=["density", "E1", "E2", "nu12", "G12"],
    )


LAWS = (
    Law("elastic", svk_membrane, pack_isotropic, isotropic_schema,
        "isotropic linear elastic (St. Venant-Kirchhoff at large strain)"),
    Law("orthotropic", svk_membrane, pack_orthotropic, orthotropic_schema,
        "orthotropic linear elastic in the fibre frame (St. Venant-Kirchhoff)"),
)
