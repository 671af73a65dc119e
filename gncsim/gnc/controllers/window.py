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
from numba import njit

from ...dynamics import layout as L

__all__ = ["ActivationWindow", "EVENTS"]

#: Named events.
EVENTS = ("liftoff", "rail_exit", "burnout", "apogee")

# Event codes of the compiled latch: the named events in order, then time and altitude.
_TIME, _ALTITUDE = len(EVENTS), len(EVENTS) + 1
# The phases the latch compares with, passed to it (numba's cache of this file does not follow layout.py).
_PHASES = (L.RAIL, L.POWERED, L.COAST, L.DESCENT, L.FAILED)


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
        events = (self.enable, self.disable)
        self._codes = _code(self.enable) + _code(self.disable)
        self._uses_apogee = "apogee" in events
        self._uses_altitude = any(isinstance(e, tuple) and e[0] == "altitude" for e in events)
        self.reset(1)

    def reset(self, n: int) -> None:
        """No flight has opened or closed its window."""
        self.opened = np.zeros(n, dtype=bool)
        self.closed = np.zeros(n, dtype=bool)
        self._past_rail = np.zeros(n, dtype=bool)
        self._unused = np.zeros(n)          # the vertical velocity or the height when no event needs it

    def update(self, t: float, truth, state: np.ndarray, vertical_velocity: np.ndarray | None = None) -> np.ndarray:
        """Latch the events at ``t``; whether each flight's controller acts now, ``(N,)`` bool.

        ``vertical_velocity`` is the estimate's ENU vertical velocity ``(N,)`` when the caller has it (the
        controllers' :class:`~gncsim.gnc.controllers.signals.SignalMeter`); otherwise it is computed here.
        """
        state = np.asarray(state, dtype=float)
        n = state.shape[0]
        if not self._uses_apogee:
            vertical_velocity = self._unused
        elif vertical_velocity is None:
            vertical_velocity = _vertical_velocity(state)
        if self._uses_altitude:
            height = state[:, 2] - (truth.position_enu[:, 2] - truth.altitude_agl)
        else:
            height = self._unused
        enable, enable_value, disable, disable_value = self._codes
        active = np.empty(n, dtype=np.bool_)
        _latch(float(t), np.asarray(truth.phase), np.asarray(vertical_velocity, dtype=float),
               np.asarray(height, dtype=float), enable, enable_value, disable, disable_value,
               self._past_rail, self.opened, self.closed, active, _PHASES)
        return active


def _code(event) -> tuple[int, float]:
    """The compiled latch's code and value of a checked event."""
    if isinstance(event, str):
        return EVENTS.index(event), 0.0
    key, value = event
    return (_TIME if key == "time" else _ALTITUDE), value


@njit(cache=True)
def _event_happened(code, value, t, phase, vertical, height, past_rail, phases):
    rail, powered, coast, descent, failed = phases
    if code == 0:                                     # liftoff
        return phase >= rail and phase != failed
    if code == 1:                                     # rail_exit
        return phase >= powered and phase != failed
    if code == 2:                                     # burnout
        return phase >= coast and phase != failed
    if code == 3:                                     # apogee
        return (past_rail and vertical <= 0.0) or phase >= descent
    if code == _TIME:
        return t >= value - 1e-12
    return past_rail and height >= value             # altitude above the site


@njit(cache=True)
def _latch(t, phase, vertical, height, enable, enable_value, disable, disable_value, past_rail, opened, closed,
           active, phases):
    """The window of every flight at ``t`` (in place: past rail, opened, closed; ``active`` out)."""
    powered, descent, failed = phases[1], phases[3], phases[4]
    for i in range(phase.shape[0]):
        p = phase[i]
        past_rail[i] = past_rail[i] or (p >= powered and p != failed)
        opened[i] = opened[i] or _event_happened(enable, enable_value, t, p, vertical[i], height[i], past_rail[i],
                                                 phases)
        closed[i] = closed[i] or (opened[i] and _event_happened(disable, disable_value, t, p, vertical[i],
                                                                height[i], past_rail[i], phases))
        active[i] = opened[i] and not closed[i] and p < descent


def _vertical_velocity(state: np.ndarray) -> np.ndarray:
    """ENU vertical velocity of estimated states ``(N, 14)``: the third row of C_BIᵀ v_B."""
    from .signals import dcm_bi_batch

    c = dcm_bi_batch(state[:, 6:10])
    return np.einsum("ni,ni->n", c[:, :, 2], state[:, 3:6])
