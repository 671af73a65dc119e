"""Linear models about the reference (paper section V.B): casadi's automatic differentiation, checked against the plant.

At a breakpoint (x_ref, u_ref, t) the design model gives A = ∂f/∂X and
B = ∂f/∂U (7 states, 1 input). The attitude subsystem in the plane,
X_a = (v, θ, r) with the other states frozen at the reference, is what the
controller acts on; its measured outputs are y = (θ, r), the controller's
``yaw_angle`` and ``yaw_rate`` signals, so C selects them and D = 0.

:func:`plant_jacobians` differentiates the compiled 6-DOF plant
(:func:`gncsim.dynamics.motion.derivatives`, through its public signature) by
central finite differences in the same planar coordinates, for the check.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["LinearModel", "Linearisation", "ATTITUDE_STATES", "OUTPUT_SIGNALS", "plant_derivative", "plant_jacobians"]

#: Indices of the attitude subsystem (v, θ, r) in the design model's state.
ATTITUDE_STATES = (3, 4, 5)
#: The controller signals the outputs are.
OUTPUT_SIGNALS = ("yaw_angle", "yaw_rate")


@dataclass(frozen=True)
class LinearModel:
    """ẋ = A x + B u, y = C x + D u about a reference point.

    Attributes
    ----------
    A, B, C, D : ndarray
        The full model (7×7, 7×1, 2×7, 2×1).
    A_att, B_att, C_att, D_att : ndarray
        The attitude subsystem (3×3, 3×1, 2×3, 2×1).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray

    @property
    def A_att(self):
        """A of the attitude subsystem (v, θ, r), 3×3."""
        i = list(ATTITUDE_STATES)
        return self.A[np.ix_(i, i)]

    @property
    def B_att(self):
        """B of the attitude subsystem, 3×1."""
        return self.B[list(ATTITUDE_STATES)]

    @property
    def C_att(self):
        """C of the attitude subsystem: (θ, r) from (v, θ, r), 2×3."""
        return self.C[:, list(ATTITUDE_STATES)]

    @property
    def D_att(self):
        """D, 2×1 (zero)."""
        return self.D


class Linearisation:
    """Jacobians of a :class:`~gncsim.design.model.PlanarModel` by casadi's automatic differentiation."""

    def __init__(self, model):
        import casadi as ca

        X = ca.MX.sym("X", 7)
        U = ca.MX.sym("U", 1)
        t = ca.MX.sym("t")
        p = ca.MX.sym("p")
        f = model.f(X, U, t, p)
        self._jac = ca.Function("design_jacobians", [X, U, t, p], [ca.jacobian(f, X), ca.jacobian(f, U)])
        self.C = np.zeros((2, 7))
        self.C[0, 4] = 1.0
        self.C[1, 5] = 1.0

    def __call__(self, x, u, t, powered) -> LinearModel:
        """The linear model at state ``x``, control ``u``, time ``t``."""
        a, b = self._jac(np.asarray(x, float), float(u), float(t), float(powered))
        return LinearModel(np.asarray(a), np.asarray(b).reshape(7, 1), self.C.copy(), np.zeros((2, 1)))


def plant_derivative(plant, model, x, u, t, powered, flight: int = 0) -> np.ndarray:
    """Ẋ of the compiled plant at the planar state ``x`` (embedded in 6-DOF), in planar coordinates."""
    from ..dynamics import kernel as K
    from ..dynamics import layout as L
    from ..dynamics.motion import N_DIAG, derivatives
    from .model import embed_state

    prm = plant.params[flight]
    x14 = embed_state(x, prm, model.heading)
    dx = np.zeros(14)
    delta = model.mixer_yaw * float(u)
    derivatives(float(t), x14, L.POWERED if powered else L.COAST, np.zeros(K.N_AUX), prm,
                plant.flight_tables(flight), delta, np.zeros(6), dx, np.zeros(N_DIAG))
    # the plant's rates in the plane: eq. (2) along the heading and up, eq. (3) in body x and y (the planar
    # u, v are body components), eq. (4) in the plane (θ̇ = ω_z, the rate of the embedded quaternion), eq. (5), eq. (1)
    return np.array([dx[0:3] @ model.heading, dx[2], dx[3], dx[4], x14[12], dx[12], dx[13]])


def plant_jacobians(plant, model, x, u, t, powered, rel_step: float = 1e-5) -> tuple[np.ndarray, np.ndarray]:
    """A and B of the compiled plant by central differences (step ``rel_step`` × max(|x_i|, scale_i))."""
    from .collocation import STATE_SCALE

    x = np.asarray(x, float)
    A = np.zeros((7, 7))
    for i in range(7):
        h = rel_step * max(abs(x[i]), STATE_SCALE[i])
        xp, xm = x.copy(), x.copy()
        xp[i] += h
        xm[i] -= h
        A[:, i] = (plant_derivative(plant, model, xp, u, t, powered) - plant_derivative(plant, model, xm, u, t, powered)) / (2 * h)
    h = rel_step * 0.1
    B = ((plant_derivative(plant, model, x, u + h, t, powered) - plant_derivative(plant, model, x, u - h, t, powered))
         / (2 * h)).reshape(7, 1)
    return A, B
