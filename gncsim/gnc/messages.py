"""Typed messages between the plant and the flight-software blocks.

Every message is a batch: its arrays have the flights of the batch on the
leading axis (N), so one message carries the output of N sensors, N filters
or N controllers at once. Each message is stamped with the time it was
produced, ``t``; a consumer that runs more often than its producer sees the
last message again (zero-order hold), as real avionics do.

The plant's own output is :class:`gncsim.flight.truth.PlantTruth` (the true
state and what sensors need). The plant's inputs are :class:`FinDeflections`,
:class:`BodyForceMoment` and :class:`ExpelledMass`; when several actuators
produce them, the plant takes their sum. Every actuator also reports what it
did in an :class:`ActuatorState` (one subclass per actuator type), which no
block needs to consume: it is there to be logged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Message", "ImuSample", "MagnetometerSample", "GpsFix", "BarometerSample", "NavEstimate",
           "ControlCommand", "FinDeflections", "BodyForceMoment", "ExpelledMass", "ActuatorState", "FinServoState",
           "GimbalState", "WheelState", "RcsState", "PLANT_INPUTS"]


@dataclass(frozen=True)
class Message:
    """Base of every message.

    Attributes
    ----------
    t : float
        Time the message was produced, s.
    """

    t: float

    @property
    def n(self) -> int:
        """Number of flights in the batch (the leading axis of the first array field)."""
        for value in self.__dict__.values():
            if isinstance(value, np.ndarray):
                return value.shape[0]
        return 0


@dataclass(frozen=True)
class ImuSample(Message):
    """An inertial measurement unit's output.

    Attributes
    ----------
    angular_rate : ndarray (N, 3)
        Measured body rates, rad/s (gyroscope, eq. (22)).
    specific_force : ndarray (N, 3)
        Measured specific force at the IMU, body frame, m/s² (accelerometer, eqs. (23)–(24)).
    """

    angular_rate: np.ndarray
    specific_force: np.ndarray


@dataclass(frozen=True)
class MagnetometerSample(Message):
    """A magnetometer's output.

    Attributes
    ----------
    field_body : ndarray (N, 3)
        Measured magnetic field in the body frame, nT (eq. (25)).
    """

    field_body: np.ndarray


@dataclass(frozen=True)
class GpsFix(Message):
    """A GPS receiver's output.

    Attributes
    ----------
    position_enu : ndarray (N, 3)
        Antenna position, ENU from the launch point, m.
    velocity_enu : ndarray (N, 3)
        Velocity, ENU, m/s.
    valid : ndarray (N,) of bool
        Whether the receiver has a fix (dropped fixes and loss of lock are False).
    """

    position_enu: np.ndarray
    velocity_enu: np.ndarray
    valid: np.ndarray


@dataclass(frozen=True)
class BarometerSample(Message):
    """A barometer's output.

    Attributes
    ----------
    pressure : ndarray (N,)
        Measured static pressure, Pa.
    altitude : ndarray (N,)
        The pressure altitude it implies, m.
    """

    pressure: np.ndarray
    altitude: np.ndarray


@dataclass(frozen=True)
class NavEstimate(Message):
    """A navigation solution.

    Attributes
    ----------
    state : ndarray (N, 14)
        Estimated state in the plant's layout (p_I, v_B, q_IB, ω_B, m).
    covariance : ndarray (N, k, k) or None
        Error covariance of the filter's error state, when it has one.
    """

    state: np.ndarray
    covariance: np.ndarray | None = None


@dataclass(frozen=True)
class ControlCommand(Message):
    """A controller's output to the actuators.

    Attributes
    ----------
    values : ndarray (N, k)
        Commands in the actuator's units (for example roll, pitch and yaw commands, or one deflection per fin
        panel, rad).
    """

    values: np.ndarray


@dataclass(frozen=True)
class FinDeflections(Message):
    """Per-panel fin deflections (a plant input, held until the next sample).

    Attributes
    ----------
    delta : ndarray (N, n_fins)
        Deflection δ of every fin panel, rad (positive δ gives positive roll).
    """

    delta: np.ndarray


@dataclass(frozen=True)
class BodyForceMoment(Message):
    """Actuator force and moment about the CG in the body frame (a plant input, held until the next sample).

    Attributes
    ----------
    values : ndarray (N, 6)
        (Fx, Fy, Fz) in N and (Mx, My, Mz) in N·m, added to the forces and moments of eqs. (14)–(15).
    """

    values: np.ndarray


@dataclass(frozen=True)
class ExpelledMass(Message):
    """Mass an actuator has thrown overboard since the start (a plant input: RCS gas).

    Attributes
    ----------
    mass : ndarray (N,)
        Cumulative mass expelled, kg. The flight loop takes each increase off the plant's mass state, so
        the CG and inertia follow it through eqs. (17)–(18).
    """

    mass: np.ndarray


@dataclass(frozen=True)
class ActuatorState(Message):
    """What an actuator was asked and what it did, per channel (a log message; nothing consumes it).

    Attributes
    ----------
    commanded : ndarray (N, k)
        The command of each channel as the actuator latched it: panel δ or gimbal angle (rad, after resolution,
        limit and deadband), motor torque asked (N·m), valve commanded open (1) or shut (0).
    actual : ndarray (N, k)
        What each channel did over the interval that ends at ``t``: panel δ or gimbal angle reached (rad),
        motor torque applied (N·m), valve open (1) or shut (0).
    """

    commanded: np.ndarray
    actual: np.ndarray


@dataclass(frozen=True)
class FinServoState(ActuatorState):
    """Servo fins, tabs or canards: one channel per moving panel.

    Attributes
    ----------
    rate : ndarray (N, k)
        Servo rate of each panel, rad/s.
    saturated : ndarray (N, k) of bool
        Whether the panel's command was beyond its deflection limit.
    hinge_moment : ndarray (N, k)
        Aerodynamic moment of each panel about its hinge line, N·m, positive in the sense of positive δ
        (NaN when the hinge station is unknown or the flight software keeps no records).
    force_moment : ndarray (N, 6)
        What the panels' deflections add to the force and moment about the CG, body frame, N and N·m (NaN
        when the flight software keeps no records).
    """

    rate: np.ndarray
    saturated: np.ndarray
    hinge_moment: np.ndarray
    force_moment: np.ndarray


@dataclass(frozen=True)
class GimbalState(ActuatorState):
    """A gimballed motor: channels pitch and yaw gimbal angle.

    Attributes
    ----------
    rate : ndarray (N, 2)
        Gimbal rates, rad/s.
    saturated : ndarray (N, 2) of bool
        Whether the command was beyond the gimbal limit.
    force_moment : ndarray (N, 6)
        The change of the thrust force and its moment about the CG that the tilt gives, body frame, N and N·m.
    """

    rate: np.ndarray
    saturated: np.ndarray
    force_moment: np.ndarray


@dataclass(frozen=True)
class WheelState(ActuatorState):
    """A reaction wheel: one channel, the motor torque on the rotor.

    Attributes
    ----------
    speed : ndarray (N,)
        Rotor spin rate, inertial, rad/s.
    momentum : ndarray (N,)
        Rotor angular momentum J Ω along its axis, N·m·s.
    saturated : ndarray (N,) of bool
        Whether the torque or speed limit cut the torque asked.
    force_moment : ndarray (N, 6)
        The reaction on the body, N and N·m.
    """

    speed: np.ndarray
    momentum: np.ndarray
    saturated: np.ndarray
    force_moment: np.ndarray


@dataclass(frozen=True)
class RcsState(ActuatorState):
    """On/off thrusters: one channel per thruster (valve commanded and valve open, 0 or 1).

    Attributes
    ----------
    force_moment : ndarray (N, 6)
        Force and moment of the open thrusters about the CG, body frame, N and N·m.
    propellant_used : ndarray (N,)
        Gas used since the start, kg.
    """

    force_moment: np.ndarray
    propellant_used: np.ndarray


#: Message types the plant consumes (summed over their producers).
PLANT_INPUTS = (FinDeflections, BodyForceMoment, ExpelledMass)
