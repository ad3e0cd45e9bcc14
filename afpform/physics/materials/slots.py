"""Slot numbers of the common part of a material props row (see the package docstring)."""

NPROP = 32
RHO, CWAVE, EHG, G13, G23, DB11, DB22, DB12, DB66, TEXP, LAW0 = range(11)
