"""What a material law declares (Law) and what its packing may use (PackContext).

A law module (elastic.py, afp_ud.py, ...) holds everything of its law: the kernel that turns
a deformation gradient into membrane forces, the packing of a deck card into a props row,
and the card's schema fragment. It declares these as one or more ``Law`` entries in a
module-level ``LAWS`` tuple; the registry (``materials/__init__.py``) lists the modules.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Law:
    """One material type of the deck (``materials.<name>.type``).

    name: the type name in the deck. kernel: the jitted membrane law, called as
    ``kernel(props, cx, cy, coff, F11, F12, F21, F22, ca, sa, t0, hist, dt)`` and returning
    ``(N11, N22, N12, t, cfac)`` (see ``materials.membrane_resultant``); several types may
    share one kernel (elastic and orthotropic). pack: ``pack(card, ctx) -> (NPROP,)`` props
    row of a validated card. schema: ``schema() -> dict``, the card's JSON-schema mapping
    (deck/schema_builders.py) without the ``type`` key, which the deck schema adds.
    nhist: history values per element. summary: one line for the docs and the schema.
    law_id: the kernel's index in the registry, set by the registry (-1 before).
    """

    name: str
    kernel: Callable
    pack: Callable[[dict, PackContext], np.ndarray]
    schema: Callable[[], dict]
    summary: str
    nhist: int = 0
    law_id: int = -1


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
