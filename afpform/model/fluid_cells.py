"""Fluid-cell arrays of the Model from the deck's ``fluid_cells`` section.

Each cell's boundary pieces become signed shell faces (fc_elem, fc_esign) and signed
rigid triangles (fc_tri, fc_tsign); the sign turns each face's normal so that it points
out of the gas. Checks at build: the shells of a cell are consistently oriented (no
edge run twice in the same direction), a cell of shells only is closed (every edge
shared by two faces) and is turned outward automatically, and the initial volume is
positive for a gas (a prescribed pressure also accepts a cell that starts flat, such
as a membrane on its wall).
"""

from __future__ import annotations

import numpy as np

from ..physics.fluid_cell import (
    FC_CURVE,
    FC_MODE,
    FC_RCURVE,
    FP_GAMMA,
    FP_PAMB,
    FP_PMAX,
    FP_R,
    FP_RATE,
    FP_T,
    FP_VALUE,
    FP_VOFF,
    FS_M,
    FS_MDOT,
    FS_P,
    FS_PABS,
    FS_U,
    FS_V,
    FS_VSHELL,
    MODE_ADIABATIC,
    MODE_ISOTHERMAL,
    MODE_PRESCRIBED,
    NFC,
    NFP,
    NFS,
    cell_volumes,
    gas_frequencies,
)


def _directed_edges(conn: np.ndarray, sign: np.ndarray) -> np.ndarray:
    """(k,2) directed edges of the faces (triangles give three), reversed where sign < 0."""
    edges = []
    for a, b in ((0, 1), (1, 2), (2, 3), (3, 0)):
        e = conn[:, [a, b]]
        keep = e[:, 0] != e[:, 1]
        e = np.where((sign < 0)[:, None], e[:, ::-1], e)
        edges.append(e[keep])
    return np.concatenate(edges)


def _orientation(deck, at, name, conn, sign, has_walls, x, model=None, open_ok=False):
    """Check the shells' orientation and closure (an open cell needs its free edge held:
    open_ok and model given); returns the signs."""
    ed = _directed_edges(conn, sign)
    uniq, count = np.unique(ed, axis=0, return_counts=True)
    if np.any(count > 1):
        a, b = uniq[np.argmax(count > 1)]
        raise deck.error(at + ("boundary",), f"the shells of fluid cell '{name}' are not "
                         f"consistently oriented: the edge between the nodes at "
                         f"{np.round(x[a], 6).tolist()} and {np.round(x[b], 6).tolist()} is run "
                         "in the same direction by two faces (turn one piece with flip: true)")
    if not has_walls:
        und = np.sort(ed, axis=1)
        u2, c2 = np.unique(und, axis=0, return_counts=True)
        open_ = u2[c2 == 1]
        if len(open_) and not open_ok:
            raise deck.error(at + ("boundary",), f"fluid cell '{name}' is not closed: "
                             f"{len(open_)} shell edges belong to one face only (e.g. at "
                             f"{np.round(x[open_[0, 0]], 6).tolist()}); close it with more "
                             "shells or with a rigid wall, or give initial_volume and hold "
                             "its free edge")
        if open_ok and not len(open_):
            raise deck.error(at + ("initial_volume",), f"fluid cell '{name}' is closed: its "
                             "volume is computed (initial_volume is for open cells)")
        if open_ok:
            from ..physics.loads import BC_FIXED
            held = np.zeros((model.n_nodes, 3), bool)
            fix = (model.bc_type == BC_FIXED) & (model.bc_dof < 3)
            held[model.bc_node[fix], model.bc_dof[fix]] = True
            edge = np.unique(open_)
            loose = edge[~held[edge].all(axis=1)]
            if len(loose):
                raise deck.error(at + ("initial_volume",), f"the free edge of fluid cell "
                                 f"'{name}' must be held (fixed ux, uy, uz) so that the "
                                 f"volume it sweeps is exact: {len(loose)} of its "
                                 f"{len(edge)} edge nodes are not, e.g. at "
                                 f"{np.round(x[loose[0]], 6).tolist()}")
    elif open_ok:
        raise deck.error(at + ("initial_volume",), f"fluid cell '{name}' has rigid walls: its "
                         "volume is computed (initial_volume is for open cells of shells)")
    return sign


def fluid_cell_arrays(deck, model, curve_id) -> dict:
    """Model fields fc_* and fluid_names of the deck's cells ({} when there are none)."""
    from ..physics.curves import curve_value

    def curve_at(k: int, t: float) -> float:
        return float(curve_value(model.cx, model.cy, model.coff, k, t))
    cells = deck.data.get("fluid_cells") or {}
    if not cells:
        return {}
    parts = model.part_names
    elem, esign, ecell, tri, tsign, tcell = [], [], [], [], [], []
    par = np.zeros((len(cells), NFP))
    code = np.zeros((len(cells), NFC), np.int64)
    code[:, FC_CURVE] = code[:, FC_RCURVE] = -1
    names = list(cells)
    for c, (name, spec) in enumerate(cells.items()):
        at = ("fluid_cells", name)
        ce, cs, walls = [], [], False
        for face in spec["boundary"]:
            s = -1.0 if face.get("flip") else 1.0
            if "set" in face:
                idx = model.sets[face["set"]][1]
            elif face["part"] in parts:
                idx = np.flatnonzero(model.epart == parts.index(face["part"]))
            else:
                k = model.tool_names.index(face["part"])
                t = np.flatnonzero(model.rig_ftool == k)
                tri.append(t)
                tsign.append(np.full(len(t), s))
                tcell.append(np.full(len(t), c))
                walls = True
                continue
            ce.append(idx)
            cs.append(np.full(len(idx), s))
        ce = np.concatenate(ce).astype(np.int64)
        if len(np.unique(ce)) != len(ce):
            raise deck.error(at + ("boundary",), f"fluid cell '{name}' names some shells twice")
        cs = _orientation(deck, at, name, model.conn[ce], np.concatenate(cs), walls, model.x0,
                          model, spec.get("initial_volume") is not None)
        elem.append(ce)
        esign.append(cs)
        ecell.append(np.full(len(ce), c))
        par[c, FP_PAMB] = float(spec["ambient_pressure"])
        if spec.get("pressure") is not None:
            code[c, FC_MODE] = MODE_PRESCRIBED
            par[c, FP_VALUE] = float(spec["pressure"]["value"])
            code[c, FC_CURVE] = curve_id(spec["pressure"].get("curve"))
        else:
            g = spec["gas"]
            code[c, FC_MODE] = MODE_ISOTHERMAL if g["law"] == "isothermal" else MODE_ADIABATIC
            par[c, FP_R] = float(g["gas_constant"])
            par[c, FP_T] = float(g["temperature"])
            par[c, FP_GAMMA] = float(g["gamma"])
            inflow = g.get("inflow")
            par[c, FP_RATE] = float(inflow["rate"]) if inflow else 0.0
            code[c, FC_RCURVE] = curve_id(inflow.get("curve")) if inflow else -1
            par[c, FP_PMAX] = float(inflow.get("max_pressure") or 0.0) if inflow else 0.0

    def cat(lst, dtype):
        return np.ascontiguousarray(np.concatenate(lst).astype(dtype)) if lst else np.zeros(0, dtype)

    nodes = [np.unique(model.conn[e]) for e in elem]
    out = dict(fc_node=cat(nodes, np.int64),
               fc_ncell=cat([np.full(len(nd), c) for c, nd in enumerate(nodes)], np.int64),
               fc_elem=cat(elem, np.int64), fc_esign=cat(esign, float),
               fc_ecell=cat(ecell, np.int64), fc_tri=cat(tri, np.int64),
               fc_tsign=cat(tsign, float), fc_tcell=cat(tcell, np.int64), fc_par=par, fc_code=code,
               fluid_names=names)
    vol, vsh = initial_volumes(model, out)
    for c, spec in enumerate(cells.values()):
        only_shells = not np.any(out["fc_tcell"] == c)
        if spec.get("initial_volume") is not None:     # open: the reservoir plus the sweep
            par[c, FP_VOFF] = float(spec["initial_volume"]) - vol[c]
        elif only_shells and vol[c] < 0:          # a closed bag with inward normals: turn it
            out["fc_esign"][out["fc_ecell"] == c] *= -1.0
    vol, vsh = initial_volumes(model, out)
    st = np.zeros((len(names), NFS))
    size = float(np.ptp(model.x0, axis=0).max()) if model.n_nodes else 1.0
    for c, (name, spec) in enumerate(cells.items()):
        gas = code[c, FC_MODE] != MODE_PRESCRIBED
        if vol[c] <= 0 if gas else vol[c] < -1e-9 * size ** 3:
            raise deck.error(("fluid_cells", name, "boundary"), f"fluid cell '{name}' encloses "
                             f"a volume of {vol[c]:.6g} at the start: its normals point into the "
                             "gas (turn the pieces that do with flip: true)"
                             + (", and a gas needs a volume > 0" if gas else ""))
        st[c, FS_V] = vol[c]
        st[c, FS_MDOT] = par[c, FP_RATE] * curve_at(int(code[c, FC_RCURVE]), 0.0)
        st[c, FS_P] = par[c, FP_VALUE] * curve_at(int(code[c, FC_CURVE]), 0.0)
        st[c, FS_VSHELL] = vsh[c]
        if gas:
            p0 = spec["gas"].get("initial_pressure")
            p0 = float(p0) if p0 is not None else par[c, FP_PAMB]
            st[c, FS_PABS] = p0
            st[c, FS_P] = p0 - par[c, FP_PAMB]
            st[c, FS_M] = p0 * vol[c] / (par[c, FP_R] * par[c, FP_T])
            st[c, FS_U] = p0 * vol[c] / (par[c, FP_GAMMA] - 1.0)
    gas_frequencies(model.conn, model.x0, model.mass, out["fc_elem"], out["fc_esign"],
                    out["fc_ecell"], out["fc_node"], out["fc_ncell"], par, code, st,
                    np.zeros((model.n_nodes, 3)))
    out["fc_st0"] = st
    return out


def initial_volumes(model, arrays: dict) -> tuple[np.ndarray, np.ndarray]:
    """(volume, shells' share) (nc,) of each cell on the reference coordinates."""
    nc = len(arrays["fc_par"])
    vol, vsh = np.zeros(nc), np.zeros(nc)
    cell_volumes(model.conn, model.x0, model.rig_tri, model.rig_x0, arrays["fc_elem"],
                 arrays["fc_esign"], arrays["fc_ecell"], arrays["fc_tri"], arrays["fc_tsign"],
                 arrays["fc_tcell"], vol, vsh)
    return vol + arrays["fc_par"][:, FP_VOFF], vsh
