"""JSON Schema (draft 2020-12) of an afpform deck, built as Python dicts.

The schema is the machine-readable form of docs/deck-format.md. Custom
annotation keywords (ignored by JSON Schema validators, used by the loader):

- ``x-dim``: the dimension of a numeric field (``length``, ``stress``, ...). Such a
  field accepts a bare number (deck units; degrees for ``angle``, radians for
  ``rotation``) or a string with units. ``boundary[].prescribe.scale`` has
  ``"x-dim": "velocity|length|rate|rotation"``: its dimension follows the item's
  ``type`` and ``dof`` (see ``prescribe_dim``).
- ``x-expected``: a human phrase for what a field expects, used in error messages.
- ``x-exactly-one``: on a mapping whose ``oneOf`` says "exactly one of these keys (or groups
  of keys) is given, not null": the groups, e.g. ``[["E1", "E2"], ["B1", "B2"]]``. The loader
  uses it to name the alternatives in messages (see ``exactly_one_of``).
- ``x-exactly-one-note``: with ``x-exactly-one``: a phrase added to the "found none" message
  (which then wins over other problems at the same place), e.g. for parts.
- ``x-extra-message``: on a mapping: the message for a key it does not allow (``{key}`` is
  replaced by the key), e.g. "'section' is not allowed in a rigid part: ...".
- ``x-dim: slowness``: time/length (1/velocity), converted by the loader itself (contact
  friction ``decay``).
- ``x-required-note``: on an ``if``/``then`` branch that requires keys: why they are needed
  (e.g. "viscosity model 'constant' needs eta"), added to "missing required key" messages.
- ``x-no-fill``: a property that the loader never fills (no default, no null, no ``{}``): the
  outer list of every material key, whose ``then`` branch of the material's type fills.
- ``x-curve-ref``: a curve reference (a curve name or an inline curve table); the loader
  normalises inline tables like top-level curves and checks names.

Optional keys without a default accept ``null`` (the loader fills them with
null, so the resolved deck validates against the same schema).
"""

from __future__ import annotations

import copy

from .schema_builders import (  # noqa: F401  (QUANTITY_PATTERN: read by the loader)
    QUANTITY_PATTERN,
    allow_null,
    array,
    curve_ref,
    curve_table,
    enum,
    exactly_one_of,
    expected_phrase,
    integer,
    length_value,
    name_ref,
    named_map,
    nullable_number,
    number,
    obj,
    quantity,
    size_value,
    string,
    vector,
)

SCHEMA_ID = "urn:afpform:deck-schema:1"

DOFS = ["ux", "uy", "uz", "rx", "ry", "rz"]
NODE_FIELDS = ["displacement", "velocity", "position", "force", "draw_in"]
NODE_DEFAULT_FIELDS = NODE_FIELDS[:4]        # draw_in only when asked for
ELEMENT_FIELDS = ["stress", "strain", "thickness", "moment", "stress_fibre", "shear_angle", "eps1", "eps2"]
def prescribe_dim(type_: str | None, dof: str | None) -> str:
    """Dimension of boundary[].prescribe.scale for a prescribed `type` and `dof`."""
    rot = isinstance(dof, str) and dof.startswith("r")
    if type_ == "displacement":
        return "rotation" if rot else "length"
    return "rate" if rot else "velocity"


# ------------------------------------------------------------------------------ sections

def _units() -> dict:
    return obj(
        "The deck's consistent unit system (also the solver's). Bare numbers in the deck are in "
        "this system; derived units follow (mm/ms/kg: force kN, stress GPa, energy J, density "
        "kg/mm^3, velocity mm/ms).",
        {
            "length": enum(["mm", "m", "cm", "in"], "Length unit.", default="mm"),
            "time": enum(["ms", "s", "us"], "Time unit.", default="ms"),
            "mass": enum(["kg", "g", "t", "lb"], "Mass unit.", default="kg"),
        },
        default={"length": "mm", "time": "ms", "mass": "kg"},
    )


def _annotation_only(prop: dict) -> dict:
    """A copy of a property schema for the outer union of material keys: without a default,
    so a key of one material type is never filled into a material of another type."""
    p = copy.deepcopy(prop)
    p.pop("default", None)
    p["x-no-fill"] = True
    return p


def _material() -> dict:
    """A material card: the registered laws' fragments (physics/materials), one ``then``
    branch per type."""
    from ..physics.materials import LAWS
    types = list(LAWS)
    branches = {}
    for name, law in LAWS.items():
        s = law.schema()
        s["properties"] = {"type": enum(types, "Material model."), **s["properties"]}
        s["required"] = ["type", *s.get("required", [])]
        branches[name] = s
    # The outer mapping lists every key of every type (editors complete them all); the
    # `then` branch of the material's type allows only that type's keys.
    union = {k: _annotation_only(v) for s in branches.values()
             for k, v in s["properties"].items()}
    kinds = [f"`type: {n}` ({', '.join(k for k in s['properties'] if k != 'type')})"
             for n, s in branches.items()]
    return {
        "description": "A material: " + ", ".join(kinds[:-1]) + " or " + kinds[-1] + ".",
        "type": "object",
        "required": ["type"],
        "properties": union,
        "additionalProperties": False,
        "allOf": [{"if": {"properties": {"type": {"const": n}}, "required": ["type"]},
                   "then": s} for n, s in branches.items()],
    }


def _plate() -> dict:
    return obj(
        "A generated flat rectangular plate of quads. Give exactly one of elements or "
        "element_size.",
        {
            "size": vector("length", 2, "Plate size [lx, ly] (> 0).", component="side length",
                           exclusiveMinimum=0),
            "elements": {
                "description": "Number of elements [nx, ny] (each >= 1).",
                "type": "array",
                "items": integer("number of elements along one side (>= 1)", minimum=1),
                "minItems": 2, "maxItems": 2,
                "x-expected": "a list [nx, ny] of two integers >= 1",
            },
            "element_size": quantity("length", "Target element size (> 0); nx = round(lx / h), "
                                     "at least 1.", exclusiveMinimum=0),
            "origin": vector("length", 3, "The plate's first corner [x, y, z] before rotation.",
                             default=[0, 0, 0]),
            "rotation": quantity("angle", "In-plane rotation of the whole plate about its origin, "
                                 "about z.", default=0),
            "mesh_angle": quantity("angle", "Rotation of the mesh lines inside the rectangle; not "
                                   "0 gives a mesh of rotated lines clipped to the rectangle.",
                                   default=0),
        },
        required=["size"],
        exactly_one=["elements", "element_size"],
    )


def _part() -> dict:
    plate = _plate()
    mesh_file = obj(
        "A mesh read from a file (any format meshio reads; shell cells: triangles and quads).",
        {
            "path": string("Mesh file, relative to the deck file.", minLength=1),
            "scale": quantity("dimensionless", "Multiplies the file's coordinates (> 0).",
                              default=1, exclusiveMinimum=0),
            "translate": vector("length", 3, "Added to the (scaled) coordinates.",
                                default=[0, 0, 0]),
        },
        required=["path"],
    )
    sphere = obj(
        "A generated closed sphere of 6 x divisions^2 quads (a cube projected on the sphere), "
        "normals outward (balloons, closed bladders).",
        {"radius": quantity("length", "Sphere radius (> 0).", exclusiveMinimum=0),
         "divisions": integer("Elements along each edge of the cube (>= 1).", minimum=1),
         "centre": vector("length", 3, "Centre [x, y, z].", default=[0, 0, 0])},
        required=["radius", "divisions"],
    )
    box = obj("An axis-aligned box.",
              {"min": vector("length", 3, "Lower corner [x, y, z]."),
               "max": vector("length", 3, "Upper corner [x, y, z] (>= min).")},
              required=["min", "max"])
    imperfection = obj(
        "A smooth out-of-plane imperfection that lets a flat sheet wrinkle (a perfectly flat "
        "sheet under in-plane load never leaves its plane): the nodes move along the shell "
        "normal by a random field of plane waves of the given wavelength, scaled to the "
        "amplitude; null: none.",
        {"amplitude": quantity("length", "Largest normal offset (> 0), e.g. 1e-3 x thickness.",
                               exclusiveMinimum=0),
         "wavelength": quantity("length", "Wavelength of the waves (> 0), e.g. 4 elements.",
                                exclusiveMinimum=0),
         "seed": integer("Random seed (>= 0); the same seed gives the same field.", minimum=0,
                         default=0)},
        required=["amplitude", "wavelength"], nullable=True)
    mesh = obj("The part's mesh: exactly one of plate, sphere or file.",
               {"plate": plate, "sphere": sphere, "file": mesh_file,
                "remove": array("Elements whose centres lie in any of these boxes are removed "
                                "(cut-outs, e.g. the corners of a picture-frame specimen); "
                                "nodes left without an element go too.", box, default=[]),
                "imperfection": imperfection},
               exactly_one=["plate", "sphere", "file"])
    section = obj(
        "Shell section.",
        {
            "material": name_ref("material", "Name of a material defined under materials."),
            "thickness": quantity("length", "Shell thickness (> 0).", exclusiveMinimum=0),
            "fibre_angle": quantity("angle", "Direction 1 measured from the part's x axis, "
                                    "projected on each element.", default=0),
            "fibre_reference": enum(["axis", "mesh"], "What fibre_angle is measured from: "
                                    "axis, the part's x axis projected on each element (one "
                                    "mesh for all plies with per-ply angles); mesh, the mesh's "
                                    "own fibre direction of each element (the grid lines of a "
                                    "plate with mesh_angle; cell data fibre1 of a file, as "
                                    "afpform drape writes; else each element's first edge), "
                                    "for a ply meshed along its own fibres.", default="axis"),
            "shear_factor": quantity("dimensionless", "Transverse shear correction factor (> 0).",
                                     default=5 / 6, exclusiveMinimum=0),
            "fibre_bending": quantity(
                "force", "In-plane flexural rigidity of the ply's fibres per width, D "
                "(> 0; energy 1/2 D kappa^2 per area, kappa the fibre lines' curvature within "
                "the surface; about G12 t w for tows of width w): hinge springs on the fibre "
                "lines of nodes, so the ply must be meshed along its fibres; null: none.",
                nullable=True, exclusiveMinimum=0),
            "tows": obj(
                "The AFP tows of the ply (afp_ud materials): straight boundaries along the "
                "fibres, width apart, through the point boundary_at, in the reference "
                "configuration. An element that a boundary crosses has its transverse tension "
                "scaled by boundary_strength, so the ply splits at its tow boundaries, not at an "
                "element row that the mesh picks; null: a continuous ply.",
                {"width": quantity("length", "Tow width (> 0), e.g. 6.35 mm.",
                                   exclusiveMinimum=0),
                 "boundary_at": vector("length", 3, "A point on a tow boundary [x, y, z].",
                                       default=[0.0, 0.0, 0.0]),
                 "boundary_strength": quantity("dimensionless", "Transverse tension of the "
                                               "elements on a boundary over the card's curve "
                                               "(0 < s <= 1).", default=0.9,
                                               exclusiveMinimum=0, maximum=1)},
                required=["width"], nullable=True),
        },
        required=["material", "thickness"],
    )
    hourglass = obj(
        "Hourglass control of the one-point shell.",
        {
            "type": enum(["stiffness", "viscous"], "Hourglass control type.", default="stiffness"),
            "membrane": quantity("dimensionless", "Membrane hourglass coefficient (>= 0).",
                                 default=0.05, minimum=0),
            "bending": quantity("dimensionless", "Bending hourglass coefficient (>= 0).",
                                default=0.05, minimum=0),
            "rotation": quantity("dimensionless", "Drilling-rotation hourglass coefficient (>= 0).",
                                 default=0.05, minimum=0),
        },
        default={"type": "stiffness", "membrane": 0.05, "bending": 0.05, "rotation": 0.05},
    )
    damping = obj(
        "Mass-proportional damping of this part, f = -m q v; null: none.",
        {
            "q": quantity("rate", "Damping rate q (1/time, >= 0).", minimum=0),
            "curve": name_ref("curve", "Optional multiplier curve of time; null: constant.",
                              nullable=True),
            "dofs": _damping_dofs(),
        },
        required=["q"],
        nullable=True,
    )
    deformable = obj(
        "A deformable part: one mesh with one shell section.",
        {"mesh": mesh, "section": section, "hourglass": hourglass, "damping": damping},
        required=["mesh", "section"],
    )
    rigid_branch = obj(
        "A rigid part: a tool surface (no mesh, section, hourglass or damping).",
        {"rigid": _rigid()},
        required=["rigid"],
        **{"x-extra-message": "'{key}' is not allowed in a rigid part: a rigid part has only "
                              "'rigid' (mesh, section, hourglass and damping belong to "
                              "deformable parts)"},
    )
    union = {k: _annotation_only(v) for b in (deformable, rigid_branch)
             for k, v in b["properties"].items()}
    return {
        "description": "A part: deformable (mesh and section; hourglass and damping optional) "
                       "or rigid (rigid: a tool surface and its motion).",
        "type": "object",
        "properties": union,
        "additionalProperties": False,
        **exactly_one_of(["mesh", "rigid"]),
        "x-exactly-one-note": "a deformable part has mesh and section, a rigid part has rigid",
        "allOf": [
            {"if": {"required": ["rigid"]}, "then": rigid_branch},
            {"if": {"not": {"required": ["rigid"]}}, "then": deformable},
        ],
    }


# ------------------------------------------------------------------------------ rigid parts

def _rigid() -> dict:
    from ..model.surfaces import SURFACES
    kinds = {name: kind.schema() for name, kind in SURFACES.items()}
    for k in kinds.values():
        k["x-no-fill"] = True   # only the given kind is present
    surface = obj("The tool surface: exactly one of " + ", ".join(kinds) + ".",
                  kinds, exactly_one=list(kinds))
    axis = {a: obj(f"Motion along {a[1]}: the displacement is scale x curve(t); null: fixed "
                   f"along {a[1]}.",
                   {"curve": name_ref("curve", "Name of a curve (the time history)."),
                    "scale": length_value("Multiplies the curve (a length).", default=1)},
                   required=["curve"], nullable=True)
            for a in ("ux", "uy", "uz")}
    axis["rotation"] = obj(
        "Rotation about a fixed axis through the tool's reference point 'centre': the angle "
        "is scale x curve(t) (right-handed about 'axis'); null: no rotation.",
        {"axis": vector("dimensionless", 3, "Direction of the rotation axis (not zero)."),
         "curve": name_ref("curve", "Name of a curve (the angle history)."),
         "scale": quantity("rotation", "Multiplies the curve (an angle; a number is in "
                           "radians).", default=1)},
        required=["axis", "curve"], nullable=True)
    motion = obj("Prescribed rigid motion of the tool: translations ux, uy, uz and a rotation; "
                 "axes not given stay fixed.", axis,
                 default={"ux": None, "uy": None, "uz": None, "rotation": None})
    carrier = obj(
        "A carrier for free axes: the tool hangs on a carrier that moves as scale x curve(t) "
        "along the axis; it cannot get ahead of the carrier in the carrier's direction of "
        "travel (the sign of scale) but lags behind it where its contacts hold it back (a "
        "blankholder lowered with the punch that comes to rest on the laminate under its "
        "weight, without falling onto it); null: no carrier.",
        {a: obj(f"Carrier along {a[1]} (the axis must be free); null: none.",
                {"curve": name_ref("curve", "Name of a curve (the carrier's time history)."),
                 "scale": length_value("Multiplies the curve (a length).", default=1)},
                required=["curve"], nullable=True) for a in ("ux", "uy", "uz")},
        nullable=True)
    free = {"description": "Axes along which the tool moves freely under gravity and its contact "
                           "forces (e.g. a blankholder resting on the laminate: [uz]); needs "
                           "'mass'. An axis may be free or prescribed, not both.",
            "type": "array", "items": {"enum": ["ux", "uy", "uz"]}, "uniqueItems": True,
            "default": []}
    return obj("A rigid tool: its surface, prescribed motion and free axes.",
               {"surface": surface, "motion": motion, "free": free, "carrier": carrier,
                "centre": vector("length", 3, "Reference point of the tool: the centre of its "
                                 "rotation and of the contact moment in the histories; null: "
                                 "the centroid of the surface's vertices.", nullable=True),
                "mass": quantity("mass", "Mass of the tool (for free axes).", nullable=True,
                                 exclusiveMinimum=0),
                "force": vector("force", 3, "A constant force on the tool's free axes besides "
                                "its weight (e.g. a blankholder's pressing force on a small "
                                "mass that its carrier lowers); components on fixed or "
                                "prescribed axes must be 0.", default=[0, 0, 0]),
                "damping": obj("Mass-proportional damping of the free axes, f = -m q v (e.g. a "
                               "blankholder lowered onto the laminate in a damped settling "
                               "stage); null: none.",
                               {"q": quantity("rate", "Damping rate q (1/time, >= 0).",
                                              minimum=0),
                                "curve": name_ref("curve", "Optional multiplier curve of time; "
                                                  "null: constant.", nullable=True)},
                               required=["q"], nullable=True),
                "crop": obj("Keep only the surface's facets whose centres lie in this box "
                            "(e.g. the quarter of a tool that a quarter model by symmetry "
                            "touches); null: the whole surface. A default 'centre' is then the centroid "
                            "of the cropped surface.",
                            {"min": vector("length", 3, "Lower corner [x, y, z]."),
                             "max": vector("length", 3, "Upper corner [x, y, z].")},
                            required=["min", "max"], nullable=True)},
               required=["surface"])


def _contact_item() -> dict:
    friction_map = obj(
        "Orthotropic friction with a static/dynamic ratio decaying with the slip rate.",
        {"along": number("Friction coefficient along the fibres of the slave (>= 0).",
                         minimum=0),
         "across": allow_null(number("Friction coefficient across the fibres (>= 0); null: "
                                    "along.", minimum=0)),
         "static_ratio": number("Static / dynamic friction ratio (>= 1).", default=1,
                                minimum=1),
         "decay": {**quantity("slowness", "Decay constant c of the static ratio with the slip "
                              "rate v, exp(-c v) (time/length = 1/velocity, >= 0).",
                              default=0, minimum=0),
                   "x-expected": "a number or a string with units of time/length "
                                 "(1/velocity, e.g. '0.5 s/m')"},
         "velocity_curve": name_ref("curve", "Multiplier of mu as a function of the slip speed "
                                    "(x in the deck's velocity unit); null: none.",
                                    nullable=True),
         "pressure_curve": name_ref("curve", "Multiplier of mu as a function of the contact "
                                    "pressure (x in the deck's stress unit); null: none.",
                                    nullable=True),
         "hersey_curve": name_ref("curve", "Multiplier of mu as a function of the Hersey number "
                                  "H = viscosity x slip speed / pressure (x in the deck's "
                                  "length unit): a Stribeck curve; needs 'viscosity'.",
                                  nullable=True),
         "viscosity": quantity("viscosity", "Viscosity of the Hersey number (> 0).",
                               nullable=True, exclusiveMinimum=0)},
        required=["along"],
    )
    friction = {
        "description": "Coulomb friction: a coefficient (>= 0) or {along, across, "
                       "static_ratio, decay}.",
        "type": ["number", "object"],
        "oneOf": [number("Friction coefficient (>= 0), the same in every direction.",
                         minimum=0), friction_map],
        "default": 0,
        "x-expected": "a friction coefficient (a number >= 0) or a mapping {along, across, "
                      "static_ratio, decay}",
    }
    return obj(
        "Penalty contact of the slave part's nodes against the master's rigid surface.",
        {"slave": name_ref("deformable part", "A deformable part (its nodes touch the "
                           "master)."),
         "master": name_ref("part", "A rigid part (its surface) or another deformable part "
                            "(ply on ply: the contact is then symmetric, both parts' nodes "
                            "against the other's shells, each surface at its half thickness), "
                            "or the slave itself (self contact: a ply folding onto itself)."),
         "friction": friction,
         "penalty": number("Penalty factor alpha, k = alpha m / dt^2 (0 < alpha <= 1).",
                           default=0.1, exclusiveMinimum=0, maximum=1),
         "damping": number("Normal damping ratio (0 <= zeta < 1).", default=0.2, minimum=0,
                           exclusiveMaximum=1),
         "stiffening": length_value("Non-linear penalty: reference penetration p_r of the spring "
                               "k p (1 + p / p_r), its tangent capped for stability; null: "
                               "linear.", nullable=True, exclusiveMinimum=0),
         "initial": enum(["report", "ignore", "remove"],
                         "Nodes that start inside the master: report them (the penalty pushes "
                         "them out), ignore the initial penetration (only deeper penetration "
                         "is resisted, and the offset shrinks as the node moves out), or remove "
                         "it (the nodes are moved onto the surface before the run, stress "
                         "free).", default="report"),
         "normal": enum(["closest", "smooth_max"],
                        "Ply contact (a deformable master): the normal force of a node that "
                        "penetrates several facets: the closest facet's, and the other walls "
                        "of a pocket turned by more than 60 deg (closest), or all of them as "
                        "the gradient of one potential of their smooth maximum penetration "
                        "(smooth_max: no pump in closing pockets; its penalty factor is "
                        "scaled by 6^(-1/4) = 0.639 so that over a vertex of the master, "
                        "where the smooth maximum is stiffest, it is the closest facet's "
                        "stiffness).", default="closest"),
         "tack": quantity("stress", "Tack between two deformable parts: touching nodes bond and "
                          "resist separation up to this stress (reference 1.0e-2 MPa); null: "
                          "none.", nullable=True, exclusiveMinimum=0),
         "tack_shear": quantity("stress", "Shear strength of a tack bond: a bonded node also holds "
                                "against slip, up to mu x its normal force plus this stress x "
                                "its area, whatever the normal force (the resin of a tacked "
                                "interface carries shear without pressure); null: a bond holds "
                                "in the normal direction only. Needs tack.", nullable=True,
                                exclusiveMinimum=0),
         "rebond": {"type": "boolean", "default": False,
                    "description": "Released tack bonds form again on a new touch."},
         "two_way": {"type": "boolean", "default": True, "x-expected": "true or false",
                     "description": "Two deformable parts: both parts' nodes against the "
                                    "other's shells (true), or only the slave's nodes against "
                                    "the master's shells (false: one pass, half the cost; "
                                    "for matching or finer slave meshes)."}},
        required=["slave", "master"],
    )


def _contacts() -> dict:
    item = _contact_item()
    return array("Contacts of deformable (slave) parts with rigid or deformable (master) parts.", item,
                 default=[])


def _contact_control() -> dict:
    s = obj(
        "Contact search settings (used when there are contacts).",
        {"margin": length_value("Search margin (> 0); null: the builder picks.", nullable=True,
                           exclusiveMinimum=0),
         "depth": length_value("Largest penetration depth still in contact (> 0); null: the "
                          "builder picks.", nullable=True, exclusiveMinimum=0)},
        default={"margin": None, "depth": None},
    )
    s["x-no-fill"] = True   # filled by the loader only for decks with contacts
    return s


def _set() -> dict:
    select = obj(
        "How the set's members are selected: exactly one of box, plane, edge, ids, all, "
        "boundary.",
        {
            "box": obj("Nodes inside the box (elements: whose centre is inside).",
                       {"min": vector("length", 3, "Lower corner [x, y, z]."),
                        "max": vector("length", 3, "Upper corner [x, y, z] (>= min).")},
                       required=["min", "max"]),
            "plane": obj(
                "Nodes on the plane (elements: whose centre is on it), within tol.",
                {"point": vector("length", 3, "A point of the plane [x, y, z]."),
                 "normal": vector("dimensionless", 3, "Plane normal [nx, ny, nz] (not zero)."),
                 "tol": quantity("length", "Distance tolerance (> 0); null: 1e-6 x model size "
                                 "(computed by the model builder).", nullable=True,
                                 exclusiveMinimum=0)},
                required=["point", "normal"]),
            "edge": enum(["xmin", "xmax", "ymin", "ymax"],
                         "An edge of a generated plate, in the plate's own unrotated frame "
                         "(part required)."),
            "ids": array("1-based node or element numbers within the part, as in mesh files "
                         "(part required).", integer("a 1-based number", minimum=1), minItems=1),
            "all": {"description": "Every node (or element) of the part, or of the model.",
                    "const": True, "x-expected": "true"},
            "boundary": {"description": "The nodes on the free boundary of the part (or of "
                                        "every part): edges used by one element only "
                                        "(elements: those with such a node).",
                         "const": True, "x-expected": "true"},
        },
        exactly_one=["box", "plane", "edge", "ids", "all", "boundary"],
    )
    return obj(
        "A named set of nodes or elements.",
        {
            "kind": enum(["nodes", "elements"], "What the set holds.", default="nodes"),
            "part": name_ref("part", "Restrict the selection to this part; null: the whole "
                             "model. Required for edge and ids.", nullable=True),
            "select": select,
        },
        required=["select"],
    )


def _boundary() -> dict:
    fix = {
        "description": "Fixed DOFs: a list (any subset of ux, uy, uz, rx, ry, rz) or one of "
                       "all, translations, rotations, or a mirror plane through the set (as "
                       "in Abaqus): xsymm (the plane normal to x: ux, ry, rz fixed), ysymm "
                       "(uy, rx, rz), zsymm (uz, rx, ry). Mirror edges are no free boundary "
                       "for the draw-in; a DOF fixed by two fix items (the node where two "
                       "mirror planes meet) keeps the first item's reaction.",
        "oneOf": [
            {"type": "array", "items": {"type": "string", "enum": DOFS, "description": "a DOF"},
             "minItems": 1, "uniqueItems": True, "description": "A list of DOF names."},
            {"type": "string", "enum": ["all", "translations", "rotations", "xsymm", "ysymm",
                                        "zsymm"],
             "description": "A group of DOFs or a mirror plane."},
        ],
        "x-expected": "a list of DOFs (ux, uy, uz, rx, ry, rz) or one of all, translations, "
                      "rotations, xsymm, ysymm, zsymm",
    }
    prescribe = obj(
        "Prescribed motion of one DOF: the DOF follows scale x curve(t).",
        {
            "dof": enum(DOFS, "The prescribed DOF."),
            "type": enum(["velocity", "displacement"], "What is prescribed."),
            "curve": name_ref("curve", "Name of a curve (the time history)."),
            "scale": {
                "description": "Multiplies the curve: a velocity or a length for ux/uy/uz, a "
                               "rate (rad per time) or a rotation (rad) for rx/ry/rz, following "
                               "type.",
                "type": ["number", "string"],
                "pattern": QUANTITY_PATTERN,
                "x-dim": "velocity|length|rate|rotation",
                "x-dim-by": ["type", "dof"],
                "default": 1,
            },
        },
        required=["dof", "type", "curve"],
    )
    tie = obj(
        "The nodes move with a rigid tool (its prescribed translation and rotation), e.g. a "
        "specimen clamped in the bars of a picture frame.",
        {"tool": name_ref("rigid part", "The rigid part the nodes are tied to (prescribed "
                          "motion only, no free axes)."),
         "along": enum(["all", "fibre"], "all: every translation; fibre: all but the in-plane "
                       "component across the ply's fibres at the node (rotating with the "
                       "tool): held along the fibre and out of plane, free to slide across.",
                       default="all"),
         "grip": quantity("force_per_length", "Clamp grip (> 0): along the ply's fibre at "
                          "the node the tie holds up to this force per length of the tied "
                          "edge (the node's share of it), and the node slips along the fibre "
                          "above it (rigid-plastic, in the tool's frame); null: held rigidly.",
                          nullable=True, exclusiveMinimum=0)},
        required=["tool"])
    item = obj(
        "A boundary condition on a node set: exactly one of fix, prescribe or tie.",
        {"set": name_ref("node set", "Name of a node set."), "fix": fix, "prescribe": prescribe,
         "tie": tie},
        required=["set"],
        exactly_one=["fix", "prescribe", "tie"],
    )
    return array("Boundary conditions.", item, default=[])


def _loads() -> dict:
    gravity = obj(
        "Gravity (body acceleration); null: none.",
        {"acceleration": vector("acceleration", 3, "Acceleration [gx, gy, gz]."),
         "curve": name_ref("curve", "Optional multiplier curve; null: constant.", nullable=True)},
        required=["acceleration"],
        nullable=True,
    )
    pressure = obj(
        "Follower pressure along the current element normal (positive along +normal).",
        {"set": name_ref("element set", "Name of an element set."),
         "value": quantity("stress", "Pressure."),
         "curve": name_ref("curve", "Optional multiplier curve; null: constant.", nullable=True)},
        required=["set", "value"],
    )
    point = obj(
        "Point force and moment applied at every node of a node set.",
        {"set": name_ref("node set", "Name of a node set."),
         "force": vector("force", 3, "Force [fx, fy, fz] at each node.", default=[0, 0, 0]),
         "moment": vector("moment", 3, "Moment [mx, my, mz] at each node.", default=[0, 0, 0]),
         "curve": name_ref("curve", "Optional multiplier curve; null: constant.", nullable=True)},
        required=["set"],
    )
    damping = obj(
        "Mass-proportional damping f = -m q v.",
        {"q": quantity("rate", "Damping rate q (1/time, >= 0).", minimum=0),
         "curve": name_ref("curve", "Optional multiplier curve; null: constant.", nullable=True),
         "dofs": _damping_dofs(),
         "parts": array("Damped parts (default: all parts).",
                        name_ref("part", "a part name"), minItems=1)},
        required=["q"],
    )
    return obj(
        "External loads.",
        {"gravity": gravity,
         "pressure": array("Pressure loads.", pressure, default=[]),
         "point": array("Point loads.", point, default=[]),
         "damping": array("Global mass-proportional damping.", damping, default=[])},
    )


def _damping_dofs() -> dict:
    return enum(["all", "translations", "rotations"],
                "The nodal DOFs damped: all; the translations (f = -m q v); or the rotations only "
                "(M = -I q w: the shells' rotational inertia is a numerical one, so this damps "
                "their rotational ringing without a drag on the laminate's motion).",
                default="all")


# A memory size: "16 GiB", "512 MB", "2e9 B" (binary and decimal prefixes).
MEMORY_PATTERN = r"^\s*(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*(B|[kKMGT]i?B)\s*$"
MEMORY_UNITS = {"B": 1, "kB": 1e3, "KB": 1e3, "MB": 1e6, "GB": 1e9, "TB": 1e12, "KiB": 2 ** 10,
                "kiB": 2 ** 10, "MiB": 2 ** 20, "GiB": 2 ** 30, "TiB": 2 ** 40}


def _memory_size(description: str) -> dict:
    return {"description": description + " A number is GiB; a string has a unit: B, kB, MB, "
                                         "GB, TB, KiB, MiB, GiB, TiB.",
            "type": ["number", "string", "null"], "exclusiveMinimum": 0,
            "pattern": MEMORY_PATTERN,
            "x-expected": "a memory size: a number of GiB or a string such as '16 GiB' or "
                          "'500 MB'"}


def _control() -> dict:
    return obj(
        "Time integration control.",
        {
            "end_time": quantity("time", "Simulated end time (> 0).", exclusiveMinimum=0),
            "dt_scale": number("Safety factor on the stable time step (0 < dt_scale <= 1).",
                               default=0.9, exclusiveMinimum=0, maximum=1),
            "dt_fixed": quantity("time", "Fixed time step (> 0; checked against the stable step: "
                                 "warning); null: automatic.", nullable=True, exclusiveMinimum=0),
            "mass_scaling": obj(
                "Mass scaling; null: none.",
                {"dt_min": quantity("time", "Add mass to elements whose stable step is below "
                                    "dt_min (> 0).", exclusiveMinimum=0),
                 "dynamic": {"description": "Also during the run: an element whose step "
                                            "falls below dt_min as it distorts gets the mass "
                                            "that brings it back (added to its nodes at "
                                            "constant momentum; the run reports the added "
                                            "mass, the energy balance counts the kinetic "
                                            "energy it takes out). false: at the start only.",
                             "type": "boolean", "default": False}},
                required=["dt_min"], nullable=True),
            "selective_mass_scaling": obj(
                "Selective mass scaling (physics.selective_mass): mass beta m_e added to the "
                "deformation modes of every shell element, none to its rigid translation, so "
                "the stable step grows by sqrt(1 + beta) while the laminate carried by the "
                "tools keeps its own mass and kinetic energy; the translations are then "
                "solved by preconditioned conjugate gradients in every step. null: none.",
                {"beta": number("Added mass of the deformation modes, a multiple of the element "
                                "mass (> 0).", exclusiveMinimum=0, maximum=100),
                 "tolerance": number("Relative residual of the solve (in the norm of its "
                                     "diagonal preconditioner).", default=1e-8,
                                     exclusiveMinimum=0, maximum=1e-2),
                 "max_iterations": integer("Iterations at most per step (the run stops with a "
                                           "message when a solve does not converge).",
                                           default=100, minimum=1)},
                required=["beta"], nullable=True),
            "dt_collapse": number("Stop if the step falls below this fraction of the initial "
                                  "step.", default=1e-3, minimum=0, exclusiveMaximum=1),
            "energy_error_limit": number("Stop if the relative energy error exceeds this (checked "
                                         "after 5 % of end_time).", default=0.10,
                                         exclusiveMinimum=0),
            "threads": integer("Worker threads; 0: all cores (--threads overrides).", default=0,
                               minimum=0),
            "dt_floor": quantity("time", "Smallest initial time step the run accepts (> 0): a "
                                 "stable step below it (or NaN, or zero) is a deck error naming "
                                 "the element. null: end_time / 1e10 (a run of more than 1e10 "
                                 "steps).", nullable=True, exclusiveMinimum=0),
            "max_memory": _memory_size("Most memory the model may need (the build's estimate: "
                                       "mesh, contacts, output requests); a deck that needs "
                                       "more is refused before the build. null: the memory of "
                                       "the machine."),
            "contact": _contact_control(),
        },
        required=["end_time"],
    )


def _output() -> dict:
    def hist(kind: str, fields: list, default: list | None = None) -> dict:
        return array(
            f"{kind.capitalize()} histories.",
            obj(f"History of the {kind} of a set.",
                {"set": name_ref(f"{kind[:-1]} set", f"Name of a {kind[:-1]} set."),
                 "fields": array(f"Recorded fields (default: {', '.join(default or fields)}).",
                                 enum(fields, "a field"), minItems=1, uniqueItems=True)},
                required=["set"]),
            default=[],
        )

    return obj(
        "Result files.",
        {
            "dir": string("Output directory, relative to the current directory (--out "
                          "overrides). Default results/<deck stem>.", minLength=1),
            "name": string("Name of the .pvd series and the frame files. Default: the deck "
                           "file's stem.", minLength=1, pattern=r"^[^/\\]+$",
                           **{"x-expected": "a file name (no slashes)"}),
            "histories": obj(
                "Time histories of nodes and elements.",
                {"every": quantity("time", "Sampling interval (> 0). Default end_time/200.",
                                   exclusiveMinimum=0),
                 "nodes": hist("nodes", NODE_FIELDS, NODE_DEFAULT_FIELDS),
                 "elements": hist("elements", ELEMENT_FIELDS)}),
            "frames": obj(
                "Full-field frames (VTK).",
                {"every": quantity("time", "Interval between frames (>= 0; 0 writes only the "
                                   "first and last frame). Default end_time/20.", minimum=0),
                 "wrinkle_length": quantity("length", "The wrinkle indicator counts waves "
                                            "up to this length as wrinkles, longer ones as "
                                            "the part's shape (> 0); null: 10 x the median "
                                            "element edge.", nullable=True,
                                            exclusiveMinimum=0),
                 "delamination_depth": quantity("length", "How far the opening between "
                                                "neighbour plies (frame field delamination, "
                                                "history contact/<a>-<b>/gap_max) is "
                                                "searched (> 0); null: 10 x the largest "
                                                "pair of half thicknesses, at least the "
                                                "contact depth.", nullable=True,
                                                exclusiveMinimum=0),
                 "tow_rotation": {
                     "description": "Plies whose fibre angle relative to a reference ply is "
                                    "written to the frames (cell fields tow_angle and "
                                    "tow_rotation, deg): {ply: reference ply}, e.g. each +-45 "
                                    "ply and the 0 ply next to it.",
                     "type": "object", "additionalProperties": name_ref("part", "a part name"),
                     "default": {}, "x-expected": "a mapping {ply: reference ply}"}}),
            "restart": obj(
                "Restart file <output dir>/restart.npz: the solver's whole state, from which "
                "afpform run --resume goes on as if the run had not stopped (docs/results-"
                "format.md). Written at output times, when the run ends, and when it is "
                "interrupted (Ctrl-C, SIGTERM); never when it fails.",
                {"write": {"description": "Write restart files.", "type": "boolean",
                           "default": True},
                 "every": quantity("time", "Simulation time between restart files (> 0); "
                                   "written at the first history or frame time after each "
                                   "interval, so they never change the steps. Default: "
                                   "output.frames.every (end_time/20 when that is 0).",
                                   exclusiveMinimum=0),
                 "keep": integer("How many restart files to keep: 1 keeps only the newest, "
                                 "restart.npz; N > 1 also keeps the N newest as "
                                 "restart-t<time>.npz (restart.npz is a second name of the "
                                 "newest, no extra space), so a run can be taken up again "
                                 "before an event with afpform run --resume-from FILE.",
                                 default=1, minimum=1)}),
            "progress": {"description": "Progress display on a terminal.", "type": "boolean",
                         "default": True},
        },
    )


def _experiment() -> dict:
    table = obj("Tabulated experiment curve (x, y in the test's output units).",
                {"x": array("Abscissae (increasing).", number("a number"), minItems=2),
                 "y": array("Ordinates.", number("a number"), minItems=2)}, required=["x", "y"])
    csv_ = obj("Experiment curve from a CSV file with a header row.",
               {"path": string("CSV file, relative to the deck.", minLength=1),
                "x": string("Column of the abscissa.", minLength=1),
                "y": string("Column of the ordinate.", minLength=1)}, required=["path", "x", "y"])
    piece = obj("One polynomial piece y = sum a_i x^i, valid up to x <= upto (null: beyond the "
                "previous piece).", {"upto": allow_null(number("Upper end of the piece.")),
                                     "coefficients": array("a_0, a_1, ...", number("a number"),
                                                           minItems=1)},
                required=["coefficients"])
    return obj("The measured result the test is compared with: a single value, a table, a CSV "
               "file or piecewise polynomial coefficients (exactly one).",
               {"value": number("A single measured value (e.g. the chord angle 41.5 deg, a "
                                "friction coefficient)."),
                "table": table, "csv": csv_,
                "polynomial": array("Polynomial pieces in increasing x.", piece, minItems=1),
                "scale": number("Multiplies the experiment's y (unit conversion, e.g. 1e-3 "
                                "for N to kN).", default=1),
                "source": string("Where the measured curve comes from (shown in the plot's "
                                 "legend).")},
               exactly_one=["value", "table", "csv", "polynomial"])


def _test() -> dict:
    return obj(
        "The characterization test this deck simulates (afpform post and calibrate read it): "
        "what to measure from the results and the experiment to compare with.",
        {"type": enum(["friction", "tensile", "bending", "picture_frame"], "The test."),
         "contact": string("friction: the contact pair '<slave>-<master>' whose tangential / "
                           "normal force is mu.", minLength=1),
         "set": name_ref("node set", "friction: the sled's nodes (slide distance); tensile: "
                         "the pulled grip (reaction and displacement)."),
         "tool": name_ref("rigid part", "picture_frame: the pulled bar (its displacement along "
                          "'direction' is the head displacement)."),
         "clamp": name_ref("node set", "bending: nodes at the clamp (chord start)."),
         "tip": name_ref("node set", "bending: nodes at the free tip (chord end)."),
         "direction": allow_null(enum(["x", "y", "z"], "tensile / picture_frame: the pull "
                                     "direction (null: x for tensile, y for picture_frame).")),
         "length": length_value("tensile: free length l0; bending: overhang l; picture_frame: "
                           "frame edge.", nullable=True, exclusiveMinimum=0),
         "width": length_value("tensile: specimen width b; bending: strip width.", nullable=True,
                          exclusiveMinimum=0),
         "thickness": length_value("Specimen thickness t0.", nullable=True, exclusiveMinimum=0),
         "experiment": _experiment()},
        required=["type"])


def _laminate() -> dict:
    item = _contact_item()
    contact = obj("Contact between neighbour plies (as a contacts entry without slave and "
                  "master); null: none.",
                  {k: v for k, v in item["properties"].items() if k not in ("slave", "master")},
                  nullable=True)
    return obj(
        "A flat stack of plies: parts <name>_01 (bottom) to <name>_NN, one plate each, stacked "
        "along +z by the spacing, with contacts between neighbours.",
        {"plate": _plate(),
         "material": name_ref("material", "Material of every ply."),
         "thickness": quantity("length", "Ply thickness (> 0).", exclusiveMinimum=0),
         "spacing": quantity("length", "Distance between the mid-surfaces of neighbour plies "
                             "(> 0); null: the thickness (touching plies).", nullable=True,
                             exclusiveMinimum=0),
         "plies": array("Fibre angles of the plies from the bottom (deg).",
                        quantity("angle", "a fibre angle"), minItems=1),
         "repeat": integer("The plies list repeated this many times (>= 1).", default=1,
                           minimum=1),
         "symmetric": {"description": "Mirror the (repeated) sequence: [0, 45] becomes "
                                      "[0, 45, 45, 0].", "type": "boolean", "default": False,
                       "x-expected": "true or false"},
         "mesh_along_fibres": {"description": "Mesh each ply along its own fibres (plate "
                                              "mesh_angle = the fibre angle, fibre_reference: "
                                              "mesh); false: one mesh for all plies, per-ply "
                                              "fibre angles.", "type": "boolean",
                               "default": False, "x-expected": "true or false"},
         "shear_factor": quantity("dimensionless", "Transverse shear correction factor (> 0).",
                                  default=5 / 6, exclusiveMinimum=0),
         "contact": contact,
         "ply_contacts": array(
             "Contacts that every ply takes part in as the slave (contacts entries without "
             "slave), e.g. the tool and a bladder: the edges and corners of every ply touch "
             "them, not only the outer plies'.",
             obj("A contacts entry without slave: each ply becomes its slave.",
                 {k: v for k, v in item["properties"].items() if k != "slave"},
                 required=["master"]), default=[])},
        required=["plate", "material", "thickness", "plies"],
    )


def _fluid_cell() -> dict:
    face = obj(
        "One piece of the cell's boundary: a deformable part, an element set or a rigid tool. "
        "Normals must point out of the gas (flip turns them).",
        {"part": name_ref("part", "All elements of a deformable part, or the surface of a "
                          "rigid part (a wall)."),
         "set": name_ref("element set", "An element set."),
         "flip": {"description": "Turn this piece's normals (default false; a cell of shells "
                                 "only is oriented automatically).", "type": "boolean",
                  "default": False, "x-expected": "true or false"}},
        exactly_one=["part", "set"],
    )
    pressure = obj(
        "Prescribed gauge pressure p(t) = value x curve(t) (the plain pressure ramp).",
        {"value": quantity("stress", "Gauge pressure."),
         "curve": name_ref("curve", "Optional multiplier curve of time; null: constant.",
                           nullable=True)},
        required=["value"],
    )
    inflow = obj(
        "Gas mass inflow rate mdot(t) = rate x curve(t); null: none (a sealed cell).",
        {"rate": quantity("mass_rate", "Mass inflow rate (>= 0 where the curve is 1)."),
         "curve": name_ref("curve", "Optional multiplier curve of time; null: constant.",
                           nullable=True),
         "max_pressure": quantity("stress", "Regulator: no inflow while the gauge pressure is "
                                  "at or above this (> 0); null: none.", nullable=True,
                                  exclusiveMinimum=0)},
        required=["rate"], nullable=True,
    )
    gas = obj(
        "An ideal gas: the pressure follows from its mass, the volume and the law.",
        {"law": enum(["isothermal", "adiabatic"], "isothermal: p V = m R T at the fixed "
                     "temperature; adiabatic: no heat exchange, the inflow brings the enthalpy "
                     "c_p T per unit mass.", default="isothermal"),
         "gas_constant": quantity("gas_constant", "Specific gas constant R (air 287 J/(kg*K)).",
                                  default="287.05 J/(kg*K)", exclusiveMinimum=0),
         "temperature": quantity("temperature", "Gas temperature (isothermal) or inflow and "
                                 "initial temperature (adiabatic); bare numbers are kelvin.",
                                 default="293.15 K", exclusiveMinimum=0),
         "gamma": number("Ratio of specific heats c_p / c_v (> 1; air 1.4).", default=1.4,
                         exclusiveMinimum=1),
         "initial_pressure": quantity("stress", "Initial absolute pressure (> 0); null: the "
                                      "ambient pressure.", nullable=True, exclusiveMinimum=0),
         "inflow": inflow},
    )
    return obj(
        "A closed gas volume (bladder, airbag): the pressure acts on its shells as a follower "
        "load p dV/dx; histories fluid/<name>/pressure, volume, mass, temperature, work.",
        {"boundary": array("The closed surface of the cell (shells and rigid walls).", face,
                           minItems=1),
         "pressure": pressure,
         "gas": gas,
         "initial_volume": quantity("volume", "For an open cell of shells (no walls) whose "
                                    "free edge is held (fixed translations): the gas volume "
                                    "at the start, e.g. bladder plus reservoir (> 0); the cell "
                                    "then holds it plus the volume its shells sweep. null: "
                                    "the cell must be closed.", nullable=True,
                                    exclusiveMinimum=0),
         "ambient_pressure": quantity("stress", "Pressure outside the cell (> 0); the load is "
                                      "the gauge pressure p - ambient.", default="101.325 kPa",
                                      exclusiveMinimum=0)},
        required=["boundary"],
        exactly_one=["pressure", "gas"],
    )


def build_schema() -> dict:
    """The deck schema (a new dict on every call)."""
    body = obj(
        "An afpform deck (format version 1): see docs/deck-format.md.",
        {
            "afpform": {"description": "Deck format version; must be 1.", "type": "integer",
                        "const": 1, "x-expected": "the format version 1 (afpform: 1)"},
            "title": string("Title of the analysis (stored in the results)."),
            "units": _units(),
            "include": array(
                "YAML files merged into this deck before validation, relative to the including "
                "file (recursively; cycles are an error). Mappings merge key by key, the "
                "including file wins; lists are replaced; later includes win over earlier ones.",
                string("a path", minLength=1),
                **{"x-expected": "a list of file paths"}),
            "curves": named_map("Named curves (tabulated functions of time or of another "
                                "variable).", curve_table(), "curve", default={}),
            "materials": named_map("Named materials.", _material(), "material", default={}),
            "parts": named_map("Named parts (at least one, counting laminate plies).", _part(),
                               "part", default={}),
            "laminates": named_map("Named flat ply stacks, expanded into parts and contacts.",
                                   _laminate(), "laminate", default={}),
            "sets": named_map("Named node and element sets.", _set(), "set", default={}),
            "boundary": _boundary(),
            "loads": _loads(),
            "contacts": _contacts(),
            "fluid_cells": named_map("Named fluid cells (closed gas volumes).", _fluid_cell(),
                                     "fluid cell", default={}),
            "control": _control(),
            "output": _output(),
            "test": _test(),
        },
        required=["afpform", "control"],
    )
    head = {"$schema": "https://json-schema.org/draft/2020-12/schema", "$id": SCHEMA_ID,
            "title": "afpform deck"}
    return {**head, **body}


_SCHEMA: dict | None = None


def deck_schema() -> dict:
    """The shared (cached) schema; do not modify it."""
    global _SCHEMA
    if _SCHEMA is None:
        _SCHEMA = build_schema()
    return _SCHEMA


def deck_json_schema() -> dict:
    """The deck's JSON Schema, for `afpform schema` (a fresh copy)."""
    return build_schema()
