"""Servo dynamics for a bank of channels (fin panels, gimbal axes), integrated exactly between samples.

A servo follows its command ``c`` held between samples. Two models:

* first order, ``τ δ̇ = c − δ``, with a rate limit ``|δ̇| ≤ R``. For a held
  command its solution is piecewise closed form: the servo slews at ``±R``
  while ``|c − δ| > R τ``, then decays exponentially. :meth:`ServoBank.advance`
  evaluates it exactly for any interval, so the lag is not aliased by the
  sample rate.
* second order, ``δ̈ = ω_n² (c − δ) − 2 ζ ω_n δ̇``, discretised exactly for a
  held command (the matrix exponential of the augmented system) and
  sub-stepped at a fixed internal rate; the rate and deflection limits are
  applied after each sub-step.

Before it reaches the dynamics the command is quantised to the servo's
resolution, clipped to the deflection limit, and ignored inside the deadband
(an error ``|c − δ|`` smaller than the deadband leaves the servo where it is).
The output shaft follows the servo through the backlash (play): it moves only
when the servo is more than half the play away from it.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import expm

__all__ = ["ServoBank"]


class ServoBank:
    """``k`` identical servos for each of ``N`` flights.

    Parameters
    ----------
    order : int
        1 (time constant) or 2 (natural frequency and damping).
    time_constant : float
        τ, s (first order; 0 for an ideal servo that reaches the command at once, within its rate limit).
    natural_frequency, damping : float
        ω_n, rad/s, and ζ (second order).
    rate_limit : float
        Maximum |δ̇|, rad/s (``inf`` for none).
    max_deflection : float
        Maximum |δ|, rad.
    deadband, backlash, resolution : float
        Deadband on the servo error, play of the output shaft, command quantum; rad (0 for none).
    internal_rate_hz : float
        Sub-step rate of the second-order model, Hz.
    """

    def __init__(self, *, order: int = 1, time_constant: float = 0.02, natural_frequency: float = 60.0,
                 damping: float = 0.7, rate_limit: float = math.inf, max_deflection: float = math.radians(10.0),
                 deadband: float = 0.0, backlash: float = 0.0, resolution: float = 0.0,
                 internal_rate_hz: float = 2000.0):
        if order not in (1, 2):
            raise ValueError(f"servo order must be 1 or 2, got {order!r}")
        checks = {"time_constant": time_constant, "natural_frequency": natural_frequency, "damping": damping,
                  "rate_limit": rate_limit, "max_deflection": max_deflection, "deadband": deadband,
                  "backlash": backlash, "resolution": resolution, "internal_rate_hz": internal_rate_hz}
        for key, value in checks.items():
            value = float(value)
            if math.isnan(value) or value < 0.0:
                raise ValueError(f"servo {key} must be zero or positive, got {value!r}")
        for key in ("natural_frequency", "rate_limit", "max_deflection", "internal_rate_hz"):
            if not float(checks[key]) > 0.0:
                raise ValueError(f"servo {key} must be positive, got {checks[key]!r}")
        self.order = int(order)
        self.tau = float(time_constant)
        self.wn = float(natural_frequency)
        self.zeta = float(damping)
        self.rate_limit = float(rate_limit)
        self.max_deflection = float(max_deflection)
        self.deadband = float(deadband)
        self.backlash = float(backlash)
        self.resolution = float(resolution)
        self.internal_dt = 1.0 / float(internal_rate_hz)
        self._phi_cache: dict[float, np.ndarray] = {}
        self.reset(1, 1)

    def reset(self, n: int, k: int) -> None:
        """Zero the servos of a batch of ``n`` flights, ``k`` channels each."""
        self.position = np.zeros((n, k))     # servo (motor side)
        self.rate = np.zeros((n, k))
        self.output = np.zeros((n, k))       # output shaft, after the backlash
        self.command = np.zeros((n, k))      # held, after resolution, limit and deadband
        self.saturated = np.zeros((n, k), dtype=bool)
        self.peak_deflection = np.zeros(n)   # max |output| over the channels, rad
        self.peak_rate = np.zeros(n)         # max |servo rate|, rad/s
        self.saturation_time = np.zeros(n)   # time with some channel's command beyond the limit, s
        self.effort = np.zeros(n)            # ∫ Σ |output| dt, rad·s

    def set_command(self, command: np.ndarray) -> None:
        """Latch a new command (rad), held until the next call."""
        c = np.asarray(command, dtype=float)
        if self.resolution > 0.0:
            c = np.round(c / self.resolution) * self.resolution
        self.saturated = np.abs(c) > self.max_deflection
        c = np.clip(c, -self.max_deflection, self.max_deflection)
        if self.deadband > 0.0:
            c = np.where(np.abs(c - self.position) <= self.deadband, self.position, c)
        self.command = c

    def advance(self, h: float) -> np.ndarray:
        """Integrate every servo over ``h`` seconds with the held command; returns the output shaft angle."""
        h = float(h)
        if h > 0.0:
            self.effort += h * np.abs(self.output).sum(axis=1)      # the output held over the interval
            self.saturation_time += h * self.saturated.any(axis=1)
            if self.order == 1:
                self._first_order(h)
            else:
                steps = max(1, math.ceil(h / self.internal_dt - 1e-9))
                sub = h / steps
                for _ in range(steps):
                    self._second_order(sub)
        if self.backlash > 0.0:
            half = 0.5 * self.backlash
            self.output = np.clip(self.output, self.position - half, self.position + half)
        else:
            self.output = self.position.copy()
        if self.output.size:
            self.peak_deflection = np.maximum(self.peak_deflection, np.abs(self.output).max(axis=1))
            self.peak_rate = np.maximum(self.peak_rate, np.abs(self.rate).max(axis=1))
        return self.output

    def metrics(self, i: int = 0) -> dict:
        """Peak deflection (deg) and rate (deg/s), saturation time (s) and effort ∫Σ|δ|dt (deg·s) of flight ``i``."""
        return {"peak_deflection_deg": math.degrees(self.peak_deflection[i]),
                "peak_rate_dps": math.degrees(self.peak_rate[i]),
                "saturation_time_s": float(self.saturation_time[i]), "effort_deg_s": math.degrees(self.effort[i])}

    # -------------------------------------------------------------- models
    def _first_order(self, h: float) -> None:
        c, x0, R, tau = self.command, self.position, self.rate_limit, self.tau
        e0 = c - x0
        s = np.sign(e0)
        band = R * tau                              # the error below which the servo is linear
        if tau == 0.0:
            x = x0 + np.clip(e0, -R * h, R * h)
            rate = (x - x0) / h
        elif not math.isfinite(R):
            x = c - e0 * math.exp(-h / tau)
            rate = (c - x) / tau
        else:
            slew = np.abs(e0) > band
            t_slew = np.where(slew, (np.abs(e0) - band) / R, 0.0)
            slewing = h <= t_slew
            e_lin = np.where(slew, s * band, e0)                        # error when the linear part starts
            x_lin = c - e_lin * np.exp(-(h - np.minimum(t_slew, h)) / tau)
            x = np.where(slewing, x0 + s * R * h, x_lin)
            rate = np.where(slewing, s * R, (c - x) / tau)
        self.position = np.clip(x, -self.max_deflection, self.max_deflection)
        self.rate = rate

    def _phi(self, h: float) -> np.ndarray:
        phi = self._phi_cache.get(h)
        if phi is None:
            wn, z = self.wn, self.zeta
            a = np.array([[0.0, 1.0, 0.0], [-wn * wn, -2.0 * z * wn, wn * wn], [0.0, 0.0, 0.0]])
            phi = expm(a * h)[:2, :]
            self._phi_cache[h] = phi
        return phi

    def _second_order(self, h: float) -> None:
        phi = self._phi(h)
        x0, v0, c = self.position, self.rate, self.command
        x = phi[0, 0] * x0 + phi[0, 1] * v0 + phi[0, 2] * c
        v = phi[1, 0] * x0 + phi[1, 1] * v0 + phi[1, 2] * c
        R, lim = self.rate_limit, self.max_deflection
        if math.isfinite(R):
            x = np.clip(x, x0 - R * h, x0 + R * h)
            v = np.clip(v, -R, R)
        pinned = ((x >= lim) & (v > 0.0)) | ((x <= -lim) & (v < 0.0))
        self.position = np.clip(x, -lim, lim)
        self.rate = np.where(pinned, 0.0, v)
