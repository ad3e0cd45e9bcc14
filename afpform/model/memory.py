"""Memory estimate of a model, checked before the build allocates (docs/deck-format.md,
"Limits").

``check_deck_memory(deck)`` counts what a validated deck asks for (nodes and shells of the
generated meshes, tool facets, contact entries, history rows and output times) and raises a
DeckError, located at the largest item, when the estimate exceeds the machine's memory or
``control.max_memory``. It runs on the deck alone (plain Python numbers, no arrays), so a
deck that asks for 10^10 shells is refused in milliseconds. Mesh files are counted once read
(``check_counts``), before the shells are assembled.

The byte counts per item are upper estimates of the arrays of the Model and its State
(solver.state.init_state) together with the build's temporaries and the run's output buffers,
measured on the shipped decks (about 1 kB per shell of an elastic plate at the peak of the
build, State included); the estimate aims at the order of magnitude, not at the byte.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

from ..errors import DeckError

GIB = float(2 ** 30)

# bytes per item (float64 = 8 B); see the module docstring
NODE_BYTES = 768            # coordinates, velocities, forces, masses: ~45 values, doubled
SHELL_BYTES = 1536          # reference data, stresses, element forces fe (4 x 6): ~90 values,
                            # doubled for the build's temporaries and the frames' cell data
HIST_BYTES = 16             # per material history value of a shell (state + frame copy)
CONTACT_BYTES = 8 * (24 + 7 + 16)   # per slave node entry: candidates (KMAX), aux (NAUX), forces
CONTACT_NODE_BYTES = 8 * 3 * 16     # per node with contact: the per-thread force buffers (RMAX)
FACET_BYTES = 256           # per rigid tool triangle: vertices, normals, search grid
TIME_BYTES = 8              # per output time (histories, frames, restarts)
HISTORY_BUFFER = 64 << 20   # output.hdf5._MAX_BUFFER_BYTES: rows buffered before a flush
MIN_BUFFER_ROWS = 16        # ... but at least this many rows (output.hdf5)
NODE_FIELD_WIDTH = {"displacement": 3, "velocity": 3, "position": 3, "force": 3, "draw_in": 1}
ELEMENT_ROW_VALUES = 24     # values per element of all element history fields together
BASE_ROW_VALUES = 64        # values of a history row without node or element sets (energies)


@dataclass
class Estimate:
    """Bytes by item: (key path, what, bytes). total: their sum."""

    items: list = field(default_factory=list)

    def add(self, keypath: tuple, what: str, nbytes: float) -> None:
        if nbytes > 0:
            self.items.append((tuple(keypath), what, float(nbytes)))

    @property
    def total(self) -> float:
        return float(sum(b for _, _, b in self.items))

    def largest(self):
        return max(self.items, key=lambda it: it[2]) if self.items else ((), "", 0.0)


def machine_memory() -> float:
    """Bytes of memory of this machine: the physical memory, or the cgroup's limit when a
    container sets a lower one."""
    try:
        total = float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        total = math.inf
    for path in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            with open(path) as f:
                text = f.read().strip()
        except OSError:
            continue
        if text.isdigit() and 0 < int(text) < total:
            total = float(int(text))
    return total


def format_gib(nbytes: float) -> str:
    """'12 MiB' (below 0.1 GiB), '3.4 GiB', '298,023 GiB'."""
    g = nbytes / GIB
    if not math.isfinite(g):
        return "more than 1e300 GiB"
    if g < 0.1:
        return f"{nbytes / 2 ** 20:.2g} MiB"
    if g >= 100:
        return f"{g:,.0f} GiB" if g < 1e15 else f"{g:.3g} GiB"
    return f"{g:.2g} GiB" if g < 1 else f"{g:.3g} GiB"


# ---------------------------------------------------------------------------- counting

def _float(v) -> float:
    """float(v), inf for an integer beyond the float range (a YAML integer of 400 digits)."""
    try:
        return float(v)
    except OverflowError:
        return math.inf


def _floor(r: float) -> float:
    """max(1, floor(r)) of a float that may be infinite (counts overflow to inf, not to an
    OverflowError: the estimate then refuses them)."""
    return max(1.0, float(math.floor(r))) if math.isfinite(r) else math.inf


def _plate_counts(p: dict) -> tuple[float, float]:
    """(nodes, shells) of a plate mesh spec (mesh.plate_mesh's rule), as floats."""
    if p.get("elements"):
        nx, ny = (_float(v) for v in p["elements"])
    else:
        h = float(p["element_size"])
        nx, ny = (_floor(float(s) / h + 0.5) for s in p["size"])
    return (nx + 1.0) * (ny + 1.0), nx * ny


def _mesh_counts(spec: dict) -> tuple[float, float] | None:
    """(nodes, shells) of a deformable part's mesh spec; None for a mesh file (counted
    when read)."""
    if "plate" in spec:
        return _plate_counts(spec["plate"])
    if "sphere" in spec:
        n = _float(spec["sphere"]["divisions"])
        return 6.0 * n * n + 2.0, 6.0 * n * n
    return None


def _mesh_keypath(name: str, spec: dict) -> tuple:
    """The key that sets a mesh's size (where a refusal points)."""
    kp = ("parts", name, "mesh")
    if "plate" in spec:
        return kp + ("plate", "elements" if spec["plate"].get("elements") else "element_size")
    if "sphere" in spec:
        return kp + ("sphere", "divisions")
    return kp + ("file",)


def _tool_facets(surface: dict) -> float | None:
    """Triangles of a generated rigid surface, from its element size h and its largest
    length: 8 (L / h)^2 (a hemisphere or die of radius L meshed at h has about 2 pi (L/h)^2
    quads); None for a mesh file."""
    kind, params = next(iter(surface.items()))
    if kind == "file" or not isinstance(params, dict):
        return None
    h = params.get("h")
    if not isinstance(h, (int, float)) or not h > 0:
        return 0.0
    lengths = [0.0]
    for k, v in params.items():
        if k in ("h", "origin", "centre", "normal", "axis") or isinstance(v, bool):
            continue
        for x in (v if isinstance(v, list) else [v]):
            if isinstance(x, (int, float)) and not isinstance(x, bool) and "angle" not in k:
                lengths.append(abs(_float(x)))
    r = max(lengths) / float(h)
    return 8.0 * r * r


def _set_size(s: dict, parts: dict, per_part: dict, everything: float) -> float:
    """Members of a set before the build: exact for ids, the nodes along a plate's edge for
    edge; the whole part (or model) for the selectors whose count needs the mesh."""
    sel = s.get("select") or {}
    part = s.get("part")
    if sel.get("ids"):
        return float(len(sel["ids"]))
    if sel.get("edge") and part in parts and "plate" in (parts[part].get("mesh") or {}):
        p = parts[part]["mesh"]["plate"]
        if p.get("elements"):
            nx, ny = (_float(v) for v in p["elements"])
        else:
            nx, ny = (_floor(float(x) / float(p["element_size"]) + 0.5) for x in p["size"])
        return (ny if sel["edge"] in ("xmin", "xmax") else nx) + 1.0
    return per_part.get(part, everything)


def _output_items(est: Estimate, d: dict, part_nodes: dict, part_shells: dict) -> None:
    """History row buffers and output time lists."""
    end = float(d["control"]["end_time"])
    out = d["output"]
    for key, every in (("histories", out["histories"].get("every")),
                       ("frames", out["frames"].get("every")),
                       ("restart", (out.get("restart") or {}).get("every"))):
        if isinstance(every, (int, float)) and every > 0:
            est.add(("output", key, "every"), f"{end / every + 2:.3g} {key} output times",
                    TIME_BYTES * (end / every + 2.0))
    sets = d.get("sets") or {}
    all_nodes = sum(part_nodes.values())
    all_shells = sum(part_shells.values())
    row = 8.0 * BASE_ROW_VALUES
    for kind in ("nodes", "elements"):
        for h in out["histories"].get(kind) or []:
            s = sets.get(h.get("set")) or {}
            n = _set_size(s, d["parts"], part_nodes if kind == "nodes" else part_shells,
                          all_nodes if kind == "nodes" else all_shells)
            if kind == "nodes":
                width = sum(NODE_FIELD_WIDTH.get(f, 3) for f in h.get("fields") or ())
            else:
                width = ELEMENT_ROW_VALUES
            row += 8.0 * n * width
    every = out["histories"].get("every")
    nrows = end / every + 2.0 if isinstance(every, (int, float)) and every > 0 else 2.0
    # output.hdf5: the rows are flushed by 64 MiB at most, and at least 16 rows are kept in
    # memory; the buffers double as they grow (a copy)
    rows = min(max(MIN_BUFFER_ROWS, nrows), max(MIN_BUFFER_ROWS, HISTORY_BUFFER / row))
    est.add(("output", "histories"), "history row buffers", 2.0 * rows * row)


def estimate_deck(deck, counts: dict | None = None, facets: dict | None = None) -> Estimate:
    """Estimate of a validated deck. counts: {part: (nodes, shells)} of meshes already made
    (mesh files); facets: {rigid part: triangles} likewise. Parts of unknown size (mesh
    files not read yet) count zero."""
    d = deck.data
    counts = counts or {}
    facets = facets or {}
    est = Estimate()
    nhist = {}
    for name, m in (d.get("materials") or {}).items():
        nhist[name] = 16 if m.get("type") == "afp_ud" else 0
    part_nodes, part_shells = {}, {}
    for name, spec in d["parts"].items():
        if "rigid" in spec:
            nf = facets.get(name)
            if nf is None:
                nf = _tool_facets(spec["rigid"]["surface"]) or 0.0
            kind = next(iter(spec["rigid"]["surface"]))
            at = ("parts", name, "rigid", "surface", kind)
            if kind != "file" and "h" in spec["rigid"]["surface"][kind]:
                at += ("h",)
            est.add(at, f"{nf:.3g} tool facets of part {name}", FACET_BYTES * nf)
            continue
        c = counts.get(name) or _mesh_counts(spec["mesh"]) or (0.0, 0.0)
        nn, ne = float(c[0]), float(c[1])
        part_nodes[name], part_shells[name] = nn, ne
        hist = nhist.get(spec["section"].get("material"), 0)
        est.add(_mesh_keypath(name, spec["mesh"]),
                f"{ne:.3g} shells, {nn:.3g} nodes of part {name}",
                NODE_BYTES * nn + (SHELL_BYTES + HIST_BYTES * hist) * ne)
    contact_nodes = 0.0
    for i, c in enumerate(d.get("contacts") or []):
        slave, master = c.get("slave"), c.get("master")
        n = part_nodes.get(slave, 0.0)
        if master in part_nodes and c.get("two_way", True) and master != slave:
            n += part_nodes[master]
        contact_nodes += n
        est.add(("contacts", i), f"{n:.3g} contact entries of contacts[{i}]",
                CONTACT_BYTES * n)
    if contact_nodes:
        est.add(("contacts",), "contact force buffers",
                CONTACT_NODE_BYTES * min(contact_nodes, sum(part_nodes.values())))
    _output_items(est, d, part_nodes, part_shells)
    return est


def memory_limit(deck) -> tuple[float, str]:
    """(bytes, phrase) of the limit: control.max_memory (GiB) or the machine's memory."""
    mm = deck.data["control"].get("max_memory")
    machine = machine_memory()
    if mm is not None:
        lim = float(mm) * GIB
        return lim, f"control.max_memory is {format_gib(lim)}"
    return machine, f"this machine has {format_gib(machine)}"


def check_estimate(deck, est: Estimate) -> None:
    """DeckError when est exceeds the limit (memory_limit), at the largest item."""
    limit, phrase = memory_limit(deck)
    total = est.total
    if not total > limit:
        return
    kp, what, _ = est.largest()
    hint = ("" if deck.data["control"].get("max_memory") is not None
            else "; a coarser mesh, fewer outputs, or control.max_memory")
    need = format_gib(total)
    need = need if need.startswith("more") else "about " + need
    raise deck.error(kp, f"the model would need {need} of memory (largest "
                     f"item: {what}), {phrase}{hint}", at="key")


def check_deck_memory(deck) -> Estimate:
    """Estimate a validated deck and refuse it (DeckError) when it does not fit."""
    est = estimate_deck(deck)
    check_estimate(deck, est)
    return est


def out_of_memory(deck, exc: MemoryError) -> DeckError:
    """The DeckError for a MemoryError of the build that the estimate did not foresee."""
    est = estimate_deck(deck)
    _, phrase = memory_limit(deck)
    detail = str(exc) or "no detail"
    return deck.error(("parts",), f"out of memory while building the model ({detail}; "
                      f"estimate about {format_gib(est.total)}, {phrase})", at="key")
