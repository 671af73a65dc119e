"""Three-axis magnetometer, eqs. (25)–(26), with the Earth field of the World Magnetic Model.

The true field at the flight: its ENU position (from the launch point) is converted to
geodetic latitude, longitude and height on WGS-84 (``pymap3d.enu2geodetic``), the World
Magnetic Model (``pygeomag``, the coefficient set whose 5-year epoch holds the launch
date: WMM2010, 2015, 2020 or 2025) gives the field in North-East-Down, which is turned into
ENU, (E, N, U) = (Y, X, −Z), and rotated into the body with C_BI(q_IB) of eq. (6).

Eq. (25): m = S_I⁻¹ (m_E + m_e) + b_HI + m_i, with S_I the soft-iron matrix, b_HI the
hard-iron bias, m_e an external disturbance (a constant body-frame field here, e.g. from
the avionics) and m_i white noise of standard deviation σ. Eq. (26), the compensation a flight
computer applies: m_c = S_I (m − b_HI), which returns m_E + m_e + S_I m_i.

The model is evaluated once per cell of ``field_grid_m`` (default 50 m) that a flight
visits and held inside it: the field changes by about 0.02 nT/m with height, so the
held value is within 1 nT of the exact one.
"""

from __future__ import annotations

import datetime as dt
import math
from pathlib import Path

import numpy as np

from ...flight.truth import PlantTruth
from ..messages import MagnetometerSample
from . import kernels as K
from .base import ERROR_STATE, N_ERROR_STATE, PerFlight, SensorBlock, dcm_bi_batch, per_flight, skew

__all__ = ["WMM_EPOCHS", "decimal_year", "magnetic_model_for", "check_magnetic_model", "WorldMagneticField",
           "Magnetometer", "compensate", "distort"]

#: Coefficient files of pygeomag and the years they are valid for (each model is valid 5 years).
WMM_EPOCHS = ((2010.0, "WMM_2010.COF"), (2015.0, "WMM_2015v2.COF"), (2020.0, "WMM_2020.COF"),
              (2025.0, "WMM_2025.COF"))
_ALT_RANGE_KM = (-1.0, 850.0)
_MODELS: dict = {}  # pygeomag models by coefficient file
_CELLS: dict = {}  # the World Magnetic Model field of each visited cell, by site, date, grid and model


def decimal_year(date: dt.datetime) -> float:
    """The date as a decimal year (2019-06-20T12:00Z → 2019.4664)."""
    if date.tzinfo is not None:
        date = date.astimezone(dt.timezone.utc).replace(tzinfo=None)
    start = dt.datetime(date.year, 1, 1)
    end = dt.datetime(date.year + 1, 1, 1)
    return date.year + (date - start).total_seconds() / (end - start).total_seconds()


def magnetic_model_for(date: dt.datetime) -> str:
    """The pygeomag coefficient file whose epoch holds ``date``.

    Raises
    ------
    ValueError
        If the date is outside every model's life span (before 2010 or from 2030).
    """
    year = decimal_year(date)
    for epoch, name in WMM_EPOCHS:
        if epoch <= year < epoch + 5.0:
            return name
    first, last = WMM_EPOCHS[0][0], WMM_EPOCHS[-1][0] + 5.0
    raise ValueError(f"the launch date {date.isoformat()} is outside the World Magnetic Model "
                     f"({first:.0f}-01-01 to {last:.0f}-01-01)")


def check_magnetic_model(latitude: float, longitude: float, elevation: float, date: dt.datetime | None) -> None:
    """Refuse a site or date the World Magnetic Model does not cover (raises ValueError naming what is wrong)."""
    if date is None:
        raise ValueError("a magnetometer needs the launch date (environment.site.date) for the World Magnetic Model")
    magnetic_model_for(date)
    if not -90.0 <= latitude <= 90.0:
        raise ValueError(f"latitude {latitude} is outside [-90, 90]")
    h = elevation / 1000.0
    if not _ALT_RANGE_KM[0] <= h <= _ALT_RANGE_KM[1]:
        raise ValueError(f"the site elevation {elevation} m is outside the World Magnetic Model (-1 km to 850 km)")


class WorldMagneticField:
    """The Earth's field at positions around a launch site (ENU, nT), from pygeomag.

    Parameters
    ----------
    latitude, longitude : float
        Launch site, degrees (geodetic, WGS-84).
    elevation : float
        Launch point height, m (the ENU origin; taken as the height on the ellipsoid).
    date : datetime
        Launch date (UTC).
    grid_m : float
        Cell size within which the field is held, m.
    """

    def __init__(self, latitude: float, longitude: float, elevation: float, date: dt.datetime, grid_m: float = 50.0):
        from pygeomag import GeoMag

        check_magnetic_model(latitude, longitude, elevation, date)
        self.latitude, self.longitude, self.elevation = float(latitude), float(longitude), float(elevation)
        self.year = decimal_year(date)
        self.grid_m = float(grid_m)
        name = magnetic_model_for(date)
        if name not in _MODELS:
            _MODELS[name] = GeoMag(coefficients_file=str(Path("wmm") / name))
        self._model = _MODELS[name]
        # the held values of the cells, shared by every sensor of the same site, date and grid in the process
        key = (self.latitude, self.longitude, self.elevation, self.year, self.grid_m, name)
        self._cache: dict[tuple[int, int, int], tuple] = _CELLS.setdefault(key, {})

    def at_geodetic(self, latitude: float, longitude: float, height_m: float) -> np.ndarray:
        """The field (E, N, U), nT, at a geodetic position."""
        h_km = min(max(height_m / 1000.0, _ALT_RANGE_KM[0]), _ALT_RANGE_KM[1])
        r = self._model.calculate(glat=float(latitude), glon=float(longitude), alt=h_km, time=self.year)
        return np.array([r.y, r.x, -r.z])

    def at_enu(self, east: float, north: float, up: float) -> np.ndarray:
        """The field (E, N, U), nT, at an ENU point from the launch point (up: height above it), m."""
        import pymap3d

        lat, lon, h = pymap3d.enu2geodetic(east, north, up, self.latitude, self.longitude, self.elevation)
        return self.at_geodetic(float(lat), float(lon), float(h))

    def field_enu(self, position_enu: np.ndarray) -> np.ndarray:
        """The field at every position (N, 3) (ENU from the launch point, z above sea level), nT, (N, 3)."""
        g, elevation, cache = self.grid_m, self.elevation, self._cache
        if position_enu.shape[0] > 2:  # the cells of a batch at once (np.rint rounds half to even, as round)
            cells = np.rint((position_enu - [0.0, 0.0, elevation]) / g).astype(np.int64).tolist()
        else:
            cells = [(round(e / g), round(n / g), round((z - elevation) / g)) for e, n, z in position_enu.tolist()]
        rows = []
        for key in cells:
            key = tuple(key)
            b = cache.get(key)
            if b is None:
                b = tuple(self.at_enu(key[0] * g, key[1] * g, key[2] * g).tolist())
                cache[key] = b
            rows.append(b)
        return np.array(rows, dtype=float).reshape(-1, 3)


def _vector(value, what: str) -> np.ndarray:
    """A body-axis vector parameter: one number for all axes, three numbers, or (N, 3) / PerFlight (N,) per flight."""
    a = np.asarray(value, dtype=float)
    if isinstance(value, PerFlight) and a.ndim == 1:
        return PerFlight.of(np.broadcast_to(a[:, None], (a.shape[0], 3)))
    if a.ndim == 0 or a.shape == (1,):
        return np.full(3, float(a.reshape(())))
    if a.shape == (3,) or (a.ndim == 2 and a.shape[1] == 3):
        return a.copy()
    raise ValueError(f"{what} must be one number, three numbers or one triple per flight, got shape {a.shape}")


def distort(field_body: np.ndarray, soft_iron: np.ndarray, hard_iron: np.ndarray,
            disturbance: np.ndarray | None = None) -> np.ndarray:
    """Eq. (25) without its noise: S_I⁻¹ (m_E + m_e) + b_HI, for every row of ``field_body`` (N, 3), nT."""
    m = field_body if disturbance is None else field_body + disturbance
    return np.linalg.solve(soft_iron, m.T).T + hard_iron


def compensate(measured: np.ndarray, soft_iron: np.ndarray, hard_iron: np.ndarray) -> np.ndarray:
    """Eq. (26): m_c = S_I (m − b_HI), for every row of ``measured`` (N, 3), nT."""
    return (measured - hard_iron) @ np.asarray(soft_iron).T


class Magnetometer(SensorBlock):
    """A three-axis magnetometer, eq. (25), and its compensation, eq. (26).

    Parameters
    ----------
    name : str
        Block name.
    rate_hz : float
        Output rate, Hz.
    latitude, longitude, elevation : float
        Launch site (degrees, degrees, m).
    date : datetime
        Launch date (UTC), for the World Magnetic Model.
    soft_iron : (3, 3) array_like
        S_I (non-singular).
    hard_iron_nT : (3,) array_like
        b_HI, nT.
    disturbance_nT : (3,) array_like
        External field m_e, body frame, nT.
    noise_nT : float or (3,)
        σ of the white noise m_i, nT.
    resolution_nT : float
        Output quantum, nT (0: none).

        The soft-iron matrix may be given per flight (N, 3, 3), the vectors (N, 3), the noise and
        resolution (N,) (as :class:`~gncsim.gnc.sensors.base.PerFlight` for the noise).
    field_grid_m : float
        Cell size of the held World Magnetic Model field, m.
    seed : int or sequence of int
        The flights' seeds.
    """

    inputs = {"truth": PlantTruth}
    outputs = {"mag": MagnetometerSample}
    measurement_size = 3
    #: Silent under the parachute: the 3-DOF descent (eq. (16)) has no attitude to measure the field in.
    descent_rate_hz = 0.0

    def __init__(self, name: str = "mag", rate_hz: float = 50.0, *, latitude: float, longitude: float,
                 elevation: float, date: dt.datetime, soft_iron=None, hard_iron_nT=(0.0, 0.0, 0.0),
                 disturbance_nT=(0.0, 0.0, 0.0), noise_nT=0.0, resolution_nT: float = 0.0, field_grid_m: float = 50.0,
                 seed=0, sources=None):
        super().__init__(name, rate_hz, seed=seed, sources=sources)
        self.soft_iron = np.eye(3) if soft_iron is None else np.asarray(soft_iron, dtype=float)
        if self.soft_iron.shape[-2:] != (3, 3) or self.soft_iron.ndim > 3 or not np.all(np.isfinite(self.soft_iron)):
            raise ValueError(f"magnetometer {name!r}: soft_iron must be a finite 3x3 matrix")
        cond = np.max(np.linalg.cond(self.soft_iron))
        if cond > 1e8:
            raise ValueError(f"magnetometer {name!r}: the soft-iron matrix is singular (condition number "
                             f"{cond:.3g})")
        self.soft_iron_inverse = np.linalg.inv(self.soft_iron)
        self.hard_iron = _vector(hard_iron_nT, "hard_iron_nT")
        self.disturbance = _vector(disturbance_nT, "disturbance_nT")
        self.sigma = _vector(noise_nT, "noise_nT")
        r = np.asarray(resolution_nT, dtype=float)
        self.resolution = float(r) if r.ndim == 0 else r.reshape(-1)
        if np.any(self.sigma < 0) or np.any(self.resolution < 0):
            raise ValueError(f"magnetometer {name!r}: noise and resolution must not be negative")
        self.earth = WorldMagneticField(latitude, longitude, elevation, date, field_grid_m)

    def _reset_state(self, n):
        inv = self.soft_iron_inverse
        self._arrays = (per_flight(self.disturbance, (3,), n, "disturbance_nT"),
                        np.ascontiguousarray(np.broadcast_to(inv, (n, 3, 3)) if inv.ndim == 2 else inv, dtype=float),
                        per_flight(self.hard_iron, (3,), n, "hard_iron_nT"), per_flight(self.sigma, (3,), n, "noise_nT"),
                        per_flight(self.resolution, (), n, "resolution_nT"))
        if self._arrays[1].shape != (n, 3, 3):
            raise ValueError(f"magnetometer {self.name!r} has {self._arrays[1].shape[0]} soft-iron matrices for a "
                             f"batch of {n}")
        self._eta = self.noise.stream(3)

    def true_field_body(self, truth: PlantTruth) -> np.ndarray:
        """The Earth field in the body frame, C_BI m_E, nT, (N, 3)."""
        m_i = self.earth.field_enu(truth.position_enu)
        return np.einsum("nij,nj->ni", dcm_bi_batch(truth.quaternion), m_i)

    def step(self, t, inputs):
        """One raw (uncompensated) sample of eq. (25) for every flight (:func:`~.kernels.magnetometer_sample`)."""
        truth = inputs["truth"]
        out = np.empty((self.n, 3))
        d, inv, b, sigma, q = self._arrays
        K.magnetometer_sample(self.earth.field_enu(truth.position_enu), truth.quaternion, d, inv, b, sigma, q,
                              self._eta.next(), out)
        return {"mag": MagnetometerSample(t, out)}

    def compensate(self, measured: np.ndarray) -> np.ndarray:
        """Eq. (26) with this sensor's S_I and b_HI (per flight when they are)."""
        if self.soft_iron.ndim == 2:
            return compensate(measured, self.soft_iron, self.hard_iron)
        return np.einsum("nij,nj->ni", self.soft_iron, measured - self.hard_iron)

    def measurement_covariance(self) -> np.ndarray:
        """R (3, 3) of the compensated field: S_I diag(σ² + q²/12) S_Iᵀ, nT²; (N, 3, 3) when a term is per flight."""
        q = np.asarray(self.resolution, dtype=float)
        var = self.sigma ** 2 + (q[:, None] if q.ndim else q) ** 2 / 12.0
        if var.ndim == 1 and self.soft_iron.ndim == 2:
            return self.soft_iron @ np.diag(var) @ self.soft_iron.T
        d = var[..., :, None] * np.eye(3)
        return self.soft_iron @ d @ np.swapaxes(self.soft_iron, -1, -2)

    def observation_matrix(self, field_body_estimate: np.ndarray) -> np.ndarray:
        """H (N, 3, 15) of the compensated field: [m̂_B×] on the attitude error.

        The attitude error δθ is a small rotation of the body frame, C_BI = (I − [δθ×]) Ĉ_BI,
        so m_B = m̂_B + [m̂_B×] δθ.
        """
        m = np.atleast_2d(field_body_estimate)
        h = np.zeros((m.shape[0], 3, N_ERROR_STATE))
        h[:, :, ERROR_STATE["attitude"]] = skew(m)
        return h
