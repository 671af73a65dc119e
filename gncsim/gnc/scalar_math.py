"""NumPy's ``clip``, ``maximum`` and ``sign`` of single numbers, for the compiled passes of the flight software.

They give what the NumPy functions give element by element (NaN included), so a compiled pass over the
batch makes the numbers the array expressions made. Compiled functions of other modules call them; those
modules are in the digest of :data:`gncsim.dynamics.cache.COMPILED_SOURCES`, so an edit here recompiles them.
"""

from __future__ import annotations

from ..dynamics.jit import njit

__all__ = ["clip", "maximum", "sign"]


@njit(cache=True)
def clip(x, low, high):
    """``np.clip`` of a number (NaN stays NaN)."""
    if x < low:
        return low
    if x > high:
        return high
    return x


@njit(cache=True)
def maximum(a, b):
    """``np.maximum`` of two numbers (NaN wins; of two equal numbers, such as 0 and −0, the second)."""
    if a != a or a > b:
        return a
    return b


@njit(cache=True)
def sign(x):
    """``np.sign``: −1, 0 or 1, NaN for NaN."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return x if x != x else 0.0
