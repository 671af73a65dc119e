"""Probability distributions of uncertain parameters: uniform and gaussian.

A uniform distribution is given by its bounds; a gaussian by its 3σ
deviation about a mean (the nominal value unless the file gives one), as in
paper section VII. Each distribution maps a point ``u`` of the unit interval
(one coordinate of a Latin Hypercube or random design) to a value through
its inverse CDF, so that any sampler on [0, 1)^d can drive any distribution.

Before sampling, :meth:`Distribution.check` refuses distributions that the
quantity cannot take: bounds outside the quantity's valid range (a negative
mass), or a 3σ spread that reaches past it (3σ ≥ the value of a strictly
positive quantity).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..interval import Interval

__all__ = ["Interval", "Distribution", "Uniform", "Gaussian", "Fixed"]


class Distribution:
    """Base class: a distribution of one scalar parameter."""

    kind = ""

    def ppf(self, u: np.ndarray) -> np.ndarray:
        """Inverse CDF: values for the unit-interval points ``u``."""
        raise NotImplementedError

    def check(self, interval: Interval, quantity: str) -> str | None:
        """Why this distribution is impossible for a quantity ``interval``, or None if it is fine."""
        raise NotImplementedError

    def to_dict(self) -> dict:
        """A JSON-ready description."""
        raise NotImplementedError


@dataclass(frozen=True)
class Uniform(Distribution):
    """Uniform between ``lower`` and ``upper``."""

    lower: float
    upper: float
    kind = "uniform"

    def ppf(self, u):
        u = np.asarray(u, dtype=float)
        return self.lower + u * (self.upper - self.lower)

    @property
    def mean(self) -> float:
        """Mean of the distribution."""
        return 0.5 * (self.lower + self.upper)

    def check(self, interval, quantity):
        if not (math.isfinite(self.lower) and math.isfinite(self.upper)):
            return "uniform bounds must be finite numbers"
        if not self.lower < self.upper:
            return f"uniform lower bound {self.lower:g} must be below the upper bound {self.upper:g}"
        for b in (self.lower, self.upper):
            if not interval.contains(b):
                return f"uniform bound {b:g} is impossible for {quantity}, which must be {interval.describe()}"
        return None

    def to_dict(self):
        return {"uniform": [self.lower, self.upper]}


@dataclass(frozen=True)
class Gaussian(Distribution):
    """Normal distribution of mean ``mean`` given by its 3σ deviation ``three_sigma``."""

    mean: float
    three_sigma: float
    kind = "gaussian"

    @property
    def sigma(self) -> float:
        """Standard deviation σ."""
        return self.three_sigma / 3.0

    def ppf(self, u):
        u = np.asarray(u, dtype=float)
        from scipy import stats  # here, not at import: the registry of names is read without scipy.stats

        return self.mean + self.sigma * stats.norm.ppf(u)

    def check(self, interval, quantity):
        if not (math.isfinite(self.mean) and math.isfinite(self.three_sigma)):
            return "gaussian mean and 3σ must be finite numbers"
        if self.three_sigma <= 0:
            return f"gaussian 3σ must be positive, got {self.three_sigma:g}"
        lo, hi = self.mean - self.three_sigma, self.mean + self.three_sigma
        if not interval.contains(self.mean):
            return f"gaussian mean {self.mean:g} is impossible for {quantity}, which must be {interval.describe()}"
        if not (interval.contains(lo) and interval.contains(hi)):
            if interval.lower == 0 and interval.lower_open and not interval.contains(lo):
                return (f"3σ = {self.three_sigma:g} is not smaller than the value {self.mean:g} of {quantity}, "
                        "a strictly positive quantity")
            return (f"the 3σ range {lo:g} to {hi:g} reaches outside the values {quantity} can take "
                    f"({interval.describe()}); use a smaller 3σ or a uniform distribution")
        return None

    def to_dict(self):
        return {"gaussian": self.three_sigma, "mean": self.mean}


@dataclass(frozen=True)
class Fixed(Distribution):
    """A single value (used by sweeps: every point of a grid is fixed)."""

    value: float
    kind = "fixed"

    def ppf(self, u):
        return np.full(np.shape(u), self.value, dtype=float)

    def check(self, interval, quantity):
        if not interval.contains(self.value):
            return f"value {self.value:g} is impossible for {quantity}, which must be {interval.describe()}"
        return None

    def to_dict(self):
        return {"value": self.value}
