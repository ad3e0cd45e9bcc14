"""The contact entries' state layout, the force loops' entry ranges and their race-free
reductions, and the far-entry skip; shared by tool and ply contact.

An entry is one slave node of one pair. Per-entry state: candidates (ns,KMAX) and their
number (ns,), the auxiliary row (ns,NAUX): gap, accumulated slip, ignored initial
penetration, normal (3), and the search travel up to which the entry is too far to touch
(AUX_SKIP: such entries are not evaluated, see skip_until; < 0: evaluate). Per-pair sums
(np,NACC): sum f_n, sum friction force (3), dissipation, moment (3; tool pairs).

The force loops run their entries in R ranges in parallel (R = cbuf.shape[0], the thread
count when the state was made, at most RMAX; the ranges take blocks of entries in turn,
range_entry); each range sums into its own buffers, so no two threads write one place and
the sums do not depend on the scheduling: cbuf (R,n,3) nodal forces, tacc (R,npair+1,NTACC)
pair sums (ACC_* and, for the tools, the force on the tool at NACC..NACC+2; the spare row
and the padding keep two ranges' rows off one cache line), tsc (R,NRED) scalars
(dissipation, released cohesive energy, speed, entries skipped as too far to touch).
"""

from numba import prange

from ..jit import kernel

# candidate facets kept per entry
KMAX = 24
AUX_GAP, AUX_SLIP, AUX_P0, AUX_N, AUX_SKIP = 0, 1, 2, 3, 6
NAUX = 7
ACC_FN, ACC_FT, ACC_DISS, ACC_M = 0, 1, 4, 5
NACC = 8
RED_DISS, RED_COH, RED_VMAX, RED_SKIP = 0, 1, 2, 3
NRED = 4
NTACC = 16
RMAX = 16
# fewer entries than this: one range, serially (a parallel launch costs more than it saves)
SERIAL_ENTRIES = 1024
# entries per block of a parallel force loop (range_entry)
ENTRY_BLOCK = 64


@kernel
def entry_ranges(nbuf, ns):
    """Ranges of a force loop over ns entries with nbuf buffers: nbuf, or 1 (serial) below
    SERIAL_ENTRIES entries."""
    return 1 if ns < SERIAL_ENTRIES else nbuf


@kernel
def range_entry(i, t, nr):
    """The i-th entry (i = 0, 1, ..) of range t of nr: the ranges take the blocks of
    ENTRY_BLOCK entries in turn (range t the blocks t, t + nr, ..), so that each holds a
    share of every pair (contiguous ranges would split the pairs in their order: one thread
    would take the top ply against the punch, mostly clear of it, and the other the bottom
    ply lying on the die). The caller stops at the first entry >= ns; with nr = 1 the entry
    is i."""
    return (t + (i // ENTRY_BLOCK) * nr) * ENTRY_BLOCK + i % ENTRY_BLOCK


@kernel
def clear_reductions(tacc, tsc, nr, npair):
    """Zero the per-range pair sums and scalars of nr ranges (npair pairs)."""
    for t in range(nr):
        for p in range(npair):
            for q in range(tacc.shape[2]):
                tacc[t, p, q] = 0.0
        for q in range(tsc.shape[1]):
            tsc[t, q] = 0.0


@kernel(parallel=True)
def add_node_buffers(touch, cbuf, nr, fext):
    """fext[n, :3] += the forces of ranges 0..nr-1 in cbuf[t, n] for every node n in touch
    (the nodes that can take a force), in range order; the buffers are zeroed again."""
    if nr == 1 or touch.shape[0] < SERIAL_ENTRIES:
        for i in range(touch.shape[0]):
            _add_node_buffer(touch[i], cbuf, nr, fext)
    else:
        for i in prange(touch.shape[0]):
            _add_node_buffer(touch[i], cbuf, nr, fext)


@kernel
def _add_node_buffer(n, cbuf, nr, fext):
    """fext[n, :3] += cbuf[0..nr-1, n]; the buffers of n zeroed."""
    for t in range(nr):
        for d in range(3):
            fext[n, d] += cbuf[t, n, d]
            cbuf[t, n, d] = 0.0


@kernel
def sum_pair_sums(tacc, nr, acc):
    """acc (np,NACC): the pair sums of this evaluation (f_n, friction, moment: the ranges'
    tacc[t, p, :NACC] in range order) added to what accumulates over the run (dissipation)."""
    for p in range(acc.shape[0]):
        acc[p, ACC_FN] = 0.0
        for d in range(3):
            acc[p, ACC_FT + d] = 0.0
            acc[p, ACC_M + d] = 0.0
        for t in range(nr):
            for q in range(NACC):
                acc[p, q] += tacc[t, p, q]


@kernel
def sum_range_scalars(tsc, nr):
    """The ranges' scalars: (dissipation, released cohesive energy, largest speed, entries
    skipped)."""
    diss = 0.0
    coh = 0.0
    vmax = 0.0
    nskip = 0.0
    for t in range(nr):
        diss += tsc[t, RED_DISS]
        coh += tsc[t, RED_COH]
        vmax = max(vmax, tsc[t, RED_VMAX])
        nskip += tsc[t, RED_SKIP]
    return diss, coh, vmax, nskip


@kernel
def skip_until(travel, dmin, hsum):
    """The search travel up to which an entry whose nearest candidate lies dmin away cannot
    touch (touching needs a distance below hsum, 1 + 1e-6 for rounding): half of the clearance
    on top of the travel now (-1: evaluate it next step).

    Far entries: the search travel bounds the motion of a slave node relative to anything
    it can touch since the last search (tools that only translate; a rotating tool's entries
    are evaluated in every step), and the distance to a candidate is 1-Lipschitz in those
    positions, so an entry dmin away cannot touch until the travel has grown by dmin - hsum;
    waiting for half of it leaves the step's motion a margin. The forces are those of
    evaluating every entry in every step; only such an entry's gap (AUX_GAP, the frames'
    contact gap) is the one of its last evaluation. The search resets it."""
    clear = dmin - hsum * (1.0 + 1e-6)
    if clear > 0.0:
        return travel + 0.5 * clear
    return -1.0
