"""Python-side handle on the jitted time loop: advance to a time, read energies.

The integrator advances *to* requested times (output times land exactly) in
chunks of many steps inside numba; Python only checks status between chunks.
"""

from __future__ import annotations

import numpy as np

from ..errors import SolverError
from ..model.model import Model
from ..physics.bundles import StepControl
from . import kernels as K
from .bundles import step_bundles
from .state import State, init_state


class Integrator:
    """Explicit central-difference integration of a Model.

    dt_scale: safety factor on the stable step; dt_fixed: fixed step (0: automatic);
    dt_collapse: stop when the step falls below this fraction of the initial one. With
    selective mass scaling (model.sms_beta > 0, physics.selective_mass) the steps of the
    elements' lumped estimate grow by sqrt(1 + beta): self.dt_scale includes that factor.
    """

    def __init__(self, model: Model, state: State | None = None, *, dt_scale: float = 0.9,
                 dt_fixed: float = 0.0, dt_collapse: float = 1e-3):
        self.model = model
        self.state = state if state is not None else init_state(model)
        self.dt_scale = float(dt_scale) * float(np.sqrt(1.0 + model.sms_beta))
        self.dt_fixed = float(dt_fixed)
        dt0 = self.dt_scale * float(np.min(model.dt_elem0))
        if self.dt_fixed == 0.0 and not (np.isfinite(dt0) and dt0 > 0.0):
            # a NaN or zero step never reaches an output time: stop before the first step
            # (build_model refuses such decks already; this guards models built otherwise)
            e = int(np.flatnonzero(~(np.isfinite(model.dt_elem0) & (model.dt_elem0 > 0.0)))[0])
            raise SolverError(f"the initial stable time step is {dt0:.3g}", 0, 0.0,
                              f"element {e} of part {model.part_names[int(model.epart[e])]}")
        self.dt_floor = float(dt_collapse) * dt0 if self.dt_fixed == 0.0 else 0.0
        self._bundles = step_bundles(model, self.state)
        self._initial_energy_pending = True

    def resumed(self) -> None:
        """The state was loaded from a restart file (solver.run): its initial kinetic energy
        is in the balance already."""
        self._initial_energy_pending = self.steps == 0

    # -- time stepping
    @property
    def time(self) -> float:
        return float(self.state.sc[K.SC_T])

    @property
    def steps(self) -> int:
        return int(self.state.sc[K.SC_STEP])

    @property
    def dt(self) -> float:
        return float(self.state.sc[K.SC_DTP])

    def advance(self, t_target: float, max_steps: int = 1 << 62) -> bool:
        """Step towards t_target; True when reached, False when max_steps ran out first.

        Raises SolverError (NaN/Inf, inverted element, time-step collapse) naming
        step, time and the offending node or element.
        """
        if self._initial_energy_pending:
            # kinetic energy of the initial velocities enters the balance as E0
            st = self.state
            self.state.sc[K.SC_E0] = (0.5 * (np.sum(st.mass[:, None] * st.v ** 2)
                                             + np.sum(st.inertia[:, None] * st.w ** 2))
                                      + self._added_kinetic(st.v, st.v))
            self._initial_energy_pending = False
        ctl = StepControl(float(t_target), int(max_steps), self.dt_scale, self.dt_fixed,
                          self.dt_floor)
        status, idx = K.advance(self.state.sc, ctl, *self._bundles)
        if status == K.ST_TARGET:
            return True
        if status == K.ST_MAXSTEPS:
            return False
        self._fail(status, idx)
        return False

    def _added_kinetic(self, va, vb) -> float:
        """1/2 va^T Lambda vb: the kinetic energy of selective mass scaling's added mass (0
        without it)."""
        m = self.model
        if m.sms_beta <= 0.0:
            return 0.0
        from ..physics.selective_mass import relative_kinetic_energy
        return float(relative_kinetic_energy(m.conn, m.eref, m.sms_beta, va, vb))

    def _fail(self, status, idx):
        s, m = self.state, self.model
        step, t = self.steps, self.time
        if status == K.ST_SOLVE:
            raise SolverError(f"the selective mass scaling's solve did not converge in "
                              f"{m.sms_maxit} iterations (control.selective_mass_scaling: raise "
                              f"max_iterations or tolerance, or lower beta)", step, t)
        if status == K.ST_NAN:
            bad = ~np.isfinite(s.v).all(axis=1) | ~np.isfinite(s.w).all(axis=1)
            node = int(np.flatnonzero(bad)[0]) if bad.any() else -1
            part = m.part_names[int(m.node_part[node])] if node >= 0 else "?"
            raise SolverError("numerical instability: non-finite velocity", step, t,
                              f"node {node} of part {part}, at {m.x0[node].tolist()}")
        part = m.part_names[int(m.epart[idx])]
        if status == K.ST_INVERTED:
            raise SolverError("element inverted or collapsed to zero area", step, t,
                              f"element {idx} of part {part}")
        if status == K.ST_COLLAPSE:
            raise SolverError(f"time step collapsed below {self.dt_floor:.3g} "
                              f"(initial {s.sc[K.SC_DT0]:.3g})", step, t, f"element {idx} of part {part}")
        raise SolverError(f"unknown solver status {status}", step, t)

    def initial_penetrations(self) -> list[str]:
        """Slave nodes that start inside a master surface: one line per contact pair.

        Runs the contact search and one force evaluation on the initial state (into a
        scratch force array; model.penetrations) and reads the gaps of the entries.
        """
        from .penetrations import evaluate_contacts, penetration_lines
        if not (len(self.model.cs_node) or len(self.model.sh_node)):
            return []
        evaluate_contacts(self.model, self.state, self.dt_scale * float(np.min(self.model.dt_elem0)))
        return penetration_lines(self.model, self.state)

    def hot_spot(self) -> str:
        """Where the motion is most violent: the node of largest velocity (for messages)."""
        speed = np.linalg.norm(np.nan_to_num(self.state.v, nan=np.inf), axis=1)
        n = int(np.argmax(speed))
        part = self.model.part_names[int(self.model.node_part[n])]
        return f"node {n} of part {part} (largest velocity {speed[n]:.3g}), at {self.model.x0[n].tolist()}"

    def phase_times(self) -> dict[str, float]:
        """Wall time [s] spent so far in each phase of the steps (solver.kernels.PHASES:
        elements with their material law and the stable step, tool contact search and forces,
        ply contact search and forces, nodes: loads, tools, gather, constraints and update),
        from the cycle counter (solver.clock)."""
        from .clock import counter_rate
        sc = self.state.sc
        total = float(sc[K.SC_CLK_STEP])
        cyc = [float(sc[K.SC_CLK + k]) for k in range(len(K.PHASES) - 1)]
        cyc.append(max(total - sum(cyc), 0.0))
        rate = counter_rate()
        return {name: c / rate for name, c in zip(K.PHASES, cyc, strict=True)}

    # -- energies and reactions
    def energies(self) -> dict[str, float]:
        """Energy balance at the current time (deck energy unit, J in mm/ms/kg).

        error = kinetic + internal + hourglass + damping + mass_scaling - external work -
        initial kinetic energy, where the external work includes the work of reactions at
        constrained DOFs and of contact forces on the shells; relative_error divides by the
        largest energy term or the gross external work (sum of |work| per node and step).
        contact_dissipation: friction and contact damping (part of the external work);
        tools: work of the rigid tools on the model (their contact forces and moments times
        their velocities); gravity: work of gravity on the nodes (part of the external work).
        Where no other loads or reactions do work, what the tools and gravity supply is what
        the external work counts plus what the contacts took out on the way:
        tools + gravity = external + contact_dissipation + cohesive + the penalty energy stored
        in the contacts (a contact whose discrete forces do net positive work breaks it);
        mass_scaling: the kinetic energy taken out by mass added during the run (at constant
        momentum, physics.mass_scaling).
        """
        sc = self.state.sc
        hg = float(sc[K.SC_EHG])
        ke = float(sc[K.SC_KE]) + self._added_kinetic(self.state.vold, self.state.v)
        wint = float(sc[K.SC_WINT])
        wext = float(sc[K.SC_WEXT] + sc[K.SC_WREAC])
        damp = float(sc[K.SC_WDAMP])
        e0 = float(sc[K.SC_E0])
        wms = float(sc[K.SC_WMS])
        if self.steps == 0:
            ke = e0
        err = ke + wint + damp + wms - wext - e0
        scale = max(abs(wext) + e0, ke + abs(wint) + abs(damp), float(sc[K.SC_WGROSS]), 1e-300)
        return {"kinetic": ke, "internal": wint - hg, "hourglass": hg, "damping": damp,
                "mass_scaling": wms,
                "external": wext, "contact_dissipation": float(sc[K.SC_WFRIC]),
                "cohesive": float(sc[K.SC_WCOH]), "tools": float(sc[K.SC_WTOOL]),
                "gravity": float(sc[K.SC_WGRAV]), "error": err,
                "relative_error": abs(err) / scale}

    def reactions(self) -> dict[str, np.ndarray]:
        """Reaction force and moment (6,) of each constrained set at the last step."""
        return {name: self.state.reac[g].copy() for g, name in enumerate(self.model.bc_group_names)}
