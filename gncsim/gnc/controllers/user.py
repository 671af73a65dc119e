"""The team's own flight code as a controller: a Python class named by its path, ``package.module:Class``.

The interface (stable; it is what a team writes for its avionics):

.. code-block:: python

    class RollHold:
        vectorised = False                     # optional; True for a batch-speed class

        def __init__(self, **params):          # the rocket file's ``params``
            ...

        def command(self, t, estimate, phase):
            # t: time, s. estimate: the navigation state (14,) in the plant's layout
            # (p_I, v_B, q_IB, ω_B, m) -- or (N, 14) when vectorised. phase: the flight
            # phase (int, gncsim.dynamics.layout.PHASE_NAMES) -- or (N,) when vectorised.
            # Returns the roll, pitch, yaw command: (3,) -- or (N, 3) when vectorised.
            return [-0.1 * estimate[10], 0.0, 0.0]

A scalar class gets one instance per flight of the batch, each called in a
loop (state kept per flight); a vectorised class gets one instance for the
batch. The activation window applies as for the built-in controllers. A
command of the wrong shape or a non-finite value, or an exception raised by
``command``, stops the run with an error naming the class (``gncsim fly``
exits 2 at the ``controller:`` line).
"""

from __future__ import annotations

import numpy as np

from ...registry import Registry
from .base import ControllerBlock

__all__ = ["UserController", "FLIGHT_CODE"]

#: Where user classes are resolved (a Python path; the class must have ``command``).
FLIGHT_CODE = Registry("flight code class", "(**params) with command(t, estimate, phase)", ("command",))


class UserController(ControllerBlock):
    """The team's own controller class (``type: python``).

    Parameters
    ----------
    name, rate_hz, enable, disable
        See :class:`~gncsim.gnc.controllers.base.ControllerBlock`.
    python : str
        ``package.module:Class``, importable from ``sys.path``.
    params : dict
        Keyword arguments of the class.
    """

    def __init__(self, name="controller", rate_hz=100.0, *, python, params=None, enable="rail_exit",
                 disable="apogee", sources=None):
        super().__init__(name, rate_hz, enable=enable, disable=disable, sources=sources)
        self.path = str(python)
        self.cls = FLIGHT_CODE.get(self.path)
        self.params = dict(params or {})
        self.vectorised = bool(getattr(self.cls, "vectorised", False))
        self._make()       # fail when built, not in flight, if the class refuses its parameters

    def _make(self):
        try:
            return self.cls(**self.params)
        except Exception as exc:
            raise ValueError(f"params: {self.path} refused them: {type(exc).__name__}: {exc}") from None

    def reset_law(self, n):
        """One instance for the batch (vectorised) or one per flight."""
        self.instances = [self._make()] if self.vectorised else [self._make() for _ in range(n)]

    def _checked(self, value, shape):
        try:
            a = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise RuntimeError(f"{self.path}.command returned {type(value).__name__}, not numbers") from None
        if a.shape != shape:
            raise RuntimeError(f"{self.path}.command returned shape {a.shape}; the interface wants {shape} "
                               f"(roll, pitch, yaw{' per flight' if len(shape) == 2 else ''})")
        if not np.all(np.isfinite(a)):
            raise RuntimeError(f"{self.path}.command returned a non-finite command")
        return a

    def step(self, t, inputs):
        """Pass the estimate and phase to the user's code."""
        self._phase = np.asarray(inputs["truth"].phase)
        self._state = np.asarray(inputs["estimate"].state, dtype=float)
        return super().step(t, inputs)

    def _call(self, instance, t, estimate, phase):
        """The user's ``command``; an exception in it stops the run with an error naming the class."""
        try:
            return instance.command(t, estimate, phase)
        except Exception as exc:
            raise RuntimeError(f"{self.path}.command raised {type(exc).__name__} at t = {t:.4f} s: {exc}") from None

    def signal_names(self):
        """None: the class reads the estimate itself."""
        return ()

    def law(self, t, signals, active):
        """Call the class: once for the batch, or once per flight whose window is open."""
        n = active.shape[0]
        if self.vectorised:
            return self._checked(self._call(self.instances[0], t, self._state.copy(), self._phase.copy()), (n, 3))
        out = np.zeros((n, 3))
        for i in np.flatnonzero(active):
            out[i] = self._checked(self._call(self.instances[i], t, self._state[i].copy(), int(self._phase[i])), (3,))
        return out
