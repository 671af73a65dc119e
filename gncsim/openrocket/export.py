"""From a gncsim rocket file to an OpenRocket design (.ork).

:func:`export_rocket` writes the components the schema has (nose cone,
body tube, boat tail, trapezoidal fin sets, the upper rail button,
parachutes and the motor mount) as an OpenRocket 23.09 document (version
1.9) in a ZIP archive, so that a team can look at a gncsim design in
OpenRocket's drawing. The rocket file's own numbers that OpenRocket's
components cannot carry travel in a stored simulation (marked outdated, so
OpenRocket recomputes it): the wet and dry mass, CG and inertia as its first
and last data points, the thrust curve as its Thrust column, and the launch
conditions. :func:`gncsim.openrocket.mapping.import_design` reads them back,
so that importing an exported file gives the same rocket file. In
OpenRocket the stage carries the dry mass without the motor casing as an
override at the dry CG (its materials are left massless); OpenRocket adds
its own motor of the same designation if it has it.
"""

from __future__ import annotations

import io
import math
import uuid
import zipfile
import xml.etree.ElementTree as ET
from pathlib import Path

from .. import __version__ as _gncsim_version

__all__ = ["SHAPE_TO_OPENROCKET", "export_rocket", "export_document"]

#: gncsim nose shape → (OpenRocket shape, shape parameter or None to take the file's).
SHAPE_TO_OPENROCKET = {"conical": ("conical", 0.0), "ogive": ("ogive", 1.0), "tangent_ogive": ("ogive", 1.0),
                       "von_karman": ("haack", 0.0), "haack": ("haack", None), "parabolic": ("parabolic", None),
                       "power": ("power", None), "elliptical": ("ellipsoid", 0.0)}

_DEFAULT_WALL = 0.002


def _num(v: float) -> str:
    return repr(float(v))


def _sub(parent: ET.Element, tag: str, text=None, **attrib) -> ET.Element:
    el = ET.SubElement(parent, tag, {k: str(v) for k, v in attrib.items()})
    if text is not None:
        if isinstance(text, bool) or not isinstance(text, (int, float)):
            el.text = str(text)
        else:
            el.text = str(text) if isinstance(text, int) else _num(text)
    return el


def _material(parent, kind="bulk"):
    _sub(parent, "material", "gncsim (massless: mass in the stage override)", type=kind, density="0.0")


def _place(el, method: str, offset: float) -> None:
    _sub(el, "axialoffset", offset, method=method)
    _sub(el, "position", offset, type=method)


def _eng_header(path: Path):
    try:
        for raw in path.read_text(errors="replace").splitlines():
            line = raw.split(";", 1)[0].strip()
            if line:
                p = line.split()
                return {"designation": p[0], "diameter": float(p[1]) / 1000, "length": float(p[2]) / 1000,
                        "propellant": float(p[4]), "total": float(p[5]), "manufacturer": " ".join(p[6:])}
    except (IndexError, ValueError, OSError):
        return None
    return None


def export_document(loaded, model) -> tuple[ET.Element, list[str]]:
    """The ``<openrocket>`` element for a loaded rocket file and its built model, and the notes for the user."""
    c = loaded.config
    notes: list[str] = []
    body = c.body
    radius = body.diameter / 2
    config_id = str(uuid.uuid5(uuid.NAMESPACE_URL, f"gncsim:{c.name}"))
    root = ET.Element("openrocket", {"version": "1.9", "creator": f"gncsim {_gncsim_version}"})
    rocket = _sub(root, "rocket")
    _sub(rocket, "name", c.name)
    if c.description:
        _sub(rocket, "comment", c.description)
    mc = _sub(rocket, "motorconfiguration", configid=config_id, default="true")
    _sub(mc, "stage", number="0", active="true")
    _sub(rocket, "referencetype", "maximum")
    stage = _sub(_sub(rocket, "subcomponents"), "stage")
    _sub(stage, "name", "Sustainer")
    subs = _sub(stage, "subcomponents")

    nose = _sub(subs, "nosecone")
    _sub(nose, "name", "Nose cone")
    _material(nose)
    _sub(nose, "length", body.nose.length)
    _sub(nose, "thickness", _DEFAULT_WALL)
    shape, param = SHAPE_TO_OPENROCKET[body.nose.shape]
    _sub(nose, "shape", shape)
    _sub(nose, "shapeparameter", body.nose.shape_parameter if param is None else param)
    _sub(nose, "aftradius", radius)

    tube = _sub(subs, "bodytube")
    _sub(tube, "name", "Body tube")
    _material(tube)
    _sub(tube, "length", body.tube_length)
    _sub(tube, "thickness", _DEFAULT_WALL)
    _sub(tube, "radius", radius)
    tube_station = body.nose.length
    tube_aft = tube_station + body.tube_length

    curve = model.rocket.motor
    motor_path = loaded.resolve(c.motor.file)
    header = _eng_header(motor_path) if motor_path.suffix.lower() == ".eng" else None
    nozzle = model.rocket.nozzle_station
    if header is not None:
        m_len, m_dia = header["length"], header["diameter"]
        casing = header["total"] - header["propellant"]
    else:
        m_dia = max(radius - _DEFAULT_WALL, 0.001) * 2
        m_len = body.tube_length / 4
        casing = 0.0
        notes.append("the thrust curve is not a RASP file: the motor is drawn with the tube's inner diameter and a "
                     "quarter of its length, and its casing mass is taken as zero in the stage override")
    mount = _sub(tube, "motormount")
    _sub(mount, "ignitionevent", "automatic")
    _sub(mount, "ignitiondelay", c.motor.ignition_time)
    _sub(mount, "overhang", nozzle - tube_aft)
    motor = _sub(mount, "motor", configid=config_id)
    _sub(motor, "type", "single")
    _sub(motor, "manufacturer", header["manufacturer"] if header else "")
    _sub(motor, "designation", (header["designation"] if header else curve.name) or "motor")
    _sub(motor, "diameter", m_dia)
    _sub(motor, "length", m_len)
    _sub(motor, "delay", "none")
    inner = _sub(tube, "subcomponents")

    for k, f in enumerate(c.fins):
        fs = _sub(inner, "trapezoidfinset")
        _sub(fs, "name", f.name)
        _sub(fs, "fincount", f.count)
        _sub(fs, "rotation", f.theta_deg)
        _place(fs, "top", f.station - tube_station)
        _material(fs)
        _sub(fs, "thickness", f.thickness)
        _sub(fs, "crosssection", f.profile)
        _sub(fs, "cant", f.cant_deg)
        _sub(fs, "rootchord", f.root_chord)
        _sub(fs, "tipchord", f.tip_chord)
        sweep = f.sweep_length
        if sweep is None:
            sweep = f.span * math.tan(math.radians(f.sweep_deg)) if f.sweep_deg is not None else f.root_chord - f.tip_chord
        _sub(fs, "sweeplength", sweep)
        _sub(fs, "height", f.span)

    rail = c.environment.rail
    if rail.button_station is not None:
        od = 0.01
        rb = _sub(inner, "railbutton")
        _sub(rb, "name", "Upper rail button")
        _place(rb, "top", rail.button_station - od / 2 - tube_station)
        _material(rb)
        _sub(rb, "outerdiameter", od)
        _sub(rb, "innerdiameter", od / 2)
        _sub(rb, "height", 0.01)

    for p in c.parachutes:
        ch = _sub(inner, "parachute")
        _sub(ch, "name", p.name)
        _place(ch, "top", 0.0)
        _sub(ch, "packedlength", min(0.1, body.tube_length / 4))
        _sub(ch, "packedradius", max(radius - _DEFAULT_WALL, 0.001) * 0.9)
        _sub(ch, "overridemass", p.mass)
        _sub(ch, "overridesubcomponentsmass", "false")
        if p.cd is not None and p.diameter is not None:
            cd, diameter = p.cd, p.diameter
        else:
            cd = 0.8
            diameter = math.sqrt(4 * p.cd_area / (math.pi * cd))
            notes.append(f"parachute {p.name!r}: cd_area {p.cd_area:g} m² written as Cd 0.8 and diameter {diameter:.4g} m")
        _sub(ch, "cd", cd)
        trig = p.trigger
        if trig == "apogee":
            _sub(ch, "deployevent", "apogee")
            delay = p.delay
        elif hasattr(trig, "altitude"):
            _sub(ch, "deployevent", "altitude")
            _sub(ch, "deployaltitude", trig.altitude)
            delay = p.delay
        else:
            _sub(ch, "deployevent", "apogee")
            delay = p.delay + trig.after
            notes.append(f"parachute {p.name!r}: 'after {trig.after:g} s' has no OpenRocket equivalent; written as "
                         f"apogee + {delay:g} s")
        _sub(ch, "deploydelay", delay)
        _sub(ch, "diameter", diameter)
        _material(ch, "surface")
        _sub(ch, "linecount", 0)
        _sub(ch, "linelength", 0.0)

    tail = body.tail
    if tail is not None:
        tr = _sub(subs, "transition")
        _sub(tr, "name", "Boat tail")
        _material(tr)
        _sub(tr, "length", tail.length)
        _sub(tr, "thickness", _DEFAULT_WALL)
        _sub(tr, "shape", "conical")
        _sub(tr, "foreradius", radius)
        _sub(tr, "aftradius", tail.aft_diameter / 2)

    ms = model.rocket.mass
    wet_i, dry_i = ms.wet_inertia, ms.dry_inertia
    for name, tensor in (("wet", wet_i), ("dry", dry_i)):
        if abs(tensor[0, 1]) + abs(tensor[0, 2]) + abs(tensor[1, 2]) > 0 or abs(tensor[1, 1] - tensor[2, 2]) > 1e-12 * abs(tensor[1, 1]):
            notes.append(f"{name} inertia: OpenRocket has one lateral moment; the mean of pitch and yaw is written "
                         f"and products of inertia are dropped")
    stage_mass = ms.dry_mass - casing
    _sub(stage, "overridemass", max(stage_mass, 0.0))
    _sub(stage, "overridesubcomponentsmass", "true")
    _sub(stage, "overridecg", ms.dry_cg)

    sims = _sub(root, "simulations")
    sim = _sub(sims, "simulation", status="outdated")
    _sub(sim, "name", "gncsim rocket file")
    _sub(sim, "simulator", "RK4Simulator")
    _sub(sim, "calculator", "BarrowmanCalculator")
    cond = _sub(sim, "conditions")
    _sub(cond, "configid", config_id)
    env = c.environment
    _sub(cond, "launchrodlength", rail.length)
    _sub(cond, "launchrodangle", 90.0 - rail.elevation_deg)
    _sub(cond, "launchroddirection", rail.azimuth_deg)
    _sub(cond, "windaverage", env.wind.speed)
    _sub(cond, "windturbulence", env.wind.turbulence.intensity if env.wind.turbulence else 0.0)
    _sub(cond, "winddirection", math.radians((-90.0 - env.wind.direction_deg) % 360.0))
    _sub(cond, "launchaltitude", env.site.elevation)
    _sub(cond, "launchlatitude", env.site.latitude)
    _sub(cond, "launchlongitude", env.site.longitude)
    _sub(cond, "geodeticmethod", "spherical")
    _sub(cond, "atmosphere", model="isa")
    _sub(cond, "timestep", c.simulation.dt)
    if env.atmosphere.model != "isa":
        notes.append(f"atmosphere {env.atmosphere.model!r} written as OpenRocket's ISA")
    if env.wind.shear_exponent != 0 or env.wind.veer_deg != 0:
        notes.append("wind shear and veer have no OpenRocket equivalent; the reference speed is written as the average")
    fd = _sub(sim, "flightdata")
    types = ["Time", "Thrust", "Mass", "CG location", "Longitudinal moment of inertia", "Rotational moment of inertia",
             "Gravitational acceleration"]
    branch = _sub(fd, "databranch", name="Sustainer", types=",".join(types))
    t, f = list(curve.time), list(curve.thrust)
    from ..build import build_gravity  # the build layer sits above the exporter's imports

    g = build_gravity(c).at(env.site.elevation)
    wet_row = [ms.wet_mass, ms.wet_cg, (wet_i[1, 1] + wet_i[2, 2]) / 2, wet_i[0, 0], g]
    dry_row = [ms.dry_mass, ms.dry_cg, (dry_i[1, 1] + dry_i[2, 2]) / 2, dry_i[0, 0], g]
    for k, (ti, fi) in enumerate(zip(t, f)):
        row = [ti, fi] + (wet_row if k == 0 else [math.nan] * 5)
        _sub(branch, "datapoint", ",".join(repr(float(v)) if math.isfinite(v) else "NaN" for v in row))
    end = t[-1] + 1.0
    _sub(branch, "datapoint", ",".join(repr(float(v)) if math.isfinite(v) else "NaN" for v in [end, math.nan] + dry_row))
    return root, notes


def export_rocket(loaded, model, path: str | Path) -> list[str]:
    """Write the .ork (a ZIP holding ``rocket.ork``) for a loaded rocket file; returns notes on what was approximated."""
    root, notes = export_document(loaded, model)
    ET.indent(root)
    xml = b"<?xml version='1.0' encoding='utf-8'?>\n" + ET.tostring(root, encoding="utf-8")
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("rocket.ork", xml)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(buf.getvalue())
    return notes
