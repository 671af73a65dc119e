"""The quaternion of a rotation matrix, in plain Python (no numba: the plant's initial state needs it).

:func:`quat_from_dcm_bi` is re-exported by :mod:`gncsim.dynamics.frames`, with the compiled rotations.
q_IB is scalar first.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["quat_from_dcm_bi"]


def quat_from_dcm_bi(c: np.ndarray) -> np.ndarray:
    """Quaternion q_IB (scalar first) whose eq. (6) matrix is ``c`` (Shepperd's method)."""
    r = np.asarray(c, dtype=float).T  # body -> inertial
    tr = np.trace(r)
    cands = np.array([tr, r[0, 0], r[1, 1], r[2, 2]])
    k = int(np.argmax(cands))
    if k == 0:
        q0 = 0.5 * math.sqrt(1.0 + tr)
        q = [q0, (r[2, 1] - r[1, 2]) / (4 * q0), (r[0, 2] - r[2, 0]) / (4 * q0), (r[1, 0] - r[0, 1]) / (4 * q0)]
    elif k == 1:
        q1 = 0.5 * math.sqrt(1.0 + 2 * r[0, 0] - tr)
        q = [(r[2, 1] - r[1, 2]) / (4 * q1), q1, (r[0, 1] + r[1, 0]) / (4 * q1), (r[0, 2] + r[2, 0]) / (4 * q1)]
    elif k == 2:
        q2 = 0.5 * math.sqrt(1.0 + 2 * r[1, 1] - tr)
        q = [(r[0, 2] - r[2, 0]) / (4 * q2), (r[0, 1] + r[1, 0]) / (4 * q2), q2, (r[1, 2] + r[2, 1]) / (4 * q2)]
    else:
        q3 = 0.5 * math.sqrt(1.0 + 2 * r[2, 2] - tr)
        q = [(r[1, 0] - r[0, 1]) / (4 * q3), (r[0, 2] + r[2, 0]) / (4 * q3), (r[1, 2] + r[2, 1]) / (4 * q3), q3]
    q = np.array(q)
    if q[0] < 0:
        q = -q
    return q / np.linalg.norm(q)
