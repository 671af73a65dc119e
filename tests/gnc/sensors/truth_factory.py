"""PlantTruth built directly from chosen values, for unit tests of the sensor blocks."""

from __future__ import annotations

import numpy as np

from gncsim.flight.truth import PlantTruth

_VEC3 = ("position_enu", "velocity_enu", "velocity_body", "omega_body", "omega_dot_body", "accel_inertial",
         "specific_force_body", "wind_enu")
_SCALAR = ("mass", "xcg", "xcg_rate", "altitude_agl", "pressure", "temperature", "density", "speed_of_sound",
           "airspeed", "mach", "dynamic_pressure", "alpha")
_DEFAULTS = {"mass": 20.0, "xcg": 1.5, "pressure": 101325.0, "temperature": 288.15, "density": 1.225,
             "speed_of_sound": 340.3}


def make_truth(n: int = 1, t: float = 0.0, **values) -> PlantTruth:
    """A PlantTruth of ``n`` flights: zeros (identity attitude) except the given fields (broadcast to the batch)."""
    fields = {}
    for name in _VEC3:
        fields[name] = np.broadcast_to(np.asarray(values.pop(name, np.zeros(3)), float), (n, 3)).copy()
    for name in _SCALAR:
        fields[name] = np.broadcast_to(np.asarray(values.pop(name, _DEFAULTS.get(name, 0.0)), float), (n,)).copy()
    q = np.broadcast_to(np.asarray(values.pop("quaternion", [1.0, 0.0, 0.0, 0.0]), float), (n, 4)).copy()
    phase = np.broadcast_to(np.asarray(values.pop("phase", 0)), (n,)).copy()
    if values:
        raise TypeError(f"unknown truth fields {sorted(values)}")
    state = np.zeros((n, 14))
    state[:, 0:3] = fields["position_enu"]
    state[:, 3:6] = fields["velocity_body"]
    state[:, 6:10] = q
    state[:, 10:13] = fields["omega_body"]
    state[:, 13] = fields["mass"]
    return PlantTruth(t=t, state=state, phase=phase, quaternion=q, **fields)
