"""The common frame of the controller blocks: inputs, the activation window, signals and the command.

A controller block reads the navigation estimate (:class:`~gncsim.gnc.messages.NavEstimate`)
and the plant's phase and site (``truth``, for the activation window's events only), and
writes a :class:`~gncsim.gnc.messages.ControlCommand` of roll, pitch and yaw, ``values[N, 3]``
(rad of virtual deflection for fins and gimbals, N·m for wheels and thrusters: the gains set the
units). Subclasses implement :meth:`ControllerBlock.law`.
"""

from __future__ import annotations

import numpy as np

from ...flight.truth import PlantTruth
from ..blocks import Block
from ..messages import ControlCommand, NavEstimate
from .signals import SIGNALS, measure
from .window import ActivationWindow

__all__ = ["ControllerBlock", "AXIS_INDEX", "check_signals", "check_axes"]

#: Command columns by axis name.
AXIS_INDEX = {"roll": 0, "pitch": 1, "yaw": 2}


def check_signals(names, what="signals") -> list[str]:
    """Signal names, checked against :data:`~gncsim.gnc.controllers.signals.SIGNALS`."""
    names = [names] if isinstance(names, str) else list(names)
    if not names:
        raise ValueError(f"{what} must name at least one signal")
    for s in names:
        if s not in SIGNALS:
            raise ValueError(f"{what}: unknown signal {s!r}; one of {', '.join(SIGNALS)}")
    return names


def check_axes(names) -> list[int]:
    """Command columns of axis names (roll, pitch, yaw), each once."""
    names = [names] if isinstance(names, str) else list(names)
    if not names or len(set(names)) != len(names):
        raise ValueError(f"axes must name roll, pitch or yaw, each at most once; got {names!r}")
    for a in names:
        if a not in AXIS_INDEX:
            raise ValueError(f"axes: unknown axis {a!r}; one of roll, pitch, yaw")
    return [AXIS_INDEX[a] for a in names]


class ControllerBlock(Block):
    """Base of the built-in controllers.

    Parameters
    ----------
    name : str
        Block name.
    rate_hz : float
        Sample rate, Hz.
    enable, disable : str or dict
        The activation window (:class:`~gncsim.gnc.controllers.window.ActivationWindow`).
    """

    kind = "controller"
    inputs = {"estimate": NavEstimate, "truth": PlantTruth}
    outputs = {"command": ControlCommand}

    def __init__(self, name, rate_hz, *, enable="rail_exit", disable="apogee", sources=None):
        super().__init__(name, rate_hz, sources)
        self.window = ActivationWindow(enable, disable)
        self.dt = 1.0 / self.rate_hz

    def reset(self, n):
        """Close every window and reset the law."""
        self._n = int(n)
        self.window.reset(self._n)
        self._reference_q = None
        self.reset_law(self._n)

    def reset_law(self, n: int) -> None:
        """Reset the law's state for ``n`` flights (subclasses)."""

    def law(self, t: float, signals: dict, active: np.ndarray) -> np.ndarray:
        """The command ``(N, 3)`` from the signals; rows where ``active`` is False are zeroed afterwards."""
        raise NotImplementedError

    def step(self, t, inputs):
        """Measure, run the law where the window is open, zero elsewhere."""
        state = np.asarray(inputs["estimate"].state, dtype=float)
        if self._reference_q is None:
            self._reference_q = state[:, 6:10].copy()
        active = self.window.update(t, inputs["truth"], state)
        signals = measure(state, self._reference_q)
        cmd = np.asarray(self.law(t, signals, active), dtype=float)
        cmd = np.where(active[:, None], cmd, 0.0)
        self.last_active = active
        return {"command": ControlCommand(t, cmd)}
