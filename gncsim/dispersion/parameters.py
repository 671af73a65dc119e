"""Names in a dispersion file → the quantities they stand for, against one rocket.

A name is a short name of the parameter table
(:data:`gncsim.flight.parameters.PARAMETERS`, listed in ``docs/montecarlo.md``)
or any numeric field of the rocket file by its path (``fins[0].span``,
:mod:`gncsim.config.paths`). A path that is an entry's rocket-file field
(``mass.wet.mass`` is ``wet_mass``) is that entry, so that its couplings apply
and no rebuild is needed.

Three kinds of parameter result:

* **row** parameters change only the flight's row of the packed parameter
  array (:func:`gncsim.flight.parameters.apply_values`). Samples that differ
  only in these share the aerodynamic, thrust and atmosphere tables and fly in
  one compiled batch.
* **file** parameters change the rocket file itself: the sample's model is
  rebuilt by :mod:`gncsim.build` from the edited file (about 20 ms for
  Calisto). Geometry (nose length, body tube length, diameter) changes the
  aerodynamic tables, so each such sample flies with its own tables.

* **software** parameters are fields of the flight software (sensors, navigation,
  controller, actuators; :mod:`.software`): each flight of a batch gets its own
  value in the blocks' per-flight arrays; the plant is not rebuilt.
"""

from __future__ import annotations

import difflib
import typing
from dataclasses import dataclass

from ..config.loader import LoadedRocket, format_path
from ..config.paths import field_type, parse_path, value_at
from ..errors import GncsimInputError
from ..flight.model import FlightModel
from ..flight.parameters import PARAMETERS, ParameterUnavailable, by_path, dispersible
from ..interval import POSITIVE, Interval
from .software import SOFTWARE_PARAMETERS, is_software_path, software_parameter

__all__ = ["ResolvedParameter", "resolve_parameter"]


@dataclass(frozen=True)
class ResolvedParameter:
    """A parameter name resolved against one rocket.

    Attributes
    ----------
    name : str
        The canonical name (short name, or the path as written).
    kind : {'row', 'file', 'software'}
        How a value is applied.
    path : tuple or None
        Rocket-file path (file parameters and aliases).
    nominal : float or None
        The rocket's value (None for an unset optional field).
    interval : Interval
        Values it can take.
    unit, description : str
        For tables and documentation.
    scale : bool
        For a software parameter: the value is a factor on every element of a list field (nominal 1).
    """

    name: str
    kind: str
    path: tuple | None
    nominal: float | None
    interval: Interval
    unit: str = ""
    description: str = ""
    scale: bool = False


def resolve_parameter(name: str, loaded: LoadedRocket, model: FlightModel, *, where: dict | None = None
                      ) -> ResolvedParameter:
    """Resolve a short name or rocket-file path against ``loaded``.

    Parameters
    ----------
    name : str
        A short name of :data:`PARAMETERS` or a path such as ``fins[0].span``.
    loaded : LoadedRocket
        The rocket file.
    model : FlightModel
        Its nominal model. The nominal value is the number the rocket file gives for the entry's path, else
        the entry's ``read(model)`` (a CG derived from the propellant station, an impulse from the curve).
    where : dict, optional
        ``file``, ``line`` and ``field`` of the place the name was written, for errors.

    Raises
    ------
    GncsimInputError
        If the name is neither, or the path is not a numeric field.
    """
    where = where or {}

    def fail(msg):
        return GncsimInputError(msg, file=where.get("file"), line=where.get("line"), field=where.get("field", name))

    if name in SOFTWARE_PARAMETERS or is_software_path(parse_path(name)):
        name, path, scale, nominal, interval, unit, description = software_parameter(name, parse_path(name), loaded,
                                                                                      fail)
        return ResolvedParameter(name, "software", path, nominal, interval, unit, description, scale)
    entry = PARAMETERS.get(name)
    path = None
    if entry is not None and entry.kind == "fixed":
        raise fail(f"{name} is set by the rocket file and cannot be dispersed by this name"
                   + (f"; disperse {format_path(entry.path)} instead" if entry.path else ""))
    if entry is None:
        path = parse_path(name)
        if path is not None:
            entry = by_path(path)
    if entry is not None:
        nominal = _file_value(loaded, entry.path)
        if nominal is None:
            try:
                nominal = float(entry.read(model))
            except ParameterUnavailable as exc:
                raise fail(str(exc)) from None
        return ResolvedParameter(entry.name, entry.kind, entry.path, nominal, entry.interval, entry.unit,
                                 entry.description)
    if path is None:
        raise fail(_unknown(name))
    ft = field_type(path)
    if ft is None:
        raise fail(_unknown(name, is_path=len(path) > 1))
    leaf, interval = ft
    if leaf is bool or not (leaf in (float, int) or typing.get_origin(leaf) is list):
        raise fail(f"{format_path(path)} is not a numeric field of the rocket file")
    try:
        value = value_at(loaded.config, path)
    except (KeyError, AttributeError, IndexError):
        raise fail(f"{format_path(path)} does not exist in this rocket file") from None
    if isinstance(value, list) or isinstance(value, bool) or not (value is None or isinstance(value, (int, float))):
        raise fail(f"{format_path(path)} is not a number")
    nominal = None if value is None else float(value)
    if interval == Interval() and "inertia" in path[-2:]:
        interval = POSITIVE  # principal inertias (the schema checks them as a whole)
    return ResolvedParameter(format_path(path), "file", path, nominal, interval, "", "rocket-file field")


def _file_value(loaded: LoadedRocket, path: tuple | None) -> float | None:
    """The number the rocket file gives at ``path`` (None if it gives none: the model's value is used)."""
    if path is None:
        return None
    try:
        value = value_at(loaded.config, path)
    except (KeyError, AttributeError):
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return float(value)


def _unknown(name: str, is_path: bool = False) -> str:
    close = difflib.get_close_matches(name, [p.name for p in dispersible()] + list(SOFTWARE_PARAMETERS), n=3)
    hint = f"; did you mean {', '.join(close)}?" if close else ""
    if is_path:
        return f"unknown parameter {name!r}: no such field in the rocket file{hint}"
    return (f"unknown parameter {name!r}: not a short name (see docs/montecarlo.md) nor a rocket-file path "
            f"such as environment.rail.elevation_deg{hint}")
