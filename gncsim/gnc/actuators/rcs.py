"""Reaction control: on/off cold-gas thrusters with a minimum on-time and a valve delay.

Each thruster ``i`` sits at (station, y, z) and pushes along its unit
direction ``d_i`` with thrust F_i, giving the body force F_i d_i and the
moment ``m_i = r_i × F_i d_i`` about the current CG (``r_i`` from the CG,
stations positive aft). A moment command M_c (roll, pitch, yaw, N·m) opens
thruster i when the command's component along its moment direction,
``M_c · m_i / |m_i|``, exceeds ``threshold``. An opened valve stays
commanded open for at least ``min_on_time`` (the minimum impulse bit
F · min_on_time); each valve acts ``valve_delay`` after its command (resolved
at the block's samples). Propellant use, Σ F_i t_on / (Isp g₀), is
accumulated per flight and leaves the vehicle: the block outputs it as an
:class:`~gncsim.gnc.messages.ExpelledMass` and the flight loop takes it off
the plant's mass state, whose CG and inertia follow eqs. (17)–(18). The
rocket file's masses therefore include the gas; once the mass is below the
dry mass (gas used after burnout) the CG and inertia stay at their dry values.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from ...flight.truth import PlantTruth
from ..blocks import Block
from ..messages import BodyForceMoment, ControlCommand, ExpelledMass, RcsState
from ._common import arm_from_cg, axis_command

__all__ = ["ReactionControl", "G0"]

#: Standard gravity for the specific impulse, m/s².
G0 = 9.80665


class ReactionControl(Block):
    """A set of on/off thrusters (``type: rcs``).

    Parameters
    ----------
    name : str
        Block name.
    rate_hz : float
        Valve driver rate, Hz.
    positions : array_like (k, 3)
        (station, y, z) of each thruster, m.
    directions : array_like (k, 3)
        Thrust direction of each, body frame (normalised).
    thrust : float or array_like (k,)
        Thrust of each, N.
    min_on_time, valve_delay : float
        s.
    isp : float
        Specific impulse, s (for the propellant use).
    threshold : float
        Command component that opens a thruster, N·m.
    cone_deg : float
        Largest angle between a thruster's moment and the command for it to open, degrees.

    The ``state`` output (:class:`~gncsim.gnc.messages.RcsState`) carries every valve's command and state, the
    force and moment of the open thrusters and the gas used.
    """

    kind = "actuator"
    inputs = {"command": ControlCommand, "truth": PlantTruth}
    outputs = {"force_moment": BodyForceMoment, "expelled": ExpelledMass, "state": RcsState}

    def __init__(self, name: str = "rcs", rate_hz: float = 100.0, *, positions, directions, thrust,
                 min_on_time: float = 0.01, valve_delay: float = 0.0, isp: float = 70.0, threshold: float = 0.0,
                 cone_deg: float = 60.0, sources=None):
        super().__init__(name, rate_hz, sources)
        self.positions = np.asarray(positions, dtype=float)
        d = np.asarray(directions, dtype=float)
        if self.positions.ndim != 2 or self.positions.shape[1] != 3 or self.positions.shape[0] == 0:
            raise ValueError(f"positions must be a list of (station, y, z), got shape {self.positions.shape}")
        if d.shape != self.positions.shape:
            raise ValueError(f"directions must have one 3-vector per thruster ({self.positions.shape}), got {d.shape}")
        norms = np.linalg.norm(d, axis=1)
        if not np.all(np.isfinite(d)) or np.any(norms == 0.0):
            raise ValueError("every thruster direction must be a finite non-zero vector")
        self.directions = d / norms[:, None]
        self.thrust = np.broadcast_to(np.asarray(thrust, dtype=float), (d.shape[0],)).copy()
        for key, value in (("thrust", self.thrust.min()), ("min_on_time", min_on_time),
                           ("valve_delay", valve_delay), ("threshold", threshold)):
            if not math.isfinite(float(value)) or float(value) < 0.0:
                raise ValueError(f"{key} must be zero or positive, got {value!r}")
        if not 0.0 < float(cone_deg) <= 90.0:
            raise ValueError(f"cone_deg must be in (0, 90], got {cone_deg!r}")
        self.cone_cos = math.cos(math.radians(float(cone_deg)))
        if not float(isp) > 0.0:
            raise ValueError(f"isp must be positive, got {isp!r}")
        self.min_on_time, self.valve_delay = float(min_on_time), float(valve_delay)
        self.isp, self.threshold = float(isp), float(threshold)

    @property
    def count(self) -> int:
        """Number of thrusters."""
        return self.directions.shape[0]

    def reset(self, n):
        """Every valve closed, no propellant used."""
        self._n = int(n)
        self.commanded = np.zeros((self._n, self.count), dtype=bool)
        self.open = np.zeros((self._n, self.count), dtype=bool)
        self._on_since = np.full((self._n, self.count), -math.inf)
        self._pending: deque = deque()
        self.propellant_used = np.zeros(self._n)
        self.firings = np.zeros(self._n)        # valve openings
        self.open_time = np.zeros(self._n)      # Σ over thrusters of the time open, s
        self._t = 0.0

    def metrics(self, i: int = 0) -> dict:
        """Propellant used (kg), thruster firings (valve openings, all thrusters) and total valve-open time (s,
        summed over the thrusters) of flight ``i``."""
        return {"propellant_used_kg": float(self.propellant_used[i]), "firings": float(self.firings[i]),
                "valve_open_time_s": float(self.open_time[i])}

    def step(self, t, inputs):
        """Account the last interval's propellant, update the valves, and push."""
        h = t - self._t
        self.propellant_used += (self.open * self.thrust).sum(axis=1) * h / (self.isp * G0)
        self.open_time += self.open.sum(axis=1) * h
        self._t = t
        truth = inputs["truth"]
        cmd = axis_command(self, inputs["command"], self._n)
        r = arm_from_cg(self.positions, truth.xcg)                                # (N, k, 3)
        f = self.thrust[:, None] * self.directions                                # (k, 3)
        m = np.cross(r, f[None, :, :])                                            # (N, k, 3)
        norm = np.linalg.norm(m, axis=2)
        along = np.einsum("nkj,nj->nk", m, cmd) / np.where(norm > 0.0, norm, 1.0)
        size = np.linalg.norm(cmd, axis=1)[:, None]
        want = (along > self.threshold) & (along > self.cone_cos * size * (1.0 - 1e-12)) & (norm > 0.0)
        held = t < self._on_since + self.min_on_time - 1e-12
        want |= self.commanded & held
        starts = want & ~self.commanded
        self._on_since = np.where(starts, t, self._on_since)
        self.commanded = want
        self._pending.append((t + self.valve_delay, want.copy()))
        was_open = self.open
        while self._pending and self._pending[0][0] <= t + 1e-12:
            self.open = self._pending.popleft()[1]
        self.firings += (self.open & ~was_open).sum(axis=1)
        fm = np.zeros((self._n, 6))
        fm[:, 0:3] = self.open.astype(float) @ f
        fm[:, 3:6] = np.einsum("nk,nkj->nj", self.open.astype(float), m)
        used = self.propellant_used.copy()
        state = RcsState(t, commanded=want.astype(float), actual=self.open.astype(float), force_moment=fm.copy(),
                         propellant_used=used)
        return {"force_moment": BodyForceMoment(t, fm), "expelled": ExpelledMass(t, used), "state": state}
