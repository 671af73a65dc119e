"""The environment of paper section III.C: air properties and wind against altitude.

* :mod:`gncsim.environment.atmosphere`: the ISA and tabulated atmosphere
  profiles, resampled on the uniform grid of the compiled plant;
* :mod:`gncsim.environment.weather`: profiles read from ERA5 NetCDF files and
  CSV soundings.

The names below are imported from their modules on first use, so that a
flight in the ISA does not load the weather readers.
"""

from ..lazy_exports import lazy_exports

#: Public name → the module that defines it.
_EXPORTS = {
    "AtmosphereGrid": "atmosphere",
    "AtmosphereProfile": "atmosphere",
    "AtmosphereState": "atmosphere",
    "IsaState": "atmosphere",
    "isa": "atmosphere",
    "isa_profile": "atmosphere",
    "load_era5": "weather",
    "load_sounding_csv": "weather",
    "wind_components": "weather",
}

__all__ = list(_EXPORTS)


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
