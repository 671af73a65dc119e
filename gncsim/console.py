"""Text output of the commands: rich tables, sized for a terminal or full width for a log.

On a terminal, output takes the terminal's width. When the stream is not a
terminal (a CI log, a pipe, a file) rich would cut every table to 80 columns
("outc…", "apog…"); here it gets no width limit instead, so tables keep their
natural width, and no colour codes. Every table of the commands is built with
:func:`text_table` and printed through :func:`console` or rendered with
:func:`render_text`.
"""

from __future__ import annotations

import io
import shutil
import sys
from typing import Iterable, Sequence

__all__ = ["console", "render_text", "text_table", "UNLIMITED_WIDTH"]

#: Width given to rich when the output is not a terminal: wider than any table or line.
UNLIMITED_WIDTH = 100_000


def _is_terminal(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):  # no isatty, or a closed stream
        return False


def console(stderr: bool = False):
    """A :class:`rich.console.Console` on stdout (or stderr), sized as the module docstring says.

    Parameters
    ----------
    stderr : bool
        Print to stderr instead of stdout.

    Returns
    -------
    rich.console.Console
        On a terminal, rich's own console (terminal width, colours); otherwise a
        console of :data:`UNLIMITED_WIDTH` columns without colours or markup
        styles, which never wraps or cuts a line.
    """
    from rich.console import Console

    stream = sys.stderr if stderr else sys.stdout
    if _is_terminal(stream):
        return Console(stderr=stderr)
    return Console(stderr=stderr, width=UNLIMITED_WIDTH, color_system=None, highlight=False)


def render_text(renderable, width: int | None = None) -> str:
    """A rich renderable (a table) as plain text, without trailing spaces.

    Parameters
    ----------
    renderable : rich renderable
        Usually a table from :func:`text_table`.
    width : int, optional
        Columns available. Default: the terminal's width when stdout is a
        terminal, else :data:`UNLIMITED_WIDTH` (the table keeps its natural width).

    Returns
    -------
    str
        The text, lines joined by newlines, with no colour codes and no final newline.

    Examples
    --------
    >>> print(render_text(text_table([("quantity", "left"), ("value", "right")], [("apogee", "3303.4")])))
     quantity    value
    ───────────────────
     apogee     3303.4
    """
    from rich.console import Console

    if width is None:
        width = shutil.get_terminal_size().columns if _is_terminal(sys.stdout) else UNLIMITED_WIDTH
    buf = io.StringIO()
    Console(file=buf, width=width, color_system=None, highlight=False, emoji=False).print(renderable)
    return "\n".join(line.rstrip() for line in buf.getvalue().splitlines())


def text_table(columns: Sequence[tuple[str, str]], rows: Iterable[Sequence[str]], *, title: str | None = None,
               header: bool = True):
    """A rich table in the commands' one style: a rule under the header, no frame.

    Parameters
    ----------
    columns : sequence of (name, justify)
        Column headers and their alignment (``"left"`` or ``"right"``).
    rows : iterable of sequences of str
        The cells, already formatted.
    title : str, optional
        A title above the table, flush left.
    header : bool
        Show the header row (a two-column key/value table may hide it).

    Returns
    -------
    rich.table.Table
        Print it with :func:`console` or render it with :func:`render_text`.
    """
    from rich import box
    from rich.table import Table

    table = Table(title=title, title_justify="left", title_style=None, box=box.SIMPLE_HEAD if header else None,
                  show_header=header, header_style=None, show_edge=False, pad_edge=True)
    for name, justify in columns:
        table.add_column(name, justify=justify, no_wrap=True)
    for row in rows:
        table.add_row(*row)
    return table
