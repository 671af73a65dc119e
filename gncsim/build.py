"""Builder: a validated rocket file → the simulation components.

This is the only module that knows the rocket file. It turns a
:class:`~gncsim.config.loader.LoadedRocket` into a
:class:`~gncsim.flight.model.FlightModel` (Rocket with Body and Fins, mass
model, motor, Parachutes; Environment; settings) made of plain parameter
objects, and from there into a :class:`~gncsim.flight.plant.Plant`.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np

from .aero.drag_curve import DragCurve, constant_drag_curve, load_drag_curve
from .aero.tables import AeroTables
from .config.loader import LoadedRocket, inertia_tensor, load_rocket_file
from .config.schema import AfterTrigger, AltitudeTrigger, RocketFile
from .environment.atmosphere import AtmosphereProfile, isa_profile
from .environment.gravity import GravityModel, earth_rate_enu, wgs84_gravity
from .environment.wind import WindModel
from .errors import GncsimInputError
from .registry import Registry, RegistryError
from .flight.model import Environment, FlightModel, Rail, Rocket, SimulationSettings, Site
from .flight.plant import Plant
from .vehicle.geometry import FinSet, Nose, RocketGeometry, Transition
from .vehicle.mass import MassModel
from .vehicle.motor import ThrustCurve, load_thrust_curve
from .vehicle.parachute import Altimeter, Inflation, Parachute

__all__ = ["AERO_SOURCES", "ATMOSPHERE_MODELS", "build_geometry", "build_aero", "datcom_grid", "build_motor",
           "build_mass", "build_parachutes", "build_gravity", "datcom_tables", "locate_error", "build_environment", "build_model",
           "build_plant", "load_model", "estimator_source", "datcom_source", "isa_model", "era5_model",
           "sounding_model", "build_sensing", "build_control", "build_flight_software", "load_flight"]


def build_geometry(cfg: RocketFile) -> RocketGeometry:
    """The outer mould line from the ``body`` and ``fins`` sections."""
    b = cfg.body
    r = 0.5 * b.diameter
    nose = Nose(b.nose.shape, b.nose.length, r, b.nose.shape_parameter)
    transitions = ()
    if b.tail is not None:
        transitions = (Transition(b.nose.length + b.tube_length, b.tail.length, r, 0.5 * b.tail.aft_diameter),)
    geom0 = RocketGeometry(nose, b.tube_length, transitions, (), b.surface_roughness)
    profiles = {f.profile for f in cfg.fins}
    fin_sets = []
    for f in cfg.fins:
        if f.sweep_length is not None:
            sweep = f.sweep_length
        elif f.sweep_deg is not None:
            sweep = f.span * math.tan(math.radians(f.sweep_deg))
        else:
            sweep = f.root_chord - f.tip_chord
        root_radius = geom0.radius_at(min(f.station + 0.5 * f.root_chord, geom0.length)) or r
        fin_sets.append(FinSet(f.count, f.root_chord, f.tip_chord, f.span, sweep, f.thickness, f.station,
                               root_radius, math.radians(f.theta_deg), math.radians(f.cant_deg)))
    extra = {"fin_profile": cfg.fins[0].profile} if cfg.fins else {}
    if len(profiles) > 1:
        extra["fin_profile"] = "rounded"
    if cfg.motor.nozzle_diameter is not None:  # the base area the exhaust fills (power-on base drag)
        extra["exhaust_radius"] = 0.5 * cfg.motor.nozzle_diameter
    return RocketGeometry(nose, b.tube_length, transitions, tuple(fin_sets), b.surface_roughness, extra)


def _drag(loaded: LoadedRocket) -> tuple[DragCurve, DragCurve] | None:
    dc = loaded.config.aero.drag_curve
    if dc is None:
        return None
    if dc.constant_cd is not None:
        c = constant_drag_curve(dc.constant_cd)
        return c, c
    off = load_drag_curve(loaded.resolve(dc.power_off)) if dc.power_off else None
    on = load_drag_curve(loaded.resolve(dc.power_on)) if dc.power_on else None
    return (off or on), (on or off)


def datcom_grid(loaded: LoadedRocket, moment_reference: float):
    """The DATCOM flight-condition grid of the rocket file, with the moment reference."""
    from .aero.datcom import DatcomGrid

    g = loaded.config.aero.grid
    return DatcomGrid(g.mach, g.altitude, g.alpha_deg, moment_reference, g.stmach, g.tsmach)


def locate_error(loaded: LoadedRocket, exc: GncsimInputError) -> GncsimInputError:
    """The error with the rocket file and the line of its field, when it names a field but no file."""
    if exc.file is not None or not exc.field:
        return exc
    path = tuple(int(p) if p.isdigit() else p for p in re.findall(r"[^.\[\]]+", exc.field))
    return loaded.error(exc.message, *path)


def datcom_tables(loaded: LoadedRocket, geometry: RocketGeometry, moment_reference: float,
                  executable: str | Path | None = None) -> AeroTables:
    """DATCOM's own tables for a ``source: datcom`` rocket file (no drag-curve override).

    Read from ``aero.tables`` when the file sets it (DATCOM is then not run),
    else from a run of the DATCOM program (``executable``, else
    ``GNCSIM_DATCOM``, else PATH; never from the rocket file), cached beside
    the rocket file. Geometry DATCOM cannot take is refused naming the field
    and its line in the rocket file.
    """
    from .aero.datcom import cached_tables, load_tables

    cfg = loaded.config.aero
    try:
        if cfg.tables is not None:
            return load_tables(loaded.resolve(cfg.tables), geometry)
        return cached_tables(geometry, datcom_grid(loaded, moment_reference), executable, loaded.base_dir,
                             caseid=loaded.config.name.upper()[:60])
    except GncsimInputError as exc:
        raise locate_error(loaded, exc) from None


#: Aerodynamic sources by name (``aero.source``): each makes the :class:`AeroTables` of a geometry.
AERO_SOURCES = Registry("aerodynamic source", "(loaded: LoadedRocket, geometry: RocketGeometry, "
                        "moment_reference: float) -> AeroTables")


@AERO_SOURCES.register("estimator")
def estimator_source(loaded: LoadedRocket, geometry: RocketGeometry, moment_reference: float) -> AeroTables:
    """The built-in semi-empirical estimator's tables up to ``aero.mach_max``."""
    from .aero.estimator import default_mach_grid, estimate_tables

    mach = default_mach_grid()
    mach = mach[mach <= loaded.config.aero.mach_max + 1e-9]
    return estimate_tables(geometry, mach=mach, fin_body_interference=loaded.config.aero.fin_body_interference)


@AERO_SOURCES.register("datcom")
def datcom_source(loaded: LoadedRocket, geometry: RocketGeometry, moment_reference: float) -> AeroTables:
    """DATCOM tables (:func:`datcom_tables`): from ``aero.tables``, else a run of the DATCOM program."""
    return datcom_tables(loaded, geometry, moment_reference)


def build_aero(loaded: LoadedRocket, geometry: RocketGeometry, moment_reference: float | None = None,
               cache: dict | None = None) -> AeroTables:
    """Aerodynamic tables from the estimator or DATCOM, with the user's drag curve overriding CA.

    DATCOM tables come from :func:`datcom_tables`: ``aero.tables`` when
    given, else a run of the DATCOM program, cached beside the rocket file.
    Both sources give the same :class:`AeroTables`, flown through the same
    per-fin component model.
    """
    cfg = loaded.config.aero
    try:
        source = AERO_SOURCES.get(cfg.source)
    except RegistryError as exc:
        raise loaded.error(str(exc), "aero", "source") from None
    xcg = moment_reference if moment_reference is not None else 0.5 * geometry.length
    tables = source(loaded, geometry, xcg)
    if not isinstance(tables, AeroTables):
        raise loaded.error(f"aerodynamic source {cfg.source!r} returned {type(tables).__name__}, not AeroTables",
                           "aero", "source")
    drag = _reuse(cache, ("drag",) + _section_key(loaded, cfg.drag_curve), lambda: _drag(loaded))
    if drag is not None:
        off, on = drag
        m = tables.mach
        nA = len(tables.alpha)
        # keep the source's growth of CA with angle of attack, on top of the user's zero-α value
        growth = tables.ca_power_off - tables.ca_power_off[:, :1]
        ca_off = np.clip(off(m)[:, None] + growth, 0.0, None) * np.ones((1, nA))
        ca_on = np.clip(on(m)[:, None] + growth, 0.0, None) * np.ones((1, nA))
        tables = tables.with_axial(ca_off, ca_on, source=f"{tables.source} + drag curve")
    return tables


def build_motor(loaded: LoadedRocket) -> ThrustCurve:
    """The thrust curve, clipped, stretched in time and scaled in magnitude as the file asks."""
    m = loaded.config.motor
    curve = load_thrust_curve(loaded.resolve(m.file))
    if m.clip_time is not None:
        if m.clip_time <= curve.time[1]:
            raise loaded.error("clip_time is before the first thrust point", "motor", "clip_time")
        curve = curve.clipped(m.clip_time)
    if m.burn_time is not None:
        curve = ThrustCurve(curve.time * (m.burn_time / curve.burn_time), curve.thrust * (curve.burn_time / m.burn_time),
                            curve.name, curve.source, curve.propellant_mass)
    if m.total_impulse is not None:
        curve = ThrustCurve(curve.time, curve.thrust * (m.total_impulse / curve.total_impulse), curve.name,
                            curve.source, curve.propellant_mass)
    return curve


def build_mass(loaded: LoadedRocket) -> MassModel:
    """Wet and dry mass properties; the wet CG may come from the propellant station."""
    c = loaded.config
    wet, dry = c.mass.wet, c.mass.dry
    wet_cg = wet.cg
    if wet_cg is None:
        prop = wet.mass - dry.mass
        wet_cg = (dry.mass * dry.cg + prop * c.motor.propellant_station) / wet.mass
    return MassModel(wet.mass, dry.mass, wet_cg, dry.cg, inertia_tensor(wet.inertia), inertia_tensor(dry.inertia))


def build_parachutes(cfg: RocketFile) -> tuple[Parachute, ...]:
    """The ordered parachute sequence."""
    out = []
    for p in cfg.parachutes:
        if isinstance(p.trigger, AltitudeTrigger):
            kind, value = "altitude", p.trigger.altitude
        elif isinstance(p.trigger, AfterTrigger):
            kind, value = "after", p.trigger.after
        else:
            kind, value = "apogee", 0.0
        cda = p.cd_area if p.cd_area is not None else p.cd * math.pi * p.diameter**2 / 4.0
        inflation = None
        if p.inflation is not None:
            f = p.inflation
            inflation = Inflation(f.time or 0.0, f.distance or 0.0, f.exponent, f.added_mass_coefficient,
                                  f.radius if f.radius is not None else Inflation.default_radius(cda))
        out.append(Parachute(p.name, cda, kind, value, p.delay, p.mass, inflation))
    return tuple(out)


#: Atmosphere models by name (``environment.atmosphere.model``): each makes the :class:`AtmosphereProfile`.
ATMOSPHERE_MODELS = Registry("atmosphere model", "(loaded: LoadedRocket, site: Site) -> AtmosphereProfile")


@ATMOSPHERE_MODELS.register("isa")
def isa_model(loaded: LoadedRocket, site: Site) -> AtmosphereProfile:
    """The International Standard Atmosphere, no wind."""
    return isa_profile()


@ATMOSPHERE_MODELS.register("era5")
def era5_model(loaded: LoadedRocket, site: Site) -> AtmosphereProfile:
    """An ERA5 pressure-level file at the site and launch time."""
    from .environment.weather import load_era5

    atm = loaded.config.environment.atmosphere
    return load_era5(loaded.resolve(atm.file), site.latitude, site.longitude, site.date, horizontal=atm.horizontal)


@ATMOSPHERE_MODELS.register("sounding")
def sounding_model(loaded: LoadedRocket, site: Site) -> AtmosphereProfile:
    """A CSV sounding."""
    from .environment.weather import load_sounding_csv

    return load_sounding_csv(loaded.resolve(loaded.config.environment.atmosphere.file))


def build_environment(loaded: LoadedRocket, geometry: RocketGeometry, nozzle_station: float,
                      cache: dict | None = None) -> Environment:
    """Atmosphere, wind, site and rail."""
    c = loaded.config
    env = c.environment
    site = Site(env.site.latitude, env.site.longitude, env.site.elevation, env.site.date)
    try:
        make = ATMOSPHERE_MODELS.get(env.atmosphere.model)
    except RegistryError as exc:
        raise loaded.error(str(exc), "environment", "atmosphere", "model") from None
    atmosphere = _reuse(cache, ("atmosphere",) + _section_key(loaded, env.atmosphere, env.site),
                        lambda: make(loaded, site))
    if not isinstance(atmosphere, AtmosphereProfile):
        raise loaded.error(f"atmosphere model {env.atmosphere.model!r} returned {type(atmosphere).__name__}, "
                           "not AtmosphereProfile", "environment", "atmosphere", "model")
    w = env.wind
    t = w.turbulence
    wind = WindModel(
        speed=w.speed, reference_height=w.reference_height, shear_exponent=w.shear_exponent,
        direction=math.radians(w.direction_deg), veer=math.radians(w.veer_deg),
        veer_limit=math.radians(w.veer_limit_deg),
        turbulence_intensity=t.intensity if t else 0.0, correlation=t.correlation if t else 0.9,
        vertical_scale=t.vertical_scale if t else 0.5, turbulence_step=t.step if t else 10.0,
        seed=(t.seed if (t and t.seed is not None) else 20260101),
    )
    rail = env.rail
    travel = rail.length
    if rail.button_station is not None:
        travel = rail.length - abs(nozzle_station - rail.button_station)
        if travel <= 0:
            raise loaded.error(
                f"the rail is shorter ({rail.length:g} m) than the distance from the nozzle to the upper button "
                f"({abs(nozzle_station - rail.button_station):g} m)", "environment", "rail", "length")
    gravity = build_gravity(loaded.config)
    return Environment(atmosphere, wind, site, Rail(travel, math.radians(rail.elevation_deg),
                                                     math.radians(rail.azimuth_deg), rail.length),
                       gravity.g0, gravity.k1, gravity.k2, earth_rate_enu(env.site.latitude) if env.earth_rotation
                       else (0.0, 0.0, 0.0))


def build_gravity(cfg: RocketFile) -> GravityModel:
    """The gravity model of ``environment.gravity``: a number or ``{model: constant, value}``, or ``{model: wgs84}``."""
    g = cfg.environment.gravity
    if isinstance(g, float):
        return GravityModel(g)
    if g.model == "wgs84":
        return wgs84_gravity(cfg.environment.site.latitude)
    return GravityModel(9.81 if g.value is None else g.value)


def _reuse(cache: dict | None, key: tuple, make):
    """``make()``, or the object ``cache`` holds for ``key`` (files read once per Monte Carlo run)."""
    if cache is None:
        return make()
    if key not in cache:
        cache[key] = make()
    return cache[key]


def _section_key(loaded: LoadedRocket, *sections) -> tuple:
    return (str(loaded.base_dir),) + tuple(
        json.dumps(x.model_dump(mode="json") if hasattr(x, "model_dump") else x, sort_keys=True) for x in sections)


def build_model(loaded: LoadedRocket, cache: dict | None = None) -> FlightModel:
    """All components of one flight from a validated rocket file.

    Parameters
    ----------
    loaded : LoadedRocket
        The validated rocket file.
    cache : dict, optional
        Reuse what depends only on unchanged sections of the file, built once: the thrust curve (the
        ``motor`` section), the drag curves (``aero.drag_curve``) and the atmosphere (``environment.atmosphere``
        and ``site``). A Monte Carlo run that disperses geometry passes one dict for all its samples, so each
        sample rebuilds only its geometry and aerodynamic tables.

    Returns
    -------
    FlightModel
    """
    c = loaded.config
    geometry = build_geometry(c)
    if c.motor.nozzle_diameter is not None and c.motor.nozzle_diameter > 2.0 * geometry.aft_radius * (1 + 1e-9):
        raise loaded.error(f"the nozzle exit ({c.motor.nozzle_diameter:g} m) is wider than the body's aft diameter "
                           f"({2.0 * geometry.aft_radius:g} m)", "motor", "nozzle_diameter")
    motor = _reuse(cache, ("motor",) + _section_key(loaded, c.motor), lambda: build_motor(loaded))
    mass = build_mass(loaded)
    nozzle = c.motor.nozzle_station if c.motor.nozzle_station is not None else geometry.length
    aero = build_aero(loaded, geometry, mass.dry_cg, cache=cache)
    altimeter = None if c.altimeter is None else Altimeter(c.altimeter.rate_hz, c.altimeter.noise_pa, c.altimeter.lag_s,
                                                           c.altimeter.apogee_margin_m, c.altimeter.seed)
    rocket = Rocket(c.name, geometry, aero, motor, mass, build_parachutes(c), c.motor.ignition_time, nozzle,
                    altimeter)
    environment = build_environment(loaded, geometry, nozzle, cache=cache)
    s = c.simulation
    settings = SimulationSettings(s.dt, s.dt_descent, s.max_time, s.stop == "apogee", s.log_interval)
    return FlightModel(rocket, environment, settings, source=str(loaded.path))


def load_model(path: str | Path) -> FlightModel:
    """Read a rocket file and build its :class:`FlightModel` (raises :class:`GncsimInputError`)."""
    return build_model(load_rocket_file(path))


def build_plant(model: FlightModel, n: int = 1, seeds=None) -> Plant:
    """Pack ``model`` into a batch of ``n`` flights."""
    return Plant.from_model(model, n, seeds)


def _sensor_block(loaded: LoadedRocket, model: FlightModel, key: str, cfg, seeds):
    """One sensor block of the ``sensors:`` section, its fields checked against the rocket."""
    from .gnc.registry import SENSORS

    where = ("sensors", key)
    max_rate = 1.0 / model.settings.dt
    if cfg.rate_hz > max_rate + 1e-9:
        raise loaded.error(f"{cfg.rate_hz:g} Hz is above the plant's rate limit, 1/dt = {max_rate:g} Hz "
                           "(simulation.dt)", *where, "rate_hz")
    params = cfg.model_dump(exclude={"type", "rate_hz"})
    geometry = model.rocket.geometry
    station = params.get("station")
    if station is not None:
        if not 0.0 <= station <= geometry.length:
            raise loaded.error(f"station {station:g} m is outside the body (0 to {geometry.length:g} m)",
                               *where, "station")
        radius = geometry.radius_at(station)
        lateral = math.hypot(*params["offset"])
        if lateral > radius + 1e-12:
            raise loaded.error(f"the mounting point is {lateral:g} m off the axis, outside the body "
                               f"(radius {radius:g} m at station {station:g} m)", *where, "offset")
    if key == "magnetometer":
        from .gnc.sensors.magnetometer import check_magnetic_model

        site = model.environment.site
        try:
            check_magnetic_model(site.latitude, site.longitude, site.elevation, site.date)
        except ValueError as exc:
            raise loaded.error(str(exc), "environment", "site", "date" if "date" in str(exc) else "elevation") from None
        params.update(latitude=site.latitude, longitude=site.longitude, elevation=site.elevation, date=site.date)
    try:
        make = SENSORS.get(cfg.type)
    except RegistryError as exc:
        raise loaded.error(str(exc), *where, "type") from None
    try:
        return make(key, cfg.rate_hz, seed=seeds, **params)
    except (TypeError, ValueError) as exc:
        raise loaded.error(f"sensor {key!r} ({cfg.type}) cannot be built: {exc}", *where, "type") from None


def build_sensing(loaded: LoadedRocket, model: FlightModel, seeds=None) -> list:
    """The blocks of the ``sensors:`` and ``navigation:`` sections (an empty list when the file has neither).

    Parameters
    ----------
    loaded : LoadedRocket
        The validated rocket file.
    model : FlightModel
        Its built model (for the geometry, the plant's step and the site).
    seeds : int or sequence of int, optional
        The sensor-noise seed of every flight (default: ``sensors.seed`` for a single flight).

    Returns
    -------
    list of Block
    """
    c = loaded.config
    if c.sensors is None and c.navigation is None:
        return []  # (without importing every block type)
    from .gnc.registry import NAVIGATION, SENSORS

    blocks = []
    if c.sensors is not None:
        s = c.sensors
        if seeds is None:
            seeds = s.seed
        for key in ("imu", "barometer", "gps", "magnetometer"):
            cfg = getattr(s, key)
            if cfg is not None:
                blocks.append(_sensor_block(loaded, model, key, cfg, seeds))
        for i, cfg in enumerate(s.custom):
            where = ("sensors", "custom", i)
            if cfg.rate_hz > 1.0 / model.settings.dt + 1e-9:
                raise loaded.error(f"{cfg.rate_hz:g} Hz is above the plant's rate limit, 1/dt = "
                                   f"{1.0 / model.settings.dt:g} Hz", *where, "rate_hz")
            try:
                blocks.append(SENSORS.create(cfg.type, cfg.name, cfg.rate_hz, **cfg.params))
            except RegistryError as exc:
                raise loaded.error(str(exc), *where, "type") from None
            except (TypeError, ValueError) as exc:
                raise loaded.error(f"sensor {cfg.name!r} ({cfg.type}) cannot be built: {exc}", *where, "type") from None
    if c.navigation is not None:
        nav = c.navigation
        rate_hz = 100.0 if nav.rate_hz is None else nav.rate_hz
        if rate_hz > 1.0 / model.settings.dt + 1e-9:
            raise loaded.error(f"{rate_hz:g} Hz is above the plant's rate limit, 1/dt = "
                               f"{1.0 / model.settings.dt:g} Hz", "navigation", "rate_hz")
        if nav.type == "ekf":
            return blocks + _ekf_blocks(loaded, model, blocks)
        try:
            blocks.append(NAVIGATION.create(nav.type, "navigation", rate_hz, **nav.params))
        except RegistryError as exc:
            raise loaded.error(str(exc), "navigation", "type") from None
        except (TypeError, ValueError) as exc:
            raise loaded.error(f"navigation ({nav.type}) cannot be built: {exc}", "navigation", "type") from None
    return blocks


def _ekf_blocks(loaded: LoadedRocket, model: FlightModel, sensors: list) -> list:
    """The pad alignment, the error-state EKF of ``navigation: {type: ekf}`` wired to the built sensors, and the
    monitor of its error at apogee and landing (:class:`~gncsim.gnc.navigation.monitor.NavigationErrorMonitor`)."""
    from .gnc.navigation import ErrorStateEkf, MassProfile, PadAlignment
    from .gnc.navigation.monitor import NavigationErrorMonitor
    from .gnc.sensors import Barometer, Gps, Imu, Magnetometer

    nav = loaded.config.navigation
    by_type = {kind: next((b for b in sensors if isinstance(b, kind)), None) for kind in (Imu, Gps, Barometer, Magnetometer)}
    imu = by_type[Imu]
    if imu is None:
        raise loaded.error("the EKF propagates with an IMU: add sensors.imu (type imu)", "navigation", "type")
    if nav.rate_hz is not None and abs(nav.rate_hz - imu.rate_hz) > 1e-9:
        raise loaded.error(f"the EKF runs with every IMU sample: rate_hz must be the IMU's {imu.rate_hz:g} Hz "
                           "(or left out)", "navigation", "rate_hz")
    rocket, env = model.rocket, model.environment
    from .dynamics.frames import quat_from_dcm_bi
    from .flight.model import rail_attitude

    nominal_q = quat_from_dcm_bi(rail_attitude(env.rail))
    try:
        align = PadAlignment("alignment", 1.0, imu=imu, magnetometer=by_type[Magnetometer], pad_time_s=nav.pad_time_s,
                             accel_bias_sigma=nav.initial_accel_bias_sigma_mps2,
                             magnetic_disturbance_sigma_nT=nav.magnetic_disturbance_sigma_nT,
                             heading_sigma_deg=nav.heading_sigma_deg, nominal_attitude=nominal_q,
                             barometer=by_type[Barometer])
        profile = MassProfile(rocket.motor.time, rocket.motor.thrust, rocket.mass.wet_mass, rocket.mass.dry_mass,
                              rocket.mass.wet_cg, rocket.mass.dry_cg, rocket.ignition_time)
        ekf = ErrorStateEkf("navigation", imu.rate_hz, imu=imu, gps=by_type[Gps], barometer=by_type[Barometer],
                            magnetometer=by_type[Magnetometer], mass_profile=profile,
                            initial_position=(0.0, 0.0, env.site.elevation), gravity=env.gravity,
                            gravity_k1=env.gravity_k1, gravity_k2=env.gravity_k2,
                            **{f: getattr(nav, f) for f in EKF_TUNING})
    except ValueError as exc:
        raise _block_error(loaded, exc, nav, "navigation") from None
    # 20 Hz: apogee and touchdown within 0.05 s (the monitor only evaluates; it costs the loop a step)
    return [align, ekf, NavigationErrorMonitor("navigation_error", min(20.0, imu.rate_hz))]


#: ``navigation:`` fields passed to :class:`~gncsim.gnc.navigation.ErrorStateEkf` as they are.
EKF_TUNING = ("covariance_scale", "initial_position_sigma_m", "initial_velocity_sigma_mps",
              "initial_accel_bias_sigma_mps2", "gyro_bias_sigma_deg_per_s", "gyro_noise_deg_per_rt_h",
              "accel_noise_mps_per_rt_h", "gyro_bias_walk_deg_per_h_rt_h", "accel_bias_walk_mps2_rt_h",
              "descent_accel_sigma_mps2", "apply_scale_factor_calibration")


# ---------------------------------------------------------------------------------------- flight software
def _block_error(loaded: LoadedRocket, exc: Exception, cfg, *path) -> GncsimInputError:
    """A block constructor's ValueError at the field it names (its first word), or at the section."""
    message = str(exc)
    first = re.match(r"[A-Za-z_]+", message)
    fields = type(cfg).model_fields
    if first and first.group(0) in fields:
        return loaded.error(message, *path, first.group(0))
    return loaded.error(message, *path)


def _servo_params(cfg) -> dict:
    # np.radians: a Monte Carlo batch passes per-flight arrays for dispersed fields (contract C3)
    return dict(order=cfg.order, time_constant=cfg.time_constant, natural_frequency=cfg.natural_frequency,
                damping=cfg.damping,
                rate_limit=math.inf if cfg.rate_limit_deg is None else np.radians(cfg.rate_limit_deg),
                max_deflection=np.radians(cfg.max_deflection_deg), deadband=np.radians(cfg.deadband_deg),
                backlash=np.radians(cfg.backlash_deg), resolution=np.radians(cfg.resolution_deg),
                internal_rate_hz=cfg.internal_rate_hz)


def _actuator(loaded: LoadedRocket, model: FlightModel, cfg, i: int):
    from .gnc.actuators import FinServoActuator, ReactionControl, ReactionWheel, ThrustVectorControl

    fin_sets = model.rocket.geometry.fin_sets
    if cfg.type == "fin_servos":
        if cfg.fin_set >= len(fin_sets):
            raise loaded.error(f"fin set {cfg.fin_set} does not exist: the rocket has {len(fin_sets)} fin set(s)",
                               "actuators", i, "fin_set")
        fs = fin_sets[cfg.fin_set]
        panels = list(range(fs.count)) if cfg.panels is None else list(cfg.panels)
        for j, p in enumerate(panels):
            if p >= fs.count:
                raise loaded.error(f"panel {p} does not exist: fin set {cfg.fin_set} has {fs.count} panels "
                                   f"(0 to {fs.count - 1})", "actuators", i, "panels", j)
        if len(set(panels)) != len(panels):
            raise loaded.error("a panel is listed twice", "actuators", i, "panels")
        if cfg.mixer is not None and (len(cfg.mixer) != len(panels) or any(len(r) != 3 for r in cfg.mixer)):
            shape = f"{len(cfg.mixer)}x{'/'.join(sorted({str(len(r)) for r in cfg.mixer}))}"
            raise loaded.error(f"the mixer must be {len(panels)}x3 (one row [roll, pitch, yaw] per moving panel), "
                               f"got {shape}", "actuators", i, "mixer")
        offset = sum(f.count for f in fin_sets[:cfg.fin_set])
        n_fins = sum(f.count for f in fin_sets)
        return FinServoActuator(cfg.name, cfg.rate_hz, n_fins=n_fins, panels=[offset + p for p in panels],
                                theta=[fs.angles[p] for p in panels], mixer=cfg.mixer,
                                forward_of_cg=cfg.forward_of_cg,
                                hinge_station=fs.station if cfg.hinge_station is None else cfg.hinge_station,
                                **_servo_params(cfg))
    if cfg.type == "tvc":
        station = cfg.nozzle_station if cfg.nozzle_station is not None else model.rocket.nozzle_station
        return ThrustVectorControl(cfg.name, cfg.rate_hz, nozzle_station=station, **_servo_params(cfg))
    if cfg.type == "reaction_wheel":
        return ReactionWheel(cfg.name, cfg.rate_hz, axis=cfg.axis, inertia=cfg.inertia, max_torque=cfg.max_torque,
                             max_speed=cfg.max_speed, time_constant=cfg.time_constant)
    for j, thruster in enumerate(cfg.thrusters):
        if not any(thruster.direction):
            raise loaded.error("direction must be a non-zero vector (the thrust direction, body frame)",
                               "actuators", i, "thrusters", j, "direction")
    return ReactionControl(cfg.name, cfg.rate_hz, positions=[t.position for t in cfg.thrusters],
                           directions=[t.direction for t in cfg.thrusters], thrust=[t.thrust for t in cfg.thrusters],
                           min_on_time=cfg.min_on_time, valve_delay=cfg.valve_delay, isp=cfg.isp,
                           threshold=cfg.threshold, cone_deg=cfg.cone_deg)


def _scheduled(loaded: LoadedRocket, cfg, limit: float, common: dict):
    """The gain-scheduled controller: its schedule read (file or inline) and its specific-force source."""
    from .gnc.controllers import ScheduledController, load_schedule, schedule_from_data

    if isinstance(cfg.schedule, str):
        path = loaded.resolve(cfg.schedule)
        if not path.is_file():
            raise loaded.error(f"the gain-schedule file {str(path)!r} does not exist or is not a file",
                               "controller", "schedule")
        schedule = load_schedule(path)
    else:
        schedule = schedule_from_data(cfg.schedule.model_dump(exclude_none=True), loaded.lines, loaded.path,
                                      ("controller", "schedule"), inline=True)
    source = cfg.specific_force
    if source == "auto":
        source = "imu" if loaded.config.sensors is not None and loaded.config.sensors.imu is not None else "truth"
    return ScheduledController(cfg.name, cfg.rate_hz, schedule=schedule, specific_force=source,
                               output_limit=limit, **common)


def _controller(cfg, loaded: LoadedRocket | None = None):
    from .gnc.controllers import LQRController, LTIController, PIDController, UserController

    limit = math.inf if cfg.output_limit is None else cfg.output_limit
    from .config.control import event_value

    common = dict(enable=event_value(cfg.enable), disable=event_value(cfg.disable))
    if cfg.type == "pid":
        loops = [dict(axis=lp.axis, signal=lp.signal, kp=lp.kp, ki=lp.ki, kd=lp.kd, setpoint=lp.setpoint,
                      output_limit=lp.output_limit if lp.output_limit is not None else limit,
                      derivative_filter=lp.derivative_filter) for lp in cfg.loops]
        return PIDController(cfg.name, cfg.rate_hz, loops=loops, **common)
    if cfg.type == "lqr":
        return LQRController(cfg.name, cfg.rate_hz, states=cfg.states, axes=cfg.axes, A=cfg.A, B=cfg.B, Q=cfg.Q,
                             R=cfg.R, reference=cfg.reference, output_limit=limit, **common)
    if cfg.type == "lti":
        return LTIController(cfg.name, cfg.rate_hz, inputs_from=cfg.inputs_from, axes=cfg.axes, A=cfg.A, B=cfg.B,
                             C=cfg.C, D=cfg.D, num=cfg.num, den=cfg.den, dt=cfg.dt, method=cfg.method,
                             setpoint=cfg.setpoint, output_limit=limit, **common)
    if cfg.type == "scheduled":
        return _scheduled(loaded, cfg, limit, common)
    return UserController(cfg.name, cfg.rate_hz, python=cfg.python, params=dict(cfg.params), **common)


def build_control(loaded: LoadedRocket, model: FlightModel) -> list:
    """The ``controller:`` and ``actuators:`` blocks of a rocket file (raises :class:`GncsimInputError`).

    The list concatenates with the sensor and navigation blocks into one
    :class:`~gncsim.gnc.software.FlightSoftware`; a controller needs a
    navigation estimate (:func:`build_flight_software` adds truth navigation
    when the file has none).
    """
    c = loaded.config
    blocks = []
    if c.controller is not None:
        try:
            blocks.append(_controller(c.controller, loaded))
        except RegistryError as exc:  # the user's class: its Python path cannot be imported or lacks command
            raise loaded.error(str(exc), "controller", "python") from None
        except ValueError as exc:
            raise _block_error(loaded, exc, c.controller, "controller") from None
    for i, a in enumerate(c.actuators):
        try:
            blocks.append(_actuator(loaded, model, a, i))
        except ValueError as exc:
            raise _block_error(loaded, exc, a, "actuators", i) from None
    names = [b.name for b in blocks]
    for i, a in enumerate(c.actuators):
        if names.count(a.name) > 1:
            raise loaded.error(f"two flight-software blocks are named {a.name!r}", "actuators", i, "name")
    if c.controller is not None and not c.actuators:
        raise loaded.error("a controller needs an actuator: add an actuators: section", "controller")
    if c.actuators and c.controller is None:
        raise loaded.error("actuators need a controller: add a controller: section", "actuators")
    return blocks


def build_flight_software(loaded: LoadedRocket, model: FlightModel, seeds=None):
    """The :class:`~gncsim.gnc.software.FlightSoftware` of a rocket file, or None when it has none.

    Its blocks are those of the ``sensors:``, ``navigation:``, ``controller:`` and ``actuators:`` sections;
    a controller with no navigation section gets truth navigation at the fastest block's rate.

    Parameters
    ----------
    loaded : LoadedRocket
        The validated rocket file.
    model : FlightModel
        Its built model.
    seeds : int or sequence of int, optional
        The sensor-noise seed of every flight (default: ``sensors.seed``).

    Returns
    -------
    FlightSoftware or None
    """
    sensing = build_sensing(loaded, model, seeds)
    control = build_control(loaded, model)
    blocks = sensing + control
    if not blocks:  # before the flight-software packages are imported (they import numba)
        return None
    from .gnc.blocks import TruthNavigation
    from .gnc.messages import NavEstimate
    from .gnc.software import FlightSoftware, WiringError

    if control and not any(issubclass(m, NavEstimate) for b in blocks for m in b.outputs.values()):
        blocks.append(TruthNavigation("navigation", max(b.rate_hz for b in blocks)))
    c = loaded.config
    try:
        return FlightSoftware(blocks, record=not control)
    except WiringError as exc:
        section = "controller" if control else ("navigation" if c.navigation is not None else "sensors")
        raise loaded.error(str(exc), section) from None


def load_flight(path: str | Path):
    """Read a rocket file: its :class:`FlightModel` and its flight software (None without sensors or navigation)."""
    loaded = load_rocket_file(path)
    model = build_model(loaded)
    return model, build_flight_software(loaded, model)
