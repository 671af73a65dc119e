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

__all__ = ["ServoBank", "DISPERSIBLE"]


#: Servo fields that may hold one value per flight (contract C3).
DISPERSIBLE = ("time_constant", "natural_frequency", "damping", "rate_limit", "max_deflection")


class ServoBank:
    """``k`` identical servos for each of ``N`` flights.

    Parameters
    ----------
    order : int
        1 (time constant) or 2 (natural frequency and damping).
    time_constant : float or array_like (N,)
        τ, s (first order; 0 for an ideal servo that reaches the command at once, within its rate limit).
    natural_frequency, damping : float or array_like (N,)
        ω_n, rad/s, and ζ (second order).
    rate_limit : float or array_like (N,)
        Maximum |δ̇|, rad/s (``inf`` for none).
    max_deflection : float or array_like (N,)
        Maximum |δ|, rad.
    deadband, backlash, resolution : float
        Deadband on the servo error, play of the output shaft, command quantum; rad (0 for none).
    internal_rate_hz : float
        Sub-step rate of the second-order model, Hz.

    The five dynamic fields take one value per flight (contract C3): the servos of flight i then have
    flight i's values, exactly as if it flew alone.
    """

    def __init__(self, *, order: int = 1, time_constant=0.02, natural_frequency=60.0,
                 damping=0.7, rate_limit=math.inf, max_deflection=math.radians(10.0),
                 deadband: float = 0.0, backlash: float = 0.0, resolution: float = 0.0,
                 internal_rate_hz: float = 2000.0):
        if order not in (1, 2):
            raise ValueError(f"servo order must be 1 or 2, got {order!r}")
        checks = {"time_constant": time_constant, "natural_frequency": natural_frequency, "damping": damping,
                  "rate_limit": rate_limit, "max_deflection": max_deflection, "deadband": deadband,
                  "backlash": backlash, "resolution": resolution, "internal_rate_hz": internal_rate_hz}
        for key, value in checks.items():
            a = np.asarray(value, dtype=float)
            if a.ndim > (1 if key in DISPERSIBLE else 0):
                raise ValueError(f"servo {key} must be a number{' or one per flight' if key in DISPERSIBLE else ''}, "
                                 f"got shape {a.shape}")
            if np.any(np.isnan(a)) or np.any(a < 0.0):
                raise ValueError(f"servo {key} must be zero or positive, got {value!r}")
        for key in ("natural_frequency", "rate_limit", "max_deflection", "internal_rate_hz"):
            if not np.all(np.asarray(checks[key], dtype=float) > 0.0):
                raise ValueError(f"servo {key} must be positive, got {checks[key]!r}")
        self.order = int(order)
        as_given = lambda v: float(v) if np.ndim(v) == 0 else np.asarray(v, dtype=float).copy()  # noqa: E731
        self.tau = as_given(time_constant)
        self.wn = as_given(natural_frequency)
        self.zeta = as_given(damping)
        self.rate_limit = as_given(rate_limit)
        self.max_deflection = as_given(max_deflection)
        self.deadband = float(deadband)
        self.backlash = float(backlash)
        self.resolution = float(resolution)
        self.internal_dt = 1.0 / float(internal_rate_hz)
        self._phi_cache: dict[float, tuple] = {}
        sizes = {np.size(v) for v in (self.tau, self.wn, self.zeta, self.rate_limit, self.max_deflection) if np.ndim(v)}
        if len(sizes) > 1:
            raise ValueError(f"the servo's per-flight fields have different numbers of flights ({sorted(sizes)})")
        self.reset(sizes.pop() if sizes else 1, 1)

    def _column(self, value, n: int, key: str) -> np.ndarray:
        """A dynamic field as an (N, 1) column (one row per flight, broadcast over the channels)."""
        a = np.asarray(value, dtype=float)
        if a.ndim == 1 and a.shape != (n,):
            raise ValueError(f"servo {key} has {a.size} values for a batch of {n} flights")
        return np.ascontiguousarray(np.broadcast_to(a, (n,)), dtype=float).reshape(n, 1)

    def reset(self, n: int, k: int) -> None:
        """Zero the servos of a batch of ``n`` flights, ``k`` channels each."""
        self._tau = self._column(self.tau, n, "time_constant")
        self._wn = self._column(self.wn, n, "natural_frequency")
        self._zeta = self._column(self.zeta, n, "damping")
        self._rate = self._column(self.rate_limit, n, "rate_limit")
        self._lim = self._column(self.max_deflection, n, "max_deflection")
        # which closed form of the first-order model each flight's servo takes
        self._ideal = self._tau == 0.0
        self._free = ~self._ideal & ~np.isfinite(self._rate)
        self._kinds = (bool(self._ideal.any()), bool(self._free.any()), bool((~self._ideal & ~self._free).any()))
        self._phi_cache = {}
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
        self.saturated = np.abs(c) > self._lim
        c = np.clip(c, -self._lim, self._lim)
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
        c, x0, R, tau = self.command, self.position, self._rate, self._tau
        e0 = c - x0
        ideal, free, limited = self._kinds
        x = rate = None
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            if ideal:                                   # τ = 0: reaches the command within its rate limit
                x = x0 + np.clip(e0, -R * h, R * h)
                rate = (x - x0) / h
            if free:                                    # no rate limit: exponential decay
                xf = c - e0 * np.exp(-h / tau)
                rf = (c - xf) / tau
                x, rate = (xf, rf) if x is None else (np.where(self._free, xf, x), np.where(self._free, rf, rate))
            if limited:                                 # slews at ±R while |c − δ| > Rτ, then decays
                s = np.sign(e0)
                band = R * tau                          # the error below which the servo is linear
                slew = np.abs(e0) > band
                t_slew = np.where(slew, (np.abs(e0) - band) / R, 0.0)
                slewing = h <= t_slew
                e_lin = np.where(slew, s * band, e0)                    # error when the linear part starts
                x_lin = c - e_lin * np.exp(-(h - np.minimum(t_slew, h)) / tau)
                xl = np.where(slewing, x0 + s * R * h, x_lin)
                rl = np.where(slewing, s * R, (c - xl) / tau)
                if x is None:
                    x, rate = xl, rl
                else:
                    general = ~self._ideal & ~self._free
                    x, rate = np.where(general, xl, x), np.where(general, rl, rate)
        self.position = np.clip(x, -self._lim, self._lim)
        self.rate = rate

    def _phi(self, h: float) -> tuple:
        """The six coefficients of the exact step over ``h`` of every flight, (N, 1) each (one expm per distinct ω_n, ζ)."""
        phi = self._phi_cache.get(h)
        if phi is None:
            pairs, inverse = np.unique(np.concatenate([self._wn, self._zeta], axis=1), axis=0, return_inverse=True)
            blocks = np.empty((pairs.shape[0], 2, 3))
            for j, (wn, z) in enumerate(pairs):     # distinct servos, not flights: once per step length
                a = np.array([[0.0, 1.0, 0.0], [-wn * wn, -2.0 * z * wn, wn * wn], [0.0, 0.0, 0.0]])
                blocks[j] = expm(a * h)[:2, :]
            per_flight = blocks[np.asarray(inverse).reshape(-1)]
            phi = tuple(per_flight[:, r, col].reshape(-1, 1).copy() for r in range(2) for col in range(3))
            self._phi_cache[h] = phi
        return phi

    def _second_order(self, h: float) -> None:
        p00, p01, p02, p10, p11, p12 = self._phi(h)
        x0, v0, c = self.position, self.rate, self.command
        x = p00 * x0 + p01 * v0 + p02 * c
        v = p10 * x0 + p11 * v0 + p12 * c
        R, lim = self._rate, self._lim
        x = np.clip(x, x0 - R * h, x0 + R * h)      # the identity where there is no rate limit (R = ∞)
        v = np.clip(v, -R, R)
        pinned = ((x >= lim) & (v > 0.0)) | ((x <= -lim) & (v < 0.0))
        self.position = np.clip(x, -lim, lim)
        self.rate = np.where(pinned, 0.0, v)
