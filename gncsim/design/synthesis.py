"""A gain per breakpoint (paper section V.C): LQR with control.lqr, or the user's function; poles and margins.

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

__all__ = ["GainDesign", "lqr_gain", "design_gain", "GAIN_FUNCTIONS", "UnstableBreakpoint"]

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


def _margins(A, B, C, K) -> tuple[float, float]:
    import control

    loop = control.ss(A, B, K @ C, np.zeros((1, 1)))
    gm, pm = control.stability_margins(loop)[:2]
    gm_db = 20.0 * math.log10(gm) if gm is not None and np.isfinite(gm) and gm > 0 else math.inf
    pm = float(pm) if pm is not None and np.isfinite(pm) else math.inf
    return gm_db, pm


def design_gain(reduced, linear, Q, R, python: str | None = None, breakpoint: dict | None = None) -> GainDesign:
    """The gain of a breakpoint: LQR on the reduced model, or ``python`` (a gain function's path) on the full one.

    Raises
    ------
    ValueError
        If the user's function returns something that is not a finite 1×2 gain.
    """
    A, B, C = linear.A_att, linear.B_att, linear.C_att
    if python is None:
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
