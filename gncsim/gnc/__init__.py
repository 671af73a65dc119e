"""Flight software: typed messages, blocks with declared ports and rates, the wired loop, registries.

* :mod:`.messages` — the typed, batched messages (``ImuSample``, ``GpsFix``, ``NavEstimate``, ...);
* :mod:`.blocks` — the :class:`Block` base with its schedule, and the simple blocks;
* :mod:`.software` — :class:`FlightSoftware`: wiring checked when built, run in dependency order;
* :mod:`.registry` — block types by name (sensors, navigation, controllers, actuators).

The names below are imported from their modules on first use, so that a flight without flight
software (which imports :mod:`.software` for the loop) does not load every sensor, filter, controller
and actuator, nor the libraries they use.
"""

from ..lazy_exports import lazy_exports

#: Public name → the module that defines it.
_EXPORTS = {
    **{name: "blocks" for name in ("Block", "Schedule", "TruthNavigation", "FixedDeflection", "IdealFinActuator")},
    **{name: "messages" for name in ("Message", "ImuSample", "MagnetometerSample", "GpsFix", "BarometerSample",
                                     "NavEstimate", "ControlCommand", "FinDeflections", "BodyForceMoment")},
    **{name: "software" for name in ("FlightSoftware", "WiringError", "Connection")},
    **{name: "registry" for name in ("SENSORS", "NAVIGATION", "CONTROLLERS", "ACTUATORS")},
}

__all__ = list(_EXPORTS)

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
