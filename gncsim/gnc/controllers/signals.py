"""What a controller measures, from a navigation estimate: rates, the roll angle and the tilt from vertical.

All are per flight, ``(N,)`` arrays, from the estimate's state (p_I, v_B,
q_IB, ω_B, m):

* ``roll_rate``, ``pitch_rate``, ``yaw_rate``: ω_B, rad/s.
* ``roll_angle``: the rotation of the body about its x axis since the
  reference attitude (the first estimate the controller saw), rad, from
  ``C = C_BI(q) C_BI(q_ref)ᵀ`` (eq. (6)): φ = atan2(C₂₃, C₂₂). It is the exact
  roll angle when the body has only rolled, and wraps to (−π, π].
* ``pitch_angle``, ``yaw_angle``: the tilt of body x from the vertical (ENU
  up), as the rotations about body y and z that took the body there, rad:
  with ``u_B = C_BI (0, 0, 1)`` the vertical in the body frame,
  ``θ = atan2(u_z, u_x)`` and ``ψ = atan2(−u_y, u_x)``. For a small tilt their
  rates are the pitch and yaw rates, so a negative pitch (yaw) moment reduces
  a positive angle.
"""

from __future__ import annotations

import numpy as np

__all__ = ["SIGNALS", "RATE_OF", "dcm_bi_batch", "measure"]

#: Signal names a controller can read.
SIGNALS = ("roll_rate", "pitch_rate", "yaw_rate", "roll_angle", "pitch_angle", "yaw_angle")

#: The rate of each angle signal (its derivative, exactly or for a small tilt).
RATE_OF = {"roll_angle": "roll_rate", "pitch_angle": "pitch_rate", "yaw_angle": "yaw_rate"}


def dcm_bi_batch(q: np.ndarray) -> np.ndarray:
    """C_BI of eq. (6) for every quaternion ``(N, 4)`` (scalar first): inertial → body, ``(N, 3, 3)``."""
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    q0, q1, q2, q3 = q.T
    c = np.empty((q.shape[0], 3, 3))
    c[:, 0, 0] = q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3
    c[:, 0, 1] = 2 * (q1 * q2 + q0 * q3)
    c[:, 0, 2] = 2 * (q1 * q3 - q0 * q2)
    c[:, 1, 0] = 2 * (q1 * q2 - q0 * q3)
    c[:, 1, 1] = q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3
    c[:, 1, 2] = 2 * (q2 * q3 + q0 * q1)
    c[:, 2, 0] = 2 * (q1 * q3 + q0 * q2)
    c[:, 2, 1] = 2 * (q2 * q3 - q0 * q1)
    c[:, 2, 2] = q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3
    return c


def measure(state: np.ndarray, reference_q: np.ndarray) -> dict[str, np.ndarray]:
    """Every signal of :data:`SIGNALS` from estimated states ``(N, 14)`` and reference attitudes ``(N, 4)``."""
    state = np.asarray(state, dtype=float)
    c = dcm_bi_batch(state[:, 6:10])
    rel = c @ np.transpose(dcm_bi_batch(reference_q), (0, 2, 1))
    up = c[:, :, 2]                                   # C_BI (0, 0, 1)
    return {
        "roll_rate": state[:, 10].copy(), "pitch_rate": state[:, 11].copy(), "yaw_rate": state[:, 12].copy(),
        "roll_angle": np.arctan2(rel[:, 1, 2], rel[:, 1, 1]),
        "pitch_angle": np.arctan2(up[:, 2], up[:, 0]), "yaw_angle": np.arctan2(-up[:, 1], up[:, 0]),
    }
