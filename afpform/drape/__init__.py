"""Kinematic draping (fishnet / pin-jointed net) of a woven or UD ply onto a tool surface.

``afpform drape SPEC`` (:mod:`afpform.drape.command`) drapes a net of link
length L from a seed point on an analytic surface (plane, sphere, cylinder,
Double Sine) or a triangulated one (a tools.py generator or a mesh file) and
writes a quad shell mesh a deck can use as a ply mesh, a shear-angle map and
the flat pattern. See docs/drape.md.
"""

from .fishnet import (
    DrapeResult,
    drape,
    parse_extent,
    write_flat,
    write_mesh,
    write_outline_csv,
    write_shear_map,
)
from .surfaces import (
    Cylinder,
    DoubleSine,
    DrapeError,
    Plane,
    Sphere,
    Surface,
    TriangulatedSurface,
    surface_from_spec,
)

__all__ = [
    "Cylinder",
    "DoubleSine",
    "DrapeError",
    "DrapeResult",
    "Plane",
    "Sphere",
    "Surface",
    "TriangulatedSurface",
    "drape",
    "parse_extent",
    "surface_from_spec",
    "write_flat",
    "write_mesh",
    "write_outline_csv",
    "write_shear_map",
]
