"""Load and check a rocket file, with errors that name the file, line and field.

YAML is read with ``yaml.safe_load`` semantics through the composer, so
that every key keeps its line number. Pydantic validates the structure and
types; :func:`check_consistency` then refuses physically impossible files
(dry mass above wet mass, a CG outside the body, missing motor files, ...).
Every problem becomes one :class:`~gncsim.errors.GncsimInputError`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from ..errors import GncsimInputError
from .schema import RocketFile

__all__ = ["LoadedRocket", "load_rocket_file", "parse_rocket_text", "read_yaml_with_lines", "line_of", "format_path", "check_consistency", "body_length"]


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


def format_path(path) -> str:
    """``('fins', 0, 'span')`` → ``fins[0].span``."""
    out = ""
    for p in path:
        if isinstance(p, int):
            out += f"[{p}]"
        else:
            out += ("." if out else "") + str(p)
    return out


def line_of(lines: dict, path) -> int | None:
    """Line of ``path`` or of its closest ancestor that appears in the file."""
    path = tuple(path)
    while path:
        if path in lines:
            return lines[path]
        path = path[:-1]
    return None


def _construct(node, path, lines):
    """Turn a composed YAML node into Python data, recording the line of every path."""
    if isinstance(node, yaml.MappingNode):
        out = {}
        for key_node, value_node in node.value:
            key = key_node.value
            if key in out:
                raise GncsimInputError(f"duplicate key {key!r}", line=key_node.start_mark.line + 1,
                                       field=format_path(path + (key,)))
            lines[path + (key,)] = key_node.start_mark.line + 1
            out[key] = _construct(value_node, path + (key,), lines)
        return out
    if isinstance(node, yaml.SequenceNode):
        items = []
        for k, item in enumerate(node.value):
            lines[path + (k,)] = item.start_mark.line + 1
            items.append(_construct(item, path + (k,), lines))
        return items
    # scalars: let the safe constructor resolve the tag (int, float, bool, null, timestamp, str)
    return yaml.constructor.SafeConstructor().construct_object(node, deep=True)


def read_yaml_with_lines(text: str, path: Path | str = "<yaml>") -> tuple[object, dict]:
    """YAML (safe tags only) as Python data, and the line of every key and item.

    Returns
    -------
    data : object
        The document.
    lines : dict
        ``{path tuple: 1-based line}`` for every mapping key and sequence item.

    Raises
    ------
    GncsimInputError
        On a syntax error (with its line), an empty file or a duplicate key.
    """
    path = Path(path)
    lines: dict = {}
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        raise GncsimInputError(f"YAML syntax error: {exc.problem or exc.context}", file=path,
                               line=mark.line + 1 if mark else None) from None
    except yaml.YAMLError as exc:
        raise GncsimInputError(f"YAML error: {exc}", file=path) from None
    if root is None:
        raise GncsimInputError("the file is empty", file=path)
    try:
        data = _construct(root, (), lines)
    except GncsimInputError as exc:
        raise GncsimInputError(exc.message, file=path, line=exc.line, field=exc.field) from None
    return data, lines


def parse_rocket_text(text: str, path: Path | str = "<rocket>") -> LoadedRocket:
    """Parse and validate rocket-file text (no file-system checks)."""
    path = Path(path)
    data, lines = read_yaml_with_lines(text, path)
    if not isinstance(data, dict):
        raise GncsimInputError("a rocket file must be a mapping of keys (name, body, fins, ...)", file=path, line=1)
    try:
        config = RocketFile.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = tuple(p for p in err["loc"] if not (isinstance(p, str) and (p.startswith("function-") or p in (
            "literal['apogee']", "AltitudeTrigger", "AfterTrigger", "list[float]", "list[list[float]]"))))
        msg = _message(err)
        more = len(exc.errors()) - 1
        if more > 0:
            msg += f" (and {more} more problem{'s' if more > 1 else ''})"
        raise GncsimInputError(msg, file=path, line=line_of(lines, loc), field=format_path(loc) or None) from None
    return LoadedRocket(config, path, lines)


def _message(err: dict) -> str:
    kind = err["type"]
    if kind == "extra_forbidden":
        return "unknown key (check the spelling; `gncsim schema` lists every key)"
    if kind == "missing":
        return "required key is missing"
    msg = err["msg"]
    if "input" in err and kind not in ("missing",) and not isinstance(err["input"], (dict, list)):
        msg += f", got {err['input']!r}"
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
        try:
            import numpy as np

            tensor = inertia_tensor(state.inertia)
            eig = np.linalg.eigvalsh(tensor)
        except Exception:  # pragma: no cover - shape checked by the schema
            raise err("inertia must be three numbers or a 3×3 tensor", "mass", which, "inertia") from None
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
        p = loaded.resolve(m.file)
        if not p.is_file():
            raise err(f"motor file not found: {p}", "motor", "file")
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
        total_chute_mass += p.mass
    if total_chute_mass >= dry.mass:
        raise err("parachute masses add up to more than the dry mass", "parachutes")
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
                if v is not None and not loaded.resolve(v).is_file():
                    raise err(f"drag curve file not found: {loaded.resolve(v)}", "aero", "drag_curve", key)
    aero = c.aero
    if aero.source != "datcom" and (aero.tables is not None or aero.executable is not None):
        raise err("tables and executable are for source: datcom", "aero", "source")
    if aero.tables is not None and check_files and not loaded.resolve(aero.tables).is_file():
        raise err(f"aero table file not found: {loaded.resolve(aero.tables)}", "aero", "tables")
    atm = c.environment.atmosphere
    if atm.model in ("era5", "sounding"):
        if atm.file is None:
            raise err(f"atmosphere model '{atm.model}' needs a file", "environment", "atmosphere", "file")
        if check_files and not loaded.resolve(atm.file).is_file():
            raise err(f"weather file not found: {loaded.resolve(atm.file)}", "environment", "atmosphere", "file")
        if atm.model == "era5" and c.environment.site.date is None:
            raise err("an ERA5 atmosphere needs the launch date and time", "environment", "site", "date")
    elif atm.model == "isa" and atm.file is not None:
        raise err("the ISA takes no file (set model: era5 or sounding)", "environment", "atmosphere", "file")
    if c.simulation.dt_descent < c.simulation.dt:
        raise err("dt_descent should not be smaller than dt", "simulation", "dt_descent")
    if not math.isfinite(c.environment.site.elevation):
        raise err("elevation must be finite", "environment", "site", "elevation")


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

    Raises
    ------
    GncsimInputError
        For any problem, with the file, line and field path.
    """
    path = Path(path)
    if not path.is_file():
        raise GncsimInputError("rocket file not found", file=path)
    try:
        text = path.read_text()
    except UnicodeDecodeError:
        raise GncsimInputError("rocket file is not UTF-8 text", file=path) from None
    loaded = parse_rocket_text(text, path)
    check_consistency(loaded, check_files=check_files)
    return loaded
