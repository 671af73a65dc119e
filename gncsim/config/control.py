"""The ``actuators:`` and ``controller:`` sections of the rocket file (strict and bounded like the rest).

Angles are in degrees (``_deg``); the builder (:func:`gncsim.build.build_control`)
converts them to the radians of the flight-software blocks. An actuator's
``type`` selects its fields: ``fin_servos``, ``tvc``, ``reaction_wheel`` or ``rcs``;
a controller's: ``pid``, ``lqr``, ``lti``, ``scheduled`` or ``python``.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal, Union

from pydantic import Discriminator, Field, Tag

from .strict import Integer, StrictModel

from .schedule import ScheduleFile

__all__ = ["ActuatorConfig", "ControllerConfig", "CONTROL_TAGS", "FinServoConfig", "TvcConfig",
           "ReactionWheelConfig", "RcsConfig", "ThrusterConfig", "PidConfig", "PidLoopConfig", "LqrConfig",
           "LtiConfig", "ScheduledConfig", "PythonControllerConfig", "TimeEvent", "AltitudeEvent", "event_value"]


Rate = Annotated[float, Field(gt=0, le=10_000)]
Coefficient = Annotated[float, Field(ge=-1e9, le=1e9)]
Matrix = Annotated[list[Annotated[list[Coefficient], Field(min_length=1, max_length=20)]], Field(min_length=1, max_length=20)]
Vector = Annotated[list[Coefficient], Field(min_length=1, max_length=20)]
Vector3 = Annotated[list[Annotated[float, Field(ge=-100, le=100)]], Field(min_length=3, max_length=3)]
Name = Annotated[str, Field(pattern=r"^[A-Za-z_][A-Za-z0-9_]{0,63}$")]
Signal = Literal["roll_rate", "pitch_rate", "yaw_rate", "roll_angle", "pitch_angle", "yaw_angle"]
Axis = Literal["roll", "pitch", "yaw"]


_Strict = StrictModel


class _Servo(_Strict):
    order: Annotated[Integer, Field(ge=1, le=2)] = Field(1, description="Servo dynamics: 1 (time constant) or 2 (natural frequency, damping).")
    time_constant: Annotated[float, Field(ge=0, le=10)] = Field(0.02, description="First-order time constant τ, s.")
    natural_frequency: Annotated[float, Field(gt=0, le=10_000)] = Field(60.0, description="Second-order ω_n, rad/s.")
    damping: Annotated[float, Field(ge=0, le=10)] = Field(0.7, description="Second-order damping ratio ζ.")
    rate_limit_deg: Annotated[float, Field(gt=0, le=100_000)] | None = Field(None, description="Slew rate limit, deg/s (none if absent).")
    max_deflection_deg: Annotated[float, Field(gt=0, le=90)] = Field(10.0, description="Deflection limit, degrees.")
    deadband_deg: Annotated[float, Field(ge=0, le=10)] = Field(0.0, description="Servo error ignored, degrees.")
    backlash_deg: Annotated[float, Field(ge=0, le=10)] = Field(0.0, description="Play of the output shaft, degrees.")
    resolution_deg: Annotated[float, Field(ge=0, le=10)] = Field(0.0, description="Command quantum, degrees.")
    internal_rate_hz: Annotated[float, Field(gt=0, le=100_000)] = Field(2000.0, description="Sub-step rate of the second-order servo, Hz.")


class FinServoConfig(_Servo):
    """Servo-driven fin panels, tabs or canards of one fin set."""

    type: Literal["fin_servos"]
    name: Name = "fins"
    rate_hz: Rate = Field(200.0, description="Servo-loop rate, Hz.")
    fin_set: Integer = Field(0, ge=0, le=15, description="Index of the fin set in `fins`.")
    panels: Annotated[list[Annotated[Integer, Field(ge=0, le=7)]], Field(min_length=1, max_length=8)] | None = Field(
        None, description="Panels of that set that move (0 is the panel at theta_deg); default all.")
    mixer: Matrix | None = Field(None, description="Roll/pitch/yaw → panel δ, one row [roll, pitch, yaw] per panel; "
                                                   "default [1, cos θ_i, sin θ_i].")
    forward_of_cg: bool = Field(False, description="Canards: the panels are ahead of the CG (pitch and yaw flip sign).")
    hinge_station: Annotated[float, Field(gt=0, le=100)] | None = Field(
        None, description="Station of the panels' hinge line, m (hinge moments); default the fin set's root leading edge.")


class TvcConfig(_Servo):
    """A two-axis gimballed motor."""

    type: Literal["tvc"]
    name: Name = "tvc"
    rate_hz: Rate = 200.0
    nozzle_station: Annotated[float, Field(gt=0, le=100)] | None = Field(None, description="Gimbal pivot, m; default the motor's nozzle station.")


class ReactionWheelConfig(_Strict):
    """A reaction wheel."""

    type: Literal["reaction_wheel"]
    name: Name = "wheel"
    rate_hz: Rate = 200.0
    axis: Vector3 = Field([1.0, 0.0, 0.0], description="Spin axis, body frame.")
    inertia: Annotated[float, Field(gt=0, le=100)] = Field(description="Rotor inertia, kg·m².")
    max_torque: Annotated[float, Field(gt=0, le=1e4)] = Field(description="Motor torque limit, N·m.")
    max_speed: Annotated[float, Field(gt=0, le=1e5)] = Field(description="Rotor speed limit relative to the body, rad/s.")
    time_constant: Annotated[float, Field(ge=0, le=10)] = Field(0.0, description="Motor torque time constant, s.")


class ThrusterConfig(_Strict):
    """One RCS thruster."""

    position: Vector3 = Field(description="[station, y, z], m.")
    direction: Vector3 = Field(description="Thrust direction, body frame.")
    thrust: Annotated[float, Field(gt=0, le=1e5)] = Field(description="Thrust, N.")


class RcsConfig(_Strict):
    """On/off thrusters."""

    type: Literal["rcs"]
    name: Name = "rcs"
    rate_hz: Rate = 100.0
    thrusters: Annotated[list[ThrusterConfig], Field(min_length=1, max_length=32)]
    min_on_time: Annotated[float, Field(ge=0, le=10)] = Field(0.01, description="Minimum on-time, s.")
    valve_delay: Annotated[float, Field(ge=0, le=10)] = Field(0.0, description="Valve delay, s.")
    isp: Annotated[float, Field(gt=0, le=1000)] = Field(70.0, description="Specific impulse, s (propellant use).")
    threshold: Annotated[float, Field(ge=0, le=1e5)] = Field(0.0, description="Command component that opens a thruster, N·m.")
    cone_deg: Annotated[float, Field(gt=0, le=90)] = Field(60.0, description="Largest angle between a thruster's moment and the command, degrees.")


ActuatorConfig = Annotated[Union[FinServoConfig, TvcConfig, ReactionWheelConfig, RcsConfig], Field(discriminator="type")]

class TimeEvent(_Strict):
    """An event at a time."""

    time: Annotated[float, Field(ge=0, le=7200)] = Field(description="Time after the simulation starts, s.")


class AltitudeEvent(_Strict):
    """An event at a height on ascent."""

    altitude: Annotated[float, Field(ge=0, le=100_000)] = Field(description="Height above the site on ascent, m.")


def _event_kind(v) -> str | None:
    if isinstance(v, str):
        return "named-event"
    if isinstance(v, dict):
        return "time-event" if "time" in v else "altitude-event" if "altitude" in v else None
    if isinstance(v, (TimeEvent, AltitudeEvent)):
        return "time-event" if isinstance(v, TimeEvent) else "altitude-event"
    return None


Event = Annotated[Union[Annotated[Literal["liftoff", "rail_exit", "burnout", "apogee"], Tag("named-event")],
                        Annotated[TimeEvent, Tag("time-event")], Annotated[AltitudeEvent, Tag("altitude-event")]],
                  Discriminator(_event_kind, custom_error_type="event",
                                custom_error_message="an event is liftoff, rail_exit, burnout, apogee, "
                                                     "{time: s} or {altitude: m}")]


def event_value(event):
    """The event as the flight software takes it: a name, ``{"time": s}`` or ``{"altitude": m}``."""
    if isinstance(event, str):
        return event
    return event.model_dump()


class _Controller(_Strict):
    name: Name = "controller"
    rate_hz: Rate = 100.0
    enable: Event = Field("rail_exit", description="Event after which the controller acts.")
    disable: Event = Field("apogee", description="Event at which it stops.")
    output_limit: Annotated[float, Field(gt=0, le=1e6)] | None = Field(None, description="|u| limit per axis (command units).")


class PidLoopConfig(_Strict):
    """One PID loop."""

    axis: Axis
    signal: Signal
    kp: Coefficient = 0.0
    ki: Coefficient = 0.0
    kd: Coefficient = 0.0
    setpoint: Coefficient = 0.0
    output_limit: Annotated[float, Field(gt=0, le=1e6)] | None = None
    derivative_filter: Annotated[float, Field(ge=0, le=10)] = Field(0.0, description="T_f of the derivative filter, s.")


class PidConfig(_Controller):
    """PID loops."""

    type: Literal["pid"]
    loops: Annotated[list[PidLoopConfig], Field(min_length=1, max_length=3)]


class LqrConfig(_Controller):
    """LQR state feedback with K from control.lqr."""

    type: Literal["lqr"]
    states: Annotated[list[Signal], Field(min_length=1, max_length=6)]
    axes: Annotated[list[Axis], Field(min_length=1, max_length=3)]
    A: Matrix
    B: Matrix
    Q: Matrix
    R: Matrix
    reference: Vector | None = None


class LtiConfig(_Controller):
    """Any LTI controller on signal errors."""

    type: Literal["lti"]
    inputs_from: Annotated[list[Signal], Field(min_length=1, max_length=6)]
    axes: Annotated[list[Axis], Field(min_length=1, max_length=3)]
    A: Matrix | None = None
    B: Matrix | None = None
    C: Matrix | None = None
    D: Matrix | None = None
    num: Vector | None = None
    den: Vector | None = None
    dt: Annotated[float, Field(gt=0, le=10)] | None = Field(None, description="Sample time of a discrete controller, s.")
    method: Literal["zoh", "tustin", "euler", "backward_diff", "foh"] = "zoh"
    setpoint: Vector | None = None


class ScheduledConfig(_Controller):
    """Gain-scheduled state feedback on the velocity fraction (gncsim.gnc.controllers.scheduled)."""

    type: Literal["scheduled"]
    schedule: Annotated[Union[Annotated[Annotated[str, Field(min_length=1, max_length=4096)], Tag("schedule-file")],
                              Annotated[ScheduleFile, Tag("schedule-inline")]],
                        Discriminator(lambda v: "schedule-file" if isinstance(v, str) else "schedule-inline")] = Field(
        description="A schedule.json (contract C4; relative to the rocket file) or the schedule inline.")
    specific_force: Literal["auto", "imu", "truth"] = Field(
        "auto", description="Source of the integrated specific force: the IMU (auto when sensors has one) or the truth.")


class PythonControllerConfig(_Controller):
    """The team's own flight code (gncsim.gnc.controllers.user documents the interface)."""

    type: Literal["python"]
    python: Annotated[str, Field(pattern=r"^[A-Za-z_]\w*(\.[A-Za-z_]\w*)*:[A-Za-z_]\w*(\.[A-Za-z_]\w*)*$")]
    params: dict[Annotated[str, Field(pattern=r"^[A-Za-z_]\w{0,63}$")], Any] = Field(default_factory=dict, max_length=64)


ControllerConfig = Annotated[Union[PidConfig, LqrConfig, LtiConfig, ScheduledConfig, PythonControllerConfig],
                             Field(discriminator="type")]

#: Discriminator tags pydantic puts in error paths (not field names).
CONTROL_TAGS = ("fin_servos", "tvc", "reaction_wheel", "rcs", "pid", "lqr", "lti", "scheduled", "python", "named-event",
                "time-event", "altitude-event", "schedule-file", "schedule-inline")
