"""The CPU's cycle counter inside kernels, for the time loop's phase timers.

cycles() reads llvm.readcyclecounter (the time-stamp counter on x86, a constant rate;
about 20 cycles a read). counter_rate() measures its counts per second once, so that
Integrator.phase_times can turn the phases' counts into seconds (the compile time of a
first call is not in them).
"""

import time

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

from ..physics.jit import kernel


@intrinsic
def cycles(typingctx):
    """Cycle counter now (int64; differences count cycles)."""
    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.IntType(64), [])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.readcyclecounter")
        return builder.call(fn, [])
    return types.int64(), codegen


@kernel
def read():
    """The cycle counter, read from Python."""
    return cycles()


_RATE: list[float] = []


def counter_rate() -> float:
    """Counts per second of the cycle counter (measured once against time.perf_counter over
    50 ms; the counter runs at a constant rate, also while the thread sleeps)."""
    if not _RATE:
        read()
        c0, t0 = read(), time.perf_counter()
        time.sleep(0.05)
        c1, t1 = read(), time.perf_counter()
        _RATE.append((c1 - c0) / (t1 - t0))
    return _RATE[0]
