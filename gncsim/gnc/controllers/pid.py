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

from .base import AXIS_INDEX, ControllerBlock, check_signals
from .signals import RATE_OF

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

    def reset_law(self, n):
        """Zero the integrators and the derivative filters."""
        k = len(self.loops)
        for lp in self.loops:
            for key in ("kp", "ki", "kd"):
                gain = getattr(lp, key)
                if np.ndim(gain) and np.shape(gain) != (n,):
                    raise ValueError(f"PID {key} of the {lp.axis} loop has {np.size(gain)} values for a batch of {n} flights")
        self.integral = np.zeros((n, k))
        self.rate_f = np.zeros((n, k))
        self.prev = np.full((n, k), np.nan)
        self.saturated = np.zeros((n, k), dtype=bool)

    def law(self, t, signals, active):
        """One PID sample per loop, vectorised over the flights."""
        out = np.zeros((active.shape[0], 3))
        for j, lp in enumerate(self.loops):
            y = signals[lp.signal]
            e = lp.setpoint - y
            if lp.signal in RATE_OF:
                ydot = signals[RATE_OF[lp.signal]]
            else:
                prev = np.where(np.isnan(self.prev[:, j]), y, self.prev[:, j])
                ydot = (lp.tf * self.rate_f[:, j] + (y - prev)) / (lp.tf + self.dt)
                self.rate_f[:, j] = np.where(active, ydot, 0.0)
                self.prev[:, j] = np.where(active, y, np.nan)
            p_d = lp.kp * e - lp.kd * ydot
            u_try = p_d + lp.ki * (self.integral[:, j] + e * self.dt)
            winding = (np.abs(u_try) > lp.limit) & (np.sign(e * lp.ki) == np.sign(u_try))
            integrate = active & ~winding
            self.integral[:, j] = np.where(integrate, self.integral[:, j] + e * self.dt,
                                           np.where(active, self.integral[:, j], 0.0))
            u = p_d + lp.ki * self.integral[:, j]
            self.saturated[:, j] = active & (np.abs(u) > lp.limit)
            out[:, lp.column] = np.clip(u, -lp.limit, lp.limit)
        return out
