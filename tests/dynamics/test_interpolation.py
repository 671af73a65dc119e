"""Table look-up of the compiled plant: the shared and hinted searches give the plain look-ups to the bit."""

from __future__ import annotations

import numpy as np
import pytest

from gncsim.dynamics.interpolation import bracket, bracket_near, grid_bracket, interp1, interp2, lerp1, lerp2

RNG = np.random.default_rng(16)


def _grid(n):
    g = np.cumsum(RNG.uniform(0.01, 0.2, n))  # uneven spacing, like the Mach grid
    return g - g[0]


def _points(grid):
    # inside, on every grid point, and beyond both ends
    return np.concatenate([RNG.uniform(grid[0] - 0.3, grid[-1] + 0.3, 400), grid, [grid[0] - 1.0, grid[-1] + 1.0]])


@pytest.mark.parametrize("n", [2, 3, 20, 76])
def test_bracket_near_finds_the_bracket_whatever_the_hint(n):
    grid = _grid(n)
    for x in _points(grid):
        want = bracket(grid, x)
        for hint in (-1, 0, n // 2, n - 2, n - 1, n + 3):
            assert bracket_near(grid, x, hint) == want


@pytest.mark.parametrize("nm, na", [(1, 5), (2, 2), (76, 20)])
def test_one_search_shared_by_several_tables_gives_interp1_and_interp2_exactly(nm, na):
    gm = _grid(nm) if nm > 1 else np.array([0.3])
    ga = _grid(na)
    table = RNG.normal(size=(nm, na))
    column = RNG.normal(size=nm)
    for m in _points(gm):
        i, f, i1 = grid_bracket(gm, m)
        assert lerp1(column, i, f, i1) == interp1(gm, column, m)
        for a in RNG.uniform(ga[0] - 0.1, ga[-1] + 0.1, 5):
            j, g = bracket(ga, a)
            assert lerp2(table, i, f, i1, j, g) == interp2(gm, ga, table, m, a)
