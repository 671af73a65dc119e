"""Reading user files (rocket files, thrust and drag curves, logs, soundings).

Every file a user names goes through :func:`check_user_file` (it exists, is a
regular file, is not too large) and text files through :func:`read_user_text`
(UTF-8, not binary, not empty). Numeric tables (thrust curves, drag curves)
are read by :func:`read_numeric_table`. Errors name the file and line and
never quote the file's content: a rocket file shared between teams may point
at any file of the machine it runs on, and its content must not end up in a
CI log.
"""

from __future__ import annotations

import csv
import math
import stat
from dataclasses import dataclass
from pathlib import Path

from .errors import GncsimInputError

__all__ = [
    "NUMBER_PATTERN",
    "MAX_TEXT_BYTES",
    "NumericRow",
    "check_user_file",
    "read_user_bytes",
    "read_user_text",
    "read_numeric_table",
    "looks_numeric",
]

#: Regular expression of a decimal number with optional sign and exponent.
NUMBER_PATTERN = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"

MAX_TEXT_BYTES = 64 * 1024 * 1024
"""Largest text data file read (64 MiB; a 400 Hz flight log of an hour is about 30 MiB)."""


def _size_text(n: int) -> str:
    for unit, factor in (("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if n >= factor:
            return f"{n / factor:g} {unit}"
    return f"{n} bytes"


def check_user_file(path: str | Path, what: str, max_bytes: int = MAX_TEXT_BYTES) -> Path:
    """Check that ``path`` is an existing regular file of at most ``max_bytes``.

    Parameters
    ----------
    path : str or Path
        The file.
    what : str
        What the file is, for the message (``"flight log"``, ``"motor file"``).
    max_bytes : int, optional
        Size limit, bytes.

    Returns
    -------
    Path
        ``path`` as a :class:`~pathlib.Path`.

    Raises
    ------
    GncsimInputError
        If the file is missing, a directory, a device, pipe or socket, unreadable
        or larger than ``max_bytes`` (the message states the limit).
    """
    path = Path(path)
    try:
        st = path.stat()
    except FileNotFoundError:
        raise GncsimInputError(f"{what} not found", file=path) from None
    except OSError as exc:
        raise GncsimInputError(f"{what} cannot be opened ({exc.strerror or type(exc).__name__})", file=path) from None
    if stat.S_ISDIR(st.st_mode):
        raise GncsimInputError(f"{what} is a directory, not a file", file=path)
    if not stat.S_ISREG(st.st_mode):
        raise GncsimInputError(f"{what} is not a regular file (a device, pipe or socket)", file=path)
    if st.st_size > max_bytes:
        raise GncsimInputError(f"{what} is {st.st_size} bytes, more than the limit of {_size_text(max_bytes)}", file=path)
    return path


def read_user_bytes(path: str | Path, what: str, max_bytes: int = MAX_TEXT_BYTES) -> bytes:
    """The bytes of a checked user file (see :func:`check_user_file`), at most ``max_bytes``."""
    path = check_user_file(path, what, max_bytes)
    try:
        with path.open("rb") as f:
            data = f.read(max_bytes + 1)
    except OSError as exc:
        raise GncsimInputError(f"{what} cannot be read ({exc.strerror or type(exc).__name__})", file=path) from None
    if len(data) > max_bytes:  # the file grew after the check
        raise GncsimInputError(f"{what} is larger than the limit of {_size_text(max_bytes)}", file=path)
    return data


def read_user_text(path: str | Path, what: str, max_bytes: int = MAX_TEXT_BYTES) -> str:
    """The text of ``path`` (UTF-8, BOM removed), or a :class:`GncsimInputError`.

    Parameters
    ----------
    path : str or Path
        The file.
    what : str
        What the file is, for the message (``"flight log"``, ``"sounding file"``).
    max_bytes : int, optional
        Size limit, bytes.

    Raises
    ------
    GncsimInputError
        If the file fails :func:`check_user_file`, is empty, holds NUL bytes
        (a binary file) or is not UTF-8 (the message gives the line, never the
        content).
    """
    path = Path(path)
    data = read_user_bytes(path, what, max_bytes)
    if not data.strip():
        raise GncsimInputError(f"{what} is empty", file=path)
    nul = data.find(b"\0")
    if nul >= 0:
        raise GncsimInputError(f"{what} is a binary file, not text (NUL byte)", file=path,
                               line=data.count(b"\n", 0, nul) + 1)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise GncsimInputError(f"{what} is not UTF-8 text (byte {exc.start})", file=path,
                               line=data.count(b"\n", 0, exc.start) + 1) from None


def looks_numeric(cells) -> bool:
    """Whether most filled cells of a CSV row are numbers (a data row of a table, not some other text).

    Readers quote a file's header in a message only when its first data row
    passes this test, so that a file of another kind is never quoted.
    """
    filled = [c.strip() for c in cells if c.strip()]
    if not filled:
        return False
    numbers = 0
    for c in filled:
        try:
            float(c)
            numbers += 1
        except ValueError:
            pass
    return 2 * numbers >= len(filled)


@dataclass(frozen=True)
class NumericRow:
    """One data row of a numeric table: its 1-based line and its finite values."""

    line: int
    values: tuple[float, ...]


def _delimiter(text: str) -> str:
    for line in text.splitlines():
        s = line.strip()
        if not s or s.startswith(("#", ";")):
            continue
        if "," in s:
            return ","
        if ";" in s:
            return ";"
        if "\t" in s:
            return "\t"
    return ","


def read_numeric_table(path: str | Path, what: str, names: tuple[str, ...], *, text: str | None = None,
                       max_bytes: int = MAX_TEXT_BYTES) -> list[NumericRow]:
    """Rows of a CSV table of numbers (one optional header line, ``#`` comments).

    The delimiter is a comma, a semicolon or a tab (the first of them found on
    the first data line). Blank lines and lines starting with ``#`` are
    skipped. The first other line may be a header (cells that are not numbers);
    every later line must hold at least ``len(names)`` finite numbers; extra
    columns are ignored.

    Parameters
    ----------
    path : str or Path
        The file.
    what : str
        What the file is, for the messages.
    names : tuple of str
        Names of the columns read, for the messages (``("mach", "cd")``).
    text : str, optional
        The file's text, if already read.
    max_bytes : int, optional
        Size limit, bytes.

    Returns
    -------
    list of NumericRow
        At least one row.

    Raises
    ------
    GncsimInputError
        Naming the file, the line and the column, never quoting the file.
    """
    path = Path(path)
    if text is None:
        text = read_user_text(path, what, max_bytes)
    rows: list[NumericRow] = []
    seen_first = False
    want = len(names)
    for n, cells in enumerate(csv.reader(text.splitlines(), delimiter=_delimiter(text)), start=1):
        if not cells or not "".join(cells).strip() or cells[0].strip().startswith("#"):
            continue
        values = []
        bad = None
        for k in range(want):
            cell = cells[k].strip() if k < len(cells) else ""
            try:
                values.append(float(cell))
            except ValueError:
                bad = k
                break
        if bad is not None and not seen_first:
            seen_first = True  # a header line
            continue
        seen_first = True
        if len(cells) < want:
            raise GncsimInputError(f"{what}: expected {want} columns ({', '.join(names)}), found {len(cells)}",
                                   file=path, line=n)
        if bad is not None:
            raise GncsimInputError(f"{what}: column {bad + 1} ({names[bad]}) is not a number", file=path, line=n)
        for k, v in enumerate(values):
            if not math.isfinite(v):
                raise GncsimInputError(f"{what}: column {k + 1} ({names[k]}) is not a finite number", file=path, line=n)
        rows.append(NumericRow(n, tuple(values)))
    if not rows:
        raise GncsimInputError(f"{what}: no rows of numbers ({', '.join(names)}) found", file=path)
    return rows
