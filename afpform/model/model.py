"""The assembled model: flat arrays, fixed at build time.

Model holds everything the kernels read and never write (the run state that the time loop
updates is solver.state.State). A plain container of C-contiguous numpy arrays;
``solver.bundles`` fills the kernels' bundles (physics.bundles) from it by field name.
Units: the deck's system (default mm, ms, kg, kN, GPa).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..physics.contact.pairs import NCODE, NFRIC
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
    # nodes tied to rigid tools (physics.rigid_tools.apply_ties); empty = none
    tie_node: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    tie_tool: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    tie_group: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    # free direction (0..2; 0: all translations), slip direction (3..5) and grip force (6; 0:
    # held rigidly) of each tie (model.build._ties)
    tie_dir: np.ndarray = field(default_factory=lambda: np.zeros((0, 7)))
    # rigid tools (physics.rigid_tools) and contact (physics.contact.tool); empty = no contact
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
    # shell-shell contact (physics.contact.ply); empty = none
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


assert NREF == 16
