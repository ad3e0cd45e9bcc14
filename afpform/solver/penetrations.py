"""Contact state of the initial configuration: penetrations, their report and removal.

``evaluate_contacts(model, state, dt)`` runs the contact search and one force
evaluation at t = 0 into a scratch force array, leaving the gap and normal of every
contact entry in ``state.ct_aux`` / ``state.st_aux`` (columns AUX_*). Forces and
friction state are reset afterwards, so the run starts clean.
"""

from __future__ import annotations

import numpy as np

from ..physics.contact.pairs import PC_IGNORE
from ..physics.contact.ranges import AUX_GAP, AUX_N


def evaluate_contacts(model, state, dt: float) -> None:
    """Search and contact forces of the initial state (no effect on the run's state)."""
    from ..physics import bundles as B
    from ..physics.contact.ply import shell_contact_forces, shell_search
    from ..physics.contact.tool import contact_forces, search
    from ..physics.rigid_tools import facet_normals, place_tools, tool_motion
    from .bundles import fill, ply_contact_args, tool_contact_args
    m, s = model, state
    scratch = np.zeros_like(s.fext)
    if len(m.cs_node):
        tool_motion(m.rig_curve, m.rig_scale, m.rig_rot, m.rig_rot_curve, m.cx, m.cy, m.coff,
                    0.0, s.tool_u,
                    s.tool_v, s.tool_th, s.tool_w)
        place_tools(m.rig_x0, m.rig_vtool, m.rig_ref, m.rig_rot, s.tool_u, s.tool_th, s.rig_x)
        facet_normals(s.rig_x, m.rig_tri, m.rig_ftool, m.rig_rot_curve, s.rig_n, True)
        search(s.x, fill(B.Tools, m, s), fill(B.ToolContact, m, s))
        contact_forces(*tool_contact_args(m, s, dt, True, scratch))
        s.ct_fn[:] = 0.0
        s.ct_ft[:] = 0.0
        s.cp_force[:] = 0.0
        s.cp_acc[:] = 0.0
    if len(m.sh_node):
        shell_search(s.x, fill(B.PlyContact, m, s))
        shell_contact_forces(*ply_contact_args(m, s, dt, True, scratch))
        s.st_fn[:] = 0.0
        s.st_ft[:] = 0.0
        s.st_side[:] = 0.0
        s.st_bond[:] = 0.0
        s.sp_acc[:] = 0.0


def initial_dt(model, dt_scale: float = 0.9) -> float:
    return dt_scale * float(np.min(model.dt_elem0))


def penetration_lines(model, state) -> list[str]:
    """One line per contact pair whose nodes start inside the master (after evaluate_contacts)."""
    m, s = model, state
    lines = []
    for aux, pair, nodes, half, codes, names in (
            (s.ct_aux, m.cs_pair, m.cs_node, m.cs_half, m.cp_code, m.pair_names),
            (s.st_aux, m.sh_pair, m.sh_node, m.sh_half, m.sp_code, m.shell_pair_names)):
        if not len(nodes):
            continue
        depth = np.where(np.isfinite(aux[:, AUX_GAP]), -aux[:, AUX_GAP], 0.0)
        for k, name in enumerate(names):
            sel = (pair == k) & (depth > 1e-3 * half)
            if sel.any():
                i = int(np.argmax(np.where(sel, depth, -1.0)))
                what = ("ignored: only deeper penetration is resisted"
                        if codes[k, PC_IGNORE] else "the penalty pushes them out in the "
                        "first steps (contacts[].initial: ignore or remove to avoid it)")
                lines.append(f"contact {name}: {int(sel.sum())} nodes start inside the master "
                             f"surface, up to {depth[i]:.3g} (node {int(nodes[i])}, half "
                             f"thickness {half[i]:.3g}); {what}")
    return lines


def remove_initial_penetrations(model, contacts: list, rigid, reassemble,
                                iterations: int = 40) -> None:
    """Move the slave nodes of pairs with ``initial: remove`` onto the master surface (along
    the contact normal) and rebuild the shells' reference data on the moved coordinates, so
    the run starts stress free and without penetration. Shell pairs are symmetric (each
    side's nodes are slaves once): each pass moves its nodes by half the penetration. Passes
    repeat (Jacobi iterations; a ply squeezed between a tool and another ply converges
    geometrically) until the largest move is below 1e-7 of the smallest half thickness."""
    from .state import init_state
    want_rigid = {f"{c['slave']}-{c['master']}" for c in contacts
                  if c.get("initial") == "remove" and c["master"] in rigid}
    want_shell = set()
    for c in contacts:
        if c.get("initial") == "remove" and c["master"] not in rigid:
            want_shell |= {f"{c['slave']}-{c['master']}", f"{c['master']}-{c['slave']}"}
    rpairs = np.array([n in want_rigid for n in model.pair_names], bool)
    spairs = np.array([n in want_shell for n in model.shell_pair_names], bool)
    x = model.x0.copy()
    hmin = min([float(h.min()) for h in (model.cs_half, model.sh_half) if len(h)])
    clear = 1e-6 * hmin
    for _ in range(iterations):
        state = init_state(model)
        state.x[:] = x
        evaluate_contacts(model, state, initial_dt(model))
        dx = np.zeros_like(x)
        moved = False
        for aux, pair, nodes, share, sel in ((state.ct_aux, model.cs_pair, model.cs_node, 1.0, rpairs),
                                             (state.st_aux, model.sh_pair, model.sh_node, 0.5, spairs)):
            if not len(nodes) or not sel.any():
                continue
            gap = aux[:, AUX_GAP]
            use = sel[pair] & np.isfinite(gap) & (gap < clear)
            if use.any():
                moved = True
                # to a clearance of 1e-6 h: a penalty spring left at even 1e-4 h would
                # launch the node
                corr = (clear - gap[use, None]) * share * aux[use, AUX_N:AUX_N + 3]
                np.add.at(dx, nodes[use], corr)
        if not moved:
            break
        x = x + dx
        if np.abs(dx).max() < 1e-7 * hmin:
            break
        core = reassemble(x)
        for key, val in core.items():
            setattr(model, key, val)
    # areas of the contact entries follow the new geometry
    from ..model.build import node_areas
    area = node_areas(model.conn, model.eref, model.n_nodes)
    model.cs_area = np.ascontiguousarray(area[model.cs_node])
    model.sh_area = np.ascontiguousarray(area[model.sh_node])
