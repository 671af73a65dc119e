"""Inertial measurement unit: gyroscope, eq. (22), and accelerometer, eqs. (23)–(24), at a mounting point.

Lever-arm convention (the paper's eq. (23) is written for the opposite sign of r and
omits two terms; this module implements the rigid-body kinematics it stands for):

* ``r`` is the vector **from the current CG to the IMU**, body frame, m. With body x
  out of the nose and stations positive aft, r = (x_cg − station, offset_y, offset_z).
* The IMU is fixed in the structure and the CG moves in it as propellant burns, so r
  changes in the body frame at ṙ = (ẋ_cg, 0, 0) (ẋ_cg the rate of the CG's station).
* The inertial acceleration of the IMU is a_CG + ω̇×r + ω×(ω×r) + 2 ω×ṙ + r̈. Gravity
  is uniform, so the specific force at the IMU is

      f_IMU = f_CG + ω̇×r + ω×(ω×r) + 2 ω×ṙ,

  with f_CG the specific force at the CG (:attr:`PlantTruth.specific_force_body`).
  ω×(ω×r) is the centripetal term (−ω²r for a spin perpendicular to r), ω̇×r the
  tangential term, 2 ω×ṙ the Coriolis term of the moving CG (the paper's ω×v_CG with
  its factor 2). r̈ (the CG's acceleration along the body, the rate of change of the
  CG travel rate) is left out: it is non-zero only where the mass flow changes.

Sensor errors then follow eq. (22) and eq. (24): ``diag(1 + SF)·x + b + σ·η`` with
σ = ARW/√Δt (or VRW/√Δt), Δt the output period, η ~ N(0, I), plus an optional bias
instability (a first-order Gauss–Markov bias of standard deviation ``bias_instability``
and correlation time ``bias_correlation_time_s``), the measurement range (saturation:
an output is clipped to ±range) and the resolution (rounded to its multiple).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...flight.truth import TRUTH_COLUMNS, PlantTruth, truth_block
from ..messages import ImuSample
from . import kernels as K
from .base import ERROR_STATE, N_ERROR_STATE, PerFlight, SensorBlock, cross, per_flight

__all__ = ["InertialErrors", "Imu", "lever_arm", "imu_specific_force", "DEG", "SQRT_HOUR"]

#: Where :func:`~.kernels.imu_sample_block` finds ω_B, ω̇_B, f_CG, x_cg and ẋ_cg in the truth block.
_TRUTH_COLUMNS = np.array([TRUTH_COLUMNS[f] for f in ("omega_body", "omega_dot_body", "specific_force_body", "xcg",
                                                        "xcg_rate")], dtype=np.int64)

DEG = math.pi / 180.0
"""One degree, rad."""
SQRT_HOUR = 60.0
"""√(3600 s): a random walk per √h is this times the same walk per √s."""


def _triple(value, what: str) -> np.ndarray:
    """A per-axis parameter: three numbers (one number for all axes), or (N, 3) / a PerFlight (N,) per flight."""
    if isinstance(value, PerFlight) and value.ndim == 1:
        a = PerFlight.of(np.broadcast_to(np.asarray(value)[:, None], (value.shape[0], 3)))
    else:
        a = np.asarray(value, dtype=float)
        if a.ndim == 0 or a.shape == (1,):
            a = np.broadcast_to(a.reshape(()), (3,)).astype(float)
    if not (a.shape == (3,) or (a.ndim == 2 and a.shape[1] == 3)) or not np.all(np.isfinite(a)):
        raise ValueError(f"{what} must be a finite number or three numbers (or one triple per flight), got {value!r}")
    return a


def _scalar(value):
    """A scalar parameter: a float, or one value per flight (a PerFlight (N,) array)."""
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        return float(a)
    return PerFlight.of(a.reshape(-1))


@dataclass(frozen=True)
class InertialErrors:
    """Error parameters of one triad (gyroscope or accelerometer), in SI units.

    Attributes
    ----------
    scale_factor : ndarray (3,)
        SF of eq. (22) / eq. (24), dimensionless.
    bias : ndarray (3,)
        Constant bias b: rad/s or m/s².
    random_walk : ndarray (3,)
        ARW in rad/√s or VRW in m/s/√s (the noise density).
    bias_instability : ndarray (3,)
        Standard deviation of the Gauss–Markov bias: rad/s or m/s² (0: none).
    bias_correlation_time : float
        Correlation time of that bias, s.
    range : float
        Saturation limit of every axis: rad/s or m/s² (inf: none).
    resolution : float
        Output quantum: rad/s or m/s² (0: none).
    """

    scale_factor: np.ndarray
    bias: np.ndarray
    random_walk: np.ndarray
    bias_instability: np.ndarray
    bias_correlation_time: float = 300.0
    range: float = math.inf
    resolution: float = 0.0

    def __post_init__(self):
        for f in ("scale_factor", "bias", "random_walk", "bias_instability"):
            object.__setattr__(self, f, _triple(getattr(self, f), f))
        for f in ("bias_correlation_time", "range", "resolution"):
            object.__setattr__(self, f, _scalar(getattr(self, f)))
        if np.any(self.random_walk < 0) or np.any(self.bias_instability < 0):
            raise ValueError("noise densities and bias instabilities must not be negative")
        if (not np.all(self.bias_correlation_time > 0) or not np.all(self.range > 0)
                or np.any(self.resolution < 0) or np.any(np.isnan(self.range))):
            raise ValueError("the correlation time and range must be positive and the resolution not negative")

    @classmethod
    def gyro(cls, *, scale_factor=0.0, bias_deg_per_s=0.0, arw_deg_per_rt_h=0.0, bias_instability_deg_per_h=0.0,
             bias_correlation_time_s=300.0, range_deg_per_s=math.inf, resolution_deg_per_s=0.0) -> "InertialErrors":
        """Gyroscope errors from data-sheet units: °/s, °/√h, °/h."""
        return cls(_triple(scale_factor, "scale_factor"), _triple(bias_deg_per_s, "bias") * DEG,
                   _triple(arw_deg_per_rt_h, "arw") * DEG / SQRT_HOUR,
                   _triple(bias_instability_deg_per_h, "bias_instability") * DEG / 3600.0,
                   _scalar(bias_correlation_time_s), _scalar(range_deg_per_s) * DEG,
                   _scalar(resolution_deg_per_s) * DEG)

    @classmethod
    def accelerometer(cls, *, scale_factor=0.0, bias_mps2=0.0, vrw_mps_per_rt_h=0.0, bias_instability_mps2=0.0,
                      bias_correlation_time_s=300.0, range_mps2=math.inf, resolution_mps2=0.0) -> "InertialErrors":
        """Accelerometer errors from data-sheet units: m/s², m/s/√h."""
        return cls(_triple(scale_factor, "scale_factor"), _triple(bias_mps2, "bias"),
                   _triple(vrw_mps_per_rt_h, "vrw") / SQRT_HOUR, _triple(bias_instability_mps2, "bias_instability"),
                   _scalar(bias_correlation_time_s), _scalar(range_mps2), _scalar(resolution_mps2))

    def white_sigma(self, period: float) -> np.ndarray:
        """Standard deviation of the white noise of one sample, ``random_walk / √Δt`` (eqs. (22), (24))."""
        return self.random_walk / math.sqrt(period)

    def coefficients(self, period: float, n: int) -> np.ndarray:
        """The per-flight coefficient block (n, 7, 3) of :func:`gncsim.gnc.sensors.kernels.imu_sample`."""
        c = np.empty((n, K.IMU_N_COEF, 3))
        c[:, K.IMU_GAIN] = per_flight(1.0 + self.scale_factor, (3,), n, "scale_factor")
        c[:, K.IMU_BIAS] = per_flight(self.bias, (3,), n, "bias")
        c[:, K.IMU_SIGMA] = per_flight(self.white_sigma(period), (3,), n, "random_walk")
        c[:, K.IMU_BIAS_INSTABILITY] = per_flight(self.bias_instability, (3,), n, "bias_instability")
        c[:, K.IMU_CORRELATION_TIME] = per_flight(self.bias_correlation_time, (3,), n, "bias_correlation_time")
        c[:, K.IMU_RANGE] = per_flight(self.range, (3,), n, "range")
        c[:, K.IMU_RESOLUTION] = per_flight(self.resolution, (3,), n, "resolution")
        return c


def lever_arm(xcg: np.ndarray, station: float, offset) -> np.ndarray:
    """The vector from the CG to a point at ``station`` with lateral ``offset`` (y, z), body frame, (N, 3), m."""
    xcg = np.asarray(xcg, dtype=float)
    r = np.empty(xcg.shape + (3,))
    r[..., 0] = xcg - station
    r[..., 1] = offset[0]
    r[..., 2] = offset[1]
    return r


def imu_specific_force(truth: PlantTruth, station: float, offset=(0.0, 0.0)) -> np.ndarray:
    """True specific force at an IMU fixed at ``station`` (and lateral ``offset``), eq. (23), body frame, m/s².

    f_IMU = f_CG + ω̇×r + ω×(ω×r) + 2 ω×ṙ, r from the current CG to the IMU and
    ṙ = (ẋ_cg, 0, 0) (module docstring: the convention and its derivation).

    Parameters
    ----------
    truth : PlantTruth
        The plant's truth (the batch).
    station : float
        IMU station, m from the nose tip.
    offset : (float, float)
        Lateral position of the IMU in body y and z, m.

    Returns
    -------
    ndarray (N, 3)
    """
    r = lever_arm(truth.xcg, station, offset)
    r_dot = np.zeros_like(r)
    r_dot[:, 0] = truth.xcg_rate
    w = truth.omega_body
    return truth.specific_force_body + cross(truth.omega_dot_body, r) + cross(w, cross(w, r) + 2.0 * r_dot)


class Imu(SensorBlock):
    """A strapdown IMU: gyroscope (eq. (22)) and accelerometer (eqs. (23)–(24)) at one mounting point.

    Parameters
    ----------
    name : str
        Block name.
    rate_hz : float
        Output rate, Hz (the Δt of eqs. (22) and (24) is its period).
    station : float
        Mounting station, m from the nose tip.
    offset : (float, float)
        Lateral mounting position in body y and z, m.
    gyro, accelerometer : InertialErrors or dict
        Errors of each triad (a dict holds the keyword arguments of :meth:`InertialErrors.gyro` /
        :meth:`InertialErrors.accelerometer`, in data-sheet units). Every error may be given per flight
        ((N, 3) for a triad, (N,) for the correlation time, range and resolution).

    Notes
    -----
    Under the parachute the loop reads the IMU at 10 Hz (every tenth sample of a 100 Hz IMU; the noise
    stays that of its own period): the 3-DOF descent has no attitude (body axes = ENU, ω = 0), so the
    gyro reads only its errors and the accelerometer the canopy's drag.
    seed : int or sequence of int
        The flights' seeds (:class:`~gncsim.gnc.sensors.base.SensorBlock`).
    """

    inputs = {"truth": PlantTruth}
    outputs = {"imu": ImuSample}
    measurement_size = 6

    def __init__(self, name: str = "imu", rate_hz: float = 100.0, *, station: float, offset=(0.0, 0.0),
                 gyro=None, accelerometer=None, seed=0, sources=None):
        super().__init__(name, rate_hz, seed=seed, sources=sources)
        self.station = float(station)
        self.offset = tuple(float(v) for v in offset)
        if len(self.offset) != 2:
            raise ValueError("offset is (y, z), m")
        self.gyro = gyro if isinstance(gyro, InertialErrors) else InertialErrors.gyro(**(gyro or {}))
        self.accelerometer = (accelerometer if isinstance(accelerometer, InertialErrors)
                              else InertialErrors.accelerometer(**(accelerometer or {})))

    def _reset_state(self, n):
        walks = {}
        for key, e in (("gyro", self.gyro), ("accel", self.accelerometer)):
            if np.any(e.bias_instability > 0):
                walks[key] = np.ascontiguousarray(self.noise.normal(3) * e.bias_instability, dtype=float)
        self._bias_walk = walks
        self._walks = (walks.get("gyro", np.zeros((n, 3))), walks.get("accel", np.zeros((n, 3))))
        self._has_walk = ("gyro" in walks, "accel" in walks)
        self._coef = (self.gyro.coefficients(self.period, n), self.accelerometer.coefficients(self.period, n))
        self._eta = self.noise.stream(6 + 3 * len(walks))
        self._last_t = None

    def step(self, t, inputs):
        """One sample of both triads for every flight (one compiled call, :func:`~.kernels.imu_sample`)."""
        truth = inputs["truth"]
        dt = self.period if self._last_t is None else max(t - self._last_t, 0.0)
        self._last_t = t
        out = np.empty((self.n, 6))
        block = truth_block(truth)
        if block is not None:  # the flight loop's truth: one compiled call reads it
            K.imu_sample_block(block, _TRUTH_COLUMNS, self.station, self.offset[0], self.offset[1], *self._coef,
                               self._eta.next(), *self._walks, *self._has_walk, dt, out)
        else:
            K.imu_sample(truth.omega_body, truth.omega_dot_body, truth.specific_force_body, truth.xcg, truth.xcg_rate,
                         self.station, self.offset[0], self.offset[1], self._coef[0], self._coef[1], self._eta.next(),
                         self._walks[0], self._walks[1], "gyro" in self._bias_walk, "accel" in self._bias_walk, dt, out)
        return {"imu": ImuSample(t, out[:, :3], out[:, 3:])}

    def measurement_covariance(self) -> np.ndarray:
        """R of one sample: diag(σ_g², σ_a²) of the white noise, (6, 6), (rad/s)² and (m/s²)²; (N, 6, 6) per flight."""
        s = np.concatenate(np.broadcast_arrays(self.gyro.white_sigma(self.period),
                                               self.accelerometer.white_sigma(self.period)), axis=-1) ** 2
        if s.ndim == 1:
            return np.diag(s)
        return s[:, :, None] * np.eye(6)

    def observation_matrix(self) -> np.ndarray:
        """H (6, 15): the sample's sensitivity to the error state, the gyro and accelerometer bias errors."""
        h = np.zeros((6, N_ERROR_STATE))
        h[0:3, ERROR_STATE["gyro_bias"]] = np.eye(3)
        h[3:6, ERROR_STATE["accel_bias"]] = np.eye(3)
        return h

    def process_noise_density(self) -> np.ndarray:
        """Spectral densities (ARW², VRW²) the filter's propagation uses: (6,), rad²/s and m²/s³; (N, 6) per flight."""
        return np.concatenate(np.broadcast_arrays(self.gyro.random_walk, self.accelerometer.random_walk), axis=-1) ** 2
