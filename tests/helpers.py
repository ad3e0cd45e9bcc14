"""Small canonical models shared by the tests (built without decks)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np

from afpform.model.build import add_constraints, shell_model
from afpform.model.mesh import plate_mesh

#: tests/ and the repository root; the data folders of the tests beside this file
TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent
BAD_DECKS_DIR = TESTS / "bad_decks"
CLI_DECKS_DIR = TESTS / "cli_decks"
DECK_FIXTURES = TESTS / "deck_fixtures"
REFERENCE_DIR = TESTS / "reference"
DECKS = ROOT / "decks"

STEEL = {"type": "elastic", "density": 7.85e-6, "E": 210.0, "nu": 0.3}


def distorted_patch(seed: int = 0, n: int = 4, size: float = 10.0, amp: float = 0.18):
    """An n x n plate whose interior nodes are moved randomly (by amp * h): (x (k,3), conn (e,4))."""
    m = plate_mesh((size, size), elements=(n, n))
    x = m.x.copy()
    h = size / n
    rng = np.random.default_rng(seed)
    inner = (x[:, 0] > 1e-9) & (x[:, 0] < size - 1e-9) & (x[:, 1] > 1e-9) & (x[:, 1] < size - 1e-9)
    x[inner, :2] += rng.uniform(-amp * h, amp * h, size=(inner.sum(), 2))
    return x, m.conn.copy()


def strip(length, width, nx, ny, card, thickness, **kw):
    """Cantilever strip along x clamped at x = 0: (model, mesh, root nodes, tip nodes)."""
    m = plate_mesh((length, width), elements=(nx, ny))
    model = shell_model(m.x, m.conn, card, thickness, **kw)
    root = np.flatnonzero(np.isclose(m.x[:, 0], 0.0))
    tip = np.flatnonzero(np.isclose(m.x[:, 0], length))
    add_constraints(model, root, ["ux", "uy", "uz", "rx", "ry", "rz"], group="root")
    return model, m, root, tip


def set_damping(model, q, curve=-1, dofs=0):
    """One mass-proportional damping item of rate q on every node (dofs: physics.loads.DQ_*)."""
    model.dq = np.full((model.n_nodes, 1), float(q))
    model.dq_curve = np.array([curve], dtype=np.int64)
    model.dq_dof = np.array([dofs], dtype=np.int64)


def set_point_loads(model, nodes, values, curve=-1):
    nodes = np.asarray(nodes, dtype=np.int64)
    model.pl_node = nodes
    model.pl_val = np.tile(np.asarray(values, float), (len(nodes), 1))
    model.pl_curve = np.full(len(nodes), curve, dtype=np.int64)


def diamond_strip(m: int, n: int, h: float):
    """Strip [0, 2 m h] x [0, 2 n h] meshed with element edges at +-45 degrees to its length.

    Nodes on the lattice (i h, j h) with i + j even; interior cells are diamonds
    centred at i + j odd, cut in half (triangles) along the four sides.
    Returns (x (k,3), conn (e,4)) with triangles as degenerate quads.
    """
    ids = {}
    pts = []
    for j in range(2 * n + 1):
        for i in range(2 * m + 1):
            if (i + j) % 2 == 0:
                ids[i, j] = len(pts)
                pts.append((i * h, j * h, 0.0))
    cells = []
    for j in range(2 * n + 1):
        for i in range(2 * m + 1):
            if (i + j) % 2 == 0:
                continue
            ring = [(i, j - 1), (i + 1, j), (i, j + 1), (i - 1, j)]   # counter-clockwise
            inside = [p for p in ring if p in ids]
            if len(inside) == 4:
                cells.append([ids[p] for p in ring])
            elif len(inside) == 3:
                tri = [ids[p] for p in inside]
                cells.append(tri + [tri[-1]])
    return np.array(pts, float), np.array(cells, dtype=np.int64)


def run_deck(deck: Path, out: Path, threads: int = 1) -> Path:
    """afpform run deck --out out in a subprocess (as a user would); asserts it exits 0."""
    res = subprocess.run([sys.executable, "-m", "afpform.cli", "run", str(deck), "--out",
                          str(out), "--no-progress", "--threads", str(threads)],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
    return out


# ================================================================ deck texts and loaders
# The deck fragments several test files build their decks from (tests/conftest.py hands the
# common ones out as fixtures). A fragment is whole YAML lines, so a deck built from them
# keeps the line numbers its error-mark checks expect.

#: structural steel in mm, ms, kg (GPa, kg/mm^3)
STEEL_CARD = "steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}"
#: a soft elastic stand-in for a ply
UD_CARD = "ud: {type: elastic, density: 1.5e-6, E: 10.0, nu: 0.3}"


def partial_bundle(kind, **given):
    """A kernel bundle (physics.bundles) with the given fields, the others empty float arrays:
    for a kernel under test that reads only the given ones."""
    return kind(**{f: given.get(f, np.zeros(0)) for f in kind._fields})


def materials_yaml(*cards: str) -> str:
    """A `materials:` block of one-line cards (STEEL_CARD, ...) and multi-line ones (afp_ply)."""
    body = "".join(c if c.endswith("\n") else f"  {c}\n" for c in cards)
    return "materials:\n" + body


#: `afpform: 1` and the steel card: the head of the steel decks
STEEL_HEAD = "afpform: 1\n" + materials_yaml(STEEL_CARD)
#: `afpform: 1` and the soft elastic ply card
UD_HEAD = "afpform: 1\n" + materials_yaml(UD_CARD)


def afp_ply(name: str = "ply", law: str = "afp_ud", E1="2.5",
            transverse: str = "{curve: {x: [0, 0.1], y: [0, 3.8e-5]}}",
            shear: str = "{bilinear: {G: 1.0e-4, G_lock: 1.0e-3, gamma_lock: 40}}",
            bending: str = "{E1: 1.727, E2: 7.19e-4}") -> str:
    """An afp_ud card as indented YAML lines under `materials:` (seven lines: name, type,
    density, fibre, transverse, shear, bending; shear may be a block, "\n" and its lines
    indented by six); the defaults are the soft ply of the
    kernel tests (E1 2.5 GPa, a transverse ramp to 38 kPa, bilinear shear)."""
    sep = "" if shear.startswith("\n") else " "        # a block on the lines below
    return (f"  {name}:\n    type: {law}\n    density: 1.193e-6\n    fibre: {{E1: {E1}}}\n"
            f"    transverse: {transverse}\n    shear:{sep}{shear}\n    bending: {bending}\n")


def plate_part(name: str, size, elements, material: str, thickness, extra: str = "") -> str:
    """A part meshed as a plate (two lines under `parts:`, plus extra's lines)."""
    s = ", ".join(str(v) for v in size)
    e = ", ".join(str(v) for v in elements)
    return (f"  {name}:\n    mesh: {{plate: {{size: [{s}], elements: [{e}]}}}}\n"
            f"    section: {{material: {material}, thickness: {thickness}}}\n" + extra)


#: the steel plate deck of the deck-layer tests: 100 x 10 mm, 20 x 2 shells, 1 mm, 10 ms
STEEL_PLATE_DECK = (STEEL_HEAD + "parts:\n" + plate_part("plate", (100, 10), (20, 2), "steel", 1.0)
                    + "control: {end_time: 10}\n")


def write_text(tmp_path: Path, text: str, name: str = "deck.yaml") -> Path:
    """text written to tmp_path/name (folders made); its path."""
    p = tmp_path / name
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(text)
    return p


def load_text(tmp_path: Path, text: str, overrides=(), name: str = "deck.yaml"):
    """The Deck of text written to tmp_path/name, with --set overrides."""
    from afpform.deck import load_deck
    return load_deck(write_text(tmp_path, text, name), overrides)


def build_text(tmp_path: Path, text: str, overrides=(), name: str = "deck.yaml"):
    """The Model built from the deck text (load_text, then build_model)."""
    from afpform.solver.setup import build_model
    return build_model(load_text(tmp_path, text, overrides, name))


# ================================================================ a small laminate model
#: the elastic stand-in of a ply in ply_stack (E as the fibre modulus), its thickness
PLY_STACK_CARD = {"type": "elastic", "density": 1.193e-6, "E": 20.0, "nu": 0.3}
PLY_T = 0.23


def ply_stack(n_plies, size=6.0, ne=6, gap=0.0, curves=(), beside=None, shape=None):
    """The small laminate model several files form: n plies of size x size (ne x ne
    shells) stacked along z, mid-surfaces PLY_T + gap apart; beside=g puts them side by side
    in one plane instead, their edges g apart along x; shape(x, k) -> x maps ply k's flat
    node positions (n,3) to its reference shape. Returns (model, nodes per ply, elements
    per ply)."""
    from afpform.model.build import assemble_shells
    from afpform.model.model import Model
    from afpform.physics.curves import pack_curves
    from afpform.physics.materials import PackContext, get_law
    xs, conns, part = [], [], []
    off = 0
    for k in range(n_plies):
        origin = (0.0, 0.0, k * (PLY_T + gap)) if beside is None else (k * (size + beside), 0.0, 0.0)
        m = plate_mesh((size, size), elements=(ne, ne), origin=origin)
        xs.append(m.x if shape is None else shape(m.x.copy(), k))
        conns.append(m.conn + off)
        part.append(np.full(len(m.conn), k))
        off += len(m.x)
    x = np.concatenate(xs)
    conn = np.concatenate(conns)
    epart = np.concatenate(part)
    law = get_law("elastic")
    ctx = PackContext({f"c{i}": c for i, c in enumerate(curves)}, PLY_T)
    mprops = law.pack(PLY_STACK_CARD, ctx)[None, :]
    ne_all = len(conn)
    core = assemble_shells(x, conn, epart, np.zeros(ne_all, np.int64), mprops, np.zeros(1, np.int64),
                           np.full(ne_all, PLY_T), np.tile([1.0, 0, 0], (ne_all, 1)),
                           np.full(ne_all, 5 / 6), n_plies)
    cx, cy, coff = pack_curves(ctx.all_curves())
    zi, zf = np.zeros(0, np.int64), np.zeros(0)
    npn = len(xs[0])
    model = Model(**core, emat=np.zeros(ne_all, np.int64), epart=epart,
                  node_part=np.repeat(np.arange(n_plies), npn), mprops=mprops,
                  mlaw=np.zeros(1, np.int64), nhist=0,
                  phg=np.tile([0.0, 0.05, 0.05, 0.05], (n_plies, 1)), cx=cx, cy=cy, coff=coff,
                  grav=np.zeros(3), grav_curve=-1, pr_elem=zi, pr_val=zf, pr_curve=zi, pl_node=zi,
                  pl_val=np.zeros((0, 6)), pl_curve=zi, dq=np.zeros((len(x), 0)), dq_dof=zi,
                  dq_curve=zi,
                  bc_node=zi, bc_dof=zi, bc_type=zi, bc_curve=zi, bc_scale=zf, bc_group=zi,
                  part_names=[f"ply{k}" for k in range(n_plies)], mat_names=["m"],
                  curve_names=[f"c{i}" for i in range(len(curves))], bc_group_names=[], sets={},
                  control={"dt_scale": 0.9})
    nodes = [np.arange(k * npn, (k + 1) * npn) for k in range(n_plies)]
    elems = [np.flatnonzero(epart == k) for k in range(n_plies)]
    return model, nodes, elems
