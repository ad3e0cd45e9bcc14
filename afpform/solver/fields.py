"""Result fields computed from the state for frames and histories (vectorised numpy).

Point data: displacement (n,3), velocity (n,3), rotation (n,3) (accumulated
nodal rotation increments, rad; meaningful for small rotations); with contacts
contact_force, contact_pressure, contact_gap, contact_slip (n,).
Cell data (current co-rotational element frame): stress (e,3) membrane Cauchy
stress sxx, syy, sxy; moment (e,3) mxx, myy, mxy per unit width; shear_force
(e,2) qx, qy per unit width; strain (e,3) logarithmic (Hencky) membrane strain
exx, eyy, exy (tensor shear) from the left stretch of F; thickness (e,);
part_id (e,) int.

Forming fields (all laws; the fibre frame is the section's fibre direction):
fibre1, fibre2 (e,3) current directions 1 and 2 (2 perpendicular to 1 for
ud kinematics, convected for fabric/continuum laws); shear_angle (e,) [deg];
eps1, eps2 (e,) log strains along 1 and 2 (ud: 2 is the stretch of the fibre
spacing); stress_fibre (e,3) Cauchy s11, s22, s12 in the orthogonal fibre frame
(1, e3 x 1); rupture (e,) int, eps2 above the material's rupture strain;
status (e,) int, 0 intact, 1 tows separated (no transverse tension), 2 eroded.
Laminate results (solver.forming_fields): wrinkle (e,) [deg], draw_in (n,), ply_slip (n,).
"""

from __future__ import annotations

import numpy as np

NODE_UNITS = {
    "displacement": lambda u: u.get("length", ""),
    "position": lambda u: u.get("length", ""),
    "velocity": lambda u: u.get("velocity", ""),
    "force": lambda u: u.get("force", ""),
    "draw_in": lambda u: u.get("length", ""),
}
ELEM_UNITS = {
    "stress": lambda u: u.get("stress", ""),
    "stress_fibre": lambda u: u.get("stress", ""),
    "shear_angle": lambda u: "deg",
    "eps1": lambda u: "",
    "eps2": lambda u: "",
    "strain": lambda u: "",
    "thickness": lambda u: u.get("length", ""),
    "moment": lambda u: u.get("force", ""),
}


def log_strain(F: np.ndarray) -> np.ndarray:
    """Hencky strain ln V (e,3) = (exx, eyy, exy) of F (e,4) = F11, F12, F21, F22, V^2 = F F^T."""
    f = F.reshape(-1, 2, 2)
    b = np.einsum("eij,ekj->eik", f, f)
    lam, vec = np.linalg.eigh(b)
    ln = 0.5 * np.log(np.maximum(lam, 1e-300))
    h = np.einsum("eik,ek,ejk->eij", vec, ln, vec)
    return np.stack([h[:, 0, 0], h[:, 1, 1], h[:, 0, 1]], axis=1)


def nodal_areas(model) -> np.ndarray:
    """Share of the reference shell area of every node (n,): A/4 per quad, A/3 per triangle."""
    from ..model.build import node_areas
    return node_areas(model.conn, model.eref, model.n_nodes)


def forming_fields(model, state) -> dict[str, np.ndarray]:
    """Fibre directions, shear angle, fibre-frame strains and stresses of every element."""
    from ..physics.materials.slots import KINEM, RUPT
    from ..physics.shell_bt import REF_CA, REF_SA, reference_frame_data

    F = state.Fst.reshape(-1, 2, 2)
    ca, sa = model.eref[:, REF_CA], model.eref[:, REF_SA]
    a0 = np.stack([ca, sa], axis=1)
    b0 = np.stack([-sa, ca], axis=1)
    fa = np.einsum("eij,ej->ei", F, a0)
    fb = np.einsum("eij,ej->ei", F, b0)
    l1 = np.linalg.norm(fa, axis=1)
    a = fa / l1[:, None]
    aperp = np.stack([-a[:, 1], a[:, 0]], axis=1)
    k = np.sum(fb * a, axis=1)
    l2_ud = np.sum(fb * aperp, axis=1)
    l2_fab = np.linalg.norm(fb, axis=1)
    fabric = model.mprops[model.emat, KINEM] == 1.0
    b = np.where(fabric[:, None], fb / l2_fab[:, None], aperp)
    gam = np.where(fabric, np.arcsin(np.clip(np.sum(a * b, axis=1), -1, 1)), np.arctan2(k, l2_ud))
    l2 = np.where(fabric, l2_fab, l2_ud)
    _, _, _, e1, e2, _ = reference_frame_data(state.x, model.conn)
    fibre1 = a[:, :1] * e1 + a[:, 1:] * e2
    fibre2 = b[:, :1] * e1 + b[:, 1:] * e2
    sig = state.Nm / state.thick[:, None]
    c, s_ = a[:, 0], a[:, 1]
    s11 = c * c * sig[:, 0] + s_ * s_ * sig[:, 1] + 2 * c * s_ * sig[:, 2]
    s22 = s_ * s_ * sig[:, 0] + c * c * sig[:, 1] - 2 * c * s_ * sig[:, 2]
    s12 = -c * s_ * sig[:, 0] + c * s_ * sig[:, 1] + (c * c - s_ * s_) * sig[:, 2]
    eps2 = np.log(l2)
    out = {"fibre1": fibre1, "fibre2": fibre2, "shear_angle": np.degrees(gam),
           "eps1": np.log(l1), "eps2": eps2, "stress_fibre": np.stack([s11, s22, s12], axis=1),
           "rupture": (eps2 > model.mprops[model.emat, RUPT]).astype(np.int32),
           "status": state.hist[:, 0].astype(np.int32)}
    if model.tow_weak.size:
        # the elements on a tow boundary (section.tows), where the plies are meant to split
        out["tow_boundary"] = (model.tow_weak > 0.0).astype(np.int32)
    return out


def node_field(model, state, name: str) -> np.ndarray:
    if name == "displacement":
        return state.x - model.x0
    if name == "position":
        return state.x.copy()
    if name == "velocity":
        return state.v.copy()
    if name == "force":
        return state.fint[:, :3].copy()
    if name == "draw_in":
        from .forming_fields import boundary_normals, draw_in
        bnd = getattr(model, "_boundary", None)
        if bnd is None:
            bnd = boundary_normals(model.x0, model.conn, model.node_mirror)
            model._boundary = bnd
        return draw_in(model, state.x, bnd)
    raise KeyError(name)


def element_field(model, state, name: str) -> np.ndarray:
    """Field of all elements; state None returns a zero array of the right shape."""
    e = model.n_elems
    if state is None:
        shapes = {"stress": (e, 3), "strain": (e, 3), "moment": (e, 3), "thickness": (e,),
                  "stress_fibre": (e, 3), "shear_angle": (e,), "eps1": (e,), "eps2": (e,)}
        return np.zeros(shapes[name])
    if name in ("stress_fibre", "shear_angle", "eps1", "eps2"):
        return forming_fields(model, state)[name]
    if name == "stress":
        return state.Nm / state.thick[:, None]
    if name == "strain":
        return log_strain(state.Fst)
    if name == "moment":
        return state.mom.copy()
    if name == "thickness":
        return state.thick.copy()
    raise KeyError(name)


def contact_gap_slip(model, state) -> dict[str, np.ndarray]:
    """contact_gap (n,): smallest gap of a node to any master surface it has found (negative:
    penetration; NaN: no master within the search depth or not a slave node); contact_slip
    (n,): largest accumulated tangential slip distance while in contact (length)."""
    from ..physics.contact.ranges import AUX_GAP, AUX_SLIP
    gap = np.full(model.n_nodes, np.inf)
    slip = np.zeros(model.n_nodes)
    for nodes, aux in ((model.cs_node, state.ct_aux), (model.sh_node, state.st_aux)):
        if len(nodes):
            np.minimum.at(gap, nodes, aux[:, AUX_GAP])
            np.maximum.at(slip, nodes, aux[:, AUX_SLIP])
    gap[~np.isfinite(gap)] = np.nan
    return {"contact_gap": gap, "contact_slip": slip}


def frame_fields(model, state, forming=None):
    """(point_data, cell_data) dictionaries for one VTU frame; forming: a
    solver.forming_fields.FormingFields of the model (wrinkle, draw_in, ply_slip)."""
    point = {"displacement": state.x - model.x0, "velocity": state.v, "rotation": state.rot}
    if len(model.cs_node) or len(model.sh_node):
        fn = np.zeros(model.n_nodes)
        np.maximum.at(fn, model.cs_node, state.ct_fn)
        np.maximum.at(fn, model.sh_node, state.st_fn)
        point["contact_force"] = fn
        point["contact_pressure"] = fn / nodal_areas(model)
        point.update(contact_gap_slip(model, state))
    cell = {"stress": element_field(model, state, "stress"),
            "moment": state.mom, "shear_force": state.qs,
            "strain": log_strain(state.Fst), "thickness": state.thick,
            "part_id": model.epart.astype(np.int32), **forming_fields(model, state)}
    if forming is not None:
        point.update(forming.point_data(state.x))
        cell.update(forming.cell_data(state.x, cell["fibre1"]))
    return point, cell
