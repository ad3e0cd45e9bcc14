"""The one jit decorator every kernel uses (options in one place), and where its cache lives.

cache=True: compiled machine code is stored in a user cache folder, so only the first run
after an install or an edit of a kernel pays the compile time, also for a read-only install.
The folder is ``$NUMBA_CACHE_DIR`` when set, else ``$XDG_CACHE_HOME/afpform`` (default
``~/.cache/afpform``), and in it one subfolder per afpform version and hash of the jitted
sources (kernel_cache_dir). numba keys a cached entry on its own file's time stamp only, so
a kernel that calls a changed function in another file would keep the old code; the hash
over every jitted module puts such code in a fresh folder instead. When a new one is made,
only the KEEP_CACHES most recently made afpform folders of the base are kept (two
checkouts side by side keep theirs). Editing a module that holds no kernel (the run driver,
the deck layer) keeps the cache.

fastmath is limited to contraction (FMA) and reciprocal approximations, which keep NaN/Inf
checks valid.
"""

import hashlib
import os
import shutil
import tempfile
from pathlib import Path

from numba import config, njit

_PKG = Path(__file__).resolve().parents[1]
_JIT_MARKERS = (b"@kernel", b"njit", b"intrinsic")
KEEP_CACHES = 4


def jitted_sources() -> list[Path]:
    """The modules whose code or constants go into compiled kernels: every module of
    physics/ (kernels, their constants, the bundles' declarations) and the solver modules
    that define kernels."""
    files = sorted((_PKG / "physics").rglob("*.py"))
    files += sorted(p for p in (_PKG / "solver").glob("*.py")
                    if any(m in p.read_bytes() for m in _JIT_MARKERS))
    return files


def _version() -> str:
    try:
        from importlib.metadata import version
        return version("afpform")
    except Exception:                    # not installed: running from a source tree
        return "src"


def kernel_cache_dir() -> Path:
    """The cache folder of this afpform version and these kernel sources (module docstring)."""
    h = hashlib.sha1()
    for p in jitted_sources():
        h.update(p.relative_to(_PKG).as_posix().encode())
        h.update(p.read_bytes())
    env = os.environ.get("NUMBA_CACHE_DIR")
    if env:
        base = Path(env)
    else:
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "afpform"
    return base / f"afpform-{_version()}-{h.hexdigest()[:16]}"


def _use_cache_dir() -> None:
    """Point numba's cache at kernel_cache_dir (a temporary folder where that is not
    writable) and drop the stale afpform folders beside it."""
    d = kernel_cache_dir()
    try:
        fresh = not d.exists()
        d.mkdir(parents=True, exist_ok=True)
        if not os.access(d, os.W_OK):
            raise OSError
        if fresh:
            made = sorted((p for p in d.parent.glob("afpform-*") if p.is_dir()),
                          key=lambda p: p.stat().st_mtime, reverse=True)
            for old in made[KEEP_CACHES:]:
                shutil.rmtree(old, ignore_errors=True)
    except OSError:
        d = Path(tempfile.gettempdir()) / f"afpform-{os.getuid()}" / d.name
        d.mkdir(parents=True, exist_ok=True)
    # numba reads this when a kernel is decorated (its cache locator), not at import
    config.CACHE_DIR = str(d)


_use_cache_dir()

FASTMATH = {"contract", "arcp"}


def kernel(fn=None, *, parallel: bool = False):
    """Decorate a kernel: njit(cache=True, nogil=True, fastmath=FASTMATH)."""

    def wrap(f):
        return njit(cache=True, nogil=True, fastmath=FASTMATH, parallel=parallel,
                    error_model="numpy", boundscheck=False)(f)

    return wrap(fn) if fn is not None else wrap


def inline_kernel(fn):
    """Decorate a small function built at import from other kernels (a closure: numba cannot
    cache it on its own, so it is inlined into the cached kernels that call it, with their
    options), e.g. the material laws' dispatch."""
    return njit(nogil=True, fastmath=FASTMATH, error_model="numpy", boundscheck=False,
                inline="always")(fn)
