"""The ``sensors:`` and ``navigation:`` sections of the rocket file (strict, bounded, like the rest).

Each built-in sensor kind has its own key (at most one of each; a team with
more writes them under ``custom``). ``type`` is the registered block type
(:data:`gncsim.gnc.registry.SENSORS`) or a team's own class by its Python
path ``package.module:Class``, which then receives the same fields as keyword
arguments. Units are in the field names: ``_deg_per_s``, ``_deg_per_rt_h``
(°/√h), ``_mps_per_rt_h`` (m/s/√h), ``_mps2``, ``_pa``, ``_nT``.
"""

from __future__ import annotations

import math
from typing import Annotated

import numpy as np
from pydantic import BeforeValidator, Field, field_validator, model_validator

from .strict import Integer, StrictModel

__all__ = ["GyroConfig", "AccelerometerConfig", "ImuConfig", "BarometerConfig", "GpsConfig", "MagnetometerConfig",
           "CustomSensorConfig", "SensorsConfig", "NavigationConfig", "MAX_SENSOR_RATE_HZ", "EKF_FIELDS"]

MAX_SENSOR_RATE_HZ = 10_000.0
"""Highest sample rate the schema takes, Hz (1 / the smallest dt); the builder also refuses a rate above 1/dt."""

_TYPE_PATTERN = r"^[A-Za-z_]\w*(\.[A-Za-z_]\w*)*:[A-Za-z_]\w*(\.[A-Za-z_]\w*)*$|^[A-Za-z_]\w*$"


_Integer = Integer
_Rate = Annotated[float, Field(gt=0, le=MAX_SENSOR_RATE_HZ)]
_Scale = Annotated[float, Field(ge=-0.5, le=0.5)]
_Noise = Annotated[float, Field(ge=0, le=1e6)]
_Offset = Annotated[float, Field(ge=-10, le=10)]
_Station = Annotated[float, Field(ge=0, le=100)]


def _triple(description: str, default=(0.0, 0.0, 0.0)):
    return Field(list(default), min_length=3, max_length=3, description=description)


_Strict = StrictModel


class GyroConfig(_Strict):
    """Gyroscope errors, eq. (22), per axis (x, y, z)."""

    scale_factor: list[_Scale] = _triple("Scale factor SF of each axis (0.01: +1 %).")
    bias_deg_per_s: list[Annotated[float, Field(ge=-100, le=100)]] = _triple("Constant bias b_g, °/s.")
    arw_deg_per_rt_h: list[Annotated[float, Field(ge=0, le=1000)]] = _triple("Angular random walk, °/√h (white-noise σ = ARW/√Δt per sample).")
    bias_instability_deg_per_h: list[Annotated[float, Field(ge=0, le=1e5)]] = _triple("Standard deviation of the slowly varying (Gauss-Markov) bias, °/h; 0: none.")
    bias_correlation_time_s: Annotated[float, Field(gt=0, le=1e5)] = Field(
        300.0, description="Correlation time of the Gauss-Markov bias, s.")
    range_deg_per_s: Annotated[float, Field(gt=0, le=1e5)] = Field(
        2000.0, description="Measurement range: each axis saturates at ±range, °/s.")
    resolution_deg_per_s: Annotated[float, Field(ge=0, le=100)] = Field(0.0, description="Output quantum, °/s; 0: none.")


class AccelerometerConfig(_Strict):
    """Accelerometer errors, eq. (24), per axis (x, y, z)."""

    scale_factor: list[_Scale] = _triple("Scale factor SF of each axis (0.01: +1 %).")
    bias_mps2: list[Annotated[float, Field(ge=-100, le=100)]] = _triple("Constant bias b_a, m/s².")
    vrw_mps_per_rt_h: list[Annotated[float, Field(ge=0, le=1000)]] = _triple("Velocity random walk, m/s/√h (white-noise σ = VRW/√Δt per sample).")
    bias_instability_mps2: list[Annotated[float, Field(ge=0, le=100)]] = _triple("Standard deviation of the slowly varying (Gauss-Markov) bias, m/s²; 0: none.")
    bias_correlation_time_s: Annotated[float, Field(gt=0, le=1e5)] = Field(
        300.0, description="Correlation time of the Gauss-Markov bias, s.")
    range_mps2: Annotated[float, Field(gt=0, le=1e5)] = Field(
        16 * 9.80665, description="Measurement range: each axis saturates at ±range, m/s² (default ±16 g).")
    resolution_mps2: Annotated[float, Field(ge=0, le=10)] = Field(0.0, description="Output quantum, m/s²; 0: none.")


class _Mounted(_Strict):
    station: _Station = Field(description="Mounting station, m from the nose tip (inside the body).")
    offset: list[_Offset] = Field([0.0, 0.0], min_length=2, max_length=2,
                                  description="Lateral mounting position [y, z] in body axes, m (inside the body).")


class ImuConfig(_Mounted):
    """Strapdown IMU: gyroscope (eq. (22)) and accelerometer (eqs. (23)–(24)) at its mounting point."""

    type: str = Field("imu", pattern=_TYPE_PATTERN, description="'imu' or a Python path 'package.module:Class'.")
    rate_hz: _Rate = Field(100.0, description="Output rate, Hz.")
    gyro: GyroConfig = GyroConfig()
    accelerometer: AccelerometerConfig = AccelerometerConfig()


class BarometerConfig(_Strict):
    """Static-pressure sensor; altitude from pressure as flight computers compute it."""

    type: str = Field("barometer", pattern=_TYPE_PATTERN, description="'barometer' or a Python path.")
    rate_hz: _Rate = Field(50.0, description="Output rate, Hz.")
    noise_pa: Annotated[float, Field(ge=0, le=10_000)] = Field(0.0, description="White-noise standard deviation, Pa.")
    bias_pa: Annotated[float, Field(ge=-10_000, le=10_000)] = Field(0.0, description="Constant bias, Pa.")
    resolution_pa: Annotated[float, Field(ge=0, le=1000)] = Field(0.0, description="Output quantum, Pa; 0: none.")
    lag_s: Annotated[float, Field(ge=0, le=10)] = Field(0.0, description="First-order lag time constant, s; 0: none.")
    reference_samples: Annotated[_Integer, Field(ge=1, le=100_000)] = Field(
        10, description="Pad samples averaged for the ground reference pressure.")


class GpsConfig(_Strict):
    """GPS receiver."""

    type: str = Field("gps", pattern=_TYPE_PATTERN, description="'gps' or a Python path.")
    rate_hz: Annotated[float, Field(ge=0.1, le=25)] = Field(10.0, description="Output rate, Hz.")
    horizontal_accuracy_m: Annotated[float, Field(ge=0, le=1000)] = Field(
        2.5, description="Position noise σ on East and on North, m.")
    vertical_accuracy_m: Annotated[float, Field(ge=0, le=1000)] = Field(5.0, description="Position noise σ on Up, m.")
    velocity_accuracy_mps: Annotated[float, Field(ge=0, le=100)] = Field(0.1, description="Velocity noise σ per axis, m/s.")
    output_probability: Annotated[float, Field(ge=0, le=1)] = Field(1.0, description="Probability that a fix is output.")
    latency_s: Annotated[float, Field(ge=0, le=2)] = Field(0.0, description="Age of a fix when it is output, s.")
    max_speed_mps: Annotated[float, Field(gt=0, le=10_000)] = Field(515.0, description="Loss of lock above this speed, m/s (COCOM: 515).")
    max_altitude_m: Annotated[float, Field(gt=0, le=1e6)] = Field(
        18_000.0, description="Loss of lock above this altitude above sea level, m (COCOM: 18 000).")
    station: _Station | None = Field(None, description="Antenna station, m from the nose tip; default: at the CG.")
    offset: list[_Offset] = Field([0.0, 0.0], min_length=2, max_length=2, description="Antenna lateral position [y, z], m.")


class MagnetometerConfig(_Strict):
    """Three-axis magnetometer, eqs. (25)–(26); the Earth field from the World Magnetic Model at the site and date."""

    type: str = Field("magnetometer", pattern=_TYPE_PATTERN, description="'magnetometer' or a Python path.")
    rate_hz: _Rate = Field(50.0, description="Output rate, Hz.")
    soft_iron: list[list[Annotated[float, Field(ge=-10, le=10)]]] = Field(
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], min_length=3, max_length=3,
        description="Soft-iron matrix S_I (3×3, non-singular).")
    hard_iron_nT: list[Annotated[float, Field(ge=-1e6, le=1e6)]] = _triple("Hard-iron bias b_HI, nT.")
    disturbance_nT: list[Annotated[float, Field(ge=-1e6, le=1e6)]] = _triple("External field m_e in body axes, nT.")
    noise_nT: Annotated[float, Field(ge=0, le=1e5)] = Field(0.0, description="White-noise σ m_i per axis, nT.")
    resolution_nT: Annotated[float, Field(ge=0, le=1e4)] = Field(0.0, description="Output quantum, nT; 0: none.")

    @field_validator("soft_iron")
    @classmethod
    def _non_singular(cls, v):
        if any(len(row) != 3 for row in v):
            raise ValueError("soft_iron must be a 3×3 matrix (three rows of three numbers)")
        m = np.array(v, dtype=float)
        cond = np.linalg.cond(m)
        if not np.isfinite(cond) or cond > 1e8:
            raise ValueError(f"the soft-iron matrix is singular (determinant {np.linalg.det(m):.3g}): "
                             "eq. (25) needs its inverse")
        return v


def _param_value(v):
    """A constructor argument of a user block: a finite number within ±1e9, a list of them, text or true/false."""
    def number(x):
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            return False
        return math.isfinite(x) and abs(x) <= 1e9

    if isinstance(v, (bool, str)) or number(v):
        return v
    if isinstance(v, list) and len(v) <= 64 and all(number(x) for x in v):
        return v
    raise ValueError("a parameter must be a finite number within ±1e9, a list of at most 64 such numbers, text "
                     f"or true/false, got {v!r}"[:200])


_ParamValue = Annotated[object, BeforeValidator(_param_value)]


class CustomSensorConfig(_Strict):
    """A team's own sensor block, by its Python path; ``params`` are passed to its constructor."""

    params: dict[str, _ParamValue] = Field(default_factory=dict, description="Keyword arguments of the constructor.")
    rate_hz: _Rate = Field(description="Output rate, Hz.")
    name: str = Field(pattern=r"^[A-Za-z_]\w*$", description="Block name (unique).")
    type: str = Field(pattern=_TYPE_PATTERN, description="A registered sensor type or 'package.module:Class'.")


class SensorsConfig(_Strict):
    """The sensors of the flight software (each has its own schedule, paper section VI.A)."""

    seed: Annotated[_Integer, Field(ge=0, le=2**32 - 1)] = Field(
        0, description="Seed of the sensor noise; each flight and sensor draws its own stream from it.")
    imu: ImuConfig | None = None
    barometer: BarometerConfig | None = None
    gps: GpsConfig | None = None
    magnetometer: MagnetometerConfig | None = None
    custom: list[CustomSensorConfig] = Field(default_factory=list, max_length=16)


_Sigma = Annotated[float, Field(ge=0, le=1e4)]

#: Fields of ``navigation:`` that only the EKF reads.
EKF_FIELDS = ("covariance_scale", "pad_time_s", "initial_position_sigma_m", "initial_velocity_sigma_mps",
              "initial_accel_bias_sigma_mps2", "gyro_bias_sigma_deg_per_s", "magnetic_disturbance_sigma_nT",
              "heading_sigma_deg", "gyro_noise_deg_per_rt_h", "accel_noise_mps_per_rt_h",
              "gyro_bias_walk_deg_per_h_rt_h", "accel_bias_walk_mps2_rt_h", "descent_accel_sigma_mps2",
              "apply_scale_factor_calibration")


class NavigationConfig(_Strict):
    """The navigation block: ``truth`` (the true state), ``ekf`` (pad alignment and the error-state EKF) or a
    team's own filter by its Python path."""

    type: str = Field("truth", pattern=_TYPE_PATTERN,
                      description="'truth', 'ekf' or a Python path 'package.module:Class'.")
    rate_hz: _Rate | None = Field(None, description="Output rate, Hz (default: the IMU's rate for 'ekf', else 100).")
    params: dict[str, _ParamValue] = Field(default_factory=dict, description="Keyword arguments of a user class.")
    covariance_scale: Annotated[float, Field(gt=0, le=1e6)] = Field(
        1.0, description="EKF: multiplies the process noise (the navigation covariance scale).")
    pad_time_s: Annotated[float, Field(gt=0, le=3600)] = Field(
        30.0, description="EKF: averaging time of the alignment on the pad before ignition, s.")
    initial_position_sigma_m: _Sigma = Field(1.0, description="EKF: initial σ of each position axis, m.")
    initial_velocity_sigma_mps: Annotated[float, Field(ge=0, le=100)] = Field(
        0.05, description="EKF: initial σ of each velocity axis, m/s.")
    initial_accel_bias_sigma_mps2: Annotated[float, Field(ge=0, le=100)] = Field(
        0.1, description="EKF: prior σ of the accelerometer bias (it tilts the levelling), m/s².")
    gyro_bias_sigma_deg_per_s: Annotated[float, Field(ge=0, le=100)] = Field(
        0.0, description="EKF: added to the σ of the gyro bias averaged on the pad, °/s.")
    magnetic_disturbance_sigma_nT: Annotated[float, Field(ge=0, le=1e5)] = Field(
        100.0, description="EKF: σ of the field the compensation (26) leaves, per axis, nT.")
    heading_sigma_deg: Annotated[float, Field(ge=0, le=180)] = Field(
        5.0, description="EKF without a magnetometer: σ of the heading taken from the rail, degrees.")
    gyro_noise_deg_per_rt_h: Annotated[float, Field(ge=0, le=1000)] | None = Field(
        None, description="EKF process noise: angular random walk, °/√h (default: the IMU's).")
    accel_noise_mps_per_rt_h: Annotated[float, Field(ge=0, le=1000)] | None = Field(
        None, description="EKF process noise: velocity random walk, m/s/√h (default: the IMU's).")
    gyro_bias_walk_deg_per_h_rt_h: Annotated[float, Field(ge=0, le=1e5)] | None = Field(
        None, description="EKF: gyro-bias random walk, °/h/√h (default: from the IMU's bias instability).")
    accel_bias_walk_mps2_rt_h: Annotated[float, Field(ge=0, le=100)] | None = Field(
        None, description="EKF: accelerometer-bias random walk, m/s²/√h (default: from the IMU's bias instability).")
    descent_accel_sigma_mps2: Annotated[float, Field(ge=0, le=1000)] = Field(
        1.0, description="EKF under the parachute: acceleration noise density of the velocity random walk, m/s²/√Hz.")

    apply_scale_factor_calibration: bool = Field(
        True, description="EKF: divide the IMU's samples by 1 + its scale factors (the IMU's calibration).")

    @model_validator(mode="after")
    def _ekf_fields_for_ekf(self):
        if self.type != "ekf":
            extra = [f for f in EKF_FIELDS if f in self.model_fields_set]
            if extra:
                raise ValueError(f"{extra[0]} is a field of navigation type 'ekf', not of {self.type!r}")
        elif self.params:
            raise ValueError("params is for a user class; the EKF takes its fields directly")
        return self
