"""From an OpenRocket design to a gncsim rocket file.

:func:`import_design` reads an .ork file and returns the rocket file as a
mapping with comments (:class:`ImportResult`), the data files to write
beside it (the thrust curve) and what was approximated or dropped. The
mapping follows the schema of :mod:`gncsim.config.schema`:

* body: the reference diameter is OpenRocket's (the largest body radius);
  the nose cone maps to the schema's shape of the same profile; the last
  transition, if it is the aft end, is the boat tail; body tubes and inner
  transitions between them form the tube (a change of diameter along the
  tube is listed as approximated);
* fins: trapezoidal sets map one to one; elliptical and free-form sets
  become the trapezoid with the same span, root chord, area and
  chord-weighted quarter-chord station (the subsonic Barrowman CP), with a
  warning;
* mass: :mod:`gncsim.openrocket.mass` for the components, plus the motor
  (its mass from ``--motor`` RASP file, else from the stored simulation), or
  the stored simulation's first and last data points;
* motor: the thrust curve from ``--motor`` or from the stored ``Thrust`` column;
* recovery: parachutes and streamers, in deployment order;
* environment: the chosen stored simulation's launch conditions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import GncsimInputError
from .components import FIN_KINDS, RocketDesign, read_components
from .mass import MassPoint, combine, component_mass, fin_planform, motor_mass_point, structure_mass
from .reader import OrkDocument, read_ork
from .stored_simulation import StoredSimulation, read_simulations, select_simulation
from .yaml_writer import Commented, dump_yaml

__all__ = ["ImportResult", "import_design", "equivalent_trapezoid", "NOSE_SHAPE_MAP", "OPENROCKET_DEFAULT_CD"]

#: OpenRocket nose shape → (schema shape, note).
NOSE_SHAPE_MAP = {"conical": "conical", "ogive": "tangent_ogive", "ellipsoid": "elliptical", "power": "power",
                  "parabolic": "parabolic", "haack": "haack"}
#: The canopy Cd OpenRocket uses when a parachute's Cd is 'auto'.
OPENROCKET_DEFAULT_CD = 0.8


@dataclass
class ImportResult:
    """An imported rocket file.

    Attributes
    ----------
    rocket : dict
        The rocket file as a mapping (values may be :class:`Commented`).
    header : list of str
        Comment lines for the top of the file.
    data_files : dict
        File name → bytes to write beside the rocket file (a copy of ``--motor`` or
        the thrust curve taken from the stored simulation).
    warnings, dropped : list of str
        Approximations, and components or settings that were left out.
    design : RocketDesign
    simulation : StoredSimulation or None
    """

    rocket: dict
    header: list
    data_files: dict
    design: RocketDesign
    simulation: StoredSimulation | None
    warnings: list = field(default_factory=list)
    dropped: list = field(default_factory=list)

    def text(self) -> str:
        """The commented YAML text."""
        notes = list(self.header)
        if self.warnings:
            notes += ["", "Approximations:"] + [f"- {w}" for w in self.warnings]
        if self.dropped:
            notes += ["", "Not imported:"] + [f"- {d}" for d in self.dropped]
        return dump_yaml(self.rocket, notes)

    def write(self, path: str | Path) -> list[Path]:
        """Write the rocket file and its data files beside it; returns the paths written."""
        path = Path(path)
        text = self.text()
        path.parent.mkdir(parents=True, exist_ok=True)
        written = []
        for name, data in self.data_files.items():
            p = path.parent / name
            p.write_bytes(data)
            written.append(p)
        path.write_text(text)
        written.append(path)
        return written


def _r(x: float, digits: int = 12) -> float:
    """A float rounded to ``digits`` significant digits (clean numbers in the file)."""
    x = float(x)
    if x == 0 or not math.isfinite(x):
        return x
    return float(f"{x:.{digits}g}")


def equivalent_trapezoid(c) -> dict:
    """The trapezoid with the same span, root chord, area and Barrowman CP station as fin set ``c``.

    The CP of a fin (subsonic Barrowman) is the chord-weighted quarter-chord
    station ``x_cp = ∫ (x_le + c/4) c dy / A``. The trapezoid keeps the span
    ``h`` and the root chord ``c_r`` (its tip is ``2A/h − c_r``, or 0 with a
    root of ``2A/h`` if that is negative) and takes the sweep that gives the
    same ``x_cp``.
    """
    y, le, te = fin_planform(c, n=4000)
    h = c.values["height"]
    dy = h / len(y)
    chord = np.clip(te - le, 0.0, None)
    area = float(chord.sum() * dy)
    xcp = float(((le + chord / 4) * chord).sum() * dy / area)
    if c.kind == "freeformfinset":
        on_root = [x for x, yv in c.fin_points if yv == 0.0]
        root = max(on_root) - min(on_root) if len(on_root) >= 2 else float(chord[0])
    else:
        root = c.values["rootchord"]
    tip = 2 * area / h - root
    if tip < 0:
        root, tip = 2 * area / h, 0.0
    eta = (np.arange(4000) + 0.5) / 4000
    ct = root + (tip - root) * eta
    a_coef = float((eta * ct).sum() / 4000) * h       # ∫ η c dy
    b_coef = float((ct * ct).sum() / 4000) * h / 4    # ∫ c²/4 dy
    sweep = (xcp * area - b_coef) / a_coef
    return {"root_chord": root, "tip_chord": tip, "sweep_length": max(sweep, 0.0), "area": area, "xcp": xcp}


def _eng_masses(path: Path) -> tuple[float, float] | None:
    """(propellant, total) kg from a RASP header, or None."""
    try:
        for raw in path.read_text(errors="replace").splitlines():
            line = raw.split(";", 1)[0].strip()
            if line:
                parts = line.split()
                prop, total = float(parts[4]), float(parts[5])
                return (prop, total) if 0 < prop <= total else None
    except (IndexError, ValueError, OSError):
        return None
    return None


def _thrust_from_simulation(doc: OrkDocument, sim: StoredSimulation) -> tuple[np.ndarray, np.ndarray]:
    t, f = sim.column("Time"), sim.column("Thrust")
    ok = np.isfinite(t) & np.isfinite(f)
    t, f = t[ok], np.clip(f[ok], 0.0, None)
    keep = np.concatenate([[True], np.diff(t) > 1e-9])
    t, f = t[keep], f[keep]
    burning = np.nonzero(f > 0)[0]
    if len(burning) == 0:
        raise doc.error("the stored simulation has no thrust; give the motor with --motor FILE", field="motor")
    end = min(burning[-1] + 1, len(t) - 1)  # keep the first zero after burnout
    t, f = t[: end + 1].copy(), f[: end + 1].copy()
    if t[0] > 0:
        t, f = np.insert(t, 0, 0.0), np.insert(f, 0, f[0])
    return t, f


def _body(design: RocketDesign, warnings: list) -> tuple[dict, float]:
    body = design.body
    radius = design.reference_radius
    nose = body[0]
    shape = nose.text.get("shape", "conical")
    param = nose.get("shapeparameter")
    if shape not in NOSE_SHAPE_MAP:
        raise GncsimInputError(f"nosecone {nose.name!r}: unknown shape {shape!r}", file=design.document.path,
                               line=nose.line)
    mapped = NOSE_SHAPE_MAP[shape]
    nose_out = {"shape": mapped, "length": _r(nose.length)}
    if shape == "ogive":
        if param < 1e-3:
            nose_out["shape"] = "conical"
        elif abs(param - 1.0) > 1e-9:
            warnings.append(f"nose cone {nose.name!r}: a secant ogive (OpenRocket shape parameter {param:g}) is "
                            f"modelled as the tangent ogive of the same length")
    elif shape == "haack":
        nose_out["shape"] = "von_karman" if param == 0 else "haack"
        if param != 0:
            nose_out["shape_parameter"] = _r(param)
    elif shape in ("power", "parabolic"):
        if param <= 0:
            raise GncsimInputError(f"nosecone {nose.name!r}: {shape} shape parameter must be above 0 for gncsim",
                                   file=design.document.path, line=nose.line)
        nose_out["shape_parameter"] = _r(param)
    if nose.text.get("isflipped") == "true":
        raise GncsimInputError(f"nosecone {nose.name!r} is flipped (a tail cone); not supported",
                               file=design.document.path, line=nose.line)
    if abs(nose.aft_radius - radius) > 1e-9:
        warnings.append(f"nose cone {nose.name!r}: its base radius {nose.aft_radius:g} m differs from the reference "
                        f"radius {radius:g} m; it is modelled at the reference radius")
    tail = None
    rest = body[1:]
    last = rest[-1] if rest else None
    if last is not None and last.kind == "transition":
        tail = {"length": _r(last.length), "aft_diameter": _r(2 * last.aft_radius)}
        if last.text.get("shape", "conical") != "conical":
            warnings.append(f"transition {last.name!r}: {last.text['shape']} profile modelled as a conical boat tail")
        if abs(last.fore_radius - radius) > 1e-9:
            warnings.append(f"transition {last.name!r}: its fore radius {last.fore_radius:g} m differs from the "
                            f"reference radius {radius:g} m; the boat tail starts at the reference diameter")
        rest = rest[:-1]
    if not rest:
        raise GncsimInputError("the body has no tube behind the nose cone", file=design.document.path,
                               line=body[0].line)
    for c in rest:
        radii = {c.fore_radius, c.aft_radius}
        if any(abs(r - radius) > 1e-9 for r in radii):
            warnings.append(f"{c.kind} {c.name!r} (stations {c.station:.4g}–{c.aft:.4g} m, radius "
                            f"{'–'.join(f'{r:g}' for r in sorted(radii))} m) is modelled at the reference diameter "
                            f"{2 * radius:g} m: gncsim's body has one diameter; its drag and lift are approximate "
                            f"(its mass is exact)")
    tube_length = rest[-1].aft - rest[0].station
    out = {"diameter": Commented(_r(2 * radius), "OpenRocket's reference: the largest body diameter"),
           "nose": nose_out, "tube_length": Commented(_r(tube_length),
                                                       f"stations {rest[0].station:.6g} to {rest[-1].aft:.6g} m: "
                                                       + ", ".join(f"{c.kind} {c.name!r}" for c in rest))}
    if tail:
        out["tail"] = tail
    return out, radius


def _fins(design: RocketDesign, warnings: list) -> list:
    out = []
    for k, c in enumerate(design.of_kind(*FIN_KINDS)):
        name = c.name or f"fins{k}"
        entry = {"name": name, "count": int(c.values["fincount"])}
        if c.kind == "trapezoidfinset":
            sweep = c.get("sweeplength")
            entry.update(root_chord=_r(c.values["rootchord"]), tip_chord=_r(c.values["tipchord"]),
                         span=_r(c.values["height"]), sweep_length=_r(sweep))
            note = "trapezoidal fin set, as in the file"
        else:
            eq = equivalent_trapezoid(c)
            entry.update(root_chord=_r(eq["root_chord"], 9), tip_chord=_r(eq["tip_chord"], 9),
                         span=_r(c.values["height"]), sweep_length=_r(eq["sweep_length"], 9))
            kind = "elliptical" if c.kind == "ellipticalfinset" else "free-form"
            note = (f"{kind} fin set as the trapezoid of the same span, area ({eq['area']:.6g} m²) and CP "
                    f"({eq['xcp']:.6g} m aft of the root LE)")
            warnings.append(f"fin set {name!r}: {kind} planform approximated by the equivalent trapezoid (same span, "
                            f"root chord, area and Barrowman CP)")
        if c.get("tabheight") > 0 and c.get("tablength") > 0:
            warnings.append(f"fin set {name!r}: fin tabs count in the mass but not in the aerodynamics")
        if c.get("filletradius") > 0:
            warnings.append(f"fin set {name!r}: fillets count in the mass but not in the aerodynamics")
        profile = {"square": "square", "rounded": "rounded", "airfoil": "airfoil"}.get(c.text.get("crosssection"),
                                                                                       "square")
        entry.update(thickness=_r(c.values["thickness"]), profile=profile, station=_r(c.station),
                     theta_deg=_r(c.get("rotation")), cant_deg=_r(c.get("cant")))
        if abs(entry["cant_deg"]) > 15:
            raise GncsimInputError(f"fin set {name!r}: cant {entry['cant_deg']:g}° is beyond gncsim's ±15°",
                                   file=design.document.path, line=c.line)
        out.append(Commented(entry, note))
    return out


def _recovery(design: RocketDesign, warnings: list, dropped: list) -> list:
    chutes = []
    for c in design.of_kind("parachute", "streamer"):
        event = c.text.get("deployevent", "ejection")
        delay = c.get("deploydelay")
        if "cd" in c.values:
            cd = c.values["cd"]
        else:
            cd = OPENROCKET_DEFAULT_CD
            warnings.append(f"{c.kind} {c.name!r}: Cd 'auto' taken as {cd:g}")
        if event == "apogee":
            trigger, order = "apogee", (0, 0.0)
        elif event == "altitude":
            trigger, order = {"altitude": _r(c.get("deployaltitude"))}, (1, -c.get("deployaltitude"))
            if trigger["altitude"] <= 0:
                dropped.append(f"{c.kind} {c.name!r}: deploys at altitude 0; left out")
                continue
        elif event == "ejection":
            trigger, order = "apogee", (0, 0.0)
            warnings.append(f"{c.kind} {c.name!r}: deploys at the motor's ejection charge; gncsim deploys it at "
                            f"apogee (the ejection delay is meant to fall there)")
        else:
            dropped.append(f"{c.kind} {c.name!r}: deployment event {event!r} has no gncsim equivalent; left out")
            continue
        mass = c.values.get("overridemass", component_mass(c).mass)
        entry = {"name": c.name}
        if c.kind == "parachute":
            entry.update(cd=_r(cd), diameter=_r(c.values["diameter"]))
            note = f"parachute, deploys on {event}"
        else:
            area = c.values["striplength"] * c.values["stripwidth"]
            entry["cd_area"] = _r(cd * area)
            note = f"streamer {c.values['striplength']:g} × {c.values['stripwidth']:g} m, Cd {cd:g}"
        entry.update(mass=_r(mass), trigger=trigger, delay=_r(delay))
        chutes.append((order, Commented(entry, note)))
    chutes.sort(key=lambda p: p[0])
    if len(chutes) > 4:
        for _, extra in chutes[4:]:
            dropped.append(f"recovery device {extra.value['name']!r}: gncsim takes at most four; left out")
        chutes = chutes[:4]
    return [c for _, c in chutes]


def _first_last(sim: StoredSimulation, name: str) -> tuple[float, float]:
    col = sim.column(name)
    col = col[np.isfinite(col)]
    return float(col[0]), float(col[-1])


def _mass_section(design, sim, motor_file, from_simulation, doc, warnings, dropped):
    mount = design.motor_mounts()[0]
    motor_aft = mount.aft + mount.motor.overhang
    if from_simulation:
        needed = ("Mass", "CG location", "Longitudinal moment of inertia", "Rotational moment of inertia")
        if sim is None or not sim.has(*needed):
            raise doc.error("--mass-from-simulation needs a stored simulation with Mass, CG location and both "
                            "moments of inertia", field="mass")
        states = []
        for pick in (0, -1):
            vals = [_first_last(sim, n)[pick] for n in needed]
            states.append(MassPoint(vals[0], vals[1], vals[3], vals[2]))
        wet, dry = states
        note = (f"OpenRocket's stored simulation {sim.index} ({sim.name!r}): first data point (wet) and last "
                f"(dry)")
        return wet, dry, note, motor_aft
    structure = structure_mass(design)
    if structure.mass <= 0:
        raise doc.error("the components have no mass (no materials and no overrides); use --mass-from-simulation",
                        field="mass")
    masses = _eng_masses(motor_file) if motor_file is not None and motor_file.suffix.lower() == ".eng" else None
    if masses is not None:
        propellant, loaded = masses
        source = f"motor {motor_file.name}: propellant {propellant:g} kg, loaded {loaded:g} kg (RASP header)"
    elif sim is not None and sim.has("Motor mass"):
        loaded, burnt = _first_last(sim, "Motor mass")
        propellant = loaded - burnt
        source = f"motor mass {loaded:g} kg loaded, {burnt:g} kg burnt out (stored simulation's Motor mass column)"
    elif sim is not None and sim.has("Propellant mass", "Mass"):
        propellant = _first_last(sim, "Propellant mass")[0]
        casing = _first_last(sim, "Mass")[1] - structure.mass
        if casing <= 0:
            raise doc.error("cannot infer the motor casing mass from the stored simulation; give --motor FILE.eng",
                            field="motor")
        loaded = propellant + casing
        source = (f"propellant {propellant:g} kg (stored Propellant mass column); casing {casing:g} kg = the stored "
                  f"burnout mass minus the components")
        warnings.append("motor casing mass inferred from the stored simulation (burnout mass minus the components); "
                        "give --motor FILE.eng for the motor's own masses")
    else:
        raise doc.error("no motor mass: give --motor FILE.eng (RASP), or store a simulation in OpenRocket",
                        field="motor")
    if propellant <= 0 or loaded <= propellant:
        raise doc.error(f"motor masses are inconsistent (propellant {propellant:g} kg, loaded {loaded:g} kg)",
                        field="motor")
    wet = combine([structure, motor_mass_point(design, loaded)])
    dry = combine([structure, motor_mass_point(design, loaded - propellant)])
    note = (f"computed as OpenRocket does: components {structure.mass:.6g} kg (CG {structure.cg:.6g} m) "
            f"plus the {mount.motor.designation} in {mount.kind} {mount.name!r}, aft end at {motor_aft:.6g} m; "
            f"{source}")
    return wet, dry, note, motor_aft


def _state(p: MassPoint) -> dict:
    return {"mass": _r(p.mass, 10), "cg": _r(p.cg, 10), "inertia": [_r(p.ixx, 8), _r(p.iyy, 8), _r(p.iyy, 8)]}


def _wind(cond: dict, warnings: list) -> tuple[float, float, float | None]:
    """(speed m/s, turbulence intensity, from-direction rad or None) of OpenRocket's wind.

    Documents up to 1.9 give ``windaverage``, ``windturbulence`` (σ/mean) and
    ``winddirection``; newer ones a ``<wind model="average">`` with ``speed``,
    ``direction`` and ``standarddeviation``, or a ``multilevel`` profile. As
    OpenRocket's loader reads them, directions are radians, the direction the
    wind comes from, clockwise from North.
    """
    model = cond.get("wind.model")
    if model == "multilevel" and cond.get("wind.levels"):
        levels = cond["wind.levels"]
        alt, speed, direction, std = levels[0]
        warnings.append(f"OpenRocket's multi-level wind ({len(levels)} levels) is flown as its lowest level "
                        f"({speed:g} m/s at {alt:g} m), constant with height")
        return speed, (std / speed if speed > 0 else 0.0), direction
    if model == "average":
        speed = cond.get("wind.speed", 0.0)
        std = cond.get("wind.standarddeviation", 0.0)
        return speed, (std / speed if speed > 0 else 0.0), cond.get("wind.direction")
    return cond.get("windaverage", 0.0), cond.get("windturbulence", 0.0), cond.get("winddirection")


def _environment(design, sim, radius, motor_aft, warnings, dropped) -> dict:
    cond = sim.conditions if sim is not None else {}
    if str(cond.get("launchintowind", "false")).lower() == "true":
        warnings.append("OpenRocket launches this simulation into the wind; the rail keeps the stored direction")
    rail = {"length": _r(cond.get("launchrodlength", 1.0)),
            "elevation_deg": _r(90.0 - cond.get("launchrodangle", 0.0)),
            "azimuth_deg": _r(cond.get("launchroddirection", 0.0) % 360.0)}
    if sim is None:
        warnings.append("no stored simulation: launch conditions are OpenRocket's defaults (1 m vertical rod, ISA, "
                        "no wind)")
    guides = design.of_kind("launchlug", "railbutton")
    note = "OpenRocket's launch rod: the rocket is free after travelling its length"
    if guides:
        upper = min(guides, key=lambda c: c.station)
        station = upper.aft if upper.kind == "launchlug" else upper.station + upper.length / 2
        if rail["length"] > motor_aft - station:
            rail["button_station"] = _r(station)
            note = f"upper guide: {upper.kind} {upper.name!r}"
        else:
            warnings.append(f"{upper.kind} {upper.name!r} at {station:.4g} m: the launch rod ({rail['length']:g} m) "
                            f"is shorter than the distance to the nozzle; the button station is not used")
    env = {"site": {"latitude": _r(cond.get("launchlatitude", 28.61)), "longitude": _r(cond.get("launchlongitude", -80.6)),
                    "elevation": _r(cond.get("launchaltitude", 0.0))},
           "rail": Commented(rail, note)}
    model = cond.get("atmosphere", "isa")
    if model != "isa":
        warnings.append(f"atmosphere model {model!r} (with its base temperature and pressure) is flown as the ISA")
    env["atmosphere"] = {"model": "isa"}
    speed, turb, direction = _wind(cond, warnings)
    wind = {"speed": _r(speed), "reference_height": 10.0, "shear_exponent": 0.0}
    if direction is not None:
        frm = _r(math.degrees(direction) % 360.0)
        toward = _r((-90.0 - frm) % 360.0)
        wind["direction_deg"] = toward if toward < 360.0 else 0.0
        wnote = f"OpenRocket's average wind, from {frm:g}° (clockwise from North), constant with height"
    else:
        wind["direction_deg"] = 0.0
        wnote = "OpenRocket's average wind, constant with height; the file gives no direction: blowing toward East"
        if speed > 0:
            warnings.append("the stored simulation gives no wind direction; the wind is taken as blowing toward East")
    if speed > 0 and turb > 0:
        wind["turbulence"] = {"intensity": _r(turb), "seed": 1}
    env["wind"] = Commented(wind, wnote)
    if sim is not None and sim.has("Gravitational acceleration"):
        g = sim.column("Gravitational acceleration")
        g = g[np.isfinite(g)]
        if len(g) and g[0] > 0:
            env["gravity"] = Commented(_r(float(g[0]), 8), "OpenRocket's gravity at the launch site (stored simulation)")
    return env


def import_design(path: str | Path, *, simulation: int | None = None, motor_file: str | Path | None = None,
                  mass_from_simulation: bool = False, motor_out_name: str | None = None) -> ImportResult:
    """Read an .ork design and map it to a gncsim rocket file.

    Parameters
    ----------
    path : path
        The .ork file (plain XML or ZIP).
    simulation : int, optional
        1-based stored simulation for the launch conditions, thrust and masses (default: the first).
    motor_file : path, optional
        A RASP .eng or time,thrust CSV file for the motor (copied beside the rocket file).
    mass_from_simulation : bool
        Take wet and dry mass, CG and inertia from the stored simulation's first and last data points
        instead of computing them from the components. A file written by ``gncsim export`` always does.
    motor_out_name : str, optional
        Name of the thrust-curve file written beside the rocket file (default: the .ork file's stem
        + ``_thrust.csv``, or the ``--motor`` file's name).

    Raises
    ------
    GncsimInputError
        For anything that cannot be read or represented.
    """
    doc = read_ork(path)
    sims = read_simulations(doc)
    sim = select_simulation(doc, sims, simulation)
    design = read_components(doc, config_id=sim.config_id if sim is not None and sim.config_id else None)
    warnings = list(doc.warnings)
    dropped = list(design.dropped)
    written_by_gncsim = doc.creator.startswith("gncsim")
    if written_by_gncsim:
        mass_from_simulation = True
    mount = design.motor_mounts()[0]
    motor = mount.motor
    data_files = {}
    stem = Path(path).stem
    if motor_file is not None:
        motor_file = Path(motor_file)
        if not motor_file.is_file():
            raise GncsimInputError("motor file not found", file=motor_file, field="motor")
        from ..vehicle.motor import load_thrust_curve

        load_thrust_curve(motor_file)  # refuse a bad file before writing anything
        name = motor_out_name or motor_file.name
        data_files[name] = motor_file.read_bytes()
        motor_note = f"{motor.manufacturer} {motor.designation}".strip() + f": thrust curve from {motor_file.name}"
    else:
        if sim is None or not sim.has("Time", "Thrust"):
            raise doc.error(f"no thrust curve for the {motor.designation}: give --motor FILE (.eng or CSV); the file "
                            f"stores no simulation with a Thrust column", field="motor")
        t, f = _thrust_from_simulation(doc, sim)
        name = motor_out_name or f"{stem}_thrust.csv"
        rows = "".join(f"{ti!r},{fi!r}\n" for ti, fi in zip(t.tolist(), f.tolist()))
        data_files[name] = (f"time_s,thrust_n\n{rows}").encode()
        motor_note = (f"{motor.manufacturer} {motor.designation}".strip() + f": thrust curve from the stored "
                      f"simulation {sim.index}'s Thrust column")
        if not written_by_gncsim:
            warnings.append(f"motor {motor.designation}: thrust taken from the stored simulation's Thrust column "
                            f"(sampled at its time steps); give --motor FILE for the motor's own curve")
    if motor.ignition_event not in ("automatic", "launch") or motor.ignition_delay > 0:
        warnings.append(f"motor ignition {motor.ignition_event!r} + {motor.ignition_delay:g} s: gncsim ignites it "
                        f"at launch + the delay")
    body, radius = _body(design, warnings)
    fins = _fins(design, warnings)
    wet, dry, mass_note, motor_aft = _mass_section(design, sim, motor_file, mass_from_simulation, doc, warnings,
                                                   dropped)
    chutes = _recovery(design, warnings, dropped)
    if not chutes:
        warnings.append("no recovery device: the rocket falls ballistically after apogee")
    if written_by_gncsim:
        description = design.comment
    else:
        description = f"Imported from {Path(path).name} ({doc.creator or 'OpenRocket'}, document {doc.version})"
        if design.designer:
            description += f"; designer {design.designer}"
        if design.comment:
            description += f". {design.comment}"
    rocket = {
        "name": design.name,
        "description": description,
        "body": body,
        "fins": fins,
        "mass": Commented({"wet": _state(wet), "dry": _state(dry)},
                          "[roll, pitch, yaw] inertia about the CG, kg m^2; " + mass_note),
        "motor": Commented({"file": name, "propellant_mass": _r(wet.mass - dry.mass, 10),
                            "ignition_time": _r(motor.ignition_delay), "nozzle_station": _r(motor_aft)}, motor_note),
        "parachutes": chutes,
        "environment": _environment(design, sim, radius, motor_aft, warnings, dropped),
        "aero": Commented({"source": "estimator"}, "gncsim's estimator (see docs/openrocket.md for how it differs "
                                                   "from OpenRocket's)"),
        "simulation": {"dt": 0.01, "dt_descent": 0.05, "max_time": 1200.0, "stop": "landing"},
    }
    header = [f"{design.name}: gncsim rocket file imported from {Path(path).name}",
              f"(written by {doc.creator or 'an unknown program'}, OpenRocket document {doc.version}"
              + (f"; launch conditions of stored simulation {sim.index} {sim.name!r})" if sim else ")"),
              "Units are SI; stations are metres from the nose tip, positive aft."]
    return ImportResult(rocket, header, data_files, design, sim, warnings, dropped)
