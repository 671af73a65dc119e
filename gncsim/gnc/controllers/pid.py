"""PID loops: roll rate, roll angle, pitch/yaw attitude or rate, with anti-windup, a derivative filter and limits.

Each loop drives one command axis from one signal
(:mod:`gncsim.gnc.controllers.signals`):

    e = r − y,   u = sat(k_p e + k_i ∫e dt − k_d ẏ_f)

The derivative acts on the measurement (no kick on a set-point change). For
an angle signal ẏ is its rate from the estimate (exact, no filter); for a rate
signal it is the backward difference through a first-order filter of time
constant T_f, ``ẏ_f[k] = (T_f ẏ_f[k−1] + y[k] − y[k−1]) / (T_f + T)`` (backward
Euler of ``s / (1 + T_f s)``). Anti-windup by clamping: the integrator holds
while the output is saturated and the error would drive it further. The
integral is zero until the activation window opens.
"""

from __future__ import annotations

import math

import numpy as np

from ...dynamics.jit import njit
from ..scalar_math import sign
from .base import AXIS_INDEX, ControllerBlock, check_signals
from .signals import RATE_OF, SIGNAL_INDEX, signal_table

__all__ = ["PIDController", "PIDLoop"]


class PIDLoop:
    """One loop's gains and limits.

    Parameters
    ----------
    axis : str
        ``roll``, ``pitch`` or ``yaw``: the command column it writes.
    signal : str
        What it measures.
    kp, ki, kd : float or array_like (N,)
        Gains (command units per rad, rad/s …); one per flight for a batch (contract C3).
    setpoint : float
        Reference r.
    output_limit : float
        |u| limit (``inf`` for none).
    derivative_filter : float
        T_f, s (rate signals only).
    """

    def __init__(self, axis, signal, *, kp=0.0, ki=0.0, kd=0.0, setpoint=0.0, output_limit=math.inf,
                 derivative_filter=0.0):
        if axis not in AXIS_INDEX:
            raise ValueError(f"axis must be roll, pitch or yaw, got {axis!r}")
        self.axis, self.column = axis, AXIS_INDEX[axis]
        self.signal = check_signals(signal, "signal")[0]
        values = {"kp": kp, "ki": ki, "kd": kd, "setpoint": setpoint, "output_limit": output_limit,
                  "derivative_filter": derivative_filter}
        for key, value in values.items():
            a = np.asarray(value, dtype=float)
            if a.ndim > (1 if key in ("kp", "ki", "kd") else 0):
                raise ValueError(f"{key} must be a number{' or one per flight' if key in ('kp', 'ki', 'kd') else ''}, "
                                 f"got shape {a.shape}")
            if np.any(np.isnan(a)) or (key not in ("setpoint", "output_limit") and not np.all(np.isfinite(a))):
                raise ValueError(f"{key} must be finite, got {value!r}")
        if float(output_limit) <= 0.0:
            raise ValueError(f"output_limit must be positive, got {output_limit!r}")
        if float(derivative_filter) < 0.0:
            raise ValueError(f"derivative_filter must be zero or positive, got {derivative_filter!r}")
        self.kp, self.ki, self.kd = (float(g) if np.ndim(g) == 0 else np.asarray(g, dtype=float).copy()
                                     for g in (kp, ki, kd))
        self.setpoint, self.limit, self.tf = float(setpoint), float(output_limit), float(derivative_filter)


class PIDController(ControllerBlock):
    """PID loops on one or more axes (``type: pid``).

    Parameters
    ----------
    name, rate_hz, enable, disable
        See :class:`~gncsim.gnc.controllers.base.ControllerBlock`.
    loops : list of dict
        :class:`PIDLoop` parameters, at most one loop per axis.
    """

    def __init__(self, name="controller", rate_hz=100.0, *, loops, enable="rail_exit", disable="apogee",
                 sources=None):
        super().__init__(name, rate_hz, enable=enable, disable=disable, sources=sources)
        if isinstance(loops, dict):
            loops = [loops]
        self.loops = [lp if isinstance(lp, PIDLoop) else PIDLoop(**lp) for lp in loops]
        if not self.loops:
            raise ValueError("a PID controller needs at least one loop")
        axes = [lp.axis for lp in self.loops]
        if len(set(axes)) != len(axes):
            raise ValueError(f"two PID loops drive the same axis ({axes})")

    def signal_names(self):
        """Each loop's signal, and the rate of an angle signal (its derivative)."""
        names = [lp.signal for lp in self.loops] + [RATE_OF[lp.signal] for lp in self.loops if lp.signal in RATE_OF]
        return tuple(dict.fromkeys(names))

    def reset_law(self, n):
        """Zero the integrators and the derivative filters."""
        k = len(self.loops)
        self._gains = np.empty((n, k, 3))           # kp, ki, kd of every flight and loop (contract C3)
        for j, lp in enumerate(self.loops):
            for g, key in enumerate(("kp", "ki", "kd")):
                gain = getattr(lp, key)
                if np.ndim(gain) and np.shape(gain) != (n,):
                    raise ValueError(f"PID {key} of the {lp.axis} loop has {np.size(gain)} values for a batch of {n} flights")
                self._gains[:, j, g] = gain
        self._signal = np.array([SIGNAL_INDEX[lp.signal] for lp in self.loops], dtype=np.int64)
        self._rate_signal = np.array([SIGNAL_INDEX[RATE_OF[lp.signal]] if lp.signal in RATE_OF else -1
                                      for lp in self.loops], dtype=np.int64)
        self._column = np.array([lp.column for lp in self.loops], dtype=np.int64)
        self._setpoint = np.array([lp.setpoint for lp in self.loops])
        self._limit = np.array([lp.limit for lp in self.loops])
        self._tf = np.array([lp.tf for lp in self.loops])
        self.integral = np.zeros((n, k))
        self.rate_f = np.zeros((n, k))
        self.prev = np.full((n, k), np.nan)
        self.saturated = np.zeros((n, k), dtype=bool)

    def law(self, t, signals, active):
        """One PID sample per loop, vectorised over the flights (one compiled pass)."""
        out = np.zeros((active.shape[0], 3))
        _pid(signal_table(signals, active.shape[0]), np.ascontiguousarray(active), self.dt, self._gains, self._signal,
             self._rate_signal, self._column, self._setpoint, self._limit, self._tf, self.integral, self.rate_f,
             self.prev, self.saturated, out)
        return out


@njit(cache=True)
def _pid(values, active, dt, gains, signal, rate_signal, column, setpoint, limit, tf, integral, rate_f, prev,
         saturated, out):
    """Every loop of every flight at one sample (the module's law; the loop state in place, ``out`` ``(N, 3)``)."""
    for i in range(values.shape[0]):
        on = active[i]
        for j in range(signal.shape[0]):
            kp, ki, kd = gains[i, j, 0], gains[i, j, 1], gains[i, j, 2]
            y = values[i, signal[j]]
            e = setpoint[j] - y
            if rate_signal[j] >= 0:                 # an angle: its rate from the estimate
                ydot = values[i, rate_signal[j]]
            else:                                   # a rate: filtered backward difference
                p = prev[i, j]
                if p != p:
                    p = y
                ydot = (tf[j] * rate_f[i, j] + (y - p)) / (tf[j] + dt)
                rate_f[i, j] = ydot if on else 0.0
                prev[i, j] = y if on else math.nan
            p_d = kp * e - kd * ydot
            u_try = p_d + ki * (integral[i, j] + e * dt)
            winding = abs(u_try) > limit[j] and sign(e * ki) == sign(u_try)
            if on and not winding:
                integral[i, j] = integral[i, j] + e * dt
            elif not on:
                integral[i, j] = 0.0
            u = p_d + ki * integral[i, j]
            lim = limit[j]
            saturated[i, j] = on and abs(u) > lim
            if u < -lim:
                u = -lim
            elif u > lim:
                u = lim
            out[i, column[j]] = u
