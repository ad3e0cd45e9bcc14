"""Deck unit systems and unit-string conversion.

A deck declares a consistent system ``{length, time, mass}`` (default mm/ms/kg);
every other dimension follows from it (force = mass·length/time², ...). Bare
numbers in a deck are already in that system; strings such as ``"1.5 psi"`` are
converted once at load with pint.

pint is imported, and its registry built, only when the first unit string is
met (``get_registry``), so loading a deck of bare numbers stays fast.
"""

from __future__ import annotations

import math
import re

# SI factor of each allowed base unit (to metre, second, kilogram).
LENGTH_UNITS = {"mm": 1e-3, "m": 1.0, "cm": 1e-2, "in": 0.0254}
TIME_UNITS = {"ms": 1e-3, "s": 1.0, "us": 1e-6}
MASS_UNITS = {"kg": 1.0, "g": 1e-3, "t": 1e3, "lb": 0.45359237}

DEFAULT_UNITS = {"length": "mm", "time": "ms", "mass": "kg"}

# Dimension name -> exponents of (length, time, mass).
DIMENSIONS: dict[str, tuple[int, int, int]] = {
    "length": (1, 0, 0),
    "time": (0, 1, 0),
    "mass": (0, 0, 1),
    "density": (-3, 0, 1),
    "stress": (-1, -2, 1),
    "force": (1, -2, 1),
    "moment": (2, -2, 1),
    "energy": (2, -2, 1),
    "velocity": (1, -1, 0),
    "acceleration": (1, -2, 0),
    "rate": (0, -1, 0),
    "viscosity": (-1, -1, 1),   # stress * time
    "volume": (3, 0, 0),
    "mass_rate": (0, -1, 1),
    "force_per_length": (0, -2, 1),   # a line load, a clamp's grip
    # per kelvin: energy / (mass * temperature); temperature itself is always kelvin
    "gas_constant": (2, -2, 0),
    "temperature": (0, 0, 0),
    "angle": (0, 0, 0),
    "rotation": (0, 0, 0),
    "dimensionless": (0, 0, 0),
}

# Example units shown in error messages.
EXAMPLES = {
    "length": "mm, m, in",
    "time": "ms, s, us",
    "mass": "kg, g, t, lb",
    "density": "kg/m^3, g/cm^3",
    "stress": "GPa, MPa, psi",
    "force": "N, kN, lbf",
    "moment": "N*m, kN*mm",
    "energy": "J, mJ",
    "velocity": "mm/s, m/min",
    "acceleration": "m/s^2",
    "rate": "1/s, 1/ms",
    "viscosity": "Pa*s, MPa*s",
    "volume": "mm^3, l, m^3",
    "mass_rate": "kg/s, g/ms",
    "force_per_length": "N/mm, kN/m",
    "gas_constant": "J/(kg*K)",
    "temperature": "K, degC",
    "angle": "deg, rad",
    "rotation": "rad, deg",
    "dimensionless": "%",
}

_SI_PREFIXES = {-9: "n", -6: "u", -3: "m", 0: "", 3: "k", 6: "M", 9: "G", 12: "T"}

_BARE_NUMBER = re.compile(r"^\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*$")

_NUMBER_AND_UNIT = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.+)$")

_registry = None


def get_registry():
    """The module's pint UnitRegistry (created on first use)."""
    global _registry
    if _registry is None:
        import pint

        _registry = pint.UnitRegistry()
    return _registry


class UnitError(ValueError):
    """A unit string that cannot be converted (the loader turns it into a DeckError)."""


class UnitSystem:
    """A consistent deck unit system: SI factors of every dimension and their names."""

    def __init__(self, length: str = "mm", time: str = "ms", mass: str = "kg"):
        if length not in LENGTH_UNITS or time not in TIME_UNITS or mass not in MASS_UNITS:
            raise UnitError(f"unsupported unit system {length}/{time}/{mass}")
        self.length, self.time, self.mass = length, time, mass
        self._base = (LENGTH_UNITS[length], TIME_UNITS[time], MASS_UNITS[mass])

    def si_factor(self, dim: str) -> float:
        """Size of one deck unit of `dim` in SI units (radians for angle/rotation)."""
        a, b, c = DIMENSIONS[dim]
        fl, ft, fm = self._base
        return fl**a * ft**b * fm**c

    # ------------------------------------------------------------------ names
    def _compound(self, a: int, b: int, c: int) -> str:
        num, den = [], []
        for name, e in ((self.mass, c), (self.length, a), (self.time, b)):
            if e > 0:
                num.append(name if e == 1 else f"{name}^{e}")
            elif e < 0:
                den.append(name if e == -1 else f"{name}^{-e}")
        s = "*".join(num) or "1"
        if den:
            s += "/" + "/".join(den) if len(den) == 1 else "/(" + "*".join(den) + ")"
        return s

    def _named(self, factor: float, symbol: str) -> str | None:
        e = math.log10(factor)
        k = round(e)
        if abs(e - k) < 1e-9 and k in _SI_PREFIXES:
            return _SI_PREFIXES[k] + symbol
        return None

    def name(self, dim: str) -> str:
        """A readable name of the deck unit of `dim` (e.g. 'GPa' for stress in mm/ms/kg)."""
        if dim == "angle":
            return "deg"
        if dim == "rotation":
            return "rad"
        if dim == "dimensionless":
            return "1"
        if dim == "length":
            return self.length
        if dim == "time":
            return self.time
        if dim == "mass":
            return self.mass
        if dim == "temperature":
            return "K"
        if dim == "gas_constant":
            energy = self._named(self.si_factor("energy"), "J")
            return (f"{energy}/({self.mass}*K)" if energy
                    else self._compound(*DIMENSIONS[dim]) + "/K")
        f = self.si_factor(dim)
        if dim in ("force", "stress", "energy"):
            sym = {"force": "N", "stress": "Pa", "energy": "J"}[dim]
            named = self._named(f, sym)
            if named:
                return named
        if dim == "moment":
            force = self._named(self.si_factor("force"), "N")
            if force:
                return f"{force}*{self.length}"
        if dim == "viscosity":
            stress = self._named(self.si_factor("stress"), "Pa")
            if stress:
                return f"{stress}*{self.time}"
        a, b, c = DIMENSIONS[dim]
        return self._compound(a, b, c)

    def names(self) -> dict[str, str]:
        """{"length": "mm", "time": "ms", "mass": "kg", "force": "kN", "stress": "GPa", ...}."""
        out = {"length": self.length, "time": self.time, "mass": self.mass}
        for dim in DIMENSIONS:
            if dim not in out:
                out[dim] = self.name(dim)
        return out

    # ------------------------------------------------------------------ conversion
    def convert(self, text: str, dim: str) -> float:
        """Convert a unit string such as "1.5 psi" to a float in this system's unit of `dim`.

        angle → degrees, rotation → radians. Raises UnitError (message says what was
        expected and what was found).
        """
        s = text.strip()
        if _BARE_NUMBER.match(s):
            if dim == "dimensionless":
                return float(s)
            hint = {"angle": f"write {s} without quotes for degrees",
                    "rotation": f"write {s} without quotes for radians"}.get(
                dim, f"write {s} without quotes for a value in the deck's units ({self.name(dim)})")
            raise UnitError(f"'{text}' has no units: {hint}, or add units of {dim} "
                            f"(e.g. {EXAMPLES[dim]})")
        ureg = get_registry()
        try:
            m = _NUMBER_AND_UNIT.match(s) if dim == "temperature" else None
            if m:     # offset units (degC) need the number and the unit apart
                q = ureg.Quantity(float(m.group(1)), m.group(2).strip())
            else:
                q = ureg.Quantity(s.replace("²", "^2").replace("³", "^3"))
        except Exception as exc:  # pint raises several kinds (undefined unit, syntax, ...)
            raise UnitError(f"cannot understand the units of '{text}': {_pint_reason(exc)}; "
                            f"expected units of {dim} (e.g. {EXAMPLES[dim]})") from None
        if not hasattr(q, "dimensionality"):  # parsed to a plain number
            q = ureg.Quantity(float(q))
        if dim in ("temperature", "gas_constant"):
            return self._convert_thermal(text, q, dim)
        want = DIMENSIONS[dim]
        got = _exponents(q.dimensionality)
        if (got is None or got != want) and dim == "dimensionless":
            raise UnitError(f"expected a plain number (no units), found '{text}' which is "
                            f"{_describe_dims(q.dimensionality)}")
        if got is None or got != want:
            raise UnitError(f"expected units of {dim} (e.g. {EXAMPLES[dim]}), found '{text}' "
                            f"which is {_describe_dims(q.dimensionality)}")
        try:
            si = float(q.to_base_units().magnitude)
        except Exception as exc:
            raise UnitError(f"cannot convert '{text}': {_pint_reason(exc)}") from None
        if not math.isfinite(si):
            raise UnitError(f"'{text}' is not a finite value")
        if dim == "angle":
            return math.degrees(si)
        if dim in ("rotation", "dimensionless"):
            return si
        return si / self.si_factor(dim)


    def _convert_thermal(self, text: str, q, dim: str) -> float:
        """Temperature (to kelvin, offset units such as degC allowed) or a gas constant
        (energy per mass and kelvin, to the deck's energy / mass per kelvin)."""
        want = "kelvin" if dim == "temperature" else "joule / kilogram / kelvin"
        try:
            si = float(q.to(want).magnitude)
        except Exception:
            raise UnitError(f"expected units of {dim} (e.g. {EXAMPLES[dim]}), found '{text}' "
                            f"which is {_describe_dims(q.dimensionality)}") from None
        if not math.isfinite(si):
            raise UnitError(f"'{text}' is not a finite value")
        return si if dim == "temperature" else si / self.si_factor(dim)


def _pint_reason(exc: Exception) -> str:
    names = getattr(exc, "unit_names", None)
    if names:
        if isinstance(names, str):
            names = [names]
        return ", ".join(f"'{n}'" for n in names) + " is not a known unit"
    msg = str(exc).strip() or type(exc).__name__
    return msg.splitlines()[0]


def _exponents(dimensionality) -> tuple[int, int, int] | None:
    d = dict(dimensionality)
    extra = set(d) - {"[length]", "[time]", "[mass]"}
    if extra:
        return None
    vals = (d.get("[length]", 0), d.get("[time]", 0), d.get("[mass]", 0))
    if any(v != int(v) for v in vals):
        return None
    return tuple(int(v) for v in vals)


def _describe_dims(dimensionality) -> str:
    exps = _exponents(dimensionality)
    if exps == (0, 0, 0):
        return "dimensionless"
    if exps is not None:
        for name, e in DIMENSIONS.items():
            if e == exps and name not in ("moment", "gas_constant", "temperature"):
                return f"a {name}" if name != "energy" else "an energy (or moment)"
    return f"of dimension {dimensionality}"
