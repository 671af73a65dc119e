"""Command output: terminal width on a terminal, full width (never cut at 80 columns) in a log or pipe."""

from __future__ import annotations

import os
import pty
import subprocess
import sys
from pathlib import Path

import pytest

from gncsim.console import UNLIMITED_WIDTH, render_text, text_table

ROOT = Path(__file__).resolve().parents[1]
PROBE = "from gncsim.console import console; c = console(); print(c.width, c.is_terminal)"


def _env(columns: int) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("FORCE_COLOR", "TTY_COMPATIBLE", "TTY_INTERACTIVE")}
    return {**env, "PYTHONPATH": str(ROOT), "COLUMNS": str(columns), "TERM": "xterm"}


def _on_pty(code: str, columns: int) -> str:
    main, child = pty.openpty()
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=child, stderr=subprocess.PIPE, env=_env(columns))
    os.close(child)
    chunks = []
    while True:
        try:
            data = os.read(main, 4096)
        except OSError:  # the child closed its end
            break
        if not data:
            break
        chunks.append(data)
    os.close(main)
    assert proc.wait(timeout=120) == 0, proc.stderr.read()
    return b"".join(chunks).decode()


@pytest.mark.parametrize("columns", [40, 80, 132])
def test_a_terminal_gets_its_width_and_a_pipe_no_limit(columns):
    assert _on_pty(PROBE, columns).split() == [str(columns), "True"]
    piped = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, env=_env(columns))
    assert piped.stdout.split() == [str(UNLIMITED_WIDTH), "False"]


@pytest.mark.parametrize("n_columns", [3, 12, 30])
def test_a_wide_table_is_rendered_whole(n_columns):
    names = [f"outcome_number_{k}_with_a_long_name" for k in range(n_columns)]
    rows = [[f"{k * 1234.5678:.5g}" for k in range(n_columns)], ["—"] * n_columns]
    text = render_text(text_table([(n, "right") for n in names], rows, title="title"))
    lines = text.splitlines()
    assert lines[0] == "title" and len(lines) == 5  # title, header, rule, two rows
    assert all(n in lines[1] for n in names) and "…" not in text
    assert all(line == line.rstrip() for line in lines)
    assert len(lines[1]) >= sum(len(n) for n in names)


def test_render_text_respects_a_given_width():
    table = text_table([("a" * 30, "left"), ("b" * 30, "right")], [("x" * 30, "y" * 30)])
    assert max(len(line) for line in render_text(table, width=40).splitlines()) <= 40
    assert max(len(line) for line in render_text(table).splitlines()) > 60
