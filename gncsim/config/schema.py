"""The rocket file: a strict pydantic v2 schema.

Units are SI (metres, kilograms, seconds, newtons); angles are in degrees
and their field names end in ``_deg``. Stations are metres from the nose tip,
positive aft. File paths are relative to the rocket file. Unknown keys are
errors. ``gncsim schema`` prints the JSON Schema of :class:`RocketFile` so
that editors can autocomplete rocket files.
"""

from __future__ import annotations

import datetime as _dt
from typing import Annotated, Literal, Union

import math

from pydantic import Discriminator, Field, Tag, field_validator, model_validator
from pydantic.json_schema import SkipJsonSchema
from pydantic_core import PydanticCustomError

from .strict import Integer, StrictModel

from .control import CONTROL_TAGS, ActuatorConfig, ControllerConfig
from .design import DesignConfig
from .dispersions import DispersionsConfig
from .sensors import NavigationConfig, SensorsConfig

__all__ = [
    "RocketFile", "BodyConfig", "NoseConfig", "TailConfig", "FinSetConfig", "MassState", "MassConfig",
    "MotorConfig", "ParachuteConfig", "InflationConfig", "AltimeterConfig", "GravityConfig", "AltitudeTrigger", "AfterTrigger", "SiteConfig", "RailConfig",
    "WindConfig", "TurbulenceConfig", "AtmosphereConfig", "EnvironmentConfig", "DragCurveConfig",
    "AeroConfig", "DatcomGridConfig", "SimulationConfig", "UNION_TAGS", "MAX_FLIGHT_STEPS",
]

#: A registered component name or a user component's Python path ``package.module:Name`` (see gncsim.registry).
PythonPath = Annotated[str, Field(pattern=r"^[A-Za-z_]\w*(\.[A-Za-z_]\w*)*:[A-Za-z_]\w*(\.[A-Za-z_]\w*)*$|^[A-Za-z_]\w*$")]
# Every number is finite (the models refuse nan and inf) and inside a physical range that
# `gncsim schema` shows as minimum/maximum; integers are accepted where a number is expected,
# but not booleans or quoted text.
Length = Annotated[float, Field(gt=0, le=100)]
"""A length along the rocket, m."""
Station = Annotated[float, Field(ge=0, le=100)]
"""A station, m from the nose tip."""
Angle = Annotated[float, Field(ge=-360, le=360)]
"""An angle, degrees."""
MAX_FLIGHT_STEPS = 1_000_000
"""Most RK4 steps a flight may take: ``max_time / dt`` must not exceed it."""


# the ±1e6 bound of an inertia value is checked by MassState._shape and documented here; it is not a
# constraint of the type, because the uncertainty code reads a principal inertia's range as (0, inf)
_InertiaValue = Annotated[float, Field(json_schema_extra={"minimum": -1e6, "maximum": 1e6})]




_Strict = StrictModel


# ======================================================================== body
class NoseConfig(_Strict):
    """Nose cone."""

    shape: Literal["conical", "ogive", "tangent_ogive", "von_karman", "haack", "parabolic", "power", "elliptical"] = Field(
        description="Nose profile. 'ogive' is the tangent ogive.")
    length: Annotated[float, Field(gt=0, le=50)] = Field(description="Nose length from tip to shoulder, m.")
    shape_parameter: Annotated[float, Field(ge=0, le=1)] = Field(
        0.0, description="Haack C, power-series exponent n or parabolic K; ignored by the other shapes.")


class TailConfig(_Strict):
    """Conical boat tail (or flare) at the aft end of the body tube."""

    length: Annotated[float, Field(gt=0, le=50)] = Field(description="Axial length, m.")
    aft_diameter: Annotated[float, Field(gt=0, le=10)] = Field(description="Diameter at the aft end, m.")


class BodyConfig(_Strict):
    """Axisymmetric body: nose, tube and optional boat tail."""

    diameter: Annotated[float, Field(gt=0, le=5)] = Field(description="Body tube outer diameter (the reference diameter), m.")
    nose: NoseConfig
    tube_length: Length = Field(description="Length of the cylindrical tube behind the nose, m.")
    tail: TailConfig | None = Field(None, description="Optional boat tail behind the tube.")
    surface_roughness: Annotated[float, Field(ge=0, le=0.01)] = Field(60e-6, description="Equivalent sand roughness of the skin, m.")


class FinSetConfig(_Strict):
    """A set of identical trapezoidal fins spaced evenly around the body."""

    name: str = "fins"
    count: Annotated[Integer, Field(ge=1, le=8)] = Field(description="Number of fins.")
    root_chord: Annotated[float, Field(gt=0, le=10)] = Field(description="Exposed root chord, m.")
    tip_chord: Annotated[float, Field(ge=0, le=10)] = Field(description="Tip chord, m.")
    span: Annotated[float, Field(gt=0, le=10)] = Field(description="Exposed span (root to tip), m.")
    sweep_length: Annotated[float, Field(ge=0, le=10)] | None = Field(
        None, description="Axial distance from root to tip leading edge, m. Default: root minus tip chord.")
    sweep_deg: Annotated[float, Field(ge=0, lt=89)] | None = Field(
        None, description="Leading-edge sweep angle; give this or sweep_length, not both.")
    thickness: Annotated[float, Field(gt=0, le=1)] = Field(0.003, description="Fin thickness, m.")
    profile: Literal["square", "rounded", "airfoil"] = Field(
        "rounded", description="Fin cross-section, for the pressure drag of the leading and trailing edges.")
    station: Station = Field(description="Station of the root leading edge, m from the nose tip.")
    theta_deg: Angle = Field(0.0, description="Angular position θ of the first fin about body x, from body +y toward +z.")
    cant_deg: Annotated[float, Field(ge=-15, le=15)] = Field(
        0.0, description="Cant angle: a fixed deflection δ of every fin; positive spins the rocket about +x.")


# ======================================================================== mass
class MassState(_Strict):
    """Mass properties at one instant (wet: at ignition; dry: at burnout)."""

    mass: Annotated[float, Field(gt=0, le=100_000)] = Field(description="Mass, kg.")
    cg: Station | None = Field(None, description="CG station, m from the nose tip. Wet CG may be omitted when "
                                               "motor.propellant_station is given.")
    inertia: list[_InertiaValue] | list[list[_InertiaValue]] = Field(
        description="Inertia about the CG in body axes, kg·m²: principal [Ixx (roll), Iyy, Izz] or the full "
                    "symmetric 3×3 tensor; each value finite, within ±1e6.")

    @field_validator("inertia", mode="before")
    @classmethod
    def _shape(cls, v):
        def number(x, where):
            if isinstance(x, bool) or not isinstance(x, (int, float)):
                raise ValueError(f"inertia{where} must be a number, got {type(x).__name__}")
            if not math.isfinite(x):
                raise ValueError(f"inertia{where} must be a finite number, got {x}")
            if abs(x) > 1e6:
                raise ValueError(f"inertia{where} is {x:g} kg·m²; the limit is ±1e6")

        if not isinstance(v, list):
            raise ValueError("inertia must be a list: [Ixx, Iyy, Izz] or a 3×3 tensor")
        if v and all(isinstance(r, list) for r in v):
            if len(v) != 3 or any(len(r) != 3 for r in v):
                raise ValueError(f"a full inertia tensor must be 3×3, got {len(v)} rows of "
                                 f"{'/'.join(str(len(r)) for r in v)} values")
            for i, row in enumerate(v):
                for j, x in enumerate(row):
                    number(x, f"[{i}][{j}]")
            for i, j in ((0, 1), (0, 2), (1, 2)):
                if abs(v[i][j] - v[j][i]) > 1e-9 * max(1.0, abs(v[i][j]), abs(v[j][i])):
                    raise ValueError(f"the inertia tensor must be symmetric: [{i}][{j}] is {v[i][j]:g} "
                                     f"but [{j}][{i}] is {v[j][i]:g}")
        else:
            if len(v) != 3 or any(isinstance(x, list) for x in v):
                raise ValueError(f"principal inertia must be three numbers [Ixx, Iyy, Izz], got {len(v)} values")
            for i, x in enumerate(v):
                number(x, f"[{i}]")
        return v


class MassConfig(_Strict):
    """Wet and dry mass properties; eqs. (17)–(18) interpolate between them with mass."""

    wet: MassState
    dry: MassState


# ======================================================================== motor
class MotorConfig(_Strict):
    """Solid motor."""

    file: str = Field(description="Thrust curve: RASP .eng or a time,thrust CSV (path relative to this file).")
    total_impulse: Annotated[float, Field(gt=0, le=1e8)] | None = Field(None, description="If given, the curve is scaled in magnitude to this impulse, N·s.")
    burn_time: Annotated[float, Field(gt=0, le=600)] | None = Field(None, description="If given, the curve is stretched in time to this burn time, s "
                                                         "(specific impulse kept, paper section VII).")
    clip_time: Annotated[float, Field(gt=0, le=600)] | None = Field(None, description="If given, the curve is cut at this time, s.")
    ignition_time: Annotated[float, Field(ge=0, le=600)] = Field(0.0, description="Time of ignition after the simulation starts, s.")
    propellant_mass: Annotated[float, Field(gt=0, le=100_000)] | None = Field(None, description="Propellant mass, kg; must equal wet minus dry mass.")
    propellant_station: Station | None = Field(None, description="Propellant CG station, m from the nose tip.")
    nozzle_station: Station | None = Field(None, description="Nozzle exit station, m. Default: the aft end of the body.")
    nozzle_diameter: Annotated[float, Field(gt=0, le=10)] | None = Field(
        None, description="Nozzle exit diameter, m: the part of the base the exhaust fills while the motor burns, "
                          "which carries no base drag (the estimator's power-on drag). At most the body's aft "
                          "diameter. Default: half the aft diameter.")


# ======================================================================== parachutes
class AltitudeTrigger(_Strict):
    """Deploy on descent when the height above the launch site falls below ``altitude``."""

    altitude: Annotated[float, Field(gt=0, le=100_000)] = Field(description="Height above ground level, m (above 0: "
                                                                                "the ground is at 0).")


class AfterTrigger(_Strict):
    """Deploy a fixed time after the previous event (apogee for the first parachute)."""

    after: Annotated[float, Field(ge=0, le=3600)] = Field(description="Seconds after the previous parachute opened (or after apogee).")


UNION_TAGS = ("apogee-trigger", "altitude-trigger", "after-trigger", "gravity-value", "gravity-model") + CONTROL_TAGS
"""Names of the members of the trigger union (not field names; left out of error paths)."""


def _trigger_kind(v) -> str | None:
    """Which kind of trigger ``v`` is, from its form: a text or the one key of its mapping."""
    if isinstance(v, str):
        return "apogee-trigger" if v == "apogee" else None
    if isinstance(v, dict):
        if "altitude" in v:
            return "altitude-trigger"
        if "after" in v:
            return "after-trigger"
    if isinstance(v, (AltitudeTrigger, AfterTrigger)):
        return "altitude-trigger" if isinstance(v, AltitudeTrigger) else "after-trigger"
    return None


class InflationConfig(_Strict):
    """Canopy inflation: the drag area grows over a filling time (or distance) and the canopy takes in air."""

    time: Annotated[float, Field(gt=0, le=60)] | None = Field(
        None, description="Filling time t_f from the start of the opening to the full drag area, s.")
    distance: Annotated[float, Field(gt=0, le=1000)] | None = Field(
        None, description="Filling distance, m: t_f is this over the airspeed at the opening (Knacke's canopy fill "
                          "constant times the nominal diameter, about 8 D0 for a solid flat circular canopy).")
    exponent: Annotated[float, Field(ge=1, le=12)] = Field(
        1.0, description="Growth law of the drag area, C_D S(t) = C_D S (t / t_f)^exponent (1: linear).")
    added_mass_coefficient: Annotated[float, Field(ge=0, le=5)] = Field(
        1.0, description="k_a of the added air mass m_a = k_a ρ (4/3) π R³ of the open canopy (0: none).")
    radius: Annotated[float, Field(gt=0, le=50)] | None = Field(
        None, description="Inflated canopy radius R, m. Default √(C_D S / (1.4 π)), a hemispherical canopy's C_D of 1.4.")


class ParachuteConfig(_Strict):
    """One parachute of the ordered deployment sequence."""

    name: str
    cd_area: Annotated[float, Field(gt=0, le=2000)] | None = Field(None, description="Drag area Cd·A, m². Give this, or cd and diameter.")
    cd: Annotated[float, Field(gt=0, le=5)] | None = Field(None, description="Drag coefficient on the canopy area π d²/4.")
    diameter: Annotated[float, Field(gt=0, le=100)] | None = Field(None, description="Canopy diameter, m.")
    mass: Annotated[float, Field(ge=0, le=10_000)] = Field(0.0, description="Canopy mass, kg (part of the dry mass; checked against it).")
    trigger: Annotated[Union[Annotated[Literal["apogee"], Tag("apogee-trigger")],
                             Annotated[AltitudeTrigger, Tag("altitude-trigger")],
                             Annotated[AfterTrigger, Tag("after-trigger")]],
                       Discriminator(_trigger_kind, custom_error_type="trigger",
                                     custom_error_message="trigger must be 'apogee', {altitude: m} or {after: s}")] = Field(
        description="'apogee', {altitude: m AGL on descent} or {after: s after the previous event}.")
    delay: Annotated[float, Field(ge=0, le=60)] = Field(0.0, description="Time from trigger to a fully open canopy, s "
                                                                         "(with inflation: to the start of the opening).")
    inflation: InflationConfig | None = Field(
        None, description="Canopy inflation and added mass; absent: the drag area steps to its full value at the opening.")


class AltimeterConfig(_Strict):
    """The recovery altimeter whose altitude fires the apogee and altitude triggers (docs/aero.md, Recovery)."""

    rate_hz: Annotated[float, Field(gt=0, le=1000)] = Field(20.0, description="Sampling rate, Hz.")
    noise_pa: Annotated[float, Field(ge=0, le=1000)] = Field(0.0, description="Standard deviation of the white "
                                                                              "pressure noise, Pa.")
    lag_s: Annotated[float, Field(ge=0, le=10)] = Field(0.0, description="Time constant of the first-order lag "
                                                                         "on the pressure, s (0: none).")
    apogee_margin_m: Annotated[float, Field(ge=0, le=100)] = Field(
        1.0, description="Apogee is declared when the altimeter's altitude falls this far below its running maximum, m.")
    seed: Annotated[Integer, Field(ge=0, le=2**32 - 1)] = Field(0, description="Seed of the pressure noise.")


# ======================================================================== environment
class SiteConfig(_Strict):
    """Launch site."""

    latitude: Annotated[float, Field(ge=-90, le=90)] = 0.0
    longitude: Annotated[float, Field(ge=-180, le=360)] = 0.0
    elevation: Annotated[float, Field(ge=-500, le=9000)] = Field(0.0, description="Height of the launch point above sea level, m.")
    date: _dt.datetime | None = Field(None, description="Launch date and time (UTC), ISO 8601.")

    @field_validator("date", mode="before")
    @classmethod
    def _date_and_time(cls, v):
        if isinstance(v, _dt.date) and not isinstance(v, _dt.datetime):
            raise ValueError(f"give the date and the UTC time, e.g. {v.isoformat()}T12:00:00Z")
        return v


class RailConfig(_Strict):
    """Launch rail."""

    length: Annotated[float, Field(gt=0, le=100)] = Field(description="Rail length, m.")
    elevation_deg: Annotated[float, Field(gt=0, le=90)] = Field(90.0, description="Rail angle above the horizon.")
    azimuth_deg: Annotated[float, Field(ge=0, lt=360)] = Field(0.0, description="Rail heading, clockwise from North.")
    button_station: Station | None = Field(
        None, description="Station of the upper rail button, m. If given, the travel before rail exit is "
                          "length − (nozzle_station − button_station), as the rocket leaves the rail when the upper "
                          "button does; otherwise the rocket travels the whole length.")


class TurbulenceConfig(_Strict):
    """AR(1) vertically correlated turbulence, eqs. (11)–(13)."""

    intensity: Annotated[float, Field(ge=0, le=1)] = Field(0.1, description="Turbulence intensity I0 of eq. (12).")
    correlation: Annotated[float, Field(ge=0, lt=1)] = Field(0.9, description="Correlation ρ between samples step apart, eq. (11).")
    vertical_scale: Annotated[float, Field(ge=0, le=1)] = Field(0.5, description="Attenuation k_w of the vertical component, eq. (13).")
    step: Annotated[float, Field(ge=1, le=1000)] = Field(10.0, description="Altitude step between AR(1) samples, m.")
    seed: Annotated[Integer, Field(ge=0, le=2**32 - 1)] | None = Field(None, description="Random seed (default: a fixed seed, so flights repeat).")


class WindConfig(_Strict):
    """Power-law wind with logarithmic veer, eqs. (8)–(10)."""

    speed: Annotated[float, Field(ge=0, le=100)] = Field(0.0, description="Reference wind speed U0 at the reference height, m/s.")
    reference_height: Annotated[float, Field(gt=0, le=1000)] = Field(10.0, description="Reference height z_ref above ground, m.")
    shear_exponent: Annotated[float, Field(ge=0, le=1)] = Field(0.14, description="Power-law exponent α (0.14: open terrain, neutral).")
    direction_deg: Angle = Field(0.0, description="Base direction θ0 of the wind vector as in eq. (10): the direction "
                                                  "the wind blows toward, counter-clockwise from East.")
    veer_deg: Annotated[float, Field(ge=-90, le=90)] = Field(0.0, description="Veer coefficient k of eq. (9), degrees per unit of ln(z/z_ref + 1).")
    veer_limit_deg: Annotated[float, Field(ge=0, le=45)] = Field(45.0, description="Limit on the total veer.")
    turbulence: TurbulenceConfig | None = None


class AtmosphereConfig(_Strict):
    """Air properties (and a wind profile) against altitude."""

    model: Literal["isa", "era5", "sounding"] | PythonPath = Field(
        "isa", description="'isa': International Standard Atmosphere, no wind; 'era5': an ERA5 pressure-level NetCDF "
                           "file (classic or NetCDF-4) at the site and launch time; 'sounding': a CSV sounding; "
                           "or a registered model or Python path 'package.module:function' (gncsim.build.ATMOSPHERE_MODELS).")
    file: str | None = Field(None, description="Weather file for 'era5' or 'sounding' (path relative to this file).")
    horizontal: Literal["bilinear", "nearest"] = Field(
        "bilinear", description="ERA5: interpolate the four grid points around the site, or take the nearest.")


def _gravity_kind(v) -> str | None:
    """Which form ``environment.gravity`` takes: a mapping (the model) or anything else (a number, checked as one)."""
    return "gravity-model" if isinstance(v, (dict, GravityConfig)) else "gravity-value"


class GravityConfig(_Strict):
    """Gravity: a constant, or WGS 84 normal gravity (Somigliana) at the site's latitude with the free-air terms."""

    model: Literal["constant", "wgs84"] = Field(
        "constant", description="'constant': g = value everywhere; 'wgs84': Somigliana's normal gravity at the site "
                                "latitude, falling with height above sea level (free-air, second order).")
    value: Annotated[float, Field(gt=0, le=30)] | None = Field(
        None, description="Gravitational acceleration of the constant model, m/s² (default 9.81).")


class EnvironmentConfig(_Strict):
    """Launch site, rail, atmosphere and wind."""

    site: SiteConfig = SiteConfig()
    rail: RailConfig
    atmosphere: AtmosphereConfig = AtmosphereConfig()
    wind: WindConfig = WindConfig()
    gravity: Annotated[Union[Annotated[Annotated[float, Field(gt=0, le=30)], Tag("gravity-value")],
                             Annotated[GravityConfig, Tag("gravity-model")]],
                       Discriminator(_gravity_kind, custom_error_type="gravity",
                                     custom_error_message="gravity must be a number (m/s²) or {model: constant | wgs84}")] = Field(
        9.81, description="Gravitational acceleration, m/s² (constant, section IV.A), or {model: wgs84} for gravity "
                          "against latitude and height.")
    earth_rotation: bool = Field(
        False, description="Add the Coriolis and centrifugal accelerations of the Earth's rotation at the site's "
                           "latitude to the flat-Earth ENU equations (worth it above about 30 km).")


# ======================================================================== aerodynamics
class DragCurveConfig(_Strict):
    """A user drag curve (Cd vs Mach, as RASAero II and OpenRocket export it); overrides the axial coefficient."""

    power_off: str | None = Field(None, description="CSV mach,cd used after burnout.")
    power_on: str | None = Field(None, description="CSV mach,cd used while the motor burns (default: power_off).")
    constant_cd: Annotated[float, Field(gt=0, le=10)] | None = Field(None, description="A constant Cd instead of files.")


class DatcomGridConfig(_Strict):
    """Flight conditions of the DATCOM run (at most 20 values each; larger grids are split into cases)."""

    mach: list[Annotated[float, Field(gt=0, le=10)]] = Field(default_factory=lambda: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 1.05,
                                                          1.1, 1.2, 1.5, 2.0, 2.5, 3.0],
                                 description="Mach numbers, ascending.")
    altitude: list[Annotated[float, Field(ge=-1000, le=100_000)]] = Field(default_factory=lambda: [0.0, 1000.0, 3000.0],
                                  description="Altitudes above sea level (standard atmosphere), m.")
    alpha_deg: list[Annotated[float, Field(ge=-90, le=90)]] = Field(
        default_factory=lambda: [0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 15.0, 20.0],
        description="Angles of attack, degrees, ascending from 0. Every DATCOM case gets at least four: a "
                    "shorter list is continued with its last step.")
    stmach: Annotated[float, Field(ge=0.6, le=0.99)] = Field(0.95, description="Upper Mach of DATCOM's subsonic methods.")
    tsmach: Annotated[float, Field(ge=1.01, le=1.4)] = Field(1.05, description="Lower Mach of DATCOM's supersonic methods.")


#: Default of a key that must not appear in a rocket file (told apart from an explicit `null`).
_NOT_GIVEN = object()


class AeroConfig(_Strict):
    """Aerodynamic coefficients."""

    source: Literal["estimator", "datcom"] | PythonPath = Field(
        "estimator", description="'estimator': the built-in semi-empirical estimator (no external program); "
                                 "'datcom': USAF Digital DATCOM tables, read from `tables` or made by running DATCOM; "
                                 "or a registered source or Python path 'package.module:function' "
                                 "(gncsim.build.AERO_SOURCES).")
    tables: str | None = Field(None, description="DATCOM: a DATCOM output file (for006/datcom.out) or a gncsim table "
                                                 "file (.json) to read instead of running DATCOM.")
    # Not a setting: a rocket file must never choose a program to run. The key is refused with its line
    # (the DATCOM program comes from `gncsim datcom --exe`, GNCSIM_DATCOM or PATH; docs/datcom.md).
    executable: SkipJsonSchema[None] = Field(_NOT_GIVEN, exclude=True)
    grid: DatcomGridConfig = DatcomGridConfig()
    drag_curve: DragCurveConfig | None = None
    mach_max: Annotated[float, Field(ge=0.5, le=3)] = Field(3.0, description="Highest Mach number of the estimator's tables.")
    fin_body_interference: Literal["slender_body", "barrowman"] = Field(
        "slender_body", description="Estimator: fin-body interference factor. 'slender_body': (1 + tau)^2 of NACA "
                                    "Report 1307, with the fin lift carried onto the body, as DATCOM (default); "
                                    "'barrowman': 1 + tau, as OpenRocket and RocketPy (docs/aero.md).")

    @field_validator("executable", mode="before")
    @classmethod
    def _no_program_from_a_rocket_file(cls, value):
        if value is _NOT_GIVEN:
            return None
        raise PydanticCustomError(
            "program_in_rocket_file",
            "a rocket file cannot name a program to run (it is data that teams share): remove this key. gncsim "
            "takes the DATCOM executable only from `gncsim datcom --exe PATH`, the GNCSIM_DATCOM environment "
            "variable or PATH (docs/datcom.md)")


# ======================================================================== simulation
class SimulationConfig(_Strict):
    """Integration and output settings."""

    dt: Annotated[float, Field(ge=1e-4, le=0.1)] = Field(
        0.01, description=f"RK4 step on the rail and in powered and coasting flight, s; max_time / dt must not exceed "
                          f"{MAX_FLIGHT_STEPS} steps.")
    dt_descent: Annotated[float, Field(ge=1e-4, le=1.0)] = Field(0.05, description="RK4 step under parachute, s.")
    max_time: Annotated[float, Field(gt=0, le=7200)] = Field(1200.0, description="Stop the flight (as failed) if it has not ended by then, s.")
    stop: Literal["landing", "apogee"] = Field("landing", description="End the flight at landing or at apogee.")
    log_interval: Annotated[float, Field(ge=0, le=60)] = Field(0.0, description="Minimum time between log rows, s (0: every step; events always).")

    @model_validator(mode="after")
    def _bounded_steps(self):
        steps = self.max_time / self.dt
        if steps > MAX_FLIGHT_STEPS:
            raise ValueError(f"max_time / dt is {steps:.3g} steps; the limit is {MAX_FLIGHT_STEPS}: "
                             f"increase dt or reduce max_time")
        return self


# ======================================================================== the file
class RocketFile(_Strict):
    """A gncsim rocket file (``gncsim schema`` prints its JSON Schema).

    Attributes
    ----------
    name : str
        The rocket's name.
    body, fins, mass, motor, parachutes, environment, aero, simulation
        The sections; each field's description, unit and range are in the JSON Schema."""

    name: str = Field(description="Rocket name.")
    description: str = ""
    body: BodyConfig
    fins: list[FinSetConfig] = Field(default_factory=list)
    mass: MassConfig
    motor: MotorConfig
    parachutes: list[ParachuteConfig] = Field(default_factory=list, max_length=4)
    altimeter: AltimeterConfig | None = Field(
        None, description="The altimeter the apogee and altitude triggers fire on (absent: the true state).")
    environment: EnvironmentConfig
    aero: AeroConfig = AeroConfig()
    simulation: SimulationConfig = SimulationConfig()
    sensors: SensorsConfig | None = Field(None, description="Sensors of the flight software (IMU, barometer, GPS, "
                                                           "magnetometer, a team's own).")
    navigation: NavigationConfig | None = Field(None, description="Navigation: 'truth' or a team's own filter.")
    dispersions: DispersionsConfig | None = Field(
        None, description="Uncertain parameters for `gncsim montecarlo` (docs/montecarlo.md).")
    actuators: list[ActuatorConfig] = Field(default_factory=list, max_length=8,
                                            description="Actuated fins, TVC, reaction wheels, RCS (each at its own rate).")
    controller: ControllerConfig | None = Field(None, description="The controller: pid, lqr, lti, scheduled or python.")
    design: DesignConfig | None = Field(None, description="Trajectory design and gain scheduling (gncsim design).")
