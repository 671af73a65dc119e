"""Exceptions that the command line turns into one clear message.

Every error a user can cause by what they wrote (a rocket file, a motor file,
a drag curve, a weather file, a flight log) is a :class:`GncsimInputError`.
The CLI prints it as ``file:line: field.path: message`` and exits with
status 2, with no traceback.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["GncsimInputError", "FlightDivergedError"]


class GncsimInputError(Exception):
    """Bad user input, located as precisely as possible.

    Parameters
    ----------
    message : str
        What is wrong, in plain words.
    file : str or Path, optional
        The file the problem is in.
    line : int, optional
        1-based line number in ``file``.
    field : str, optional
        Dotted field path inside a rocket file (``fins[0].span``).
    """

    def __init__(self, message: str, file: str | Path | None = None, line: int | None = None, field: str | None = None):
        self.message = message
        self.file = str(file) if file is not None else None
        self.line = line
        self.field = field
        super().__init__(self.format())

    def format(self) -> str:
        """The one-line message ``file:line: field: message``."""
        where = ""
        if self.file:
            where = self.file + (f":{self.line}" if self.line else "") + ": "
        field = f"{self.field}: " if self.field else ""
        return " ".join(f"{where}{field}{self.message}".splitlines())  # always one line


class FlightDivergedError(RuntimeError):
    """A flight stopped because its state became invalid (NaN, tumbling on ascent)."""
