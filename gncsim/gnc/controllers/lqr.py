"""State feedback ``u = −K (x̂ − x_ref)`` with K from ``control.lqr`` (python-control).

The state vector is a list of signals of the estimate
(:mod:`gncsim.gnc.controllers.signals`), the inputs a list of command axes.
The design model (A, B) and the weights (Q, R) are given; K minimises
∫ xᵀQx + uᵀRu for ẋ = Ax + Bu, computed when the block is built.
"""

from __future__ import annotations

import math

import numpy as np

from .base import ControllerBlock, check_axes, check_signals

__all__ = ["LQRController", "matrix"]


def matrix(value, shape, what) -> np.ndarray:
    """``value`` as a finite float matrix of ``shape``, or a ValueError naming ``what`` and the shapes."""
    a = np.atleast_2d(np.asarray(value, dtype=float))
    if a.shape != tuple(shape):
        raise ValueError(f"{what} must be {shape[0]}x{shape[1]}, got {a.shape[0]}x{a.shape[1]}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{what} must be finite")
    return a


class LQRController(ControllerBlock):
    """Linear-quadratic regulator (``type: lqr``).

    Parameters
    ----------
    name, rate_hz, enable, disable
        See :class:`~gncsim.gnc.controllers.base.ControllerBlock`.
    states : list of str
        The n signals of x.
    axes : list of str
        The m command axes of u.
    A, B, Q, R : array_like
        n×n, n×m, n×n (positive semi-definite), m×m (positive definite).
    reference : list of float, optional
        x_ref (default zero).
    output_limit : float
        |u| limit per axis.
    """

    def __init__(self, name="controller", rate_hz=100.0, *, states, axes, A, B, Q, R, reference=None,
                 output_limit=math.inf, enable="rail_exit", disable="apogee", sources=None):
        import control

        super().__init__(name, rate_hz, enable=enable, disable=disable, sources=sources)
        self.states = check_signals(states, "states")
        self.columns = check_axes(axes)
        n, m = len(self.states), len(self.columns)
        self.A = matrix(A, (n, n), "A")
        self.B = matrix(B, (n, m), "B")
        self.Q = matrix(Q, (n, n), "Q")
        self.R = matrix(R, (m, m), "R")
        if np.any(np.linalg.eigvalsh(0.5 * (self.Q + self.Q.T)) < -1e-12):
            raise ValueError("Q must be positive semi-definite")
        if np.any(np.linalg.eigvalsh(0.5 * (self.R + self.R.T)) <= 0.0):
            raise ValueError("R must be positive definite")
        self.reference = np.zeros(n) if reference is None else matrix(reference, (1, n), "reference")[0]
        if not float(output_limit) > 0.0:
            raise ValueError(f"output_limit must be positive, got {output_limit!r}")
        self.limit = float(output_limit)
        try:
            K, _, _ = control.lqr(self.A, self.B, self.Q, self.R)
        except Exception as exc:  # python-control raises several types for a problem without a solution
            raise ValueError(f"control.lqr found no stabilising gain for (A, B, Q, R): {exc}") from None
        self.K = np.asarray(K, dtype=float)

    def signal_names(self):
        """The states x."""
        return tuple(self.states)

    def law(self, t, signals, active):
        """u = −K (x − x_ref), limited."""
        x = np.column_stack([signals[s] for s in self.states])
        u = -(x - self.reference) @ self.K.T
        out = np.zeros((x.shape[0], 3))
        out[:, self.columns] = np.clip(u, -self.limit, self.limit)
        return out
