"""Registries of flight-software block types: sensors, navigation, controllers and actuators.

Each registry maps a type name (what a rocket file writes as ``type:``) to a
block class whose constructor is ``(name: str, rate_hz: float, **params)``
and which has the :class:`~gncsim.gnc.blocks.Block` interface (``inputs``,
``outputs``, ``step``). A team's own block is reached by its Python path,
``"package.module:Class"`` (see :mod:`gncsim.registry`).
"""

from __future__ import annotations

from ..registry import Registry
from .blocks import FixedDeflection, IdealFinActuator, TruthNavigation
from .sensors import Barometer, Gps, Imu, Magnetometer

__all__ = ["SENSORS", "NAVIGATION", "CONTROLLERS", "ACTUATORS", "BLOCK_SIGNATURE"]

#: The constructor signature every block type has.
BLOCK_SIGNATURE = "(name: str, rate_hz: float, **params) -> Block"
_INTERFACE = ("inputs", "outputs", "step")

#: Sensor types (IMU, magnetometer, GPS, barometer, ...).
SENSORS = Registry("sensor type", BLOCK_SIGNATURE, _INTERFACE)
#: Navigation types (``truth``, EKF, ...).
NAVIGATION = Registry("navigation type", BLOCK_SIGNATURE, _INTERFACE)
#: Controller types (``fixed``, PID, LQR, ...).
CONTROLLERS = Registry("controller type", BLOCK_SIGNATURE, _INTERFACE)
#: Actuator types (``ideal_fins``, servos, TVC, reaction wheel, RCS, ...).
ACTUATORS = Registry("actuator type", BLOCK_SIGNATURE, _INTERFACE)

NAVIGATION.register("truth", TruthNavigation)
from .navigation import ErrorStateEkf  # noqa: E402

NAVIGATION.register("ekf", ErrorStateEkf)
SENSORS.register("imu", Imu)
SENSORS.register("barometer", Barometer)
SENSORS.register("gps", Gps)
SENSORS.register("magnetometer", Magnetometer)
CONTROLLERS.register("fixed", FixedDeflection)
ACTUATORS.register("ideal_fins", IdealFinActuator)

from .actuators import FinServoActuator, ReactionControl, ReactionWheel, ThrustVectorControl  # noqa: E402

ACTUATORS.register("fin_servos", FinServoActuator)
ACTUATORS.register("tvc", ThrustVectorControl)
ACTUATORS.register("reaction_wheel", ReactionWheel)
ACTUATORS.register("rcs", ReactionControl)

from .controllers import LQRController, LTIController, PIDController, ScheduledController, UserController  # noqa: E402

CONTROLLERS.register("pid", PIDController)
CONTROLLERS.register("lqr", LQRController)
CONTROLLERS.register("lti", LTIController)
CONTROLLERS.register("scheduled", ScheduledController)
CONTROLLERS.register("python", UserController)
