"""Frames and attitude: C_BI(q) of eq. (6), Ω(ω) of eq. (7) and the rotations between ENU and body.

The inertial frame is ENU; body x points out of the nose (paper Fig. 2).
q_IB is scalar first.
"""

from __future__ import annotations

from .jit import njit
from .quaternion import quat_from_dcm_bi

__all__ = ["dcm_bi", "dcm_bi_tuple", "quat_from_dcm_bi", "body_to_inertial", "inertial_to_body", "body_to_inertial_t",
           "inertial_to_body_t", "up_velocity", "quaternion_rate"]


@njit(cache=True)
def dcm_bi(q, out):
    """Rotation matrix C_BI(q_IB) from the inertial to the body frame, eq. (6)."""
    q0, q1, q2, q3 = q[0], q[1], q[2], q[3]
    out[0, 0] = 1.0 - 2.0 * (q2 * q2 + q3 * q3)
    out[0, 1] = 2.0 * (q1 * q2 + q0 * q3)
    out[0, 2] = 2.0 * (q1 * q3 - q0 * q2)
    out[1, 0] = 2.0 * (q1 * q2 - q0 * q3)
    out[1, 1] = 1.0 - 2.0 * (q1 * q1 + q3 * q3)
    out[1, 2] = 2.0 * (q2 * q3 + q0 * q1)
    out[2, 0] = 2.0 * (q1 * q3 + q0 * q2)
    out[2, 1] = 2.0 * (q2 * q3 - q0 * q1)
    out[2, 2] = 1.0 - 2.0 * (q1 * q1 + q2 * q2)


@njit(cache=True, inline="always")
def dcm_bi_tuple(q0, q1, q2, q3):
    """C_BI(q_IB) of eq. (6) as a row-major 9-tuple (the entries of :func:`dcm_bi`, kept in registers).

    ``c[3 * r + k]`` is row r, column k; pass the tuple to
    :func:`body_to_inertial_t` and :func:`inertial_to_body_t`.
    """
    return (1.0 - 2.0 * (q2 * q2 + q3 * q3), 2.0 * (q1 * q2 + q0 * q3), 2.0 * (q1 * q3 - q0 * q2),
            2.0 * (q1 * q2 - q0 * q3), 1.0 - 2.0 * (q1 * q1 + q3 * q3), 2.0 * (q2 * q3 + q0 * q1),
            2.0 * (q1 * q3 + q0 * q2), 2.0 * (q2 * q3 - q0 * q1), 1.0 - 2.0 * (q1 * q1 + q2 * q2))


@njit(cache=True, inline="always")
def body_to_inertial_t(c, bx, by, bz):
    """:func:`body_to_inertial` with ``c`` the 9-tuple of :func:`dcm_bi_tuple`."""
    return (c[0] * bx + c[3] * by + c[6] * bz,
            c[1] * bx + c[4] * by + c[7] * bz,
            c[2] * bx + c[5] * by + c[8] * bz)


@njit(cache=True, inline="always")
def inertial_to_body_t(c, ix, iy, iz):
    """:func:`inertial_to_body` with ``c`` the 9-tuple of :func:`dcm_bi_tuple`."""
    return (c[0] * ix + c[1] * iy + c[2] * iz,
            c[3] * ix + c[4] * iy + c[5] * iz,
            c[6] * ix + c[7] * iy + c[8] * iz)


@njit(cache=True, inline="always")
def body_to_inertial(c, bx, by, bz):
    """C_BIᵀ·b: a body-frame vector in ENU, with ``c`` the matrix of eq. (6)."""
    return (c[0, 0] * bx + c[1, 0] * by + c[2, 0] * bz,
            c[0, 1] * bx + c[1, 1] * by + c[2, 1] * bz,
            c[0, 2] * bx + c[1, 2] * by + c[2, 2] * bz)


@njit(cache=True, inline="always")
def inertial_to_body(c, ix, iy, iz):
    """C_BI·v: an ENU vector in the body frame, eq. (6)."""
    return (c[0, 0] * ix + c[0, 1] * iy + c[0, 2] * iz,
            c[1, 0] * ix + c[1, 1] * iy + c[1, 2] * iz,
            c[2, 0] * ix + c[2, 1] * iy + c[2, 2] * iz)


@njit(cache=True, inline="always")
def up_velocity(x):
    """Vertical (Up) component of C_BIᵀ v_B, eq. (2) and eq. (6), straight from the state's quaternion."""
    q0, q1, q2, q3 = x[6], x[7], x[8], x[9]
    return (2.0 * (q1 * q3 - q0 * q2) * x[3] + 2.0 * (q2 * q3 + q0 * q1) * x[4]
            + (1.0 - 2.0 * (q1 * q1 + q2 * q2)) * x[5])


@njit(cache=True, inline="always")
def quaternion_rate(q0, q1, q2, q3, wx, wy, wz):
    """q̇_IB = ½ Ω(ω_B) q_IB, eq. (4) with Ω of eq. (7)."""
    return (0.5 * (-wx * q1 - wy * q2 - wz * q3),
            0.5 * (wx * q0 + wz * q2 - wy * q3),
            0.5 * (wy * q0 - wz * q1 + wx * q3),
            0.5 * (wz * q0 + wy * q1 - wx * q2))
