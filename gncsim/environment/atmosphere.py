"""Air properties against altitude: the standard atmosphere and measured profiles.

Paper section III.C takes the speed of sound and the air density from the
International Standard Atmosphere (ISA). This module gives

* :func:`isa`, the ISO 2533 / U.S. Standard Atmosphere 1976 layers from
  −2 km to 86 km geometric altitude (the two standards agree below 32 km and
  use the same layer table up to 86 km);
* :class:`AtmosphereProfile`, a tabulated profile of pressure, temperature and
  horizontal wind against geometric altitude above sea level, as read from a
  weather file (:mod:`gncsim.environment.weather`) or built from the ISA by
  :func:`isa_profile`;
* :meth:`AtmosphereProfile.resample`, which puts a profile on the uniform
  altitude grid that the compiled plant indexes directly.

Conventions
-----------
* Altitudes are geometric, metres above mean sea level.
* Winds are the components *towards* East and North (m/s), the ENU frame of
  the paper.
* Density and speed of sound always come from pressure and temperature:
  ρ = P / (R T) and a = √(γ R T), with R = 287.05287 J/(kg·K) and γ = 1.4.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from gncsim.errors import GncsimInputError

__all__ = [
    "R_AIR",
    "GAMMA_AIR",
    "G0",
    "EARTH_RADIUS",
    "ISA_MIN_ALTITUDE",
    "ISA_MAX_ALTITUDE",
    "RESAMPLE_COLUMNS",
    "IsaState",
    "AtmosphereState",
    "AtmosphereGrid",
    "AtmosphereProfile",
    "geopotential_altitude",
    "geometric_altitude",
    "isa",
    "isa_profile",
]

R_AIR = 287.05287
"""Specific gas constant of dry air, J/(kg·K) (ISO 2533)."""
GAMMA_AIR = 1.4
"""Ratio of specific heats of air."""
G0 = 9.80665
"""Standard gravity, m/s², also the constant that turns geopotential into geopotential height."""
EARTH_RADIUS = 6_356_766.0
"""Nominal Earth radius of the U.S. Standard Atmosphere 1976 (r₀), m."""
ISA_MIN_ALTITUDE = -2000.0
"""Lowest geometric altitude :func:`isa` accepts, m."""
ISA_MAX_ALTITUDE = 86_000.0
"""Highest geometric altitude :func:`isa` accepts, m (84.852 km geopotential)."""

RESAMPLE_COLUMNS = ("pressure", "temperature", "density", "speed_of_sound", "wind_east", "wind_north")
"""Column order of :attr:`AtmosphereGrid.values`."""

# Layer table: base geopotential altitude (m) and temperature gradient (K/m).
_LAYER_BASE_H = np.array([-2000.0, 0.0, 11_000.0, 20_000.0, 32_000.0, 47_000.0, 51_000.0, 71_000.0])
_LAYER_LAPSE = np.array([-0.0065, -0.0065, 0.0, 0.0010, 0.0028, 0.0, -0.0028, -0.0020])
_T_SEA_LEVEL = 288.15
_P_SEA_LEVEL = 101_325.0


def _layer_step(t_base: float, p_base: float, lapse: float, dh: np.ndarray | float):
    """Temperature and pressure a geopotential distance ``dh`` above a layer base."""
    t = t_base + lapse * dh
    if lapse == 0.0:
        p = p_base * np.exp(-G0 * dh / (R_AIR * t_base))
    else:
        p = p_base * (t / t_base) ** (-G0 / (lapse * R_AIR))
    return t, p


def _build_layer_bases():
    """Temperature and pressure at each layer base, integrated up and down from sea level."""
    n = len(_LAYER_BASE_H)
    t_b = np.empty(n)
    p_b = np.empty(n)
    # index 1 is sea level
    t_b[1], p_b[1] = _T_SEA_LEVEL, _P_SEA_LEVEL
    t_b[0], p_b[0] = _layer_step(_T_SEA_LEVEL, _P_SEA_LEVEL, _LAYER_LAPSE[0], _LAYER_BASE_H[0])
    for i in range(2, n):
        t_b[i], p_b[i] = _layer_step(t_b[i - 1], p_b[i - 1], _LAYER_LAPSE[i - 1], _LAYER_BASE_H[i] - _LAYER_BASE_H[i - 1])
    return t_b, p_b


_LAYER_BASE_T, _LAYER_BASE_P = _build_layer_bases()


class AtmosphereState(NamedTuple):
    """Air properties at one or more altitudes (arrays of the altitudes' shape).

    Attributes
    ----------
    pressure, temperature, density, speed_of_sound : ndarray
        Static pressure (Pa), static temperature (K), density (kg/m³), speed of sound (m/s).
    wind_east, wind_north : ndarray
        Wind components the air moves toward, m/s.
    """

    pressure: np.ndarray
    """Static pressure, Pa."""
    temperature: np.ndarray
    """Static temperature, K."""
    density: np.ndarray
    """Density, kg/m³."""
    speed_of_sound: np.ndarray
    """Speed of sound, m/s."""
    wind_east: np.ndarray
    """Wind towards East, m/s."""
    wind_north: np.ndarray
    """Wind towards North, m/s."""


class IsaState(NamedTuple):
    """Standard-atmosphere properties returned by :func:`isa`.

    Attributes
    ----------
    temperature, pressure, density, speed_of_sound : ndarray
        Temperature (K), pressure (Pa), density (kg/m³), speed of sound (m/s).
    """

    temperature: np.ndarray
    """Temperature, K."""
    pressure: np.ndarray
    """Pressure, Pa."""
    density: np.ndarray
    """Density, kg/m³."""
    speed_of_sound: np.ndarray
    """Speed of sound, m/s."""


def geopotential_altitude(altitude_m, radius: float = EARTH_RADIUS):
    """Geopotential altitude of a geometric altitude.

    Parameters
    ----------
    altitude_m : float or array_like
        Geometric altitude, m.
    radius : float, optional
        Earth radius, m (U.S. Standard Atmosphere 1976 r₀ by default).

    Returns
    -------
    float or ndarray
        H = r z / (r + z), m.
    """
    z = np.asarray(altitude_m, dtype=float)
    return radius * z / (radius + z)


def geometric_altitude(geopotential_m, radius: float = EARTH_RADIUS):
    """Geometric altitude of a geopotential altitude, the inverse of :func:`geopotential_altitude`.

    Parameters
    ----------
    geopotential_m : float or array_like
        Geopotential altitude H, m (for ERA5: geopotential / g₀).
    radius : float, optional
        Earth radius, m.

    Returns
    -------
    float or ndarray
        z = r H / (r − H), m.
    """
    h = np.asarray(geopotential_m, dtype=float)
    return radius * h / (radius - h)


def isa(altitude_m) -> IsaState:
    """International Standard Atmosphere at geometric altitudes.

    The ISO 2533 / U.S. Standard Atmosphere 1976 layer model: temperature is
    linear in *geopotential* altitude within each layer, pressure follows the
    hydrostatic layer formula (exponential in isothermal layers, a power law
    elsewhere), density is P/(R T) and speed of sound √(γ R T). The layer from
    0 km down to −2 km continues the troposphere gradient. This is the model of
    MATLAB's ``atmosisa`` that paper section III.C uses.

    Parameters
    ----------
    altitude_m : float or array_like
        Geometric altitude above mean sea level, m, within [−2000, 86000].

    Returns
    -------
    IsaState
        ``(temperature [K], pressure [Pa], density [kg/m³], speed_of_sound [m/s])``,
        each a float array of the input's shape.

    Raises
    ------
    ValueError
        If an altitude is not finite or is outside [−2 km, 86 km].

    Examples
    --------
    Sea level and the tropopause (11 km geometric):

    >>> s = isa([0.0, 11000.0])
    >>> s.temperature.round(2).tolist(), s.pressure.round(0).tolist(), s.density.round(4).tolist()
    ([288.15, 216.77], [101325.0, 22700.0], [1.225, 0.3648])
    """
    z = np.asarray(altitude_m, dtype=float)
    if not np.all(np.isfinite(z)):
        raise ValueError("isa: altitudes must be finite")
    if z.size and (z.min() < ISA_MIN_ALTITUDE - 1e-6 or z.max() > ISA_MAX_ALTITUDE + 1e-6):
        raise ValueError(
            f"isa: altitude outside the standard atmosphere's range "
            f"[{ISA_MIN_ALTITUDE:g}, {ISA_MAX_ALTITUDE:g}] m: {z.min():g} .. {z.max():g} m"
        )
    h = geopotential_altitude(z)
    layer = np.clip(np.searchsorted(_LAYER_BASE_H, h, side="right") - 1, 0, len(_LAYER_BASE_H) - 1)
    h_b = _LAYER_BASE_H[layer]
    t_b = _LAYER_BASE_T[layer]
    p_b = _LAYER_BASE_P[layer]
    lapse = _LAYER_LAPSE[layer]
    dh = h - h_b
    t = t_b + lapse * dh
    iso = lapse == 0.0
    safe_lapse = np.where(iso, 1.0, lapse)
    p_grad = p_b * (t / t_b) ** (-G0 / (safe_lapse * R_AIR))
    p_iso = p_b * np.exp(-G0 * dh / (R_AIR * t_b))
    p = np.where(iso, p_iso, p_grad)
    rho = p / (R_AIR * t)
    a = np.sqrt(GAMMA_AIR * R_AIR * t)
    return IsaState(t, p, rho, a)


def _as_profile_array(name: str, value) -> np.ndarray:
    arr = np.array(value, dtype=float).reshape(-1) if np.ndim(value) <= 1 else None
    if arr is None:
        raise GncsimInputError("must be a one-dimensional sequence of numbers", field=name)
    if not np.all(np.isfinite(arr)):
        raise GncsimInputError("contains a value that is not a finite number", field=name)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class AtmosphereGrid:
    """An atmosphere profile sampled on a uniform altitude grid.

    The compiled plant finds the row of altitude z as ``(z - z0) / dz``.

    Parameters
    ----------
    z0 : float
        Altitude of the first row, m above sea level.
    dz : float
        Grid spacing, m.
    values : ndarray, shape (n, 6)
        Columns in the order of :data:`RESAMPLE_COLUMNS`: pressure (Pa),
        temperature (K), density (kg/m³), speed_of_sound (m/s),
        wind_east (m/s), wind_north (m/s).
    columns : tuple of str
        Names of the columns of ``values``.
    """

    z0: float
    dz: float
    values: np.ndarray
    columns: tuple[str, ...] = RESAMPLE_COLUMNS

    @property
    def altitude(self) -> np.ndarray:
        """Altitudes of the rows, m: ``z0 + dz * arange(n)``."""
        return self.z0 + self.dz * np.arange(self.values.shape[0])

    def column(self, name: str) -> np.ndarray:
        """One column of :attr:`values` by name (one of :data:`RESAMPLE_COLUMNS`)."""
        return self.values[:, self.columns.index(name)]


@dataclass(frozen=True, eq=False)
class AtmosphereProfile:
    """Pressure, temperature and wind against geometric altitude.

    Density and speed of sound are not given: they are computed from pressure
    and temperature, ρ = P/(R T) and a = √(γ R T), so that the four air
    properties always agree.

    Parameters
    ----------
    altitude : array_like, shape (n,)
        Geometric altitude, m above sea level, strictly ascending, n ≥ 2.
    pressure : array_like, shape (n,)
        Static pressure, Pa, > 0.
    temperature : array_like, shape (n,)
        Static temperature, K, > 0.
    wind_east, wind_north : array_like, shape (n,)
        Horizontal wind towards East and towards North, m/s.
    source : str, optional
        Where the profile came from (a file and what was taken from it).

    Attributes
    ----------
    density : ndarray
        P / (R T), kg/m³.
    speed_of_sound : ndarray
        √(γ R T), m/s.

    Notes
    -----
    Between the rows, temperature and wind are linear in altitude and pressure
    is linear in log P (exact for an isothermal layer). Outside the rows
    (:meth:`at` and :meth:`resample` with ``extrapolation="isa"``, the default)
    temperature keeps its offset from the ISA at the end row, pressure keeps
    its ratio to the ISA at the end row, and the wind holds its end value. A
    weather profile that stops at 600 hPa (about 4.2 km) thus continues with a
    standard lapse rate instead of with a constant density. Beyond the ISA's
    range (−2 km … 86 km) all values are held. ``extrapolation="hold"`` holds
    every end value instead.
    """

    altitude: np.ndarray
    pressure: np.ndarray
    temperature: np.ndarray
    wind_east: np.ndarray
    wind_north: np.ndarray
    source: str = ""
    density: np.ndarray = field(init=False, repr=False)
    speed_of_sound: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        names = ("altitude", "pressure", "temperature", "wind_east", "wind_north")
        arrays = {name: _as_profile_array(name, getattr(self, name)) for name in names}
        n = arrays["altitude"].size
        for name, arr in arrays.items():
            if arr.size != n:
                raise GncsimInputError(f"has {arr.size} values but altitude has {n}", field=name)
        if n < 2:
            raise GncsimInputError("a profile needs at least two altitudes", field="altitude")
        dz = np.diff(arrays["altitude"])
        if np.any(dz <= 0):
            i = int(np.argmax(dz <= 0))
            raise GncsimInputError(
                f"must be strictly ascending: {arrays['altitude'][i]:g} m is followed by "
                f"{arrays['altitude'][i + 1]:g} m",
                field="altitude",
            )
        for name in ("pressure", "temperature"):
            if np.any(arrays[name] <= 0):
                raise GncsimInputError(f"must be positive, found {arrays[name].min():g}", field=name)
        for name, arr in arrays.items():
            object.__setattr__(self, name, arr)
        rho = arrays["pressure"] / (R_AIR * arrays["temperature"])
        a = np.sqrt(GAMMA_AIR * R_AIR * arrays["temperature"])
        rho.setflags(write=False)
        a.setflags(write=False)
        object.__setattr__(self, "density", rho)
        object.__setattr__(self, "speed_of_sound", a)

    @property
    def z_min(self) -> float:
        """Lowest altitude of the profile, m."""
        return float(self.altitude[0])

    @property
    def z_max(self) -> float:
        """Highest altitude of the profile, m."""
        return float(self.altitude[-1])

    def at(self, altitude, *, extrapolation: str = "isa") -> AtmosphereState:
        """Air properties and wind at geometric altitudes.

        Parameters
        ----------
        altitude : float or array_like
            Geometric altitude, m above sea level.
        extrapolation : {"isa", "hold"}, optional
            Outside the profile: follow the ISA's shape from the end row
            (default) or hold the end values (see the class notes).

        Returns
        -------
        AtmosphereState
            Pressure, temperature, density, speed of sound, wind east and
            north, each of the input's shape.
        """
        if extrapolation not in ("isa", "hold"):
            raise ValueError(f"extrapolation must be 'isa' or 'hold', not {extrapolation!r}")
        z = np.asarray(altitude, dtype=float)
        zc = np.clip(z, self.altitude[0], self.altitude[-1])
        t = np.interp(zc, self.altitude, self.temperature)
        p = np.exp(np.interp(zc, self.altitude, np.log(self.pressure)))
        u = np.interp(zc, self.altitude, self.wind_east)
        v = np.interp(zc, self.altitude, self.wind_north)
        if extrapolation == "isa":
            outside = z != zc
            if np.any(outside):
                ze = np.clip(z, ISA_MIN_ALTITUDE, ISA_MAX_ALTITUDE)
                zce = np.clip(zc, ISA_MIN_ALTITUDE, ISA_MAX_ALTITUDE)
                s_far = isa(ze)
                s_end = isa(zce)
                t = np.where(outside, t + (s_far.temperature - s_end.temperature), t)
                p = np.where(outside, p * (s_far.pressure / s_end.pressure), p)
        rho = p / (R_AIR * t)
        a = np.sqrt(GAMMA_AIR * R_AIR * t)
        return AtmosphereState(p, t, rho, a, u, v)

    def resample(self, z_min: float, z_max: float, dz: float, *, extrapolation: str = "isa") -> AtmosphereGrid:
        """Sample the profile on a uniform altitude grid for the compiled plant.

        Parameters
        ----------
        z_min, z_max : float
            Altitude range to cover, m above sea level, z_max > z_min. It may
            reach outside the profile (see :meth:`at` for the values there).
        dz : float
            Grid spacing, m, > 0. The grid is ``z_min + dz * k`` for
            k = 0 … n−1, with n the smallest count whose last row reaches z_max.
        extrapolation : {"isa", "hold"}, optional
            Passed to :meth:`at`.

        Returns
        -------
        AtmosphereGrid
            Rows at the grid altitudes; columns :data:`RESAMPLE_COLUMNS`.
        """
        if not (np.isfinite(z_min) and np.isfinite(z_max) and z_max > z_min):
            raise ValueError(f"resample: need z_max > z_min, got {z_min!r} .. {z_max!r}")
        if not (np.isfinite(dz) and dz > 0):
            raise ValueError(f"resample: dz must be positive, got {dz!r}")
        n = int(np.ceil((z_max - z_min) / dz - 1e-9)) + 1
        z = z_min + dz * np.arange(n)
        s = self.at(z, extrapolation=extrapolation)
        values = np.column_stack([getattr(s, name) for name in RESAMPLE_COLUMNS])
        values.setflags(write=False)
        return AtmosphereGrid(float(z_min), float(dz), values)


def isa_profile(z_min: float = ISA_MIN_ALTITUDE, z_max: float = ISA_MAX_ALTITUDE, dz: float = 100.0) -> AtmosphereProfile:
    """The ISA as an :class:`AtmosphereProfile` with zero wind.

    Parameters
    ----------
    z_min, z_max : float, optional
        Altitude range, m, within [−2 km, 86 km].
    dz : float, optional
        Row spacing, m. The last row is at z_max exactly, and the layer
        boundaries (11, 20, 32, 47, 51, 71 km geopotential) are added as rows.

    Returns
    -------
    AtmosphereProfile
        Pressure and temperature of :func:`isa`, wind zero, source ``"ISA"``.
        Between rows, log-linear pressure and linear temperature reproduce the
        ISA to 1e-5 relative for dz = 100 m (2e-4 for dz = 500 m).
    """
    if not (z_max > z_min) or dz <= 0:
        raise ValueError(f"isa_profile: need z_max > z_min and dz > 0, got {z_min!r}, {z_max!r}, {dz!r}")
    n = int(np.ceil((z_max - z_min) / dz - 1e-9)) + 1
    z = np.linspace(z_min, z_max, max(n, 2))
    kinks = geometric_altitude(_LAYER_BASE_H[2:])
    z = np.union1d(z, kinks[(kinks > z_min) & (kinks < z_max)])
    s = isa(z)
    zeros = np.zeros_like(z)
    return AtmosphereProfile(z, s.pressure, s.temperature, zeros, zeros, source="ISA (ISO 2533 / US 1976)")
