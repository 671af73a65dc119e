"""The compiled selection of one flight's tables from the batch bundles of :mod:`gncsim.dynamics.tables`."""

from __future__ import annotations

import math

import numpy as np

from .jit import njit
from .tables import AeroSet, FlightFins, FlightTables

__all__ = ["flight_tables"]


@njit(cache=True)
def flight_tables(tables, i):
    """The :class:`FlightTables` of flight ``i`` of a :class:`PlantTables` batch."""
    a = tables.aero
    g = tables.aero_index[i]
    aero = AeroSet(a.mach, a.alpha, a.body_cn[g], a.body_xcp[g], a.fin_cn[g], a.fin_xcp[g], a.fin_rcp[g],
                   a.ca_off[g], a.ca_on[g], a.body_cmq[g])
    f = tables.fins
    nf = f.theta.shape[0]
    cos_theta = np.empty(nf)
    sin_theta = np.empty(nf)
    for j in range(nf):
        cos_theta[j] = math.cos(f.theta[j])
        sin_theta[j] = math.sin(f.theta[j])
    fins = FlightFins(f.fin_set, f.theta, f.cant[i], cos_theta, sin_theta)
    tu = tables.turbulence
    return FlightTables(aero, fins, tables.motor, tables.atmosphere, tu.grid, tu.samples[i])
