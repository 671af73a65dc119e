"""Named bundles of arrays that the compiled plant reads (numba-compatible named tuples).

A :class:`~gncsim.flight.plant.Plant` holds one of each *batch* bundle; for
each flight the kernel selects that flight's view (:func:`flight_tables`), so
every function below :func:`gncsim.dynamics.kernel.advance` sees the tables of
one flight only.

Batch bundles
-------------
:class:`AeroStack`
    ``G`` aerodynamic table sets on common Mach and α grids (leading axis G).
:class:`FinLayout`
    Fin panels: set index and roll position, shared; cant per flight ``(N, nF)``.
:class:`MotorCurve`
    The unscaled thrust curve.
:class:`AtmosphereTable`
    Pressure, temperature, density, speed of sound and profile wind on a
    uniform grid of altitude above sea level.
:class:`Turbulence`
    Unit AR(1) turbulence samples per flight on a uniform height grid (eq. (11), eq. (12) and eq. (13)).
:class:`PlantTables`
    All of the above plus ``aero_index (N,)``, the table set of each flight.

Per-flight bundles
------------------
:class:`AeroSet`
    One table set (the slice ``g`` of an :class:`AeroStack`).
:class:`FlightTables`
    What :func:`gncsim.dynamics.motion.derivatives` needs besides the state
    and the parameter row: one aerodynamic set, the fins with this flight's
    cant, the motor, the atmosphere and this flight's turbulence draw.
"""

from __future__ import annotations

from collections import namedtuple

from ..lazy_exports import lazy_exports

__all__ = [
    "AeroStack", "AeroSet", "FinLayout", "FlightFins", "MotorCurve", "AtmosphereTable", "Turbulence",
    "PlantTables", "FlightTables", "flight_tables",
]

#: ``mach (nM,)``, ``alpha (nA,)``; ``body_cn, body_xcp, ca_off, ca_on (G, nM, nA)``;
#: ``fin_cn (G, nSets, nM, nA)``, ``fin_xcp (G, nSets, nM)``, ``fin_rcp (G, nSets)``, ``body_cmq (G, nM)``.
AeroStack = namedtuple("AeroStack", "mach alpha body_cn body_xcp fin_cn fin_xcp fin_rcp ca_off ca_on body_cmq")
#: One set of :class:`AeroStack` (the leading axis G removed).
AeroSet = namedtuple("AeroSet", "mach alpha body_cn body_xcp fin_cn fin_xcp fin_rcp ca_off ca_on body_cmq")
#: ``fin_set int64 (nF,)``, ``theta (nF,)`` roll position, rad; ``cant (N, nF)``, rad.
FinLayout = namedtuple("FinLayout", "fin_set theta cant")
#: The fins of one flight: ``cant (nF,)``; ``cos_theta``, ``sin_theta (nF,)`` of the roll positions.
FlightFins = namedtuple("FlightFins", "fin_set theta cant cos_theta sin_theta")
#: ``time (nT,)``, s, and ``thrust (nT,)``, N, of the unscaled curve.
MotorCurve = namedtuple("MotorCurve", "time thrust")
#: ``grid (2,) = (z0, dz)``, m ASL; ``values (nz, 6)``: pressure, temperature, density,
#: speed of sound, wind east, wind north.
AtmosphereTable = namedtuple("AtmosphereTable", "grid values")
#: ``grid (2,) = (h0, dh)``, m above ground; ``samples (N, nh, 3)``.
Turbulence = namedtuple("Turbulence", "grid samples")
#: Everything :func:`gncsim.dynamics.kernel.advance` reads besides the state and parameters.
PlantTables = namedtuple("PlantTables", "aero aero_index fins motor atmosphere turbulence")
#: One flight's tables: ``aero`` an :class:`AeroSet`, ``fins`` a :class:`FlightFins`,
#: ``turb_grid (2,)`` and ``turb_row (nh, 3)``.
FlightTables = namedtuple("FlightTables", "aero fins motor atmosphere turb_grid turb_row")

__getattr__, __dir__ = lazy_exports(__name__.rpartition(".")[0], {"flight_tables": "flight_view"}, globals())
