"""The gain-schedule file (``schedule.json``, contract C4), strict like the rocket file.

The file ``gncsim design`` writes and the scheduled controller reads (a
hand-written one works the same)::

    {"format": "gncsim-gain-schedule", "version": 1, "variable": "velocity_fraction",
     "accumulated_velocity_total_mps": V,
     "states": ["pitch_angle", "pitch_rate"], "axes": ["pitch"],
     "breakpoints": [{"velocity_fraction": f, "x_ref": [...], "u_ref": [...], "K": [[...]],
                      "A": ..., "B": ..., "C": ..., "D": ..., "poles": ..., "gain_margin_db": ...,
                      "phase_margin_deg": ...}, ...]}

The structure and the bounds are checked here; the shapes against the states
and axes, and the rise of the fractions, by
:func:`gncsim.gnc.controllers.schedule.schedule_from_data`. Inline in a rocket
file (``controller: {type: scheduled, schedule: {...}}``) ``format``,
``version`` and ``variable`` may be left out.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

__all__ = ["ScheduleFile", "BreakpointEntry", "SCHEDULE_FORMAT", "SCHEDULE_VERSION"]

#: The ``format`` string of a gain-schedule file.
SCHEDULE_FORMAT = "gncsim-gain-schedule"
#: The version this code reads and writes.
SCHEDULE_VERSION = 1

Coefficient = Annotated[float, Field(ge=-1e12, le=1e12)]
Row = Annotated[list[Coefficient], Field(min_length=1, max_length=64)]
Matrix = Annotated[list[Row], Field(min_length=1, max_length=64)]
Vector = Annotated[list[Coefficient], Field(min_length=1, max_length=64)]
Signal = Literal["roll_rate", "pitch_rate", "yaw_rate", "roll_angle", "pitch_angle", "yaw_angle"]
Axis = Literal["roll", "pitch", "yaw"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)


class BreakpointEntry(_Strict):
    """One breakpoint: where it is on the velocity fraction, the reference and the gain."""

    velocity_fraction: Annotated[float, Field(ge=0, le=10)] = Field(
        description="f = V_acc / V at the breakpoint (rising from one breakpoint to the next).")
    x_ref: Vector = Field(description="Reference of the states, one value per signal of `states` (rad, rad/s).")
    u_ref: Vector = Field(description="Reference command, one value per axis of `axes`.")
    K: Matrix = Field(description="Gain, one row per axis and one column per state.")
    A: Matrix | None = Field(None, description="Linear model the gain was designed on (informative).")
    B: Matrix | None = None
    C: Matrix | None = None
    D: Matrix | None = None
    poles: Annotated[list[Annotated[list[Coefficient], Field(min_length=2, max_length=2)]], Field(max_length=256)] | None = Field(
        None, description="Closed-loop poles as [real, imaginary] pairs, 1/s (informative).")
    gain_margin_db: Annotated[float, Field(ge=-1e6, le=1e6)] | None = None
    phase_margin_deg: Annotated[float, Field(ge=-360, le=360)] | None = None
    time: Annotated[float, Field(ge=0, le=1e5)] | None = Field(None, description="Time of the breakpoint on the reference, s (informative).")


class ScheduleFile(_Strict):
    """A gain schedule on the fraction of accumulated velocity (contract C4)."""

    format: Literal["gncsim-gain-schedule"] = SCHEDULE_FORMAT
    version: Annotated[int, Field(ge=1, le=SCHEDULE_VERSION)] = Field(
        SCHEDULE_VERSION, description="Version of the format (this code reads version 1).")
    variable: Literal["velocity_fraction"] = "velocity_fraction"
    accumulated_velocity_total_mps: Annotated[float, Field(gt=0, le=1e6)] = Field(
        description="V: the accumulated velocity ∫‖f_B‖dt of the reference from lift-off to apogee, m/s.")
    states: Annotated[list[Signal], Field(min_length=1, max_length=6)]
    axes: Annotated[list[Axis], Field(min_length=1, max_length=3)]
    breakpoints: Annotated[list[BreakpointEntry], Field(min_length=1, max_length=1000)]
    rocket: Annotated[str, Field(max_length=256)] | None = Field(None, description="Name of the rocket it was designed for.")
    notes: Annotated[str, Field(max_length=4096)] | None = None
