"""Deck -> Model: meshes, materials, sets, constraints, loads as flat arrays.

``assemble_shells`` is the deck-free core (reference element data, lumped
masses, rotational inertia, mass scaling, node->element CSR) that tests and
benchmarks call directly; ``assemble_model`` maps a validated Deck onto it (no kernel
runs here: solver.setup.build_model adds the setup that needs the contact kernels).

Choices (documented in docs/model.md):
  * lumped mass rho t A / 4 per quad node (A / 3 per triangle node);
  * rotational inertia I = m_node (A/8 + t^2/12) per element contribution, so
    that transverse-shear and bending modes never limit the membrane time step;
  * mass scaling (control.mass_scaling.dt_min): elements whose step
    dt_scale * dt_e is below dt_min get density * (dt_min / (dt_scale dt_e))^2;
    the added mass is reported per part. Gravity acts on the physical mass only.
"""

from __future__ import annotations

import numpy as np

from ..errors import DeckError
from ..physics.curves import pack_curves
from ..physics.loads import (
    BC_DISPLACEMENT,
    BC_FIXED,
    BC_VELOCITY,
    DQ_ALL,
    DQ_ROTATIONS,
    DQ_TRANSLATIONS,
)
from ..physics.materials import CWAVE, RHO, PackContext, get_law
from ..physics.materials.slots import CFAC0, CWIN, CWOUT
from ..physics.shell_bt import (
    NREF,
    REF_A0,
    REF_B0X,
    REF_B0Y,
    REF_CA,
    REF_RHO,
    REF_SA,
    REF_SHEAR,
    REF_T0,
    reference_frame_data,
)
from .model import Model

# loads.damping[].dofs / parts.<p>.damping.dofs -> physics.loads.DQ_*
DQ_DOFS = {"all": DQ_ALL, "translations": DQ_TRANSLATIONS, "rotations": DQ_ROTATIONS}

DOFS = {"ux": 0, "uy": 1, "uz": 2, "rx": 3, "ry": 4, "rz": 5}
# fix shorthands; a mirror plane normal to x, y, z fixes the normal translation and the two
# rotations about the in-plane axes (Model.node_mirror: bit k for the plane normal to axis k)
MIRRORS = ("xsymm", "ysymm", "zsymm")
FIX_GROUPS = {"all": list(DOFS), "translations": ["ux", "uy", "uz"],
              "rotations": ["rx", "ry", "rz"], "xsymm": ["ux", "ry", "rz"],
              "ysymm": ["uy", "rx", "rz"], "zsymm": ["uz", "rx", "ry"]}
HG_TYPES = {"stiffness": 0.0, "viscous": 1.0}


def element_time_steps(x0, conn, rho, cwave, cwin=None, cwout=None, ca=None, sa=None,
                       kappa=None):
    """Stable step of each element (e,) as the shell kernel gives it in the reference state.

    lc / c, lc = A / max edge (2A / max edge for triangles); for the quads of a law with one
    stiff direction (cwout > 0, see physics.materials.slots.CWIN) 1 / sqrt(max(X_in, X_out) /
    rho) with X_in = cwave S_f + cwin / lc^2, S_f = sum_I (b_I . a)^2, a = (ca, sa) the fibre
    direction in each element frame, and X_out = cwout kappa (lambda_max(sum_I b_I b_I^T) +
    3 / A). The kernel adds a membrane-hourglass term to X_in, below 0.1 % for the shipped
    cards' coefficients, that this build-time estimate leaves out."""
    bx, by, area, e1, e2, e3 = reference_frame_data(x0, conn)
    xs = x0[conn]                                   # (e,4,3)
    edges = np.linalg.norm(np.roll(xs, -1, axis=1) - xs, axis=2)
    lmax = edges.max(axis=1)
    tri = conn[:, 3] == conn[:, 2]
    lc = np.where(tri, 2.0 * area, area) / lmax
    dte = lc * np.sqrt(rho / cwave)
    if cwout is not None:
        d = (~tri) & (cwout > 0.0)
        sf = np.sum((bx * ca[:, None] + by * sa[:, None]) ** 2, axis=1)
        sxx, syy, sxy = np.sum(bx * bx, 1), np.sum(by * by, 1), np.sum(bx * by, 1)
        lw = 0.5 * (sxx + syy) + np.sqrt(0.25 * (sxx - syy) ** 2 + sxy ** 2)
        xin = cwave * sf + cwin / lc ** 2
        xout = cwout * kappa * (lw + 3.0 / area)
        dte[d] = np.sqrt(rho[d] / np.maximum(xin, xout)[d])
    return dte


SERIAL_ELEMENTS = 1024


def element_chunks(conn, n: int, pairs: int = 16) -> tuple[np.ndarray, bool]:
    """Contiguous element chunks for adding element forces straight into the nodes.

    Below SERIAL_ELEMENTS elements: one chunk (serial, direct). Otherwise splits the
    elements (in their order) into 2k equal chunks, k = pairs, pairs/2, .. 2, the
    largest k for which no two even chunks and no two odd chunks share a node: then the
    even chunks can run in parallel, and then the odd ones, each adding its forces into
    fint without a race (true for meshes numbered row by row, chunks of two rows or more;
    the decks' plates and meshes renumbered by the mesh reader). Returns (chunk_ptr (2k+1,)
    int64, direct); direct False (no valid split): the elements write fe and the nodes
    gather it.
    """
    ne = conn.shape[0]
    if ne < SERIAL_ELEMENTS:
        # one chunk, run serially: a parallel launch per step costs more than it saves on a
        # small mesh (and much more when runs share the cores, as calibrate's do)
        return np.array([0, ne], np.int64), True
    k = pairs
    while k >= 2:
        nch = 2 * k
        ptr = np.round(np.linspace(0, ne, nch + 1)).astype(np.int64)
        if ne >= 4 * nch:
            chunk = np.repeat(np.arange(nch, dtype=np.int64), np.diff(ptr))
            key = np.unique(conn * nch + chunk[:, None])
            node, c = key // nch, key % nch
            if np.bincount(2 * node + c % 2, minlength=2 * n).max() <= 1:
                return ptr, True
        k //= 2
    return np.round(np.linspace(0, ne, 2 * pairs + 1)).astype(np.int64), False


def assemble_shells(x0, conn, epart, emat, mprops, mlaw, thickness, fibre_dir, shear_factor,
                    npart, dt_min=0.0, dt_scale=0.9, sms_beta=0.0):
    """Reference data and masses of a shell mesh.

    x0 (n,3), conn (e,4) int64, epart/emat (e,), mprops (nmat,NPROP), mlaw (nmat,),
    thickness (e,), fibre_dir (e,3) global direction 1 (projected on each element),
    shear_factor (e,). sms_beta: selective mass scaling (physics.selective_mass): the
    rotational inertia's area arm A/8 is scaled by 1 + sms_beta and the steps that the
    conventional mass scaling compares with dt_min by sqrt(1 + sms_beta). Returns a dict of
    Model fields.
    """
    x0 = np.ascontiguousarray(x0, dtype=np.float64)
    conn = np.ascontiguousarray(conn, dtype=np.int64)
    n, ne = x0.shape[0], conn.shape[0]
    bx, by, area, e1, e2, e3 = reference_frame_data(x0, conn)
    if np.any(~(area > 0.0)):
        bad = int(np.flatnonzero(~(area > 0.0))[0])
        raise ValueError(f"element {bad} has zero or negative area (nodes {conn[bad].tolist()})")
    # fibre direction in each reference element frame
    f = np.asarray(fibre_dir, dtype=np.float64)
    ca = np.sum(f * e1, axis=1)
    sa = np.sum(f * e2, axis=1)
    fn = np.hypot(ca, sa)
    if np.any(fn < 1e-8):
        bad = int(np.flatnonzero(fn < 1e-8)[0])
        raise ValueError(f"fibre direction is normal to element {bad}")
    ca, sa = ca / fn, sa / fn
    rho = mprops[emat, RHO]
    cwave = mprops[emat, CWAVE] * np.maximum(mprops[emat, CFAC0], 1.0)
    dte = element_time_steps(x0, conn, rho, cwave, mprops[emat, CWIN], mprops[emat, CWOUT], ca, sa,
                             np.broadcast_to(np.asarray(shear_factor, float), (ne,)))
    factor = np.ones(ne)
    if dt_min > 0.0:
        scale = dt_scale * np.sqrt(1.0 + sms_beta)
        low = scale * dte < dt_min
        factor[low] = (dt_min / (scale * dte[low])) ** 2
    rho_eff = rho * factor
    eref = np.zeros((ne, NREF))
    eref[:, REF_B0X:REF_B0X + 4] = bx
    eref[:, REF_B0Y:REF_B0Y + 4] = by
    eref[:, REF_A0] = area
    eref[:, REF_CA] = ca
    eref[:, REF_SA] = sa
    eref[:, REF_T0] = thickness
    eref[:, REF_RHO] = rho_eff
    eref[:, REF_SHEAR] = shear_factor
    fibre0 = ca[:, None] * e1 + sa[:, None] * e2
    # lumped masses
    tri = conn[:, 3] == conn[:, 2]
    me = rho * thickness * area                     # physical element mass
    mes = rho_eff * thickness * area                # scaled
    share = np.where(tri, 1.0 / 3.0, 0.25)
    rot_arm = (1.0 + sms_beta) * area / 8.0 + thickness ** 2 / 12.0
    mass = np.zeros(n)
    mphys = np.zeros(n)
    inertia = np.zeros(n)
    for a in range(4):
        use = np.ones(ne, bool) if a < 3 else ~tri
        idx = conn[use, a]
        np.add.at(mass, idx, (mes * share)[use])
        np.add.at(mphys, idx, (me * share)[use])
        np.add.at(inertia, idx, (mes * share * rot_arm)[use])
    # node -> (element, slot) CSR; degenerate slot 3 of a triangle also points at node 3
    nodes = conn.reshape(-1)
    order = np.argsort(nodes, kind="stable")
    node_elem = (order // 4).astype(np.int64)
    node_slot = (order % 4).astype(np.int64)
    counts = np.bincount(nodes, minlength=n)
    node_ptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(counts, out=node_ptr[1:])
    chunk_ptr, direct = element_chunks(conn, n)
    added = np.zeros(npart)
    np.add.at(added, epart, (mes - me))
    pmass = np.zeros(npart)
    np.add.at(pmass, epart, me)
    dt_elem = dte * np.sqrt(factor)
    return dict(x0=x0, conn=conn, eref=eref, fibre0=fibre0, mass=mass, mphys=mphys, inertia=inertia,
                node_ptr=node_ptr, node_elem=node_elem, node_slot=node_slot, chunk_ptr=chunk_ptr,
                direct=direct, added_mass=added,
                part_mass=pmass, dt_elem0=dt_elem)


# ----------------------------------------------------------------------------- deck -> model
def _mesh_for_part(deck, name, spec):
    from .mesh import (
        MeshError,
        add_imperfection,
        plate_mesh,
        read_mesh,
        remove_elements,
        sphere_mesh,
    )
    kp = ("parts", name, "mesh")
    try:
        if "plate" in spec:
            p = spec["plate"]
            mesh = plate_mesh(tuple(p["size"]),
                              elements=tuple(p["elements"]) if p.get("elements") else None,
                              element_size=p.get("element_size"),
                              origin=tuple(p.get("origin", (0, 0, 0))),
                              rotation_deg=float(p.get("rotation", 0.0)),
                              mesh_angle_deg=float(p.get("mesh_angle", 0.0)))
        elif "sphere" in spec:
            sp = spec["sphere"]
            mesh = sphere_mesh(float(sp["radius"]), int(sp["divisions"]),
                               tuple(sp.get("centre", (0, 0, 0))))
        else:
            f = spec["file"]
            mesh = read_mesh(f["path"], scale=float(f.get("scale", 1.0)),
                             translate=tuple(f.get("translate", (0.0, 0.0, 0.0))))
    except (MeshError, ValueError) as exc:
        raise deck.error(kp, str(exc)) from None
    boxes = spec.get("remove") or []
    if boxes:
        c = mesh.centres()
        out = np.zeros(mesh.n_elements, bool)
        for b in boxes:
            lo, hi = np.asarray(b["min"], float), np.asarray(b["max"], float)
            out |= np.all((c >= lo) & (c <= hi), axis=1)
        try:
            mesh = remove_elements(mesh, out)
        except MeshError as exc:
            raise deck.error(kp + ("remove",), str(exc)) from None
    imp = spec.get("imperfection")
    if imp:
        mesh = add_imperfection(mesh, float(imp["amplitude"]), float(imp["wavelength"]),
                                int(imp.get("seed") or 0))
    return mesh


def _mesh_fibres(mesh, beta: float) -> np.ndarray:
    """(e,3) fibre directions from the mesh's own (Mesh.fibre, else each element's first
    edge), turned by beta (rad) about each element's normal and put into its plane."""
    from .mesh import element_normals
    n = element_normals(mesh.x, mesh.conn)
    a = (mesh.fibre if mesh.fibre is not None
         else mesh.x[mesh.conn[:, 1]] - mesh.x[mesh.conn[:, 0]])
    a = a - np.einsum("ij,ij->i", a, n)[:, None] * n
    a /= np.linalg.norm(a, axis=1)[:, None]
    return np.cos(beta) * a + np.sin(beta) * np.cross(n, a)


def _rigid_surface(deck, name, spec):
    """Mesh of a rigid part's surface (its kind's generator, model/surfaces.py), cropped to
    spec['crop'] (a box {min, max} of the facet centres) when given."""
    from .mesh import MeshError, remove_elements
    from .surfaces import SURFACES
    kind, params = next(iter(spec["surface"].items()))
    try:
        mesh = SURFACES[kind].mesh(params)
    except (MeshError, ValueError, TypeError) as exc:
        raise deck.error(("parts", name, "rigid", "surface", kind), str(exc)) from None
    box = spec.get("crop")
    if box is None:
        return mesh
    centre = mesh.x[mesh.conn].mean(axis=1)
    inside = np.all((centre >= np.asarray(box["min"], float))
                    & (centre <= np.asarray(box["max"], float)), axis=1)
    if not inside.any():
        raise deck.error(("parts", name, "rigid", "crop"), f"the crop box keeps none of the "
                         f"{mesh.n_elements} facets of the tool surface (its facet centres span "
                         f"{np.round(centre.min(axis=0), 3).tolist()} to "
                         f"{np.round(centre.max(axis=0), 3).tolist()})")
    return remove_elements(mesh, ~inside)


def _triangles(conn):
    """Quads split along d13 into two triangles; degenerate quads give one."""
    tri = conn[:, 3] == conn[:, 2]
    a = conn[:, [0, 1, 2]]
    b = conn[~tri][:, [0, 2, 3]]
    return np.ascontiguousarray(np.concatenate([a, b]), dtype=np.int64)


def node_areas(conn, eref, n):
    """Share of the reference shell area of every node (n,): A/4 per quad, A/3 per triangle."""
    from ..physics.shell_bt import REF_A0
    tri = conn[:, 3] == conn[:, 2]
    share = eref[:, REF_A0] * np.where(tri, 1.0 / 3.0, 0.25)
    area = np.zeros(n)
    for a in range(4):
        use = np.ones(len(conn), bool) if a < 3 else ~tri
        np.add.at(area, conn[use, a], share[use])
    return np.maximum(area, 1e-300)


def pair_row(c: dict, curve_id, tack_share: float = 1.0):
    """Contact pair row and codes (physics.contact.pairs.friction_row, a PairRow) of a
    validated contacts item; tack_share: the fraction of the tack stress this pass carries."""
    from ..physics.contact.pairs import friction_row
    f = c["friction"]
    return friction_row(
        f["along"], f.get("across"), f.get("static_ratio", 1.0), f.get("decay", 0.0),
        c.get("penalty", 0.1), c.get("damping", 0.2),
        tack=tack_share * float(c.get("tack") or 0.0), rebond=bool(c.get("rebond")),
        curve_velocity=curve_id(f.get("velocity_curve")),
        curve_pressure=curve_id(f.get("pressure_curve")),
        curve_hersey=curve_id(f.get("hersey_curve")), viscosity=float(f.get("viscosity") or 0.0),
        penetration_ref=float(c.get("stiffening") or 0.0),
        self_contact=c["slave"] == c["master"], ignore_initial=c.get("initial") == "ignore",
        smooth_max=c.get("normal") == "smooth_max",
        tack_shear=tack_share * float(c.get("tack_shear") or 0.0))


def _contacts(deck, d, rigid, part_names, node_part, x0, conn, eref, curve_id):
    """Rigid tool and contact arrays of the Model (empty dict when the deck has none)."""
    from ..physics.shell_bt import REF_T0
    if not rigid:
        return {}
    tool_names = list(rigid)
    xs, tris, ftool, curves, scales, free, free_load, tmass = [], [], [], [], [], [], [], []
    vtool, refs, rots, rot_curves = [], [], [], []
    noff = 0
    sizes = []
    for k, (mesh, spec) in enumerate(rigid.values()):
        t = _triangles(mesh.conn)
        xs.append(mesh.x)
        tris.append(t + noff)
        ftool.append(np.full(len(t), k))
        noff += len(mesh.x)
        e = np.linalg.norm(mesh.x[mesh.conn] - np.roll(mesh.x[mesh.conn], -1, axis=1), axis=2)
        sizes.append(e.max())
        motion = spec.get("motion") or {}
        # a free axis's curve is its carrier's (solver.kernels.free_tools)
        drive = {a: motion.get(a) or (spec.get("carrier") or {}).get(a) or {}
                 for a in ("ux", "uy", "uz")}
        curves.append([curve_id(drive[a].get("curve")) for a in ("ux", "uy", "uz")])
        scales.append([float(drive[a].get("scale", 1.0) or 1.0) for a in ("ux", "uy", "uz")])
        damp = spec.get("damping") or {}
        free.append([1 if a in (spec.get("free") or []) else 0 for a in ("ux", "uy", "uz")]
                    + [curve_id(damp.get("curve"))])
        free_load.append([float(damp.get("q") or 0.0)]
                         + [float(f) for f in (spec.get("force") or [0.0, 0.0, 0.0])])
        tmass.append(float(spec.get("mass") or 1.0))
        vtool.append(np.full(len(mesh.x), k))
        centre = spec.get("centre")
        refs.append(mesh.x.mean(axis=0) if centre is None else np.asarray(centre, float))
        rot = motion.get("rotation")
        if rot is None:
            rots.append([0.0, 0.0, 1.0, 0.0])
            rot_curves.append(-1)
        else:
            ax = np.asarray(rot["axis"], float)
            if not np.linalg.norm(ax) > 0.0:
                raise deck.error(("parts", tool_names[k], "rigid", "motion", "rotation", "axis"),
                                 "the rotation axis must not be zero")
            ax = ax / np.linalg.norm(ax)
            rots.append([*ax, float(rot.get("scale", 1.0))])
            rot_curves.append(curve_id(rot["curve"]))
    # slave nodes: one entry per (pair, node)
    half = np.zeros(len(x0))
    np.maximum.at(half, conn.reshape(-1), np.repeat(0.5 * eref[:, REF_T0], 4))
    cs_node, cs_pair, fric, ptool, pnames = [], [], [], [], []
    for i, c in enumerate(c for c in deck.data.get("contacts") or [] if c["master"] in rigid):
        p = part_names.index(c["slave"])
        nodes = np.flatnonzero(node_part == p)
        cs_node.append(nodes)
        cs_pair.append(np.full(len(nodes), i))
        fric.append(pair_row(c, curve_id))
        ptool.append(tool_names.index(c["master"]))
        pnames.append(f"{c['slave']}-{c['master']}")
    tools = dict(rig_x0=np.ascontiguousarray(np.concatenate(xs)), rig_tri=np.concatenate(tris),
                 rig_ftool=np.concatenate(ftool).astype(np.int64),
                 rig_vtool=np.concatenate(vtool).astype(np.int64), rig_ref=np.array(refs, float),
                 rig_rot=np.array(rots, float),
                 rig_rot_curve=np.array(rot_curves, dtype=np.int64),
                 rig_curve=np.array(curves, dtype=np.int64),
                 rig_scale=np.array(scales, float), rig_free=np.array(free, dtype=np.int64),
                 rig_free_load=np.array(free_load, float),
                 rig_mass=np.array(tmass, float), tool_names=tool_names)
    if not cs_node:
        return tools     # tools without contacts (moved for ties and the histories)
    cs_node = np.concatenate(cs_node).astype(np.int64)
    cc = d["control"].get("contact") or {}
    hmax = float(half[cs_node].max())
    fmax = float(max(sizes))
    margin = float(cc.get("margin") or max(2.0 * hmax, 0.05 * fmax))
    depth = float(cc.get("depth") or max(4.0 * hmax, 0.5 * fmax))
    return dict(**tools,
                cs_area=np.ascontiguousarray(node_areas(conn, eref, len(x0))[cs_node]),
                cs_node=cs_node, cs_half=np.ascontiguousarray(half[cs_node]),
                cs_pair=np.concatenate(cs_pair).astype(np.int64),
                cp_tool=np.array(ptool, dtype=np.int64),
                cp_fric=np.array([r.fric for r in fric]),
                cp_code=np.array([r.code for r in fric], dtype=np.int64),
                contact_margin=margin, contact_cell=fmax + 4.0 * margin, contact_depth=depth,
                pair_names=pnames)


def _edge_shares(nodes: np.ndarray, x0: np.ndarray, conn: np.ndarray) -> np.ndarray:
    """Each node's share of the free-boundary edges that join two nodes of `nodes`: half the
    length of each such edge (the tied length a node's grip stands for) (len(nodes),)."""
    from .selectors import free_edges
    edges = free_edges(conn)
    inset = np.zeros(len(x0), bool)
    inset[nodes] = True
    edges = edges[inset[edges[:, 0]] & inset[edges[:, 1]]]
    share = np.zeros(len(x0))
    half = 0.5 * np.linalg.norm(x0[edges[:, 1]] - x0[edges[:, 0]], axis=1)
    np.add.at(share, edges[:, 0], half)
    np.add.at(share, edges[:, 1], half)
    return share[nodes]


def _ties(tie: dict, core: dict) -> dict:
    """Tie arrays: nodes, tool, reaction group and tie_dir (nt,7): the free direction (0..2;
    for 'fibre' ties the in-plane direction across the fibres, n x a with a the mean
    reference fibre direction and n the mean normal of the node's elements: the node follows
    the tool along the fibre and out of plane, as in the clamps of a picture frame, and
    slides across; zero for 'all'), the slip direction of a gripped tie (3..5: a) and the grip
    force (6: grip per length x the node's share of the tied edge; 0: held rigidly)."""
    from .mesh import element_normals
    if not tie["node"]:
        return {}
    node = np.concatenate(tie["node"]).astype(np.int64)
    along = np.concatenate(tie["along"])
    grip = np.concatenate([g * _edge_shares(nd, core["x0"], core["conn"]) if g > 0.0
                           else np.zeros(len(nd)) for nd, g in zip(tie["node"], tie["grip"], strict=True)])
    fib = core["fibre0"]
    ptr, elem = core["node_ptr"], core["node_elem"]
    dirs = np.zeros((len(node), 7))
    for k in np.flatnonzero(along | (grip > 0.0)):
        es = elem[ptr[node[k]]:ptr[node[k] + 1]]
        f = fib[es]
        f = f * np.sign(f @ f[0])[:, None]          # a fibre has no sign
        a = f.sum(axis=0)
        if along[k]:
            nrm = element_normals(core["x0"], core["conn"][es]).sum(axis=0)
            b = np.cross(nrm, a)
            dirs[k, :3] = b / np.linalg.norm(b)
        if grip[k] > 0.0:
            dirs[k, 3:6] = a / np.linalg.norm(a)
            dirs[k, 6] = grip[k]
    # a node tied to two tools (a hinge, where both bars meet) keeps its first tie, made
    # full: two ties on one node fight (their targets agree only to the curves' sampling)
    # and each one's reaction work would be counted with the other's velocity
    _, first, cnt = np.unique(node, return_index=True, return_counts=True)
    keep = np.sort(first)
    multi = np.zeros(len(node), bool)
    multi[first[cnt > 1]] = True
    dirs[multi] = 0.0
    return dict(tie_node=node[keep], tie_tool=np.concatenate(tie["tool"]).astype(np.int64)[keep],
                tie_group=np.concatenate(tie["group"]).astype(np.int64)[keep], tie_dir=dirs[keep])


def _select(deck, name, spec, meshes, offsets, x_all, conn_all):
    from . import selectors as sel
    kp = ("sets", name, "select")
    kind = spec.get("kind", "nodes")
    part = spec.get("part")
    s = spec["select"]
    if part is not None:
        p = list(meshes).index(part)
        mesh = meshes[part]
        noff, eoff = offsets[p]
        x, conn = mesh.x, mesh.conn
    else:
        mesh, noff, eoff, x, conn = None, 0, 0, x_all, conn_all
    try:
        if "box" in s:
            lo, hi = np.asarray(s["box"]["min"], float), np.asarray(s["box"]["max"], float)
            idx = sel.nodes_in_box(x, lo, hi) if kind == "nodes" else sel.elements_in_box(x, conn, lo, hi)
        elif "plane" in s:
            pl = s["plane"]
            tol = pl.get("tol")
            if tol is None:
                tol = 1e-6 * float(np.ptp(x_all, axis=0).max() or 1.0)
            args = (np.asarray(pl["point"], float), np.asarray(pl["normal"], float), float(tol))
            idx = sel.nodes_on_plane(x, *args) if kind == "nodes" else sel.elements_on_plane(x, conn, *args)
        elif "edge" in s:
            idx = (sel.plate_edge_nodes(mesh, s["edge"]) if kind == "nodes"
                   else sel.plate_edge_elements(mesh, s["edge"]))
        elif "boundary" in s:
            idx = sel.boundary_nodes(conn) if kind == "nodes" else sel.boundary_elements(conn)
        elif "ids" in s:
            orig = mesh.original_node_ids if kind == "nodes" else mesh.original_cell_ids
            if orig is None:
                orig = np.arange(1, (len(x) if kind == "nodes" else len(conn)) + 1)
            idx = sel.by_ids(np.asarray(s["ids"], dtype=np.int64), orig,
                             what="node" if kind == "nodes" else "element")
        else:   # all
            idx = np.arange(len(x) if kind == "nodes" else len(conn), dtype=np.int64)
    except (sel.SelectionError, ValueError) as exc:
        raise deck.error(kp, str(exc)) from None
    return kind, np.asarray(idx, dtype=np.int64) + (noff if kind == "nodes" else eoff)


def _reject_double_constraints(deck, bc):
    """A DOF constrained by two boundary items, one of them a prescribed motion, has no
    single reaction: a deck error. A DOF fixed by several fix items (where two mirror planes
    meet) is fixed once, its reaction in the first item's group. Returns the mask (k,) of the
    constraint entries to keep."""
    if not bc["node"]:
        return np.zeros(0, bool)
    node = np.concatenate(bc["node"])
    dof = np.concatenate(bc["dof"])
    item = np.concatenate(bc["item"])
    fixed = np.concatenate(bc["type"]) == BC_FIXED
    key = node * 6 + dof
    order = np.argsort(key, kind="stable")
    dup = np.flatnonzero(np.diff(key[order]) == 0)
    both_fixed = fixed[order[dup]] & fixed[order[dup + 1]]
    keep = np.ones(len(node), bool)
    keep[order[dup[both_fixed] + 1]] = False
    dup = dup[~both_fixed]
    if len(dup):
        a, b = order[dup[0]], order[dup[0] + 1]
        dname = list(DOFS)[int(dof[a])]
        raise deck.error(("boundary", int(item[b])),
                         f"{dname} of node {int(node[a])} is already constrained by boundary item "
                         f"{int(item[a])} ({deck.where(('boundary', int(item[a])))}); a DOF may be "
                         f"constrained once (split the sets)")
    return keep


def assemble_model(deck, remove_penetrations=None) -> Model:
    """Assemble the flat-array Model from a validated Deck (units already converted). Runs
    no kernel: the one step of the build that needs the contact kernels, moving the nodes of
    pairs with ``initial: remove`` onto their masters, is ``remove_penetrations(model,
    contacts, rigid, reassemble)``, given by the caller (solver.setup.build_model gives
    solver.penetrations.remove_initial_penetrations); the fluid cells, the selective mass,
    the non-local shear and the fibre hinges are then built on the moved coordinates.

    Refused with a DeckError before anything is allocated when the memory estimate
    (model.memory) exceeds the machine or control.max_memory, and after the build when the
    initial stable step is NaN, zero or below control.dt_floor (check_initial_step)."""
    from .memory import check_deck_memory, out_of_memory
    from .mesh import MeshError
    check_deck_memory(deck)
    try:
        model = _build_model(deck, remove_penetrations)
    except MemoryError as exc:
        raise out_of_memory(deck, exc) from None
    except MeshError as exc:
        # a mesh that the generators made but the element set-up rejects (e.g. coordinates
        # so large that the elements' edges vanish in rounding)
        raise deck.error(("parts",), f"a mesh cannot be used: {exc}", at="key") from None
    check_initial_step(deck, model)
    return model


# a run of more than this many steps at the initial step is refused (control.dt_floor null)
MAX_STEPS = 1e10


def check_initial_step(deck, model: Model) -> None:
    """The step the run would start with (dt_fixed, else dt_scale x sqrt(1 + beta) x the
    smallest element step) must be finite, > 0 and >= control.dt_floor (default end_time /
    MAX_STEPS): else a DeckError naming the element and the values that gave its step."""
    control = deck.data["control"]
    end = float(control["end_time"])
    floor = control.get("dt_floor")
    floor_phrase = f"control.dt_floor = {float(floor):.3g}" if floor is not None else (
        f"end_time / {MAX_STEPS:.0e} = {end / MAX_STEPS:.3g} (control.dt_floor: null)")
    floor = float(floor) if floor is not None else end / MAX_STEPS
    dte = np.asarray(model.dt_elem0, float)
    if dte.size == 0:
        return
    scale = float(control.get("dt_scale", 0.9)) * float(np.sqrt(1.0 + model.sms_beta))
    bad = ~(np.isfinite(dte) & (dte > 0.0))
    e = int(np.flatnonzero(bad)[0]) if bad.any() else int(np.argmin(dte))
    dt = scale * float(dte[e])
    fixed = control.get("dt_fixed")
    if not bad.any():
        if fixed is not None and float(fixed) < floor:
            raise deck.error(("control", "dt_fixed"), f"the fixed time step {float(fixed):.3g} "
                             f"is below {floor_phrase}: the run would take more than "
                             f"{end / float(fixed):.3g} steps")
        if fixed is not None or dt >= floor:
            return
    part = model.part_names[int(model.epart[e])]
    mat = model.mat_names[int(model.emat[e])]
    eref = model.eref[e]
    xs = model.x0[model.conn[e]]
    lmax = float(np.max(np.linalg.norm(np.roll(xs, -1, axis=0) - xs, axis=1)))
    values = (f"density {float(model.mprops[model.emat[e], RHO]):.6g} (with mass scaling "
              f"{float(eref[REF_RHO]):.6g}), wave modulus "
              f"{float(model.mprops[model.emat[e], CWAVE]):.6g}, thickness "
              f"{float(eref[REF_T0]):.6g}, area {float(eref[REF_A0]):.6g}, longest edge "
              f"{lmax:.6g}")
    what = ("not a number" if np.isnan(dt) else "zero" if dt == 0.0 else
            f"{dt:.3g}, below {floor_phrase}")
    raise deck.error(("materials", mat) if bad.any() else ("parts", part),
                     f"the initial stable time step is {what}: element {e} of part {part} "
                     f"(material {mat}: {values})", at="key")


def _build_model(deck, remove_penetrations) -> Model:
    d = deck.data
    control = dict(d["control"])
    # curves of the deck (ids 0..k-1); materials may add their own after them
    curve_names = list(d["curves"])
    cid = {n: i for i, n in enumerate(curve_names)}
    ctx = PackContext({n: (c["x"], c["y"]) for n, c in d["curves"].items()})

    def curve_id(c):
        return -1 if c is None else cid[c]

    # materials: one props row per (material, section thickness) - bending given as
    # stiffness per unit width depends on the thickness
    rows, laws, row_names, nhist = [], [], [], 0
    row_of: dict[tuple, int] = {}

    def material_row(name, thickness, part):
        nonlocal nhist
        key = (name, thickness)
        if key not in row_of:
            card = d["materials"][name]
            law = get_law(card["type"])
            ctx.thickness = thickness
            try:
                rows.append(law.pack(card, ctx))
            except (ValueError, KeyError) as exc:
                raise deck.error(("materials", name), f"{exc} (used by part {part})") from None
            laws.append(law.law_id)
            row_names.append(name)
            nhist = max(nhist, law.nhist)
            row_of[key] = len(rows) - 1
        return row_of[key]

    # parts (rigid parts are tools: surfaces for contact, not shells)
    meshes, offsets = {}, []
    xs, conns, eparts, emats, thick, fibres, shear, nparts, phg = [], [], [], [], [], [], [], [], []
    tow_weak = []
    hinges = []
    noff = eoff = 0
    rigid = {}
    for name, spec in d["parts"].items():
        if spec.get("rigid"):
            rigid[name] = (_rigid_surface(deck, name, spec["rigid"]), spec["rigid"])
    part_names = [n for n, spec in d["parts"].items() if not spec.get("rigid")]
    for p, name in enumerate(part_names):
        spec = d["parts"][name]
        mesh = _mesh_for_part(deck, name, spec["mesh"])
        if mesh.conn.shape[0] == 0:
            raise deck.error(("parts", name, "mesh"), "the mesh has no shell elements")
        meshes[name] = mesh
        offsets.append((noff, eoff))
        ne = mesh.conn.shape[0]
        sec = spec["section"]
        xs.append(mesh.x)
        conns.append(mesh.conn + noff)
        eparts.append(np.full(ne, p))
        emats.append(np.full(ne, material_row(sec["material"], float(sec["thickness"]), name)))
        thick.append(np.full(ne, float(sec["thickness"])))
        shear.append(np.full(ne, float(sec.get("shear_factor", 5.0 / 6.0))))
        beta = np.radians(float(sec.get("fibre_angle", 0.0)))
        if sec.get("fibre_reference", "axis") == "mesh":
            fibres.append(_mesh_fibres(mesh, beta))
        else:
            ax, ay = ((mesh.plate.axis_x, mesh.plate.axis_y) if mesh.plate is not None
                      else (np.array([1.0, 0, 0]), np.array([0, 1.0, 0])))
            a = np.cos(beta) * np.asarray(ax) + np.sin(beta) * np.asarray(ay)
            fib = np.tile(a, (ne, 1))
            # where a curved mesh (a sphere) stands normal to the axis, take the axis 90 deg on
            from .mesh import element_normals
            nrm = element_normals(mesh.x, mesh.conn)
            normal_to = np.linalg.norm(np.cross(nrm, a), axis=1) < 1e-3
            fib[normal_to] = -np.sin(beta) * np.asarray(ax) + np.cos(beta) * np.asarray(ay)
            fibres.append(fib)
        tow_weak.append(_tow_weakness(deck, name, sec, mesh, fibres[-1],
                                      laws[emats[-1][0]]))
        if sec.get("fibre_bending") is not None:
            hinges.append(_fibre_hinges(deck, name, sec, mesh, fibres[-1], noff))
        nparts.append(np.full(mesh.x.shape[0], p))
        hg = spec.get("hourglass") or {}
        phg.append([HG_TYPES[hg.get("type", "stiffness")], hg.get("membrane", 0.05),
                    hg.get("bending", 0.05), hg.get("rotation", 0.05)])
        noff += mesh.x.shape[0]
        eoff += ne
    # the mesh files are read now: the memory estimate again, with the real counts, before
    # the shells are assembled
    from .memory import check_estimate, estimate_deck
    check_estimate(deck, estimate_deck(
        deck, counts={n: (m.n_nodes, m.n_elements) for n, m in meshes.items()},
        facets={n: 2 * m.n_elements for n, (m, _) in rigid.items()}))
    mprops = np.ascontiguousarray(np.array(rows))
    mlaw = np.array(laws, dtype=np.int64)
    cx, cy, coff = pack_curves(ctx.all_curves())
    x_all = np.concatenate(xs)
    conn_all = np.concatenate(conns)
    ms = control.get("mass_scaling") or {}
    sms = control.get("selective_mass_scaling") or {}
    sms_beta = float(sms.get("beta", 0.0))

    def reassemble(x):
        """Reference data of the shells on coordinates x (n,3) (also after moving nodes)."""
        try:
            return assemble_shells(x, conn_all, np.concatenate(eparts), np.concatenate(emats),
                                   mprops, mlaw, np.concatenate(thick), np.concatenate(fibres),
                                   np.concatenate(shear), len(part_names),
                                   float(ms.get("dt_min", 0.0)), float(control.get("dt_scale", 0.9)),
                                   sms_beta)
        except ValueError as exc:
            raise deck.error(("parts",), str(exc)) from None

    core = reassemble(x_all)
    n = x_all.shape[0]
    # sets
    sets = {name: _select(deck, name, spec, meshes, offsets, x_all, conn_all)
            for name, spec in d["sets"].items()}
    # constraints
    bc = {k: [] for k in ("node", "dof", "type", "curve", "scale", "group", "item")}
    tie = {k: [] for k in ("node", "tool", "group", "along", "grip")}
    mirror = np.zeros(n, np.int64)
    groups: list[str] = []
    for i_item, item in enumerate(d["boundary"]):
        sname = item["set"]
        if sname not in groups:
            groups.append(sname)
        g = groups.index(sname)
        nodes = sets[sname][1]
        if "tie" in item:
            tie["node"].append(nodes)
            tie["tool"].append(np.full(len(nodes), list(rigid).index(item["tie"]["tool"])))
            tie["group"].append(np.full(len(nodes), g))
            tie["along"].append(np.full(len(nodes), item["tie"].get("along") == "fibre"))
            tie["grip"].append(float(item["tie"].get("grip") or 0.0))
            continue
        if "fix" in item:
            fix = item["fix"]
            if fix in MIRRORS:
                mirror[nodes] |= 1 << MIRRORS.index(fix)
            dofs = FIX_GROUPS.get(fix, fix) if isinstance(fix, str) else fix
            entries = [(DOFS[dn], BC_FIXED, -1, 0.0) for dn in dofs]
        else:
            pr = item["prescribe"]
            typ = BC_VELOCITY if pr["type"] == "velocity" else BC_DISPLACEMENT
            entries = [(DOFS[pr["dof"]], typ, curve_id(pr.get("curve")), float(pr.get("scale", 1.0)))]
        for dof, typ, c, sc in entries:
            bc["node"].append(nodes)
            bc["dof"].append(np.full(len(nodes), dof))
            bc["type"].append(np.full(len(nodes), typ))
            bc["curve"].append(np.full(len(nodes), c))
            bc["scale"].append(np.full(len(nodes), sc))
            bc["group"].append(np.full(len(nodes), g))
            bc["item"].append(np.full(len(nodes), i_item))
    keep = _reject_double_constraints(deck, bc)

    def cat(key, dtype):
        return (np.ascontiguousarray(np.concatenate(bc[key])[keep].astype(dtype)) if bc[key]
                else np.zeros(0, dtype))

    # loads
    loads = d["loads"]
    grav = np.zeros(3)
    gcurve = -1
    if loads.get("gravity"):
        grav = np.asarray(loads["gravity"]["acceleration"], dtype=float)
        gcurve = curve_id(loads["gravity"].get("curve"))
    pr_elem, pr_val, pr_curve = [], [], []
    for item in loads.get("pressure") or []:
        idx = sets[item["set"]][1]
        pr_elem.append(idx)
        pr_val.append(np.full(len(idx), float(item["value"])))
        pr_curve.append(np.full(len(idx), curve_id(item.get("curve"))))
    pl_node, pl_val, pl_curve = [], [], []
    for item in loads.get("point") or []:
        idx = sets[item["set"]][1]
        val = np.concatenate([np.asarray(item.get("force", [0, 0, 0]), float),
                              np.asarray(item.get("moment", [0, 0, 0]), float)])
        pl_node.append(idx)
        pl_val.append(np.tile(val, (len(idx), 1)))
        pl_curve.append(np.full(len(idx), curve_id(item.get("curve"))))
    damp = list(loads.get("damping") or [])
    for name in part_names:
        spec = d["parts"][name]
        if spec.get("damping"):
            damp.append({**spec["damping"], "parts": [name]})
    node_part = np.concatenate(nparts)
    dq = np.zeros((n, len(damp)))
    dq_curve = np.zeros(len(damp), dtype=np.int64)
    dq_dof = np.array([DQ_DOFS[item.get("dofs") or "all"] for item in damp], dtype=np.int64)
    for j, item in enumerate(damp):
        parts = item.get("parts") or part_names
        mask = np.isin(node_part, [part_names.index(p) for p in parts])
        dq[mask, j] = float(item["q"])
        dq_curve[j] = curve_id(item.get("curve"))

    def cat1(lst, dtype, shape=(0,)):
        return np.ascontiguousarray(np.concatenate(lst).astype(dtype)) if lst else np.zeros(shape, dtype)

    contact = _contacts(deck, d, rigid, part_names, node_part, core["x0"], core["conn"],
                        core["eref"], curve_id)
    model = Model(
        **core, **contact, emat=np.concatenate(emats).astype(np.int64), epart=np.concatenate(eparts).astype(np.int64),
        node_part=node_part.astype(np.int64), mprops=mprops, mlaw=mlaw, nhist=nhist,
        phg=np.asarray(phg, dtype=float), cx=cx, cy=cy, coff=coff, grav=grav, grav_curve=gcurve,
        pr_elem=cat1(pr_elem, np.int64), pr_val=cat1(pr_val, float), pr_curve=cat1(pr_curve, np.int64),
        pl_node=cat1(pl_node, np.int64), pl_val=cat1(pl_val, float, (0, 6)),
        pl_curve=cat1(pl_curve, np.int64), dq=np.ascontiguousarray(dq), dq_dof=dq_dof, dq_curve=dq_curve,
        bc_node=cat("node", np.int64), bc_dof=cat("dof", np.int64), bc_type=cat("type", np.int64),
        bc_curve=cat("curve", np.int64), bc_scale=cat("scale", float), bc_group=cat("group", np.int64),
        part_names=part_names, mat_names=row_names, curve_names=curve_names, bc_group_names=groups,
        sets=sets, control=control, node_mirror=mirror,
        ms_dt=float(ms["dt_min"]) if ms.get("dynamic") else 0.0, **_ties(tie, core))
    # ply on ply: a symmetric pair of node-to-shell contacts; both passes act on the same
    # interface, so each carries half the tack strength (the bond then breaks at tack x area).
    # Self contact is one pass whose nodes lie on both sides of the fold: half the tack too.
    # A one-way pair (two_way: false) is the slave's pass alone, with the whole tack.
    epart_all = model.epart
    for c in d.get("contacts") or []:
        if c["master"] in rigid:
            continue
        two_way = c.get("two_way", True) and c["slave"] != c["master"]
        row = pair_row(c, curve_id, tack_share=0.5 if two_way or c["slave"] == c["master"]
                       else 1.0)
        a, b = part_names.index(c["slave"]), part_names.index(c["master"])
        for s_, m_ in ((a, b), (b, a)) if two_way else ((a, b),):
            add_shell_contact(model, np.flatnonzero(node_part == s_), np.flatnonzero(epart_all == m_),
                              row, name=f"{part_names[s_]}-{part_names[m_]}")
    remove = [i for i, c in enumerate(d.get("contacts") or []) if c.get("initial") == "remove"]
    if remove:
        if remove_penetrations is None:
            raise ValueError("a contact asks initial: remove; assemble_model needs "
                             "remove_penetrations (solver.setup.build_model gives it)")
        remove_penetrations(model, d["contacts"], rigid, reassemble)
    from .fluid_cells import fluid_cell_arrays
    for key, value in fluid_cell_arrays(deck, model, curve_id).items():
        setattr(model, key, value)
    if sms_beta > 0.0:
        _selective_mass(deck, model, sms)
    nonlocal_shear_fields(model)
    if any(w.any() for w in tow_weak):
        model.tow_weak = np.concatenate(tow_weak)
    if hinges:
        model.fb_node = np.ascontiguousarray(np.concatenate([h[0] for h in hinges]))
        model.fb_k = np.ascontiguousarray(np.concatenate([h[1] for h in hinges]))
        _check_hinge_step(deck, model, part_names)
    return model


def _check_hinge_step(deck, model: Model, part_names) -> None:
    """A fibre_bending rigidity whose hinges would limit the time step is a deck error: a
    hinge's stiffness on a node is at most 6 k / l0^2 (|grad phi|^2 <= 6 / l0^2) and a node is
    in at most three hinges, so omega^2 <= 18 k / (l0^2 m) and the hinges are stable for
    dt <= 2 / omega. Required: that bound at least twice the elements' initial step."""
    r = model.fb_node
    l0 = 0.5 * (np.linalg.norm(model.x0[r[:, 1]] - model.x0[r[:, 0]], axis=1)
                + np.linalg.norm(model.x0[r[:, 2]] - model.x0[r[:, 1]], axis=1))
    m = np.min(model.mass[r], axis=1)
    dt_h = 2.0 / np.sqrt(18.0 * model.fb_k / (l0 ** 2 * np.maximum(m, 1e-300)))
    worst = int(np.argmin(dt_h))
    if dt_h[worst] < 2.0 * float(np.min(model.dt_elem0)):
        name = part_names[int(model.node_part[r[worst, 1]])]
        raise deck.error(("parts", name, "section", "fibre_bending"),
                         f"fibre_bending is so stiff that its hinges would limit the time "
                         f"step ({dt_h[worst]:.3g} at node {int(r[worst, 1])}, the elements' "
                         f"{float(np.min(model.dt_elem0)):.3g}): lower it")


def _fibre_hinges(deck, name: str, sec: dict, mesh, fibre: np.ndarray, noff: int):
    """The fibre in-plane bending hinges of a part with section.fibre_bending
    (physics.fibre_bending.fibre_hinges), its node numbers offset by noff. A mesh whose node
    lines do not follow the fibres (fewer than half its nodes have a neighbour along the fibre
    on both sides) is a deck error."""
    from ..physics.fibre_bending import fibre_hinges
    rows, k = fibre_hinges(mesh.x, mesh.conn, fibre, float(sec["fibre_bending"]))
    if len(rows) < 0.5 * mesh.x.shape[0]:
        raise deck.error(("parts", name, "section", "fibre_bending"),
                         f"fibre_bending needs a ply meshed along its fibres: only "
                         f"{len(rows)} of its {mesh.x.shape[0]} nodes have element edges "
                         f"along the fibre (within 10 deg) on both sides")
    return rows + noff, k


def _tow_weakness(deck, name: str, sec: dict, mesh, fibre: np.ndarray, law_id: int) -> np.ndarray:
    """(e,) weakness 1 - s of a part's elements under section.tows (zeros without): an element
    is on a tow boundary when one of the lines eta = eta_P + k w (k integer) crosses it, eta the
    reference coordinate across the fibres (X . (n x a), n the element normal, a its fibre) and
    P = boundary_at; crossing means eta_min < eta_P + k w <= eta_max over its nodes, so a
    boundary on a node line belongs to one element row."""
    from ..physics.materials import LAWS
    from .mesh import element_normals
    ne = mesh.conn.shape[0]
    tows = sec.get("tows")
    if not tows:
        return np.zeros(ne)
    assert law_id == LAWS["afp_ud"].law_id        # the deck layer refuses tows on other laws
    w = float(tows["width"])
    s = float(tows.get("boundary_strength", 0.9))
    pt = np.asarray(tows.get("boundary_at", [0.0, 0.0, 0.0]), dtype=np.float64)
    b = np.cross(element_normals(mesh.x, mesh.conn), fibre)
    b /= np.linalg.norm(b, axis=1)[:, None]
    eta = np.einsum("eak,ek->ea", mesh.x[mesh.conn], b) - (b @ pt)[:, None]
    k_lo = np.floor(eta.min(axis=1) / w)
    k_hi = np.floor(eta.max(axis=1) / w)
    return np.where(k_hi > k_lo, 1.0 - s, 0.0)


def nonlocal_shear_fields(model: Model) -> Model:
    """The averaging weights of the elements whose afp_ud card has a shear.nonlocal_length
    (physics.nonlocal_shear; nothing for a model without one): neighbours in the same part,
    centres and areas of the reference configuration."""
    from ..physics.materials import LAWS
    from ..physics.materials.afp_ud import P_NLOC
    from ..physics.nonlocal_shear import neighbourhoods
    length = np.where(model.mlaw[model.emat] == LAWS["afp_ud"].law_id, model.mprops[model.emat, P_NLOC], 0.0)
    if not (length > 0.0).any():
        return model
    xc = model.x0[model.conn].mean(axis=1)
    model.nl_elem, model.nl_ptr, model.nl_idx, model.nl_w = neighbourhoods(
        xc, model.eref[:, 8], model.epart, length)
    return model


def _selective_mass(deck, model, sms: dict) -> None:
    """Model fields of control.selective_mass_scaling (physics.selective_mass); the deck layer
    refuses it with ties or fluid cells (deck.loader._check_feature_pairs)."""
    assert not len(model.tie_node) and not len(model.fc_par)
    selective_mass_fields(model, float(sms["beta"]), float(sms.get("tolerance", 1e-6)),
                          int(sms.get("max_iterations", 100)))


def selective_mass_fields(model: Model, beta: float, tol: float = 1e-6, maxit: int = 100) -> Model:
    """Switch selective mass scaling on for a Model whose shells were assembled with the same
    beta (assemble_shells(sms_beta=beta): the rotational inertia), after its constraints are
    set (they fix translations of the solve)."""
    from ..physics.selective_mass import fixed_translations, node_elements
    model.sms_beta = float(beta)
    model.sms_ptr, model.sms_elem = node_elements(model.conn, model.x0.shape[0])
    model.sms_tol = float(tol)
    model.sms_maxit = int(maxit)
    model.sms_fix = fixed_translations(model.x0.shape[0], model.bc_node, model.bc_dof, model.mass)
    return model


__all__ = ["assemble_model", "assemble_shells", "element_time_steps", "nonlocal_shear_fields",
           "selective_mass_fields",
           "DeckError"]


def shell_model(x0, conn, card: dict, thickness: float, *, fibre_dir=(1.0, 0.0, 0.0),
                shear_factor=5.0 / 6.0, hourglass=("stiffness", 0.05, 0.05, 0.05), dt_min=0.0,
                dt_scale=0.9, curves=(), sms_beta=0.0) -> Model:
    """A one-part, one-material Model without loads or constraints (tests, benchmarks).

    card: material card as in a deck ({type, density, ...}); curves: [(x, y), ...]
    (ids in the order given). Add loads and constraints by setting the Model's arrays.
    sms_beta > 0: the shells' rotational inertia for selective mass scaling; switch it on with
    selective_mass_fields once the constraints are set.
    """
    conn = np.ascontiguousarray(conn, dtype=np.int64)
    ne, n = conn.shape[0], np.asarray(x0).shape[0]
    law = get_law(card["type"])
    ctx = PackContext({f"c{i}": xy for i, xy in enumerate(curves)}, thickness)
    mprops = law.pack(card, ctx)[None, :]
    mlaw = np.array([law.law_id], dtype=np.int64)
    core = assemble_shells(x0, conn, np.zeros(ne, np.int64), np.zeros(ne, np.int64), mprops, mlaw,
                           np.full(ne, float(thickness)), np.tile(np.asarray(fibre_dir, float), (ne, 1)),
                           np.full(ne, shear_factor), 1, dt_min, dt_scale, sms_beta)
    cx, cy, coff = pack_curves(ctx.all_curves())
    zi, zf = np.zeros(0, np.int64), np.zeros(0)
    return nonlocal_shear_fields(Model(**core, emat=np.zeros(ne, np.int64), epart=np.zeros(ne, np.int64),
                 node_part=np.zeros(n, np.int64), mprops=mprops, mlaw=mlaw, nhist=law.nhist,
                 phg=np.array([[HG_TYPES[hourglass[0]], *hourglass[1:]]], float),
                 cx=cx, cy=cy, coff=coff, grav=np.zeros(3), grav_curve=-1,
                 pr_elem=zi, pr_val=zf, pr_curve=zi, pl_node=zi, pl_val=np.zeros((0, 6)),
                 pl_curve=zi, dq=np.zeros((n, 0)), dq_dof=zi, dq_curve=zi, bc_node=zi, bc_dof=zi, bc_type=zi,
                 bc_curve=zi, bc_scale=zf, bc_group=zi, part_names=["part"],
                 mat_names=["material"], curve_names=[f"c{i}" for i in range(len(curves))],
                 bc_group_names=[], sets={}, control={"dt_scale": dt_scale}))


def add_constraints(model: Model, nodes, dofs, kind="fixed", curve=-1, scale=0.0, group=None):
    """Append constraints on nodes x dofs (names as in DOFS) to a Model (tests, benchmarks)."""
    typ = {"fixed": BC_FIXED, "velocity": BC_VELOCITY, "displacement": BC_DISPLACEMENT}[kind]
    nodes = np.asarray(nodes, dtype=np.int64)
    if group is None:
        group = f"group{len(model.bc_group_names)}"
    if group not in model.bc_group_names:
        model.bc_group_names.append(group)
    g = model.bc_group_names.index(group)
    for dn in dofs:
        k = len(nodes)
        model.bc_node = np.concatenate([model.bc_node, nodes])
        model.bc_dof = np.concatenate([model.bc_dof, np.full(k, DOFS[dn], np.int64)])
        model.bc_type = np.concatenate([model.bc_type, np.full(k, typ, np.int64)])
        model.bc_curve = np.concatenate([model.bc_curve, np.full(k, curve, np.int64)])
        model.bc_scale = np.concatenate([model.bc_scale, np.full(k, float(scale))])
        model.bc_group = np.concatenate([model.bc_group, np.full(k, g, np.int64)])
    return model


def add_shell_contact(model: Model, slave_nodes, master_elems, fric, *, name="pair"):
    """Append one ordered shell-shell contact pair (slave nodes against master elements).

    fric: pair row and codes of physics.contact.pairs.friction_row (a PairRow), with the
    tack separation stress of this pass (0: no tack), rebond, self contact (slave part =
    master part).
    """
    from ..physics.shell_bt import REF_T0
    slave = np.asarray(slave_nodes, dtype=np.int64)
    elems = np.asarray(master_elems, dtype=np.int64)
    conn = model.conn
    half = np.zeros(model.n_nodes)
    np.maximum.at(half, conn.reshape(-1), np.repeat(0.5 * model.eref[:, REF_T0], 4))
    area = node_areas(conn, model.eref, model.n_nodes)
    tri = _triangles(conn[elems])
    owner = np.concatenate([elems, elems[conn[elems, 3] != conn[elems, 2]]])
    p = len(model.shell_pair_names)
    row = np.asarray(fric.fric, float)[None, :]
    code = np.asarray(fric.code, np.int64)[None, :]
    model.sp_fric = row if p == 0 else np.vstack([model.sp_fric, row])
    model.sp_code = code if p == 0 else np.vstack([model.sp_code, code])
    model.sh_node = np.concatenate([model.sh_node, slave])
    model.sh_half = np.concatenate([model.sh_half, half[slave]])
    model.sh_area = np.concatenate([model.sh_area, area[slave]])
    model.sh_pair = np.concatenate([model.sh_pair, np.full(len(slave), p, np.int64)])
    model.sh_tri = np.ascontiguousarray(np.concatenate([model.sh_tri, tri]))
    model.sh_fhalf = np.concatenate([model.sh_fhalf, 0.5 * model.eref[owner, REF_T0]])
    model.sh_fpair = np.concatenate([model.sh_fpair, np.full(len(tri), p, np.int64)])
    model.shell_pair_names.append(name)
    edges = np.linalg.norm(model.x0[conn] - np.roll(model.x0[conn], -1, axis=1), axis=2)
    hmax = float(model.sh_half.max() + model.sh_fhalf.max())
    model.shell_margin = max(hmax, 0.05 * float(edges.max()))
    model.shell_cell = float(edges.max()) + 4.0 * model.shell_margin
    model.shell_depth = max(2.0 * hmax, 0.5 * float(edges.max()))
    return model


def add_rigid_contact(model: Model, tool_x, tool_tri, slave_nodes, fric, *, half=None,
                      name="pair", tool="tool", margin=None, cell=None, depth=None):
    """Append a rigid tool (vertices tool_x (nm,3), triangles tool_tri (nf,3), fixed in
    space; set rig_curve / rig_rot / rig_rot_curve rows afterwards to move it) and one contact
    pair of slave_nodes against it (tests, benchmarks). fric: pair row and codes
    (friction_row); half: slave half thickness (default: half the largest thickness at each
    node)."""
    from ..physics.shell_bt import REF_T0
    tool_x = np.asarray(tool_x, float)
    tri = np.asarray(tool_tri, np.int64)
    slave = np.asarray(slave_nodes, np.int64)
    k = len(model.tool_names)
    p = len(model.pair_names)
    noff = len(model.rig_x0)
    if half is None:
        h = np.zeros(model.n_nodes)
        np.maximum.at(h, model.conn.reshape(-1), np.repeat(0.5 * model.eref[:, REF_T0], 4))
        half = h[slave]
    first = k == 0

    def grow(old, new):
        return np.ascontiguousarray(new if first else np.concatenate([old, new]))

    model.rig_x0 = np.ascontiguousarray(np.concatenate([model.rig_x0, tool_x]))
    model.rig_tri = np.ascontiguousarray(np.concatenate([model.rig_tri, tri + noff]))
    model.rig_ftool = np.concatenate([model.rig_ftool, np.full(len(tri), k, np.int64)])
    model.rig_vtool = np.concatenate([model.rig_vtool, np.full(len(tool_x), k, np.int64)])
    model.rig_curve = grow(model.rig_curve, np.full((1, 3), -1, np.int64))
    model.rig_scale = grow(model.rig_scale, np.zeros((1, 3)))
    model.rig_free = grow(model.rig_free, np.array([[0, 0, 0, -1]], np.int64))
    model.rig_free_load = grow(model.rig_free_load, np.zeros((1, 4)))
    model.rig_mass = grow(model.rig_mass, np.ones(1))
    model.rig_ref = grow(model.rig_ref, tool_x.mean(axis=0)[None, :])
    model.rig_rot = grow(model.rig_rot, np.array([[0.0, 0.0, 1.0, 0.0]]))
    model.rig_rot_curve = grow(model.rig_rot_curve, np.full(1, -1, np.int64))
    model.tool_names.append(tool)
    model.cs_node = np.concatenate([model.cs_node, slave])
    model.cs_half = np.concatenate([model.cs_half, np.broadcast_to(half, slave.shape)])
    model.cs_area = np.concatenate([model.cs_area,
                                    node_areas(model.conn, model.eref, model.n_nodes)[slave]])
    model.cs_pair = np.concatenate([model.cs_pair, np.full(len(slave), p, np.int64)])
    model.cp_tool = (np.array([k], np.int64) if p == 0
                     else np.concatenate([model.cp_tool, np.array([k], np.int64)]))
    row = np.asarray(fric.fric, float)[None, :]
    code = np.asarray(fric.code, np.int64)[None, :]
    model.cp_fric = row if p == 0 else np.vstack([model.cp_fric, row])
    model.cp_code = code if p == 0 else np.vstack([model.cp_code, code])
    model.pair_names.append(name)
    e = np.linalg.norm(model.rig_x0[model.rig_tri] - np.roll(model.rig_x0[model.rig_tri], -1, axis=1),
                       axis=2)
    hmax = float(model.cs_half.max())
    model.contact_margin = float(margin or max(2.0 * hmax, 0.05 * float(e.max())))
    model.contact_cell = float(cell or float(e.max()) + 4.0 * model.contact_margin)
    model.contact_depth = float(depth or max(4.0 * hmax, 0.5 * float(e.max())))
    return model
