"""Material laws: a registry by name (Python side) and one jitted dispatch (kernel side).

Every law packs its card into one row of ``props`` (nmat, NPROP) float64. The
first slots are common to all laws and are read by the element kernel:

====  =========  ==============================================================
slot  name       meaning
====  =========  ==============================================================
0     RHO        density [mass/length^3]
1     CWAVE      modulus for the wave speed / stable time step [stress]
2     EHG        modulus for hourglass stiffness [stress]
3     G13        transverse shear modulus, fibre direction 1 - normal [stress]
4     G23        transverse shear modulus, direction 2 - normal [stress]
5-8   DB11..66   plane-stress bending moduli in the fibre frame (D = t0^3/12 * DB) [stress]
9     TEXP       thickness law t = t0 * J^(-TEXP), J the in-plane area ratio
10-   law slots  law-specific
====  =========  ==============================================================

Adding a law: write its module with ``pack(card) -> props row`` and a jitted
membrane function, register it in LAWS, add one branch to ``membrane_resultant``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..jit import kernel
from . import elastic
from .slots import CWAVE, DB11, DB12, DB22, DB66, EHG, G13, G23, LAW0, NPROP, RHO, TEXP  # noqa: F401

LAW_SVK = 0


@dataclass(frozen=True)
class Law:
    name: str
    law_id: int
    pack: Callable[[dict], np.ndarray]
    nhist: int = 0
    description: str = ""


LAWS: dict[str, Law] = {
    "elastic": Law("elastic", LAW_SVK, elastic.pack_isotropic, 0,
                   "isotropic linear elastic (St. Venant-Kirchhoff at large strain)"),
    "orthotropic": Law("orthotropic", LAW_SVK, elastic.pack_orthotropic, 0,
                       "orthotropic linear elastic in the fibre frame (St. Venant-Kirchhoff)"),
}


def get_law(name: str) -> Law:
    """Look a law up by name; the error lists the valid names."""
    try:
        return LAWS[name]
    except KeyError:
        raise KeyError(f"unknown material type {name!r}; valid: {', '.join(sorted(LAWS))}") from None


@kernel
def membrane_resultant(law, props, F11, F12, F21, F22, ca, sa, t0, hist, dt):
    """Membrane force per unit current length N (N11, N22, N12) and thickness t.

    F: in-plane deformation gradient (current element frame <- reference element frame).
    (ca, sa): reference fibre direction in the reference element frame.
    Returns (N11, N22, N12, t, cfac): membrane forces in the current element frame
    [force/length], current thickness [length] and the factor by which the wave
    modulus CWAVE has grown (tangent stiffening, >= 1) for the stable time step.
    """
    if law == LAW_SVK:
        return elastic.svk_membrane(props, F11, F12, F21, F22, ca, sa, t0)
    return 0.0, 0.0, 0.0, t0, 1.0
