"""The kernels' typed bundles: one named tuple of flat arrays (and a few scalars) per concern.

The step kernel (solver.kernels.advance) and the drivers it calls take these instead of flat
positional lists. A feature a deck does not use is passed as None; numba prunes every
`if bundle is not None:` branch before typing, so each combination of features is its own
compiled (and cached) specialisation and a deck compiles only what it uses.

A field's name is the name of the Model or State attribute that fills it
(solver.bundles.step_bundles: State first, then Model; `cmass` is Model.mass, the build's
nodal masses). A new array is declared as a Model or State field and named in its bundle
here; nothing else lists it. Shapes and units are those of the Model / State fields.
Kernels unpack the fields they use into locals at their top (the loops see plain arrays).
"""

from collections import namedtuple

# the step's controls (rebuilt per call): the time to reach, the step limit, the stable step's
# safety factor, a fixed step (0: automatic), the collapse floor
StepControl = namedtuple("StepControl", ["t_target", "max_steps", "dt_scale", "dt_fixed",
                                         "dt_floor"])

# nodes: reference and current positions, half-step velocities and spins (and last step's),
# rotations, external and internal forces (n,6), damping rates (n,2), the integration's masses
# and inertias (mass scaling adds to them), gravity's masses (mphys), the build's masses that
# set the contact penalties (cmass), the node->element CSR of the race-free gather
Nodes = namedtuple("Nodes", ["x0", "x", "v", "w", "rot", "vold", "wold", "fext", "fint", "qnode",
                             "mass", "mphys", "inertia", "cmass", "node_ptr", "node_elem",
                             "node_slot"])

# shells and their section state (physics.shell_bt), with the step estimate's candidates and
# mass scaling during the run (ms_dt > 0: keep dt >= ms_dt; ms_added (npart,))
Shells = namedtuple("Shells", ["conn", "eref", "emat", "epart", "phg", "chunk_ptr", "direct",
                               "hist", "Nm", "mom", "qs", "hgq", "Fst", "thick", "fe", "dte",
                               "ai", "ecand", "chunk_red", "ms_dt", "ms_added"])

# the material table (physics.materials) and the curve table (physics.curves)
Tables = namedtuple("Tables", ["mprops", "mlaw", "cx", "cy", "coff"])

# gravity (vector and curve), pressure, point loads, mass-proportional damping (physics.loads)
Loads = namedtuple("Loads", ["grav", "grav_curve", "pr_elem", "pr_val", "pr_curve", "pl_node",
                             "pl_val", "pl_curve", "dq", "dq_dof", "dq_curve"])

# prescribed DOFs and the reaction forces of their groups (physics.loads.apply_constraints)
Constraints = namedtuple("Constraints", ["bc_node", "bc_dof", "bc_type", "bc_curve", "bc_scale",
                                         "bc_group", "bc_vprev", "reac"])

# rigid tools: vertices, facets and motion (physics.rigid_tools); None without rigid parts
Tools = namedtuple("Tools", ["rig_x0", "rig_tri", "rig_ftool", "rig_vtool", "rig_ref", "rig_rot",
                             "rig_rot_curve", "rig_curve", "rig_scale", "rig_free",
                             "rig_free_load", "rig_mass", "rig_x", "rig_n",
                             "tool_u", "tool_v", "tool_th", "tool_w", "tool_free_u",
                             "tool_free_v"])

# nodes tied to tools (physics.rigid_tools.apply_ties); None without ties
Ties = namedtuple("Ties", ["tie_node", "tie_tool", "tie_dir", "tie_group", "tie_vprev"])

# node-on-tool contact: entries, pairs, search grid and per-entry state, and the force loops'
# reduction buffers (shared with PlyContact); None without tool contact
ToolContact = namedtuple("ToolContact", [
    "cs_node", "cs_half", "cs_area", "cs_pair", "cp_tool", "cp_fric", "cp_code", "contact_margin",
    "contact_cell", "contact_depth", "ct_ft", "ct_fn", "ct_aux", "ct_cand", "ct_ncand", "cs_fib",
    "cp_force", "cp_acc", "cs_touch", "grid_count", "grid_start", "grid_facets", "facet_hash",
    "cbuf", "tacc", "tsc"])

# node-on-shell (ply) contact (physics.contact.ply); None without ply contact
PlyContact = namedtuple("PlyContact", [
    "sh_node", "sh_half", "sh_area", "sh_pair", "sh_tri", "sh_fhalf", "sh_fpair", "sp_fric",
    "sp_code", "shell_margin", "shell_cell", "shell_depth", "st_ft", "st_fn", "st_side", "st_bond", "st_aux",
    "sp_acc", "sh_touch", "st_cand", "st_ncand", "sh_fib", "sgrid_count", "sgrid_start",
    "sgrid_facets", "sfacet_hash", "cbuf", "tacc", "tsc"])

# fluid cells (physics.fluid_cell), with the tool facets that wall them (rig_tri, rig_x: the
# same arrays as the Tools'); None without fluid cells
FluidCells = namedtuple("FluidCells", ["fc_elem", "fc_esign", "fc_ecell", "fc_tri", "fc_tsign",
                                       "fc_tcell", "fc_node", "fc_ncell", "fc_par", "fc_code",
                                       "fc_st",
                                       "fc_vol", "fc_vsh", "fc_g", "rig_tri", "rig_x"])

# selective mass scaling (physics.selective_mass); None when off
SelectiveMass = namedtuple("SelectiveMass", ["sms_beta", "sms_tol", "sms_maxit", "sms_fix",
                                             "sms_ptr", "sms_elem", "sms_buf", "sms_dvec",
                                             "sms_pbar"])

# the non-local shear angle (physics.nonlocal_shear); None without it
NonlocalShear = namedtuple("NonlocalShear", ["nl_ptr", "nl_idx", "nl_w", "nl_elem"])

# in-plane bending of the fibres (physics.fibre_bending): hinge rows p, i, q (h,3) int64 and
# their stiffness (h,) [force x length]; None without section.fibre_bending
FibreBending = namedtuple("FibreBending", ["fb_node", "fb_k"])
