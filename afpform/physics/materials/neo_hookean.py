"""Incompressible neo-Hookean thin film (bladders, bagging film): a membrane law for shells
with tiny bending stiffness.

Plane stress with incompressibility, lambda_3 = 1 / J (J = det F, the in-plane area ratio):
    sigma = mu (b - J^-2 I)   (in-plane Cauchy stress, b = F F^T),
    t = t0 / J,  N = sigma t = mu t0 / J (b - J^-2 I)   [force per current length].
Uniaxial stress: sigma_11 = mu (lambda^2 - 1/lambda), the cross stretch lambda^-1/2;
equibiaxial: sigma = mu (lambda^2 - lambda^-4). Small strain: E = 3 mu, nu = 1/2.
Bending and transverse shear use the small-strain moduli (E = 3 mu, nu = 1/2) times
``bending_factor`` (default 1; a film's t^3 bending is tiny anyway). The spatial tangent
grows as (2 lambda_max^2 + J^-2) / 3 of its small-strain value, which shortens the step.
"""

from __future__ import annotations

import numpy as np

from ...deck.schema_builders import obj, quantity
from ..jit import kernel
from .law import Law
from .slots import CWAVE, DB11, DB12, DB22, DB66, EHG, KINEM, NPROP, RHO, RUPT, TEXP
from .slots import G13 as sG13
from .slots import G23 as sG23

MU = 12          # law slot: shear modulus mu [stress]


def pack(card: dict, ctx=None) -> np.ndarray:
    """Card {density, mu | E (= 3 mu), bending_factor} -> props row (deck units)."""
    if card.get("mu") is not None:
        mu = float(card["mu"])
    else:
        mu = float(card["E"]) / 3.0
    bf = float(card.get("bending_factor") or 1.0)
    row = np.zeros(NPROP)
    row[RHO] = float(card["density"])
    row[MU] = mu
    E = 3.0 * mu
    q = E / (1.0 - 0.25)                       # plane stress, nu = 1/2: 4 mu
    row[CWAVE] = q
    row[EHG] = E
    row[sG13] = row[sG23] = mu * bf
    row[DB11], row[DB22], row[DB12], row[DB66] = q * bf, q * bf, 0.5 * q * bf, mu * bf
    row[TEXP] = 1.0                            # t = t0 / J
    row[RUPT] = np.inf
    row[KINEM] = 1.0                           # a continuum: both directions convect
    return row


@kernel
def nh_membrane(props, cx, cy, coff, F11, F12, F21, F22, ca, sa, t0, hist, dt):
    """Neo-Hookean membrane resultant (N11, N22, N12, t, cfac); see the module docstring (an
    isotropic law: the fibre direction, the curves, the history and the step are not used)."""
    mu = props[MU]
    J = F11 * F22 - F12 * F21
    b11 = F11 * F11 + F12 * F12
    b22 = F21 * F21 + F22 * F22
    b12 = F11 * F21 + F12 * F22
    inv = 1.0 / (J * J)
    k = mu * t0 / J
    N11 = k * (b11 - inv)
    N22 = k * (b22 - inv)
    N12 = k * b12
    lmax2 = 0.5 * (b11 + b22) + np.sqrt(0.25 * (b11 - b22) ** 2 + b12 * b12)
    return N11, N22, N12, t0 / J, max(1.0, (2.0 * lmax2 + inv) / 3.0)


def schema() -> dict:
    nh = obj(
        "Incompressible neo-Hookean thin film (bladders, bagging film): sigma = mu (b - J^-2 "
        "I), t = t0 / J; give mu or E = 3 mu.",
        {
            "density": quantity("density", "Mass density (> 0).", exclusiveMinimum=0),
            "mu": quantity("stress", "Shear modulus (> 0); null: E / 3.", nullable=True,
                           exclusiveMinimum=0),
            "E": quantity("stress", "Small-strain Young's modulus 3 mu (> 0), if mu is not "
                          "given.", nullable=True, exclusiveMinimum=0),
            "bending_factor": quantity("dimensionless", "Multiplies the bending and "
                                       "transverse shear moduli (> 0).", default=1,
                                       exclusiveMinimum=0),
        },
        required=["density"],
    )
    nh["oneOf"] = [{"required": ["mu"]}, {"required": ["E"]}]
    return nh


LAWS = (Law("neo_hookean", nh_membrane, pack, schema,
            "incompressible neo-Hookean film (bladders): membrane law, tiny bending"),)
