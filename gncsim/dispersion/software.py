"""Dispersions of flight-software fields: sensors, navigation, controller and actuators, per flight.

A flight-software field is not a column of the plant's packed parameter row
(:mod:`gncsim.flight.parameters`): it is a constructor parameter of a block.
This module owns them. A dispersion names one either by a short name of
:data:`SOFTWARE_PARAMETERS` (the paper's list: accelerometer noise, navigation
covariance scale, GPS accuracies and output probability, actuator deflection
limit, rate limit and time constant) or by its rocket-file path under
``sensors``, ``navigation``, ``controller`` or ``actuators``
(``sensors.gps.horizontal_accuracy_m``, ``actuators[0].max_deflection_deg``,
``sensors.imu.accelerometer.vrw_mps_per_rt_h[1]``).

Every sample's values are checked against the section's schema (bounds and
cross-field rules such as a non-singular soft-iron matrix); a sample they make
invalid is recorded as failed. The flights of a batch then fly one flight
software whose blocks receive each dispersed field as a per-flight array
(contract C3: leading axis N; a scalar field as a
:class:`~gncsim.gnc.sensors.base.PerFlight` (N,) array, a list field as
(N, ...)), through :func:`gncsim.build.build_flight_software` reading a view of
the rocket file in which those fields hold the arrays (:class:`PerFlightSection`).

Fields that shape the loop or are checked against the rocket (rates, mounting
stations and offsets, fin sets and panels, mixers, seeds, activation events)
are not dispersible.
"""

from __future__ import annotations

import typing
from dataclasses import dataclass

import numpy as np
from pydantic import BaseModel, ValidationError

from ..config.loader import LoadedRocket, format_path
from ..config.paths import field_type, value_at
from ..interval import NONNEGATIVE, Interval

__all__ = ["SOFTWARE_SECTIONS", "NOT_DISPERSIBLE", "SoftwareParameter", "SOFTWARE_PARAMETERS", "is_software_path",
           "has_flight_software", "check_software_values", "batch_flight_software", "block_metrics", "metric_columns",
           "flies_under_parachute", "FIXED_BATCH_SIZE",
           "check_per_flight",
           "software_parameter", "check_sample", "PerFlightSection", "per_flight_config", "sensor_seeds",
           "software_parameter_table_markdown"]

#: Samples per batch of a run whose flight software runs under the parachute (independent of the workers).
FIXED_BATCH_SIZE = 25

#: Top-level rocket-file sections that hold flight-software blocks.
SOFTWARE_SECTIONS = ("sensors", "navigation", "controller", "actuators")

#: Field names that are never dispersed: they shape the loop, or the builder checks them against the rocket.
NOT_DISPERSIBLE = frozenset({"rate_hz", "station", "offset", "nozzle_station", "internal_rate_hz", "seed", "type",
                             "name", "fin_set", "panels", "mixer", "order", "reference_samples", "enable", "disable",
                             "positions", "directions", "position", "direction", "axis", "states", "axes", "dt",
                             "python", "inputs_from", "signal"})


@dataclass(frozen=True)
class SoftwareParameter:
    """A short name for a flight-software field (documentation and dispersion files).

    Attributes
    ----------
    name : str
        Short name (the results-table column).
    path : tuple
        The rocket-file field.
    scale : bool
        True: the sampled value is a factor on every element of the field (a per-axis list), nominal 1;
        False: the sampled value is the field's value.
    unit, description : str
        For the documentation.
    """

    name: str
    path: tuple
    scale: bool = False
    unit: str = "-"
    description: str = ""


#: The paper's list of sensor, navigation and actuator dispersions (section VII), by short name.
SOFTWARE_PARAMETERS: dict[str, SoftwareParameter] = {p.name: p for p in (
    SoftwareParameter("accelerometer_noise_scale", ("sensors", "imu", "accelerometer", "vrw_mps_per_rt_h"), True,
                      "-", "factor on the accelerometer's velocity random walk (VRW) of every axis, eq. (24)"),
    SoftwareParameter("gyro_noise_scale", ("sensors", "imu", "gyro", "arw_deg_per_rt_h"), True,
                      "-", "factor on the gyroscope's angular random walk (ARW) of every axis, eq. (22)"),
    SoftwareParameter("navigation_covariance_scale", ("navigation", "covariance_scale"), False, "-",
                      "navigation covariance scale (multiplies the filter's tuning)"),
    SoftwareParameter("gps_horizontal_accuracy", ("sensors", "gps", "horizontal_accuracy_m"), False, "m",
                      "GPS position noise σ on East and North"),
    SoftwareParameter("gps_vertical_accuracy", ("sensors", "gps", "vertical_accuracy_m"), False, "m",
                      "GPS position noise σ on Up"),
    SoftwareParameter("gps_output_probability", ("sensors", "gps", "output_probability"), False, "-",
                      "probability that a GPS fix is output"),
    SoftwareParameter("barometer_noise", ("sensors", "barometer", "noise_pa"), False, "Pa",
                      "barometer white-noise σ"),
    SoftwareParameter("actuator_max_deflection", ("actuators", 0, "max_deflection_deg"), False, "deg",
                      "deflection limit of the first actuator (others: actuators[i].max_deflection_deg)"),
    SoftwareParameter("actuator_rate_limit", ("actuators", 0, "rate_limit_deg"), False, "deg/s",
                      "slew-rate limit of the first actuator"),
    SoftwareParameter("actuator_time_constant", ("actuators", 0, "time_constant"), False, "s",
                      "servo time constant τ of the first actuator"),
)}


def is_software_path(path: tuple | None) -> bool:
    """Whether a parsed rocket-file path is in a flight-software section."""
    return bool(path) and path[0] in SOFTWARE_SECTIONS


def software_parameter(name: str, path: tuple | None, loaded: LoadedRocket, fail) -> tuple:
    """Resolve a short name of :data:`SOFTWARE_PARAMETERS` or a flight-software path against a rocket file.

    Parameters
    ----------
    name : str
        As written in the dispersion file.
    path : tuple or None
        Its parsed path (None for a short name).
    loaded : LoadedRocket
        The rocket file.
    fail : callable
        ``fail(message) -> Exception`` at the place the name was written.

    Returns
    -------
    tuple
        ``(canonical name, path, scale, nominal, interval, unit, description)``.

    Raises
    ------
    Exception
        ``fail(...)`` when the field is not numeric, not dispersible, or not in this rocket file.
    """
    entry = SOFTWARE_PARAMETERS.get(name)
    if entry is not None:
        path = entry.path
    where = format_path(path)
    if any(isinstance(k, str) and k in NOT_DISPERSIBLE for k in path[1:]):
        raise fail(f"{where} shapes the flight-software loop or is checked against the rocket; it cannot be "
                   "dispersed")
    scaled = entry is not None and entry.scale
    ft = _software_field_type(path + (0,) if scaled else path)
    if ft is None and not scaled and field_type(path + (0,)) is not None:
        raise fail(f"{where} is a list: disperse one element, e.g. {format_path(path + (0,))}")
    if ft is None:
        raise fail(f"{where} is not a field of the rocket file's flight software"
                   + (f" (short name {name})" if entry else ""))
    leaf, interval = ft
    try:
        value = value_at(loaded.config, path)
    except (KeyError, AttributeError, IndexError, TypeError):
        value = None
    if scaled:
        if not isinstance(value, list) or not value:
            raise fail(f"{name}: the rocket file has no {where}")
        return (entry.name, path, True, 1.0, NONNEGATIVE, entry.unit, entry.description)
    if leaf is bool or leaf not in (float, int) or typing.get_origin(leaf) is list:
        raise fail(f"{where} is not a numeric field of the flight software")
    if value is None or isinstance(value, bool) or not isinstance(value, (int, float)):
        raise fail(f"{where} is not set in this rocket file: give it a value there to disperse it")
    if entry is not None:
        return (entry.name, path, False, float(value), interval, entry.unit, entry.description)
    return (where, path, False, float(value), interval, "", "flight-software field")


def _software_field_type(path: tuple):
    """:func:`gncsim.config.paths.field_type`, and any number of the ``params`` mapping of a user block."""
    ft = field_type(path)
    if ft is None and len(path) >= 2 and path[-2] == "params" and isinstance(path[-1], str):
        return float, Interval(-1e9, 1e9)  # the bound of a user block's parameters (gncsim.config.sensors)
    return ft


def _container(config, path: tuple):
    """The pydantic model that validates ``path`` (the section, or the list element of ``actuators``), and the
    path inside it."""
    obj = getattr(config, path[0])
    rel = path[1:]
    if isinstance(obj, list):
        obj, rel = obj[rel[0]], rel[1:]
    return obj, rel


def _set(data, rel: tuple, value) -> None:
    for key in rel[:-1]:
        data = data[key]
    data[rel[-1]] = value


def _scaled(nominal, factor):
    if isinstance(nominal, list):
        return [_scaled(v, factor) for v in nominal]
    return float(nominal) * float(factor)


def check_sample(config, values: dict) -> str:
    """Why one sample's flight-software values are invalid ('' if they are valid).

    Parameters
    ----------
    config : RocketFile
        The nominal rocket file.
    values : dict
        ``(path, scale) → value`` of the sample.

    Returns
    -------
    str
        The first schema error of an edited section, naming the field.
    """
    edited: dict = {}
    for (path, scale), value in values.items():
        obj, rel = _container(config, path)
        key = (path[0], path[1]) if isinstance(getattr(config, path[0]), list) else (path[0],)
        if key not in edited:
            edited[key] = (type(obj), obj.model_dump())
        data = edited[key][1]
        if scale:
            _set(data, rel, _scaled(value_at(obj, rel), value))
        else:
            _set(data, rel, float(value))
    for key, (cls, data) in edited.items():
        try:
            cls.model_validate(data)
        except ValidationError as exc:
            err = exc.errors()[0]
            loc = format_path(key + tuple(p for p in err["loc"] if not str(p).startswith("function-")))
            return f"{loc}: {err['msg'].removeprefix('Value error, ')}"
    return ""


class PerFlightSection:
    """A read-only view of a rocket-file section in which some fields hold one value per flight.

    Attribute access and ``model_dump`` behave as the pydantic model's, with the per-flight arrays in place of
    the dispersed fields, so that :func:`gncsim.build.build_flight_software` builds the blocks with them.

    Parameters
    ----------
    model : pydantic model
        The nominal section.
    overrides : dict
        Field name → per-flight value (an array, or a nested :class:`PerFlightSection`, list or dict).
    """

    def __init__(self, model, overrides: dict):
        object.__setattr__(self, "_model", model)
        object.__setattr__(self, "_overrides", overrides)

    @property
    def model_fields(self):
        """The section model's fields."""
        return type(self._model).model_fields

    def __getattr__(self, name):
        overrides = object.__getattribute__(self, "_overrides")
        if name in overrides:
            return overrides[name]
        return getattr(object.__getattribute__(self, "_model"), name)

    def __setattr__(self, name, value):
        raise AttributeError("a rocket-file section is read-only")

    def model_dump(self, **kwargs) -> dict:
        """The section's ``model_dump`` with the per-flight values (``exclude`` applies to the top level)."""
        data = self._model.model_dump(**kwargs)
        exclude = kwargs.get("exclude") or ()
        for key, value in self._overrides.items():
            if key not in exclude:
                data[key] = _dump(value)
        return data


def _dump(value):
    if isinstance(value, PerFlightSection):
        return value.model_dump()
    if isinstance(value, BaseModel):
        return value.model_dump()
    if isinstance(value, list):
        return [_dump(v) for v in value]
    if isinstance(value, dict):
        return {k: _dump(v) for k, v in value.items()}
    return value


def _leaf_array(nominal, items: list, n: int) -> np.ndarray:
    """The per-flight array of a leaf field from its nominal value and ``(rel_path, scale, values)`` items."""
    base = np.asarray(nominal, dtype=float)
    out = np.broadcast_to(base, (n,) + base.shape).copy()
    for rel, scale, values in items:
        v = np.asarray(values, dtype=float)
        if scale:
            out *= v.reshape((n,) + (1,) * base.ndim)
        else:
            out[(slice(None),) + tuple(rel)] = v
    from ..gnc.sensors.base import PerFlight  # here: a passive Monte Carlo worker loads no flight software

    return PerFlight.of(out)


def _overlay(obj, items: list, n: int):
    """``obj`` (a model, list or dict) with the per-flight values of ``items`` (``(rel_path, scale, values)``)."""
    groups: dict = {}
    for rel, scale, values in items:
        groups.setdefault(rel[0], []).append((rel[1:], scale, values))
    if isinstance(obj, list):
        out = list(obj)
        for key, sub in groups.items():
            out[key] = _overlay(obj[key], sub, n)
        return out
    overrides = {}
    for key, sub in groups.items():
        child = obj[key] if isinstance(obj, dict) else getattr(obj, key)
        if isinstance(child, (BaseModel, dict)) or (isinstance(child, list) and child
                                                    and isinstance(child[0], BaseModel)):
            overrides[key] = _overlay(child, sub, n)
        else:
            overrides[key] = _leaf_array(child, sub, n)
    if isinstance(obj, dict):
        return {**obj, **overrides}
    return PerFlightSection(obj, overrides)


def per_flight_config(config, values: dict, n: int):
    """The rocket file ``config`` with each dispersed flight-software field holding its (n,) per-flight values.

    Parameters
    ----------
    config : RocketFile
        The nominal rocket file.
    values : dict
        ``(path, scale) → (n,) array`` of the batch's flights.
    n : int
        Number of flights.

    Returns
    -------
    PerFlightSection
        A view of the rocket file (unchanged sections are the nominal ones).
    """
    items = [(path, scale, v) for (path, scale), v in values.items()]
    return _overlay(config, items, n)


def sensor_seeds(flight_seeds, file_seed: int) -> list[int]:
    """The sensor-noise seed of every flight: drawn from its flight's seed and the file's ``sensors.seed``."""
    return [int(np.random.SeedSequence([int(file_seed), int(s)], spawn_key=(2,)).generate_state(1, np.uint32)[0])
            for s in flight_seeds]


def software_parameter_table_markdown() -> str:
    """:data:`SOFTWARE_PARAMETERS` as the Markdown table of ``docs/montecarlo.md``."""
    lines = ["| name | unit | rocket-file path | sampled value | what it is |", "|---|---|---|---|---|"]
    for p in SOFTWARE_PARAMETERS.values():
        how = "factor on every element (nominal 1)" if p.scale else "the field's value"
        lines.append(f"| `{p.name}` | {p.unit} | `{format_path(p.path)}` | {how} | {p.description} |")
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------- the batch
def _software_columns(study) -> list[tuple[int, tuple, bool]]:
    """``(design column, path, scale)`` of the study's software parameters."""
    return [(j, p.parameter.path, p.parameter.scale) for j, p in enumerate(study.parameters)
            if p.parameter.kind == "software"]


def has_flight_software(loaded: LoadedRocket) -> bool:
    """Whether the rocket file has sensors, navigation, a controller or actuators."""
    c = loaded.config
    return any(getattr(c, s, None) for s in SOFTWARE_SECTIONS)


def check_software_values(study, row: np.ndarray) -> str:
    """Why one sample's design ``row`` makes the flight software invalid ('' if it does not)."""
    cols = _software_columns(study)
    if not cols:
        return ""
    return check_sample(study.loaded.config, {(path, scale): float(row[j]) for j, path, scale in cols})


def batch_flight_software(study, model, values: np.ndarray, flight_seeds, *, record: bool = False):
    """The flight software of a batch of flights: per-flight sensor seeds and dispersed fields.

    Parameters
    ----------
    study : Study
        The rocket and its uncertainty.
    model : FlightModel
        The model the blocks are checked against (the batch's first; the batch shares its fin layout).
    values : ndarray (n, d)
        The flights' design rows.
    flight_seeds : array of int
        Each flight's seed (its turbulence seed); its sensor-noise seed is drawn from it
        (:func:`sensor_seeds`).
    record : bool
        Keep every block's messages (default False: a Monte Carlo run keeps only the outcomes and metrics).

    Returns
    -------
    FlightSoftware or None
        None when the rocket file has no flight software.
    """
    from ..build import build_flight_software

    loaded = study.loaded
    if not has_flight_software(loaded):
        return None
    n = len(flight_seeds)
    file_seed = loaded.config.sensors.seed if loaded.config.sensors is not None else 0
    cols = _software_columns(study)
    if cols:
        config = per_flight_config(loaded.config, {(path, scale): np.asarray(values)[:, j]
                                                   for j, path, scale in cols}, n)
        loaded = LoadedRocket(config, loaded.path, loaded.lines)
    software = build_flight_software(loaded, model, seeds=sensor_seeds(flight_seeds, file_seed))
    if software is not None:
        software.record = record
    return software


def block_metrics(software, k: int) -> dict[str, float]:
    """Contract C1: the blocks' metrics of flight ``k`` as ``{'<block>.<key>': value}`` ({} without software)."""
    return {} if software is None else software.metrics(k)


def metric_columns(study) -> list[str]:
    """The ``<block>.<key>`` columns of a study's results table: the metrics of the nominal flight software.

    Every batch has the same columns (NaN for a failed sample), so that the parts of a run concatenate.
    """
    return _nominal_software(study)[0]


def flies_under_parachute(study) -> bool:
    """Whether the study's flight software keeps a navigation block running under the parachute.

    Its flights then stay in the loop to landing, and the instants a flight sees in its descent depend on
    the other flights of its batch: :func:`gncsim.dispersion.runner.run_batches` makes the batches of such a
    run by sample index alone (whatever the number of workers), so that a seed still reproduces every
    sample bit for bit.
    """
    return _nominal_software(study)[1]


def _nominal_software(study) -> tuple[list[str], bool]:
    cache = study._cache
    if "nominal_software" not in cache:
        cols: list[str] = []
        under = False
        if has_flight_software(study.loaded):
            from ..build import build_flight_software

            software = build_flight_software(study.loaded, study.model, seeds=[0])
            software.start(1)
            cols = sorted(block_metrics(software, 0))
            under = software.runs_under_parachute()
        cache["nominal_software"] = (cols, under)
    return cache["nominal_software"]


def check_per_flight(study, where: dict | None = None) -> None:
    """Build the study's flight software for two flights with its dispersed fields, before any flight.

    Parameters
    ----------
    study : Study
        The study.
    where : dict, optional
        Parameter name → ``file``/``line``/``field`` of its place in the dispersion file.

    Raises
    ------
    GncsimInputError
        Naming the first dispersed field, when a block does not take per-flight values (contract C3) or the
        flight software cannot be built.
    """
    from ..errors import GncsimInputError

    cols = _software_columns(study)
    if not cols or not has_flight_software(study.loaded):
        return
    values = np.zeros((2, len(study.parameters)))
    for j, p in enumerate(study.parameters):
        values[:, j] = p.parameter.nominal if p.parameter.nominal is not None else 0.0
    try:
        batch_flight_software(study, study.model, values, [1, 2])
    except GncsimInputError:
        raise
    except Exception as exc:
        first = study.parameters[cols[0][0]]
        at = (where or {}).get(first.name) or {"file": study.source, "field": first.name}
        raise GncsimInputError(f"the flight software does not take one value per flight for "
                               f"{', '.join(study.parameters[j].name for j, _, _ in cols)} (contract C3: "
                               f"{type(exc).__name__}: {exc})"[:400], **at) from None
