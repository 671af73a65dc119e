"""GPS receiver: position and velocity fixes with accuracies, dropped fixes, latency and loss of lock.

At each output instant the receiver reports the antenna's position and velocity (ENU, from the
launch point; the antenna at ``station`` and lateral ``offset``, lever arm r from the CG:
p_ant = p_CG + C_BIᵀ r, v_ant = v_CG + C_BIᵀ (ω × r)) as they were ``latency_s`` earlier,
p(t − L) ≈ p − vL + ½aL² and v(t − L) ≈ v − aL with the truth's acceleration, plus white noise:
σ_h on East and North, σ_v on Up, σ_vel on each velocity axis.

A fix is dropped (``valid`` False, values NaN) with probability 1 − ``output_probability``, and
lock is lost while the speed exceeds ``max_speed_mps`` or the altitude above sea level exceeds
``max_altitude_m`` (the COCOM limits, 515 m/s and 18 000 m by default; set them as the
receiver's data sheet says); the receiver reacquires as soon as it is back inside both.
"""

from __future__ import annotations

import numpy as np

from ...flight.truth import TRUTH_COLUMNS, PlantTruth, truth_block
from ..messages import GpsFix
from . import kernels as K
from .base import ERROR_STATE, N_ERROR_STATE, SensorBlock, cross, dcm_bi_batch, per_flight
from .imu import lever_arm

__all__ = ["Gps"]

#: Where :func:`~.kernels.gps_sample_block` finds the CG's position, velocity, q_IB, ω_B, x_cg and acceleration.
_TRUTH_COLUMNS = np.array([TRUTH_COLUMNS[f] for f in ("position_enu", "velocity_enu", "quaternion", "omega_body",
                                                        "xcg", "accel_inertial")], dtype=np.int64)


def _scalar(value):
    """A float, or one value per flight ((N,) array)."""
    a = np.asarray(value, dtype=float)
    return float(a) if a.ndim == 0 else a.reshape(-1).copy()


class Gps(SensorBlock):
    """A GPS receiver.

    Parameters
    ----------
    name : str
        Block name.
    rate_hz : float
        Output rate, Hz.
    horizontal_accuracy_m, vertical_accuracy_m : float
        Standard deviation of the position noise on each horizontal axis and on Up, m.
    velocity_accuracy_mps : float
        Standard deviation of the velocity noise on each axis, m/s.
    output_probability : float
        Probability that a fix is output, in [0, 1].
    latency_s : float
        Age of the fix when it is output, s.
    max_speed_mps, max_altitude_m : float
        Loss of lock above this speed or this altitude above sea level.
    station : float or None
        Antenna station, m from the nose tip (None: at the CG).
    offset : (float, float)
        Antenna lateral position in body y and z, m.

        The accuracies, output probability, latency and limits may be given per flight ((N,) arrays).
    seed : int or sequence of int
        The flights' seeds.
    """

    inputs = {"truth": PlantTruth}
    outputs = {"fix": GpsFix}
    measurement_size = 6

    def __init__(self, name: str = "gps", rate_hz: float = 10.0, *, horizontal_accuracy_m: float = 2.5,
                 vertical_accuracy_m: float = 5.0, velocity_accuracy_mps: float = 0.1, output_probability: float = 1.0,
                 latency_s: float = 0.0, max_speed_mps: float = 515.0, max_altitude_m: float = 18_000.0,
                 station: float | None = None, offset=(0.0, 0.0), seed=0, sources=None):
        super().__init__(name, rate_hz, seed=seed, sources=sources)
        h, v = _scalar(horizontal_accuracy_m), _scalar(vertical_accuracy_m)
        self.sigma_position = (np.array([h, h, v], float) if np.ndim(h) == 0 and np.ndim(v) == 0
                               else np.stack(np.broadcast_arrays(h, h, v), axis=-1))
        self.sigma_velocity = _scalar(velocity_accuracy_mps)
        self.output_probability = _scalar(output_probability)
        self.latency_s = _scalar(latency_s)
        self.max_speed_mps, self.max_altitude_m = _scalar(max_speed_mps), _scalar(max_altitude_m)
        self.station = None if station is None else float(station)
        self.offset = tuple(float(v) for v in offset)
        if (np.any(self.sigma_position < 0) or np.any(self.sigma_velocity < 0)
                or not np.all((0.0 <= self.output_probability) & (self.output_probability <= 1.0))
                or np.any(self.latency_s < 0) or not np.all(self.max_speed_mps > 0) or len(self.offset) != 2):
            raise ValueError(f"GPS {name!r}: accuracies and latency must not be negative, the output probability "
                             "is in [0, 1] and the limits are positive")

    def _reset_state(self, n):
        self._arrays = (per_flight(self.latency_s, (), n, "latency_s"),
                        per_flight(self.sigma_position, (3,), n, "horizontal/vertical accuracy"),
                        per_flight(self.sigma_velocity, (), n, "velocity_accuracy_mps"),
                        per_flight(self.output_probability, (), n, "output_probability"),
                        per_flight(self.max_speed_mps, (), n, "max_speed_mps"),
                        per_flight(self.max_altitude_m, (), n, "max_altitude_m"))

    def antenna(self, truth: PlantTruth) -> tuple[np.ndarray, np.ndarray]:
        """True antenna position and velocity, ENU, (N, 3) each."""
        if self.station is None:
            return truth.position_enu.copy(), truth.velocity_enu.copy()
        r = lever_arm(truth.xcg, self.station, self.offset)
        c_ib = np.transpose(dcm_bi_batch(truth.quaternion), (0, 2, 1))
        p = truth.position_enu + np.einsum("nij,nj->ni", c_ib, r)
        v = truth.velocity_enu + np.einsum("nij,nj->ni", c_ib, cross(truth.omega_body, r))
        return p, v

    def step(self, t, inputs):
        """One fix for every flight (:func:`~.kernels.gps_sample`)."""
        truth = inputs["truth"]
        eta = self.noise.normal(6)
        u = self.noise.uniform()
        n = self.n
        p, v, valid = np.empty((n, 3)), np.empty((n, 3)), np.empty(n, dtype=bool)
        latency, sigma_p, sigma_v, prob, vmax, zmax = self._arrays
        block = truth_block(truth)
        if block is not None:  # the flight loop's truth: one compiled call reads it
            K.gps_sample_block(block, _TRUTH_COLUMNS, self.station is not None,
                               0.0 if self.station is None else self.station, self.offset[0], self.offset[1], latency,
                               sigma_p, sigma_v, prob, vmax, zmax, eta, u, p, v, valid)
        else:
            K.gps_sample(truth.position_enu, truth.velocity_enu, truth.quaternion, truth.omega_body, truth.xcg,
                         truth.accel_inertial, self.station is not None,
                         0.0 if self.station is None else self.station, self.offset[0], self.offset[1], latency,
                         sigma_p, sigma_v, prob, vmax, zmax, eta, u, p, v, valid)
        return {"fix": GpsFix(t, p, v, valid)}

    def measurement_covariance(self) -> np.ndarray:
        """R (6, 6): diag(σ_h², σ_h², σ_v², σ_vel², σ_vel², σ_vel²), m² and (m/s)²; (N, 6, 6) per flight."""
        sv = np.asarray(self.sigma_velocity, dtype=float)
        sp = self.sigma_position
        if sp.ndim == 1 and sv.ndim == 0:
            return np.diag(np.concatenate([sp, np.full(3, float(sv))]) ** 2)
        sp, sv = np.broadcast_arrays(np.atleast_2d(sp), (sv.reshape(-1, 1) if sv.ndim else sv) * np.ones((1, 3)))
        return (np.concatenate([sp, sv], axis=1) ** 2)[:, :, None] * np.eye(6)

    def observation_matrix(self) -> np.ndarray:
        """H (6, 15): position and velocity errors observed directly."""
        h = np.zeros((6, N_ERROR_STATE))
        h[0:3, ERROR_STATE["position"]] = np.eye(3)
        h[3:6, ERROR_STATE["velocity"]] = np.eye(3)
        return h
