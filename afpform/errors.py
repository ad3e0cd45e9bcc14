"""The exception types users see.

DeckError: a mistake in the input (exit code 2). SolverError: a numerical
failure during the run (exit code 3). The CLI prints either without a traceback.
"""

from __future__ import annotations


class DeckError(Exception):
    """A user mistake in a deck, located at file:line:col and a key path.

    file, line, col: where (line and col 1-based; None if unknown, e.g. --set).
    keypath: tuple of keys/indices from the deck root, e.g. ("parts", "plate", "section").
    message: what was expected and what was found.
    excerpt: optional text of the offending line(s) with a marker.
    """

    exit_code = 2

    def __init__(self, message: str, file: str | None = None, line: int | None = None,
                 col: int | None = None, keypath: tuple = (), excerpt: str | None = None):
        super().__init__(message)
        self.message = message
        self.file = file
        self.line = line
        self.col = col
        self.keypath = tuple(keypath)
        self.excerpt = excerpt

    @property
    def location(self) -> str:
        loc = self.file or "<deck>"
        if self.line is not None:
            loc += f":{self.line}"
            if self.col is not None:
                loc += f":{self.col}"
        return loc

    @property
    def keypath_str(self) -> str:
        out = ""
        for k in self.keypath:
            out += f"[{k}]" if isinstance(k, int) else (("." if out else "") + str(k))
        return out or "<root>"

    def __str__(self) -> str:
        s = f"{self.location}: error at {self.keypath_str}: {self.message}"
        if self.excerpt:
            s += "\n" + self.excerpt
        return s


class InputError(DeckError):
    """Bad input outside a deck (a results file, a calibration file) whose message already
    says where: printed as the message alone, exit code 2 like a DeckError."""

    def __init__(self, message: str):
        super().__init__(message)

    def __str__(self) -> str:
        return self.message


class SolverError(Exception):
    """A numerical failure: names the step, time, and worst node or element."""

    exit_code = 3

    def __init__(self, message: str, step: int | None = None, time: float | None = None,
                 where: str | None = None):
        super().__init__(message)
        self.message = message
        self.step = step
        self.time = time
        self.where = where

    def __str__(self) -> str:
        s = self.message
        if self.step is not None:
            s += f" (step {self.step}, t = {self.time:.6g}"
            s += f", {self.where})" if self.where else ")"
        return s
