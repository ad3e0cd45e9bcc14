"""The one jit decorator every kernel uses (options in one place).

cache=True: compiled machine code is stored next to the module, so only the
first run after an install pays the compile time. fastmath is limited to
contraction (FMA) and reciprocal approximations, which keep NaN/Inf checks valid.
"""

import hashlib
from pathlib import Path

from numba import njit

_PKG = Path(__file__).resolve().parents[1]


def _invalidate_stale_cache() -> None:
    """Drop numba's cached machine code when any kernel source changed.

    numba keys a cache entry on the timestamp of the function's own file only,
    so a kernel that calls a changed function in another file would keep the
    old code. We hash all sources of the jitted packages and wipe the cache
    files of the package when the hash differs from the one stored last time.
    """
    files = sorted(p for sub in ("physics", "solver") for p in (_PKG / sub).rglob("*.py"))
    h = hashlib.sha1()
    for p in files:
        h.update(p.read_bytes())
    digest = h.hexdigest()
    stamp = _PKG / "physics" / "__pycache__" / "kernel-sources.sha1"
    try:
        if stamp.exists() and stamp.read_text() == digest:
            return
        for sub in ("physics", "solver"):
            for ext in ("*.nbi", "*.nbc"):
                for f in (_PKG / sub).rglob(ext):
                    f.unlink(missing_ok=True)
        stamp.parent.mkdir(exist_ok=True)
        stamp.write_text(digest)
    except OSError:   # read-only install: numba falls back to its own cache rules
        pass


_invalidate_stale_cache()

FASTMATH = {"contract", "arcp"}


def kernel(fn=None, *, parallel: bool = False):
    """Decorate a kernel: njit(cache=True, nogil=True, fastmath=FASTMATH)."""

    def wrap(f):
        return njit(cache=True, nogil=True, fastmath=FASTMATH, parallel=parallel,
                    error_model="numpy", boundscheck=False)(f)

    return wrap(fn) if fn is not None else wrap
