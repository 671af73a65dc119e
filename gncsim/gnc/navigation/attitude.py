"""Quaternion and attitude-error arithmetic over a batch (leading axis N), q_IB scalar first.

The navigation filter's attitude error δθ is a small rotation of the body frame
(:data:`gncsim.gnc.sensors.base.ERROR_STATE`): the true attitude is the estimate
followed by δθ, q_IB = q̂_IB ⊗ δq(δθ), so C_IB = Ĉ_IB (I + [δθ×]) and
C_BI = (I − [δθ×]) Ĉ_BI, the convention the magnetometer's observation matrix uses.
"""

from __future__ import annotations

import numpy as np

from ..sensors.base import dcm_bi_batch

__all__ = ["quat_multiply", "quat_conjugate", "quat_from_rotation_vector", "rotation_vector_from_quat",
           "attitude_error", "quat_from_dcm_bi_batch", "dcm_bi_batch", "rotation_angle_deg"]


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a ⊗ b of every row (…, 4), scalar first."""
    a0, a1, a2, a3 = (a[..., k] for k in range(4))
    b0, b1, b2, b3 = (b[..., k] for k in range(4))
    return np.stack([a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3,
                     a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
                     a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1,
                     a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0], axis=-1)


def quat_conjugate(q: np.ndarray) -> np.ndarray:
    """The conjugate (inverse of a unit quaternion) of every row (…, 4)."""
    out = np.array(q, dtype=float, copy=True)
    out[..., 1:] *= -1.0
    return out


def quat_from_rotation_vector(v: np.ndarray) -> np.ndarray:
    """exp of a rotation vector (…, 3), rad: the unit quaternion of a rotation by |v| about v/|v|."""
    v = np.asarray(v, dtype=float)
    angle = np.linalg.norm(v, axis=-1)
    half = 0.5 * angle
    # sin(half)/angle, with its limit 1/2 at 0
    k = np.where(angle > 1e-12, np.sin(half) / np.where(angle > 1e-12, angle, 1.0), 0.5)
    return np.concatenate([np.cos(half)[..., None], v * k[..., None]], axis=-1)


def rotation_vector_from_quat(q: np.ndarray) -> np.ndarray:
    """log of a unit quaternion (…, 4): its rotation vector, rad (the shorter of the two rotations)."""
    q = np.asarray(q, dtype=float)
    q = np.where(q[..., :1] < 0.0, -q, q)
    s = np.linalg.norm(q[..., 1:], axis=-1)
    angle = 2.0 * np.arctan2(s, q[..., 0])
    k = np.where(s > 1e-15, angle / np.where(s > 1e-15, s, 1.0), 2.0)
    return q[..., 1:] * k[..., None]


def attitude_error(q_true: np.ndarray, q_est: np.ndarray) -> np.ndarray:
    """δθ (…, 3), rad, with q_true = q_est ⊗ δq(δθ): the estimation error in the filter's convention."""
    return rotation_vector_from_quat(quat_multiply(quat_conjugate(q_est), q_true))


def rotation_angle_deg(delta_theta: np.ndarray) -> np.ndarray:
    """Magnitude of rotation vectors (…, 3), degrees."""
    return np.degrees(np.linalg.norm(delta_theta, axis=-1))


def quat_from_dcm_bi_batch(c: np.ndarray) -> np.ndarray:
    """q_IB (N, 4), scalar first and non-negative, of every matrix C_BI (N, 3, 3) (Shepperd's method)."""
    r = np.transpose(np.asarray(c, dtype=float), (0, 2, 1))  # body -> inertial
    n = r.shape[0]
    tr = r[:, 0, 0] + r[:, 1, 1] + r[:, 2, 2]
    cands = np.stack([tr, r[:, 0, 0], r[:, 1, 1], r[:, 2, 2]], axis=1)
    k = np.argmax(cands, axis=1)
    q = np.empty((n, 4))
    for i in range(n):
        m = r[i]
        if k[i] == 0:
            s = 2.0 * np.sqrt(1.0 + tr[i])
            q[i] = (0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s)
        elif k[i] == 1:
            s = 2.0 * np.sqrt(1.0 + 2.0 * m[0, 0] - tr[i])
            q[i] = ((m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s)
        elif k[i] == 2:
            s = 2.0 * np.sqrt(1.0 + 2.0 * m[1, 1] - tr[i])
            q[i] = ((m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s)
        else:
            s = 2.0 * np.sqrt(1.0 + 2.0 * m[2, 2] - tr[i])
            q[i] = ((m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s)
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return np.where(q[:, :1] < 0.0, -q, q)
