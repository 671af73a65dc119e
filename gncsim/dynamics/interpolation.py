"""Table look-up for the compiled plant: linear, bilinear and uniform-grid interpolation."""

from __future__ import annotations

from .jit import njit

__all__ = ["interp1", "interp2", "bracket", "bracket_near", "grid_bracket", "lerp1", "lerp2", "uniform_bracket"]


@njit(cache=True, inline="always")
def bracket(grid, x):
    """Interval ``i`` and fraction ``f`` of ``x`` on an ascending grid, clamped at both ends."""
    n = grid.shape[0]
    if x <= grid[0]:
        return 0, 0.0
    if x >= grid[n - 1]:
        return n - 2, 1.0
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if grid[mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo, (x - grid[lo]) / (grid[lo + 1] - grid[lo])


@njit(cache=True, inline="always")
def bracket_near(grid, x, hint):
    """:func:`bracket` of ``x``, trying the interval ``hint`` first (the same answer, found sooner).

    Neighbouring look-ups (a fin's local Mach number next to the flight's) usually fall in the
    same interval; the binary search runs only when they do not.
    """
    n = grid.shape[0]
    if 0 <= hint < n - 1 and grid[0] < x < grid[n - 1] and grid[hint] <= x < grid[hint + 1]:
        return hint, (x - grid[hint]) / (grid[hint + 1] - grid[hint])
    return bracket(grid, x)


@njit(cache=True, inline="always")
def grid_bracket(grid, x):
    """``(i, f, i1)`` of ``x`` on the first axis of a table: :func:`bracket`, or ``(0, 0.0, 0)`` on a one-point grid.

    With :func:`lerp1` and :func:`lerp2` it gives :func:`interp1` and :func:`interp2` exactly,
    so several tables on one grid share one search.
    """
    if grid.shape[0] == 1:
        return 0, 0.0, 0
    i, f = bracket(grid, x)
    return i, f, i + 1


@njit(cache=True, inline="always")
def lerp1(values, i, f, i1):
    """:func:`interp1` of ``values`` at the bracket ``(i, f, i1)`` of :func:`grid_bracket`."""
    if i1 == i:
        return values[0]
    return values[i] + f * (values[i1] - values[i])


@njit(cache=True, inline="always")
def lerp2(table, i, fx, i1, j, fy):
    """:func:`interp2` of ``table`` at the brackets ``(i, fx, i1)`` (:func:`grid_bracket`) and ``(j, fy)`` (:func:`bracket`)."""
    return ((1.0 - fx) * (1.0 - fy) * table[i, j] + fx * (1.0 - fy) * table[i1, j]
            + (1.0 - fx) * fy * table[i, j + 1] + fx * fy * table[i1, j + 1])


@njit(cache=True)
def interp1(grid, values, x):
    """Linear interpolation on an ascending grid, held constant outside it."""
    if grid.shape[0] == 1:
        return values[0]
    i, f = bracket(grid, x)
    return values[i] + f * (values[i + 1] - values[i])


@njit(cache=True)
def interp2(gx, gy, table, x, y):
    """Bilinear interpolation of ``table[len(gx), len(gy)]``, clamped at the edges."""
    if gx.shape[0] == 1:
        i, fx, i1 = 0, 0.0, 0
    else:
        i, fx = bracket(gx, x)
        i1 = i + 1
    j, fy = bracket(gy, y)
    return ((1.0 - fx) * (1.0 - fy) * table[i, j] + fx * (1.0 - fy) * table[i1, j]
            + (1.0 - fx) * fy * table[i, j + 1] + fx * fy * table[i1, j + 1])


@njit(cache=True, inline="always")
def uniform_bracket(z0, dz, n, z):
    """Interval and fraction of ``z`` on the uniform grid ``z0 + k dz``, ``k < n``, clamped."""
    s = (z - z0) / dz
    if s <= 0.0:
        return 0, 0.0
    if s >= n - 1:
        return n - 2, 1.0
    i = int(s)
    return i, s - i
