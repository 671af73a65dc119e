"""The component tree of an OpenRocket design and its placement.

OpenRocket stores each component relative to its parent or to the
component before it. :func:`read_components` reads the ``<rocket>`` element
into :class:`Component` objects with every number checked, resolves the
placements to stations (metres from the nose tip, positive aft) and the
``auto`` radii, and refuses what gncsim cannot represent: several stages,
pods and boosters, tube fins, motor clusters.

Placement (OpenRocket's ``<position type=...>`` of document 1.4 and older,
``<axialoffset method=...>`` of 1.5 and newer), for a component of length
``l`` with offset ``d`` inside a parent at station ``X`` of length ``L``:

* ``top``: ``X + d``; ``middle``: ``X + (L - l)/2 + d``; ``bottom``: ``X + L - l + d``;
* ``after``: the aft end of the previous sibling ``+ d`` (the default of the
  body components of a stage, which follow each other);
* ``absolute``: ``d`` from the nose tip.

The length ``l`` is the axial length of the component: the root chord for a
fin set, the packed length for masses and recovery devices, the outer
diameter for a rail button.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .reader import OrkDocument, OrkElement

__all__ = [
    "BODY_KINDS", "FIN_KINDS", "INNER_KINDS", "RECOVERY_KINDS", "Material", "MotorMount", "Component",
    "RocketDesign", "read_components",
]

#: Components that make up the outer body, one after the other in a stage.
BODY_KINDS = ("nosecone", "bodytube", "transition")
#: Fin sets gncsim can represent.
FIN_KINDS = ("trapezoidfinset", "ellipticalfinset", "freeformfinset")
#: Internal structural components (mass only).
INNER_KINDS = ("innertube", "tubecoupler", "centeringring", "bulkhead", "engineblock", "masscomponent")
#: Recovery devices and their harness.
RECOVERY_KINDS = ("parachute", "streamer", "shockcord")
#: External attachments that give a rail-button station.
RAIL_KINDS = ("launchlug", "railbutton")

_REFUSED = {
    "tubefinset": "tube fins are not supported by gncsim's aerodynamics; remove them or replace them with a fin set",
    "podset": "pods are not supported (gncsim flies one axisymmetric body)",
    "parallelstage": "parallel stages (boosters) are not supported (gncsim flies one stage)",
    "boosterset": "parallel stages (boosters) are not supported (gncsim flies one stage)",
}

#: Numbers each kind must have (a missing one is an error).
_REQUIRED = {
    "nosecone": ("length", "thickness", "aftradius"),
    "bodytube": ("length", "thickness", "radius"),
    "transition": ("length", "thickness", "foreradius", "aftradius"),
    "trapezoidfinset": ("fincount", "rootchord", "tipchord", "height", "thickness"),
    "ellipticalfinset": ("fincount", "rootchord", "height", "thickness"),
    "freeformfinset": ("fincount", "thickness"),
    "launchlug": ("length", "radius", "thickness"),
    "railbutton": (),
    "innertube": ("length", "outerradius", "thickness"),
    "tubecoupler": ("length", "outerradius", "thickness"),
    "centeringring": ("length", "outerradius", "innerradius"),
    "bulkhead": ("length", "outerradius"),
    "engineblock": ("length", "outerradius", "thickness"),
    "masscomponent": ("mass", "packedlength"),
    "parachute": ("diameter", "packedlength"),
    "streamer": ("striplength", "stripwidth", "packedlength"),
    "shockcord": ("cordlength", "packedlength"),
}

#: Numbers read when present.
_OPTIONAL = (
    "shapeparameter", "aftshoulderradius", "aftshoulderlength", "aftshoulderthickness", "foreshoulderradius",
    "foreshoulderlength", "foreshoulderthickness", "sweeplength", "cant", "rotation", "filletradius", "tabheight",
    "tablength", "tabposition", "packedlength", "packedradius", "radialposition", "linecount", "linelength",
    "deployaltitude", "deploydelay", "cd", "overridemass", "overridecg", "outerdiameter", "innerdiameter",
    "height", "baseheight", "flangeheight", "screwheight", "instancecount", "instanceseparation", "angleoffset",
    "radiusoffset", "length", "thickness", "mass", "diameter",
)
_NON_NEGATIVE = ("length", "thickness", "radius", "aftradius", "foreradius", "rootchord", "tipchord", "height",
                 "outerradius", "innerradius", "mass", "diameter", "striplength", "stripwidth", "cordlength",
                 "packedlength", "packedradius", "overridemass", "linelength", "linecount", "sweeplength",
                 "outerdiameter", "innerdiameter", "fincount", "deploydelay")


@dataclass(frozen=True)
class Material:
    """A material: ``kind`` is 'bulk' (kg/m³), 'surface' (kg/m²) or 'line' (kg/m)."""

    name: str
    kind: str
    density: float


@dataclass
class MotorMount:
    """The motor of a motor mount in the selected configuration."""

    designation: str
    manufacturer: str
    diameter: float
    length: float
    delay: float | None
    overhang: float
    ignition_event: str
    ignition_delay: float
    config_id: str
    line: int


@dataclass
class Component:
    """One OpenRocket component with its numbers and resolved station.

    Attributes
    ----------
    kind : str
        The XML tag (``nosecone``, ``bodytube``, ``trapezoidfinset``, ...).
    name : str
        The user's name for it.
    line : int
        Line of its element in the .ork file.
    values : dict
        Every number read from its element (m, kg, degrees as OpenRocket stores them).
    text : dict
        Non-numeric settings (``shape``, ``crosssection``, ``deployevent``, ...).
    auto : set
        Radii given as ``auto`` (resolved from the neighbours).
    station : float
        Fore end, m from the nose tip.
    length : float
        Axial length used for placement, m.
    """

    kind: str
    name: str
    line: int
    values: dict = field(default_factory=dict)
    text: dict = field(default_factory=dict)
    auto: set = field(default_factory=set)
    material: Material | None = None
    line_material: Material | None = None
    fin_points: list = field(default_factory=list)
    motor: MotorMount | None = None
    override_subcomponents: bool = False
    children: list = field(default_factory=list)
    placement: tuple = ("after", 0.0)
    placement_line: int = 0
    station: float = 0.0
    length: float = 0.0
    parent: "Component | None" = None

    def get(self, key: str, default: float = 0.0) -> float:
        """The number ``key``, or ``default`` when the file does not give it."""
        return self.values.get(key, default)

    @property
    def aft(self) -> float:
        """Station of the aft end, m."""
        return self.station + self.length

    def walk(self):
        """This component and all its descendants, depth first."""
        yield self
        for c in self.children:
            yield from c.walk()

    # geometry of body components ------------------------------------------------
    @property
    def fore_radius(self) -> float:
        """Outer radius at the fore end (0 at a nose tip), m."""
        if self.kind == "nosecone":
            return 0.0
        if self.kind == "bodytube":
            return self.values["radius"]
        if self.kind == "transition":
            return self.values["foreradius"]
        raise AttributeError(self.kind)

    @property
    def aft_radius(self) -> float:
        """Outer radius at the aft end, m."""
        if self.kind == "bodytube":
            return self.values["radius"]
        if self.kind in ("nosecone", "transition"):
            return self.values["aftradius"]
        raise AttributeError(self.kind)

    @property
    def inner_radius(self) -> float:
        """Inner radius of a tube (outer radius minus wall), m."""
        if self.kind == "bodytube":
            return max(self.values["radius"] - self.values["thickness"], 0.0)
        if self.kind in ("innertube", "tubecoupler", "engineblock"):
            return max(self.values["outerradius"] - self.values["thickness"], 0.0)
        return 0.0


@dataclass
class RocketDesign:
    """A one-stage OpenRocket design with resolved stations.

    Attributes
    ----------
    name : str
        The rocket's name.
    stage : Component
        The stage; its children are the body components, nose first.
    body : list of Component
        Nose cone, body tubes and transitions, fore to aft.
    config_id : str
        The selected motor configuration.
    dropped : list of str
        Components read but not represented (with why).
    warnings : list of str
        Approximations and other notes for the user.
    """

    name: str
    stage: Component
    body: list
    config_id: str
    document: OrkDocument
    dropped: list = field(default_factory=list)
    warnings: list = field(default_factory=list)
    comment: str = ""
    designer: str = ""

    def components(self):
        """Every component (not the stage), depth first."""
        for c in self.stage.children:
            yield from c.walk()

    def of_kind(self, *kinds: str) -> list:
        """The components of the given kinds, in file order."""
        return [c for c in self.components() if c.kind in kinds]

    @property
    def length(self) -> float:
        """Overall length of the body, m."""
        return self.body[-1].aft if self.body else 0.0

    @property
    def reference_radius(self) -> float:
        """OpenRocket's reference radius ('maximum' reference type): the largest body radius, m."""
        return max(max(c.fore_radius, c.aft_radius) for c in self.body)

    def motor_mounts(self) -> list:
        """Components holding a motor in the selected configuration."""
        return [c for c in self.components() if c.motor is not None]


# ------------------------------------------------------------------ reading numbers
def _number(doc: OrkDocument, el: OrkElement, what: str, allow_auto: bool = False):
    """(value, is_auto) from an element's text; errors name the element."""
    text = (el.text or "").strip()
    if allow_auto and text.startswith("auto"):
        rest = text[4:].strip()
        if not rest:
            return None, True
        text = rest
    try:
        v = float(text)
    except ValueError:
        raise doc.error(f"<{el.tag}> of {what} is not a number: {text!r}", el) from None
    if not math.isfinite(v):
        raise doc.error(f"<{el.tag}> of {what} is not finite: {text!r}", el)
    return v, allow_auto and (el.text or "").strip().startswith("auto")


def _material(doc: OrkDocument, el: OrkElement | None, what: str) -> Material | None:
    if el is None:
        return None
    try:
        density = float(el.get("density", "nan"))
    except ValueError:
        raise doc.error(f"material density of {what} is not a number: {el.get('density')!r}", el) from None
    if not math.isfinite(density) or density < 0:
        raise doc.error(f"material density of {what} must be a finite number ≥ 0, got {el.get('density')!r}", el)
    return Material((el.text or "").strip(), el.get("type", "bulk"), density)


def _motor(doc: OrkDocument, mount: OrkElement, config_id: str, what: str) -> MotorMount | None:
    motors = mount.findall("motor")
    chosen = [m for m in motors if m.get("configid") == config_id] or ([] if config_id else motors[:1])
    if not chosen:
        return None
    m = chosen[0]

    def num(tag, default=None):
        el = m.find(tag)
        if el is None:
            if default is None:
                raise doc.error(f"the motor of {what} has no <{tag}>", m)
            return default
        return _number(doc, el, f"the motor of {what}")[0]

    overhang_el = mount.find("overhang")
    overhang = _number(doc, overhang_el, what)[0] if overhang_el is not None else 0.0
    ign = mount.find("ignitionevent")
    ign_delay = mount.find("ignitiondelay")
    delay_el = m.find("delay")
    delay = None
    if delay_el is not None and (delay_el.text or "").strip().lower() not in ("none", ""):
        delay = _number(doc, delay_el, f"the motor of {what}")[0]
    diameter, length = num("diameter"), num("length")
    if diameter <= 0 or length <= 0:
        raise doc.error(f"the motor of {what} must have a positive diameter and length", m)
    return MotorMount(
        designation=(m.findtext("designation") or "").strip(), manufacturer=(m.findtext("manufacturer") or "").strip(),
        diameter=diameter, length=length, delay=delay, overhang=overhang,
        ignition_event=(ign.text or "automatic").strip() if ign is not None else "automatic",
        ignition_delay=_number(doc, ign_delay, what)[0] if ign_delay is not None else 0.0,
        config_id=m.get("configid", ""), line=m.line)


def _read_component(doc: OrkDocument, el: OrkElement, config_id: str, design: RocketDesign) -> Component | None:
    kind = el.tag
    name = (el.findtext("name") or kind).strip()
    what = f"{kind} {name!r}"
    if kind in _REFUSED:
        raise doc.error(f"{what}: {_REFUSED[kind]}", el)
    if kind not in _REQUIRED:
        design.dropped.append(f"{what} (line {el.line}): a component gncsim does not model; left out")
        return None
    c = Component(kind, name, el.line)
    for tag in _REQUIRED[kind]:
        sub = el.find(tag)
        if sub is None:
            raise doc.error(f"{what} has no <{tag}>", el)
    for sub in el:
        tag = sub.tag
        if tag in _REQUIRED[kind] or tag in _OPTIONAL:
            if tag == "cd" and (sub.text or "").strip() == "auto":
                c.auto.add("cd")
                continue
            allow_auto = tag in ("radius", "foreradius", "aftradius", "outerradius", "innerradius", "length",
                                 "diameter")
            v, is_auto = _number(doc, sub, what, allow_auto=allow_auto)
            if is_auto:
                c.auto.add(tag)
            if v is not None:
                if tag in _NON_NEGATIVE and v < 0:
                    raise doc.error(f"<{tag}> of {what} must not be negative, got {v:g}", sub)
                c.values[tag] = v
    for tag in ("shape", "crosssection", "deployevent", "masscomponenttype", "isflipped"):
        t = el.findtext(tag)
        if t is not None:
            c.text[tag] = t.strip()
    pos = el.find("axialoffset")
    method_attr = "method"
    if pos is None:
        pos, method_attr = el.find("position"), "type"
    if pos is not None:
        c.placement = (pos.get(method_attr, "top"), _number(doc, pos, what)[0])
        c.placement_line = pos.line
    c.material = _material(doc, el.find("material"), what)
    c.line_material = _material(doc, el.find("linematerial"), what)
    c.override_subcomponents = (el.findtext("overridesubcomponentsmass") or "false").strip() == "true"
    if kind == "freeformfinset":
        pts = el.find("finpoints")
        if pts is None or len(pts) < 3:
            raise doc.error(f"{what} needs at least three <finpoints>", el)
        for p in pts:
            try:
                c.fin_points.append((float(p.get("x")), float(p.get("y"))))
            except (TypeError, ValueError):
                raise doc.error(f"a fin point of {what} has a missing or non-numeric x or y", p) from None
        c.values["rootchord"] = max(x for x, _ in c.fin_points) - min(x for x, _ in c.fin_points)
        c.values["height"] = max(y for _, y in c.fin_points)
    if kind in FIN_KINDS:
        n = c.values["fincount"]
        if n < 1 or n != int(n):
            raise doc.error(f"<fincount> of {what} must be a whole number ≥ 1, got {n:g}", el.find("fincount"))
    mount = el.find("motormount")
    if mount is not None:
        if mount.find("clusterconfiguration") is not None and (mount.findtext("clusterconfiguration") or "single") \
                .strip() not in ("single", ""):
            raise doc.error(f"{what}: motor clusters are not supported (gncsim flies one motor)", mount)
        c.motor = _motor(doc, mount, config_id, what)
    cluster = el.findtext("clusterconfiguration")
    if cluster is not None and cluster.strip() not in ("single", ""):
        raise doc.error(f"{what}: clustered inner tubes are not supported (gncsim flies one motor)", el)
    sub = el.find("subcomponents")
    if sub is not None:
        for child_el in sub:
            child = _read_component(doc, child_el, config_id, design)
            if child is not None:
                child.parent = c
                c.children.append(child)
    return c


# ------------------------------------------------------------------ placement
def _axial_length(c: Component) -> float:
    k = c.kind
    if k in FIN_KINDS:
        return c.values["rootchord"]
    if k in ("masscomponent", "parachute", "streamer", "shockcord"):
        return c.get("packedlength")
    if k == "railbutton":
        return c.get("outerdiameter")
    return c.get("length")


def _place(doc: OrkDocument, c: Component, parent_station: float, parent_length: float, previous_aft: float) -> None:
    method, d = c.placement
    l = c.length
    if method == "top":
        c.station = parent_station + d
    elif method == "middle":
        c.station = parent_station + (parent_length - l) / 2 + d
    elif method == "bottom":
        c.station = parent_station + parent_length - l + d
    elif method == "after":
        c.station = previous_aft + d
    elif method == "absolute":
        c.station = d
    else:
        raise doc.error(f"{c.kind} {c.name!r}: unknown placement {method!r} (top, middle, bottom, after, absolute)",
                        _Line(c.placement_line or c.line))


class _Line:
    def __init__(self, line):
        self.line = line


def _resolve_body_radii(doc: OrkDocument, body: list) -> None:
    """Fill in ``auto`` radii of the body from the neighbours, as OpenRocket does."""
    keys = {"nosecone": ("aftradius",), "bodytube": ("radius",), "transition": ("foreradius", "aftradius")}
    for _ in range(len(body) + 1):
        changed = False
        for i, c in enumerate(body):
            for key in keys[c.kind]:
                if key in c.values:
                    continue
                fore_side = key == "foreradius" or (key == "radius" and i > 0)
                value = None
                if fore_side and i > 0 and _has_aft(body[i - 1]):
                    value = body[i - 1].aft_radius
                if value is None and key in ("aftradius", "radius") and i + 1 < len(body) and _has_fore(body[i + 1]):
                    value = body[i + 1].fore_radius
                if value is None and key == "radius" and i > 0 and _has_aft(body[i - 1]):
                    value = body[i - 1].aft_radius
                if value is not None:
                    c.values[key] = value
                    changed = True
        if not changed:
            break
    for c in body:
        for key in keys[c.kind]:
            if key not in c.values:
                raise doc.error(f"{c.kind} {c.name!r}: <{key}> is 'auto' but no neighbour gives it", _Line(c.line))


def _has_aft(c: Component) -> bool:
    return ("radius" if c.kind == "bodytube" else "aftradius") in c.values


def _has_fore(c: Component) -> bool:
    if c.kind == "nosecone":
        return True
    return ("radius" if c.kind == "bodytube" else "foreradius") in c.values


def _resolve_inner(doc: OrkDocument, parent: Component) -> None:
    prev_aft = parent.station
    for c in parent.children:
        if "outerradius" in c.auto and "outerradius" not in c.values:
            c.values["outerradius"] = parent.inner_radius if parent.kind in ("bodytube", "innertube", "tubecoupler") \
                else _radius_at(parent, 0.5)
        if c.kind == "centeringring" and "innerradius" in c.auto and "innerradius" not in c.values:
            tubes = [s for s in parent.children if s.kind == "innertube" and "outerradius" in s.values]
            c.values["innerradius"] = max((s.values["outerradius"] for s in tubes), default=0.0)
        if "length" in c.auto and "length" not in c.values:
            c.values["length"] = parent.length
        c.length = _axial_length(c)
        _place(doc, c, parent.station, parent.length, prev_aft)
        prev_aft = c.aft
        _resolve_inner(doc, c)


def _radius_at(c: Component, frac: float) -> float:
    try:
        return c.fore_radius + (c.aft_radius - c.fore_radius) * frac
    except (AttributeError, KeyError):
        return 0.0


def read_components(doc: OrkDocument, config_id: str | None = None) -> RocketDesign:
    """Read the component tree of ``doc`` and resolve every station and ``auto`` radius.

    ``config_id`` selects the motor configuration (default: the file's default one).

    Raises
    ------
    GncsimInputError
        No rocket or no stage; several stages; a refused component (pods,
        boosters, tube fins, clusters); a missing, non-numeric or negative
        number; an unknown placement.
    """
    rocket = doc.root.find("rocket")
    if rocket is None:
        raise doc.error("the document has no <rocket>", doc.root)
    subs = rocket.find("subcomponents")
    stages = [s for s in (subs if subs is not None else []) if s.tag == "stage"]
    if not stages:
        raise doc.error("the rocket has no stages: nothing to import", rocket)
    if len(stages) > 1:
        raise doc.error(f"the rocket has {len(stages)} stages; gncsim flies a single stage (remove the others "
                        f"in OpenRocket or import each stage as its own design)", stages[1])
    config = rocket.find("motorconfiguration[@default='true']")
    if config is None:
        config = rocket.find("motorconfiguration")
    if config_id is None:
        config_id = config.get("configid", "") if config is not None else ""
    stage_el = stages[0]
    design = RocketDesign((rocket.findtext("name") or "rocket").strip(), Component("stage", "", stage_el.line), [],
                          config_id, doc, comment=(rocket.findtext("comment") or "").strip(),
                          designer=(rocket.findtext("designer") or "").strip())
    for tag in ("overridemass", "overridecg"):
        el = stage_el.find(tag)
        if el is not None:
            v = _number(doc, el, "the stage")[0]
            if v < 0 and tag == "overridemass":
                raise doc.error(f"<{tag}> of the stage must not be negative, got {v:g}", el)
            design.stage.values[tag] = v
    design.stage.override_subcomponents = (stage_el.findtext("overridesubcomponentsmass") or "false").strip() == "true"
    stage_subs = stage_el.find("subcomponents")
    for el in (stage_subs if stage_subs is not None else []):
        c = _read_component(doc, el, config_id, design)
        if c is None:
            continue
        if c.kind not in BODY_KINDS:
            raise doc.error(f"{c.kind} {c.name!r} sits directly in the stage; OpenRocket puts it inside a body "
                            f"component", _Line(c.line))
        c.parent = design.stage
        design.stage.children.append(c)
    design.body = list(design.stage.children)
    if not design.body:
        raise doc.error("the stage has no nose cone, body tube or transition", stage_el)
    if design.body[0].kind != "nosecone":
        raise doc.error(f"the first component of the stage is a {design.body[0].kind}, not a nose cone", stage_el)
    for c in design.body[1:]:
        if c.kind == "nosecone":
            raise doc.error(f"nosecone {c.name!r}: a second nose cone (a tail cone) is not supported", _Line(c.line))
    _resolve_body_radii(doc, design.body)
    prev_aft = 0.0
    for c in design.body:
        if c.get("length") <= 0:
            raise doc.error(f"{c.kind} {c.name!r} must have a positive <length>", _Line(c.line))
        c.length = c.values["length"]
        _place(doc, c, 0.0, 0.0, prev_aft)
        prev_aft = c.aft
    for i in range(1, len(design.body)):
        gap = design.body[i].station - design.body[i - 1].aft
        if abs(gap) > 1e-6:
            raise doc.error(f"{design.body[i].kind} {design.body[i].name!r} does not follow the component before "
                            f"it (a gap of {gap:+.4g} m); gncsim needs one continuous body", _Line(design.body[i].line))
    for c in design.body:
        _resolve_inner(doc, c)
    design.stage.length = design.length
    if not design.motor_mounts():
        raise doc.error("no motor is mounted in the selected motor configuration", rocket)
    if len(design.motor_mounts()) > 1:
        raise doc.error("more than one motor is mounted; gncsim flies one motor", rocket)
    return design
