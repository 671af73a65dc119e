"""Actuated fins, tabs and canards: a mixer from roll/pitch/yaw to panel deflections and a servo per panel.

The default mixer follows from the panel positions θ_i (README: measured
about +x from body +y toward +z). A positive δ_i gives a positive roll
moment; the normal force of panel i is along ``(0, −sin θ_i, cos θ_i)``, so
a panel aft of the CG gives a pitch moment ∝ δ_i cos θ_i and a yaw moment
∝ δ_i sin θ_i. The mixer row of panel i is therefore ``[1, cos θ_i, sin θ_i]``
for 3, 4 or any number of panels: a roll command deflects every panel the
same way, a pitch command the panels in proportion to their cosine. For
panels ahead of the CG (canards) the pitch and yaw columns change sign
(``forward_of_cg: true``).
"""

from __future__ import annotations

import math

import numpy as np

from ...flight.truth import PlantTruth
from ..blocks import Block
from ..messages import ControlCommand, FinDeflections, FinServoState
from ._common import axis_command
from .servo import ServoBank

__all__ = ["FinServoActuator", "default_mixer", "hinge_moment"]


def default_mixer(theta, forward_of_cg: bool = False) -> np.ndarray:
    """Mixer ``(k, 3)``: roll, pitch, yaw commands (rad) → δ of each panel at roll position θ_i (rad).

    Examples
    --------
    >>> default_mixer([0.0, math.pi / 2]).round(12)
    array([[1., 1., 0.],
           [1., 0., 1.]])
    """
    theta = np.asarray(theta, dtype=float)
    sign = -1.0 if forward_of_cg else 1.0
    return np.column_stack([np.ones_like(theta), sign * np.cos(theta), sign * np.sin(theta)])


def hinge_moment(normal_force, cp_station, hinge_station) -> np.ndarray:
    """Hinge moment ``−N (x_cp − x_h)`` of panels (N·m, positive in the sense of positive δ).

    Examples
    --------
    >>> float(hinge_moment(10.0, 2.85, 2.835))      # CP 15 mm aft of the hinge: restoring
    -0.15000000000000036
    """
    return -np.asarray(normal_force, dtype=float) * (np.asarray(cp_station, dtype=float) - hinge_station)


class FinServoActuator(Block):
    """Servo-driven fin panels (``type: fin_servos``).

    Parameters
    ----------
    name : str
        Block name.
    rate_hz : float
        Servo-loop sample rate, Hz: the output is held between samples, the servo is integrated exactly.
    n_fins : int
        Number of panels of the plant (all fin sets).
    panels : sequence of int
        Plant panel indices that are actuated.
    theta : sequence of float
        Roll position θ_i of each actuated panel, rad (for the default mixer).
    mixer : array_like (k, 3), optional
        Roll/pitch/yaw → panel δ; default :func:`default_mixer`.
    forward_of_cg : bool
        The panels are ahead of the CG (canards): the default mixer's pitch and yaw columns change sign.
    hinge_station : float or array_like (k,), optional
        Station of each actuated panel's hinge line, m from the nose tip (for the hinge moment; NaN moments
        without it).
    **servo
        :class:`~gncsim.gnc.actuators.servo.ServoBank` parameters.

    The ``state`` output (:class:`~gncsim.gnc.messages.FinServoState`) carries the commanded and actual δ,
    rate and saturation of every moving panel, the force and moment the deflections add, and each panel's
    hinge moment (:func:`hinge_moment`) in the plant's
    state at the sample, with the deflection held before it. The flight loop gives the plant's panel loads
    only when the flight software keeps its records (they cost two look-ups per panel); otherwise the hinge
    moments and the force and moment of the deflections are NaN (the hinge moments also without a hinge
    station).
    """

    kind = "actuator"
    inputs = {"command": ControlCommand, "truth": PlantTruth}
    outputs = {"deflections": FinDeflections, "state": FinServoState}

    def __init__(self, name: str = "fins", rate_hz: float = 200.0, *, n_fins: int, panels, theta=None, mixer=None,
                 forward_of_cg: bool = False, hinge_station=None, sources=None, **servo):
        super().__init__(name, rate_hz, sources)
        self.n_fins = int(n_fins)
        self.panels = np.asarray(panels, dtype=np.int64)
        if self.panels.ndim != 1 or self.panels.size == 0:
            raise ValueError("panels must list at least one panel index")
        bad = [int(p) for p in self.panels if not 0 <= p < self.n_fins]
        if bad:
            raise ValueError(f"panel {bad[0]} does not exist: the rocket has {self.n_fins} panel(s), 0 to {self.n_fins - 1}")
        if len(set(self.panels.tolist())) != self.panels.size:
            raise ValueError("a panel is listed twice")
        if mixer is None:
            if theta is None or len(theta) != self.panels.size:
                raise ValueError("theta must give the roll position of every actuated panel")
            mixer = default_mixer(theta, forward_of_cg)
        self.mixer = np.asarray(mixer, dtype=float)
        if self.mixer.shape != (self.panels.size, 3):
            raise ValueError(f"the mixer must have shape ({self.panels.size}, 3): one row per actuated panel and "
                             f"columns roll, pitch, yaw; got {self.mixer.shape}")
        if not np.all(np.isfinite(self.mixer)):
            raise ValueError("the mixer must be finite")
        if hinge_station is None:
            self.hinge_station = np.full(self.panels.size, np.nan)
        else:
            self.hinge_station = np.broadcast_to(np.asarray(hinge_station, dtype=float), (self.panels.size,)).copy()
            if not np.all(np.isfinite(self.hinge_station)):
                raise ValueError("hinge_station must be finite")
        #: the flight loop must give the plant's per-panel loads (hinge moments, control force and moment)
        self.needs_fin_loads = True
        self._mixer_t = self.mixer.T
        self.servo = ServoBank(**servo)
        self._every_panel = bool(np.array_equal(self.panels, np.arange(self.n_fins)))
        self._t = 0.0

    def reset(self, n):
        """Centre every servo."""
        self.servo.reset(int(n), self.panels.size)
        self._n = int(n)
        self._t = 0.0
        # the hinge moments and loads when the loop gives no panel loads: NaN, shared by the messages (read-only)
        self._no_hinge = np.full((self._n, self.panels.size), np.nan)
        self._no_loads = np.full((self._n, 6), np.nan)
        self._no_hinge.flags.writeable = False
        self._no_loads.flags.writeable = False

    def step(self, t, inputs):
        """Integrate the servos to ``t`` with the held command, then latch the new mixed command."""
        out = self.servo.advance(t - self._t)
        self._t = t
        cmd = axis_command(self, inputs["command"], self._n)
        self.servo.set_command(cmd @ self._mixer_t)
        if self._every_panel:   # the servo's output array is new at every sample: the message keeps it
            delta = out
        else:
            delta = np.zeros((self._n, self.n_fins))
            delta[:, self.panels] = out
        truth = inputs.get("truth")
        normal = getattr(truth, "fin_normal_force", None)
        if normal is None:
            hinge, fm = self._no_hinge, self._no_loads
        else:
            hinge = hinge_moment(normal[:, self.panels], truth.fin_cp_station[:, self.panels], self.hinge_station)
            fm = truth.fin_deflection_force_moment[:, self.panels].sum(axis=1)
        # the servo's arrays are new at every sample (never written in place), so the messages keep them as they are
        state = FinServoState(t, commanded=self.servo.command, actual=out, rate=self.servo.rate,
                              saturated=self.servo.saturated, hinge_moment=hinge, force_moment=fm)
        return {"deflections": FinDeflections(t, delta), "state": state}

    def metrics(self, i: int = 0) -> dict:
        """Control effort, peak deflection and rate, saturation time of flight ``i`` (``fly --json``)."""
        return self.servo.metrics(i)

    @property
    def commanded(self) -> np.ndarray:
        """Commanded δ of each actuated panel, rad (after resolution, limit and deadband)."""
        return self.servo.command
