"""Fill the kernels' bundles (physics.bundles) from a Model and its State.

A bundle's fields are filled by name: from the State where it has the attribute, else from
the Model (``cmass``: Model.mass). A feature the model does not use is None, so the step
kernel compiles without it (physics.bundles).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..physics import bundles as B

# bundle field -> Model attribute, where the names differ
_ALIASES = {"cmass": "mass"}
# scalar fields and their Python type (one numba type per field, whatever the Model holds)
_SCALARS = {"direct": bool, "ms_dt": float, "grav_curve": int, "contact_margin": float,
            "contact_cell": float, "contact_depth": float, "shell_margin": float,
            "shell_cell": float, "shell_depth": float, "sms_beta": float, "sms_tol": float,
            "sms_maxit": int}


def fill(kind: type[NamedTuple], model, state, **given) -> NamedTuple:
    """The bundle `kind` with its fields from `given`, else the state, else the model."""
    vals = []
    for f in kind._fields:
        if f in given:
            val = given[f]
        elif state is not None and f not in _ALIASES and hasattr(state, f):
            val = getattr(state, f)
        else:
            val = getattr(model, _ALIASES.get(f, f))
        if f in _SCALARS:
            val = _SCALARS[f](val)
        vals.append(val)
    return kind(*vals)


class StepBundles(NamedTuple):
    """The bundles of solver.kernels.advance after (sc, ctl), in its order."""
    nodes: B.Nodes
    shells: B.Shells
    tables: B.Tables
    loads: B.Loads
    cons: B.Constraints
    tools: B.Tools | None
    ties: B.Ties | None
    tc: B.ToolContact | None
    pc: B.PlyContact | None
    fluid: B.FluidCells | None
    sms: B.SelectiveMass | None
    nl: B.NonlocalShear | None
    fb: B.FibreBending | None


def has_tools(m) -> bool:
    """Whether the model has rigid tools, ties or fluid-cell walls (the Tools bundle)."""
    return bool(len(m.rig_x0) or len(m.tie_node) or len(m.fc_tri))


def step_bundles(model, state) -> StepBundles:
    """All bundles of the step kernel; the absent features None."""
    m, s = model, state
    return StepBundles(
        nodes=fill(B.Nodes, m, s), shells=fill(B.Shells, m, s), tables=fill(B.Tables, m, s),
        loads=fill(B.Loads, m, s), cons=fill(B.Constraints, m, s),
        tools=fill(B.Tools, m, s) if has_tools(m) else None,
        ties=fill(B.Ties, m, s) if len(m.tie_node) else None,
        tc=fill(B.ToolContact, m, s) if len(m.cs_node) else None,
        pc=fill(B.PlyContact, m, s) if len(m.sh_node) else None,
        fluid=fill(B.FluidCells, m, s) if len(m.fc_par) else None,
        sms=fill(B.SelectiveMass, m, s) if m.sms_beta > 0.0 else None,
        nl=fill(B.NonlocalShear, m, s) if len(m.nl_elem) else None,
        fb=fill(B.FibreBending, m, s) if len(m.fb_node) else None)


def shell_force_args(m, s, dt_prev: float, direct: bool = False) -> tuple:
    """Arguments of physics.shell_bt.shell_forces for one evaluation (tests, benchmarks):
    element forces in s.fe, or (direct, where the model's chunks allow it) summed into s.fint;
    no mass scaling."""
    return (fill(B.Nodes, m, s), fill(B.Shells, m, s, direct=bool(direct and m.direct), ms_dt=0.0),
            fill(B.Tables, m, s), float(dt_prev), 1.0)


def tool_contact_args(m, s, dt: float, init: bool, fext: np.ndarray) -> tuple:
    """Arguments of physics.contact.tool.contact_forces (penetration check, benchmarks):
    every entry evaluated (no far-entry skip), the forces into fext; the penalties from the
    model's masses."""
    return (fill(B.Nodes, m, s, fext=fext, cmass=m.mass), fill(B.Tools, m, s),
            fill(B.ToolContact, m, s), fill(B.Tables, m, s), float(dt), bool(init), -1.0, 0.0)


def ply_contact_args(m, s, dt: float, init: bool, fext: np.ndarray) -> tuple:
    """Arguments of physics.contact.ply.shell_contact_forces (penetration check, benchmarks):
    every entry evaluated (no far-entry skip), the forces into fext."""
    return (fill(B.Nodes, m, s, fext=fext), fill(B.PlyContact, m, s), fill(B.Tables, m, s),
            float(dt), bool(init), -1.0, 0.0)
