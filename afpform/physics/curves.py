"""Load curves packed into flat arrays so kernels can evaluate any curve by id.

Packing: cx, cy (m,) float64 hold all curves' points back to back; coff (k+1,)
int64 offsets: curve i occupies cx[coff[i]:coff[i+1]]. Linear between points,
constant beyond the ends. Curve id -1 means "no curve": the value is 1.
"""

import numpy as np

from .jit import kernel


def pack_curves(curves: list[tuple[np.ndarray, np.ndarray]]):
    """Pack [(x, y), ...] into (cx, cy, coff)."""
    coff = np.zeros(len(curves) + 1, dtype=np.int64)
    for i, (x, _) in enumerate(curves):
        coff[i + 1] = coff[i] + len(x)
    cx = np.zeros(max(coff[-1], 1), dtype=np.float64)
    cy = np.zeros(max(coff[-1], 1), dtype=np.float64)
    for i, (x, y) in enumerate(curves):
        cx[coff[i]:coff[i + 1]] = x
        cy[coff[i]:coff[i + 1]] = y
    return cx, cy, coff


@kernel
def curve_value(cx, cy, coff, cid, t):
    """y(t) of curve cid (linear interpolation, constant extrapolation); 1.0 if cid < 0."""
    if cid < 0:
        return 1.0
    lo = coff[cid]
    hi = coff[cid + 1] - 1
    if t <= cx[lo]:
        return cy[lo]
    if t >= cx[hi]:
        return cy[hi]
    # binary search for the interval cx[i] <= t < cx[i+1]
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if cx[mid] <= t:
            lo = mid
        else:
            hi = mid
    w = (t - cx[lo]) / (cx[hi] - cx[lo])
    return cy[lo] + w * (cy[hi] - cy[lo])


@kernel
def curve_slope(cx, cy, coff, cid, t):
    """dy/dt of curve cid at t (right-sided at points; 0 outside the range and for cid < 0)."""
    if cid < 0:
        return 0.0
    lo = coff[cid]
    hi = coff[cid + 1] - 1
    if hi == lo or t < cx[lo] or t >= cx[hi]:
        return 0.0
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if cx[mid] <= t:
            lo = mid
        else:
            hi = mid
    return (cy[hi] - cy[lo]) / (cx[hi] - cx[lo])
