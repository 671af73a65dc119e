"""Mass properties of an OpenRocket design, computed the way OpenRocket does.

Each component's mass is its material density times its volume (bulk
materials), its area (surface materials: parachute canopies, streamers) or
its length (line materials: shroud lines, shock cords), unless the design
overrides it. Shells of revolution (nose cones, body tubes, transitions)
are integrated over thin frustum slices: a slice of length ``h`` between
outer radii ``r1`` and ``r2`` with a wall of thickness ``t`` normal to the
surface has a radial wall ``w = t·s/h`` (``s`` the slant length) and the
volume ``π h w (r1 + r2 − w)``; a slice thinner than the wall is full. Fin
sets are flat plates (planform area × thickness × count); mass components
and packed recovery devices are solid cylinders of their packed size. The
motor is a solid cylinder of its diameter and length whose aft end sits at
the aft end of its mount plus the overhang, with its CG at its middle, as
OpenRocket models a thrust-curve motor.

An overridden mass replaces the component's own mass (or, with "override
subcomponents", the mass of the component and everything inside it) and
scales its inertia in proportion; an overridden CG is measured from the
component's fore end.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .components import FIN_KINDS, Component, RocketDesign

__all__ = ["MassPoint", "shape_radius", "component_mass", "structure_mass", "motor_mass_point", "combine",
           "fin_planform"]

_SLICES = 200


@dataclass(frozen=True)
class MassPoint:
    """Mass, CG station and inertia about the own CG: ``ixx`` (roll) and ``iyy`` (pitch = yaw)."""

    mass: float
    cg: float
    ixx: float
    iyy: float

    def scaled(self, mass: float, cg: float | None = None) -> "MassPoint":
        """The same body with another mass (inertia in proportion) and optionally another CG."""
        f = mass / self.mass if self.mass > 0 else 0.0
        return MassPoint(mass, self.cg if cg is None else cg, self.ixx * f, self.iyy * f)


def combine(points) -> MassPoint:
    """The sum of several bodies on one axis: total mass, common CG and the parallel-axis inertia."""
    points = [p for p in points if p.mass > 0]
    m = sum(p.mass for p in points)
    if m <= 0:
        return MassPoint(0.0, 0.0, 0.0, 0.0)
    cg = sum(p.mass * p.cg for p in points) / m
    ixx = sum(p.ixx for p in points)
    iyy = sum(p.iyy + p.mass * (p.cg - cg) ** 2 for p in points)
    return MassPoint(m, cg, ixx, iyy)


def shape_radius(shape: str, x, length: float, radius: float, param: float):
    """OpenRocket's profile radius at distance ``x`` from the narrow end of a nose or transition.

    Shapes: conical; ogive (``param`` 1 tangent, 0 conical); ellipsoid;
    power series (``r (x/L)^param``); parabolic series (``param`` K); Haack
    series (``param`` C: 0 von Kármán, 1/3 LV-Haack).
    """
    x = np.clip(np.asarray(x, dtype=float), 0.0, length)
    xi = x / length
    if shape == "conical" or (shape == "ogive" and param < 1e-3):
        return radius * xi
    if shape == "ogive":
        big_r = math.sqrt((length**2 + radius**2) * (((2 - param) * length) ** 2 + (param * radius) ** 2)
                          / (4 * (param * radius) ** 2))
        ell = length / param
        y0 = math.sqrt(max(big_r**2 - ell**2, 0.0))
        return np.sqrt(np.clip(big_r**2 - (ell - x) ** 2, 0.0, None)) - y0
    if shape == "ellipsoid":
        return radius * np.sqrt(np.clip(2 * xi - xi * xi, 0.0, None))
    if shape == "power":
        return radius * xi ** param if param > 0 else np.where(xi > 0, radius, 0.0)
    if shape == "parabolic":
        return radius * (2 * xi - param * xi * xi) / (2 - param)
    if shape == "haack":
        theta = np.arccos(np.clip(1 - 2 * xi, -1.0, 1.0))
        return radius / math.sqrt(math.pi) * np.sqrt(np.clip(theta - np.sin(2 * theta) / 2
                                                             + param * np.sin(theta) ** 3, 0.0, None))
    raise ValueError(f"unknown shape {shape!r}")


def _shell_of_revolution(r_fore: np.ndarray, x: np.ndarray, thickness: float, density: float, filled: bool
                         ) -> MassPoint:
    pts = []
    for k in range(len(x) - 1):
        h = x[k + 1] - x[k]
        r1, r2 = float(r_fore[k]), float(r_fore[k + 1])
        full = math.pi * h / 3 * (r1 * r1 + r1 * r2 + r2 * r2)
        if filled or r1 < thickness or r2 < thickness:
            vol, ri = full, 0.0
        else:
            w = thickness * math.hypot(h, r2 - r1) / h
            vol = max(math.pi * h * w * (r1 + r2 - w), 0.0)
            ri = max((r1 + r2) / 2 - w, 0.0)
        m = density * vol
        ro = (r1 + r2) / 2
        pts.append(MassPoint(m, (x[k] + x[k + 1]) / 2, m * (ro * ro + ri * ri) / 2,
                             m * ((ro * ro + ri * ri) / 4 + h * h / 12)))
    return combine(pts)


def _tube(station: float, length: float, r_out: float, r_in: float, density: float) -> MassPoint:
    r_in = min(max(r_in, 0.0), r_out)
    m = density * math.pi * (r_out**2 - r_in**2) * length
    return MassPoint(m, station + length / 2, m * (r_out**2 + r_in**2) / 2,
                     m * ((r_out**2 + r_in**2) / 4 + length**2 / 12))


def _cylinder(station: float, length: float, radius: float, mass: float) -> MassPoint:
    return MassPoint(mass, station + length / 2, mass * radius**2 / 2, mass * (3 * radius**2 + length**2) / 12)


def _symmetric(c: Component) -> MassPoint:
    length, t = c.values["length"], c.get("thickness")
    rho = c.material.density if c.material else 0.0
    filled = t <= 0  # OpenRocket: a 'filled' component (thickness set to the radius or flagged solid)
    x = np.linspace(0.0, length, _SLICES + 1)
    shape = c.text.get("shape", "conical")
    param = c.get("shapeparameter")
    if c.kind == "nosecone":
        radius = c.values["aftradius"]
        r = shape_radius(shape, x, length, radius, param)
        if c.text.get("isflipped") == "true":
            r = r[::-1]
    else:
        r1, r2 = c.values["foreradius"], c.values["aftradius"]
        if abs(r1 - r2) < 1e-12:
            r = np.full_like(x, r1)
        elif r1 < r2:
            r = r1 + shape_radius(shape, x, length, r2 - r1, param)
        else:
            r = r2 + shape_radius(shape, length - x, length, r1 - r2, param)
    shell = _shell_of_revolution(r, x, t, rho, filled)
    shell = MassPoint(shell.mass, c.station + shell.cg, shell.ixx, shell.iyy)
    parts = [shell]
    # shoulders: tubes of their own radius and thickness, fore of the fore end or aft of the aft end
    for side in ("fore", "aft"):
        sl, sr, st = c.get(f"{side}shoulderlength"), c.get(f"{side}shoulderradius"), c.get(f"{side}shoulderthickness")
        if sl > 0 and sr > 0 and st > 0:
            start = c.station - sl if side == "fore" else c.aft
            parts.append(_tube(start, sl, sr, sr - st, rho))
    return combine(parts)


def fin_planform(c: Component, n: int = 400) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Chord strips of one fin: heights ``y`` (m from the root), leading edges and trailing edges (m from the root LE)."""
    h = c.values["height"]
    y = (np.arange(n) + 0.5) * h / n
    if c.kind == "trapezoidfinset":
        root, tip = c.values["rootchord"], c.values["tipchord"]
        sweep = c.get("sweeplength")
        le = sweep * y / h
        te = root + (sweep + tip - root) * y / h
    elif c.kind == "ellipticalfinset":
        root = c.values["rootchord"]
        half = root / 2 * np.sqrt(np.clip(1 - (y / h) ** 2, 0.0, None))
        le, te = root / 2 - half, root / 2 + half
    else:  # free form: the chord of the polygon at each height
        pts = np.array(c.fin_points)
        le, te = np.empty(n), np.empty(n)
        for k, yk in enumerate(y):
            xs = []
            for (x1, y1), (x2, y2) in zip(pts, np.roll(pts, -1, axis=0)):
                if (y1 - yk) * (y2 - yk) < 0 or (y1 == yk != y2):
                    xs.append(x1 + (yk - y1) * (x2 - x1) / (y2 - y1))
            le[k], te[k] = (min(xs), max(xs)) if len(xs) >= 2 else (0.0, 0.0)
        x0 = pts[:, 0].min()
        le, te = le - x0, te - x0
    return y, le, te


def _fins(c: Component, body_radius: float) -> MassPoint:
    n_fins = int(c.values["fincount"])
    rho = c.material.density if c.material else 0.0
    y, le, te = fin_planform(c)
    dy = c.values["height"] / len(y)
    chord = np.clip(te - le, 0.0, None)
    dm = rho * c.values["thickness"] * chord * dy * n_fins
    m = float(dm.sum())
    if m <= 0:
        return MassPoint(0.0, c.station, 0.0, 0.0)
    xc = (le + te) / 2
    cg = float((dm * xc).sum() / m)
    r = body_radius + y
    ixx = float((dm * (r * r + c.values["thickness"] ** 2 / 12)).sum())
    iyy = float((dm * ((xc - cg) ** 2 + chord**2 / 12)).sum() + (ixx / 2 if n_fins >= 2 else 0.0))
    return MassPoint(m, c.station + cg, ixx, iyy)


def _parent_radius(c: Component) -> float:
    p = c.parent
    try:
        return (p.fore_radius + p.aft_radius) / 2
    except (AttributeError, KeyError):
        return 0.0


def component_mass(c: Component) -> MassPoint:
    """The mass, CG and inertia of one component by itself (without its children and overrides)."""
    k = c.kind
    rho = c.material.density if c.material else 0.0
    if k in ("nosecone", "bodytube", "transition"):
        if k == "bodytube":
            return _tube(c.station, c.length, c.values["radius"], c.values["radius"] - c.values["thickness"], rho)
        return _symmetric(c)
    if k in FIN_KINDS:
        return _fins(c, _parent_radius(c))
    if k in ("innertube", "tubecoupler", "engineblock", "launchlug"):
        ro = c.values["outerradius"] if k != "launchlug" else c.values["radius"]
        return _tube(c.station, c.length, ro, ro - c.values["thickness"], rho)
    if k == "centeringring":
        return _tube(c.station, c.length, c.values["outerradius"], c.values["innerradius"], rho)
    if k == "bulkhead":
        return _tube(c.station, c.length, c.values["outerradius"], 0.0, rho)
    if k == "masscomponent":
        return _cylinder(c.station, c.length, c.get("packedradius"), c.values["mass"])
    if k == "parachute":
        m = rho * math.pi * c.values["diameter"] ** 2 / 4
        if c.line_material is not None:
            m += c.get("linecount") * c.get("linelength") * c.line_material.density
        return _cylinder(c.station, c.length, c.get("packedradius"), m)
    if k == "streamer":
        return _cylinder(c.station, c.length, c.get("packedradius"), rho * c.values["striplength"] * c.values["stripwidth"])
    if k == "shockcord":
        return _cylinder(c.station, c.length, c.get("packedradius"), rho * c.values["cordlength"])
    if k == "railbutton":
        od = c.get("outerdiameter")
        height = c.get("height", c.get("baseheight") + c.get("flangeheight") + c.get("screwheight"))
        m = rho * math.pi * od**2 / 4 * height
        return _cylinder(c.station, c.length, od / 2, m)
    return MassPoint(0.0, c.station, 0.0, 0.0)


def _with_overrides(c: Component) -> MassPoint:
    own = component_mass(c)
    children = [_with_overrides(ch) for ch in c.children]
    if c.override_subcomponents:
        total = combine([own] + children)
        mass = c.values.get("overridemass", total.mass)
        cg = c.station + c.values["overridecg"] if "overridecg" in c.values else None
        if total.mass <= 0:
            return _cylinder(c.station, c.length, 0.0, mass) if cg is None else MassPoint(mass, cg, 0.0, 0.0)
        return total.scaled(mass, cg)
    if "overridemass" in c.values:
        if own.mass > 0:
            own = own.scaled(c.values["overridemass"])
        else:
            own = MassPoint(c.values["overridemass"], c.station + c.length / 2, 0.0, 0.0)
    if "overridecg" in c.values:
        own = MassPoint(own.mass, c.station + c.values["overridecg"], own.ixx, own.iyy)
    return combine([own] + children)


def structure_mass(design: RocketDesign) -> MassPoint:
    """Everything but the motor: the empty rocket, with overrides applied."""
    return _with_overrides(design.stage)


def motor_mass_point(design: RocketDesign, mass: float) -> MassPoint:
    """The motor of ``mass`` kg in its mount: a solid cylinder, aft end at the mount's aft end plus overhang."""
    mount = design.motor_mounts()[0]
    motor = mount.motor
    fore = mount.aft + motor.overhang - motor.length
    return _cylinder(fore, motor.length, motor.diameter / 2, mass)
