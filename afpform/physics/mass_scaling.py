"""Mass scaling during the run: mass added to the elements whose stable step falls below the
target as they distort (control.mass_scaling.dynamic).

At the build, elements whose step dt_scale * dt_e is below dt_min get the density that brings
them to dt_min (model.build.assemble_shells). With `dynamic`, the same happens at every step
to an element whose current step (it shrinks as the element shears or is compressed) falls
below dt_min: its density eref[e, REF_RHO] grows by the factor f = (dt_min / (dt_scale
dt_e))^2, and the mass (f - 1) rho t0 A0 and the rotational inertia that goes with it
(x (A0/8 + t0^2/12), as at the build) are added to its nodes in the shares of the build
(1/4, or 1/3 for a triangle). The nodes keep their momentum (v <- v m_old / m_new): the
kinetic energy that this takes out is returned, so that the energy balance can count it.
Mass is only ever added (the step of an element that relaxes again grows back to its own).

The contact penalties keep the build's masses (Model.mass; the integration's are
State.mass), so that a heavier slave node does not press on lighter master nodes with a
stiffer spring.

Arrays: conn (e,4) int64, eref (e,NREF), epart (e,) int64, mass / inertia (n,) (State's,
changed in place), v / w (n,3) (changed in place), added (npart,) mass added per part
(accumulated), ai (e,) the area of each element's rotational-inertia share (State.ai).

`follow_area` (always on for the laws with a directional step, physics.materials.slots.CWIN)
raises the rotational inertia of an element that spreads, so that its rotation mode does not
outrun the step.
"""

from __future__ import annotations

from .jit import kernel
from .shell_bt import AREA_FOLLOW_STEP, REF_A0, REF_RHO, REF_T0


@kernel
def _add_at_constant_momentum(n, dm, mass, v):
    """Add dm to mass[n] and scale v[n] (3,) so that mass * v stays; the kinetic energy lost."""
    m0 = mass[n]
    mass[n] = m0 + dm
    if m0 <= 0.0:
        return 0.0
    r = m0 / (m0 + dm)
    v2 = v[n, 0] * v[n, 0] + v[n, 1] * v[n, 1] + v[n, 2] * v[n, 2]
    for d in range(3):
        v[n, d] *= r
    return 0.5 * m0 * v2 * (1.0 - r)


@kernel
def _add_node_mass(n, dm, di, mass, inertia, v, w):
    """Add mass dm and inertia di to node n at constant momentum; the kinetic energy lost."""
    return (_add_at_constant_momentum(n, dm, mass, v)
            + _add_at_constant_momentum(n, di, inertia, w))


@kernel
def add_element_mass(e, factor, conn, eref, epart, mass, inertia, v, w, added, ai, rfac):
    """Scale element e's density by factor (> 1) and add the extra mass to its nodes (see the
    module docstring; the rotational inertia with the arm rfac ai[e] / 8 + t0^2 / 12, ai the
    area of follow_area, rfac as there); returns the kinetic energy taken out at constant
    momentum."""
    rho = eref[e, REF_RHO]
    t0 = eref[e, REF_T0]
    area = eref[e, REF_A0]
    dm = rho * (factor - 1.0) * t0 * area
    eref[e, REF_RHO] = rho * factor
    added[epart[e]] += dm
    tri = conn[e, 3] == conn[e, 2]
    share = 1.0 / 3.0 if tri else 0.25
    arm = 0.125 * rfac * ai[e] + t0 * t0 / 12.0
    lost = 0.0
    for a in range(3 if tri else 4):
        lost += _add_node_mass(conn[e, a], share * dm, share * dm * arm, mass, inertia, v, w)
    return lost


@kernel
def follow_area(e, ratio, conn, eref, inertia, w, ai, rfac):
    """The rotational inertia of a spreading element follows its area: when its area A0 ratio
    (ratio = A / A0, from the thickness law) exceeds ai[e] (1 + AREA_FOLLOW_STEP), its nodes get
    the inertia share m (A - ai) / 8 (m = rho t0 A0, the shares of the build) at constant
    angular momentum, and ai[e] = A. Returns the rotational kinetic energy taken out (a term
    of the balance).

    Why: the nodal rotational inertia m (A/8 + t0^2/12) of the Belytschko-Tsay shell is a
    numerical one, set for the element's size so that the rotation modes do not limit the
    step. Its transverse-shear rotation mode has the stiffness kappa G t0 A of the current
    area; a tow spread to 3x its width over inertias of the reference area needs a step 0.58
    of the square's, so a spread element on the fibres' step goes unstable at that mode.
    Only raised, never lowered (an element pressed together keeps its own).
    Quads only (triangles keep the altitude estimate, which has no rotation term). rfac: the
    factor on the area arm A/8 (1 + beta with selective mass scaling, physics.selective_mass;
    1 without)."""
    area = ratio * eref[e, REF_A0]
    if not area > ai[e] * (1.0 + AREA_FOLLOW_STEP) or conn[e, 3] == conn[e, 2]:
        return 0.0
    di = 0.25 * eref[e, REF_RHO] * eref[e, REF_T0] * eref[e, REF_A0] * 0.125 * rfac * (area - ai[e])
    ai[e] = area
    lost = 0.0
    for a in range(4):
        lost += _add_at_constant_momentum(conn[e, a], di, inertia, w)
    return lost
