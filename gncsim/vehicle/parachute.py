"""Parachutes: an ordered deployment sequence for the 3-DOF descent of eq. (16)."""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Parachute", "Inflation", "Altimeter", "TRIGGER_KINDS", "HEMISPHERICAL_CD"]

#: Trigger kinds, in the order of :mod:`gncsim.dynamics.layout` (apogee, altitude, after).
TRIGGER_KINDS = ("apogee", "altitude", "after")

#: Drag coefficient of a hemispherical canopy on its projected area, used for the default inflated radius.
HEMISPHERICAL_CD = 1.4


@dataclass(frozen=True)
class Altimeter:
    """The recovery altimeter the apogee and altitude triggers fire on (:mod:`gncsim.dynamics.altimeter`).

    Parameters
    ----------
    rate_hz : float
        Sampling rate, Hz.
    noise_pa : float
        Standard deviation of the white pressure noise, Pa.
    lag_s : float
        Time constant of the first-order lag on the pressure, s (0: none).
    apogee_margin_m : float
        Apogee is declared when the altitude falls this far below its running maximum, m.
    seed : int
        Seed of the noise stream.
    """

    rate_hz: float = 20.0
    noise_pa: float = 0.0
    lag_s: float = 0.0
    apogee_margin_m: float = 1.0
    seed: int = 0

    def columns(self) -> tuple[float, float, float, float, float]:
        """The packed columns: rate, noise, lag, seed, apogee margin."""
        return (self.rate_hz, self.noise_pa, self.lag_s, float(self.seed), self.apogee_margin_m)


@dataclass(frozen=True)
class Inflation:
    """How a canopy opens: its filling time or distance, its drag-area growth law and its added mass.

    From the start of the opening, with τ = t / t_f, the drag area is
    C_D S(t) = C_D S₀ + (C_D S − C_D S₀) τⁿ (S₀: the canopy it replaces, 0 for the first) and the air the
    canopy carries is m_a = ρ V with V = V₀ + (V − V₀) τ^{3n/2},
    V = k_a (4/3) π R³ (:func:`gncsim.dynamics.forces.canopy`, the momentum balance in
    :mod:`gncsim.dynamics.motion`).

    Parameters
    ----------
    fill_time : float
        Filling time t_f, s (0: from ``fill_distance``).
    fill_distance : float
        Filling distance, m: t_f is this over the airspeed at the opening (0: from ``fill_time``).
    exponent : float
        n of the growth law (1: linear).
    added_mass_coefficient : float
        k_a (0: no added mass).
    radius : float
        Inflated radius R, m.
    """

    fill_time: float = 0.0
    fill_distance: float = 0.0
    exponent: float = 1.0
    added_mass_coefficient: float = 0.0
    radius: float = 0.0

    @property
    def added_volume(self) -> float:
        """Volume V = k_a (4/3) π R³ whose air the open canopy carries, m³."""
        return self.added_mass_coefficient * 4.0 / 3.0 * math.pi * self.radius**3

    def columns(self) -> tuple[float, float, float, float]:
        """The packed columns: fill time, fill distance, exponent, added-air volume."""
        return (self.fill_time, self.fill_distance, self.exponent, self.added_volume)

    @staticmethod
    def default_radius(cd_area: float) -> float:
        """Inflated radius of a hemispherical canopy of drag area ``cd_area``, √(C_D S / (1.4 π)), m."""
        return math.sqrt(cd_area / (HEMISPHERICAL_CD * math.pi))


@dataclass(frozen=True)
class Parachute:
    """One parachute.

    Parameters
    ----------
    name : str
        Label for reports.
    cd_area : float
        Drag area C_D·A of eq. (16), m². A later parachute's drag area
        replaces the earlier one (the earlier canopy is released or reefed).
    trigger : str
        ``"apogee"``, ``"altitude"`` (height above ground on descent) or
        ``"after"`` (seconds after the previous parachute opened, or after apogee).
    trigger_value : float
        Height (m) or time (s) for the trigger; unused for apogee.
    delay : float
        Time from trigger to full opening, s.
    mass : float
        Canopy mass, kg (part of the dry mass).
    inflation : Inflation or None
        How the canopy opens; None: its drag area steps to ``cd_area`` at the opening.
    """

    name: str
    cd_area: float
    trigger: str = "apogee"
    trigger_value: float = 0.0
    delay: float = 0.0
    mass: float = 0.0
    inflation: Inflation | None = None

    @classmethod
    def from_diameter(cls, name: str, cd: float, diameter: float, **kw) -> "Parachute":
        """A parachute from its drag coefficient and canopy diameter."""
        return cls(name, cd * math.pi * diameter**2 / 4.0, **kw)

    def descent_rate(self, mass: float, density: float, g: float = 9.81) -> float:
        """Steady vertical descent rate √(2 m g / (ρ C_D A)), m/s."""
        return math.sqrt(2.0 * mass * g / (density * self.cd_area))
