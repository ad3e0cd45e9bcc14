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
10    KINEM      0: direction 2 perpendicular to the fibres (ud), 1: both convected
11    RUPT       rupture indicator threshold on the log strain in direction 2
12-   law slots  law-specific
====  =========  ==============================================================

Adding a law: write its module with ``pack(card) -> props row`` and a jitted
membrane function, register it in LAWS, add one branch to ``membrane_resultant``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..jit import kernel
from . import afp_ud, elastic, neo_hookean
from .slots import CWAVE, DB11, DB12, DB22, DB66, EHG, G13, G23, KINEM, LAW0, NPROP, RHO, RUPT, TEXP  # noqa: F401

LAW_SVK = 0
LAW_AFP = 1
LAW_NH = 2


@dataclass(frozen=True)
class Law:
    name: str
    law_id: int
    pack: Callable[[dict, PackContext], np.ndarray]
    nhist: int = 0
    description: str = ""


LAWS: dict[str, Law] = {
    "elastic": Law("elastic", LAW_SVK, elastic.pack_isotropic, 0,
                   "isotropic linear elastic (St. Venant-Kirchhoff at large strain)"),
    "orthotropic": Law("orthotropic", LAW_SVK, elastic.pack_orthotropic, 0,
                       "orthotropic linear elastic in the fibre frame (St. Venant-Kirchhoff)"),
    "afp_ud": Law("afp_ud", LAW_AFP, afp_ud.pack, afp_ud.NHIST,
                  "AFP ply: fibre phase, transverse and shear curves, decoupled bending"),
    "neo_hookean": Law("neo_hookean", LAW_NH, neo_hookean.pack, 0,
                       "incompressible neo-Hookean film (bladders): membrane law, tiny bending"),
}


class PackContext:
    """What a law's pack() may use: the deck's curves and a place to add its own.

    deck_curves: {name: (x, y)} of the deck (ids 0..k-1 in order); curves added by
    materials get the following ids. thickness: section thickness of the part
    (for bending stiffness per unit width). After packing, ``all_curves()``
    gives the list to pack into the kernel arrays.
    """

    def __init__(self, deck_curves: dict | None = None, thickness: float = 1.0):
        self.names = list(deck_curves or {})
        self.curves = [(np.asarray(x, float), np.asarray(y, float)) for x, y in (deck_curves or {}).values()]
        self.thickness = float(thickness)

    def curve_xy(self, ref):
        """(x, y) of a curve reference: a deck curve name or an inline {x, y} table."""
        if isinstance(ref, str):
            return self.curves[self.names.index(ref)]
        return np.asarray(ref["x"], float), np.asarray(ref["y"], float)

    def add(self, x, y) -> int:
        self.curves.append((np.asarray(x, float), np.asarray(y, float)))
        return len(self.curves) - 1

    def curve(self, ref) -> int:
        """Kernel id of a curve reference (a name reuses the deck curve)."""
        if isinstance(ref, str):
            return self.names.index(ref)
        return self.add(*self.curve_xy(ref))

    def all_curves(self):
        return self.curves


def get_law(name: str) -> Law:
    """Look a law up by name; the error lists the valid names."""
    try:
        return LAWS[name]
    except KeyError:
        raise KeyError(f"unknown material type {name!r}; valid: {', '.join(sorted(LAWS))}") from None


@kernel
def membrane_resultant(law, props, cx, cy, coff, F11, F12, F21, F22, ca, sa, t0, hist, dt):
    """Membrane force per unit current length N (N11, N22, N12) and thickness t.

    F: in-plane deformation gradient (current element frame <- reference element frame).
    (ca, sa): reference fibre direction in the reference element frame.
    Returns (N11, N22, N12, t, cfac): membrane forces in the current element frame
    [force/length], current thickness [length] and the factor by which the wave
    modulus CWAVE has grown (tangent stiffening, >= 1) for the stable time step.
    """
    if law == LAW_SVK:
        return elastic.svk_membrane(props, F11, F12, F21, F22, ca, sa, t0)
    if law == LAW_AFP:
        return afp_ud.afp_membrane(props, cx, cy, coff, F11, F12, F21, F22, ca, sa, t0, hist, dt)
    if law == LAW_NH:
        return neo_hookean.nh_membrane(props, F11, F12, F21, F22, t0)
    return 0.0, 0.0, 0.0, t0, 1.0
