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
stiffer spring. (This was not why the 2 mm quarter hemisphere inverted an element of ply3
at 66.3 ms with dt_min 1.0e-3 ms: it did so with either; docs/validation.md.)

Arrays: conn (e,4) int64, eref (e,NREF), epart (e,) int64, mass / inertia (n,) (State's,
changed in place), v / w (n,3) (changed in place), added (npart,) mass added per part
(accumulated).
"""

from __future__ import annotations

from .jit import kernel
from .shell_bt import REF_A0, REF_RHO, REF_T0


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
def add_element_mass(e, factor, conn, eref, epart, mass, inertia, v, w, added):
    """Scale element e's density by factor (> 1) and add the extra mass to its nodes (see the
    module docstring); returns the kinetic energy taken out at constant momentum."""
    rho = eref[e, REF_RHO]
    t0 = eref[e, REF_T0]
    area = eref[e, REF_A0]
    dm = rho * (factor - 1.0) * t0 * area
    eref[e, REF_RHO] = rho * factor
    added[epart[e]] += dm
    tri = conn[e, 3] == conn[e, 2]
    share = 1.0 / 3.0 if tri else 0.25
    arm = 0.125 * area + t0 * t0 / 12.0
    lost = 0.0
    for a in range(3 if tri else 4):
        lost += _add_node_mass(conn[e, a], share * dm, share * dm * arm, mass, inertia, v, w)
    return lost
