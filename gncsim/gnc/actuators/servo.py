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

from ...dynamics.jit import njit
from ..scalar_math import clip, maximum, sign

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
        # which closed form of the first-order model each flight's servo takes: 0 ideal (τ = 0), 1 free (no rate
        # limit), 2 rate-limited
        ideal = self._tau[:, 0] == 0.0
        self._kind = np.where(ideal, 0, np.where(~np.isfinite(self._rate[:, 0]), 1, 2)).astype(np.int64)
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
        c = np.ascontiguousarray(command, dtype=float)
        self.command = np.empty(c.shape)
        self.saturated = np.empty(c.shape, dtype=np.bool_)
        _latch_command(c, self.position, self._lim, self.resolution, self.deadband, self.command, self.saturated)

    def advance(self, h: float) -> np.ndarray:
        """Integrate every servo over ``h`` seconds with the held command; returns the output shaft angle."""
        h = float(h)
        if h > 0.0 and self.order == 1 and self.output.shape[1] < 8:    # the common case: two compiled calls
            decay = np.exp(_first_order_begin(h, self.output, self.saturated, self.effort, self.saturation_time,
                                              self.command, self.position, self._rate, self._tau, self._kind))
            position, rate, output = (np.empty(self.position.shape) for _ in range(3))
            _first_order_end(h, self.command, self.position, self._rate, self._tau, self._lim, self._kind, decay,
                             position, rate, self.output, output, 0.5 * self.backlash, self.backlash > 0.0,
                             self.peak_deflection, self.peak_rate)
            self.position, self.rate, self.output = position, rate, output
            return output
        if h > 0.0:
            if self.output.shape[1] < 8:
                _account(h, self.output, self.saturated, self.effort, self.saturation_time)
            else:                                   # numpy's pairwise sum from 8 terms on
                self.effort += h * np.abs(self.output).sum(axis=1)
                self.saturation_time += h * self.saturated.any(axis=1)
            if self.order == 1:
                self._first_order(h)
            else:
                steps = max(1, math.ceil(h / self.internal_dt - 1e-9))
                sub = h / steps
                position, rate = np.empty(self.position.shape), np.empty(self.rate.shape)
                _second_order(steps, sub, *self._phi(sub), self.position, self.rate, self.command, self._rate,
                              self._lim, position, rate)
                self.position, self.rate = position, rate
        output = np.empty(self.position.shape)
        _shaft(self.position, self.rate, self.output, output, 0.5 * self.backlash, self.backlash > 0.0,
               self.peak_deflection, self.peak_rate)
        self.output = output
        return output

    def metrics(self, i: int = 0) -> dict:
        """Peak deflection (deg) and rate (deg/s), saturation time (s) and effort ∫Σ|δ|dt (deg·s) of flight ``i``."""
        return {"peak_deflection_deg": math.degrees(self.peak_deflection[i]),
                "peak_rate_dps": math.degrees(self.peak_rate[i]),
                "saturation_time_s": float(self.saturation_time[i]), "effort_deg_s": math.degrees(self.effort[i])}

    # -------------------------------------------------------------- models
    def _first_order(self, h: float) -> None:
        # the exponentials are numpy's (the same values as the array expressions of the model had)
        decay = np.exp(_first_order_exponent(h, self.command, self.position, self._rate, self._tau, self._kind))
        position, rate = np.empty(self.position.shape), np.empty(self.rate.shape)
        _first_order(h, self.command, self.position, self._rate, self._tau, self._lim, self._kind, decay,
                     position, rate)
        self.position, self.rate = position, rate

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


# ------------------------------------------------------------------ compiled steps (one pass over the batch)
@njit(cache=True)
def _latch_command(c, position, lim, resolution, deadband, command, saturated):
    """Resolution, deflection limit and deadband of the commands ``c`` ``(N, k)`` into ``command``, ``saturated``."""
    for i in range(c.shape[0]):
        limit = lim[i, 0]
        for j in range(c.shape[1]):
            x = c[i, j]
            if resolution > 0.0:
                x = np.round(x / resolution) * resolution
            saturated[i, j] = abs(x) > limit
            x = clip(x, -limit, limit)
            if deadband > 0.0 and abs(x - position[i, j]) <= deadband:
                x = position[i, j]
            command[i, j] = x


@njit(cache=True)
def _account(h, output, saturated, effort, saturation_time):
    """Effort ∫Σ|δ|dt and saturation time over ``h`` of the output held and the saturation latched (in place)."""
    for i in range(output.shape[0]):
        total = 0.0
        any_saturated = False
        for j in range(output.shape[1]):
            total += abs(output[i, j])
            any_saturated = any_saturated or saturated[i, j]
        effort[i] += h * total
        saturation_time[i] += h * (1.0 if any_saturated else 0.0)


@njit(cache=True)
def _first_order_exponent(h, command, position, rate_limit, tau, kind):
    """The exponent of the decay over ``h`` of every first-order servo (0 for an ideal one), ``(N, k)``."""
    out = np.zeros(command.shape)
    for i in range(command.shape[0]):
        if kind[i] == 1:
            for j in range(command.shape[1]):
                out[i, j] = -h / tau[i, 0]
        elif kind[i] == 2:
            R, t = rate_limit[i, 0], tau[i, 0]
            band = R * t
            for j in range(command.shape[1]):
                error = abs(command[i, j] - position[i, j])
                t_slew = (error - band) / R if error > band else 0.0
                out[i, j] = -(h - min(t_slew, h)) / t
    return out


@njit(cache=True)
def _first_order(h, command, position, rate_limit, tau, lim, kind, decay, new_position, new_rate):
    """First-order servos over ``h`` with the held command, in closed form (``decay`` = exp of the exponent)."""
    for i in range(command.shape[0]):
        R, t, limit = rate_limit[i, 0], tau[i, 0], lim[i, 0]
        for j in range(command.shape[1]):
            c, x0 = command[i, j], position[i, j]
            e0 = c - x0
            if kind[i] == 0:                            # τ = 0: reaches the command within its rate limit
                x = x0 + clip(e0, -R * h, R * h)
                r = (x - x0) / h
            elif kind[i] == 1:                          # no rate limit: exponential decay
                x = c - e0 * decay[i, j]
                r = (c - x) / t
            else:                                       # slews at ±R while |c − δ| > Rτ, then decays
                s = sign(e0)
                band = R * t                            # the error below which the servo is linear
                slew = abs(e0) > band
                t_slew = (abs(e0) - band) / R if slew else 0.0
                e_lin = s * band if slew else e0        # error when the linear part starts
                if h <= t_slew:
                    x = x0 + s * R * h
                    r = s * R
                else:
                    x = c - e_lin * decay[i, j]
                    r = (c - x) / t
            new_position[i, j] = clip(x, -limit, limit)
            new_rate[i, j] = r


@njit(cache=True)
def _first_order_begin(h, output, saturated, effort, saturation_time, command, position, rate_limit, tau, kind):
    """The interval's effort and saturation time, then the first-order decay exponents (numpy takes their exp)."""
    _account(h, output, saturated, effort, saturation_time)
    return _first_order_exponent(h, command, position, rate_limit, tau, kind)


@njit(cache=True)
def _first_order_end(h, command, position, rate_limit, tau, lim, kind, decay, new_position, new_rate, output,
                     new_output, half_play, backlash, peak_deflection, peak_rate):
    """The first-order step with its decays, then the output shaft and the peaks."""
    _first_order(h, command, position, rate_limit, tau, lim, kind, decay, new_position, new_rate)
    _shaft(new_position, new_rate, output, new_output, half_play, backlash, peak_deflection, peak_rate)


@njit(cache=True)
def _second_order(steps, h, p00, p01, p02, p10, p11, p12, position, rate, command, rate_limit, lim, new_position,
                  new_rate):
    """``steps`` exact sub-steps of ``h`` of the second-order servos, the limits applied after each."""
    for i in range(command.shape[0]):
        R, limit = rate_limit[i, 0], lim[i, 0]
        for j in range(command.shape[1]):
            x0, v0, c = position[i, j], rate[i, j], command[i, j]
            for _ in range(steps):
                x = p00[i, 0] * x0 + p01[i, 0] * v0 + p02[i, 0] * c
                v = p10[i, 0] * x0 + p11[i, 0] * v0 + p12[i, 0] * c
                x = clip(x, x0 - R * h, x0 + R * h)    # the identity where there is no rate limit (R = ∞)
                v = clip(v, -R, R)
                pinned = (x >= limit and v > 0.0) or (x <= -limit and v < 0.0)
                x0 = clip(x, -limit, limit)
                v0 = 0.0 if pinned else v
            new_position[i, j] = x0
            new_rate[i, j] = v0


@njit(cache=True)
def _shaft(position, rate, output, new_output, half_play, backlash, peak_deflection, peak_rate):
    """The output shaft through the backlash into ``new_output``; the peaks of |δ| and |δ̇| (in place)."""
    for i in range(position.shape[0]):
        peak, fastest = 0.0, 0.0
        for j in range(position.shape[1]):
            x = position[i, j]
            out = clip(output[i, j], x - half_play, x + half_play) if backlash else x
            new_output[i, j] = out
            peak = abs(out) if j == 0 else maximum(peak, abs(out))
            fastest = abs(rate[i, j]) if j == 0 else maximum(fastest, abs(rate[i, j]))
        if position.shape[1]:
            peak_deflection[i] = maximum(peak_deflection[i], peak)
            peak_rate[i] = maximum(peak_rate[i], fastest)
