"""The values a quantity can take: an interval with open or closed bounds.

Used by the parameter table (:mod:`gncsim.flight.parameters`, physical ranges),
by the rocket-file schema introspection (:mod:`gncsim.config.paths`) and by the
distributions (:mod:`gncsim.dispersion.distributions`, which refuse the
impossible ones).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Interval", "POSITIVE", "NONNEGATIVE", "ANY"]


@dataclass(frozen=True)
class Interval:
    """The values a quantity can take.

    Parameters
    ----------
    lower, upper : float
        Bounds (``-inf`` / ``inf`` when unbounded).
    lower_open, upper_open : bool
        Whether the bound itself is excluded (a mass is ``> 0``: ``lower_open``).
    """

    lower: float = -math.inf
    upper: float = math.inf
    lower_open: bool = False
    upper_open: bool = False

    def contains(self, value: float) -> bool:
        """Whether ``value`` lies in the interval."""
        if not math.isfinite(value):
            return False
        lo_ok = value > self.lower if self.lower_open else value >= self.lower
        hi_ok = value < self.upper if self.upper_open else value <= self.upper
        return lo_ok and hi_ok

    def contains_array(self, values: np.ndarray) -> np.ndarray:
        """Element-wise :meth:`contains`."""
        v = np.asarray(values, dtype=float)
        lo = v > self.lower if self.lower_open else v >= self.lower
        hi = v < self.upper if self.upper_open else v <= self.upper
        return np.isfinite(v) & lo & hi

    def describe(self) -> str:
        """The interval in words, e.g. ``> 0`` or ``in (0, 90]``."""
        lo, hi = math.isfinite(self.lower), math.isfinite(self.upper)
        if lo and hi:
            return (f"in {'(' if self.lower_open else '['}{self.lower:g}, {self.upper:g}"
                    f"{')' if self.upper_open else ']'}")
        if lo:
            return f"{'>' if self.lower_open else '>='} {self.lower:g}"
        if hi:
            return f"{'<' if self.upper_open else '<='} {self.upper:g}"
        return "any real number"


#: Strictly positive (a mass, a length).
POSITIVE = Interval(0.0, math.inf, lower_open=True)
#: Zero or more (a wind speed).
NONNEGATIVE = Interval(0.0, math.inf)
#: Any real number (an angle).
ANY = Interval()
