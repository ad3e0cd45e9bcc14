"""Result fields computed from the state for frames and histories (vectorised numpy).

Point data: displacement (n,3), velocity (n,3), rotation (n,3) (accumulated
nodal rotation increments, rad; meaningful for small rotations).
Cell data (current co-rotational element frame): stress (e,3) membrane Cauchy
stress sxx, syy, sxy; moment (e,3) mxx, myy, mxy per unit width; shear_force
(e,2) qx, qy per unit width; strain (e,3) logarithmic (Hencky) membrane strain
exx, eyy, exy (tensor shear) from the left stretch of F; thickness (e,);
part_id (e,) int.
"""

from __future__ import annotations

import numpy as np

NODE_UNITS = {
    "displacement": lambda u: u.get("length", ""),
    "position": lambda u: u.get("length", ""),
    "velocity": lambda u: u.get("velocity", ""),
    "force": lambda u: u.get("force", ""),
}
ELEM_UNITS = {
    "stress": lambda u: u.get("stress", ""),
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


def node_field(model, state, name: str) -> np.ndarray:
    if name == "displacement":
        return state.x - model.x0
    if name == "position":
        return state.x.copy()
    if name == "velocity":
        return state.v.copy()
    if name == "force":
        return state.fint[:, :3].copy()
    raise KeyError(name)


def element_field(model, state, name: str) -> np.ndarray:
    """Field of all elements; state None returns a zero array of the right shape."""
    e = model.n_elems
    if state is None:
        shapes = {"stress": (e, 3), "strain": (e, 3), "moment": (e, 3), "thickness": (e,)}
        return np.zeros(shapes[name])
    if name == "stress":
        return state.Nm / state.thick[:, None]
    if name == "strain":
        return log_strain(state.Fst)
    if name == "moment":
        return state.mom.copy()
    if name == "thickness":
        return state.thick.copy()
    raise KeyError(name)


def frame_fields(model, state):
    """(point_data, cell_data) dictionaries for one VTU frame."""
    point = {"displacement": state.x - model.x0, "velocity": state.v, "rotation": state.rot}
    cell = {"stress": element_field(model, state, "stress"),
            "moment": state.mom, "shear_force": state.qs,
            "strain": log_strain(state.Fst), "thickness": state.thick,
            "part_id": model.epart.astype(np.int32)}
    return point, cell
