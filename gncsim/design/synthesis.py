"""A gain per breakpoint (paper section V.C): LQR with control.lqr, PD by pole placement, or the user's function.

The gain K (1×2) acts on the measured (yaw_angle, yaw_rate) errors,
u = u_ref − K (y − y_ref). It is designed on the reduced model
(:mod:`gncsim.design.reduction`) and checked on the full attitude subsystem:
the closed-loop poles are those of A_att − B_att K C_att, and the margins
those of the loop broken at the command, L(s) = K C_att (sI − A_att)⁻¹ B_att
(``control.stability_margins``). A breakpoint whose closed loop has a pole
with a non-negative real part is refused.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..registry import Registry

__all__ = ["GainDesign", "lqr_gain", "placed_gain", "design_gain", "sampled_radius", "GAIN_FUNCTIONS", "UnstableBreakpoint"]

#: Where a user's gain function is resolved: ``package.module:function`` (A, B, C, D, breakpoint) -> K.
GAIN_FUNCTIONS = Registry("gain function", "(A, B, C, D, breakpoint) -> K (1x2)", ())


class UnstableBreakpoint(RuntimeError):
    """A breakpoint whose closed loop is unstable (the message names it and its poles)."""


@dataclass(frozen=True)
class GainDesign:
    """The gain of one breakpoint and what it does in the full attitude loop."""

    K: np.ndarray
    poles: np.ndarray
    gain_margin_db: float
    phase_margin_deg: float

    @property
    def stable(self) -> bool:
        """All closed-loop poles in the open left half-plane."""
        return bool(np.all(self.poles.real < 0.0))


def lqr_gain(A, B, Q, R) -> np.ndarray:
    """K of ``control.lqr`` for ẋ = Ax + Bu with weights Q, R."""
    import control

    K, _, _ = control.lqr(np.asarray(A, float), np.asarray(B, float), np.asarray(Q, float), np.asarray(R, float))
    return np.asarray(K, float).reshape(1, -1)


def placed_gain(A, B, damping: float, natural_frequency: float) -> np.ndarray:
    """PD gain K = [k_θ, k_r] that puts the 2-state model's poles at ω_n (−ζ ± j√(1−ζ²)) (``control.place``).

    For ζ ≥ 1 the poles are real: ω_n (−ζ ± √(ζ²−1)), distinct (ζ = 1 is nudged to 1 + 1e-6).
    """
    import control

    z, w = float(damping), float(natural_frequency)
    if abs(z - 1.0) < 1e-6:
        z = 1.0 + 1e-6
    if z < 1.0:
        poles = [complex(-z * w, w * math.sqrt(1 - z * z)), complex(-z * w, -w * math.sqrt(1 - z * z))]
    else:
        poles = [w * (-z + math.sqrt(z * z - 1)), w * (-z - math.sqrt(z * z - 1))]
    return np.asarray(control.place(np.asarray(A, float), np.asarray(B, float), poles), float).reshape(1, -1)


def _margins(A, B, C, K) -> tuple[float, float]:
    import control

    loop = control.ss(A, B, K @ C, np.zeros((1, 1)))
    gm, pm = control.stability_margins(loop)[:2]
    gm_db = 20.0 * math.log10(gm) if gm is not None and np.isfinite(gm) and gm > 0 else math.inf
    pm = float(pm) if pm is not None and np.isfinite(pm) else math.inf
    return gm_db, pm


def design_gain(reduced, linear, Q, R, python: str | None = None, breakpoint: dict | None = None,
                placement=None) -> GainDesign:
    """The gain of a breakpoint: LQR on the reduced model, PD by pole placement on it (``placement``, with
    ``damping`` and ``natural_frequency``), or ``python`` (a gain function's path) on the full model.

    Raises
    ------
    ValueError
        If the user's function returns something that is not a finite 1×2 gain.
    """
    A, B, C = linear.A_att, linear.B_att, linear.C_att
    if python is None and placement is not None:
        K = placed_gain(reduced.A, reduced.B, placement.damping, placement.natural_frequency)
    elif python is None:
        K = lqr_gain(reduced.A, reduced.B, Q, R)
    else:
        fn = GAIN_FUNCTIONS.get(python)
        try:
            K = np.asarray(fn(linear.A, linear.B, linear.C, linear.D, dict(breakpoint or {})), dtype=float)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{python} failed: {type(exc).__name__}: {exc}") from None
        if K.size != 2 or not np.all(np.isfinite(K)):
            raise ValueError(f"{python} returned a gain of shape {K.shape}; it must be 1x2 (yaw_angle, yaw_rate), finite")
        K = K.reshape(1, 2)
    poles = np.linalg.eigvals(A - B @ K @ C)
    gm, pm = _margins(A, B, C, K)
    return GainDesign(K, poles, gm, pm)


def sampled_radius(linear, K, time_constant: float, rate_hz: float, delay_samples: int = 0) -> float:
    """Spectral radius of the loop with a first-order servo lag, sampled at ``rate_hz`` (zero-order hold).

    The attitude subsystem is augmented with the servo, δ̇ = (u − δ)/τ, discretised with
    ``control.sample_system`` and closed with u = −K y at every sample; below 1 the sampled linear loop is
    stable (rate limits and quantisation are not in it). With ``delay_samples`` = d the command uses the
    measurement of d samples before, u_k = −K y_{k−d} (a controller that reads a navigation estimate a sample late).
    """
    import control

    A, B, C = linear.A_att, linear.B_att, linear.C_att
    n = A.shape[0]
    K = np.asarray(K, float).reshape(1, -1)
    if time_constant > 0.0:
        Aa = np.block([[A, B], [np.zeros((1, n)), -np.ones((1, 1)) / time_constant]])
        Ba = np.vstack([np.zeros((n, 1)), [[1.0 / time_constant]]])
        Ca = np.hstack([C, np.zeros((C.shape[0], 1))])
    else:
        Aa, Ba, Ca = A, B, C
    sysd = control.sample_system(control.ss(Aa, Ba, Ca, np.zeros((Ca.shape[0], 1))), 1.0 / rate_hz, method="zoh")
    Ad, Bd, Cd = np.asarray(sysd.A), np.asarray(sysd.B), np.asarray(sysd.C)
    if delay_samples <= 0:
        closed = Ad - Bd @ K @ Cd
    else:
        # state (x_k, y_{k−1}, ..., y_{k−d}): a shift register of the measurements
        na, ny, d = Ad.shape[0], Cd.shape[0], int(delay_samples)
        closed = np.zeros((na + d * ny, na + d * ny))
        closed[:na, :na] = Ad
        closed[:na, na + (d - 1) * ny:] = -Bd @ K
        closed[na:na + ny, :na] = Cd
        for j in range(1, d):
            closed[na + j * ny:na + (j + 1) * ny, na + (j - 1) * ny:na + j * ny] = np.eye(ny)
    return float(np.abs(np.linalg.eigvals(closed)).max())
