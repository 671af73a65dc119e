"""The common frame of the controller blocks: inputs, the activation window, signals and the command.

A controller block reads the navigation estimate (:class:`~gncsim.gnc.messages.NavEstimate`)
and the plant's phase and site (``truth``, for the activation window's events only), and
writes a :class:`~gncsim.gnc.messages.ControlCommand` of roll, pitch and yaw, ``values[N, 3]``
(rad of virtual deflection for fins and gimbals, N·m for wheels and thrusters: the gains set the
units). Subclasses implement :meth:`ControllerBlock.law`.

Every controller also keeps, per flight, how well the true attitude was held while its window was
open (:meth:`ControllerBlock.metrics`, in ``gncsim fly --json`` and the Monte Carlo summary): the
attitude error is the angle between the true body x axis and its direction at the first sample
(the launch attitude on the rail), so for an attitude hold it is the error of the hold.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ...flight.truth import PlantTruth
from ..blocks import Block
from ..messages import ControlCommand, NavEstimate
from .signals import SIGNALS, SignalMeter
from .window import ActivationWindow

__all__ = ["ControllerBlock", "AXIS_INDEX", "check_signals", "check_axes", "body_x_axis"]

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


def body_x_axis(q: np.ndarray) -> np.ndarray:
    """Body x axis in the inertial (ENU) frame, ``(N, 3)``, of attitudes q_IB ``(N, 4)`` (the first row of C_BI, eq. (6))."""
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    q0, q1, q2, q3 = q.T
    return np.column_stack([q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3, 2.0 * (q1 * q2 + q0 * q3), 2.0 * (q1 * q3 - q0 * q2)])


@njit(cache=True)
def _account_attitude(q, launch_axis, omega, active, dt, active_time, error_square_time, error_peak, rate_peak):
    """Adds one sample of every active flight to its attitude-error sums (in place; one compiled call)."""
    for i in range(q.shape[0]):
        if not active[i]:
            continue
        q0, q1, q2, q3 = q[i, 0], q[i, 1], q[i, 2], q[i, 3]
        norm = q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3
        c = (launch_axis[i, 0] * (q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3)
             + launch_axis[i, 1] * 2.0 * (q1 * q2 + q0 * q3) + launch_axis[i, 2] * 2.0 * (q1 * q3 - q0 * q2)) / norm
        error = math.acos(min(1.0, max(-1.0, c)))
        active_time[i] += dt
        error_square_time[i] += dt * error * error
        error_peak[i] = max(error_peak[i], error)
        rate_peak[i] = max(rate_peak[i], abs(omega[i, 0]))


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
        self._launch_axis = None
        self._prev_t = None
        self.active_time = np.zeros(self._n)             # s with the window open
        self.error_peak = np.zeros(self._n)              # max attitude error while active, rad
        self.error_square_time = np.zeros(self._n)       # ∫ error² dt while active, rad²·s
        self.roll_rate_peak = np.zeros(self._n)          # max true |p| while active, rad/s
        self.reset_law(self._n)

    def reset_law(self, n: int) -> None:
        """Reset the law's state for ``n`` flights (subclasses)."""

    def signal_names(self) -> tuple[str, ...]:
        """The signals :meth:`law` reads (only these are computed at each sample; subclasses narrow it)."""
        return SIGNALS

    def law(self, t: float, signals: dict, active: np.ndarray) -> np.ndarray:
        """The command ``(N, 3)`` from the signals; rows where ``active`` is False are zeroed afterwards."""
        raise NotImplementedError

    def step(self, t, inputs):
        """Measure, run the law where the window is open, zero elsewhere."""
        state = np.asarray(inputs["estimate"].state, dtype=float)
        if self._reference_q is None:
            self._reference_q = state[:, 6:10].copy()
            self._meter = SignalMeter(self._reference_q, self.signal_names())
        self._meter.update(state)
        active = self.window.update(t, inputs["truth"], state, self._meter.vertical_velocity)
        signals = self._meter.as_dict()
        cmd = np.asarray(self.law(t, signals, active), dtype=float)
        cmd = np.where(active[:, None], cmd, 0.0)
        self.last_active = active
        self._account(t, inputs["truth"], active)
        return {"command": ControlCommand(t, cmd)}

    def _account(self, t: float, truth, active: np.ndarray) -> None:
        """Attitude error and roll rate of the truth at this sample, held over the period to the next."""
        q = np.ascontiguousarray(truth.quaternion, dtype=float)
        if self._launch_axis is None:
            self._launch_axis = body_x_axis(q)
        _account_attitude(q, self._launch_axis, np.ascontiguousarray(truth.omega_body, dtype=float),
                          np.ascontiguousarray(active), self.dt, self.active_time, self.error_square_time,
                          self.error_peak, self.roll_rate_peak)

    def metrics(self, i: int = 0) -> dict:
        """How flight ``i`` was held while the window was open (``fly --json``, Monte Carlo columns).

        Returns
        -------
        dict
            ``active_time_s``; ``attitude_error_max_deg`` and ``attitude_error_rms_deg``, the true angle
            of body x from its launch direction; ``roll_rate_max_dps``, the true peak |p|. The errors
            are 0 for a flight whose window never opened.
        """
        time = float(self.active_time[i])
        rms = math.sqrt(self.error_square_time[i] / time) if time > 0.0 else 0.0
        return {"active_time_s": time, "attitude_error_max_deg": math.degrees(self.error_peak[i]),
                "attitude_error_rms_deg": math.degrees(rms), "roll_rate_max_dps": math.degrees(self.roll_rate_peak[i])}
