"""Outer-mould-line geometry of an axisymmetric rocket with fin sets.

All lengths are in metres. Stations are measured along the body axis from the
nose tip, positive aft, as OpenRocket and DATCOM do. These are plain
parameter objects: the builder fills them from the rocket file and the
aerodynamic sources (built-in estimator, DATCOM deck writer) read them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["NOSE_SHAPES", "Nose", "Transition", "FinSet", "RocketGeometry"]

#: Nose shapes understood by the estimator and the DATCOM deck writer.
NOSE_SHAPES = ("conical", "ogive", "tangent_ogive", "von_karman", "haack", "parabolic", "power", "elliptical")


@dataclass(frozen=True)
class Nose:
    """Nose cone.

    Parameters
    ----------
    shape : str
        One of :data:`NOSE_SHAPES`. ``ogive`` and ``tangent_ogive`` are the same
        tangent ogive.
    length : float
        Axial length from the tip to the shoulder, m.
    base_radius : float
        Radius at the shoulder, m (the body radius).
    shape_parameter : float
        Haack ``C`` (0 for von Kármán, 1/3 for LV-Haack), power-series exponent
        ``n`` or parabolic ``K``. Ignored by the other shapes.
    """

    shape: str
    length: float
    base_radius: float
    shape_parameter: float = 0.0

    def radius(self, x: float) -> float:
        """Radius of the nose at station ``x`` (0 at the tip), m."""
        L, R = self.length, self.base_radius
        if x <= 0.0:
            return 0.0
        if x >= L:
            return R
        s = self.shape
        if s == "conical":
            return R * x / L
        if s in ("ogive", "tangent_ogive"):
            rho = (R * R + L * L) / (2.0 * R)
            return math.sqrt(rho * rho - (L - x) ** 2) + R - rho
        if s in ("von_karman", "haack"):
            theta = math.acos(1.0 - 2.0 * x / L)
            c = 0.0 if s == "von_karman" else self.shape_parameter
            return R / math.sqrt(math.pi) * math.sqrt(theta - math.sin(2.0 * theta) / 2.0 + c * math.sin(theta) ** 3)
        if s == "parabolic":
            k = self.shape_parameter if self.shape_parameter > 0 else 1.0
            xi = x / L
            return R * (2.0 * xi - k * xi * xi) / (2.0 - k)
        if s == "power":
            n = self.shape_parameter if self.shape_parameter > 0 else 0.5
            return R * (x / L) ** n
        if s == "elliptical":
            return R * math.sqrt(max(0.0, 1.0 - ((L - x) / L) ** 2))
        raise ValueError(f"unknown nose shape {s!r}")

    def radii(self, x) -> np.ndarray:
        """:meth:`radius` at every station of the array ``x``, m (vectorised; the same formulas)."""
        x = np.asarray(x, dtype=float)
        L, R = self.length, self.base_radius
        xi = np.clip(x, 0.0, L)
        s = self.shape
        if s == "conical":
            r = R * xi / L
        elif s in ("ogive", "tangent_ogive"):
            rho = (R * R + L * L) / (2.0 * R)
            r = np.sqrt(rho * rho - (L - xi) ** 2) + R - rho
        elif s in ("von_karman", "haack"):
            theta = np.arccos(1.0 - 2.0 * xi / L)
            c = 0.0 if s == "von_karman" else self.shape_parameter
            r = R / math.sqrt(math.pi) * np.sqrt(theta - np.sin(2.0 * theta) / 2.0 + c * np.sin(theta) ** 3)
        elif s == "parabolic":
            k = self.shape_parameter if self.shape_parameter > 0 else 1.0
            u = xi / L
            r = R * (2.0 * u - k * u * u) / (2.0 - k)
        elif s == "power":
            n = self.shape_parameter if self.shape_parameter > 0 else 0.5
            r = R * (xi / L) ** n
        elif s == "elliptical":
            r = R * np.sqrt(np.maximum(0.0, 1.0 - ((L - xi) / L) ** 2))
        else:
            raise ValueError(f"unknown nose shape {s!r}")
        return np.where(x <= 0.0, 0.0, np.where(x >= L, R, r))

    def volume(self, n: int = 400) -> float:
        """Enclosed volume, m³ (midpoint rule over ``n`` slices)."""
        h = self.length / n
        return sum(math.pi * self.radius((i + 0.5) * h) ** 2 * h for i in range(n))


@dataclass(frozen=True)
class Transition:
    """A conical shoulder or boat tail between two radii.

    Parameters
    ----------
    station : float
        Station of the forward end, m from the nose tip.
    length : float
        Axial length, m.
    fore_radius, aft_radius : float
        Radii at the forward and aft ends, m.
    """

    station: float
    length: float
    fore_radius: float
    aft_radius: float


@dataclass(frozen=True)
class FinSet:
    """A set of identical trapezoidal fins spaced evenly around the body.

    Parameters
    ----------
    count : int
        Number of fins (1 to 8).
    root_chord, tip_chord, span : float
        Exposed planform, m.
    sweep_length : float
        Axial distance from the root leading edge to the tip leading edge, m.
    thickness : float
        Fin thickness, m.
    station : float
        Station of the root leading edge, m from the nose tip.
    body_radius : float
        Body radius at the fin root, m.
    theta0 : float
        Angular position of the first fin about the body x axis, rad, measured
        from body +y towards +z (paper Fig. 3).
    cant : float
        Cant angle, rad: a fixed deflection δ of every fin.
    """

    count: int
    root_chord: float
    tip_chord: float
    span: float
    sweep_length: float
    thickness: float
    station: float
    body_radius: float
    theta0: float = 0.0
    cant: float = 0.0

    @property
    def area(self) -> float:
        """Exposed area of one fin, m²."""
        return 0.5 * (self.root_chord + self.tip_chord) * self.span

    @property
    def sweep_angle(self) -> float:
        """Leading-edge sweep angle, rad."""
        return math.atan2(self.sweep_length, self.span)

    @property
    def mid_chord_sweep(self) -> float:
        """Sweep angle of the mid-chord line, rad."""
        return math.atan2(self.sweep_length + 0.5 * (self.tip_chord - self.root_chord), self.span)

    @property
    def mac(self) -> float:
        """Mean aerodynamic chord, m."""
        cr, ct = self.root_chord, self.tip_chord
        return 2.0 / 3.0 * (cr * cr + cr * ct + ct * ct) / (cr + ct)

    @property
    def mac_span_position(self) -> float:
        """Spanwise position of the MAC from the root, m."""
        cr, ct = self.root_chord, self.tip_chord
        return self.span / 3.0 * (cr + 2.0 * ct) / (cr + ct)

    @property
    def mac_leading_edge(self) -> float:
        """Station of the MAC leading edge, m from the nose tip."""
        return self.station + self.sweep_length * self.mac_span_position / self.span

    @property
    def angles(self) -> list[float]:
        """Angular position θ of each fin, rad."""
        return [self.theta0 + 2.0 * math.pi * i / self.count for i in range(self.count)]

    @property
    def trailing_edge_station(self) -> float:
        """Station of the root trailing edge, m."""
        return self.station + self.root_chord


@dataclass(frozen=True)
class RocketGeometry:
    """The whole outer mould line.

    Parameters
    ----------
    nose : Nose
        The nose cone; its base radius is the body radius.
    body_length : float
        Length of the cylindrical body tube behind the nose, m.
    transitions : tuple of Transition
        Boat tails or shoulders, aft of the body tube.
    fin_sets : tuple of FinSet
        The fin sets.
    surface_roughness : float
        Equivalent sand roughness of the skin, m (OpenRocket's "regular paint" is 60 µm).
    """

    nose: Nose
    body_length: float
    transitions: tuple[Transition, ...] = ()
    fin_sets: tuple[FinSet, ...] = ()
    surface_roughness: float = 60e-6
    extra: dict = field(default_factory=dict, compare=False, repr=False)

    @property
    def radius(self) -> float:
        """Body (reference) radius, m."""
        return self.nose.base_radius

    @property
    def diameter(self) -> float:
        """Body (reference) diameter, m."""
        return 2.0 * self.nose.base_radius

    @property
    def reference_area(self) -> float:
        """Reference area π r², m²."""
        return math.pi * self.radius**2

    @property
    def length(self) -> float:
        """Overall length from the tip to the aft end, m."""
        end = self.nose.length + self.body_length
        for t in self.transitions:
            end = max(end, t.station + t.length)
        return end

    @property
    def aft_radius(self) -> float:
        """Radius of the base, m."""
        if self.transitions:
            last = max(self.transitions, key=lambda t: t.station)
            return last.aft_radius
        return self.radius

    def radii_at(self, x) -> np.ndarray:
        """:meth:`radius_at` at every station of the array ``x``, m (vectorised)."""
        x = np.asarray(x, dtype=float)
        r = np.where(x <= self.nose.length, self.nose.radii(x), self.radius)
        done = x <= self.nose.length
        for t in self.transitions:
            inside = ~done & (x >= t.station) & (x <= t.station + t.length)
            f = (x - t.station) / t.length if t.length > 0 else np.ones_like(x)
            r = np.where(inside, t.fore_radius + f * (t.aft_radius - t.fore_radius), r)
            done = done | inside
        return np.where((x < 0.0) | (x > self.length), 0.0, r)

    def radius_at(self, x: float) -> float:
        """Outer radius at station ``x``, m (0 outside the body)."""
        if x < 0.0 or x > self.length:
            return 0.0
        if x <= self.nose.length:
            return self.nose.radius(x)
        for t in self.transitions:
            if t.station <= x <= t.station + t.length:
                f = (x - t.station) / t.length if t.length > 0 else 1.0
                return t.fore_radius + f * (t.aft_radius - t.fore_radius)
        return self.radius
