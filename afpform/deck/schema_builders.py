"""Building blocks of the deck's JSON Schema (plain dicts): typed fields, mappings, curve
references. The deck schema (schema.py) and the declarations of material laws
(physics/materials) and tool surfaces (model/surfaces.py) are written with them. The custom
``x-`` keywords they set are described in schema.py. No import of the rest of afpform.
"""

from __future__ import annotations

# A unit string must start with a number: "1.5 psi", "-9.81 m/s^2", ".5 mm".
QUANTITY_PATTERN = r"^\s*[-+]?(\d|\.\d)"

# ------------------------------------------------------------------------------ builders

def allow_null(s: dict) -> dict:
    t = s.get("type")
    if isinstance(t, list):
        s["type"] = t + ["null"]
    elif isinstance(t, str):
        s["type"] = [t, "null"]
    return s


def quantity(dim: str, description: str, default=None, nullable: bool = False, **constraints) -> dict:
    """A number or a string with units of `dim`."""
    unit_note = {"angle": " Bare numbers are degrees.", "rotation": " Bare numbers are radians."}
    s = {
        "description": description + unit_note.get(dim, ""),
        "type": ["number", "string"],
        "pattern": QUANTITY_PATTERN,
        "x-dim": dim,
    }
    s.update(constraints)
    if default is not None:
        s["default"] = default
    return allow_null(s) if nullable else s


def number(description: str, default=None, **constraints) -> dict:
    s = {"description": description, "type": "number"}
    s.update(constraints)
    if default is not None:
        s["default"] = default
    return s


def integer(description: str, default=None, **constraints) -> dict:
    s = {"description": description, "type": "integer"}
    s.update(constraints)
    if default is not None:
        s["default"] = default
    return s


def string(description: str, default=None, nullable: bool = False, **kw) -> dict:
    s = {"description": description, "type": "string"}
    s.update(kw)
    if default is not None:
        s["default"] = default
    return allow_null(s) if nullable else s


def name_ref(what: str, description: str, nullable: bool = False) -> dict:
    return string(description, nullable=nullable, minLength=1, **{"x-expected": f"the name of a {what}"})


def enum(values: list, description: str, default=None) -> dict:
    s = {"description": description, "type": "string", "enum": list(values)}
    if default is not None:
        s["default"] = default
    return s


def vector(dim: str, n: int, description: str, default=None, component: str = "component",
           **item_constraints) -> dict:
    s = {
        "description": description,
        "type": "array",
        "items": quantity(dim, f"a {component} ({dim})", **item_constraints),
        "minItems": n,
        "maxItems": n,
        "x-expected": f"a list of {n} numbers or strings with units of {dim}",
    }
    if default is not None:
        s["default"] = default
    return s


def obj(description: str, properties: dict, required=(), nullable: bool = False,
        exactly_one: list | None = None, **kw) -> dict:
    """A mapping with exactly these keys. exactly_one: keys of which exactly one must be given."""
    s = {
        "description": description,
        "type": "object",
        "properties": properties,
        "additionalProperties": False,
    }
    if required:
        s["required"] = list(required)
    if exactly_one:
        s["oneOf"] = [{"required": [k]} for k in exactly_one]
    s.update(kw)
    return allow_null(s) if nullable else s


def exactly_one_of(groups: list) -> dict:
    """Schema keywords for "exactly one of these keys (or groups of keys) is given".

    groups: keys or lists of keys (a group is given as a whole). A key counts as given when
    present and not null (null-filled optional keys keep the resolved deck valid), and the
    keys of the other groups must then be absent or null.
    """
    groups = [[g] if isinstance(g, str) else list(g) for g in groups]
    branches = []
    for i, g in enumerate(groups):
        props = {k: {"description": "given (not null)", "not": {"type": "null"}} for k in g}
        for j, other in enumerate(groups):
            if j != i:
                for k in other:
                    props[k] = {"description": "not given (absent or null)", "type": "null"}
        branches.append({"required": list(g), "properties": props})
    return {"oneOf": branches, "x-exactly-one": groups}


def named_map(description: str, item: dict, what: str, **kw) -> dict:
    s = {
        "description": description,
        "type": "object",
        "propertyNames": {"minLength": 1},
        "additionalProperties": item,
        "x-expected": f"a mapping of {what} names to {what} definitions",
    }
    s.update(kw)
    return s


def array(description: str, items: dict, **kw) -> dict:
    s = {"description": description, "type": "array", "items": items}
    s.update(kw)
    return s


def curve_table() -> dict:
    point = {
        "description": "A point [x, y].",
        "type": "array",
        "items": {"type": "number", "description": "x or y"},
        "minItems": 2,
        "maxItems": 2,
        "x-expected": "a point [x, y] of two numbers",
    }
    return obj(
        "A tabulated function y(x), linear between points and constant beyond the ends. Give "
        "exactly one of x/y, points or csv. x must be strictly increasing (after x_scale)."
        " x_shift delays the curve: x -> x * x_scale + x_shift.",
        {
            "x": array("Abscissae (plain numbers, strictly increasing), same length as y.",
                       {"type": "number", "description": "an x value"}, minItems=1),
            "y": array("Ordinates (plain numbers), same length as x.",
                       {"type": "number", "description": "a y value"}, minItems=1),
            "points": array("Points [[x, y], ...] (x strictly increasing).", point, minItems=1),
            "csv": string("CSV file with two numeric columns x, y (optional header line); path "
                          "relative to the deck file.", minLength=1),
            "scale": number("Multiplies y.", default=1),
            "x_scale": number("Multiplies x (> 0).", default=1, exclusiveMinimum=0),
            "x_shift": number("Added to x after x_scale (e.g. a stroke that starts after a "
                              "settling stage).", default=0),
        },
        exactly_one=["x", "points", "csv"],
        dependentRequired={"x": ["y"], "y": ["x"]},
    )


def curve_ref(description: str, nullable: bool = False) -> dict:
    """A curve reference: the name of a deck curve or an inline curve table."""
    branches = [
        name_ref("curve", "The name of a curve defined under curves."),
        curve_table(),
    ]
    if nullable:
        branches.append({"description": "No curve.", "type": "null"})
    expected = ("a curve name or an inline curve {x: [...], y: [...]} or {points: [[x, y], "
                "...]}")
    return {
        "description": description + " A curve name (defined under curves) or an inline curve "
                       "({x, y}, {points} or {csv}, optional scale, x_scale and x_shift).",
        "type": ["string", "object"] + (["null"] if nullable else []),
        "oneOf": branches,
        "x-curve-ref": True,
        "x-expected": expected + (" or null" if nullable else ""),
    }


def nullable_number(description: str, **constraints) -> dict:
    return allow_null(number(description, **constraints))


def expected_phrase(schema: dict) -> str:
    dim = schema.get("x-dim")
    if dim:
        return f"a number or a string with units of {dim}"
    return "a number"


def length_value(description: str, default=None, nullable: bool = False, **constraints) -> dict:
    return quantity("length", description, default=default, nullable=nullable, **constraints)


def size_value(description: str) -> dict:
    """A length (a square) or [lx, ly], each > 0."""
    return {
        "description": description,
        "type": ["number", "string", "array"],
        "oneOf": [
            length_value("One side length (a square).", exclusiveMinimum=0),
            vector("length", 2, "Side lengths [lx, ly].", component="side length",
                   exclusiveMinimum=0),
        ],
        "x-expected": "a length (a square) or a list [lx, ly] of two lengths",
    }
