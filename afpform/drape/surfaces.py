"""Surfaces the kinematic draping (fishnet) algorithm can work on.

Every surface is given implicitly by a *level function* F(x) (zero on the
surface, positive on the surface's normal side, the side where the laminate
is) with its gradient, plus a *domain* (where the surface ends). The fishnet
needs three operations of a surface, all vectorised over points (m, 3):

- ``geodesic_step(p, t, L)``: the point on the surface at (chord) distance L
  from p along the geodesic leaving p with tangent t;
- ``tangent_toward(p, q)``: the unit tangent at p of the geodesic from p to q
  (the inverse of the step);
- ``circle_intersection(a, b, c, L)``: the point at distance L from both a and
  b (the intersection of the surface with the two spheres of radius L about
  a and b), on the far side from c.

The generic versions work on the level function alone (a one-parameter root
search on a circle, see :func:`arc_root`); the plane, the sphere and the
cylinder replace the geodesic step and the tangent by their closed forms
(straight line, great circle, helix), so a net on a developable surface is an
exact isometric image of a planar lattice.

Analytic surfaces: :class:`Plane` (optionally a bounded rectangle),
:class:`Sphere` (optionally a cap, e.g. a hemisphere), :class:`Cylinder`
(optionally a segment) and :class:`DoubleSine` (the formula of
:func:`afpform.model.tools.double_sine_height`). :class:`TriangulatedSurface`
is any triangle/quad mesh (a tools.py generator or a mesh file) with
closest-point projection accelerated by a k-d tree of the triangle centres
(scipy; a brute-force search when scipy is missing).

:func:`surface_from_spec` builds a surface from a ``{kind: {params}}``
mapping that uses the tools.py generator names and parameters of a deck's
rigid surfaces (``rectangle``, ``hemisphere_punch``, ``cylinder_segment``,
``double_sine``, ... , ``file``) plus ``plane``, ``sphere`` and ``cylinder``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

__all__ = [
    "ANALYTIC_KINDS",
    "Cylinder",
    "DoubleSine",
    "DrapeError",
    "Plane",
    "Sphere",
    "Surface",
    "TriangulatedSurface",
    "arc_root",
    "surface_from_spec",
]


class DrapeError(ValueError):
    """A drape that cannot be set up or computed (bad surface, seed, step, ...).

    ``key``: the name of the offending parameter when one is to blame (so a
    caller can point at it in a spec file), else None.
    """

    def __init__(self, message: str, key: str | None = None):
        super().__init__(message)
        self.message = message
        self.key = key


# --------------------------------------------------------------------------- small helpers

def _dot(a, b):
    return np.einsum("...k,...k->...", a, b)


def _unit(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return v / n


def _num(value, name: str, what: str, *, positive: bool = True, allow_zero: bool = False,
         maximum: float | None = None) -> float:
    if isinstance(value, bool):
        raise DrapeError(f"{what} {name} must be a number, got {value!r}", key=name)
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise DrapeError(f"{what} {name} must be a number, got {value!r}", key=name) from None
    if not math.isfinite(v):
        raise DrapeError(f"{what} {name} must be finite, got {value!r}", key=name)
    if positive and not (v > 0 or (allow_zero and v == 0)):
        raise DrapeError(f"{what} {name} must be {'>= 0' if allow_zero else '> 0'}, "
                         f"got {value!r}", key=name)
    if maximum is not None and v > maximum:
        raise DrapeError(f"{what} {name} must be at most {maximum:g}, got {value!r}", key=name)
    return v


def _vec(value, name: str, what: str, n: int = 3) -> np.ndarray:
    try:
        if isinstance(value, (str, bool)) or any(isinstance(v, (str, bool)) for v in value):
            raise TypeError
        a = np.array(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise DrapeError(f"{what} {name} must be {n} numbers, got {value!r}", key=name) from None
    if a.shape != (n,) or not np.all(np.isfinite(a)):
        raise DrapeError(f"{what} {name} must be {n} finite numbers, got {value!r}", key=name)
    return a


def _direction(value, name: str, what: str) -> np.ndarray:
    """A unit vector from a 3-vector or '+x', '-z', 'y', ... (the tool generators' parser)."""
    from ..model.mesh import MeshError
    from ..model.tools import _direction as tool_direction
    try:
        return tool_direction(value, f"{what} {name}")
    except MeshError as exc:
        raise DrapeError(str(exc), key=name) from None


def _choice(value, name: str, what: str, choices) -> str:
    if value not in choices:
        raise DrapeError(f"{what} {name} must be one of {', '.join(map(str, choices))}; "
                         f"got {value!r}", key=name)
    return value


def _flag(value, name: str, what: str) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise DrapeError(f"{what} {name} must be true or false, got {value!r}", key=name)
    return bool(value)


def _perpendicular(n: np.ndarray) -> np.ndarray:
    """A unit vector perpendicular to the unit vector n (global x projected, or y)."""
    ref = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e = ref - (ref @ n) * n
    return e / np.linalg.norm(e)


# --------------------------------------------------------------------------- root on an arc

#: a point is on the surface when |F| / |grad F| is below this times the surface scale
ON_SURFACE_TOL = 1e-10


def arc_root(surface: Surface, centre, radius, e1, e2, psi_max: float = 1.2):
    """Points X(psi) = centre + radius (cos psi e1 + sin psi e2) on the surface, psi nearest 0.

    All arguments are vectorised: centre, e1, e2 (m, 3) (e1, e2 orthonormal),
    radius (m,). Solves F(X(psi)) = 0 for |psi| <= psi_max by a damped Newton
    iteration from psi = 0; where that does not converge, by bisection in the
    sign change of F nearest psi = 0 on a sampling of [-psi_max, psi_max].
    Returns (X (m, 3), ok (m,)); X is NaN where no root was found (or the
    "root" is a jump of F, e.g. beyond the edge of a mesh).
    """
    c = np.asarray(centre, dtype=np.float64)
    r = np.asarray(radius, dtype=np.float64)[:, None]
    e1 = np.asarray(e1, dtype=np.float64)
    e2 = np.asarray(e2, dtype=np.float64)
    m = c.shape[0]
    # on-surface tolerance: relative to the surface size and to the coordinates (rounding)
    with np.errstate(invalid="ignore"):
        tol_all = ON_SURFACE_TOL * (surface.scale + np.linalg.norm(c, axis=1) + r[:, 0])
    out = np.full((m, 3), np.nan)
    ok = np.zeros(m, dtype=bool)
    if m == 0:
        return out, ok
    good = np.all(np.isfinite(c), axis=1) & np.isfinite(r[:, 0]) & (r[:, 0] > 0) \
        & np.all(np.isfinite(e1), axis=1) & np.all(np.isfinite(e2), axis=1)

    def point(idx, psi):
        return c[idx] + r[idx] * (np.cos(psi)[:, None] * e1[idx] + np.sin(psi)[:, None] * e2[idx])

    # ---- Newton from psi = 0
    idx = np.flatnonzero(good)
    tol = tol_all[idx]
    psi = np.zeros(idx.size)
    done = np.zeros(idx.size, dtype=bool)
    for _ in range(30):
        act = np.flatnonzero(~done)
        if act.size == 0:
            break
        ia = idx[act]
        x = point(ia, psi[act])
        f, g = surface.level_gradient(x)
        dx = r[ia] * (-np.sin(psi[act])[:, None] * e1[ia] + np.cos(psi[act])[:, None] * e2[ia])
        df = _dot(g, dx)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = -f / df
        bad = ~np.isfinite(step)
        step = np.clip(np.where(bad, 0.0, step), -0.25, 0.25)
        psi[act] += step
        conv = np.abs(step) * r[ia, 0] <= 1e-3 * tol[act]
        done[act[conv | bad]] = True
    x = point(idx, psi)
    f, g = surface.level_gradient(x)
    with np.errstate(divide="ignore", invalid="ignore"):
        res = np.abs(f) / np.linalg.norm(g, axis=1)
    conv = (res <= tol) & (np.abs(psi) <= psi_max) & np.all(np.isfinite(x), axis=1)
    out[idx[conv]] = x[conv]
    ok[idx[conv]] = True

    # ---- fallback: bracket the sign change nearest 0 and bisect
    rest = idx[~conv]
    if rest.size:
        ns = 49
        ps = np.linspace(-psi_max, psi_max, ns)
        rr = np.repeat(rest, ns)
        fs, _ = surface.level_gradient(point(rr, np.tile(ps, rest.size)))
        fs = fs.reshape(rest.size, ns)
        change = (np.sign(fs[:, :-1]) * np.sign(fs[:, 1:]) <= 0) \
            & np.isfinite(fs[:, :-1]) & np.isfinite(fs[:, 1:])
        mid = np.abs(0.5 * (ps[:-1] + ps[1:]))
        score = np.where(change, mid[None, :], np.inf)
        k = np.argmin(score, axis=1)
        has = np.isfinite(score[np.arange(rest.size), k])
        rest, k = rest[has], k[has]
        if rest.size:
            lo, hi = ps[k].copy(), ps[k + 1].copy()
            flo = fs[has][np.arange(rest.size), k]

            def bisect(sel, lo, hi, flo, count):
                for _ in range(count):
                    md = 0.5 * (lo + hi)
                    fm, _ = surface.level_gradient(point(sel, md))
                    left = np.sign(fm) * np.sign(flo) <= 0
                    hi = np.where(left, md, hi)
                    lo = np.where(left, lo, md)
                    flo = np.where(left, flo, fm)
                return lo, hi, flo

            def accept(sel, psi):
                x = point(sel, psi)
                f, g = surface.level_gradient(x)
                with np.errstate(divide="ignore", invalid="ignore"):
                    res = np.abs(f) / np.linalg.norm(g, axis=1)
                conv = (res <= tol_all[sel]) & np.all(np.isfinite(x), axis=1)
                out[sel[conv]] = x[conv]
                ok[sel[conv]] = True
                return conv

            # a few bisections, then Newton kept inside the bracket (fast on a smooth or
            # faceted F), then bisection to the end for what is left (a jump is rejected)
            lo, hi, flo = bisect(rest, lo, hi, flo, 14)
            psi = 0.5 * (lo + hi)
            for _ in range(8):
                x = point(rest, psi)
                f, g = surface.level_gradient(x)
                dx = r[rest] * (-np.sin(psi)[:, None] * e1[rest]
                                + np.cos(psi)[:, None] * e2[rest])
                with np.errstate(divide="ignore", invalid="ignore"):
                    step = -f / _dot(g, dx)
                psi = np.clip(np.where(np.isfinite(step), psi + step, psi), lo, hi)
            conv = accept(rest, psi)
            left = ~conv
            if left.any():
                sel = rest[left]
                lo, hi, flo = bisect(sel, lo[left], hi[left], flo[left], 46)
                accept(sel, 0.5 * (lo + hi))
    return out, ok


# --------------------------------------------------------------------------- base class

class Surface:
    """Base class: a level function, its domain and the three fishnet operations.

    Subclasses define ``level_gradient`` (and usually ``inside``,
    ``closest_point``, ``vertical_point``); ``scale`` is a characteristic
    length (tolerances are relative to it); ``bounded`` is False for a
    surface without an end (an infinite plane or cylinder, a whole sphere):
    the net extent must then be given.
    """

    kind = "surface"
    bounded = True
    scale = 1.0

    # -- to define
    def level_gradient(self, x):
        """(F (m,), grad F (m, 3)) at the points x (m, 3)."""
        raise NotImplementedError

    def inside(self, x) -> np.ndarray:
        """(m,) True where a point of the (extended) surface lies in the surface's domain."""
        return np.all(np.isfinite(x), axis=1)

    def closest_point(self, x) -> np.ndarray:
        """(m, 3) closest points of the (extended) surface (generic: Newton projection)."""
        x = np.asarray(x, dtype=np.float64).reshape(-1, 3)
        q = x.copy()
        for _ in range(100):
            f, g = self.level_gradient(q)
            gg = _dot(g, g)
            # project x on the tangent plane of q, then back on the surface along the normal
            q_new = x - (_dot(x - q, g) / gg)[:, None] * g
            f2, g2 = self.level_gradient(q_new)
            q_new = q_new - (f2 / _dot(g2, g2))[:, None] * g2
            d = np.linalg.norm(q_new - q, axis=1)
            q = q_new
            if np.all(d <= 1e-14 * self.scale):
                break
        for _ in range(3):
            f, g = self.level_gradient(q)
            q = q - (f / _dot(g, g))[:, None] * g
        return q

    def vertical_point(self, x: float, y: float) -> np.ndarray | None:
        """The highest point of the surface's domain on the vertical line (x, y), or None."""
        raise NotImplementedError

    @property
    def default_seed(self) -> np.ndarray:
        """A natural seed point (x, y, z) on the surface (its origin, pole, centre...)."""
        raise NotImplementedError

    def describe(self) -> str:
        return self.kind

    # -- derived
    def normal(self, x) -> np.ndarray:
        """(m, 3) unit normals (towards the normal side) at points of the surface."""
        _, g = self.level_gradient(np.asarray(x, dtype=np.float64).reshape(-1, 3))
        return _unit(g)

    def distance(self, x) -> np.ndarray:
        """(m,) distance of points from the (extended) surface."""
        x = np.asarray(x, dtype=np.float64).reshape(-1, 3)
        return np.linalg.norm(x - self.closest_point(x), axis=1)

    def tangent_plane(self, p, t) -> np.ndarray:
        """t projected on the tangent plane at p and normalised (NaN where degenerate)."""
        n = self.normal(p)
        t = t - _dot(t, n)[:, None] * n
        return _unit(t)

    def tangent_toward(self, p, q) -> np.ndarray:
        """(m, 3) unit tangent at p of the geodesic from p to q (generic: the chord projected
        on the tangent plane at p, exact on a sphere, second order elsewhere)."""
        p = np.asarray(p, dtype=np.float64)
        q = np.asarray(q, dtype=np.float64)
        return self.tangent_plane(p, q - p)

    def geodesic_step(self, p, t, length: float) -> np.ndarray:
        """(m, 3) points at chord distance ``length`` from p along the geodesic with tangent t.

        Generic: the point of the surface on the circle of radius ``length``
        about p in the plane of t and the normal at p (the normal section,
        which is the discrete geodesic condition: the curve's osculating plane
        holds the surface normal), the one nearest the direction t. NaN where
        there is none.
        """
        p = np.asarray(p, dtype=np.float64)
        n = self.normal(p)
        t = t - _dot(t, n)[:, None] * n
        t = _unit(t)
        x, ok = arc_root(self, p, np.full(p.shape[0], float(length)), t, n, psi_max=1.2)
        return x

    def circle_intersection(self, a, b, c, length: float) -> np.ndarray:
        """(m, 3) points X of the surface with |X - a| = |X - b| = length, on the far side from c.

        X lies on the circle of the two spheres' intersection (centre (a+b)/2,
        radius sqrt(L² - |ab|²/4), in the plane normal to ab); the root nearest
        the direction away from c is taken (a planar rhombus a, c, b, X has X
        exactly there). NaN where the spheres do not meet or no root exists.
        """
        a = np.asarray(a, dtype=np.float64)
        b = np.asarray(b, dtype=np.float64)
        c = np.asarray(c, dtype=np.float64)
        L = float(length)
        e = b - a
        dab = np.linalg.norm(e, axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            e = e / dab[:, None]
            rho2 = L * L - 0.25 * dab * dab
            mid = 0.5 * (a + b)
            w1 = mid - c
            w1 = w1 - _dot(w1, e)[:, None] * e
            w1 = _unit(w1)
            w2 = np.cross(e, w1)
        good = (dab > 1e-9 * L) & (rho2 > 1e-18 * L * L)
        rho = np.sqrt(np.where(good, rho2, np.nan))
        x, ok = arc_root(self, mid, rho, w1, w2, psi_max=1.2)
        return x


# --------------------------------------------------------------------------- plane

class Plane(Surface):
    """The plane through ``origin`` with unit ``normal``; optionally the rectangle
    |u| <= half_size[0], |v| <= half_size[1] in the in-plane axes (e1, e2) (e1 =
    global x projected on the plane, global y when the normal is near x, as
    tools.rectangle; e2 = normal × e1)."""

    kind = "plane"

    def __init__(self, origin=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), half_size=None):
        self.origin = _vec(origin, "origin", "plane")
        self.n = _direction(normal, "normal", "plane")
        self.e1 = _perpendicular(self.n)
        self.e2 = np.cross(self.n, self.e1)
        if half_size is None:
            self.half = None
            self.bounded = False
            self.scale = max(1.0, float(np.linalg.norm(self.origin)))
        else:
            self.half = np.array([float(half_size[0]), float(half_size[1])])
            self.bounded = True
            self.scale = float(np.hypot(*self.half))

    def level_gradient(self, x):
        x = np.asarray(x, dtype=np.float64)
        return (x - self.origin) @ self.n, np.broadcast_to(self.n, x.shape).copy()

    def inside(self, x):
        ok = np.all(np.isfinite(x), axis=1)
        if self.half is None:
            return ok
        d = np.asarray(x) - self.origin
        tol = 1e-9 * self.scale
        return ok & (np.abs(d @ self.e1) <= self.half[0] + tol) \
            & (np.abs(d @ self.e2) <= self.half[1] + tol)

    def closest_point(self, x):
        x = np.asarray(x, dtype=np.float64).reshape(-1, 3)
        return x - ((x - self.origin) @ self.n)[:, None] * self.n

    def vertical_point(self, x, y):
        if abs(self.n[2]) < 1e-12:
            return None
        z = self.origin[2] - (self.n[0] * (x - self.origin[0])
                              + self.n[1] * (y - self.origin[1])) / self.n[2]
        p = np.array([[x, y, z]])
        return p[0] if self.inside(p)[0] else None

    @property
    def default_seed(self):
        return self.origin.copy()

    def normal(self, x):
        return np.broadcast_to(self.n, np.shape(x)).copy()

    def tangent_toward(self, p, q):
        return self.tangent_plane(np.asarray(p), np.asarray(q) - np.asarray(p))

    def geodesic_step(self, p, t, length):
        return np.asarray(p) + float(length) * self.tangent_plane(np.asarray(p), np.asarray(t))

    def describe(self):
        s = f"plane through {self.origin.tolist()} normal {self.n.round(6).tolist()}"
        if self.half is not None:
            s += f", {2 * self.half[0]:g} x {2 * self.half[1]:g}"
        return s


# --------------------------------------------------------------------------- sphere

class Sphere(Surface):
    """The sphere |x - centre| = radius, normals outward; optionally the cap of points
    whose angle from ``cap_axis`` (seen from the centre) is at most ``cap_angle``
    degrees (90: a hemisphere)."""

    kind = "sphere"

    def __init__(self, centre=(0.0, 0.0, 0.0), radius: float = 1.0, cap_axis=None,
                 cap_angle: float = 90.0):
        self.c = _vec(centre, "centre", "sphere")
        self.R = _num(radius, "radius", "sphere")
        self.scale = self.R
        if cap_axis is None:
            self.axis = None
            self.bounded = False
        else:
            self.axis = _direction(cap_axis, "cap_axis", "sphere")
            self.cos_cap = math.cos(math.radians(_num(cap_angle, "cap_angle", "sphere",
                                                      maximum=180.0)))
            self.bounded = True

    def level_gradient(self, x):
        d = np.asarray(x, dtype=np.float64) - self.c
        r = np.linalg.norm(d, axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            return r - self.R, d / r[:, None]

    def inside(self, x):
        ok = np.all(np.isfinite(x), axis=1)
        if self.axis is None:
            return ok
        d = np.asarray(x) - self.c
        return ok & ((d @ self.axis) >= self.cos_cap * np.linalg.norm(d, axis=1)
                     - 1e-9 * self.R)

    def closest_point(self, x):
        x = np.asarray(x, dtype=np.float64).reshape(-1, 3)
        return self.c + self.R * _unit(x - self.c)

    def vertical_point(self, x, y):
        h2 = self.R ** 2 - (x - self.c[0]) ** 2 - (y - self.c[1]) ** 2
        if h2 < 0:
            return None
        h = math.sqrt(h2)
        pts = np.array([[x, y, self.c[2] + h], [x, y, self.c[2] - h]])
        ins = self.inside(pts)
        return pts[0] if ins[0] else (pts[1] if ins[1] else None)

    @property
    def default_seed(self):
        if self.axis is not None:
            return self.c + self.R * self.axis
        return self.c + np.array([0.0, 0.0, self.R])

    def geodesic_step(self, p, t, length):
        """Exact: the great circle through p with tangent t, at chord ``length``."""
        p = np.asarray(p, dtype=np.float64)
        L = float(length)
        if L >= 2.0 * self.R:
            return np.full(p.shape, np.nan)
        delta = 2.0 * math.asin(L / (2.0 * self.R))
        n = _unit(p - self.c)
        t = _unit(t - _dot(t, n)[:, None] * n)
        return self.c + self.R * (math.cos(delta) * n + math.sin(delta) * t)

    def describe(self):
        s = f"sphere centre {self.c.tolist()} radius {self.R:g}"
        if self.axis is not None:
            ang = math.degrees(math.acos(max(-1.0, min(1.0, self.cos_cap))))
            s += f", cap of {ang:g} deg about {self.axis.round(6).tolist()}"
        return s


# --------------------------------------------------------------------------- cylinder

class Cylinder(Surface):
    """The circular cylinder of ``radius`` about the line through ``origin`` along ``axis``.

    ``outward``: normals away from the axis (laminate outside); False: toward
    it. Optionally a segment as tools.cylinder_segment: |s| <= length/2 along
    the axis from origin and the angle from the direction ``u`` (a unit
    vector normal to the axis) at most angle/2 degrees.
    """

    kind = "cylinder"

    def __init__(self, radius: float, origin=(0.0, 0.0, 0.0), axis="y", outward: bool = True,
                 length: float | None = None, angle: float | None = None, u=None):
        self.R = _num(radius, "radius", "cylinder")
        self.o = _vec(origin, "origin", "cylinder")
        self.a = _direction(axis, "axis", "cylinder")
        self.sign = 1.0 if _flag(outward, "outward", "cylinder") else -1.0
        if u is None:
            u = _perpendicular(self.a) if abs(self.a[2]) > 0.9 else np.array([0.0, 0.0, 1.0])
        u = np.asarray(u, dtype=np.float64)
        u = u - (u @ self.a) * self.a
        self.u = u / np.linalg.norm(u)
        self.w = np.cross(self.a, self.u)
        self.length = None if length is None else _num(length, "length", "cylinder")
        self.angle = None if angle is None else _num(angle, "angle", "cylinder", maximum=360.0)
        self.bounded = self.length is not None
        self.scale = self.R if self.length is None else max(self.R, self.length)

    def _radial(self, x):
        d = np.asarray(x, dtype=np.float64) - self.o
        s = d @ self.a
        rv = d - s[:, None] * self.a
        r = np.linalg.norm(rv, axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            return s, r, rv / r[:, None]

    def level_gradient(self, x):
        _, r, rh = self._radial(x)
        return self.sign * (r - self.R), self.sign * rh

    def inside(self, x):
        ok = np.all(np.isfinite(x), axis=1)
        s, _, rh = self._radial(x)
        tol = 1e-9 * self.scale
        if self.length is not None:
            ok &= np.abs(s) <= 0.5 * self.length + tol
        if self.angle is not None and self.angle < 360.0 - 1e-9:
            t = np.arctan2(rh @ self.w, rh @ self.u)
            ok &= np.abs(t) * self.R <= 0.5 * math.radians(self.angle) * self.R + tol
        return ok

    def closest_point(self, x):
        x = np.asarray(x, dtype=np.float64).reshape(-1, 3)
        s, _, rh = self._radial(x)
        return self.o + s[:, None] * self.a + self.R * rh

    def vertical_point(self, x, y):
        # |d - (d.a) a|² = R² with d = (x, y, z) - o, quadratic in z
        d0 = np.array([x, y, 0.0]) - self.o
        ez = np.array([0.0, 0.0, 1.0])
        pz = ez - (ez @ self.a) * self.a
        p0 = d0 - (d0 @ self.a) * self.a
        A, B, C = pz @ pz, 2.0 * (p0 @ pz), p0 @ p0 - self.R ** 2
        if A < 1e-14:
            return None
        disc = B * B - 4 * A * C
        if disc < 0:
            return None
        zs = sorted([(-B + math.sqrt(disc)) / (2 * A), (-B - math.sqrt(disc)) / (2 * A)],
                    reverse=True)
        pts = np.array([[x, y, z] for z in zs])
        ins = self.inside(pts)
        return pts[0] if ins[0] else (pts[1] if ins[1] else None)

    @property
    def default_seed(self):
        return self.o + self.R * self.u

    def tangent_toward(self, p, q):
        """Exact: the tangent at p of the helix (unrolled: straight line) from p to q."""
        p = np.asarray(p, dtype=np.float64)
        q = np.asarray(q, dtype=np.float64)
        _, _, rp = self._radial(p)
        _, _, rq = self._radial(q)
        et = np.cross(self.a, rp)
        dphi = np.arctan2(_dot(np.cross(rp, rq), self.a), _dot(rp, rq))
        da = (q - p) @ self.a
        return _unit(self.R * dphi[:, None] * et + da[:, None] * self.a)

    def geodesic_step(self, p, t, length):
        """Exact: the helix through p with tangent t, at chord ``length``."""
        p = np.asarray(p, dtype=np.float64)
        L = float(length)
        s0, _, rp = self._radial(p)
        et = np.cross(self.a, rp)
        tc, ta = _dot(t, et), t @ self.a
        nn = np.hypot(tc, ta)
        with np.errstate(invalid="ignore", divide="ignore"):
            tc, ta = tc / nn, ta / nn
        R = self.R
        # chord(sigma)² = 4 R² sin²(sigma tc / 2R) + sigma² ta² = L², Newton from sigma = L
        sig = np.full(p.shape[0], L)
        for _ in range(50):
            ph = sig * tc / (2.0 * R)
            g = 4.0 * R * R * np.sin(ph) ** 2 + (sig * ta) ** 2 - L * L
            dg = 2.0 * R * tc * np.sin(2.0 * ph) + 2.0 * sig * ta * ta
            with np.errstate(invalid="ignore", divide="ignore"):
                dsig = -g / dg
            sig = np.clip(sig + dsig, 0.5 * L, None)
            if np.all(~np.isfinite(dsig) | (np.abs(dsig) <= 1e-15 * L)):
                break
        ok = np.isfinite(sig) & (np.abs(sig * tc) < math.pi * R)
        dphi = sig * tc / R
        q = self.o + (s0 + sig * ta)[:, None] * self.a \
            + R * (np.cos(dphi)[:, None] * rp + np.sin(dphi)[:, None] * et)
        q[~ok] = np.nan
        return q

    def describe(self):
        s = f"cylinder radius {self.R:g} axis {self.a.round(6).tolist()} through {self.o.tolist()}"
        if self.length is not None:
            s += f", length {self.length:g}"
        if self.angle is not None:
            s += f", angle {self.angle:g} deg"
        return s


# --------------------------------------------------------------------------- double sine

class DoubleSine(Surface):
    """The Double Sine z = origin z + f(x - x0, y - y0) of tools.double_sine over the plan
    rectangle ``size`` centred on ``origin`` (f from tools.double_sine_height, so the
    formula is the same: 'sum' A (sin kx + sin ky), 'product' A sin kx sin ky,
    k = 2 pi / wavelength, cos instead of sin with ``peak_at_origin``).
    ``normal`` 'up': normals on the +z side; 'down': on the -z side."""

    kind = "double_sine"

    def __init__(self, wavelength: float, amplitude: float, size, origin=(0.0, 0.0, 0.0),
                 form: str = "sum", peak_at_origin: bool = False, normal: str = "up"):
        self.lam = _num(wavelength, "wavelength", "double sine")
        self.A = _num(amplitude, "amplitude", "double sine", positive=False)
        if np.ndim(size) == 0:
            lx = ly = _num(size, "size", "double sine")
        else:
            v = _vec(size, "size", "double sine", n=2)
            lx, ly = (_num(s, "size", "double sine") for s in v)
        self.half = np.array([0.5 * lx, 0.5 * ly])
        self.o = _vec(origin, "origin", "double sine")
        self.form = _choice(form, "form", "double sine", ("sum", "product"))
        self.peak = _flag(peak_at_origin, "peak_at_origin", "double sine")
        self.sign = 1.0 if _choice(normal, "normal", "double sine", ("up", "down")) == "up" \
            else -1.0
        self.scale = float(max(lx, ly, self.lam))

    def height(self, x, y):
        """(z, z_x, z_y) of the surface at plan points (absolute coordinates)."""
        from ..model.tools import double_sine_height
        z, zx, zy = double_sine_height(np.asarray(x) - self.o[0], np.asarray(y) - self.o[1],
                                       self.lam, self.A, self.form, self.peak)
        return z + self.o[2], zx, zy

    def level_gradient(self, x):
        x = np.asarray(x, dtype=np.float64)
        z, zx, zy = self.height(x[:, 0], x[:, 1])
        g = np.stack([-zx, -zy, np.ones_like(z)], axis=1)
        return self.sign * (x[:, 2] - z), self.sign * g

    def inside(self, x):
        x = np.asarray(x)
        tol = 1e-9 * self.scale
        return np.all(np.isfinite(x), axis=1) \
            & (np.abs(x[:, 0] - self.o[0]) <= self.half[0] + tol) \
            & (np.abs(x[:, 1] - self.o[1]) <= self.half[1] + tol)

    def vertical_point(self, x, y):
        z, _, _ = self.height(np.array([x]), np.array([y]))
        p = np.array([[x, y, float(z[0])]])
        return p[0] if self.inside(p)[0] else None

    @property
    def default_seed(self):
        z, _, _ = self.height(np.array([self.o[0]]), np.array([self.o[1]]))
        return np.array([self.o[0], self.o[1], float(z[0])])

    def describe(self):
        return (f"double sine ({self.form}) wavelength {self.lam:g} amplitude {self.A:g}, "
                f"{2 * self.half[0]:g} x {2 * self.half[1]:g} about {self.o.tolist()}")


# --------------------------------------------------------------------------- triangulated

def closest_on_triangles(p, a, b, c):
    """Closest points of triangles (a, b, c) to points p (all (..., 3), broadcast).

    Returns (q (..., 3), barycentric (..., 3)) (Ericson, Real-Time Collision
    Detection, 5.1.5, evaluated for every Voronoi region and selected).
    """
    ab, ac = b - a, c - a
    ap, bp, cp = p - a, p - b, p - c
    d1, d2 = _dot(ab, ap), _dot(ac, ap)
    d3, d4 = _dot(ab, bp), _dot(ac, bp)
    d5, d6 = _dot(ab, cp), _dot(ac, cp)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    with np.errstate(invalid="ignore", divide="ignore"):
        den = va + vb + vc
        v, w = vb / den, vc / den
        u = 1.0 - v - w
        # edges
        w_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        w_ac = d2 / (d2 - d6)
        v_ab = d1 / (d1 - d3)
    zero, one = np.zeros_like(u), np.ones_like(u)
    bary = np.stack([u, v, w], axis=-1)

    def put(cond, b0, b1, b2):
        nonlocal bary
        bary = np.where(cond[..., None], np.stack(np.broadcast_arrays(b0, b1, b2), axis=-1),
                        bary)

    put((va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0), zero, 1.0 - w_bc, w_bc)
    put((vb <= 0) & (d2 >= 0) & (d6 <= 0), 1.0 - w_ac, zero, w_ac)
    put((d6 >= 0) & (d5 <= d6), zero, zero, one)
    put((vc <= 0) & (d1 >= 0) & (d3 <= 0), 1.0 - v_ab, v_ab, zero)
    put((d3 >= 0) & (d4 <= d3), zero, one, zero)
    put((d1 <= 0) & (d2 <= 0), one, zero, zero)
    q = bary[..., 0:1] * a + bary[..., 1:2] * b + bary[..., 2:3] * c
    return q, bary


class TriangulatedSurface(Surface):
    """A surface given by triangles (nodes (n, 3), tri (t, 3)) or by an afpform Mesh
    (quads split along d13, triangles as degenerate quads).

    The level function is the signed distance to the triangles (sign of the
    closest triangle's normal: the normal side, counter-clockwise node
    order, is positive); points beyond the mesh's boundary have no zero of it
    and so are never on the surface. The tangent plane (for geodesic steps and
    fibre directions) uses the normals interpolated from area-weighted node
    normals (Phong), so generator directions do not jump at every facet edge.
    Closest points: the k nearest triangle centres from a scipy k-d tree,
    checked to be exact (every triangle that could be closer is included),
    or a brute-force search when scipy is missing.
    """

    kind = "triangulated"
    K = 12

    def __init__(self, nodes, triangles=None, name: str = "mesh"):
        if triangles is None:                       # an afpform Mesh
            mesh = nodes
            x = np.asarray(mesh.x, dtype=np.float64)
            conn = np.asarray(mesh.conn)
            tri_q = conn[:, 3] == conn[:, 2]
            triangles = np.concatenate([conn[:, [0, 1, 2]], conn[~tri_q][:, [0, 2, 3]]])
            nodes = x
        self.x = np.ascontiguousarray(nodes, dtype=np.float64)
        self.tri = np.ascontiguousarray(triangles, dtype=np.int64)
        if self.x.ndim != 2 or self.x.shape[1] != 3 or self.tri.ndim != 2 \
                or self.tri.shape[1] != 3 or self.tri.shape[0] == 0:
            raise DrapeError("a triangulated surface needs nodes (n, 3) and triangles (t, 3)")
        self.name = name
        self.a, self.b, self.c = (self.x[self.tri[:, k]] for k in range(3))
        cr = np.cross(self.b - self.a, self.c - self.a)
        area2 = np.linalg.norm(cr, axis=1)
        if not np.all(area2 > 0):
            raise DrapeError(f"{name}: {int(np.sum(~(area2 > 0)))} triangle(s) of zero area")
        self.fn = cr / area2[:, None]
        vn = np.zeros_like(self.x)
        for k in range(3):
            np.add.at(vn, self.tri[:, k], cr)
        self.vn = _unit(vn)
        self.centres = (self.a + self.b + self.c) / 3.0
        self.rmax = float(np.max(np.linalg.norm(
            np.stack([self.a, self.b, self.c], axis=1) - self.centres[:, None], axis=2)))
        span = self.x.max(0) - self.x.min(0)
        self.scale = float(np.linalg.norm(span))
        self._tree = None
        try:
            from scipy.spatial import cKDTree
            self._tree = cKDTree(self.centres)
        except ImportError:                          # pragma: no cover - scipy is optional
            self._tree = None

    # -- closest triangle
    def _query(self, p):
        """(closest point (m,3), triangle index (m,), barycentric (m,3)) for points p (m,3)."""
        p = np.asarray(p, dtype=np.float64).reshape(-1, 3)
        m = p.shape[0]
        q = np.full((m, 3), np.nan)
        tri = np.zeros(m, dtype=np.int64)
        bary = np.full((m, 3), np.nan)
        fin = np.all(np.isfinite(p), axis=1)
        idx = np.flatnonzero(fin)
        if idx.size == 0:
            return q, tri, bary
        nt = self.tri.shape[0]
        if self._tree is None:
            chunk = max(1, 2_000_000 // nt)
            for s in range(0, idx.size, chunk):
                ii = idx[s:s + chunk]
                cand = np.broadcast_to(np.arange(nt), (ii.size, nt))
                q[ii], tri[ii], bary[ii] = self._best(p[ii], cand)
            return q, tri, bary
        k = min(self.K, nt)
        dk, cand = self._tree.query(p[idx], k=k)
        if k == 1:
            dk, cand = dk[:, None], cand[:, None]
        qq, tt, bb = self._best(p[idx], cand)
        q[idx], tri[idx], bary[idx] = qq, tt, bb
        if k < nt:
            # exact unless a triangle whose centre is farther than the k-th could be closer
            dbest = np.linalg.norm(qq - p[idx], axis=1)
            redo = np.flatnonzero(dk[:, -1] < dbest + self.rmax)
            for r in redo:
                ii = idx[r]
                near = self._tree.query_ball_point(p[ii], dbest[r] + self.rmax * (1 + 1e-9))
                near = np.asarray(near if len(near) else cand[r], dtype=np.int64)
                q1, t1, b1 = self._best(p[ii:ii + 1], near[None, :])
                q[ii], tri[ii], bary[ii] = q1[0], t1[0], b1[0]
        return q, tri, bary

    def _best(self, p, cand):
        qs, bs = closest_on_triangles(p[:, None, :], self.a[cand], self.b[cand], self.c[cand])
        d2 = np.sum((qs - p[:, None, :]) ** 2, axis=2)
        j = np.argmin(d2, axis=1)
        r = np.arange(p.shape[0])
        return qs[r, j], cand[r, j], bs[r, j]

    def level_gradient(self, x):
        x = np.asarray(x, dtype=np.float64).reshape(-1, 3)
        q, t, _ = self._query(x)
        d = x - q
        s = _dot(d, self.fn[t])
        dist = np.linalg.norm(d, axis=1)
        f = np.where(s >= 0, dist, -dist)
        return f, self.fn[t].copy()

    def inside(self, x):
        x = np.asarray(x, dtype=np.float64).reshape(-1, 3)
        q, _, _ = self._query(x)
        return np.linalg.norm(x - q, axis=1) <= 1e-8 * self.scale

    def closest_point(self, x):
        q, _, _ = self._query(x)
        return q

    def distance(self, x):
        x = np.asarray(x, dtype=np.float64).reshape(-1, 3)
        return np.linalg.norm(x - self.closest_point(x), axis=1)

    def normal(self, x):
        _, t, b = self._query(x)
        n = (b[:, 0:1] * self.vn[self.tri[t, 0]] + b[:, 1:2] * self.vn[self.tri[t, 1]]
             + b[:, 2:3] * self.vn[self.tri[t, 2]])
        return _unit(n)

    def vertical_point(self, x, y):
        # triangles whose plan projection holds (x, y): barycentric coordinates in 2D
        a, b, c = self.a, self.b, self.c
        det = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1])
        ok = np.abs(det) > 1e-14 * self.scale ** 2
        with np.errstate(invalid="ignore", divide="ignore"):
            v = ((x - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (y - a[:, 1])) / det
            w = ((b[:, 0] - a[:, 0]) * (y - a[:, 1]) - (x - a[:, 0]) * (b[:, 1] - a[:, 1])) / det
        u = 1.0 - v - w
        eps = 1e-10
        hit = ok & (u >= -eps) & (v >= -eps) & (w >= -eps)
        if not hit.any():
            return None
        z = u * a[:, 2] + v * b[:, 2] + w * c[:, 2]
        k = np.flatnonzero(hit)[np.argmax(z[hit])]
        return np.array([x, y, z[k]])

    @property
    def default_seed(self):
        lo, hi = self.x.min(0), self.x.max(0)
        mid = 0.5 * (lo + hi)
        p = self.vertical_point(mid[0], mid[1])
        return p if p is not None else self.closest_point(mid[None])[0]

    def describe(self):
        return f"{self.name}: {self.x.shape[0]} nodes, {self.tri.shape[0]} triangles"


# --------------------------------------------------------------------------- specs

#: tools.py generators replaced by their exact analytic surface (the generator's h is unused)
ANALYTIC_KINDS = ("plane", "rectangle", "sphere", "hemisphere_punch", "cylinder",
                  "cylinder_segment", "double_sine")

#: the drape-only analytic kinds' parameters; a tool kind's are its deck keys
#: (model/surfaces.py) plus ``triangulated``
_ANALYTIC_PARAMS = {
    "plane": {"origin", "normal"},
    "sphere": {"radius", "centre", "center"},
    "cylinder": {"radius", "origin", "axis", "outward", "length", "angle"},
}
_ANALYTIC_REQUIRED = {"sphere": ("radius",), "cylinder": ("radius",)}


def _tool_kinds() -> dict:
    from ..model.surfaces import SURFACES
    return SURFACES


def surface_kinds() -> list[str]:
    """All kinds :func:`surface_from_spec` accepts."""
    return sorted(set(ANALYTIC_KINDS) | set(_tool_kinds()))


def surface_params(kind: str) -> set[str]:
    """The parameter names a kind accepts (for error messages and validation)."""
    tool = _tool_kinds().get(kind)
    if tool is None:
        return set(_ANALYTIC_PARAMS.get(kind, set()))
    return set(tool.keys()) | ({"triangulated"} if kind != "file" else set())


def _required(kind: str) -> tuple:
    """The keys an analytic surface needs (a tool kind's required deck keys but h)."""
    tool = _tool_kinds().get(kind)
    if tool is None:
        return _ANALYTIC_REQUIRED.get(kind, ())
    return tuple(k for k in tool.required() if k != "h")


def surface_from_spec(kind: str, params: dict | None, base_dir: str | Path = ".") -> Surface:
    """A surface from a deck-style ``{kind: params}`` entry.

    ``kind`` is a tools.py generator name (``rectangle``, ``hemisphere_punch``,
    ``cylinder_segment``, ``double_sine``, ``die``, ``curved_flange_tool``, ...),
    ``file`` (``path`` relative to ``base_dir``, ``scale``, ``translate``,
    ``flip_normals``) or one of ``plane`` (origin, normal), ``sphere`` (centre,
    radius) and ``cylinder`` (radius, origin, axis, outward, optional length and
    angle). The four generators with an analytic form (rectangle, hemisphere
    punch, cylinder segment, double sine) give that exact surface (their ``h``
    is accepted and unused) unless ``triangulated: true``, which drapes on the
    generator's mesh instead (h required); every other generator gives its
    mesh. Raises DrapeError (``key`` = the parameter at fault, if one is).
    """
    params = dict(params or {})
    if kind not in surface_kinds():
        raise DrapeError(f"unknown surface kind {kind!r}; expected one of "
                         f"{', '.join(surface_kinds())}")
    allowed = surface_params(kind)
    for k in params:
        if k not in allowed:
            raise DrapeError(f"unknown parameter {k!r} for surface {kind}; allowed: "
                             f"{', '.join(sorted(allowed))}", key=k)
    triangulated = params.pop("triangulated", False)
    if kind in _tool_kinds() and kind != "file":
        triangulated = _flag(triangulated, "triangulated", kind)
    if kind == "file":
        return _file_surface(params, base_dir)
    if kind in ANALYTIC_KINDS and not triangulated:
        for k in _required(kind):
            if params.get(k) is None:
                raise DrapeError(f"surface {kind} needs {k!r}", key=k)
        return _analytic(kind, {k: v for k, v in params.items() if v is not None})
    return _generator_mesh(kind, params)


def _analytic(kind: str, p: dict) -> Surface:
    if "h" in p:
        _num(p["h"], "h", kind)
    if kind == "plane":
        return Plane(p.get("origin", (0, 0, 0)), p.get("normal", "+z"))
    if kind == "rectangle":
        size = p["size"]
        if np.ndim(size) == 0:
            lx = ly = _num(size, "size", "rectangle")
        else:
            v = _vec(size, "size", "rectangle", n=2)
            lx, ly = (_num(s, "size", "rectangle") for s in v)
        return Plane(p.get("origin", (0, 0, 0)), p.get("normal", "+z"), (0.5 * lx, 0.5 * ly))
    if kind == "sphere":
        if "centre" in p and "center" in p:
            raise DrapeError("sphere: give centre or center, not both", key="center")
        return Sphere(p.get("centre", p.get("center", (0, 0, 0))), p["radius"])
    if kind == "hemisphere_punch":
        R = _num(p["radius"], "radius", "hemisphere_punch")
        o = _vec(p.get("origin", (0, 0, 0)), "origin", "hemisphere_punch")
        if _num(p.get("skirt", 0.0), "skirt", "hemisphere_punch", allow_zero=True) > 0:
            raise DrapeError("hemisphere_punch: the analytic surface has no skirt; use "
                             "triangulated: true (with h) to drape on the generator's mesh",
                             key="skirt")
        up = _choice(p.get("direction", "up"), "direction", "hemisphere_punch",
                     ("up", "down")) == "up"
        ez = np.array([0.0, 0.0, 1.0 if up else -1.0])
        return Sphere(o - R * ez, R, cap_axis=ez, cap_angle=90.0)
    if kind == "cylinder":
        return Cylinder(p["radius"], p.get("origin", (0, 0, 0)), p.get("axis", "y"),
                        p.get("outward", True), p.get("length"), p.get("angle"))
    if kind == "cylinder_segment":
        axis = p.get("axis", "y")
        if axis not in ("x", "y", "z", "+x", "+y", "+z"):
            raise DrapeError(f"cylinder_segment axis must be 'x', 'y' or 'z', got {axis!r}",
                             key="axis")
        name = axis.lstrip("+")
        u = (1.0, 0.0, 0.0) if name == "z" else (0.0, 0.0, 1.0)
        return Cylinder(p["radius"], p.get("origin", (0, 0, 0)), name, p.get("outward", True),
                        p["length"], p["angle"], u=u)
    if kind == "double_sine":
        return DoubleSine(p["wavelength"], p["amplitude"], p["size"], p.get("origin", (0, 0, 0)),
                          p.get("form", "sum"), p.get("peak_at_origin", False),
                          p.get("normal", "up"))
    raise AssertionError(kind)                    # pragma: no cover


def _generator_mesh(kind: str, params: dict) -> Surface:
    from ..model.mesh import MeshError
    tool = _tool_kinds()[kind]
    for name in tool.required():
        if params.get(name) is None:
            raise DrapeError(f"surface {kind} (triangulated) needs {name!r}", key=name)
    try:
        mesh = tool.mesh(params)
    except (MeshError, ValueError, TypeError) as exc:
        raise DrapeError(f"surface {kind}: {exc}") from None
    return TriangulatedSurface(mesh, name=f"{kind} mesh")


def _file_surface(params: dict, base_dir) -> Surface:
    from ..model.mesh import MeshError
    from ..model.surfaces import file_mesh
    if params.get("path") in (None, ""):
        raise DrapeError("surface file needs 'path'", key="path")
    if not isinstance(params["path"], str):
        raise DrapeError(f"surface file path must be a string, got {params['path']!r}",
                         key="path")
    path = Path(params["path"])
    if not path.is_absolute():
        path = Path(base_dir) / path
    scale = _num(params.get("scale", 1.0), "scale", "surface file")
    translate = _vec(params.get("translate", (0.0, 0.0, 0.0)), "translate", "surface file")
    flip = _flag(params.get("flip_normals", False), "flip_normals", "surface file")
    try:
        mesh = file_mesh(path, scale, translate, flip)
    except MeshError as exc:
        raise DrapeError(str(exc), key="path") from None
    return TriangulatedSurface(mesh, name=str(params["path"]))
