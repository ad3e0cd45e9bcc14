"""The history series of a run: what /histories holds (names, shapes, units, descriptions)
and how each value is read from the integrator between chunks (docs/results-format.md).

``define_series(hist, model, deck, forming, wall0)`` registers every series of a model with
the HistoryWriter and returns its getters; ``write_history`` appends one row. Adding a
history output is a series here: its ``add_series`` and its getter side by side.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

import numpy as np

from ..model.model import Model
from ..solver import fields
from ..solver import kernels as K

if TYPE_CHECKING:
    from ..solver.integrator import Integrator

ENERGY_NAMES = ("kinetic", "internal", "hourglass", "damping", "mass_scaling", "external",
                "error")


def added_mass(model: Model, integ: Integrator) -> np.ndarray:
    """Mass added by mass scaling per part (npart,): at the build and during the run."""
    return model.added_mass + integ.state.ms_added


def define_series(hist, model: Model, deck, forming=None, wall0: float = 0.0) -> list:
    """Register all history series; returns [(name, getter)]. wall0: wall time [s] of the
    run before this process (a resumed run)."""
    units = deck.units
    eu, fu = units.get("energy", ""), units.get("force", "")
    series = Series()
    for en in ENERGY_NAMES:
        hist.add_series(f"energy/{en}", 1, eu, description=f"{en} energy")
        series.append((f"energy/{en}", lambda i, en=en: i.energies()[en]))
    hist.add_series("dt", 1, units.get("time", ""), description="time step")
    series.append(("dt", lambda i: i.dt))
    hist.add_series("added_mass", 1, units.get("mass", ""), description="mass added by mass scaling")
    series.append(("added_mass", lambda i: float(added_mass(model, i).sum())))
    # run diagnostics: how fast the run goes and how often the contact searches ran
    hist.add_series("run/steps", 1, "", description="steps taken")
    series.append(("run/steps", lambda i: float(i.steps)))
    t_start = time.perf_counter() - wall0
    hist.add_series("run/wall_time", 1, "s", description="wall-clock time since the histories "
                    "were defined (just before the first step; a resumed run adds the time of "
                    "the run it goes on from)")
    series.append(("run/wall_time", lambda i: time.perf_counter() - t_start))
    hist.add_series("run/searches", 2, "", ["tool", "shell"],
                    description="contact searches run so far (tool and shell contacts)")
    series.append(("run/searches", lambda i: np.array([i.state.sc[K.SC_NSEARCH],
                                                       i.state.sc[K.SC_NSSEARCH]])))
    if len(model.cs_node):
        hist.add_series("run/tool_entries_skipped", 1, "",
                        description="tool-contact entry evaluations skipped so far as too far to "
                                    "touch (of steps x entries; physics.contact.tool)")
        series.append(("run/tool_entries_skipped", lambda i: float(i.state.sc[K.SC_NTSKIP])))
    if len(model.sh_node):
        hist.add_series("run/ply_entries_skipped", 1, "",
                        description="ply-contact entry evaluations skipped so far as too far to "
                                    "touch (of steps x entries; physics.contact.ply)")
        series.append(("run/ply_entries_skipped", lambda i: float(i.state.sc[K.SC_NSKIP])))
    if model.sms_beta > 0.0:
        from .clock import counter_rate
        hist.add_series("run/selective_mass", 3, "", ["iterations", "most_in_a_step", "solve_s"],
                        description="selective mass scaling: conjugate-gradient iterations so "
                                    "far, the most in one step, and the wall time of the solves "
                                    "[s] (part of the nodes phase)")
        series.append(("run/selective_mass", lambda i: np.array([
            i.state.sc[K.SC_SMS_IT], i.state.sc[K.SC_SMS_MAX],
            i.state.sc[K.SC_SMS_CLK] / counter_rate()])))
    hist.add_series("run/phase_time", len(K.PHASES) + 1, "s", list(K.PHASES) + ["output"],
                    description="wall time spent so far in each phase of the steps and in "
                                "writing histories and frames")
    series.append(("run/phase_time", lambda i: np.array(
        list(i.phase_times().values()) + [series.output_s])))
    for g, sname in enumerate(model.bc_group_names):
        hist.add_series(f"reaction/{sname}/force", 3, fu, ["x", "y", "z"], "reaction force of the set")
        hist.add_series(f"reaction/{sname}/moment", 3, units.get("moment", ""), ["x", "y", "z"],
                        "reaction moment of the set")
        series.append((f"reaction/{sname}/force", lambda i, g=g: i.state.reac[g, :3].copy()))
        series.append((f"reaction/{sname}/moment", lambda i, g=g: i.state.reac[g, 3:].copy()))
    from ..physics.contact.ranges import ACC_DISS, ACC_FN, ACC_FT, ACC_M
    mu_ = units.get("moment", "")
    for k, pname in enumerate(model.pair_names):
        hist.add_series(f"contact/{pname}/force", 3, fu, ["x", "y", "z"],
                        "force of the slave part on the rigid tool (the machine force)")
        series.append((f"contact/{pname}/force", lambda i, k=k: i.state.cp_force[k].copy()))
        hist.add_series(f"contact/{pname}/moment", 3, mu_, ["x", "y", "z"],
                        "moment of that force about the tool's reference point")
        series.append((f"contact/{pname}/moment",
                       lambda i, k=k: i.state.cp_acc[k, ACC_M:ACC_M + 3].copy()))
    gap_cache: dict = {}

    def gap_max(i):
        """The pairs' largest openings, once per step."""
        if gap_cache.get("step") != i.steps:
            gap_cache.update(step=i.steps, value=forming.delamination(i.state.x)[1])
        return gap_cache["value"]

    for k, pname in enumerate(model.shell_pair_names):
        hist.add_series(f"contact/{pname}/normal", 1, fu,
                        description="total normal contact force (negative: tack in tension)")
        series.append((f"contact/{pname}/normal", lambda i, k=k: float(i.state.sp_acc[k, ACC_FN])))
        hist.add_series(f"contact/{pname}/gap_max", 1, units.get("length", ""),
                        description="largest opening of the pair's slave nodes to the other ply "
                                    "(delamination; NaN: none within output.frames."
                                    "delamination_depth)")
        series.append((f"contact/{pname}/gap_max",
                       lambda i, k=k: float(gap_max(i)[k])))
    for names, acc in ((model.pair_names, "cp_acc"), (model.shell_pair_names, "sp_acc")):
        for k, pname in enumerate(names):
            if acc == "cp_acc":
                hist.add_series(f"contact/{pname}/normal", 1, fu,
                                description="total normal contact force of the pair")
                series.append((f"contact/{pname}/normal",
                               lambda i, k=k: float(i.state.cp_acc[k, ACC_FN])))
            hist.add_series(f"contact/{pname}/tangential", 1, fu,
                            description="magnitude of the summed friction force on the slave")
            series.append((f"contact/{pname}/tangential", lambda i, k=k, a=acc: float(
                np.linalg.norm(getattr(i.state, a)[k, ACC_FT:ACC_FT + 3]))))
            hist.add_series(f"contact/{pname}/dissipation", 1, eu,
                            description="friction and contact damping dissipated by the pair")
            series.append((f"contact/{pname}/dissipation",
                           lambda i, k=k, a=acc: float(getattr(i.state, a)[k, ACC_DISS])))
    for k, tname in enumerate(model.tool_names):
        lu, vu = units.get("length", ""), units.get("velocity", "")
        hist.add_series(f"tool/{tname}/displacement", 3, lu, ["x", "y", "z"],
                        "translation of the rigid tool")
        series.append((f"tool/{tname}/displacement", lambda i, k=k: i.state.tool_u[k].copy()))
        hist.add_series(f"tool/{tname}/velocity", 3, vu, ["x", "y", "z"], "velocity of the tool")
        series.append((f"tool/{tname}/velocity", lambda i, k=k: i.state.tool_v[k].copy()))
        hist.add_series(f"tool/{tname}/rotation", 1, "rad",
                        description="rotation angle about the tool's axis")
        series.append((f"tool/{tname}/rotation", lambda i, k=k: float(i.state.tool_th[k])))
    from ..physics.fluid_cell import FC_MODE, FP_R, FS_M, FS_P, FS_PABS, FS_V, FS_W, MODE_PRESCRIBED
    for c, cname in enumerate(model.fluid_names):
        gas = model.fc_code[c, FC_MODE] != MODE_PRESCRIBED
        for key, dim, slot, text in (
                ("pressure", "stress", FS_P, "gauge pressure p - ambient (the load)"),
                ("volume", "volume", FS_V, "enclosed volume"),
                ("work", "energy", FS_W, "work of the gauge pressure on the boundary, int p dV"),
                *((("mass", "mass", FS_M, "gas mass"),) if gas else ())):
            hist.add_series(f"fluid/{cname}/{key}", 1, units.get(dim, ""), description=text)
            series.append((f"fluid/{cname}/{key}",
                           lambda i, c=c, slot=slot: float(i.state.fc_st[c, slot])))
        if gas:
            hist.add_series(f"fluid/{cname}/temperature", 1, "K",
                            description="gas temperature p V / (m R)")
            series.append((f"fluid/{cname}/temperature", lambda i, c=c: float(
                i.state.fc_st[c, FS_PABS] * i.state.fc_st[c, FS_V]
                / (i.state.fc_st[c, FS_M] * i.model.fc_par[c, FP_R]))))
    if model.shell_pair_names:
        hist.add_series("energy/cohesive", 1, eu, description="tack energy released")
        series.append(("energy/cohesive", lambda i: i.energies()["cohesive"]))
    if model.pair_names or model.shell_pair_names:
        hist.add_series("energy/contact_dissipation", 1, eu, description="friction and contact damping")
        series.append(("energy/contact_dissipation", lambda i: i.energies()["contact_dissipation"]))
    if model.pair_names:
        hist.add_series("energy/tools", 1, eu, description="work of the rigid tools on the model "
                        "(their contact forces and moments times their motion; friction included)")
        series.append(("energy/tools", lambda i: i.energies()["tools"]))
    if np.any(model.grav != 0.0):
        hist.add_series("energy/gravity", 1, eu, description="work of gravity on the shells "
                        "(part of the external work)")
        series.append(("energy/gravity", lambda i: i.energies()["gravity"]))
    requests = [dict(r) for r in deck.data["output"]["histories"].get("nodes", []) or []]
    test = deck.data.get("test") or {}
    for key in ("set", "clamp", "tip"):        # what afpform post needs of the test
        if test.get(key):
            have = [r for r in requests if r["set"] == test[key]]
            if have:
                have[0]["fields"] = list(dict.fromkeys([*have[0].get("fields", ["displacement"]),
                                                        "displacement", "position"]))
            else:
                requests.append({"set": test[key], "fields": ["displacement", "position"]})
    if test.get("type") == "tensile":
        # the strain of the most strained element: where the material point of a localised
        # test is (afpform calibrate corrects the input curve there)
        hist.add_series("test/eps2_max", 1, "", description="largest eps2 of all elements")
        series.append(("test/eps2_max",
                       lambda i: float(fields.element_field(i.model, i.state, "eps2").max())))
    for req in requests:
        idx = model.sets[req["set"]][1]
        for fld in req.get("fields", ["displacement"]):
            name = f"nodes/{req['set']}/{fld}"
            if fld == "draw_in":
                hist.add_series(name, (len(idx),), units.get("length", ""), None,
                                f"draw-in (inward in-plane displacement of the free boundary; "
                                f"NaN inside) of the nodes of set {req['set']}")
            else:
                hist.add_series(name, (len(idx), 3), fields.NODE_UNITS[fld](units),
                                ["x", "y", "z"], f"{fld} of the nodes of set {req['set']}")
            series.append((name, lambda i, idx=idx, fld=fld: fields.node_field(i.model, i.state, fld)[idx]))
    for req in deck.data["output"]["histories"].get("elements", []) or []:
        idx = model.sets[req["set"]][1]
        for fld in req.get("fields", ["stress"]):
            arr = fields.element_field(model, None, fld)
            shape = (len(idx),) + arr.shape[1:]
            name = f"elements/{req['set']}/{fld}"
            hist.add_series(name, shape if len(shape) > 1 else (len(idx),), fields.ELEM_UNITS[fld](units),
                            description=f"{fld} of the elements of set {req['set']}")
            series.append((name, lambda i, idx=idx, fld=fld: fields.element_field(i.model, i.state, fld)[idx]))
    return series


def write_history(hist, integ: Integrator, series):
    """One history row at the current time (never twice for the same step)."""
    if series.last_step == integ.steps:
        return
    hist.append(integ.time, {name: get(integ) for name, get in series})
    series.last_step = integ.steps


class Series(list):
    """[(name, getter)] of the history series, remembering the step of the last row and of
    the last frame, and the wall time spent writing outputs so far (output_s)."""

    last_step = -1
    last_frame_step = -1
    output_s = 0.0
