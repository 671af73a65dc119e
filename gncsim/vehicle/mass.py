"""Mass model: wet and dry mass properties, interpolated with mass by eqs. (17)–(18)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["MassModel"]


@dataclass(frozen=True)
class MassModel:
    """Wet (ignition) and dry (burnout) mass properties.

    Parameters
    ----------
    wet_mass, dry_mass : float
        kg.
    wet_cg, dry_cg : float
        CG stations, m from the nose tip.
    wet_inertia, dry_inertia : ndarray (3, 3)
        Inertia tensors about the CG, body axes, kg·m².
    """

    wet_mass: float
    dry_mass: float
    wet_cg: float
    dry_cg: float
    wet_inertia: np.ndarray
    dry_inertia: np.ndarray

    @property
    def propellant_mass(self) -> float:
        """Wet minus dry mass, kg."""
        return self.wet_mass - self.dry_mass

    def fraction(self, m: float) -> float:
        """(m − m_dry)/(m_wet − m_dry), clipped to [0, 1]."""
        return float(np.clip((m - self.dry_mass) / self.propellant_mass, 0.0, 1.0))

    def cg(self, m: float) -> float:
        """CG station at mass ``m``, eq. (17)."""
        return self.dry_cg + self.fraction(m) * (self.wet_cg - self.dry_cg)

    def inertia(self, m: float) -> np.ndarray:
        """Inertia tensor at mass ``m``, eq. (18)."""
        return self.dry_inertia + self.fraction(m) * (self.wet_inertia - self.dry_inertia)
