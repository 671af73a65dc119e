"""Load and check a rocket file, with errors that name the file, line and field.

YAML is read with ``yaml.safe_load`` semantics through the composer, so
that every key keeps its line number. Pydantic validates the structure and
types; :func:`check_consistency` then refuses physically impossible files
(dry mass above wet mass, a CG outside the body, missing motor files, ...).
Every problem becomes one :class:`~gncsim.errors.GncsimInputError`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from ..errors import GncsimInputError
from ..textfile import MAX_TEXT_BYTES, check_user_file, read_user_text
from .schema import UNION_TAGS, RocketFile

__all__ = ["LoadedRocket", "load_rocket_file", "parse_rocket_text", "read_yaml_with_lines", "read_yaml_file", "validate_rocket_data",
           "pydantic_location", "pydantic_message", "MAX_YAML_BYTES", "MAX_YAML_NODES",
           "MAX_YAML_DEPTH", "line_of", "format_path", "check_consistency", "body_length"]


@dataclass(frozen=True)
class LoadedRocket:
    """A validated rocket file.

    Attributes
    ----------
    config : RocketFile
        The validated model.
    path : Path
        The file it came from.
    lines : dict
        Line number (1-based) of every field path, as tuples of keys and indices.
    """

    config: RocketFile
    path: Path
    lines: dict

    @property
    def base_dir(self) -> Path:
        """Folder that relative paths in the file are relative to."""
        return self.path.parent

    def resolve(self, relative: str) -> Path:
        """A path from the file, made absolute."""
        p = Path(relative)
        return p if p.is_absolute() else (self.base_dir / p)

    def error(self, message: str, *path: Any) -> GncsimInputError:
        """An input error located at field ``path``."""
        return GncsimInputError(message, file=self.path, line=line_of(self.lines, path), field=format_path(path))


MAX_YAML_BYTES = 256 * 1024
"""Largest rocket or Monte Carlo file read (256 KiB; a complete rocket file is a few KiB)."""
MAX_YAML_NODES = 20_000
"""Most values (scalars, lists and mappings) a file may hold after its aliases are expanded."""
MAX_YAML_DEPTH = 32
"""Deepest nesting of lists and mappings in a file."""

_TAG = "tag:yaml.org,2002:"
_SCALAR_TAGS = {_TAG + t for t in ("str", "int", "float", "bool", "null", "timestamp")}
_TAG_NAMES = {"int": "an integer", "float": "a number", "bool": "true or false", "null": "null",
              "timestamp": "a date and time", "str": "text"}
# YAML 1.2 numbers with an exponent but no dot (1e-3, 2E5), which YAML 1.1 reads as text
_EXPONENT_FLOAT = re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$")


def _short(text: str, limit: int = 40) -> str:
    """``repr`` of ``text`` on one line, cut to about ``limit`` characters."""
    r = repr(text)
    return r if len(r) <= limit else r[: limit - 4] + "...'"


def format_path(path) -> str:
    """``('fins', 0, 'span')`` → ``fins[0].span`` (odd keys are quoted, on one line)."""
    out = ""
    for p in path:
        if isinstance(p, int):
            out += f"[{p}]"
        else:
            p = str(p)
            if not p.isprintable() or len(p) > 64 or not p:
                p = _short(p, 40)
            out += ("." if out else "") + p
    return out


def line_of(lines: dict, path) -> int | None:
    """Line of ``path`` or of its closest ancestor that appears in the file."""
    path = tuple(path)
    while path:
        if path in lines:
            return lines[path]
        path = path[:-1]
    return None


class _LimitError(yaml.MarkedYAMLError):
    """A file beyond the size limits of :class:`_GuardedLoader`."""


class _GuardedLoader(yaml.SafeLoader):
    """The safe YAML loader with limits on nesting and on the size after alias expansion.

    The composer shares the node of an anchor between its aliases, so a small
    file can stand for a huge document (an entity-expansion bomb). Counting
    the expanded size of every node as it is composed refuses such a file in
    time linear in the file, before anything is expanded. An alias to an
    anchor that is still open (a recursive structure) is refused too.
    """

    def __init__(self, stream):
        super().__init__(stream)
        self._depth = 0
        self._count = 0
        self._open: set[str] = set()
        self._size: dict[int, int] = {}

    def _add(self, n: int, mark) -> None:
        self._count += n
        if self._count > MAX_YAML_NODES:
            raise _LimitError(problem=f"the file holds more than {MAX_YAML_NODES} values once its aliases are expanded "
                                      f"(the limit; an alias bomb?)", problem_mark=mark)

    def compose_node(self, parent, index):
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent):
            if event.anchor in self._open:
                raise _LimitError(problem=f"recursive alias *{event.anchor}: an anchor cannot contain itself",
                                  problem_mark=event.start_mark)
            node = super().compose_node(parent, index)
            self._add(self._size.get(id(node), 1), event.start_mark)
            return node
        self._depth += 1
        if self._depth > MAX_YAML_DEPTH:
            raise _LimitError(problem=f"lists and mappings nested deeper than {MAX_YAML_DEPTH} levels (the limit)",
                              problem_mark=event.start_mark)
        anchor = getattr(event, "anchor", None)
        if anchor is not None:
            self._open.add(anchor)
        before = self._count
        self._add(1, event.start_mark)
        node = super().compose_node(parent, index)
        self._size[id(node)] = self._count - before
        if anchor is not None:
            self._open.discard(anchor)
        self._depth -= 1
        return node


_GuardedLoader.add_implicit_resolver(_TAG + "float", _EXPONENT_FLOAT, list("-+0123456789"))


def _tag_name(tag: str) -> str:
    return "!!" + tag[len(_TAG):] if tag.startswith(_TAG) else tag


def _construct(node, path, lines, constructor):
    """Turn a composed YAML node into Python data, recording the line of every path."""
    line = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        if node.tag != _TAG + "map":
            raise GncsimInputError(f"the tag {_tag_name(node.tag)} is not allowed (plain values, lists and mappings only)",
                                   line=line, field=format_path(path) or None)
        out = {}
        for key_node, value_node in node.value:
            kline = key_node.start_mark.line + 1
            if key_node.tag == _TAG + "merge":
                raise GncsimInputError("YAML merge keys (<<) are not supported: write the keys out",
                                       line=kline, field=format_path(path) or None)
            if not isinstance(key_node, yaml.ScalarNode):
                raise GncsimInputError("a key must be a plain name, not a list or a mapping",
                                       line=kline, field=format_path(path) or None)
            if key_node.tag not in _SCALAR_TAGS:
                raise GncsimInputError(f"the tag {_tag_name(key_node.tag)} is not allowed on a key",
                                       line=kline, field=format_path(path) or None)
            key = key_node.value
            if key in out:
                raise GncsimInputError(f"duplicate key {_short(key)}", line=kline, field=format_path(path + (key,)))
            lines[path + (key,)] = kline
            out[key] = _construct(value_node, path + (key,), lines, constructor)
        return out
    if isinstance(node, yaml.SequenceNode):
        if node.tag != _TAG + "seq":
            raise GncsimInputError(f"the tag {_tag_name(node.tag)} is not allowed (plain values, lists and mappings only)",
                                   line=line, field=format_path(path) or None)
        items = []
        for k, item in enumerate(node.value):
            lines[path + (k,)] = item.start_mark.line + 1
            items.append(_construct(item, path + (k,), lines, constructor))
        return items
    if node.tag not in _SCALAR_TAGS:
        raise GncsimInputError(f"the tag {_tag_name(node.tag)} is not allowed (plain values, lists and mappings only)",
                               line=line, field=format_path(path) or None)
    try:
        return constructor.construct_object(node, deep=True)
    except Exception as exc:  # noqa: BLE001 - any failure of a constructor is a bad value
        kind = node.tag[len(_TAG):]
        detail = ""
        if kind == "timestamp" and isinstance(exc, ValueError):
            detail = f" ({str(exc).splitlines()[0][:60]})" if str(exc) else ""
        raise GncsimInputError(f"cannot read {_short(node.value)} as {_TAG_NAMES.get(kind, kind)}{detail}",
                               line=line, field=format_path(path) or None) from None


def read_yaml_with_lines(text: str, path: Path | str = "<yaml>") -> tuple[object, dict]:
    """YAML (plain values only) as Python data, and the line of every key and item.

    Only the standard tags of plain values are accepted (text, integers,
    numbers, booleans, null, timestamps, lists and mappings): any other tag,
    a merge key, a complex key, a recursive alias, nesting deeper than
    :data:`MAX_YAML_DEPTH` or more than :data:`MAX_YAML_NODES` values after
    alias expansion is refused. A number with an exponent and no dot
    (``1e-3``) is a number, as in YAML 1.2.

    Returns
    -------
    data : object
        The document.
    lines : dict
        ``{path tuple: 1-based line}`` for every mapping key and sequence item.

    Raises
    ------
    GncsimInputError
        On any of the above, a syntax error (with its line), an empty file or a duplicate key.
    """
    path = Path(path)
    lines: dict = {}
    loader = None
    try:
        loader = _GuardedLoader(text)
        root = loader.get_single_node()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        kind = "" if isinstance(exc, _LimitError) else "YAML syntax error: "
        problem = " ".join(str(exc.problem or exc.context or "not valid YAML").split())
        raise GncsimInputError(f"{kind}{problem}", file=path, line=mark.line + 1 if mark else None) from None
    except yaml.reader.ReaderError as exc:
        line = text.count("\n", 0, exc.position) + 1 if isinstance(exc.position, int) else None
        code = exc.character if isinstance(exc.character, int) else None
        raise GncsimInputError(f"the file holds a control character (#x{code:04x}) that YAML does not allow"
                               if code is not None else "the file holds characters that YAML does not allow",
                               file=path, line=line) from None
    except yaml.YAMLError as exc:
        raise GncsimInputError("YAML error: " + " ".join(str(exc).split())[:200], file=path) from None
    finally:
        if loader is not None:
            loader.dispose()
    if root is None:
        raise GncsimInputError("the file is empty", file=path)
    try:
        data = _construct(root, (), lines, yaml.constructor.SafeConstructor())
    except GncsimInputError as exc:
        raise GncsimInputError(exc.message, file=path, line=exc.line, field=exc.field) from None
    return data, lines


def read_yaml_file(path: Path | str, what: str = "rocket file") -> tuple[object, dict]:
    """Read a YAML file of at most :data:`MAX_YAML_BYTES` with :func:`read_yaml_with_lines`.

    Parameters
    ----------
    path : str or Path
        The file.
    what : str, optional
        What the file is, for the messages (``"Monte Carlo file"``).

    Raises
    ------
    GncsimInputError
        If the file is missing, not a regular file, too large, binary, not
        UTF-8, or refused by :func:`read_yaml_with_lines`.
    """
    text = read_user_text(path, what, max_bytes=MAX_YAML_BYTES)
    return read_yaml_with_lines(text, path)


def parse_rocket_text(text: str, path: Path | str = "<rocket>") -> LoadedRocket:
    """Parse and validate rocket-file text (no file-system checks)."""
    path = Path(path)
    data, lines = read_yaml_with_lines(text, path)
    return validate_rocket_data(data, lines, path)


def validate_rocket_data(data: object, lines: dict, path: Path | str = "<rocket>") -> LoadedRocket:
    """Validate rocket-file data read by :func:`read_yaml_with_lines` against :class:`RocketFile`."""
    path = Path(path)
    if not isinstance(data, dict):
        raise GncsimInputError("a rocket file must be a mapping of keys (name, body, fins, ...)", file=path, line=1)
    try:
        config = RocketFile.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = pydantic_location(err["loc"], data)
        msg = pydantic_message(err)
        more = len(exc.errors()) - 1
        if more > 0:
            msg += f" (and {more} more problem{'s' if more > 1 else ''})"
        raise GncsimInputError(msg, file=path, line=line_of(lines, loc), field=format_path(loc) or None) from None
    return LoadedRocket(config, path, lines)


def pydantic_location(loc, data: object = None) -> tuple:
    """The field path of a pydantic error location, without the names of union members and validators.

    pydantic puts the tag of a tagged-union member (``lqr``, ``scheduled``, ...) and the name of a
    validator into an error's location, between real keys. With ``data`` (what was validated), the
    location is walked through it, so an element is kept exactly when it is a key or an index of
    the data at that depth: a field that happens to be named like a union tag (``python:``) keeps
    its place in the path. Below the data (a key that is missing), and without ``data``, the known
    union tags and validator names are dropped.
    """
    out = []
    node = data
    walking = data is not None
    for p in loc:
        if walking:
            if isinstance(node, dict) and p in node:
                out.append(p)
                node = node[p]
                continue
            if isinstance(node, list) and isinstance(p, int) and not isinstance(p, bool) and 0 <= p < len(node):
                out.append(p)
                node = node[p]
                continue
            if isinstance(node, (dict, list)) and isinstance(p, str) and _is_union_member(p):
                continue
            walking = False
        if not (isinstance(p, str) and _is_union_member(p)):
            out.append(p)
    return tuple(out)


def _is_union_member(p: str) -> bool:
    """Whether a location element is the name of a union member or a validator, not a key."""
    return p.startswith("function-") or p in UNION_TAGS or p in ("list[float]", "list[list[float]]")


def pydantic_message(err: dict) -> str:
    """A one-line message for one pydantic error, with the value that was given."""
    kind = err["type"]
    if kind == "extra_forbidden":
        return "unknown key (check the spelling; `gncsim schema` lists every key)"
    if kind == "missing":
        return "required key is missing"
    msg = err["msg"].removeprefix("Value error, ")
    value = err.get("input")
    if kind in ("float_type", "int_type", "bool_type", "string_type", "finite_number", "datetime_type") or (
            "input" in err and not isinstance(value, (dict, list))):
        if isinstance(value, str):
            shown = _short(value)
        elif isinstance(value, (dict, list)):
            shown = "a mapping" if isinstance(value, dict) else "a list"
        else:
            shown = _short(str(value)).strip("'") if not isinstance(value, bool) else str(value).lower()
        msg += f", got {shown}"
        if kind in ("float_type", "int_type") and isinstance(value, str):
            msg += " (text: write numbers without quotes)"
        elif kind in ("float_type", "int_type") and isinstance(value, bool):
            msg += " (a boolean is not a number)"
    return msg


def body_length(cfg: RocketFile) -> float:
    """Overall length of the body from the tip to the aft end, m."""
    b = cfg.body
    return b.nose.length + b.tube_length + (b.tail.length if b.tail else 0.0)


def check_consistency(loaded: LoadedRocket, check_files: bool = True) -> None:
    """Refuse physically impossible or inconsistent values, naming the field."""
    c = loaded.config
    err = loaded.error
    length = body_length(c)
    wet, dry = c.mass.wet, c.mass.dry
    if dry.mass > wet.mass:
        raise err(f"dry mass {dry.mass:g} kg is above the wet mass {wet.mass:g} kg", "mass", "dry", "mass")
    if dry.mass == wet.mass:
        raise err("dry mass equals wet mass: there is no propellant to burn", "mass", "dry", "mass")
    if wet.cg is None and c.motor.propellant_station is None:
        raise err("give the wet CG, or motor.propellant_station to compute it", "mass", "wet", "cg")
    if dry.cg is None:
        raise err("the dry CG is required", "mass", "dry", "cg")
    for which, state in (("wet", wet), ("dry", dry)):
        if state.cg is not None and not (0.0 <= state.cg <= length):
            raise err(f"CG station {state.cg:g} m is outside the body (0 to {length:g} m from the nose tip)",
                      "mass", which, "cg")
        import numpy as np

        tensor = inertia_tensor(state.inertia)  # shape, finiteness and symmetry checked by the schema
        eig = np.linalg.eigvalsh(tensor)
        if not (eig > 0).all():
            raise err("inertia tensor must be positive definite (all principal moments > 0)", "mass", which, "inertia")
        ixx, iyy, izz = tensor[0, 0], tensor[1, 1], tensor[2, 2]
        if ixx > iyy + izz + 1e-12 or iyy > ixx + izz + 1e-12 or izz > ixx + iyy + 1e-12:
            raise err("inertia violates the triangle inequality (no real body has it)", "mass", which, "inertia")
    m = c.motor
    if m.propellant_mass is not None:
        prop = wet.mass - dry.mass
        if abs(m.propellant_mass - prop) > 0.02 * prop + 1e-9:
            raise err(f"propellant mass {m.propellant_mass:g} kg does not match wet minus dry mass ({prop:g} kg)",
                      "motor", "propellant_mass")
    for key in ("propellant_station", "nozzle_station"):
        v = getattr(m, key)
        if v is not None and v > length + 0.5 * length:
            raise err(f"{key} {v:g} m is far aft of the body (length {length:g} m)", "motor", key)
    if check_files:
        _check_data_file(loaded, m.file, "motor file", ("motor", "file"))
    for k, f in enumerate(c.fins):
        if f.sweep_length is not None and f.sweep_deg is not None:
            raise err("give sweep_length or sweep_deg, not both", "fins", k, "sweep_deg")
        if f.station > length:
            raise err(f"fin root leading edge at {f.station:g} m is behind the aft end ({length:g} m)", "fins", k, "station")
        if f.station + f.root_chord > length + 1e-9 + 0.5 * f.root_chord:
            raise err("fin root chord extends far behind the aft end of the body", "fins", k, "root_chord")
        if f.thickness >= f.root_chord:
            raise err("fin thickness must be smaller than the root chord", "fins", k, "thickness")
    if c.body.tail is not None and c.body.tail.aft_diameter >= 2 * c.body.diameter:
        raise err("boat-tail aft diameter is implausibly large", "body", "tail", "aft_diameter")
    total_chute_mass = 0.0
    for k, p in enumerate(c.parachutes):
        has_area = p.cd_area is not None
        has_pair = p.cd is not None and p.diameter is not None
        if has_area == has_pair or (not has_pair and (p.cd is not None or p.diameter is not None)):
            raise err("give cd_area, or both cd and diameter", "parachutes", k)
        if p.inflation is not None and (p.inflation.time is None) == (p.inflation.distance is None):
            raise err("give the filling time or the filling distance", "parachutes", k, "inflation")
        total_chute_mass += p.mass
    if total_chute_mass >= dry.mass:
        raise err("parachute masses add up to more than the dry mass", "parachutes")
    grav = c.environment.gravity
    if not isinstance(grav, float) and grav.model == "wgs84" and grav.value is not None:
        raise err("value is for the constant model; wgs84 computes gravity from the site latitude and the height",
                  "environment", "gravity", "value")
    rail = c.environment.rail
    if rail.button_station is not None and rail.button_station > length:
        raise err("rail button is behind the aft end of the body", "environment", "rail", "button_station")
    dc = c.aero.drag_curve
    if dc is not None:
        if dc.constant_cd is None and dc.power_off is None and dc.power_on is None:
            raise err("give power_off (and optionally power_on) files, or constant_cd", "aero", "drag_curve")
        if dc.constant_cd is not None and (dc.power_off or dc.power_on):
            raise err("give files or constant_cd, not both", "aero", "drag_curve", "constant_cd")
        if check_files:
            for key in ("power_off", "power_on"):
                v = getattr(dc, key)
                if v is not None:
                    _check_data_file(loaded, v, "drag curve file", ("aero", "drag_curve", key))
    aero = c.aero
    if aero.source != "datcom" and aero.tables is not None:
        raise err("tables are for source: datcom", "aero", "tables")
    if aero.tables is not None and check_files:
        _check_data_file(loaded, aero.tables, "aero table file", ("aero", "tables"))
    atm = c.environment.atmosphere
    if atm.model in ("era5", "sounding"):
        if atm.file is None:
            raise err(f"atmosphere model '{atm.model}' needs a file", "environment", "atmosphere", "file")
        if check_files:
            from ..environment.weather import MAX_WEATHER_BYTES

            _check_data_file(loaded, atm.file, "weather file", ("environment", "atmosphere", "file"),
                             MAX_WEATHER_BYTES if atm.model == "era5" else MAX_TEXT_BYTES)
        if atm.model == "era5" and c.environment.site.date is None:
            raise err("an ERA5 atmosphere needs the launch date and time", "environment", "site", "date")
    elif atm.model == "isa" and atm.file is not None:
        raise err("the ISA takes no file (set model: era5 or sounding)", "environment", "atmosphere", "file")
    if c.simulation.dt_descent < c.simulation.dt:
        raise err("dt_descent should not be smaller than dt", "simulation", "dt_descent")


def _check_data_file(loaded: LoadedRocket, relative: str, what: str, field: tuple, max_bytes: int = MAX_TEXT_BYTES) -> None:
    """Refuse a missing, special, unreadable or too large data file, at the field that names it."""
    p = loaded.resolve(relative)
    try:
        check_user_file(p, what, max_bytes)
    except GncsimInputError as exc:
        raise loaded.error(f"{exc.message}: {p}", *field) from None


def inertia_tensor(inertia) -> "np.ndarray":
    """The 3×3 tensor from a principal list or a full tensor."""
    import numpy as np

    if inertia and isinstance(inertia[0], list):
        t = np.array(inertia, dtype=float)
        if not np.allclose(t, t.T):
            raise ValueError("inertia tensor must be symmetric")
        return t
    return np.diag(np.array(inertia, dtype=float))


def load_rocket_file(path: str | Path, check_files: bool = True) -> LoadedRocket:
    """Read, validate and check a rocket file.

    Parameters
    ----------
    path : str or Path
        The rocket file (YAML).
    check_files : bool
        Also check that the data files it names exist and can be read.

    Returns
    -------
    LoadedRocket
        The validated file with the line of every key.

    Raises
    ------
    GncsimInputError
        For any problem, with the file, line and field path.
    """
    path = Path(path)
    data, lines = read_yaml_file(path, "rocket file")
    loaded = validate_rocket_data(data, lines, path)
    check_consistency(loaded, check_files=check_files)
    return loaded
