"""Pre-flight alignment on the pad: levelling from the accelerometer, heading from the magnetometer.

At rest on the rail the accelerometer reads the ground's reaction, f_B = C_BI (0, 0, g):
its direction is the local vertical in body axes (levelling: the two tilt angles). The
compensated magnetometer, eq. (26), m_c = S_I (m − b_HI), reads C_BI m_E: with the World
Magnetic Model's field m_E at the pad it fixes the rotation about the vertical (heading).
The two directions give the attitude by TRIAD, the vertical taken exactly and the field
only for its horizontal part:

    b₁ = f̄/|f̄|,  b₂ = (b₁ × m̄_c)/|b₁ × m̄_c|,  b₃ = b₁ × b₂,
    r₁ = (0, 0, 1), r₂ = (r₁ × m_E)/|r₁ × m_E|, r₃ = r₁ × r₂,   C_BI = [b₁ b₂ b₃][r₁ r₂ r₃]ᵀ,

with f̄ and m̄_c the averages over the pad time. Without a magnetometer the heading is the
launch attitude the rocket file declares (its rail azimuth and the rocket's roll on it), with
the uncertainty ``heading_sigma_deg``.

The pad wait before ignition: the plant's clock starts at ignition (t = 0), and nothing
moves before it, so the truth of every instant of the wait is the truth at t = 0 (phase
pre-launch, at rest on the rail). :class:`PadAlignment` therefore draws the pad samples
from the sensor models at that truth, with their own noise streams (``<sensor>.pad``), so
that the flight's own sensor noise is the same with or without alignment. The average of
K white-noise samples is exactly Gaussian with σ/√K, so the K samples of the wait are
drawn as one sample of each sensor with its white noise divided by √K (and no output
quantum: K dithered samples average it out); biases, scale factors, soft and hard iron
and the external field are applied as in flight.

The covariance of the attitude error comes from the linearised TRIAD: δθ = J_f e_f + J_m e_m,
with e_f the accelerometer's bias (unknown, prior ``accel_bias_sigma``) plus its averaged noise
and e_m the compensated field's averaged noise plus an uncompensated disturbance
(``magnetic_disturbance_sigma_nT``). Since the same bias tilts the levelling, the alignment
also gives the correlation of δθ with the accelerometer-bias error, J_f P_ba, which the filter
starts with. The gyro bias is the average of the gyro at rest (σ = ARW/√T_pad). The barometer's pressure
averaged on the pad is the filter's altimeter zero (the pad is the ENU origin, whose height is known).
"""

from __future__ import annotations

import copy
import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ...flight.truth import PlantTruth
from ..blocks import Block
from ..messages import Message
from ..sensors.base import dcm_bi_batch
from .attitude import attitude_error, quat_from_dcm_bi_batch

__all__ = ["AlignmentSolution", "PadAlignment", "triad", "triad_jacobians", "alignment_covariance",
           "pad_average"]

_UP = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class AlignmentSolution(Message):
    """The attitude and sensor biases found on the pad, with their covariance.

    Attributes
    ----------
    quaternion : ndarray (N, 4)
        Attitude q_IB at ignition, scalar first.
    attitude_covariance : ndarray (N, 3, 3)
        Covariance of the attitude error δθ (body frame), rad².
    attitude_accel_bias_covariance : ndarray (N, 3, 3)
        Cross-covariance of δθ with the accelerometer-bias error, rad·m/s².
    gyro_bias : ndarray (N, 3)
        Gyro bias estimated from the pad average, rad/s.
    gyro_bias_variance : ndarray (N, 3)
        Its variance, (rad/s)².
    specific_force : ndarray (N, 3)
        Averaged accelerometer on the pad, m/s².
    field_body : ndarray (N, 3)
        Averaged compensated magnetometer (eq. (26)), nT (NaN without a magnetometer).
    samples : int
        IMU samples averaged (pad time × IMU rate).
    pressure : ndarray (N,) or None
        Averaged barometer pressure on the pad, Pa (the filter's altimeter zero; None without a barometer).
    """

    quaternion: np.ndarray
    attitude_covariance: np.ndarray
    attitude_accel_bias_covariance: np.ndarray
    gyro_bias: np.ndarray
    gyro_bias_variance: np.ndarray
    specific_force: np.ndarray
    field_body: np.ndarray
    samples: int = 0
    pressure: np.ndarray | None = None


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def triad(up_body: np.ndarray, field_body: np.ndarray, field_enu: np.ndarray) -> np.ndarray:
    """C_BI (N, 3, 3) from the vertical and a second direction measured in the body (levelling and heading).

    Parameters
    ----------
    up_body : ndarray (N, 3)
        A vector along the local vertical (up) in body axes: the accelerometer at rest.
    field_body : ndarray (N, 3)
        The second vector in body axes (the compensated magnetometer, eq. (26)).
    field_enu : ndarray (3,) or (N, 3)
        The same vector in ENU (the World Magnetic Model's field at the pad).

    Returns
    -------
    ndarray (N, 3, 3)
        The rotation that takes ENU vectors to body axes; the vertical is matched exactly.
    """
    b1 = _unit(np.asarray(up_body, dtype=float))
    b2 = _unit(np.cross(b1, field_body))
    b3 = np.cross(b1, b2)
    ref = np.broadcast_to(np.asarray(field_enu, dtype=float), b1.shape)
    r1 = np.broadcast_to(_UP, b1.shape)
    r2 = _unit(np.cross(r1, ref))
    r3 = np.cross(r1, r2)
    b = np.stack([b1, b2, b3], axis=-1)
    r = np.stack([r1, r2, r3], axis=-1)
    return b @ np.transpose(r, (0, 2, 1))


def _small_rotation(c_true: np.ndarray, c_est: np.ndarray) -> np.ndarray:
    """δθ with C_true = (I − [δθ×]) C_est, to first order: vee of the antisymmetric part of C_est C_trueᵀ."""
    m = c_est @ np.transpose(c_true, (0, 2, 1))
    return 0.5 * np.stack([m[:, 2, 1] - m[:, 1, 2], m[:, 0, 2] - m[:, 2, 0], m[:, 1, 0] - m[:, 0, 1]], axis=-1)


def triad_jacobians(up_body, field_body, field_enu) -> tuple[np.ndarray, np.ndarray]:
    """Sensitivities of the attitude error δθ to errors of the two measured vectors, (N, 3, 3) each.

    With the measurements x̄ = x + e, the estimate Ĉ = triad(x̄) and the truth triad(x̄ − e),
    δθ ≈ J_f e_f + J_m e_m (central differences of :func:`triad`).
    """
    f = np.asarray(up_body, dtype=float)
    m = np.asarray(field_body, dtype=float)
    c0 = triad(f, m, field_enu)
    jf = np.empty(f.shape + (3,))
    jm = np.empty(m.shape + (3,))
    for which, x, jac in ((0, f, jf), (1, m, jm)):
        h = 1e-5 * np.linalg.norm(x, axis=-1)
        for k in range(3):
            d = np.zeros_like(x)
            d[:, k] = h
            plus = (f - d, m) if which == 0 else (f, m - d)
            minus = (f + d, m) if which == 0 else (f, m + d)
            jac[:, :, k] = (_small_rotation(triad(*plus, field_enu), c0)
                            - _small_rotation(triad(*minus, field_enu), c0)) / (2.0 * h[:, None])
    return jf, jm


def alignment_covariance(jf, jm, cov_f, cov_m, accel_bias_cov) -> tuple[np.ndarray, np.ndarray]:
    """P_θθ = J_f Σ_f J_fᵀ + J_m Σ_m J_mᵀ and P_θ,ba = J_f P_ba, (N, 3, 3) each.

    ``cov_f`` is the covariance of the averaged accelerometer's error (its bias prior included),
    ``cov_m`` that of the averaged compensated field, ``accel_bias_cov`` the bias prior P_ba.
    """
    jt = lambda a: np.transpose(a, (0, 2, 1))  # noqa: E731
    p = jf @ cov_f @ jt(jf) + jm @ cov_m @ jt(jm)
    return 0.5 * (p + jt(p)), jf @ accel_bias_cov


def pad_average(sensor, truth: PlantTruth, samples: int, port: str):
    """The average of ``samples`` outputs of ``sensor`` at rest at ``truth``, drawn as one sample.

    A copy of the sensor (its own noise stream, named ``<name>.pad``) with its white noise divided
    by √K and no output quantum; its other errors are those of the sensor. Sensors other than the
    built-in IMU and magnetometer are sampled K times and averaged.
    """
    from ..sensors.barometer import Barometer
    from ..sensors.imu import Imu
    from ..sensors.magnetometer import Magnetometer

    k = max(int(samples), 1)
    pad = copy.copy(sensor)
    pad.name = f"{sensor.name}.pad"
    shrink = 1.0 / math.sqrt(k)
    walk = getattr(sensor, "_bias_walk", None)
    if isinstance(sensor, Imu):
        pad.gyro = dataclasses.replace(sensor.gyro, random_walk=sensor.gyro.random_walk * shrink, resolution=0.0)
        pad.accelerometer = dataclasses.replace(sensor.accelerometer,
                                                random_walk=sensor.accelerometer.random_walk * shrink,
                                                resolution=0.0)
        k_draw = 1
    elif isinstance(sensor, Magnetometer):
        pad.sigma = sensor.sigma * shrink
        pad.resolution = 0.0
        k_draw = 1
    elif isinstance(sensor, Barometer):
        pad.noise_pa = sensor.noise_pa * shrink
        pad.resolution_pa = 0.0
        k_draw = 1
    else:
        k_draw = k
    pad.reset(truth.state.shape[0])
    if walk is not None:  # the bias instability's value at ignition: the same on the pad
        pad._bias_walk = {key: v.copy() for key, v in walk.items()}
    outs = [pad.step(-(k_draw - j) * sensor.period, {"truth": truth})[port] for j in range(k_draw)]
    return outs


class PadAlignment(Block):
    """Alignment on the pad before ignition; its output starts the navigation filter.

    It reads the plant's truth only at its first sample (t = 0, the rocket at rest on the
    rail) to draw the sensors' pad samples (module docstring), and to report the alignment
    error in :meth:`metrics`; the solution itself is computed from the sensor samples only.

    Parameters
    ----------
    name : str
        Block name (default ``'alignment'``).
    rate_hz : float
        Rate at which the (constant) solution is re-sent, Hz.
    imu : Imu
        The IMU block (its accelerometer levels, its gyro gives the bias).
    magnetometer : Magnetometer, optional
        The magnetometer block (heading); without it, ``nominal_attitude`` gives the heading.
    pad_time_s : float
        Duration of the averaging on the pad, s.
    accel_bias_sigma : float
        Prior σ of the accelerometer bias on each axis, m/s² (it tilts the levelling).
    magnetic_disturbance_sigma_nT : float
        σ of the field the compensation leaves (disturbances, calibration residuals), per axis, nT.
    heading_sigma_deg : float
        σ of the heading taken from ``nominal_attitude`` when there is no magnetometer, degrees.
    barometer : Barometer, optional
        The barometer: its pressure averaged on the pad is the filter's altimeter zero.
    nominal_attitude : array_like (4,), optional
        The launch attitude q_IB the rocket file declares (rail elevation and azimuth).
    """

    kind = "sensor"
    inputs = {"truth": PlantTruth}
    outputs = {"alignment": AlignmentSolution}

    def __init__(self, name: str = "alignment", rate_hz: float = 1.0, *, imu, magnetometer=None,
                 pad_time_s: float = 30.0, accel_bias_sigma: float = 0.1, magnetic_disturbance_sigma_nT: float = 100.0,
                 heading_sigma_deg: float = 5.0, nominal_attitude=None, barometer=None, sources=None):
        super().__init__(name, rate_hz, sources)
        self.imu, self.magnetometer, self.barometer = imu, magnetometer, barometer
        self.pad_time_s = float(pad_time_s)
        self.accel_bias_sigma = float(accel_bias_sigma)
        self.magnetic_disturbance_sigma_nT = float(magnetic_disturbance_sigma_nT)
        self.heading_sigma = math.radians(float(heading_sigma_deg))
        if not (self.pad_time_s > 0 and self.accel_bias_sigma >= 0 and self.magnetic_disturbance_sigma_nT >= 0
                and self.heading_sigma >= 0):
            raise ValueError("pad_time_s must be positive and the sigmas not negative")
        if magnetometer is None and nominal_attitude is None:
            raise ValueError("without a magnetometer the alignment needs the nominal launch attitude for its heading")
        self.nominal_attitude = None if nominal_attitude is None else np.asarray(nominal_attitude, float).reshape(4)
        self.solution: AlignmentSolution | None = None
        self.true_quaternion: np.ndarray | None = None

    def reset(self, n):
        """Forget the last solution."""
        self.solution = None
        self.true_quaternion = None

    @property
    def samples(self) -> int:
        """IMU samples in the pad time."""
        return max(int(round(self.pad_time_s * self.imu.rate_hz)), 1)

    def align(self, truth: PlantTruth) -> AlignmentSolution:
        """The pad samples drawn at ``truth`` (at rest), averaged and turned into an attitude."""
        if np.any(truth.phase != 0):
            raise RuntimeError(f"{self.name}: the rocket must be at rest on the pad (pre-launch) at the first sample")
        n = truth.state.shape[0]
        k = self.samples
        imu = pad_average(self.imu, truth, k, "imu")[0]
        f, w = imu.specific_force, imu.angular_rate
        acc = self.imu.accelerometer
        gyro = self.imu.gyro
        ba_cov = np.broadcast_to(np.eye(3) * self.accel_bias_sigma ** 2, (n, 3, 3))
        cov_f = ba_cov + np.diag(acc.white_sigma(self.imu.period) ** 2 / k)
        if self.magnetometer is not None:
            mag = self.magnetometer
            km = max(int(round(self.pad_time_s * mag.rate_hz)), 1)
            m_raw = pad_average(mag, truth, km, "mag")[0].field_body
            m = mag.compensate(m_raw)
            field_enu = mag.earth.at_enu(0.0, 0.0, 0.0)
            cov_m = np.broadcast_to(mag.measurement_covariance() / km
                                    + np.eye(3) * self.magnetic_disturbance_sigma_nT ** 2, (n, 3, 3))
        else:
            m = np.full((n, 3), np.nan)
            north_body = dcm_bi_batch(self.nominal_attitude[None, :])[0] @ np.array([0.0, 1.0, 0.0])
            field_enu = np.array([0.0, 1.0, 0.0])
            cov_m = np.zeros((n, 3, 3))
        second = np.broadcast_to(north_body, (n, 3)) if self.magnetometer is None else m
        c = triad(f, second, field_enu)
        jf, jm = triad_jacobians(f, second, field_enu)
        p_tt, p_tb = alignment_covariance(jf, jm, cov_f, cov_m, ba_cov)
        if self.magnetometer is None:
            up = _unit(f)
            p_tt = p_tt + self.heading_sigma ** 2 * up[:, :, None] * up[:, None, :]
        gyro_var = np.broadcast_to(gyro.white_sigma(self.imu.period) ** 2 / k, (n, 3)).copy()
        pressure = None
        if self.barometer is not None:
            kb = max(int(round(self.pad_time_s * self.barometer.rate_hz)), 1)
            pressure = pad_average(self.barometer, truth, kb, "baro")[0].pressure.copy()
        return AlignmentSolution(0.0, quat_from_dcm_bi_batch(c), p_tt, p_tb, w.copy(), gyro_var, f.copy(), m, k,
                                 pressure)

    def step(self, t, inputs):
        """At the first sample, the alignment; afterwards the same solution again."""
        if self.solution is None:
            truth = inputs["truth"]
            self.solution = self.align(truth)
            self.true_quaternion = truth.quaternion.copy()
        return {"alignment": self.solution}

    def errors(self) -> np.ndarray:
        """Attitude error of the alignment δθ (N, 3), rad, against the truth at ignition."""
        if self.solution is None:
            raise RuntimeError(f"{self.name}: no alignment yet")
        return attitude_error(self.true_quaternion, self.solution.quaternion)

    def metrics(self, i: int = 0) -> dict[str, float]:
        """Alignment error of flight ``i``: total, tilt and heading (deg), and the filter's 1σ of it (deg)."""
        if self.solution is None:
            return {}
        e = self.errors()[i]
        up = _unit(self.solution.specific_force[i])
        heading = float(np.dot(e, up))
        tilt = e - heading * up
        p = self.solution.attitude_covariance[i]
        return {"attitude_error_deg": math.degrees(float(np.linalg.norm(e))),
                "tilt_error_deg": math.degrees(float(np.linalg.norm(tilt))),
                "heading_error_deg": math.degrees(abs(heading)),
                "attitude_sigma_deg": math.degrees(math.sqrt(float(np.trace(p)))),
                "pad_time_s": self.pad_time_s}
