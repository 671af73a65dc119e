"""A reaction wheel: a motor torque on a spinning rotor and its reaction on the body.

The block keeps the wheel's inertial spin rate Ω about its axis ``a`` (body
frame) and the motor torque τ it applies to the rotor. Over each sample
interval τ is held, the wheel gains J Ω̇ = τ and the body receives the
reaction −τ a (a :class:`~gncsim.gnc.messages.BodyForceMoment`), so body plus
wheel angular momentum is conserved exactly when nothing else acts. The
rocket file's roll inertia is that of the vehicle without the rotor's spin.

A body-torque command M_c (roll, pitch, yaw, N·m) asks the motor for
τ_c = −M_c · a, limited to the torque limit. The motor's torque follows τ_c
with its time constant (discretised exactly at the block's rate) and is cut
so that the wheel's speed relative to the body, Ω − ω·a, stays within the
speed limit (saturation); the time during which a limit cuts the torque asked
is reported as the saturation time.
"""

from __future__ import annotations

import math

import numpy as np

from ...flight.truth import PlantTruth
from ..blocks import Block
from ..messages import BodyForceMoment, ControlCommand, WheelState
from ._common import axis_command

__all__ = ["ReactionWheel"]


class ReactionWheel(Block):
    """A reaction wheel (``type: reaction_wheel``).

    Parameters
    ----------
    name : str
        Block name.
    rate_hz : float
        Motor controller rate, Hz.
    axis : sequence of 3 floats
        Spin axis in the body frame (normalised).
    inertia : float
        Rotor inertia about its axis, kg·m².
    max_torque : float
        Motor torque limit, N·m.
    max_speed : float
        Rotor speed limit relative to the body, rad/s.
    time_constant : float
        Motor torque time constant, s (0: the torque follows the command at once).

    The ``state`` output (:class:`~gncsim.gnc.messages.WheelState`) carries the torque asked and applied, the
    wheel speed and momentum, whether a limit cut the torque, and the reaction on the body.
    """

    kind = "actuator"
    inputs = {"command": ControlCommand, "truth": PlantTruth}
    outputs = {"force_moment": BodyForceMoment, "state": WheelState}

    def __init__(self, name: str = "wheel", rate_hz: float = 200.0, *, axis=(1.0, 0.0, 0.0), inertia: float,
                 max_torque: float, max_speed: float, time_constant: float = 0.0, sources=None):
        super().__init__(name, rate_hz, sources)
        a = np.asarray(axis, dtype=float)
        if a.shape != (3,) or not np.all(np.isfinite(a)) or np.linalg.norm(a) == 0.0:
            raise ValueError(f"axis must be a non-zero 3-vector (the spin axis, body frame), got {axis!r}")
        self.axis = a / np.linalg.norm(a)
        for key, value, positive in (("inertia", inertia, True), ("max_torque", max_torque, True),
                                     ("max_speed", max_speed, True), ("time_constant", time_constant, False)):
            value = float(value)
            if not math.isfinite(value) or value < 0.0 or (positive and value == 0.0):
                raise ValueError(f"{key} must be {'positive' if positive else 'zero or positive'}, got {value!r}")
        self.inertia = float(inertia)
        self.max_torque = float(max_torque)
        self.max_speed = float(max_speed)
        self.time_constant = float(time_constant)

    def reset(self, n):
        """A wheel at rest and no torque."""
        self._n = int(n)
        self.speed = np.zeros(self._n)       # Ω, inertial, rad/s
        self.torque = np.zeros(self._n)      # τ on the rotor, N·m (held)
        self.effort = np.zeros(self._n)      # ∫|τ| dt, N·m·s
        self.peak_speed = np.zeros(self._n)  # max |Ω|, rad/s
        self.saturated = np.zeros(self._n, dtype=bool)   # a limit cut the torque asked (held)
        self.saturation_time = np.zeros(self._n)         # s with the torque cut by a limit
        self._t = 0.0

    @property
    def momentum(self) -> np.ndarray:
        """Wheel angular momentum J Ω along its axis, N·m·s."""
        return self.inertia * self.speed

    def metrics(self, i: int = 0) -> dict:
        """Torque effort ∫|τ|dt (N·m·s), peak wheel speed (rad/s), final momentum (N·m·s) and the time (s) a
        torque or speed limit cut the torque asked (saturation) of flight ``i``."""
        return {"effort_nms": float(self.effort[i]), "peak_speed_radps": float(self.peak_speed[i]),
                "momentum_nms": float(self.momentum[i]), "saturation_time_s": float(self.saturation_time[i])}

    def step(self, t, inputs):
        """Spin the wheel over the last interval with the held torque, then set the next torque."""
        h = t - self._t
        self.speed = self.speed + self.torque * h / self.inertia
        self.effort += np.abs(self.torque) * h
        self.peak_speed = np.maximum(self.peak_speed, np.abs(self.speed))
        self.saturation_time += self.saturated * h
        self._t = t
        truth = inputs["truth"]
        cmd = axis_command(self, inputs["command"], self._n)
        asked = -(cmd @ self.axis)
        wanted = np.clip(asked, -self.max_torque, self.max_torque)
        period = 1.0 / self.rate_hz
        if self.time_constant > 0.0:
            k = math.exp(-period / self.time_constant)
            wanted = wanted + (self.torque - wanted) * k
        lagged = wanted
        body_rate = truth.omega_body @ self.axis
        room = self.inertia / period
        low = (-self.max_speed + body_rate - self.speed) * room
        high = (self.max_speed + body_rate - self.speed) * room
        tau = np.clip(np.clip(wanted, np.minimum(low, 0.0), np.maximum(high, 0.0)), -self.max_torque, self.max_torque)
        self.saturated = (np.abs(asked) > self.max_torque) | (np.abs(tau - lagged) > 1e-12 * self.max_torque)
        self.torque = tau
        fm = np.zeros((self._n, 6))
        fm[:, 3:6] = -tau[:, None] * self.axis[None, :]
        state = WheelState(t, commanded=asked[:, None], actual=tau[:, None], speed=self.speed, momentum=self.momentum,
                           saturated=self.saturated, force_moment=fm.copy())
        return {"force_moment": BodyForceMoment(t, fm), "state": state}
