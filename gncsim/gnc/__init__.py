"""Flight software: typed messages, blocks with declared ports and rates, the wired loop, registries.

* :mod:`.messages` — the typed, batched messages (``ImuSample``, ``GpsFix``, ``NavEstimate``, ...);
* :mod:`.blocks` — the :class:`Block` base with its schedule, and the simple blocks;
* :mod:`.software` — :class:`FlightSoftware`: wiring checked when built, run in dependency order;
* :mod:`.registry` — block types by name (sensors, navigation, controllers, actuators).
"""

from .blocks import Block, FixedDeflection, IdealFinActuator, Schedule, TruthNavigation
from .messages import (BarometerSample, BodyForceMoment, ControlCommand, FinDeflections, GpsFix, ImuSample,
                       MagnetometerSample, Message, NavEstimate)
from .registry import ACTUATORS, CONTROLLERS, NAVIGATION, SENSORS
from .software import Connection, FlightSoftware, WiringError

__all__ = ["Block", "Schedule", "TruthNavigation", "FixedDeflection", "IdealFinActuator", "Message", "ImuSample",
           "MagnetometerSample", "GpsFix", "BarometerSample", "NavEstimate", "ControlCommand", "FinDeflections",
           "BodyForceMoment", "FlightSoftware", "WiringError", "Connection", "SENSORS", "NAVIGATION",
           "CONTROLLERS", "ACTUATORS"]
