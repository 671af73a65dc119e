"""Digital DATCOM input deck (for005) for a gncsim rocket.

:func:`write_deck` turns a :class:`~gncsim.vehicle.geometry.RocketGeometry`
and a Mach × altitude × α grid into a deck that follows the generator
checklist of ``tests/data/datcom/FORMAT.md`` §8:

* ``DIM M``, ``DERIV RAD`` and ``BUILD`` (body alone and body + fins both
  print), optionally ``PART`` (base drag, used for the motor-on axial force)
  and ``DAMP`` (dynamic derivatives);
* ``$FLTCON`` with ``LOOP=2.0`` and deliberate ``STMACH``/``TSMACH``;
* ``$OPTINS`` with ``SREF`` = π r², ``CBARR`` = ``BLREF`` = the diameter;
* ``$SYNTHS`` with the moment reference ``XCG`` and the theoretical apex of
  the fin "wing" ``XW`` = x_LE,root − r tan Λ (``XV``/``XVF`` for 4 fins);
* ``$BODY`` with at most 20 stations from the nose shape, the fin root
  leading edge and the base, ``BNOSE``/``BLN``/``BLA`` (``BTAIL`` for a boat tail);
* ``$WGPLNF`` (and ``$VTPLNF``/``$VFPLNF`` for a cruciform set) with the
  planform extended to the centre line, and the NACA section cards.

What DATCOM cannot take is refused with a :class:`~gncsim.errors.GncsimInputError`
whose ``field`` is the rocket-file path of the cause (``fins[0].count``,
``body.tail.aft_diameter``...), so that the caller can add the file and line:

* more than one fin set — DATCOM has one wing; a second set would have to be
  a horizontal tail, whose pitching moment DATCOM drops (FORMAT.md §3.8);
* fin counts other than 2 and 4 — a wing is a symmetric pair in the pitch
  plane and the only other surfaces are one upper and one lower fin, so 1, 3,
  5–8 fins have no DATCOM layout (use the built-in estimator for those);
* flares, shoulders and more than one boat tail (DATCOM's body methods take a
  nose, a cylinder and one conical after-body).

A grid with more than 20 Mach numbers, altitudes or angles is split into
several cases (the Cartesian product of nearly equal chunks), each a complete
deck ending with ``NEXT CASE``. At least :data:`MIN_ALPHA` angles of attack are
written in every case (:func:`complete_alpha`): with three, DATCOM's α = 0
row is wrong.

Body stations and radii come from the exact geometry (:func:`body_stations`),
and no radius aft of the nose tip is ever written as zero.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from gncsim.aero.datcom.cards import MAX_ARRAY, check_cards, format_real, namelist_cards
from gncsim.errors import GncsimInputError
from gncsim.vehicle.geometry import FinSet, RocketGeometry

__all__ = ["DatcomGrid", "MIN_ALPHA", "write_deck", "body_stations", "complete_alpha", "fin_planform", "split_grid"]

#: Nose shapes DATCOM's supersonic methods treat as a cone (BNOSE=1); all
#: others are entered as ogives (BNOSE=2), with their true radii at the stations.
_CONICAL = ("conical",)


@dataclass(frozen=True)
class DatcomGrid:
    """The flight-condition grid of a DATCOM run.

    Parameters
    ----------
    mach : sequence of float
        Mach numbers, ascending.
    altitude : sequence of float
        Geometric altitudes, m (standard atmosphere).
    alpha_deg : sequence of float
        Angles of attack, deg, ascending.
    xcg : float
        Moment reference, m from the nose tip.
    stmach, tsmach : float
        Upper Mach limit of the subsonic methods and lower limit of the
        supersonic ones (FORMAT.md §3.1).
    """

    mach: tuple[float, ...]
    altitude: tuple[float, ...]
    alpha_deg: tuple[float, ...]
    xcg: float
    stmach: float = 0.95
    tsmach: float = 1.05

    def __post_init__(self) -> None:
        for name in ("mach", "altitude", "alpha_deg"):
            object.__setattr__(self, name, tuple(float(v) for v in getattr(self, name)))

    def as_dict(self) -> dict:
        """Plain-data form (used in cache keys)."""
        return {
            "mach": list(self.mach), "altitude": list(self.altitude), "alpha_deg": list(self.alpha_deg),
            "xcg": self.xcg, "stmach": self.stmach, "tsmach": self.tsmach,
        }


def _check_grid(mach, altitude, alpha_deg, stmach, tsmach, field_prefix: str = "aero.grid") -> None:
    def ascending(values, name, lo=-math.inf, hi=math.inf):
        if len(values) == 0:
            raise GncsimInputError(f"the DATCOM grid needs at least one {name} value", field=f"{field_prefix}.{name}")
        for v in values:
            if not math.isfinite(v) or not lo <= v <= hi:
                raise GncsimInputError(f"{name} value {v} is outside [{lo}, {hi}]", field=f"{field_prefix}.{name}")
        if any(b <= a for a, b in zip(values, values[1:])):
            raise GncsimInputError(f"{name} values must be strictly ascending", field=f"{field_prefix}.{name}")

    ascending(mach, "mach", 0.01, 10.0)
    ascending(altitude, "altitude", -500.0, 100_000.0)
    ascending(alpha_deg, "alpha_deg", -90.0, 90.0)
    if not 0.6 <= stmach <= 0.99:
        raise GncsimInputError(f"STMACH must lie in [0.6, 0.99], got {stmach}", field=f"{field_prefix}.stmach")
    if not 1.01 <= tsmach <= 1.4:
        raise GncsimInputError(f"TSMACH must lie in [1.01, 1.4], got {tsmach}", field=f"{field_prefix}.tsmach")


def split_grid(values: Sequence[float], size: int = MAX_ARRAY) -> list[list[float]]:
    """Split a list into as few consecutive chunks of at most ``size`` values as possible,
    of nearly equal length (23 values give 12 + 11, not 20 + 3)."""
    values = list(values)
    if not values:
        return []
    n = -(-len(values) // size)
    bounds = [round(k * len(values) / n) for k in range(n + 1)]
    return [values[a:b] for a, b in zip(bounds, bounds[1:])]


#: Fewest angles of attack written per case. With three (0, 2, 4 deg) a real
#: DATCOM run of the test rocket printed CN = -0.016 at α = 0 and a CLA 5 % high
#: (13.86 instead of 13.19 /rad at Mach 0.3); every real run in
#: tests/data/datcom/ has at least six angles and CN = 0 at α = 0.
MIN_ALPHA = 4


def complete_alpha(alpha_deg: Sequence[float], minimum: int = MIN_ALPHA, top: float = 90.0) -> list[float]:
    """The angle-of-attack schedule with at least ``minimum`` values.

    Missing values continue the last step upwards (2° when only one angle is
    given) while they stay at or below ``top``; beyond that, the widest gap is
    halved.

    Parameters
    ----------
    alpha_deg : sequence of float
        Ascending angles of attack, deg.
    minimum : int
        Fewest values returned.
    top : float
        Largest angle added, deg.

    Returns
    -------
    list of float
        ``alpha_deg`` itself when it is long enough, else a longer ascending list
        that contains every given angle.
    """
    out = [float(a) for a in alpha_deg]
    while out and len(out) < minimum:
        step = out[-1] - out[-2] if len(out) > 1 else 2.0
        if out[-1] + step <= top:
            out.append(out[-1] + step)
        else:
            width, i = max((b - a, i) for i, (a, b) in enumerate(zip(out, out[1:])))
            out.insert(i + 1, out[i] + 0.5 * width)
    return out


def _fin_set(geometry: RocketGeometry) -> FinSet | None:
    if not geometry.fin_sets:
        return None
    if len(geometry.fin_sets) > 1:
        raise GncsimInputError(
            f"DATCOM takes one fin set, this rocket has {len(geometry.fin_sets)}: Digital DATCOM has a single "
            "wing, and a second set entered as horizontal tail loses its pitching moment. Use the built-in "
            "estimator (aero: {source: estimator}) for this rocket",
            field="fins[1]",
        )
    fins = geometry.fin_sets[0]
    if fins.count not in (2, 4):
        raise GncsimInputError(
            f"DATCOM can model 2 fins (a wing pair) or 4 fins (wing pair + upper and lower fin), not {fins.count}. "
            "Use the built-in estimator (aero: {source: estimator}) for this rocket",
            field="fins[0].count",
        )
    for name, where in (("root_chord", "fins[0].root_chord"), ("span", "fins[0].span"),
                        ("body_radius", "body.diameter")):
        if not getattr(fins, name) > 0.0:
            raise GncsimInputError(f"fin {name} must be positive for DATCOM", field=where)
    if fins.tip_chord < 0.0:
        raise GncsimInputError("fin tip chord must not be negative", field="fins[0].tip_chord")
    if not 0.0 < fins.station < geometry.length:
        raise GncsimInputError("the fin root leading edge must lie on the body", field="fins[0].station")
    return fins


def fin_planform(fins: FinSet) -> dict[str, float]:
    """Theoretical (centre-line) planform of a fin pair, FORMAT.md §3.5.

    Parameters
    ----------
    fins : FinSet
        The exposed fin geometry.

    Returns
    -------
    dict
        ``CHRDR`` = c_r + r (c_r − c_t)/s, ``CHRDTP`` = c_t, ``SSPN`` = r + s,
        ``SSPNE`` = s, ``SAVSI`` = leading-edge sweep in degrees, ``CHSTAT`` = 0,
        and ``apex`` = x_LE,root − r tan Λ (DATCOM's ``XW``).
    """
    r, s = fins.body_radius, fins.span
    cr, ct = fins.root_chord, fins.tip_chord
    chrdr = cr + r * (cr - ct) / s
    if chrdr <= 0.0:
        raise GncsimInputError("the fin planform extended to the centre line has no positive root chord",
                               field="fins[0]")
    sweep = fins.sweep_angle
    return {
        "CHRDR": chrdr,
        "CHRDTP": ct,
        "SSPN": r + s,
        "SSPNE": s,
        "SAVSI": math.degrees(sweep),
        "CHSTAT": 0.0,
        "apex": fins.station - r * math.tan(sweep),
    }


def body_stations(geometry: RocketGeometry, n_nose: int = 10) -> tuple[list[float], list[float]]:
    """Body stations and radii for ``$BODY`` (at most 20).

    The nose gets ``n_nose`` intervals, denser towards the tip (a half-cosine
    spacing), then the cylinder, the fin root leading and trailing edges, the
    start of a boat tail and the base are added, and the longest gaps aft of
    the nose are halved until there are 20 stations.

    Every station is computed from the exact geometry and clamped to the body
    (0 to ``geometry.length``); the base is exactly ``geometry.length``, and
    each radius is the radius of the body at that exact station, so a station
    that lies on the base by construction never reads as "outside the body"
    (radius 0). Rounding to the card's 6 significant digits happens only when
    the deck is printed.

    Parameters
    ----------
    geometry : RocketGeometry
        The rocket.
    n_nose : int
        Number of intervals along the nose.

    Returns
    -------
    x, r : list of float
        Stations, m from the nose tip, and radii, m.

    Raises
    ------
    GncsimInputError
        More than 20 stations are needed, or a radius aft of the nose tip is
        not positive (``field="body"``; never for a valid geometry).
    """
    length = geometry.length
    L = geometry.nose.length
    # stations closer than this, or printed alike on the card, are the same station
    tol = 1e-6 * max(length, 1.0)

    def clamp(v: float) -> float:
        return min(max(v, 0.0), length)

    required = [clamp(L * (1.0 - math.cos(0.5 * math.pi * i / n_nose))) for i in range(n_nose + 1)]
    required.append(clamp(L + geometry.body_length))
    for t in geometry.transitions:
        required += [clamp(t.station), clamp(t.station + t.length)]
    for f in geometry.fin_sets:
        required += [clamp(f.station), clamp(f.station + f.root_chord)]
    required += [0.0, length]
    xs: list[float] = []
    for v in sorted(required):
        if xs and (v - xs[-1] <= tol or format_real(v) == format_real(xs[-1])):
            # keep the exact ends of the body
            if v == length:
                xs[-1] = length
            continue
        xs.append(v)
    # fill the longest gaps aft of the nose until 20 stations
    while len(xs) < MAX_ARRAY:
        # equal gaps (to round-off) are split aft first
        gaps = [(round(b - a, 9), i) for i, (a, b) in enumerate(zip(xs, xs[1:])) if a >= L - tol]
        if not gaps:
            break
        width, i = max(gaps)
        if width < 0.05 * length:
            break
        xs.insert(i + 1, 0.5 * (xs[i] + xs[i + 1]))
    if len(xs) > MAX_ARRAY:
        raise GncsimInputError(f"the body needs {len(xs)} stations, DATCOM takes {MAX_ARRAY}", field="body")
    rs = [geometry.radius_at(x) for x in xs]
    _check_radii(xs, rs, length)
    return xs, rs


def _check_radii(xs: Sequence[float], rs: Sequence[float], length: float) -> None:
    """Every station aft of the nose tip lies on the body and has a positive radius.

    DATCOM takes a zero radius without complaint and then drops the body's
    supersonic normal force (a body ending in a point), which silently moves
    the CP by calibres; a zero radius here is therefore never written.
    """
    for k, (x, r) in enumerate(zip(xs, rs)):
        if not 0.0 <= x <= length:
            raise GncsimInputError(f"body station {k + 1} ({x!r} m) lies outside the body (0 to {length!r} m)",
                                   field="body")
        if k > 0 and not (r > 0.0 and math.isfinite(r)):
            raise GncsimInputError(f"the body radius at station {x:.6g} m is {r!r}: DATCOM would take it as "
                                   "a body that ends in a point", field="body")
    if len(xs) < 2 or xs[0] != 0.0 or xs[-1] != length:
        raise GncsimInputError("the DATCOM body stations must run from the nose tip to the base", field="body")


def _body_namelist(geometry: RocketGeometry) -> dict:
    nose = geometry.nose
    trs = sorted(geometry.transitions, key=lambda t: t.station)
    tube_end = nose.length + geometry.body_length
    if len(trs) > 1:
        raise GncsimInputError("DATCOM takes at most one boat tail; this rocket has several transitions",
                               field="body.tail")
    values: dict = {}
    xs, rs = body_stations(geometry)
    values["NX"] = float(len(xs))
    values["BNOSE"] = 1.0 if nose.shape in _CONICAL else 2.0
    if trs:
        t = trs[0]
        if t.aft_radius >= t.fore_radius:
            raise GncsimInputError(
                f"DATCOM cannot take a flare (aft diameter {2 * t.aft_radius:g} m, body {2 * t.fore_radius:g} m): "
                "its body methods know only a boat tail, whose aft diameter is smaller. Use the built-in "
                "estimator (aero: {source: estimator}) for this rocket", field="body.tail.aft_diameter")
        if abs(t.station - tube_end) > 1e-6:
            raise GncsimInputError("the boat tail must start at the end of the body tube for DATCOM",
                                   field="body.tail")
        values["BTAIL"] = 1.0
    values["BLN"] = nose.length
    values["BLA"] = geometry.body_length
    values["X"] = xs
    values["R"] = rs
    return values


def _naca(fins: FinSet, naca: str | None) -> str:
    if naca is None:
        pct = max(1, min(30, round(100.0 * fins.thickness / fins.root_chord))) if fins.thickness > 0 else 5
        naca = f"00{pct:02d}"
    if len(naca) != 4 or not naca.isdigit():
        raise GncsimInputError(f"NACA section must be a 4-digit designation such as '0005', got {naca!r}",
                               field="aero.naca")
    return naca


def write_deck(
    geometry: RocketGeometry,
    mach: Sequence[float],
    altitude: Sequence[float],
    alpha_deg: Sequence[float],
    xcg: float,
    *,
    caseid: str = "GNCSIM ROCKET",
    stmach: float = 0.95,
    tsmach: float = 1.05,
    naca: str | None = None,
    build: bool = True,
    part: bool = True,
    damp: bool = True,
) -> str:
    """Write a Digital DATCOM deck for a rocket.

    Parameters
    ----------
    geometry : RocketGeometry
        The rocket; stations from the nose tip. At most one fin set, of 2 or 4 fins.
    mach : sequence of float
        Mach numbers, ascending.
    altitude : sequence of float
        Altitudes, m, ascending.
    alpha_deg : sequence of float
        Angles of attack, deg, ascending. Fewer than :data:`MIN_ALPHA` are
        completed by :func:`complete_alpha`.
    xcg : float
        Moment reference (``XCG``), m from the nose tip: the point the simulator uses.
    caseid : str
        Case title (upper-cased, at most 60 characters; a part number is added
        when the grid is split).
    stmach, tsmach : float
        Subsonic upper and supersonic lower Mach limits. The defaults 0.95 and
        1.05 give complete tables at every Mach outside (0.95, 1.05).
    naca : str, optional
        4-digit NACA section of the fins; default ``00tt`` from the fin
        thickness over the root chord.
    build : bool
        Print every component (needed to separate the fins from the body).
    part : bool
        Print the partial output (base drag, used for the motor-on axial force).
    damp : bool
        Print the dynamic derivatives.

    Returns
    -------
    str
        The deck, LF line endings, one or more cases.

    Raises
    ------
    GncsimInputError
        Geometry or grid that DATCOM cannot take.
    """
    mach, altitude, alpha_deg = list(map(float, mach)), list(map(float, altitude)), list(map(float, alpha_deg))
    _check_grid(mach, altitude, alpha_deg, stmach, tsmach)
    alpha_deg = complete_alpha(alpha_deg)
    if not 0.0 <= xcg <= geometry.length:
        raise GncsimInputError(f"moment reference {xcg} m lies outside the body", field="mass.dry.cg")
    fins = _fin_set(geometry)
    body = _body_namelist(geometry)
    d = geometry.diameter
    optins = {"SREF": geometry.reference_area, "CBARR": d, "BLREF": d}
    synths: dict = {"XCG": xcg, "ZCG": 0.0}
    planform: dict = {}
    if fins is not None:
        pf = fin_planform(fins)
        apex = pf.pop("apex")
        synths.update({"XW": apex, "ZW": 0.0, "ALIW": 0.0})
        if fins.count == 4:
            synths.update({"XV": apex, "ZV": 0.0, "VERTUP": True, "XVF": apex, "ZVF": 0.0})
        planform = pf
    title = " ".join(caseid.upper().encode("ascii", "replace").decode().split())[:60] or "GNCSIM ROCKET"

    chunks = [(m, h, a) for h in split_grid(altitude) for m in split_grid(mach) for a in split_grid(alpha_deg)]
    cards: list[str] = []
    for k, (m, h, a) in enumerate(chunks):
        cards += ["DIM M", "DERIV RAD"]
        if build:
            cards.append("BUILD")
        if part:
            cards.append("PART")
        if damp:
            cards.append("DAMP")
        fltcon = {
            "NMACH": float(len(m)), "MACH": m, "NALT": float(len(h)), "ALT": h, "LOOP": 2.0,
            "NALPHA": float(len(a)), "ALSCHD": a, "STMACH": stmach, "TSMACH": tsmach,
        }
        cards += namelist_cards("FLTCON", fltcon)
        cards += namelist_cards("OPTINS", optins)
        cards += namelist_cards("SYNTHS", synths)
        cards += namelist_cards("BODY", body)
        if fins is not None:
            cards += namelist_cards("WGPLNF", {**planform, "TWISTA": 0.0, "DHDADI": 0.0, "TYPE": 1.0})
            if fins.count == 4:
                cards += namelist_cards("VTPLNF", {**planform, "TYPE": 1.0})
                cards += namelist_cards("VFPLNF", {**planform, "TYPE": 1.0})
            section = _naca(fins, naca)
            cards.append(f"NACA-W-4-{section}")
            if fins.count == 4:
                cards += [f"NACA-V-4-{section}", f"NACA-F-4-{section}"]
        suffix = f" PART {k + 1}/{len(chunks)}" if len(chunks) > 1 else ""
        cards.append(f"CASEID {title}{suffix}")
        cards.append("NEXT CASE")
    check_cards(cards)
    return "\n".join(cards) + "\n"
