"""Hold a Ctrl-C back across a block that must finish as a whole.

A frame is two writes: its VTU file and .pvd entry, then its row in results.h5
``/frames``. A history row is one write per series. A SIGINT that lands between
them leaves files that disagree (a .pvd frame that results.h5 does not list). Inside
:class:`deferred_interrupt` a SIGINT is only recorded; the KeyboardInterrupt is
raised when the block ends, so the interrupt path sees whole frames and rows.
"""

from __future__ import annotations

import signal
import threading


class deferred_interrupt:
    """Context manager: SIGINT inside the block raises KeyboardInterrupt at its end.

    Defers only where Python's own SIGINT handler is installed and only in the main
    thread (signal handlers can be set nowhere else); a handler of the user's, or an
    ignored SIGINT, is left alone. Re-entrant: an inner block defers to the outer one.
    """

    def __init__(self):
        self.pending = False
        self._old = None

    def __enter__(self) -> deferred_interrupt:
        self.pending = False
        self._old = None
        if threading.current_thread() is not threading.main_thread():
            return self
        old = signal.getsignal(signal.SIGINT)
        if old is signal.default_int_handler:
            self._old = old
            signal.signal(signal.SIGINT, self._record)
        return self

    def _record(self, signum, frame) -> None:
        self.pending = True

    def __exit__(self, exc_type, exc, tb) -> bool:
        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)
            self._old = None
        if self.pending and exc_type is None:
            self.pending = False
            raise KeyboardInterrupt
        return False
