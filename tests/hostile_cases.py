"""Shared machinery of the hostile-input tests: run the CLI, check the refusal, enumerate the schema.

Every hostile case goes through the command line (typer's CliRunner, in process, so that a few hundred
cases run in seconds; ``test_refusals_in_a_real_process`` in tests/config/test_hostile_inputs.py runs a
sample of them in a subprocess too) and must end with exit status 2, exactly one line on stderr of the
form ``error: file:line: field.path: message``, no traceback, nothing on stdout and no file written.
"""

from __future__ import annotations

import copy
import functools
import math
import os
import sys
from dataclasses import dataclass
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
ROCKETS = ROOT / "rockets"
DATA = ROCKETS / "data"
CALISTO = ROCKETS / "calisto.yaml"
SECRET = "S3CRET-must-never-be-printed"
"""A marker put into files that are not what they are named as; it must never appear in a message."""


@dataclass
class Outcome:
    code: int
    stdout: str
    stderr: str
    exception: BaseException | None


def invoke(args, cwd: Path) -> Outcome:
    """Run ``gncsim ARGS`` in process with ``cwd`` as the working directory."""
    from typer.testing import CliRunner

    from gncsim.cli import app

    old = os.getcwd()
    os.chdir(cwd)
    try:
        r = CliRunner().invoke(app, [str(a) for a in args])
    finally:
        os.chdir(old)
    return Outcome(r.exit_code, r.stdout, r.stderr, r.exception)


def snapshot(folder: Path) -> set:
    """Every path under ``folder``, to check that a refused command wrote nothing."""
    return {p.relative_to(folder) for p in folder.rglob("*")}


def assert_refused(out: Outcome, file, line: int | None = None, field: str | None = None, *,
                   before: set | None = None, folder: Path | None = None, absent: tuple[str, ...] = (SECRET,)) -> str:
    """Check the promise for bad input and return the message line.

    ``file`` must open the message; ``line`` (if given) must follow it; ``field`` (if given) must be the
    field path right after the location. ``absent`` are strings that must not appear anywhere.
    """
    assert out.exception is None or isinstance(out.exception, SystemExit), repr(out.exception)
    assert out.code == 2, (out.code, out.stdout, out.stderr)
    assert "Traceback" not in out.stderr + out.stdout
    lines = [x for x in out.stderr.splitlines() if x.strip()]
    assert len(lines) == 1, out.stderr
    msg = lines[0]
    assert out.stdout.strip() == "", out.stdout
    prefix = f"error: {file}:"
    assert msg.startswith(prefix) or msg == f"error: {file}" or msg.startswith(f"error: {file}: "), (msg, prefix)
    if line is not None:
        assert msg.startswith(f"error: {file}:{line}: "), (msg, line)
    if field is not None:
        rest = msg[len(f"error: {file}:"):]
        if line is not None:
            rest = rest[len(f"{line}: "):]
        else:
            rest = rest.split(": ", 1)[1] if rest[:1].isdigit() else rest.lstrip()
        assert rest.startswith(f"{field}: "), (msg, field)
    for s in absent:
        assert s not in msg, msg
    if before is not None:
        assert snapshot(folder) == before, "a refused command wrote files"
    return msg


# ----------------------------------------------------------------------------- rocket files


_FAST_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_FAST_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


@functools.lru_cache(maxsize=None)
def _load(path: Path):
    return yaml.load(path.read_text(), Loader=_FAST_LOADER)


def calisto_data() -> dict:
    """Calisto's rocket file as data, with absolute data paths."""
    data = copy.deepcopy(_load(CALISTO))
    data["motor"]["file"] = str(DATA / data["motor"]["file"].removeprefix("data/"))
    for key in ("power_off", "power_on"):
        data["aero"]["drag_curve"][key] = str(DATA / data["aero"]["drag_curve"][key].removeprefix("data/"))
    return data


def dump(data) -> str:
    return yaml.dump(data, Dumper=_FAST_DUMPER, sort_keys=False, default_flow_style=False, allow_unicode=True)


def key_lines(text: str) -> dict:
    """``{path: line}`` of every key and item of a YAML text (1-based lines)."""
    out: dict = {}

    def walk(node, path):
        if isinstance(node, yaml.MappingNode):
            for k, v in node.value:
                out[path + (k.value,)] = k.start_mark.line + 1
                walk(v, path + (k.value,))
        elif isinstance(node, yaml.SequenceNode):
            for i, v in enumerate(node.value):
                out[path + (i,)] = v.start_mark.line + 1
                walk(v, path + (i,))

    walk(yaml.compose(text, Loader=_FAST_LOADER), ())
    return out


def field_name(path) -> str:
    s = ""
    for p in path:
        s += f"[{p}]" if isinstance(p, int) else ("." if s else "") + p
    return s


def set_path(data, path, value, min_items: dict | None = None):
    """Put ``value`` at ``path`` in ``data``, creating mappings and lists on the way."""
    node = data
    for k, key in enumerate(path[:-1]):
        nxt = path[k + 1]
        if isinstance(key, int):
            while len(node) <= key:
                node.append({} if not isinstance(nxt, int) else [])
            if not isinstance(node[key], (dict, list)):
                node[key] = {} if not isinstance(nxt, int) else []
            node = node[key]
        else:
            if not isinstance(node.get(key), (dict, list)) or (isinstance(nxt, int) != isinstance(node.get(key), list)):
                node[key] = [] if isinstance(nxt, int) else {}
            node = node[key]
    last = path[-1]
    if isinstance(last, int):
        n = (min_items or {}).get(path[:-1], 1)
        node[:] = [value] * max(n, last + 1)
    else:
        node[last] = value
    return data


@dataclass(frozen=True)
class NumberField:
    """A number of the rocket-file schema: its path, JSON type and bounds."""

    path: tuple
    kind: str  # "number" or "integer"
    minimum: float | None
    maximum: float | None
    exclusive_minimum: float | None
    exclusive_maximum: float | None
    min_items: int = 1  # of its list, when the path ends in a list index
    setup: tuple = ()  # (path, value) pairs the field needs around it: a union member's minimal valid form

    def accepts(self, v) -> bool:
        if isinstance(v, float) and not math.isfinite(v):
            return False
        if self.kind == "integer" and not (isinstance(v, int) and not isinstance(v, bool)):
            return False
        if self.minimum is not None and v < self.minimum:
            return False
        if self.maximum is not None and v > self.maximum:
            return False
        if self.exclusive_minimum is not None and v <= self.exclusive_minimum:
            return False
        if self.exclusive_maximum is not None and v >= self.exclusive_maximum:
            return False
        return True

    @property
    def reported_path(self) -> tuple:
        """Where the error is reported: a principal/tensor inertia at the inertia field, a list item at its index."""
        if self.path[0] == "mass" and "inertia" in self.path:
            return self.path[: self.path.index("inertia") + 1]
        return self.path

    def __str__(self) -> str:
        return field_name(self.path)


def number_fields(model=None) -> list[NumberField]:
    """Every number and integer of the rocket-file schema, walked from its JSON Schema.

    Lists of objects are entered at index 0; mappings of objects at the key ``wet_mass``; of a union,
    every member is walked (the trigger's altitude and after, inertia as a principal list).
    """
    from gncsim.config.schema import RocketFile

    schema = (model or RocketFile).model_json_schema()
    defs = schema.get("$defs", {})
    out: list[NumberField] = []
    seen = set()

    def resolve(s):
        while "$ref" in s:
            s = defs[s["$ref"].split("/")[-1]]
        return s

    def walk(s, path, min_items=1, setup=()):
        s = resolve(s)
        for key in ("anyOf", "oneOf"):
            if key in s:
                members = [m for m in s[key] if resolve(m).get("type") != "null"]
                if path and path[-1] == "inertia":
                    members = members[:1]  # the principal form; the tensor form is tested by hand
                for m in members:
                    tag = resolve(m).get("properties", {}).get("type", {}).get("const")
                    walk(m, path, min_items, setup + ((path, MINIMAL_MEMBERS[tag]),) if tag else setup)
                return
        t = s.get("type")
        if t == "object":
            for name, sub in s.get("properties", {}).items():
                walk(sub, path + (name,), 1, setup)
            extra = s.get("additionalProperties")
            if isinstance(extra, dict) and extra:
                walk(extra, path + ("wet_mass",), 1, setup)
        elif t == "array":
            walk(s.get("items", {}), path + (0,), s.get("minItems", 1), setup)
        elif t in ("number", "integer") and path not in seen:
            seen.add(path)
            out.append(NumberField(path, t, s.get("minimum"), s.get("maximum"), s.get("exclusiveMinimum"),
                                   s.get("exclusiveMaximum"), min_items, setup))

    walk(schema, ())
    return out


def calisto_sensors_data() -> dict:
    """rockets/calisto_sensors.yaml (Calisto with its sensors and navigation) as data, with absolute data paths."""
    data = calisto_data()
    extra = _load(ROCKETS / "calisto_sensors.yaml")
    data.update({k: copy.deepcopy(extra[k]) for k in ("sensors", "navigation")})
    return data


#: A minimal valid form of each member of the actuator and controller unions (by their ``type``).
MINIMAL_MEMBERS = {
    "fin_servos": {"type": "fin_servos"},
    "tvc": {"type": "tvc"},
    "reaction_wheel": {"type": "reaction_wheel", "inertia": 1e-3, "max_torque": 0.1, "max_speed": 100.0},
    "rcs": {"type": "rcs", "thrusters": [{"position": [1.0, 0.05, 0.0], "direction": [0, 0, 1], "thrust": 1.0}]},
    "pid": {"type": "pid", "loops": [{"axis": "roll", "signal": "roll_rate"}]},
    "lqr": {"type": "lqr", "states": ["roll_rate"], "axes": ["roll"], "A": [[-1.0]], "B": [[1.0]], "Q": [[1.0]],
            "R": [[1.0]]},
    "lti": {"type": "lti", "inputs_from": ["roll_rate"], "axes": ["roll"], "num": [1.0], "den": [1.0, 1.0]},
    "scheduled": {"type": "scheduled", "schedule": {
        "accumulated_velocity_total_mps": 300.0, "states": ["roll_rate"], "axes": ["roll"],
        "breakpoints": [{"velocity_fraction": 0.0, "x_ref": [0.0], "u_ref": [0.0], "K": [[0.01]]}]}},
    "python": {"type": "python", "python": "tests.gnc.controllers.flight_code:RollDamper"},
}


def rocket_with(field: NumberField, value) -> dict:
    """Calisto's data with ``value`` at ``field`` (and what the field needs around it)."""
    data = calisto_sensors_data() if field.path[0] in ("sensors", "navigation") else calisto_data()
    for path, member in field.setup:
        set_path(data, path, copy.deepcopy(member))
    min_items = {field.path[:-1]: field.min_items} if isinstance(field.path[-1], int) else None
    if field.path[0] == "mass" and "inertia" in field.path:
        base = list(data["mass"][field.path[1]]["inertia"])
        base[field.path[-1]] = value
        data["mass"][field.path[1]]["inertia"] = base
        return data
    return set_path(data, field.path, value, min_items)


def python_exe() -> str:
    return sys.executable


# ----------------------------------------------------------------------------- data files

FILE_KINDS = ("missing", "directory", "/dev/null", "/dev/zero", "huge", "empty", "binary", "not utf-8", "another file")
"""Ways a path named as a data file can fail to be one."""
AT_THE_FIELD = {"missing", "directory", "/dev/null", "/dev/zero", "huge"}
"""Kinds refused at the rocket-file field that names the file (the others in the data file itself)."""


def bad_file(kind: str, folder: Path, suffix: str, limit: int | None = None) -> Path:
    """A path of ``kind`` (see :data:`FILE_KINDS`) with ``suffix``; ``limit`` is the size limit of "huge"."""
    from gncsim.textfile import MAX_TEXT_BYTES

    if kind in ("/dev/null", "/dev/zero"):
        return Path(kind)
    path = folder / f"bad_{kind.replace(' ', '_').replace('-', '_')}{suffix}"
    if kind == "missing":
        return path
    if kind == "directory":
        path.mkdir()
    elif kind == "huge":
        with path.open("wb") as f:  # sparse: no disk space used
            f.truncate((limit or MAX_TEXT_BYTES) + 1)
    elif kind == "empty":
        path.write_bytes(b"")
    elif kind == "binary":
        path.write_bytes(b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR" + bytes(range(256)))
    elif kind == "not utf-8":
        path.write_bytes(b"0,1\n0.5,\xff\xfe\n")
    elif kind == "another file":
        path.write_text(f"root:x:0:0:{SECRET}:/root:/bin/bash\ndaemon:x:1:1:{SECRET}:/usr/sbin:/usr/sbin/nologin\n")
    return path


def write_rocket(folder: Path, data: dict, name: str = "rocket.yaml") -> tuple[Path, dict]:
    """Write rocket data; return the path and the line of every key."""
    text = dump(data)
    path = folder / name
    path.write_text(text)
    return path, key_lines(text)


def ndrt_data() -> dict:
    """The NDRT 2020 rocket file (ERA5 weather) as data, with absolute data paths."""
    data = copy.deepcopy(_load(ROCKETS / "ndrt_2020.yaml"))
    data["motor"]["file"] = str(DATA / data["motor"]["file"].removeprefix("data/"))
    data["environment"]["atmosphere"]["file"] = str(DATA / data["environment"]["atmosphere"]["file"].removeprefix("data/"))
    return data


def refuse_validate(folder: Path, data: dict, file_kind: str | None, bad: Path, field: tuple, line_in_data=None):
    """Validate rocket ``data`` that names ``bad`` at ``field`` and check the refusal.

    A file-level problem (:data:`AT_THE_FIELD`) must be reported at the rocket file's line of ``field``;
    any other at the data file (and at ``line_in_data`` when given).
    """
    rocket, lines = write_rocket(folder, data)
    work = folder / "work"
    work.mkdir(exist_ok=True)
    before = snapshot(work)
    out = invoke(["validate", rocket], cwd=work)
    if file_kind in AT_THE_FIELD:
        msg = assert_refused(out, rocket, lines[field], field_name(field), before=before, folder=work)
        assert str(bad) in msg
        if file_kind == "huge":
            assert "limit" in msg
    else:
        msg = assert_refused(out, bad, line_in_data, None, before=before, folder=work)
    return msg
