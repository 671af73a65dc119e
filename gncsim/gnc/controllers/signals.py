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

import math
from collections.abc import Mapping

import numpy as np
from numba import njit

__all__ = ["SIGNALS", "RATE_OF", "SIGNAL_INDEX", "dcm_bi_batch", "measure", "SignalMeter", "Signals", "signal_table"]

#: Signal names a controller can read.
SIGNALS = ("roll_rate", "pitch_rate", "yaw_rate", "roll_angle", "pitch_angle", "yaw_angle")

#: The rate of each angle signal (its derivative, exactly or for a small tilt).
RATE_OF = {"roll_angle": "roll_rate", "pitch_angle": "pitch_rate", "yaw_angle": "yaw_rate"}

#: Column of each signal in :attr:`SignalMeter.values`.
SIGNAL_INDEX = {name: j for j, name in enumerate(SIGNALS)}


class Signals(Mapping):
    """The signals of one sample by name, ``{name: (N,)}``: read-only columns of the table they come from.

    Attributes
    ----------
    table : ndarray (N, 6)
        The signals in the order of :data:`SIGNALS`.
    """

    def __init__(self, table: np.ndarray):
        self.table = table

    def __getitem__(self, name: str) -> np.ndarray:
        return self.table[:, SIGNAL_INDEX[name]]

    def __iter__(self):
        return iter(SIGNALS)

    def __len__(self) -> int:
        return len(SIGNALS)


def signal_table(signals, n: int) -> np.ndarray:
    """The ``(N, 6)`` table of signals given by name (:class:`Signals` or any mapping; absent ones are 0)."""
    table = getattr(signals, "table", None)
    if table is not None:
        return table
    table = np.zeros((n, len(SIGNALS)))
    for j, name in enumerate(SIGNALS):
        if name in signals:
            table[:, j] = signals[name]
    return table


@njit(cache=True)
def _dcm_row(q0, q1, q2, q3, c, i):
    """C_BI of eq. (6) of the quaternion (q0, q1, q2, q3), normalised first, into ``c[i]``."""
    norm = math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    q0, q1, q2, q3 = q0 / norm, q1 / norm, q2 / norm, q3 / norm
    c[i, 0, 0] = q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3
    c[i, 0, 1] = 2.0 * (q1 * q2 + q0 * q3)
    c[i, 0, 2] = 2.0 * (q1 * q3 - q0 * q2)
    c[i, 1, 0] = 2.0 * (q1 * q2 - q0 * q3)
    c[i, 1, 1] = q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3
    c[i, 1, 2] = 2.0 * (q2 * q3 + q0 * q1)
    c[i, 2, 0] = 2.0 * (q1 * q3 + q0 * q2)
    c[i, 2, 1] = 2.0 * (q2 * q3 - q0 * q1)
    c[i, 2, 2] = q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3


@njit(cache=True)
def _dcm_bi_into(q, c):
    """C_BI of eq. (6) of every row of ``q`` ``(N, 4)`` into ``c`` ``(N, 3, 3)`` (the unit quaternion first)."""
    for i in range(q.shape[0]):
        _dcm_row(q[i, 0], q[i, 1], q[i, 2], q[i, 3], c, i)


def dcm_bi_batch(q: np.ndarray) -> np.ndarray:
    """C_BI of eq. (6) for every quaternion ``(N, 4)`` (scalar first): inertial → body, ``(N, 3, 3)``."""
    q = np.ascontiguousarray(q, dtype=float)
    c = np.empty((q.shape[0], 3, 3))
    _dcm_bi_into(q, c)
    return c


@njit(cache=True)
def _measure(state, values, c, y, x, vertical):
    """One pass over the estimates ``(N, 14)``: the rates into ``values``, C_BI into ``c``, the atan2 arguments of
    the tilt angles into columns 1-2 of ``y`` and ``x``, and the ENU vertical velocity (C_BIᵀ v_B)_z."""
    for i in range(state.shape[0]):
        values[i, 0] = state[i, 10]
        values[i, 1] = state[i, 11]
        values[i, 2] = state[i, 12]
        _dcm_row(state[i, 6], state[i, 7], state[i, 8], state[i, 9], c, i)
        y[i, 1] = c[i, 2, 2]          # pitch: atan2(u_z, u_x), u_B = C_BI (0, 0, 1)
        x[i, 1] = c[i, 0, 2]
        y[i, 2] = -c[i, 1, 2]         # yaw: atan2(-u_y, u_x)
        x[i, 2] = c[i, 0, 2]
        vertical[i] = c[i, 0, 2] * state[i, 3] + c[i, 1, 2] * state[i, 4] + c[i, 2, 2] * state[i, 5]


class SignalMeter:
    """The signals of a batch of estimates, each computed once per sample (one compiled pass over the batch).

    Parameters
    ----------
    reference_q : ndarray (N, 4)
        The reference attitudes of the roll angle (the first estimate the controller saw).
    names : sequence of str
        The signals wanted; the angles are evaluated only when one of them is wanted.

    Attributes
    ----------
    values : ndarray (N, 6)
        After :meth:`update`: the signals in the order of :data:`SIGNALS` (the columns not wanted are 0).
    vertical_velocity : ndarray (N,)
        After :meth:`update`: the ENU vertical velocity of the estimate, m/s (the third row of C_BIᵀ v_B), for
        the activation window's apogee.
    """

    def __init__(self, reference_q: np.ndarray, names=SIGNALS):
        names = set(names)
        self._roll = "roll_angle" in names
        self._tilt = bool(names & {"pitch_angle", "yaw_angle"})
        # C_BI(q_ref)ᵀ, as the view the product below has always used
        self._reference_t = np.transpose(dcm_bi_batch(reference_q), (0, 2, 1))

    def update(self, state: np.ndarray) -> np.ndarray:
        """Every wanted signal of estimated states ``(N, 14)``; returns :attr:`values`."""
        state = np.ascontiguousarray(state, dtype=float)
        n = state.shape[0]
        values = np.zeros((n, 6))
        c = np.empty((n, 3, 3))
        y = np.zeros((n, 3))
        x = np.zeros((n, 3))
        self.vertical_velocity = np.empty(n)
        _measure(state, values, c, y, x, self.vertical_velocity)
        if self._roll:                                    # C = C_BI(q) C_BI(q_ref)ᵀ: φ = atan2(C₂₃, C₂₂)
            rel = c @ self._reference_t
            y[:, 0] = rel[:, 1, 2]
            x[:, 0] = rel[:, 1, 1]
        if self._roll or self._tilt:
            values[:, 3:6] = np.arctan2(y, x)
        self.values = values
        return values

    def as_dict(self) -> Signals:
        """:attr:`values` by signal name, ``{name: (N,)}``."""
        return Signals(self.values)


def measure(state: np.ndarray, reference_q: np.ndarray) -> dict[str, np.ndarray]:
    """Every signal of :data:`SIGNALS` from estimated states ``(N, 14)`` and reference attitudes ``(N, 4)``."""
    meter = SignalMeter(reference_q)
    meter.update(state)
    return {name: values.copy() for name, values in meter.as_dict().items()}
