"""The montecarlo and sweep tables in a CI log: stdout is a pipe and COLUMNS says 80, nothing is cut."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from dispersion_helpers import CALISTO, CALISTO_MC, ROOT

from gncsim.dispersion.commands import _TABLE_OUTCOMES

STATS = ("mean", "std", "min", "p01", "p05", "p50", "p95", "p99", "max")


def _run_piped(*args, columns: int = 80) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "COLUMNS": str(columns)}
    return subprocess.run([sys.executable, "-m", "gncsim.cli", *map(str, args)], capture_output=True, text=True,
                          env=env, timeout=900)


def _table_rows(stdout: str, first: str) -> list[list[str]]:
    lines = stdout.splitlines()
    start = next(i for i, line in enumerate(lines) if line.split()[:1] == [first])
    return [line.split() for line in lines[start:]]


@pytest.mark.parametrize("columns", [80, 40])
def test_montecarlo_table_is_whole_in_a_log(tmp_path, columns):
    p = _run_piped("montecarlo", CALISTO_MC, "--n", 4, "--seed", 1, "--workers", 1, "--no-plots",
                   "--out", tmp_path / "mc", columns=columns)
    assert p.returncode == 0, p.stderr
    assert "…" not in p.stdout and "\x1b[" not in p.stdout  # nothing cut, no colour codes
    rows = _table_rows(p.stdout, "outcome")
    assert rows[0] == ["outcome", *STATS]
    body = {r[0]: r[1:] for r in rows[2:2 + len(_TABLE_OUTCOMES)]}
    assert list(body) == list(_TABLE_OUTCOMES)
    for name, cells in body.items():
        assert len(cells) == len(STATS) and all(float(c) == float(c) for c in cells), name
    assert max(len(line) for line in p.stdout.splitlines()) > 80
    ellipses = [line for line in p.stdout.splitlines() if line.startswith("landing ellipse")]
    assert len(ellipses) == 3 and all(line.endswith("of the samples") for line in ellipses)  # not wrapped


def test_sweep_table_is_whole_in_a_log(tmp_path):
    p = _run_piped("sweep", CALISTO, "--param", "environment.rail.elevation_deg=84:86:2", "--workers", 1,
                   "--out", tmp_path / "sw")
    assert p.returncode == 0, p.stderr
    assert "…" not in p.stdout
    rows = _table_rows(p.stdout, "rail_elevation")
    assert rows[0] == ["rail_elevation", "apogee_m", "max_speed_mps", "rail_exit_speed_mps", "landing_east_m",
                       "landing_north_m", "landing_radius_m", "status"]
    assert [r[0] for r in rows[2:4]] == ["84", "86"] and all(r[-1] == "ok" for r in rows[2:4])
