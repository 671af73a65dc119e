"""The simulation components of the paper's Fig. 1, as plain parameter objects.

The builder (:mod:`gncsim.build`) makes these from a rocket file; nothing
here knows the YAML. :class:`FlightModel` is what a flight needs:
the :class:`Rocket` (geometry, aerodynamic tables, motor, mass model,
parachutes), the :class:`Environment` (atmosphere, wind, gravity, site and
rail) and the :class:`SimulationSettings`.
"""

from __future__ import annotations

import datetime as dt
import math
from dataclasses import dataclass, field

import numpy as np

from ..aero.tables import AeroTables
from ..environment.atmosphere import AtmosphereProfile
from ..environment.wind import WindModel
from ..vehicle.geometry import RocketGeometry
from ..vehicle.mass import MassModel
from ..vehicle.motor import ThrustCurve
from ..vehicle.parachute import Altimeter, Parachute

__all__ = ["Rail", "Site", "Environment", "Rocket", "SimulationSettings", "FlightModel", "rail_attitude",
           "rail_direction", "rail_angles"]


@dataclass(frozen=True)
class Site:
    """Launch site: geodetic position, elevation (m above sea level) and date."""

    latitude: float = 0.0
    longitude: float = 0.0
    elevation: float = 0.0
    date: dt.datetime | None = None


@dataclass(frozen=True)
class Rail:
    """Launch rail.

    Parameters
    ----------
    travel : float
        Distance the CG travels along the rail before the rocket is free, m.
    elevation : float
        Angle above the horizon, rad.
    azimuth : float
        Heading, rad clockwise from North.
    length : float, optional
        The rail's length as the rocket file gives it, m (default: the travel). The travel is shorter when
        the upper button sits forward of the nozzle.
    """

    travel: float
    elevation: float = math.pi / 2
    azimuth: float = 0.0
    length: float | None = None

    @property
    def direction(self) -> np.ndarray:
        """Unit vector along the rail, ENU (:func:`rail_direction`)."""
        return rail_direction(self.elevation, self.azimuth)


def rail_direction(elevation: float, azimuth: float) -> np.ndarray:
    """Unit vector along a rail, ENU.

    Parameters
    ----------
    elevation : float
        Angle above the horizon, rad.
    azimuth : float
        Heading, rad clockwise from North.

    Returns
    -------
    ndarray (3,)
        ``(sin a cos e, cos a cos e, sin e)``; :func:`rail_angles` is its inverse.
    """
    ce = math.cos(elevation)
    return np.array([math.sin(azimuth) * ce, math.cos(azimuth) * ce, math.sin(elevation)])


def rail_angles(direction) -> tuple[float, float]:
    """Elevation and azimuth (rad) of a unit vector along a rail, ENU: the inverse of :func:`rail_direction`."""
    return math.asin(np.clip(direction[2], -1, 1)), math.atan2(direction[0], direction[1])


def rail_attitude(rail: Rail) -> np.ndarray:
    """C_BI on the rail: body x along the rail, body y toward the rail heading (North for a
    vertical rail with heading 0, paper Fig. 2), body z completing the right-handed triad."""
    ce, se = math.cos(rail.elevation), math.sin(rail.elevation)
    d = np.array([math.sin(rail.azimuth), math.cos(rail.azimuth), 0.0])
    up = np.array([0.0, 0.0, 1.0])
    xb = ce * d + se * up
    yb = se * d - ce * up
    zb = np.cross(xb, yb)
    return np.vstack([xb, yb, zb])


@dataclass(frozen=True)
class Environment:
    """Atmosphere, wind, gravity, site and rail (paper section III.C)."""

    atmosphere: AtmosphereProfile
    wind: WindModel
    site: Site
    rail: Rail
    gravity: float = 9.81
    #: Free-air coefficients of g(z) = gravity (1 − gravity_k1 z + gravity_k2 z²), z above sea level
    #: (:mod:`gncsim.environment.gravity`; zeros: constant gravity).
    gravity_k1: float = 0.0
    gravity_k2: float = 0.0
    #: Earth's rotation rate in the launch-site ENU frame, rad/s: ω (0, cos φ, sin φ) with
    #: ``environment.earth_rotation``, else zeros (a non-rotating flat Earth).
    earth_rate: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Rocket:
    """The vehicle: geometry, aerodynamics, motor, mass model and parachutes (section IV)."""

    name: str
    geometry: RocketGeometry
    aero: AeroTables
    motor: ThrustCurve
    mass: MassModel
    parachutes: tuple[Parachute, ...] = ()
    ignition_time: float = 0.0
    nozzle_station: float = 0.0
    #: The altimeter the apogee and altitude triggers fire on (None: the true state).
    altimeter: Altimeter | None = None

    @property
    def fin_angles(self) -> np.ndarray:
        """θ of every fin panel, rad, set after set."""
        return np.array([a for fs in self.geometry.fin_sets for a in fs.angles])

    def static_margin(self, mach: float, mass: float, mass_model: MassModel | None = None) -> float:
        """(x_cp − x_cg)/d in calibres at ``mach`` and ``mass``.

        The CG follows eq. (17) of ``mass_model`` (default: the rocket's own; a dispersed flight passes
        the mass model of its parameter row).
        """
        mm = self.mass if mass_model is None else mass_model
        return (self.aero.cp(mach) - mm.cg(mass)) / self.geometry.diameter


@dataclass(frozen=True)
class SimulationSettings:
    """Integration and output settings."""

    dt: float = 0.01
    dt_descent: float = 0.05
    max_time: float = 1200.0
    stop_at_apogee: bool = False
    log_interval: float = 0.0


@dataclass(frozen=True)
class FlightModel:
    """Everything one flight needs."""

    rocket: Rocket
    environment: Environment
    settings: SimulationSettings = field(default_factory=SimulationSettings)
    source: str = ""
