"""The packed parameter row: one table that owns every column.

Every column of a flight's ``params`` row (layout
:data:`gncsim.dynamics.layout.PARAM_NAMES`) belongs to exactly one
:class:`Parameter` of :data:`PARAMETERS`. An entry holds the quantity's short
name, its rocket-file path, the columns it packs, how to read it from the
built :class:`~gncsim.flight.model.FlightModel`, its unit and physical range,
and the :class:`Coupling` that ties it to other quantities (paper section
VII). Everything that touches the row is driven by this table:

* :func:`pack_params` — a model → its row (a single flight, the Monte Carlo's
  nominal row);
* :func:`apply_values` — sampled values → the row, with the couplings;
* :func:`check_row` — why a row is physically impossible;
* :func:`row_mass_model` and :func:`row_rail` — a row → the mass model and
  the rail it stands for (static margin, initial state);
* :func:`row_only_paths` — the rocket-file fields that reach only the row, so
  that samples differing only in them share their tables;
* :func:`parameter_table` — the documented list (``docs/montecarlo.md``).

Three kinds of entry exist. A ``row`` entry may be dispersed by editing the
row. A ``file`` entry (geometry) may be dispersed by rebuilding the model from
the edited rocket file; it packs no column. A ``fixed`` entry packs columns
that are not dispersed by short name (step sizes, parachute triggers).

Adding a dispersible parameter is one entry in :func:`_entries`, e.g.::

    Parameter(name="gravity", kind="row", columns=("gravity",), path=("environment", "gravity"),
              read=lambda m: m.environment.gravity, unit="m/s^2", interval=POSITIVE,
              description="gravitational acceleration")

A value written as is into the entry's first column needs no coupling;
otherwise the entry names a :class:`Coupling`, which writes every column its
members affect.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from ..config.loader import format_path
from ..dynamics import layout as L
from ..interval import ANY, NONNEGATIVE, POSITIVE, Interval
from ..vehicle.mass import MassModel
from ..vehicle.parachute import TRIGGER_KINDS
from .model import FlightModel, Rail, rail_angles, rail_direction

__all__ = ["Parameter", "Coupling", "ParameterUnavailable", "MotorMass", "PARAMETERS", "COUPLINGS", "KINDS",
           "pack_params", "apply_values", "check_row", "row_mass_model", "row_rail", "by_path", "row_only_paths",
           "dispersible", "parameter_table", "parameter_table_markdown"]

#: Kinds of entry: dispersed in the row, dispersed by rebuilding from the file, or not dispersed.
KINDS = ("row", "file", "fixed")

_IX = L.param_index


class ParameterUnavailable(LookupError):
    """The rocket has no such quantity (a fourth parachute on a two-parachute rocket)."""


@dataclass(frozen=True, kw_only=True)
class Coupling:
    """Quantities that section VII ties together, written into the row as one.

    Attributes
    ----------
    name : str
        What it ties (``motor_mass``).
    description : str
        The rule, in words (documentation).
    apply : callable
        ``apply(row, values, model)``: write the sampled ``values`` (short name → value, this coupling's members
        only) into ``row`` in place. ``row`` was packed from ``model``.
    check : callable, optional
        ``check(row) -> str``: why a row is impossible for these columns ('' if it is not).
    """

    name: str
    description: str
    apply: Callable[[np.ndarray, dict, FlightModel], None]
    check: Callable[[np.ndarray], str] | None = None


@dataclass(frozen=True, kw_only=True)
class Parameter:
    """One entry of the parameter table.

    Attributes
    ----------
    name : str
        Short name (``wet_mass``): the results-table column and the name in a dispersion file.
    kind : {'row', 'file', 'fixed'}
        How it may be dispersed (see the module docstring).
    columns : tuple of str
        The packed columns this entry owns (every column has exactly one owner).
    read : callable, optional
        ``read(model) -> float``: the rocket's value, in ``unit``. Required unless ``kind`` is 'fixed'.
        Raises :class:`ParameterUnavailable` if the rocket does not have it.
    pack : callable, optional
        ``pack(model) -> sequence``: the values of ``columns`` (default: ``(read(model),)``).
    path : tuple, optional
        The rocket-file field the quantity is (``('mass', 'wet', 'mass')``); naming it in a dispersion
        file is the same as naming the short name.
    sources : tuple of tuple, optional
        Rocket-file fields that reach only these columns, not the shared tables (default: ``(path,)``; give
        ``()`` when the file value also shapes a table, as the motor's impulse scales the thrust curve).
    coupling : Coupling, optional
        The rule that writes a sampled value; None: the value goes as is (through ``to_column``) into
        ``columns[0]``.
    to_column : callable, optional
        ``unit`` → the column's unit for a value written as is (degrees → radians).
    unit : str
        SI unit of the value (angles in degrees, as in the rocket file).
    interval : Interval
        Values the quantity can physically take.
    description : str
        What it is, in words.
    """

    name: str
    kind: str = "row"
    columns: tuple[str, ...] = ()
    read: Callable[[FlightModel], float] | None = None
    pack: Callable[[FlightModel], Sequence[float]] | None = None
    path: tuple | None = None
    sources: tuple[tuple, ...] | None = None
    coupling: Coupling | None = None
    to_column: Callable[[float], float] | None = None
    unit: str = "-"
    interval: Interval = ANY
    description: str = ""

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"{self.name}: kind must be one of {KINDS}, got {self.kind!r}")
        if self.kind != "fixed" and self.read is None:
            raise ValueError(f"{self.name}: a dispersible entry needs read(model)")
        if self.kind == "file" and (self.columns or self.path is None):
            raise ValueError(f"{self.name}: a file entry has a rocket-file path and packs no column")
        if self.kind == "row" and self.coupling is None and len(self.columns) != 1:
            raise ValueError(f"{self.name}: a row entry without a coupling writes exactly one column")
        for c in self.columns:
            L.param_index(c)  # raises ValueError for a column the layout does not have

    def values(self, model: FlightModel) -> tuple[float, ...]:
        """The values of :attr:`columns` for ``model``."""
        if self.pack is not None:
            return tuple(self.pack(model))
        return (self.read(model),)

    @property
    def row_only_sources(self) -> tuple[tuple, ...]:
        """Rocket-file fields that reach only this entry's columns."""
        if self.kind == "file":
            return ()
        if self.sources is not None:
            return self.sources
        return (self.path,) if self.path is not None else ()


# ----------------------------------------------------------------- couplings (section VII)


class MotorMass:
    """The motor and mass values of a row that section VII ties together.

    The plant's thrust is ``thrust_scale · T0((t − t_ign)/time_scale)`` and eq. (1) burns propellant at
    ``ṁ = −T · (m_wet − m_dry) / impulse``. For an impulse factor ``k_I = I / I0`` and a burn-time factor
    ``k_t = t_b / t_b0`` the curve scales by ``k_I / k_t`` in magnitude and by ``k_t`` in time, at
    constant specific impulse, so the propellant mass follows the impulse, ``m_prop = k_I · m_prop0``, and
    ``m_dry = m_wet − m_prop`` (or ``m_wet = m_dry + m_prop`` when the dry mass is the dispersed one).

    Parameters
    ----------
    impulse0, burn_time0 : float
        Nominal total impulse (N·s) and burn time (s) of the curve.
    wet_mass0, dry_mass0 : float
        Nominal wet and dry mass, kg.
    """

    def __init__(self, impulse0: float, burn_time0: float, wet_mass0: float, dry_mass0: float):
        self.impulse0 = impulse0
        self.burn_time0 = burn_time0
        self.wet_mass0 = wet_mass0
        self.dry_mass0 = dry_mass0

    @property
    def propellant0(self) -> float:
        """Nominal propellant mass, kg."""
        return self.wet_mass0 - self.dry_mass0

    def resolve(self, impulse: float | None = None, burn_time: float | None = None, wet_mass: float | None = None,
                dry_mass: float | None = None) -> dict:
        """Thrust and mass columns for sampled values (None: nominal).

        Returns
        -------
        dict
            ``thrust_scale``, ``time_scale``, ``impulse``, ``burn_time``, ``m_wet``, ``m_dry`` and the
            propellant mass ``m_prop``.
        """
        k_i = 1.0 if impulse is None else impulse / self.impulse0
        k_t = 1.0 if burn_time is None else burn_time / self.burn_time0
        m_prop = self.propellant0 * k_i
        if dry_mass is not None and wet_mass is None:
            m_dry = dry_mass
            m_wet = dry_mass + m_prop
        else:
            m_wet = self.wet_mass0 if wet_mass is None else wet_mass
            m_dry = m_wet - m_prop
        return {"thrust_scale": k_i / k_t, "time_scale": k_t, "impulse": self.impulse0 * k_i,
                "burn_time": self.burn_time0 * k_t, "m_wet": m_wet, "m_dry": m_dry, "m_prop": m_prop}


def _apply_motor_mass(row, v, model):
    mm = MotorMass(row[L.P_IMPULSE], row[L.P_BURN_TIME], row[L.P_M_WET], row[L.P_M_DRY])
    out = mm.resolve(v.get("total_impulse"), v.get("burn_time"), v.get("wet_mass"), v.get("dry_mass"))
    for col in ("thrust_scale", "time_scale", "impulse", "burn_time", "m_wet", "m_dry"):
        row[_IX(col)] = out[col]


def _check_mass(row) -> str:
    m_wet, m_dry = row[L.P_M_WET], row[L.P_M_DRY]
    if not m_dry > 0:
        return f"dry mass {m_dry:.6g} kg is not positive after the inter-dependencies (wet minus propellant)"
    if not m_wet > m_dry:
        return f"wet mass {m_wet:.6g} kg is not above the dry mass {m_dry:.6g} kg"
    return ""


def _apply_rail_travel(row, v, model):
    rail = model.environment.rail
    length0 = rail.travel if rail.length is None else rail.length
    row[L.P_RAIL_LENGTH] += v["rail_length"] - length0


def _check_rail_travel(row) -> str:
    if not row[L.P_RAIL_LENGTH] > 0:
        return f"rail travel {row[L.P_RAIL_LENGTH]:.6g} m is not positive"
    return ""


def _apply_pitch_inertia(row, v, model):
    for tag in ("wet", "dry"):
        name = f"{tag}_pitch_inertia"
        if name in v:
            iyy, izz = _IX(f"Iyy_{tag}"), _IX(f"Izz_{tag}")
            k = v[name] / row[iyy]
            row[iyy] = v[name]
            row[izz] *= k


def _check_inertia(row) -> str:
    for tag in ("wet", "dry"):
        i = [row[_IX(f"I{a}_{tag}")] for a in ("xx", "yy", "zz")]
        if min(i) <= 0:
            return f"{tag} inertia {i} has a non-positive principal moment"
        if i[0] > i[1] + i[2] or i[1] > i[0] + i[2] or i[2] > i[0] + i[1]:
            return f"{tag} inertia {i} violates the triangle inequality"
    return ""


def _apply_rail_direction(row, v, model):
    rail = model.environment.rail
    elevation = math.radians(v["rail_elevation"]) if "rail_elevation" in v else rail.elevation
    azimuth = math.radians(v["rail_azimuth"]) if "rail_azimuth" in v else rail.azimuth
    row[L.P_RAIL_EX:L.P_RAIL_EZ + 1] = rail_direction(elevation, azimuth)


def _apply_parachute_drag(row, v, model):
    scale = v.get("parachute_cd_scale", 1.0)
    for k in range(int(row[L.P_N_CHUTES])):
        c = L.P_CHUTE0 + L.CHUTE_STRIDE * k
        row[c] = v.get(f"chute{k}_cda", row[c]) * scale


MOTOR_MASS = Coupling(
    name="motor_mass", apply=_apply_motor_mass, check=_check_mass,
    description="the thrust curve scales by k_I/k_t in magnitude and k_t in time (constant Isp); the propellant "
                "mass follows the impulse and the dry mass is wet − propellant (or the wet mass dry + propellant)")
RAIL_TRAVEL = Coupling(
    name="rail_travel", apply=_apply_rail_travel, check=_check_rail_travel,
    description="the travel before rail exit changes by as much as the rail length")
PITCH_INERTIA = Coupling(
    name="pitch_inertia", apply=_apply_pitch_inertia, check=_check_inertia,
    description="the yaw inertia Izz scales with the pitch inertia Iyy; principal moments stay positive and "
                "obey the triangle inequality")
RAIL_DIRECTION = Coupling(
    name="rail_direction", apply=_apply_rail_direction,
    description="the rail's unit vector from elevation and azimuth (flight.model.rail_direction)")
PARACHUTE_DRAG = Coupling(
    name="parachute_drag", apply=_apply_parachute_drag,
    description="every parachute's drag area is its own (sampled or nominal) value times the Cd scale")

#: Every coupling, in the order :func:`check_row` checks them.
COUPLINGS: tuple[Coupling, ...] = (MOTOR_MASS, RAIL_TRAVEL, PITCH_INERTIA, RAIL_DIRECTION, PARACHUTE_DRAG)


# ----------------------------------------------------------------- the table


def _chute(model: FlightModel, k: int):
    chutes = model.rocket.parachutes
    if k >= len(chutes):
        raise ParameterUnavailable(
            f"chute{k}_cda: the rocket has {len(chutes)} parachute(s) "
            f"(chute0_cda … chute{max(len(chutes) - 1, 0)}_cda)")
    return chutes[k]


def _chute_deployment(model: FlightModel, k: int) -> tuple[float, float, float]:
    chutes = model.rocket.parachutes
    if k >= len(chutes):
        return (0.0, 0.0, 0.0)
    c = chutes[k]
    return (TRIGGER_KINDS.index(c.trigger), c.trigger_value, c.delay)


def _chute_inflation(model: FlightModel, k: int) -> tuple[float, float, float, float]:
    chutes = model.rocket.parachutes
    if k >= len(chutes) or chutes[k].inflation is None:
        return (0.0, 0.0, 1.0, 0.0)
    return chutes[k].inflation.columns()


def _entries() -> list[Parameter]:
    rocket = lambda m: m.rocket  # noqa: E731
    env = lambda m: m.environment  # noqa: E731
    e = [
        # aerodynamics
        Parameter(name="k_ca", columns=("k_ca",), read=lambda m: 1.0, interval=POSITIVE,
                  description="scale factor on the axial-force coefficient C_A (drag)"),
        Parameter(name="k_cn", columns=("k_cn",), read=lambda m: 1.0, interval=POSITIVE,
                  description="scale factor on the normal-force coefficients C_N (body and fins)"),
        Parameter(name="k_cm", columns=("k_cm",), read=lambda m: 1.0, interval=POSITIVE,
                  description="scale factor on the aerodynamic moment coefficients C_m"),
        # mass model, eqs. (17)–(18)
        Parameter(name="wet_mass", columns=("m_wet",), read=lambda m: rocket(m).mass.wet_mass,
                  path=("mass", "wet", "mass"), coupling=MOTOR_MASS, unit="kg", interval=POSITIVE,
                  description="mass at ignition; the dry mass follows (wet − propellant)"),
        Parameter(name="dry_mass", columns=("m_dry",), read=lambda m: rocket(m).mass.dry_mass,
                  path=("mass", "dry", "mass"), coupling=MOTOR_MASS, unit="kg", interval=POSITIVE,
                  description="mass at burnout; the wet mass follows (dry + propellant)"),
        Parameter(name="wet_cg", columns=("xcg_wet",), read=lambda m: rocket(m).mass.wet_cg,
                  path=("mass", "wet", "cg"), sources=(("mass", "wet", "cg"), ("motor", "propellant_station")),
                  unit="m", interval=NONNEGATIVE, description="CG station at ignition, from the nose tip"),
        Parameter(name="dry_cg", columns=("xcg_dry",), read=lambda m: rocket(m).mass.dry_cg,
                  path=("mass", "dry", "cg"), unit="m", interval=NONNEGATIVE,
                  description="CG station at burnout, from the nose tip"),
    ]
    for tag, when in (("wet", "ignition"), ("dry", "burnout")):
        tensor = (lambda t: lambda m: getattr(rocket(m).mass, f"{t}_inertia"))(tag)
        e += [
            Parameter(name=f"{tag}_roll_inertia", columns=(f"Ixx_{tag}",), read=(lambda f: lambda m: f(m)[0, 0])(tensor),
                      unit="kg m^2", interval=POSITIVE,
                      description=f"roll (longitudinal-axis) inertia Ixx at {when}"),
            Parameter(name=f"{tag}_pitch_inertia", columns=(f"Iyy_{tag}", f"Izz_{tag}"),
                      read=(lambda f: lambda m: f(m)[1, 1])(tensor),
                      pack=(lambda f: lambda m: (f(m)[1, 1], f(m)[2, 2]))(tensor), coupling=PITCH_INERTIA,
                      unit="kg m^2", interval=POSITIVE,
                      description=f"pitch/yaw inertia Iyy at {when} (Izz scaled alike)"),
            Parameter(name=f"{tag}_inertia_products", kind="fixed", columns=(f"Ixy_{tag}", f"Ixz_{tag}", f"Iyz_{tag}"),
                      pack=(lambda f: lambda m: (f(m)[0, 1], f(m)[0, 2], f(m)[1, 2]))(tensor),
                      path=("mass", tag, "inertia"), unit="kg m^2",
                      description=f"products of inertia at {when} (the inertia tensor's other entries)"),
        ]
    e += [
        # motor, eq. (1)
        Parameter(name="total_impulse", columns=("impulse", "thrust_scale"),
                  read=lambda m: rocket(m).motor.total_impulse, pack=lambda m: (rocket(m).motor.total_impulse, 1.0),
                  path=("motor", "total_impulse"), sources=(), coupling=MOTOR_MASS, unit="N s", interval=POSITIVE,
                  description="motor total impulse; thrust scales, Isp and burn rate kept, propellant mass follows"),
        Parameter(name="burn_time", columns=("burn_time", "time_scale"), read=lambda m: rocket(m).motor.burn_time,
                  pack=lambda m: (rocket(m).motor.burn_time, 1.0), path=("motor", "burn_time"), sources=(),
                  coupling=MOTOR_MASS, unit="s", interval=POSITIVE,
                  description="motor burn time; the curve stretches in time at constant impulse"),
        Parameter(name="ignition_time", columns=("t_ignition",), read=lambda m: rocket(m).ignition_time,
                  path=("motor", "ignition_time"), unit="s", interval=NONNEGATIVE,
                  description="ignition time after the start of the simulation"),
        # geometry: rebuilt from the edited file
        Parameter(name="nose_length", kind="file", read=lambda m: rocket(m).geometry.nose.length,
                  path=("body", "nose", "length"), unit="m", interval=POSITIVE,
                  description="nose cone length (rebuilds the aerodynamic tables)"),
        Parameter(name="body_length", kind="file", read=lambda m: rocket(m).geometry.body_length,
                  path=("body", "tube_length"), unit="m", interval=POSITIVE,
                  description="body tube length behind the nose (rebuilds the aerodynamic tables)"),
        Parameter(name="diameter", kind="file", read=lambda m: rocket(m).geometry.diameter,
                  path=("body", "diameter"), unit="m", interval=POSITIVE,
                  description="body diameter, also the reference diameter (rebuilds the aerodynamic tables)"),
        Parameter(name="reference_area", kind="fixed", columns=("ref_area", "ref_length"),
                  pack=lambda m: (rocket(m).aero.reference_area, rocket(m).aero.reference_length), unit="m^2, m",
                  description="reference area and length of the aerodynamic coefficients"),
        # recovery
        Parameter(name="parachute_cd_scale", read=lambda m: 1.0, coupling=PARACHUTE_DRAG, interval=POSITIVE,
                  description="scale factor on the drag coefficient of every parachute"),
        Parameter(name="n_chutes", kind="fixed", columns=("n_chutes",), pack=lambda m: (len(rocket(m).parachutes),),
                  sources=(("parachutes",),), description="number of parachutes in the sequence"),
        # launch rail
        Parameter(name="rail_length", columns=("rail_length",), read=lambda m: _rail_length(env(m).rail),
                  pack=lambda m: (env(m).rail.travel,), path=("environment", "rail", "length"),
                  sources=(("environment", "rail", "length"), ("environment", "rail", "button_station"),
                           ("motor", "nozzle_station")),
                  coupling=RAIL_TRAVEL, unit="m", interval=POSITIVE,
                  description="rail length (the travel before rail exit changes by the same amount)"),
        Parameter(name="rail_elevation", columns=("rail_ex", "rail_ey", "rail_ez"),
                  read=lambda m: math.degrees(env(m).rail.elevation), pack=lambda m: tuple(env(m).rail.direction),
                  path=("environment", "rail", "elevation_deg"), coupling=RAIL_DIRECTION, unit="deg",
                  interval=Interval(0.0, 90.0, lower_open=True), description="rail angle above the horizon"),
        Parameter(name="rail_azimuth", read=lambda m: math.degrees(env(m).rail.azimuth),
                  path=("environment", "rail", "azimuth_deg"), coupling=RAIL_DIRECTION, unit="deg",
                  description="rail heading, clockwise from North"),
        # environment
        Parameter(name="site_elevation", kind="fixed", columns=("z_ground",), pack=lambda m: (env(m).site.elevation,),
                  path=("environment", "site", "elevation"), sources=(), unit="m",
                  description="height of the launch point above sea level (the atmosphere table starts there)"),
        Parameter(name="gravity_height", kind="fixed", columns=("gravity_k1", "gravity_k2"),
                  pack=lambda m: (env(m).gravity_k1, env(m).gravity_k2), sources=(),
                  description="free-air coefficients k1 (1/m), k2 (1/m²) of g(z) = g0 (1 − k1 z + k2 z²); "
                              "zeros: constant gravity"),
        Parameter(name="earth_rate", kind="fixed", columns=("earth_rate_e", "earth_rate_n", "earth_rate_u"),
                  pack=lambda m: env(m).earth_rate, sources=(),
                  description="Earth's rotation rate in the launch-site ENU frame, rad/s; zeros: no rotation"),
        Parameter(name="gravity", columns=("gravity",), read=lambda m: env(m).gravity,
                  path=("environment", "gravity"), unit="m/s^2", interval=POSITIVE,
                  description="gravitational acceleration (constant, section IV.A)"),
        Parameter(name="wind_speed", columns=("wind_u0",), read=lambda m: env(m).wind.speed,
                  path=("environment", "wind", "speed"), unit="m/s", interval=NONNEGATIVE,
                  description="reference wind speed U0 at the reference height, eq. (8)"),
        Parameter(name="wind_reference_height", kind="fixed", columns=("wind_zref",),
                  pack=lambda m: (env(m).wind.reference_height,), path=("environment", "wind", "reference_height"),
                  sources=(), unit="m", description="reference height z_ref of eq. (8) (shapes the turbulence too)"),
        Parameter(name="wind_shear_exponent", kind="fixed", columns=("wind_alpha",),
                  pack=lambda m: (env(m).wind.shear_exponent,), path=("environment", "wind", "shear_exponent"),
                  sources=(), description="power-law exponent α of eq. (8) (shapes the turbulence too)"),
        Parameter(name="wind_direction", columns=("wind_theta0",), read=lambda m: math.degrees(env(m).wind.direction),
                  pack=lambda m: (env(m).wind.direction,), to_column=math.radians,
                  path=("environment", "wind", "direction_deg"), unit="deg",
                  description="base wind direction θ0 of eq. (10) (toward, counter-clockwise from East)"),
        Parameter(name="wind_veer", kind="fixed", columns=("wind_veer", "wind_veer_limit"),
                  pack=lambda m: (env(m).wind.veer, env(m).wind.veer_limit),
                  sources=(("environment", "wind", "veer_deg"), ("environment", "wind", "veer_limit_deg")),
                  unit="rad", description="veer coefficient k of eq. (9) and its limit"),
        Parameter(name="turbulence_vertical_scale", kind="fixed", columns=("turb_kw",),
                  pack=lambda m: (env(m).wind.vertical_scale,), sources=(),
                  description="attenuation k_w of the vertical turbulence, eq. (13)"),
        Parameter(name="turbulence_intensity", columns=("turb_intensity",),
                  read=lambda m: env(m).wind.turbulence_intensity,
                  path=("environment", "wind", "turbulence", "intensity"), interval=NONNEGATIVE,
                  description="turbulence intensity I0 of eq. (12)"),
        # integration
        Parameter(name="dt", kind="fixed", columns=("dt",), pack=lambda m: (m.settings.dt,),
                  path=("simulation", "dt"), unit="s", description="RK4 step before descent"),
        Parameter(name="dt_descent", kind="fixed", columns=("dt_descent",), pack=lambda m: (m.settings.dt_descent,),
                  path=("simulation", "dt_descent"), unit="s", description="RK4 step under parachute"),
        Parameter(name="max_time", kind="fixed", columns=("t_max",), pack=lambda m: (m.settings.max_time,),
                  path=("simulation", "max_time"), unit="s", description="time limit of the flight"),
        Parameter(name="stop_at_apogee", kind="fixed", columns=("stop_at_apogee",),
                  pack=lambda m: (1.0 if m.settings.stop_at_apogee else 0.0,), path=("simulation", "stop"),
                  description="1 to end the flight at apogee, 0 at landing"),
        Parameter(name="altimeter", kind="fixed",
                  columns=("altimeter_rate", "altimeter_noise", "altimeter_lag", "altimeter_seed", "altimeter_margin"),
                  pack=lambda m: ((0.0, 0.0, 0.0, 0.0, 0.0) if m.rocket.altimeter is None
                                  else m.rocket.altimeter.columns()),
                  sources=(("altimeter",),), unit="Hz, Pa, s, -, m",
                  description="rate, pressure noise, lag, seed and apogee margin of the altimeter the parachute "
                              "triggers fire on (rate 0: the true state)"),
    ]
    for k in range(L.MAX_CHUTES):
        e += [
            Parameter(name=f"chute{k}_cda", columns=(f"chute{k}_cda",),
                      read=(lambda k: lambda m: _chute(m, k).cd_area)(k),
                      pack=(lambda k: lambda m: (_chute(m, k).cd_area if k < len(m.rocket.parachutes) else 0.0,))(k),
                      path=("parachutes", k, "cd_area"), coupling=PARACHUTE_DRAG, unit="m^2", interval=POSITIVE,
                      description=f"drag area Cd·A of parachute {k} (0: first to open); at a fixed canopy area "
                                  "this is its Cd"),
            Parameter(name=f"chute{k}_deployment", kind="fixed",
                      columns=(f"chute{k}_trigger", f"chute{k}_value", f"chute{k}_delay"),
                      pack=(lambda k: lambda m: _chute_deployment(m, k))(k), sources=(),
                      description=f"trigger kind, trigger value and opening delay of parachute {k}"),
            Parameter(name=f"chute{k}_inflation", kind="fixed",
                      columns=(f"chute{k}_fill_time", f"chute{k}_fill_distance", f"chute{k}_fill_exponent",
                               f"chute{k}_added_volume"),
                      pack=(lambda k: lambda m: _chute_inflation(m, k))(k), sources=(),
                      description=f"filling time (s), filling distance (m), growth exponent and added-air volume "
                                  f"(m³) of parachute {k}; zeros: an instant opening"),
        ]
    return e


def _rail_length(rail: Rail) -> float:
    return rail.travel if rail.length is None else rail.length


#: The table: short name → entry, in documentation order. Every column of the row has exactly one owner.
PARAMETERS: dict[str, Parameter] = {p.name: p for p in _entries()}


# ----------------------------------------------------------------- what the table drives


def dispersible() -> list[Parameter]:
    """The entries a dispersion file may name (kinds 'row' and 'file'), in table order."""
    return [p for p in PARAMETERS.values() if p.kind != "fixed"]


def by_path(path: tuple) -> Parameter | None:
    """The dispersible entry whose rocket-file field is ``path`` (None if there is none)."""
    for p in PARAMETERS.values():
        if p.kind != "fixed" and p.path == tuple(path):
            return p
    return None


def row_only_paths() -> tuple[tuple, ...]:
    """Rocket-file fields that reach only the parameter row, never the shared tables.

    Two rocket files that differ only in these fields fly with the same aerodynamic, thrust, atmosphere
    and turbulence tables.
    """
    out: list[tuple] = []
    for p in PARAMETERS.values():
        out += [s for s in p.row_only_sources if s not in out]
    return tuple(out)


def pack_params(model: FlightModel) -> np.ndarray:
    """One ``params`` row (layout :data:`gncsim.dynamics.layout.PARAM_NAMES`) for ``model``.

    Parameters
    ----------
    model : FlightModel
        The built flight.

    Returns
    -------
    ndarray (N_PARAMS,)
        Every column written by the entry of :data:`PARAMETERS` that owns it.
    """
    p = np.zeros(L.N_PARAMS)
    for entry in PARAMETERS.values():
        if entry.columns:
            values = entry.values(model)
            for col, value in zip(entry.columns, values, strict=True):
                p[_IX(col)] = value
    return p


def apply_values(row: np.ndarray, values: dict[str, float], model: FlightModel) -> str:
    """Write sampled values of row parameters into ``row`` in place, with the section VII couplings.

    Parameters
    ----------
    row : ndarray (N_PARAMS,)
        The sample's nominal row, ``pack_params(model)``; edited in place.
    values : dict
        Short name → sampled value, for entries of kind 'row' only.
    model : FlightModel
        The model ``row`` was packed from (for nominal values the row does not hold).

    Returns
    -------
    str
        '' if the row is physically consistent, otherwise why not (:func:`check_row`).

    Raises
    ------
    KeyError
        For a name that is not a row entry of :data:`PARAMETERS`.
    """
    grouped: dict[str, tuple[Coupling, dict]] = {}
    for name, value in values.items():
        entry = PARAMETERS[name]
        if entry.kind != "row":
            raise KeyError(f"{name} is not a row parameter")
        if entry.coupling is None:
            row[_IX(entry.columns[0])] = value if entry.to_column is None else entry.to_column(value)
        else:
            grouped.setdefault(entry.coupling.name, (entry.coupling, {}))[1][name] = value
    for coupling, members in grouped.values():
        coupling.apply(row, members, model)
    return check_row(row)


def check_row(row: np.ndarray) -> str:
    """Why a packed row is physically impossible ('' if it is not): the checks of :data:`COUPLINGS`, in order."""
    for coupling in COUPLINGS:
        if coupling.check is not None:
            problem = coupling.check(row)
            if problem:
                return problem
    return ""


def row_mass_model(row: np.ndarray) -> MassModel:
    """The mass model (eqs. (17)–(18)) a packed row stands for."""

    def tensor(tag):
        ixx, iyy, izz = (row[_IX(f"I{a}_{tag}")] for a in ("xx", "yy", "zz"))
        ixy, ixz, iyz = (row[_IX(f"I{a}_{tag}")] for a in ("xy", "xz", "yz"))
        return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])

    return MassModel(row[L.P_M_WET], row[L.P_M_DRY], row[L.P_XCG_WET], row[L.P_XCG_DRY], tensor("wet"), tensor("dry"))


def row_rail(row: np.ndarray) -> Rail:
    """The rail (travel, elevation, azimuth) a packed row stands for."""
    elevation, azimuth = rail_angles(row[L.P_RAIL_EX:L.P_RAIL_EZ + 1])
    return Rail(row[L.P_RAIL_LENGTH], elevation, azimuth)


def parameter_table() -> list[dict]:
    """The dispersible entries as rows (name, unit, kind, path, valid values, description), for documentation."""
    return [{"name": p.name, "unit": p.unit, "kind": p.kind, "path": format_path(p.path) if p.path else "",
             "valid": p.interval.describe(), "description": p.description} for p in dispersible()]


def parameter_table_markdown() -> str:
    """:func:`parameter_table` as the Markdown table of ``docs/montecarlo.md``."""
    lines = ["| name | unit | kind | rocket-file path | valid values | what it is |", "|---|---|---|---|---|---|"]
    for r in parameter_table():
        path = f"`{r['path']}`" if r["path"] else ""
        lines.append(f"| `{r['name']}` | {r['unit']} | {r['kind']} | {path} | {r['valid']} | {r['description']} |")
    return "\n".join(lines)
