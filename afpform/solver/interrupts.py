"""Hold a Ctrl-C (or a SIGTERM) back across a block that must finish as a whole.

A frame is two writes: its VTU file and .pvd entry, then its row in results.h5
``/frames``. A history row is one write per series. A SIGINT that lands between
them leaves files that disagree (a .pvd frame that results.h5 does not list). Inside
:class:`deferred_interrupt` a SIGINT is only recorded; the KeyboardInterrupt is
raised when the block ends, so the interrupt path sees whole frames and rows.

SIGTERM (what `timeout`, batch schedulers and `kill` send) ends a run the same way when
:func:`terminate_on_sigterm` has installed :func:`raise_terminated` for it: the run stops
between chunks of steps with readable files and a restart file, as after a Ctrl-C, and
raises :class:`Terminated` (a KeyboardInterrupt) instead.
"""

from __future__ import annotations

import signal
import threading


class Terminated(KeyboardInterrupt):
    """The run was ended by SIGTERM."""


def raise_terminated(signum, frame) -> None:
    """SIGTERM handler: raise Terminated where Python runs next (between chunks of steps)."""
    raise Terminated


def terminate_on_sigterm() -> None:
    """Turn SIGTERM into Terminated in this process (main thread only; the CLI's run)."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, raise_terminated)


class deferred_interrupt:
    """Context manager: SIGINT inside the block raises KeyboardInterrupt at its end (and
    SIGTERM Terminated, where raise_terminated handles it).

    Defers only where Python's own SIGINT handler (or raise_terminated) is installed and only
    in the main thread (signal handlers can be set nowhere else); a handler of the user's, or
    an ignored signal, is left alone. Re-entrant: an inner block defers to the outer one.
    """

    _OURS = {signal.SIGINT: signal.default_int_handler, signal.SIGTERM: raise_terminated}

    def __init__(self):
        self.pending = None
        self._old = {}

    def __enter__(self) -> deferred_interrupt:
        self.pending = None
        self._old = {}
        if threading.current_thread() is not threading.main_thread():
            return self
        for sig, ours in self._OURS.items():
            old = signal.getsignal(sig)
            if old is ours:
                self._old[sig] = old
                signal.signal(sig, self._record)
        return self

    def _record(self, signum, frame) -> None:
        if self.pending != signal.SIGTERM:      # a SIGTERM wins over a Ctrl-C
            self.pending = signum

    def __exit__(self, exc_type, exc, tb) -> bool:
        for sig, old in self._old.items():
            signal.signal(sig, old)
        self._old = {}
        pending, self.pending = self.pending, None
        if pending is not None and exc_type is None:
            raise Terminated if pending == signal.SIGTERM else KeyboardInterrupt
        return False
