"""The assembled model (flat arrays, fixed at build time) and the run state.

Model holds everything the kernels read and never write; State holds what the
time loop updates. Both are plain containers of C-contiguous numpy arrays;
``solver.bundles`` fills the kernels' bundles (physics.bundles) from them by field name.
Units: the deck's system (default mm, ms, kg, kN, GPa).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numba
import numpy as np

from ..physics.contact_rigid import NCODE, NFRIC
from ..physics.fluid_cell import NFC, NFP, NFS
from ..physics.shell_bt import NREF


@dataclass
class Model:
    # nodes (n)
    x0: np.ndarray            # (n,3) reference coordinates
    mass: np.ndarray          # (n,) lumped translational mass incl. mass scaling
    mphys: np.ndarray         # (n,) physical mass (gravity acts on it)
    inertia: np.ndarray       # (n,) rotational inertia (isotropic, scaled for the time step)
    node_part: np.ndarray     # (n,) part index
    # shells (e)
    conn: np.ndarray          # (e,4) int64, triangles as conn[:,3] == conn[:,2]
    eref: np.ndarray          # (e,NREF) reference data, see physics.shell_bt.REF_*
    emat: np.ndarray          # (e,) int64 material index
    epart: np.ndarray         # (e,) int64 part index
    fibre0: np.ndarray        # (e,3) reference fibre direction (global), for output
    # materials and parts
    mprops: np.ndarray        # (nmat,NPROP)
    mlaw: np.ndarray          # (nmat,) int64 law id
    nhist: int
    phg: np.ndarray           # (npart,4) hourglass type and coefficients
    # node -> element CSR for the race-free gather
    node_ptr: np.ndarray      # (n+1,) int64
    node_elem: np.ndarray     # (k,) int64
    node_slot: np.ndarray     # (k,) int64
    # element chunks: the even ones in parallel, then the odd ones (build.element_chunks);
    # direct: the elements add their forces into the nodes themselves (no gather)
    chunk_ptr: np.ndarray     # (c+1,) int64
    direct: bool
    # curves
    cx: np.ndarray
    cy: np.ndarray
    coff: np.ndarray
    # loads
    grav: np.ndarray          # (3,)
    grav_curve: int
    pr_elem: np.ndarray
    pr_val: np.ndarray
    pr_curve: np.ndarray
    pl_node: np.ndarray
    pl_val: np.ndarray        # (k,6)
    pl_curve: np.ndarray
    dq: np.ndarray            # (n, nd) damping rates of the items
    dq_dof: np.ndarray        # (nd,) int64: the DOFs each acts on (physics.loads.DQ_*)
    dq_curve: np.ndarray      # (nd,)
    # constraints
    bc_node: np.ndarray
    bc_dof: np.ndarray
    bc_type: np.ndarray
    bc_curve: np.ndarray
    bc_scale: np.ndarray
    bc_group: np.ndarray
    # names and bookkeeping (Python side only)
    part_names: list[str]
    mat_names: list[str]
    curve_names: list[str]
    bc_group_names: list[str]   # reaction group -> node set name
    sets: dict[str, tuple[str, np.ndarray]]   # name -> ("nodes" | "elements", indices)
    added_mass: np.ndarray      # (npart,) mass added by mass scaling
    part_mass: np.ndarray       # (npart,) physical mass
    dt_elem0: np.ndarray        # (e,) stable step of each element at build (after mass scaling)
    control: dict = field(default_factory=dict)
    # mass scaling during the run (physics.mass_scaling): keep dt >= ms_dt (0: off); the
    # kernels then add to State.mass, State.inertia and eref[:, REF_RHO] in place
    ms_dt: float = 0.0
    # selective mass scaling (physics.selective_mass; control.selective_mass_scaling): the
    # added mass's multiple beta of the element mass (0: off), the solve's relative tolerance
    # and iteration limit, and the translations it holds fixed (n,3) int8 (constraints, nodes
    # without mass)
    sms_beta: float = 0.0
    sms_tol: float = 1e-6
    sms_maxit: int = 100
    sms_fix: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), np.int8))
    # its node -> element CSR, each element once per node (physics.selective_mass.node_elements)
    sms_ptr: np.ndarray = field(default_factory=lambda: np.zeros(1, np.int64))
    sms_elem: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    # the non-local shear angle of afp_ud plies with shear.nonlocal_length
    # (physics.nonlocal_shear): the regularised elements (m,), their neighbours' CSR (m+1,),
    # (nnz,) and weights (nnz,); empty = none
    nl_elem: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    nl_ptr: np.ndarray = field(default_factory=lambda: np.zeros(1, np.int64))
    nl_idx: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    nl_w: np.ndarray = field(default_factory=lambda: np.zeros(0))
    # tow boundaries of afp_ud plies with section.tows: each element's weakness 1 - s (e,)
    # (0 off the boundaries), copied into hist[:, afp_ud.H_TOWW] when a state is made;
    # empty = no tows
    tow_weak: np.ndarray = field(default_factory=lambda: np.zeros(0))
    # fibre in-plane bending hinges (physics.fibre_bending, section.fibre_bending): node rows
    # p, i, q (h,3) and stiffness (h,); empty = none
    fb_node: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), np.int64))
    fb_k: np.ndarray = field(default_factory=lambda: np.zeros(0))
    # mirror planes through the nodes (fix: xsymm / ysymm / zsymm): bit k set for the plane
    # normal to axis k (n,) int64; empty = none (edges along a plane are no free boundary)
    node_mirror: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    # nodes tied to rigid tools (physics.contact_rigid.apply_ties); empty = none
    tie_node: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    tie_tool: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    tie_group: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    # free direction (0..2; 0: all translations), slip direction (3..5) and grip force (6; 0:
    # held rigidly) of each tie (model.build._ties)
    tie_dir: np.ndarray = field(default_factory=lambda: np.zeros((0, 7)))
    # rigid tools and contact (physics.contact_rigid); empty = no contact
    rig_x0: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    rig_tri: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), np.int64))
    rig_ftool: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    rig_curve: np.ndarray = field(default_factory=lambda: np.full((1, 3), -1, np.int64))
    rig_scale: np.ndarray = field(default_factory=lambda: np.zeros((1, 3)))
    # rig_free (ntool,4) int64: the free axes ux, uy, uz (1: free) and the curve id of their
    # damping rate (-1: constant); rig_free_load (ntool,4): the damping rate q of the free axes
    # and the constant force on them (3, rigid.force); a free axis's rig_curve / rig_scale are
    # its carrier's (rigid.carrier; -1: none)
    rig_free: np.ndarray = field(default_factory=lambda: np.array([[0, 0, 0, -1]], np.int64))
    rig_free_load: np.ndarray = field(default_factory=lambda: np.zeros((1, 4)))
    rig_mass: np.ndarray = field(default_factory=lambda: np.ones(1))
    rig_vtool: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))   # tool of each vertex
    rig_ref: np.ndarray = field(default_factory=lambda: np.zeros((1, 3)))   # reference point
    # rotation about a fixed axis through rig_ref: axis (3), scale (rad); its curve id (-1: none)
    rig_rot: np.ndarray = field(default_factory=lambda: np.array([[0.0, 0.0, 1.0, 0.0]]))
    rig_rot_curve: np.ndarray = field(default_factory=lambda: np.full(1, -1, np.int64))
    cs_node: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    cs_half: np.ndarray = field(default_factory=lambda: np.zeros(0))
    cs_area: np.ndarray = field(default_factory=lambda: np.zeros(0))
    cs_pair: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    cp_tool: np.ndarray = field(default_factory=lambda: np.zeros(1, np.int64))
    cp_fric: np.ndarray = field(default_factory=lambda: np.zeros((1, NFRIC)))
    cp_code: np.ndarray = field(default_factory=lambda: np.zeros((1, NCODE), np.int64))
    contact_margin: float = 1.0
    contact_cell: float = 1.0
    contact_depth: float = 1.0
    tool_names: list = field(default_factory=list)
    pair_names: list = field(default_factory=list)
    # shell-shell contact (physics.contact_shell); empty = none
    sh_node: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    sh_half: np.ndarray = field(default_factory=lambda: np.zeros(0))
    sh_area: np.ndarray = field(default_factory=lambda: np.zeros(0))
    sh_pair: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    sh_tri: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), np.int64))
    sh_fhalf: np.ndarray = field(default_factory=lambda: np.zeros(0))
    sh_fpair: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    sp_fric: np.ndarray = field(default_factory=lambda: np.zeros((1, NFRIC)))
    sp_code: np.ndarray = field(default_factory=lambda: np.zeros((1, NCODE), np.int64))
    shell_margin: float = 1.0
    shell_cell: float = 1.0
    shell_depth: float = 1.0
    shell_pair_names: list = field(default_factory=list)
    # fluid cells (physics.fluid_cell); empty = none
    fc_elem: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    fc_esign: np.ndarray = field(default_factory=lambda: np.zeros(0))
    fc_ecell: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    fc_tri: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    fc_tsign: np.ndarray = field(default_factory=lambda: np.zeros(0))
    fc_tcell: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    fc_node: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    fc_ncell: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    fc_par: np.ndarray = field(default_factory=lambda: np.zeros((0, NFP)))
    fc_code: np.ndarray = field(default_factory=lambda: np.zeros((0, NFC), np.int64))
    fc_st0: np.ndarray = field(default_factory=lambda: np.zeros((0, NFS)))   # initial gas state
    fluid_names: list = field(default_factory=list)

    @property
    def n_nodes(self) -> int:
        return self.x0.shape[0]

    @property
    def n_elems(self) -> int:
        return self.conn.shape[0]

    def summary(self) -> str:
        lines = [f"nodes {self.n_nodes}, shells {self.n_elems} "
                 f"({int(np.sum(self.conn[:, 2] == self.conn[:, 3]))} triangles), "
                 f"parts {len(self.part_names)}, materials {len(self.mat_names)}"]
        for p, name in enumerate(self.part_names):
            ne = int(np.sum(self.epart == p))
            nn = int(np.sum(self.node_part == p))
            tows = (f", {int(np.sum((self.epart == p) & (self.tow_weak > 0.0)))} shells on tow "
                    f"boundaries" if self.tow_weak.size else "")
            lines.append(f"  part {name}: {nn} nodes, {ne} shells, mass {self.part_mass[p]:.6g}"
                         f", added mass {self.added_mass[p]:.6g}{tows}")
        for name, (kind, idx) in self.sets.items():
            lines.append(f"  set {name}: {len(idx)} {kind}")
        dt = self.control.get("dt_scale", 0.9) * float(np.min(self.dt_elem0)) if self.n_elems else 0.0
        lines.append(f"constraints {len(self.bc_node)} DOFs, point loads {len(self.pl_node)}, "
                     f"pressure elements {len(self.pr_elem)}, gravity {self.grav.tolist()}")
        for c, name in enumerate(self.fluid_names):
            lines.append(f"  fluid cell {name}: {int(np.sum(self.fc_ecell == c))} shells, "
                         f"{int(np.sum(self.fc_tcell == c))} wall triangles, "
                         f"initial volume {self.fc_st0[c, 0]:.6g}")
        lines.append(f"initial stable time step {dt:.6g} (element {int(np.argmin(self.dt_elem0))})")
        return "\n".join(lines)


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
    # contact force loops: per-range reduction buffers (physics.contact_rigid, RED_*)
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


def init_state(model: Model) -> State:
    """Zero state at the reference configuration (all arrays sized once, here)."""
    from ..physics.contact_rigid import KMAX, NACC, NAUX, NRED, NTACC, RMAX
    from ..solver.kernels import NSC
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
        rig_x=model.rig_x0.copy(), rig_n=facet_unit_normals(model.rig_x0, model.rig_tri),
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


def facet_unit_normals(x: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Unit normals (nf,3) of triangles tri (nf,3) over vertices x (nv,3): (b - a) x (c - a)."""
    if len(tri) == 0:
        return np.zeros((0, 3))
    n = np.cross(x[tri[:, 1]] - x[tri[:, 0]], x[tri[:, 2]] - x[tri[:, 0]])
    with np.errstate(invalid="ignore", divide="ignore"):
        return n / np.linalg.norm(n, axis=1)[:, None]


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


assert NREF == 16
