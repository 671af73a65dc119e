"""Any linear time-invariant controller: state space or transfer function, discretised at the block's rate.

The controller's inputs are the errors ``e = r − y`` of a list of signals,
its outputs a list of command axes. It is given as a continuous state space
(A, B, C, D) or a SISO transfer function (num, den), and discretised at the
controller's period T with ``control.sample_system`` (zero-order hold by
default, or ``tustin``, ``euler``, ``backward_diff``); or given already
discrete with ``dt`` equal to T. A discretisation whose poles leave the unit
circle while the continuous controller's poles are in the closed left half
plane is refused (unstable discretisation).
"""

from __future__ import annotations

import math

import numpy as np

from .base import ControllerBlock, check_axes, check_signals
from .lqr import matrix

__all__ = ["LTIController", "discretise"]

METHODS = ("zoh", "tustin", "euler", "backward_diff", "foh")


def discretise(system, period: float, method: str = "zoh"):
    """``system`` (a python-control LTI) as discrete (Φ, Γ, C, D) at ``period``; refuses an unstable result."""
    import control

    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    ss = control.ss(system)
    if ss.isctime():
        cpoles = np.linalg.eigvals(ss.A) if ss.A.size else np.zeros(0)
        d = control.sample_system(ss, period, method=method)
        dpoles = np.linalg.eigvals(d.A) if d.A.size else np.zeros(0)
        if np.all(cpoles.real <= 1e-12) and np.any(np.abs(dpoles) > 1.0 + 1e-9):
            worst = dpoles[np.argmax(np.abs(dpoles))]
            raise ValueError(f"method {method} at {1 / period:g} Hz gives an unstable discretisation (a pole at "
                             f"|z| = {abs(worst):.4g}) of a stable controller: raise the rate or use method zoh")
    else:
        d = ss
    return (np.asarray(d.A, dtype=float), np.asarray(d.B, dtype=float), np.asarray(d.C, dtype=float),
            np.asarray(d.D, dtype=float))


class LTIController(ControllerBlock):
    """An LTI controller on signal errors (``type: lti``).

    Parameters
    ----------
    name, rate_hz, enable, disable
        See :class:`~gncsim.gnc.controllers.base.ControllerBlock`.
    inputs_from : list of str
        Signals y whose errors r − y feed the controller (p inputs).
    axes : list of str
        Command axes of its q outputs.
    A, B, C, D : array_like, optional
        State space (n×n, n×p, q×n, q×p).
    num, den : list of float, optional
        Transfer function coefficients, highest power first (p = q = 1).
    dt : float, optional
        Sample time of a discrete controller (it must equal 1 / rate_hz); absent for a continuous one.
    method : str
        ``sample_system`` method.
    setpoint : list of float, optional
        r (default zero).
    output_limit : float
        |u| limit per axis.
    """

    def __init__(self, name="controller", rate_hz=100.0, *, inputs_from, axes, A=None, B=None, C=None, D=None,
                 num=None, den=None, dt=None, method="zoh", setpoint=None, output_limit=math.inf,
                 enable="rail_exit", disable="apogee", sources=None):
        import control

        super().__init__(name, rate_hz, enable=enable, disable=disable, sources=sources)
        self.signals_in = check_signals(inputs_from, "inputs_from")
        self.columns = check_axes(axes)
        p, q = len(self.signals_in), len(self.columns)
        has_ss, has_tf = A is not None or B is not None or C is not None or D is not None, \
            num is not None or den is not None
        if has_ss == has_tf:
            raise ValueError("give either a state space (A, B, C, D) or a transfer function (num, den)")
        if dt is not None and not (isinstance(dt, (int, float)) and math.isclose(float(dt), self.dt, rel_tol=1e-9)):
            raise ValueError(f"dt of a discrete controller must equal its period 1/rate_hz = {self.dt:g} s, "
                             f"got {dt!r}")
        ts = 0 if dt is None else self.dt
        if has_tf:
            if p != 1 or q != 1:
                raise ValueError("a transfer function has one input and one output: one signal, one axis")
            num_a, den_a = (np.atleast_1d(np.asarray(v, dtype=float)) for v in (num, den))
            if num_a.ndim != 1 or den_a.ndim != 1 or den_a.size == 0 or not np.all(np.isfinite(num_a)) \
                    or not np.all(np.isfinite(den_a)) or den_a[0] == 0.0:
                raise ValueError("num and den must be finite coefficient lists, den[0] not zero")
            if num_a.size > den_a.size:
                raise ValueError("the transfer function must be proper (num no longer than den)")
            system = control.tf(num_a, den_a, ts)
        else:
            if A is None or B is None or C is None or D is None:
                raise ValueError("a state space needs all of A, B, C and D")
            a = np.atleast_2d(np.asarray(A, dtype=float))
            n = a.shape[0]
            system = control.ss(matrix(A, (n, n), "A"), matrix(B, (n, p), "B"), matrix(C, (q, n), "C"),
                                matrix(D, (q, p), "D"), ts)
        self.Phi, self.Gamma, self.C, self.D = discretise(system, self.dt, method)
        self.setpoint = np.zeros(p) if setpoint is None else matrix(setpoint, (1, p), "setpoint")[0]
        if not float(output_limit) > 0.0:
            raise ValueError(f"output_limit must be positive, got {output_limit!r}")
        self.limit = float(output_limit)

    def reset_law(self, n):
        """Zero the controller's state."""
        self.x = np.zeros((n, self.Phi.shape[0]))

    def signal_names(self):
        """The signals y of the errors."""
        return tuple(self.signals_in)

    def law(self, t, signals, active):
        """y = C x + D e, then x ← Φ x + Γ e (where the window is open)."""
        e = self.setpoint - np.column_stack([signals[s] for s in self.signals_in])
        u = self.x @ self.C.T + e @ self.D.T
        self.x = np.where(active[:, None], self.x @ self.Phi.T + e @ self.Gamma.T, 0.0)
        out = np.zeros((e.shape[0], 3))
        out[:, self.columns] = np.clip(u, -self.limit, self.limit)
        return out
