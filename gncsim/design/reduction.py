"""The reduced-order attitude model of a breakpoint (paper section V.B), with python-control.

The attitude subsystem (v, θ, r) → y = (θ, r) is first made minimal
(``control.minreal``), then reduced by balanced truncation
(``control.balred``, which needs slycot) to the order of its outputs, two,
so that the reduced model can be written in the coordinates of what the
controller measures: z = C_r x_r = (θ, r), A_y = C_r A_r C_r⁻¹, B_y = C_r B_r.

Balanced truncation needs a stable system, and the attitude subsystem of a
gravity turn has a slow unstable real mode (the tilt that grows with the
turn). The model is shifted to A − σI with σ just beyond its most unstable
eigenvalue, balanced and truncated there, and shifted back (the shifted
balanced truncation of unstable systems); the Hankel singular values
reported, kept and dropped, are those of the shifted system.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ReducedModel", "reduce_attitude"]


@dataclass(frozen=True)
class ReducedModel:
    """A reduced attitude model in the coordinates (θ, r).

    Attributes
    ----------
    A, B : ndarray (2, 2), (2, 1)
        ż = A z + B u with z = (yaw_angle, yaw_rate).
    hankel_kept, hankel_dropped : ndarray
        Hankel singular values of the (shifted) minimal system, kept and dropped.
    shift : float
        σ, 1/s.
    minimal_order : int
        Order after ``minreal``.
    """

    A: np.ndarray
    B: np.ndarray
    hankel_kept: np.ndarray
    hankel_dropped: np.ndarray
    shift: float
    minimal_order: int


def reduce_attitude(A, B, C, D, order: int = 2) -> ReducedModel:
    """Minimal realisation, shifted balanced truncation to ``order`` states, then the (θ, r) coordinates."""
    import control

    sys = control.ss(A, B, C, D)
    sysm = control.minreal(sys, verbose=False)
    n = sysm.nstates
    lam = np.linalg.eigvals(sysm.A)
    shift = max(0.0, float(np.max(lam.real))) + 0.1 if n else 0.0
    shifted = control.ss(sysm.A - shift * np.eye(n), sysm.B, sysm.C, sysm.D)
    hsv = np.sort(np.asarray(control.hankel_singular_values(shifted), float))[::-1]
    if n > order:
        red = control.balred(shifted, order, method="truncate")
        Ar, Br, Cr = np.asarray(red.A) + shift * np.eye(order), np.asarray(red.B), np.asarray(red.C)
    else:
        Ar, Br, Cr = np.asarray(sysm.A), np.asarray(sysm.B), np.asarray(sysm.C)
    if Cr.shape != (2, 2) or abs(np.linalg.det(Cr)) < 1e-12 * max(1.0, np.abs(Cr).max() ** 2):
        raise ValueError("the reduced attitude model cannot be written in (yaw_angle, yaw_rate): its output "
                         "matrix is singular")
    T = Cr
    Ti = np.linalg.inv(T)
    return ReducedModel(T @ Ar @ Ti, T @ Br, hsv[:order], hsv[order:], shift, n)
