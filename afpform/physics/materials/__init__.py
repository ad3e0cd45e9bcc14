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

Adding a law: write its module (the kernel, ``pack``, the card's ``schema`` and a ``LAWS``
tuple of ``law.Law`` entries; elastic.py is the shortest) and add its name to LAW_MODULES.
The deck schema, the docs table (``docs_table``) and the kernel dispatch
(``membrane_resultant``) are built from the registry.
"""

from __future__ import annotations

from dataclasses import replace
from importlib import import_module

from ..jit import inline_kernel
from .law import Law, PackContext  # noqa: F401
from .slots import CWAVE, DB11, DB12, DB22, DB66, EHG, G13, G23, KINEM, LAW0, NPROP, RHO, RUPT, TEXP  # noqa: F401

# The registry: the law modules of this package, by name. A kernel's law id is its position
# among the distinct kernels of these modules, in this order (no deck or result stores an id).
LAW_MODULES = tuple(import_module(f"{__name__}.{m}") for m in ("elastic", "afp_ud", "neo_hookean"))


def _registry(modules) -> tuple[dict[str, Law], tuple]:
    laws, kernels = {}, []
    for module in modules:
        for law in module.LAWS:
            if law.name in laws:
                raise ValueError(f"material type {law.name!r} is declared twice")
            if law.kernel not in kernels:
                kernels.append(law.kernel)
            laws[law.name] = replace(law, law_id=kernels.index(law.kernel))
    return laws, tuple(kernels)


LAWS, KERNELS = _registry(LAW_MODULES)


def get_law(name: str) -> Law:
    """Look a law up by name; the error lists the valid names."""
    try:
        return LAWS[name]
    except KeyError:
        raise KeyError(f"unknown material type {name!r}; valid: {', '.join(sorted(LAWS))}") from None


def docs_table() -> str:
    """The table of material types in docs/deck-format.md ("materials"), from the registry."""
    rows = ["| `type` | law | keys | module |", "|---|---|---|---|"]
    for module in LAW_MODULES:
        path = "physics/materials/" + module.__name__.rsplit(".", 1)[1] + ".py"
        for law in module.LAWS:
            keys = ", ".join(f"`{k}`" for k in law.schema()["properties"])
            rows.append(f"| `{law.name}` | {law.summary} | {keys} | `{path}` |")
    return "\n".join(rows)


def _dispatch(kernels: tuple, i: int = 0):
    """The membrane law of law id i or above: law == i calls kernels[i], else the next link
    (a chain of small functions built once at import, one link per registered kernel)."""
    if i == len(kernels):
        @inline_kernel
        def no_law(law, props, cx, cy, coff, F11, F12, F21, F22, ca, sa, t0, hist, dt):
            return 0.0, 0.0, 0.0, t0, 1.0
        return no_law
    law_kernel, rest = kernels[i], _dispatch(kernels, i + 1)

    @inline_kernel
    def link(law, props, cx, cy, coff, F11, F12, F21, F22, ca, sa, t0, hist, dt):
        if law == i:
            return law_kernel(props, cx, cy, coff, F11, F12, F21, F22, ca, sa, t0, hist, dt)
        return rest(law, props, cx, cy, coff, F11, F12, F21, F22, ca, sa, t0, hist, dt)
    return link


# membrane_resultant(law, props, cx, cy, coff, F11, F12, F21, F22, ca, sa, t0, hist, dt):
# the membrane force per unit current length (N11, N22, N12) and the thickness t of law id
# `law`. F: the in-plane deformation gradient (current element frame <- reference element
# frame); (ca, sa): the reference fibre direction in the reference element frame; props: the
# material's (NPROP,) row; (cx, cy, coff): the packed curves; hist: the element's history row;
# dt: the step. Returns (N11, N22, N12, t, cfac): membrane forces in the current element
# frame [force/length], the current thickness [length] and the factor by which the wave
# modulus CWAVE has grown (tangent stiffening, >= 1) for the stable time step.
membrane_resultant = _dispatch(KERNELS)
