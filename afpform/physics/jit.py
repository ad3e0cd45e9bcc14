"""The one jit decorator every kernel uses (options in one place).

cache=True: compiled machine code is stored next to the module, so only the
first run after an install pays the compile time. fastmath is limited to
contraction (FMA) and reciprocal approximations, which keep NaN/Inf checks valid.
"""

from numba import njit

FASTMATH = {"contract", "arcp"}


def kernel(fn=None, *, parallel: bool = False):
    """Decorate a kernel: njit(cache=True, nogil=True, fastmath=FASTMATH)."""

    def wrap(f):
        return njit(cache=True, nogil=True, fastmath=FASTMATH, parallel=parallel,
                    error_model="numpy", boundscheck=False)(f)

    return wrap(fn) if fn is not None else wrap
