"""Gain-scheduled state feedback on the fraction of accumulated velocity (paper section V.B–V.C, contract C4).

On board, the controller integrates the magnitude of the specific force it
measures from lift-off,

    V_acc(t) = ∫ from lift-off to t of ‖f_B(τ)‖ dτ,

(trapezoidal, at its own samples), from the IMU's accelerometer when the
flight software has an IMU (``specific_force="imu"``) or from the plant's
truth under truth navigation (``"truth"``). The velocity fraction
f = V_acc / V, with V the reference's V_acc at apogee, indexes the schedule
(:class:`~gncsim.gnc.controllers.schedule.GainSchedule`), and the law is

    u = u_ref(f) − K(f) (x − x_ref(f)),

every array linear in f between breakpoints and held outside them.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from numba import njit

from ...dynamics import layout as L
from ...flight.truth import PlantTruth
from ..messages import ImuSample, NavEstimate
from .base import ControllerBlock, check_axes, check_signals
from .signals import SIGNAL_INDEX, signal_table
from .schedule import GainSchedule, load_schedule, schedule_from_data

__all__ = ["ScheduledController", "AccumulatedVelocity", "SPECIFIC_FORCE_SOURCES"]

#: Where the specific force comes from.
SPECIFIC_FORCE_SOURCES = ("imu", "truth")


class AccumulatedVelocity:
    """V_acc(t) = ∫ ‖f_B‖ dτ from lift-off, per flight, by the trapezoidal rule over the samples it is given."""

    def reset(self, n: int) -> None:
        """Nothing accumulated, no flight lifted off."""
        self.value = np.zeros(n)
        self._last_t = np.full(n, np.nan)
        self._last_f = np.zeros(n)

    def update(self, t: float, specific_force: np.ndarray, flying: np.ndarray) -> np.ndarray:
        """Add the interval since the last sample of every flight that is flying; V_acc ``(N,)``, m/s.

        The first sample of a flight after lift-off starts its integral (nothing is added for it).
        """
        value, last_t, last_f = np.empty_like(self.value), np.empty_like(self._last_t), np.empty_like(self._last_f)
        _accumulate(float(t), np.ascontiguousarray(specific_force, dtype=float), np.ascontiguousarray(flying),
                    self.value, self._last_t, self._last_f, value, last_t, last_f)
        self.value, self._last_t, self._last_f = value, last_t, last_f
        return self.value


@njit(cache=True)
def _accumulate(t, specific_force, flying, value, last_t, last_f, new_value, new_last_t, new_last_f):
    """One trapezoid of ‖f_B‖ per flying flight since its last sample (none at the first sample after lift-off)."""
    for i in range(value.shape[0]):
        f0, f1, f2 = specific_force[i, 0], specific_force[i, 1], specific_force[i, 2]
        s = math.sqrt(f0 * f0 + f1 * f1 + f2 * f2)
        if flying[i] and last_t[i] == last_t[i]:
            new_value[i] = value[i] + 0.5 * (s + last_f[i]) * (t - last_t[i])
        else:
            new_value[i] = value[i] + 0.0
        new_last_t[i] = t if flying[i] else last_t[i]
        new_last_f[i] = s if flying[i] else last_f[i]


class ScheduledController(ControllerBlock):
    """Gain-scheduled linear state feedback (``type: scheduled``).

    Parameters
    ----------
    name, rate_hz, enable, disable
        See :class:`~gncsim.gnc.controllers.base.ControllerBlock`.
    schedule : GainSchedule, str, Path or dict
        The schedule: a checked :class:`GainSchedule`, the path of a ``schedule.json``, or its data.
    specific_force : {"imu", "truth"}
        Source of the specific force integrated into V_acc: the IMU sample (an ``imu`` input wired to the
        block that produces :class:`~gncsim.gnc.messages.ImuSample`) or the plant's truth.
    output_limit : float
        |u| limit per axis.
    """

    def __init__(self, name="controller", rate_hz=100.0, *, schedule, specific_force="truth",
                 output_limit=math.inf, enable="rail_exit", disable="apogee", sources=None):
        super().__init__(name, rate_hz, enable=enable, disable=disable, sources=sources)
        if isinstance(schedule, (str, Path)):
            schedule = load_schedule(schedule)
        elif isinstance(schedule, dict):
            schedule = schedule_from_data(schedule, inline=True)
        if not isinstance(schedule, GainSchedule):
            raise ValueError(f"schedule must be a GainSchedule, a file path or its data, got {type(schedule).__name__}")
        self.schedule = schedule
        self.states = check_signals(schedule.states, "states")
        self._state_columns = np.array([SIGNAL_INDEX[s] for s in self.states], dtype=np.int64)
        self.columns = check_axes(schedule.axes)
        if specific_force not in SPECIFIC_FORCE_SOURCES:
            raise ValueError(f"specific_force must be imu or truth, got {specific_force!r}")
        self.specific_force = specific_force
        self.inputs = {"estimate": NavEstimate, "truth": PlantTruth}
        if specific_force == "imu":
            self.inputs["imu"] = ImuSample
        self.limit = float(output_limit)
        if not self.limit > 0.0:
            raise ValueError(f"output_limit must be positive, got {output_limit!r}")
        self.accumulated = AccumulatedVelocity()

    def reset_law(self, n):
        """Nothing accumulated."""
        self.accumulated.reset(n)
        self.fraction = np.zeros(n)

    def step(self, t, inputs):
        """Accumulate ‖f_B‖ from lift-off, then run the law (see :class:`ControllerBlock`)."""
        truth = inputs["truth"]
        phase = np.asarray(truth.phase)
        flying = (phase >= L.RAIL) & (phase != L.FAILED) & (phase < L.DESCENT)
        sf = inputs["imu"].specific_force if self.specific_force == "imu" else truth.specific_force_body
        v_acc = self.accumulated.update(t, sf, flying)
        self.fraction = v_acc / self.schedule.total_velocity
        return super().step(t, inputs)

    def signal_names(self):
        """The schedule's states x."""
        return tuple(self.states)

    def law(self, t, signals, active):
        """u = u_ref(f) − K(f)(x − x_ref(f)) per flight, clipped to the output limit."""
        x = signal_table(signals, active.shape[0])[:, self._state_columns]
        x_ref, u_ref, gain = self.schedule.at(self.fraction)
        u = u_ref - np.einsum("nij,nj->ni", gain, x - x_ref)
        out = np.zeros((active.shape[0], 3))
        out[:, self.columns] = np.clip(u, -self.limit, self.limit)
        return out

    def metrics(self, i: int) -> dict[str, float]:
        """The flight's accumulated velocity and velocity fraction at the last sample (contract C1)."""
        return {"accumulated_velocity_mps": float(self.accumulated.value[i]),
                "velocity_fraction": float(self.fraction[i])}
