"""Thrust vector control: a two-axis gimbal at the nozzle station.

The gimbal tilts the thrust T (body +x in the plant) to the direction
``d = (cos η_p cos η_y, −sin η_y, sin η_p cos η_y)`` for pitch and yaw gimbal
angles η_p, η_y. The block adds the change of the thrust force, T (d − e_x),
and its moment about the current CG: the nozzle sits at
``r = (x_cg − x_nozzle, 0, 0)`` from the CG (stations positive aft), so
``M = r × T d = (0, l T d_z, −l T d_y)`` with ``l = x_nozzle − x_cg``: a tilt θ
in one plane gives the moment T·l·sin θ. A positive pitch (yaw) command gives a
positive pitch (yaw) moment. The thrust is the plant's
(:attr:`~gncsim.flight.truth.PlantTruth.thrust`): there is no authority after
burnout. A gimbal gives no roll moment; the roll command is ignored.
"""

from __future__ import annotations

import numpy as np

from ...flight.truth import PlantTruth
from ..blocks import Block
from ..messages import BodyForceMoment, ControlCommand, GimbalState
from ._common import axis_command
from .servo import ServoBank

__all__ = ["ThrustVectorControl", "gimbal_force_moment"]


def gimbal_force_moment(thrust, pitch, yaw, lever_arm) -> np.ndarray:
    """Force change and moment ``(N, 6)`` of a thrust ``T`` tilted by gimbal angles (rad) at ``lever_arm`` (m) aft of the CG."""
    thrust, pitch, yaw, arm = (np.asarray(a, dtype=float) for a in (thrust, pitch, yaw, lever_arm))
    dx = np.cos(pitch) * np.cos(yaw)
    dy = -np.sin(yaw)
    dz = np.sin(pitch) * np.cos(yaw)
    out = np.zeros(np.broadcast(thrust, pitch, yaw, arm).shape + (6,))
    out[..., 0] = thrust * (dx - 1.0)
    out[..., 1] = thrust * dy
    out[..., 2] = thrust * dz
    out[..., 4] = arm * thrust * dz
    out[..., 5] = -arm * thrust * dy
    return out


class ThrustVectorControl(Block):
    """A gimballed motor (``type: tvc``).

    Parameters
    ----------
    name : str
        Block name.
    rate_hz : float
        Gimbal servo-loop rate, Hz.
    nozzle_station : float
        Gimbal pivot, m from the nose tip.
    **servo
        :class:`~gncsim.gnc.actuators.servo.ServoBank` parameters of both gimbal axes (``max_deflection`` is the
        gimbal angle limit per axis).

    The command's pitch and yaw columns are the gimbal angle commands, rad. The ``state`` output
    (:class:`~gncsim.gnc.messages.GimbalState`) carries the commanded and actual gimbal angles, their rates and
    the force and moment of the tilt.
    """

    kind = "actuator"
    inputs = {"command": ControlCommand, "truth": PlantTruth}
    outputs = {"force_moment": BodyForceMoment, "state": GimbalState}

    def __init__(self, name: str = "tvc", rate_hz: float = 200.0, *, nozzle_station: float, sources=None, **servo):
        super().__init__(name, rate_hz, sources)
        self.nozzle_station = float(nozzle_station)
        if not np.isfinite(self.nozzle_station) or self.nozzle_station <= 0.0:
            raise ValueError(f"nozzle_station must be positive, got {nozzle_station!r}")
        self.servo = ServoBank(**servo)

    def reset(self, n):
        """Centre the gimbal."""
        self._n = int(n)
        self.servo.reset(self._n, 2)
        self._t = 0.0

    def step(self, t, inputs):
        """Move the gimbal to ``t``, latch the new command, and tilt the present thrust."""
        angles = self.servo.advance(t - self._t)
        self._t = t
        cmd = axis_command(self, inputs["command"], self._n)
        self.servo.set_command(cmd[:, 1:3])
        truth = inputs["truth"]
        thrust = truth.thrust if truth.thrust is not None else np.zeros(self._n)
        fm = gimbal_force_moment(thrust, angles[:, 0], angles[:, 1], self.nozzle_station - truth.xcg)
        state = GimbalState(t, commanded=self.servo.command, actual=angles, rate=self.servo.rate,
                            saturated=self.servo.saturated, force_moment=fm.copy())
        return {"force_moment": BodyForceMoment(t, fm), "state": state}

    def metrics(self, i: int = 0) -> dict:
        """Control effort, peak deflection and rate, saturation time of flight ``i`` (``fly --json``)."""
        return self.servo.metrics(i)

    @property
    def gimbal_angles(self) -> np.ndarray:
        """Actual pitch and yaw gimbal angles ``(N, 2)``, rad."""
        return self.servo.output
