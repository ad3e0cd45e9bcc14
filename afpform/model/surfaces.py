"""The tool surfaces a deck can name (``parts.<name>.rigid.surface.<kind>``): one declaration
per kind, used by the deck schema, the model build and ``afpform drape``.

A kind is its generator (a function of model/tools.py, or ``file_mesh`` here) and the schema
of its deck keys (deck/schema_builders.py). The keys are the generator's parameters, except
for the deck names in ``ARG_NAMES``; tests/unit/test_registries.py checks that the two agree.
Adding a kind: write its generator in tools.py, add its schema to ``_schemas`` and its
generator to ``GENERATORS``.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..deck.schema_builders import enum, length_value, obj, quantity, size_value, string, vector
from . import tools
from .mesh import Mesh, read_mesh

NORMALS = ["+x", "-x", "+y", "-y", "+z", "-z"]
#: deck key -> generator argument, where they differ
ARG_NAMES = {"angle": "angle_deg", "length_angle": "length_angle_deg"}


def file_mesh(path, scale: float = 1.0, translate=(0.0, 0.0, 0.0),
              flip_normals: bool = False) -> Mesh:
    """A tool surface read from a mesh file (model/mesh.read_mesh), coordinates scaled then
    translated; flip_normals reverses every element's node order (and so its normal)."""
    mesh = read_mesh(path, scale=float(scale), translate=tuple(translate))
    if flip_normals:
        mesh = Mesh(mesh.x, np.ascontiguousarray(tools.reverse_order(mesh.conn)))
    return mesh


GENERATORS: dict[str, Callable[..., Mesh]] = {
    "rectangle": tools.rectangle,
    "hemisphere_punch": tools.hemisphere_punch,
    "die": tools.die,
    "annular_blankholder": tools.annular_blankholder,
    "double_sine": tools.double_sine,
    "double_sine_die": tools.double_sine_die,
    "double_sine_blankholder": tools.double_sine_blankholder,
    "cylinder_segment": tools.cylinder_segment,
    "curved_flange_tool": tools.curved_flange_tool,
    "file": file_mesh,
}


@dataclass(frozen=True)
class SurfaceKind:
    """One kind of tool surface: its name, generator and deck keys' schema (a mapping)."""

    name: str
    generator: Callable[..., Mesh]
    _schema: dict

    def schema(self) -> dict:
        """The kind's schema mapping (a fresh copy)."""
        return copy.deepcopy(self._schema)

    def keys(self) -> list[str]:
        """The deck keys of the kind, in declaration order."""
        return list(self._schema["properties"])

    def required(self) -> list[str]:
        return list(self._schema.get("required", ()))

    def mesh(self, params: dict) -> Mesh:
        """The surface mesh of deck keys ``params`` (null values: the generator's defaults).
        Raises MeshError, ValueError or TypeError for values the generator refuses."""
        args = {ARG_NAMES.get(k, k): v for k, v in params.items() if v is not None}
        return self.generator(**args)


def _schemas() -> dict[str, dict]:
    h = length_value("Target element edge length of the tool mesh (> 0).", exclusiveMinimum=0)

    def origin(what: str) -> dict:
        return vector("length", 3, f"{what} [x, y, z].", default=[0, 0, 0])

    ds_common = {
        "wavelength": length_value("Wavelength of both waves (> 0).", exclusiveMinimum=0),
        "amplitude": length_value("Amplitude A of each wave (any sign; z = A (sin kx + sin ky) "
                             "or A sin kx sin ky)."),
        "size": size_value("Plan size: one length (a square) or [lx, ly], centred on origin (> 0)."),
        "h": h,
        "origin": origin("Centre of the plan square; z = origin z + f(x - x0, y - y0)"),
        "form": enum(["sum", "product"], "sum: A (sin kx + sin ky) (peak 2 A); product: "
                     "A sin kx sin ky (peak A).", default="sum"),
        "peak_at_origin": {"description": "Use cos instead of sin: a peak at the origin.",
                           "type": "boolean", "default": False},
    }
    c = copy.deepcopy
    kinds = {
        "rectangle": obj(
            "A flat rectangle centred on origin, normals along normal (tools.rectangle).",
            {"size": size_value("One length (a square) or [lx, ly] (> 0); lx along e1 = global x "
                           "projected on the plane (global y when the normal is near x)."),
             "h": c(h), "origin": origin("Centre of the rectangle"),
             "normal": enum(NORMALS, "Normal direction = the contact side (the laminate "
                            "lies on that side).", default="+z")},
            required=["size", "h"]),
        "hemisphere_punch": obj(
            "Hemispherical punch head, pole at origin, normals outward "
            "(tools.hemisphere_punch).",
            {"radius": length_value("Sphere radius (> 0).", exclusiveMinimum=0), "h": c(h),
             "origin": origin("The pole"),
             "skirt": length_value("Height of a vertical cylinder from the equator away from the "
                              "pole (>= 0; 0: none).", default=0, minimum=0),
             "direction": enum(["up", "down"], "up: the pole is the top point (punch under "
                               "the laminate); down: the pole is the bottom point (punch "
                               "above it).", default="up")},
            required=["radius", "h"]),
        "die": obj(
            "Stamping die: flat top face z = origin z with a round cavity, fillet and wall; "
            "normals up and into the cavity (tools.die).",
            {"cavity_radius": length_value("Radius of the cavity wall (> 0).", exclusiveMinimum=0),
             "die_radius": length_value("Radius of the entry fillet (>= 0; 0: a sharp edge).",
                                   minimum=0),
             "outer_size": length_value("Side of the square outer boundary (> 2 (cavity_radius + "
                                   "die_radius)).", exclusiveMinimum=0),
             "h": c(h), "origin": origin("Centre of the cavity on the top face"),
             "depth": length_value("Height of the cylindrical wall below the fillet (>= 0).",
                              default=0, minimum=0)},
            required=["cavity_radius", "die_radius", "outer_size", "h"]),
        "annular_blankholder": obj(
            "Flat ring z = origin z: square outside, round hole; normals -z "
            "(tools.annular_blankholder).",
            {"inner_radius": length_value("Hole radius (> 0, < outer_size / 2).",
                                     exclusiveMinimum=0),
             "outer_size": length_value("Side of the square outer boundary (> 0).",
                                   exclusiveMinimum=0),
             "h": c(h), "origin": origin("Centre of the ring")},
            required=["inner_radius", "outer_size", "h"]),
        "double_sine": obj(
            "The double sine surface (tools.double_sine).",
            {**c(ds_common),
             "normal": enum(["up", "down"], "up: normals on the +z side (a die under the "
                            "laminate); down: on the -z side (a punch above it).",
                            default="up"),
             "clearance": length_value("Offset along the exact normal away from the contact "
                                  "side (normal down: up, a punch with the same gap to the "
                                  "nominal surface everywhere).", default=0),
             "radius": length_value("Only the cells within this plan distance of the origin (> 0; "
                               "a punch inside a blankholder ring); null: the whole square.",
                               nullable=True, exclusiveMinimum=0)},
            required=["wavelength", "amplitude", "size", "h"]),
        "double_sine_die": obj(
            "The double sine moved clearance down along its normal; normals up "
            "(tools.double_sine_die).",
            {**c(ds_common),
             "clearance": length_value("Offset along the exact normal (below the nominal "
                                  "surface).", default=0)},
            required=["wavelength", "amplitude", "size", "h"]),
        "double_sine_blankholder": obj(
            "The double sine over the square minus a disc, moved clearance up; normals down "
            "(tools.double_sine_blankholder).",
            {**c(ds_common),
             "inner_radius": length_value("Radius of the disc left out (> 0); null: 0.35 of the "
                                     "side.", nullable=True, exclusiveMinimum=0),
             "clearance": length_value("Offset along the exact normal (above the nominal "
                                  "surface).", default=0)},
            required=["wavelength", "amplitude", "size", "h"]),
        "cylinder_segment": obj(
            "Part of a circular cylinder about an axis through origin "
            "(tools.cylinder_segment).",
            {"radius": length_value("Cylinder radius (> 0).", exclusiveMinimum=0),
             "length": length_value("Length along the axis, centred on origin (> 0).",
                               exclusiveMinimum=0),
             "angle": quantity("angle", "Angle spanned (0 < angle <= 360 deg), symmetric about "
                               "+z (+x for axis z).", exclusiveMinimum=0, maximum=360),
             "h": c(h), "origin": origin("A point of the axis"),
             "axis": enum(["x", "y", "z"], "Cylinder axis.", default="y"),
             "outward": {"description": "true: normals away from the axis (laminate outside, "
                                        "a mandrel); false: toward the axis (concave tool).",
                         "type": "boolean", "default": True}},
            required=["radius", "length", "angle", "h"]),
        "curved_flange_tool": obj(
            "Curved L/Z-flange mandrel, a surface of revolution about the vertical axis "
            "through origin (tools.curved_flange_tool); every key has a default.",
            {"radius_bottom": length_value("Web radius at the bottom (> 0).", default="254 mm",
                                      exclusiveMinimum=0),
             "radius_top": length_value("Web radius at the top (> 0).", default="285.8 mm",
                                   exclusiveMinimum=0),
             "height": length_value("Height of the web (> 0).", default="31.75 mm",
                               exclusiveMinimum=0),
             "flange_width": length_value("Top flange width (> 0).", default="25.4 mm",
                                     exclusiveMinimum=0),
             "fillet_radius": length_value("Convex (top) fillet radius (>= 0).", default="6.35 mm",
                                      minimum=0),
             "length_angle": quantity("angle", "Arc spanned about +x (0 < angle < 360 deg).",
                                      default=30, exclusiveMinimum=0, exclusiveMaximum=360),
             "h": length_value("Target element edge length (> 0).", default="2 mm",
                          exclusiveMinimum=0),
             "origin": origin("A point of the axis (z of the bottom flange)"),
             "bottom_flange_width": length_value("Bottom flange width (>= 0; 0: an L-flange); "
                                            "null: flange_width.", nullable=True, minimum=0),
             "bottom_fillet_radius": length_value("Concave (bottom) fillet radius (>= 0); null: "
                                             "fillet_radius.", nullable=True, minimum=0),
             "side": enum(["up", "down"], "up: normals on the upper side (laminate on the "
                          "tool); down: the lower side (tool above the laminate).",
                          default="up")}),
        "file": obj(
            "A tool surface read from a mesh file (triangles and quads; the element normals, "
            "counter-clockwise node order, point to the contact side).",
            {"path": string("Mesh file, relative to the file that contains the key.",
                            minLength=1),
             "scale": quantity("dimensionless", "Multiplies the file's coordinates (> 0).",
                               default=1, exclusiveMinimum=0),
             "translate": vector("length", 3, "Added to the (scaled) coordinates.",
                                 default=[0, 0, 0]),
             "flip_normals": {"description": "Reverse every element's node order (and so its "
                                             "normal).", "type": "boolean", "default": False}},
            required=["path"]),
    }
    return kinds


SURFACES: dict[str, SurfaceKind] = {name: SurfaceKind(name, GENERATORS[name], schema)
                                    for name, schema in _schemas().items()}
