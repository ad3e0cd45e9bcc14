"""The run state: what the time loop updates (and restart files hold), sized once from a
Model (model.model.Model) by init_state.

A plain container of C-contiguous numpy arrays; ``solver.bundles`` fills the kernels'
bundles (physics.bundles) from it and the Model by field name. Units: the deck's system.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from ..model.model import Model
from .kernels import NSC


@dataclass
class State:
    x: np.ndarray
    v: np.ndarray
    w: np.ndarray
    rot: np.ndarray
    hist: np.ndarray
    Nm: np.ndarray
    mom: np.ndarray
    qs: np.ndarray
    hgq: np.ndarray
    Fst: np.ndarray
    thick: np.ndarray
    fe: np.ndarray
    dte: np.ndarray
    fext: np.ndarray
    fint: np.ndarray
    vold: np.ndarray
    wold: np.ndarray
    qnode: np.ndarray
    reac: np.ndarray
    bc_vprev: np.ndarray
    sc: np.ndarray
    tool_u: np.ndarray
    tool_v: np.ndarray
    tool_free_u: np.ndarray
    tool_free_v: np.ndarray
    tool_th: np.ndarray
    tie_vprev: np.ndarray
    tool_w: np.ndarray
    rig_x: np.ndarray
    rig_n: np.ndarray         # (nf,3) unit normals of the tool facets (turned with the tools)
    ct_aux: np.ndarray
    cp_acc: np.ndarray
    st_aux: np.ndarray
    sp_acc: np.ndarray
    ct_ft: np.ndarray
    ct_fn: np.ndarray
    ct_cand: np.ndarray
    ct_ncand: np.ndarray
    cs_fib: np.ndarray
    cp_force: np.ndarray
    grid_count: np.ndarray
    grid_start: np.ndarray
    grid_facets: np.ndarray
    facet_hash: np.ndarray
    st_ft: np.ndarray
    st_fn: np.ndarray
    st_side: np.ndarray
    st_bond: np.ndarray
    st_cand: np.ndarray
    st_ncand: np.ndarray
    sh_fib: np.ndarray
    sgrid_count: np.ndarray
    sgrid_start: np.ndarray
    sgrid_facets: np.ndarray
    sfacet_hash: np.ndarray
    fc_st: np.ndarray
    fc_vol: np.ndarray
    fc_vsh: np.ndarray
    fc_g: np.ndarray
    # contact force loops: per-range reduction buffers (physics.contact.ranges, RED_*)
    # and the nodes that can take a contact force (tool contact: slaves; ply contact: slaves
    # and master facet nodes)
    cbuf: np.ndarray          # (R,n,3) nodal forces, zero between calls
    tacc: np.ndarray          # (R,npair+1,NTACC) pair sums
    tsc: np.ndarray           # (R,NRED) scalar sums
    cs_touch: np.ndarray      # (k,) int64
    sh_touch: np.ndarray      # (k,) int64
    ms_added: np.ndarray      # (npart,) mass added during the run (physics.mass_scaling)
    # the nodal masses the integration uses (n,): the model's, plus what mass scaling adds
    # during the run; the contact penalties keep the model's (build-time) masses
    mass: np.ndarray
    inertia: np.ndarray
    # (e,) the area each element's share of the nodal rotational inertia was made for: A0 at
    # the build; a UD ply element that spreads past it adds inertia (solver.kernels.advance)
    ai: np.ndarray
    ecand: np.ndarray         # (e,) int64: the element loop's candidates for the serial pass
    chunk_red: np.ndarray     # (chunks,3): their number, the smallest step, its element
    # selective mass scaling's scratch (physics.selective_mass; empty when off): (6,n,3) the
    # solve's vectors, (2,n) the damped masses and the operator's diagonal, (e,4) c_e (kept
    # between steps) and c_e times the element means
    sms_buf: np.ndarray
    sms_dvec: np.ndarray
    sms_pbar: np.ndarray


def _facet_normals0(model: Model) -> np.ndarray:
    """Unit normals (nf,3) of the tool facets at t = 0 (physics.rigid_tools.facet_normals)."""
    n = np.zeros((len(model.rig_tri), 3))
    if len(model.rig_tri):
        from ..physics.rigid_tools import facet_normals
        facet_normals(model.rig_x0, model.rig_tri, model.rig_ftool, model.rig_rot_curve, n, True)
    return n


def init_state(model: Model) -> State:
    """Zero state at the reference configuration (all arrays sized once, here)."""
    from ..physics.contact.ranges import KMAX, NACC, NAUX, NRED, NTACC, RMAX
    n, e = model.n_nodes, model.n_elems
    z = np.zeros
    # contact force loops: one entry range per thread at this time (results do not depend on
    # the scheduling, and for a given thread count not on the machine)
    nbuf = max(1, min(numba.get_num_threads(), RMAX))
    eye = z((e, 4))
    eye[:, 0] = 1.0
    eye[:, 3] = 1.0
    return State(
        x=model.x0.copy(), v=z((n, 3)), w=z((n, 3)), rot=z((n, 3)),
        hist=_hist0(model), Nm=z((e, 3)), mom=z((e, 3)), qs=z((e, 2)),
        hgq=z((e, 5)), Fst=eye, thick=model.eref[:, 11].copy(), fe=z((e, 4, 6)), dte=z(e),
        fext=z((n, 6)), fint=z((n, 6)), vold=z((n, 3)), wold=z((n, 3)), qnode=z((n, 2)),
        reac=z((max(len(model.bc_group_names), 1), 6)), bc_vprev=z(len(model.bc_node)), sc=z(NSC),
        tool_u=z(model.rig_curve.shape), tool_v=z(model.rig_curve.shape),
        tool_free_u=z(model.rig_curve.shape), tool_free_v=z(model.rig_curve.shape),
        tool_th=z(len(model.rig_curve)), tool_w=z(model.rig_curve.shape),
        tie_vprev=z((len(model.tie_node), 4)),
        rig_x=model.rig_x0.copy(), rig_n=_facet_normals0(model),
        ct_aux=_aux(len(model.cs_node), NAUX),
        cp_acc=z((len(model.cp_fric), NACC)), st_aux=_aux(len(model.sh_node), NAUX),
        sp_acc=z((len(model.sp_fric), NACC)),
        ct_ft=z((len(model.cs_node), 3)), ct_fn=z(len(model.cs_node)),
        ct_cand=np.zeros((len(model.cs_node), KMAX), np.int64),
        ct_ncand=np.zeros(len(model.cs_node), np.int64),
        cs_fib=np.tile(np.array([1.0, 0.0, 0.0]), (len(model.cs_node), 1)),
        cp_force=z(model.cp_fric.shape[:1] + (3,)),
        grid_count=np.zeros(_pow2(2 * len(model.rig_tri)), np.int64),
        grid_start=np.zeros(_pow2(2 * len(model.rig_tri)) + 1, np.int64),
        grid_facets=np.zeros(len(model.rig_tri), np.int64),
        facet_hash=np.zeros(len(model.rig_tri), np.int64),
        st_ft=z((len(model.sh_node), 3)), st_fn=z(len(model.sh_node)), st_side=z(len(model.sh_node)),
        st_bond=z(len(model.sh_node)), st_cand=np.zeros((len(model.sh_node), KMAX), np.int64),
        st_ncand=np.zeros(len(model.sh_node), np.int64),
        sh_fib=np.tile(np.array([1.0, 0.0, 0.0]), (len(model.sh_node), 1)),
        sgrid_count=np.zeros(_pow2(2 * len(model.sh_tri)), np.int64),
        sgrid_start=np.zeros(_pow2(2 * len(model.sh_tri)) + 1, np.int64),
        sgrid_facets=np.zeros(len(model.sh_tri), np.int64),
        sfacet_hash=np.zeros(len(model.sh_tri), np.int64),
        fc_st=model.fc_st0.copy(), fc_vol=z(len(model.fc_par)), fc_vsh=z(len(model.fc_par)),
        fc_g=z((n if len(model.fc_par) else 0, 3)),
        cbuf=z((nbuf, n if len(model.cs_node) or len(model.sh_node) else 0, 3)),
        tacc=z((nbuf, max(len(model.cp_fric), len(model.sp_fric)) + 1, NTACC)),
        tsc=z((nbuf, NRED)), cs_touch=np.unique(model.cs_node).astype(np.int64),
        sh_touch=np.unique(np.concatenate([model.sh_node, model.sh_tri.reshape(-1)])).astype(
            np.int64), ms_added=z(len(model.part_names)), mass=model.mass.copy(),
        inertia=model.inertia.copy(), ai=model.eref[:, 8].copy(), ecand=np.zeros(e, np.int64),
        chunk_red=z((len(model.chunk_ptr) - 1, 3)),
        sms_buf=z((6, n, 3) if model.sms_beta > 0.0 else (6, 0, 3)),
        sms_dvec=z((2, n) if model.sms_beta > 0.0 else (2, 0)),
        sms_pbar=z((e, 4) if model.sms_beta > 0.0 else (0, 4)))


def _hist0(model: Model) -> np.ndarray:
    """Material history at the start (e, nhist): zeros, but the tow-boundary weakness of the
    afp_ud elements of plies with section.tows (model.tow_weak)."""
    h = np.zeros((model.n_elems, max(model.nhist, 1)))
    if model.tow_weak.size:
        from ..physics.materials.afp_ud import H_TOWW
        h[:, H_TOWW] = model.tow_weak
    return h


def _aux(ns: int, naux: int) -> np.ndarray:
    """Per-entry contact state (ns,naux): gap inf (nothing found yet), slip 0, p0 0, normal 0."""
    a = np.zeros((ns, naux))
    a[:, 0] = np.inf
    return a


def _pow2(n: int) -> int:
    """Smallest power of two >= max(n, 2) (hash-table size of the contact grid)."""
    p = 2
    while p < n:
        p *= 2
    return p
