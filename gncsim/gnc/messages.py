"""Typed messages between the plant and the flight-software blocks.

Every message is a batch: its arrays have the flights of the batch on the
leading axis (N), so one message carries the output of N sensors, N filters
or N controllers at once. Each message is stamped with the time it was
produced, ``t``; a consumer that runs more often than its producer sees the
last message again (zero-order hold), as real avionics do.

The plant's own output is :class:`gncsim.flight.truth.PlantTruth` (the true
state and what sensors need). The plant's inputs are :class:`FinDeflections`
and :class:`BodyForceMoment`; when several actuators produce them, the plant
takes their sum.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Message", "ImuSample", "MagnetometerSample", "GpsFix", "BarometerSample", "NavEstimate",
           "ControlCommand", "FinDeflections", "BodyForceMoment", "PLANT_INPUTS"]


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


#: Message types the plant consumes (summed over their producers).
PLANT_INPUTS = (FinDeflections, BodyForceMoment)
