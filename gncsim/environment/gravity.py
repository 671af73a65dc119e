"""Gravity against latitude and height: WGS 84 normal gravity (Somigliana) with the free-air correction.

The plant evaluates g(z) = g₀ (1 − k₁ z + k₂ z²) at the height z above sea level, with g₀, k₁ and k₂
packed per flight (:class:`GravityModel`). A constant gravity is k₁ = k₂ = 0. For the WGS 84 model,
g₀ is Somigliana's normal gravity on the ellipsoid at the site's latitude φ,

    γ(φ) = γ_e (1 + k sin²φ) / √(1 − e² sin²φ),

and the height terms are the second-order free-air expansion of normal gravity above the ellipsoid,

    γ(φ, h) = γ(φ) [1 − (2/a)(1 + f + m − 2 f sin²φ) h + (3/a²) h²],

both from NIMA TR8350.2 (3rd ed., 2000), eqs. (4-1) and (4-3), with its defining and derived
constants. Heights above sea level stand for ellipsoidal heights (the geoid undulation, at most about
100 m, changes g by under 3·10⁻⁵ of itself).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["GravityModel", "somigliana", "wgs84_gravity", "earth_rate_enu", "drag_free_apogee", "FLAT_EARTH_LIMIT_M", "WGS84_A", "WGS84_F", "WGS84_GAMMA_E", "WGS84_GAMMA_P",
           "WGS84_OMEGA"]

#: WGS 84 semi-major axis a, m, and flattening f (defining parameters).
WGS84_A = 6378137.0
WGS84_F = 1.0 / 298.257223563
#: Earth's angular velocity ω, rad/s (defining parameter).
WGS84_OMEGA = 7.292115e-5
#: Theoretical normal gravity at the equator and at the poles, m/s² (TR8350.2 Table 3.4).
WGS84_GAMMA_E = 9.7803253359
WGS84_GAMMA_P = 9.8321849378
#: Somigliana's constant k = (b γ_p − a γ_e)/(a γ_e), the first eccentricity squared e² and
#: m = ω² a² b / GM (TR8350.2 Table 3.4 and 3.3).
WGS84_K = 0.00193185265241
WGS84_E2 = 6.69437999014e-3
WGS84_M = 0.00344978650684


def somigliana(latitude_deg: float, gamma_e: float = WGS84_GAMMA_E, k: float = WGS84_K, e2: float = WGS84_E2) -> float:
    """Normal gravity on the ellipsoid at geodetic latitude φ, m/s² (TR8350.2 eq. (4-1)).

    The constants default to WGS 84's; another reference ellipsoid (GRS 80) gives its own.
    """
    s2 = math.sin(math.radians(latitude_deg)) ** 2
    return gamma_e * (1.0 + k * s2) / math.sqrt(1.0 - e2 * s2)


@dataclass(frozen=True)
class GravityModel:
    """g(z) = g0 (1 − k1 z + k2 z²), z in metres above sea level.

    Parameters
    ----------
    g0 : float
        Gravity at z = 0, m/s².
    k1 : float
        Linear free-air coefficient, 1/m (0: constant gravity).
    k2 : float
        Quadratic coefficient, 1/m² (0: constant gravity).
    """

    g0: float = 9.81
    k1: float = 0.0
    k2: float = 0.0

    def at(self, z: float) -> float:
        """Gravity at height ``z`` above sea level, m/s²."""
        return self.g0 * (1.0 - self.k1 * z + self.k2 * z * z)


def wgs84_gravity(latitude_deg: float) -> GravityModel:
    """WGS 84 normal gravity at the latitude, with the free-air terms of TR8350.2 eq. (4-3)."""
    s2 = math.sin(math.radians(latitude_deg)) ** 2
    k1 = 2.0 / WGS84_A * (1.0 + WGS84_F + WGS84_M - 2.0 * WGS84_F * s2)
    return GravityModel(somigliana(latitude_deg), k1, 3.0 / WGS84_A**2)


def earth_rate_enu(latitude_deg: float) -> tuple[float, float, float]:
    """The Earth's angular velocity in the local East-North-Up frame at latitude φ, ω (0, cos φ, sin φ), rad/s."""
    phi = math.radians(latitude_deg)
    return (0.0, WGS84_OMEGA * math.cos(phi), WGS84_OMEGA * math.sin(phi))


#: Apogee above which a flat, non-rotating Earth is questionable (a 30 km flight drifts by metres under
#: Coriolis and loses about 1 % of g at apogee).
FLAT_EARTH_LIMIT_M = 30_000.0


def drag_free_apogee(total_impulse: float, wet_mass: float, dry_mass: float, g: float) -> float:
    """Upper bound on the apogee, m: all of the ideal Δv = (I / m_p) ln(m_wet / m_dry) at once, straight up, in vacuum.

    A finite burn (gravity losses), drag and a tilted rail only lower it, so an apogee above a limit
    is possible only if this bound is.
    """
    propellant = wet_mass - dry_mass
    if propellant <= 0.0:
        return 0.0
    dv = total_impulse / propellant * math.log(wet_mass / dry_mass)
    return dv * dv / (2.0 * g)
