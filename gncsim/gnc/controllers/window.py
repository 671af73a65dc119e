"""When a controller acts: enabled after one event and disabled at another, per flight.

An event is ``"liftoff"``, ``"rail_exit"``, ``"burnout"`` or ``"apogee"``, or a
mapping ``{"time": s}`` or ``{"altitude": m}`` (height of the estimate above
the launch site, on ascent). Phase events come from the plant's phase (what
the avionics' event detection reports: lift-off, rail exit, burnout);
apogee is the first sample, after rail exit, at which the estimated vertical
velocity is not positive. Once a flight's window has closed it does not
reopen. Outside the window the controller's command is zero.
"""

from __future__ import annotations

import math

import numpy as np

from ...dynamics import layout as L

__all__ = ["ActivationWindow", "EVENTS"]

#: Named events.
EVENTS = ("liftoff", "rail_exit", "burnout", "apogee")


def _check(event, what: str):
    if isinstance(event, str):
        if event not in EVENTS:
            raise ValueError(f"{what} must be one of {', '.join(EVENTS)}, or {{time: s}} or {{altitude: m}}; "
                             f"got {event!r}")
        return event
    if isinstance(event, dict) and len(event) == 1:
        (key, value), = event.items()
        if key in ("time", "altitude") and isinstance(value, (int, float)) and not isinstance(value, bool) \
                and math.isfinite(value) and value >= 0.0:
            return (key, float(value))
    raise ValueError(f"{what} must be one of {', '.join(EVENTS)}, or {{time: s}} or {{altitude: m}} "
                     f"(zero or positive); got {event!r}")


class ActivationWindow:
    """Per-flight enable/disable latch.

    Parameters
    ----------
    enable : str or dict
        Event after which the controller acts (default ``"rail_exit"``).
    disable : str or dict
        Event at which it stops (default ``"apogee"``).
    """

    def __init__(self, enable="rail_exit", disable="apogee"):
        self.enable = _check(enable, "enable")
        self.disable = _check(disable, "disable")
        self.reset(1)

    def reset(self, n: int) -> None:
        """No flight has opened or closed its window."""
        self.opened = np.zeros(n, dtype=bool)
        self.closed = np.zeros(n, dtype=bool)
        self._past_rail = np.zeros(n, dtype=bool)

    def _happened(self, event, t, truth, state) -> np.ndarray:
        phase = truth.phase
        if event == "liftoff":
            return (phase >= L.RAIL) & (phase != L.FAILED)
        if event == "rail_exit":
            return (phase >= L.POWERED) & (phase != L.FAILED)
        if event == "burnout":
            return (phase >= L.COAST) & (phase != L.FAILED)
        if event == "apogee":
            c2 = _vertical_velocity(state)
            return self._past_rail & (c2 <= 0.0) | (phase >= L.DESCENT)
        key, value = event
        if key == "time":
            return np.full(phase.shape, t >= value - 1e-12)
        ground = truth.position_enu[:, 2] - truth.altitude_agl
        return self._past_rail & (state[:, 2] - ground >= value)

    def update(self, t: float, truth, state: np.ndarray) -> np.ndarray:
        """Latch the events at ``t``; whether each flight's controller acts now, ``(N,)`` bool."""
        self._past_rail |= (truth.phase >= L.POWERED) & (truth.phase != L.FAILED)
        self.opened |= self._happened(self.enable, t, truth, state)
        self.closed |= self.opened & self._happened(self.disable, t, truth, state)
        return self.opened & ~self.closed & (truth.phase < L.DESCENT)


def _vertical_velocity(state: np.ndarray) -> np.ndarray:
    """ENU vertical velocity of estimated states ``(N, 14)``: the third row of C_BIᵀ v_B."""
    from .signals import dcm_bi_batch

    c = dcm_bi_batch(state[:, 6:10])
    return np.einsum("ni,ni->n", c[:, :, 2], state[:, 3:6])
