"""Built-in semi-empirical aerodynamic estimator.

Turns a :class:`~gncsim.vehicle.geometry.RocketGeometry` into
:class:`~gncsim.aero.tables.AeroTables` for the per-fin component model of
paper section IV.B, with methods chosen to match Digital DATCOM on the test
rocket:

* body (nose, tube, transitions): slender-body normal force
  ``CNα = 2 (A₂ − A₁)/A_ref`` per component with the CP from the volume
  (Barrowman; Niskanen, OpenRocket technical documentation sec. 3.2.1), with
  DATCOM 4.2.1.1's apparent-mass factor and no boat-tail lift aft of the end
  of potential flow (or Barrowman's unchanged), plus Jorgensen's viscous
  crossflow (NASA TR R-474) at angle of attack;
* fins: Diederich's lift-curve slope (DATCOM 4.1.3.2) subsonic, Ackeret's
  ``4/β`` with a tip-loss factor supersonic, a cubic Hermite join in the
  transonic band, and fin–body interference ``K = (1 + τ)²`` (NACA Report 1307;
  the default) or Barrowman's ``1 + τ`` (as OpenRocket and RocketPy);
* axial force: the drag build-up of :mod:`gncsim.aero.drag_buildup`.
"""

from __future__ import annotations

import math

import numpy as np

from gncsim.aero.drag_buildup import axial_alpha_factor, drag_breakdown
from gncsim.aero.tables import AeroTables
from gncsim.vehicle.geometry import FinSet, Nose, RocketGeometry

__all__ = [
    "TRANSONIC_BAND",
    "default_mach_grid",
    "default_alpha_grid",
    "nose_properties",
    "BODY_METHODS",
    "apparent_mass_factor",
    "potential_flow_end",
    "body_components",
    "body_normal_force_slope",
    "crossflow_factor",
    "crossflow_drag_coefficient",
    "body_normal_force",
    "effective_body_areas",
    "body_pitch_damping",
    "fin_span_ratio",
    "FIN_BODY_INTERFERENCE",
    "interference_factor",
    "fin_count_factor",
    "fin_aspect_ratio",
    "fin_normal_force_slope",
    "fin_cp_fraction",
    "fin_cp",
    "fin_rcp",
    "estimate_tables",
]

#: Mach band (start, end) over which the subsonic and supersonic fin methods
#: are joined by a cubic Hermite polynomial (values and slopes match at both ends):
#: OpenRocket's band for the fin normal force (Niskanen; the fin slope is
#: interpolated between Mach 0.9 and 1.5). Against the real DATCOM outputs it
#: lowers the estimator's overshoot at Mach 1.1–1.2 from 6–24 % to 0.5–16 %
#: (docs/aero.md).
TRANSONIC_BAND = (0.9, 1.5)


# ----------------------------------------------------------------------- grids
def default_mach_grid() -> np.ndarray:
    """Mach grid of :func:`estimate_tables`: 0.01…3.0, every 0.05 and every 0.02 in 0.8–1.3."""
    return np.unique(
        np.round(
            np.concatenate([[0.01], np.arange(0.05, 0.8, 0.05), np.arange(0.8, 1.3, 0.02), np.arange(1.3, 3.0001, 0.05)]),
            6,
        )
    )


def default_alpha_grid() -> np.ndarray:
    """Angle-of-attack grid of :func:`estimate_tables`, rad: 0, 0.01° (so that the α → 0 slope queries of AeroTables see the linear values), 0.5°, 1°…6°, then every 2° to 20°, every 2.5° to 30°."""
    deg = [0.0, 0.01, 0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 18.0, 20.0, 22.5, 25.0, 27.5, 30.0]
    return np.radians(deg)


# ------------------------------------------------------------------------ body
def _beta(mach):
    return np.sqrt(np.abs(1.0 - np.asarray(mach, dtype=float) ** 2))


def nose_properties(nose: Nose, n: int = 800) -> dict:
    """Integral properties of a nose cone.

    Parameters
    ----------
    nose : Nose
        The nose.
    n : int
        Number of midpoint slices.

    Returns
    -------
    dict
        ``volume`` (m³), ``planform_area`` (m², ``2∫r dx``),
        ``planform_centroid`` (m from the tip) and ``cp`` (m from the tip, the
        Barrowman value ``(l A(l) − V)/A(l)``).
    """
    h = nose.length / n
    x = (np.arange(n) + 0.5) * h
    r = nose.radii(x)
    volume = float(np.sum(math.pi * r**2) * h)
    plan = float(np.sum(2.0 * r) * h)
    centroid = float(np.sum(2.0 * r * x) * h / plan)
    a_base = math.pi * nose.base_radius**2
    return {"volume": volume, "planform_area": plan, "planform_centroid": centroid, "cp": (nose.length * a_base - volume) / a_base}


def apparent_mass_factor(fineness: float) -> float:
    """Munk's apparent-mass factor ``k₂ − k₁`` of a prolate spheroid of fineness ``l/d``.

    Lamb's closed form (Lamb, *Hydrodynamics*, §373; the curve of DATCOM 4.2.1.1):
    with the eccentricity ``e = √(1 − 1/f²)`` and ``L = ln((1 + e)/(1 − e))``,
    ``α₀ = 2(1 − e²)(L/2 − e)/e³``, ``β₀ = 1/e² − (1 − e²) L/(2e³)``,
    ``k₁ = α₀/(2 − α₀)`` and ``k₂ = β₀/(2 − β₀)``. It tends to 1 for a slender
    body (0.96 at l/d = 10, 0.99 at 20) and to 0 for a sphere.
    """
    f = max(float(fineness), 1.0 + 1e-9)
    e = math.sqrt(1.0 - 1.0 / f**2)
    L = math.log((1.0 + e) / (1.0 - e))
    a0 = 2.0 * (1.0 - e**2) * (0.5 * L - e) / e**3
    b0 = 1.0 / e**2 - (1.0 - e**2) * L / (2.0 * e**3)
    return b0 / (2.0 - b0) - a0 / (2.0 - a0)


def potential_flow_end(geometry: RocketGeometry) -> float:
    """Station ``x₀`` aft of which the body's lift is no longer potential, m (DATCOM 4.2.1.1).

    ``x₀ = 0.378 l + 0.527 x₁`` (DATCOM section 4.2.1.1), with ``x₁`` the
    station where ``dS/dx`` is most negative (the largest radius of the steepest
    contracting transition; ``x₁ = l`` when the body never contracts). Aft of
    ``x₀`` the boundary layer thickens and separates on a contracting body, so the
    negative lift that slender-body theory gives a boat tail is not realised there.
    """
    length = geometry.length
    x1, slope_min = length, 0.0
    for t in geometry.transitions:
        if t.aft_radius < t.fore_radius and t.length > 0:
            ds_dx = 2.0 * math.pi * t.fore_radius * (t.aft_radius - t.fore_radius) / t.length
            if ds_dx < slope_min:
                slope_min, x1 = ds_dx, t.station
    return 0.378 * length + 0.527 * x1


#: Body methods of :func:`body_components`.
BODY_METHODS = ("datcom", "barrowman")


def body_components(geometry: RocketGeometry, method: str = "datcom") -> list[dict]:
    """Potential normal-force slope and CP of each body component (DATCOM 4.2.1.1 with Barrowman's components).

    Slender-body theory (Barrowman; Niskanen eqs. (3.18) and (3.28)) gives each
    nose or transition ``CNα = 2 (A(l) − A(0))/A_ref`` at
    ``X = x₀ + (l A(l) − V)/(A(l) − A(0))``. As in DATCOM's method for bodies
    (4.2.1.1), every slope is multiplied by the apparent-mass factor
    :func:`apparent_mass_factor` of the body's fineness, and a contracting
    transition (boat tail) contributes only the part ahead of
    :func:`potential_flow_end`: the negative lift of a boat tail aft of ``x₀``
    is lost to the thick boundary layer there. Expanding transitions keep their
    full slope. The cylindrical tube carries no potential normal force.

    ``method="barrowman"`` is Barrowman's method unchanged (OpenRocket, RocketPy):
    no apparent-mass factor, and every transition with its full slope, so a boat
    tail has its whole negative lift.

    Returns
    -------
    list of dict
        One entry per nose and transition with a non-zero slope: ``name``,
        ``cn_alpha`` (per rad) and ``xcp`` (m from the nose tip).
    """
    if method not in BODY_METHODS:
        raise ValueError(f"unknown body method {method!r}; expected one of {', '.join(BODY_METHODS)}")
    a_ref = geometry.reference_area
    datcom = method == "datcom"
    k = apparent_mass_factor(geometry.length / geometry.diameter) if datcom else 1.0
    x0 = potential_flow_end(geometry) if datcom else math.inf
    nose = geometry.nose
    props = nose_properties(nose)
    comps = [{"name": "nose", "cn_alpha": k * 2.0 * math.pi * nose.base_radius**2 / a_ref, "xcp": props["cp"]}]
    for i, t in enumerate(geometry.transitions):
        r1, r2, length = t.fore_radius, t.aft_radius, t.length
        if r2 < r1:  # a boat tail: only the part ahead of x0 lifts
            length = min(max(x0 - t.station, 0.0), t.length)
            r2 = t.fore_radius + (t.aft_radius - t.fore_radius) * (length / t.length if t.length > 0 else 1.0)
        a1, a2 = math.pi * r1**2, math.pi * r2**2
        if abs(a2 - a1) < 1e-15 or length <= 0.0:
            continue
        vol = math.pi * length * (r1**2 + r1 * r2 + r2**2) / 3.0
        comps.append(
            {
                "name": f"transition{i}",
                "cn_alpha": k * 2.0 * (a2 - a1) / a_ref,
                "xcp": t.station + (length * a2 - vol) / (a2 - a1),
            }
        )
    return comps


def body_normal_force_slope(geometry: RocketGeometry, method: str = "datcom") -> tuple[float, float]:
    """Potential body normal-force slope and its CP, the sum of :func:`body_components` (``method`` is theirs).

    Returns
    -------
    cn_alpha : float
        Sum of the component slopes, per rad (Mach-independent, as in Barrowman's method).
    xcp : float
        Moment-weighted CP, m from the nose tip.
    """
    comps = body_components(geometry, method)
    cna = sum(c["cn_alpha"] for c in comps)
    moment = sum(c["cn_alpha"] * c["xcp"] for c in comps)
    xcp = moment / cna if abs(cna) > 1e-9 else comps[0]["xcp"]
    return cna, xcp


# η of Jorgensen (NASA TR R-474, fig. 3: crossflow proportionality factor of
# circular cylinders against fineness ratio), approximate curve values.
_ETA_FINENESS = np.array([0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 16.0, 20.0, 24.0, 30.0, 40.0])
_ETA_VALUES = np.array([0.53, 0.56, 0.60, 0.62, 0.64, 0.66, 0.67, 0.70, 0.72, 0.74, 0.76, 0.80])
# Crossflow drag coefficient of a circular cylinder against crossflow Mach number
# M sin α (Jorgensen, fig. 4; subcritical crossflow Reynolds number), approximate curve values.
_CDN_MACH = np.array([0.0, 0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.5, 2.0, 3.0, 4.0])
_CDN_VALUES = np.array([1.20, 1.20, 1.28, 1.55, 1.85, 2.05, 1.95, 1.75, 1.60, 1.45, 1.35])


def crossflow_factor(fineness: float) -> float:
    """Jorgensen's crossflow proportionality factor η for a body of fineness ``L/d``."""
    return float(np.interp(fineness, _ETA_FINENESS, _ETA_VALUES))


def crossflow_drag_coefficient(crossflow_mach):
    """Crossflow drag coefficient of a circular cylinder at crossflow Mach ``M sin α`` (Jorgensen)."""
    return np.interp(np.abs(crossflow_mach), _CDN_MACH, _CDN_VALUES)


def _body_planform(geometry: RocketGeometry, n: int = 2000) -> tuple[float, float]:
    x = np.linspace(0.0, geometry.length, n + 1)
    r = geometry.radii_at(x)
    w = 2.0 * r
    dx = np.diff(x)
    area = float(np.sum(0.5 * (w[1:] + w[:-1]) * dx))
    moment = float(np.sum(0.5 * (w[1:] * x[1:] + w[:-1] * x[:-1]) * dx))
    return area, moment / area


def body_normal_force(geometry: RocketGeometry, mach, alpha, method: str = "datcom") -> tuple[np.ndarray, np.ndarray]:
    """Body normal-force coefficient and CP over (Mach, α).

    Jorgensen (NASA TR R-474, eq. (1)), extended to Barrowman components:

    ``CN = CNα,B sin α cos α cos(α/2) + η C_dn(M sin α) (A_p/A_ref) sin² α``

    where ``CNα,B`` is the potential slope of :func:`body_normal_force_slope`
    (acting at its Barrowman CP) and the viscous crossflow term acts at the
    centroid of the planform area ``A_p``. At α = 0 the CP is the α → 0 limit.

    Parameters
    ----------
    geometry : RocketGeometry
        The rocket.
    mach, alpha : array_like
        Grids of Mach number and angle of attack (rad).
    method : {"datcom", "barrowman"}
        Potential slope of :func:`body_components`.

    Returns
    -------
    cn, xcp : ndarray, shape (nM, nA)
    """
    M = np.atleast_1d(np.asarray(mach, dtype=float))[:, None]
    a = np.atleast_1d(np.asarray(alpha, dtype=float))[None, :]
    cna, x_pot = body_normal_force_slope(geometry, method)
    plan, x_plan = _body_planform(geometry)
    eta = crossflow_factor(geometry.length / geometry.diameter)
    cn_pot = cna * np.sin(a) * np.cos(a) * np.cos(0.5 * a) * np.ones_like(M)
    cn_cf = eta * crossflow_drag_coefficient(M * np.sin(a)) * plan / geometry.reference_area * np.sin(a) ** 2
    cn = cn_pot + cn_cf
    with np.errstate(invalid="ignore", divide="ignore"):
        xcp = np.where(np.abs(cn) > 1e-12, (cn_pot * x_pot + cn_cf * x_plan) / np.where(cn == 0, 1.0, cn), x_pot)
    if abs(cna) < 1e-9:
        xcp = np.where(np.abs(cn) > 1e-12, xcp, x_plan)
    return cn, xcp


def effective_body_areas(geometry: RocketGeometry, x, method: str = "datcom") -> np.ndarray:
    """Cross-section areas of the body whose potential lift :func:`body_components` counts, at stations ``x``, m².

    ``method="barrowman"``: the body itself, ``π r(x)²``. ``method="datcom"``: the body with the
    contraction of every boat tail aft of :func:`potential_flow_end` removed (the area is held at its
    value there down the rest of that transition, and every area aft of it is raised by what the
    boat tail lost), so that every later change of area, and with it the slender-body lift
    ``2 ΔA/A_ref`` of each component, is that of :func:`body_components` before the apparent-mass
    factor: the body without the boat-tail lift that DATCOM 4.2.1.1 drops.
    """
    x = np.asarray(x, dtype=float)
    area = math.pi * np.asarray(geometry.radii_at(x), dtype=float) ** 2
    if method == "barrowman":
        return area
    if method not in BODY_METHODS:
        raise ValueError(f"unknown body method {method!r}; expected one of {', '.join(BODY_METHODS)}")
    x0 = potential_flow_end(geometry)
    lifted = np.zeros_like(area)
    for t in geometry.transitions:
        if t.aft_radius < t.fore_radius and t.length > 0:
            end = t.station + t.length
            cut = min(max(x0, t.station), end)
            r_cut = t.fore_radius + (t.aft_radius - t.fore_radius) * (cut - t.station) / t.length
            inside = (x > cut) & (x <= end)
            lifted = lifted + np.where(inside, math.pi * r_cut**2 - area, 0.0)
            lifted = lifted + np.where(x > end, math.pi * (r_cut**2 - t.aft_radius**2), 0.0)
    return area + lifted


def body_pitch_damping(geometry: RocketGeometry, moment_reference: float | None = None, method: str = "datcom",
                       n: int = 4000) -> float:
    """The body's pitch-damping derivative ``C_mq = ∂Cm/∂(q d/2V)`` about ``moment_reference``, per rad.

    Slender-body (Munk) crossflow theory: a body pitching at rate q about ``x_m`` meets the air
    at the local angle ``α + q (x − x_m)/V``; the crossflow momentum of each section,
    ``ρ A(x) w(x)``, gives the normal force per unit length ``ρ V d[A(x) w(x)]/dx`` (the law of
    the static slope :func:`body_components`). Its moment about ``x_m``, integrated by parts, is

    ``C_mq = −(4 k/(A_ref d²)) [A(l) (l − x_m)² − V (x_V − x_m)]``

    with ``A(l)`` the base area, ``V`` the volume and ``x_V`` the centroid of the volume of the
    lifting profile of :func:`effective_body_areas` (for ``method="datcom"`` no boat-tail lift aft
    of the end of potential flow), and ``k`` the apparent-mass factor of the static slope (1 for
    ``"barrowman"``). It is independent of Mach number, like the static slope. A body that closes
    to a point has no potential damping about its centroid of volume; a flat base far aft of the
    CG damps most. The viscous crossflow (:func:`body_normal_force`) is second order in the
    crossflow and adds nothing at α → 0.

    Parameters
    ----------
    geometry : RocketGeometry
        The rocket.
    moment_reference : float, optional
        Station of the pitch axis (the CG), m from the nose tip. Default: ``x_V``, where the
        volume term vanishes and ``C_mq`` is nearly stationary in the axis (its derivative there is
        ``(4k/(A_ref d²)) (2 A(l) (l − x_V) − V)``): within 3 % of the value about the dry or wet CG on
        the rockets of ``rockets/`` (Bella Lui's wet CG, 0.30 m aft of it: 5.5 %).
    method : {"datcom", "barrowman"}
        The body method of :func:`body_components`.
    n : int
        Number of integration intervals.

    Returns
    -------
    float
        ``C_mq`` on the reference area and the body diameter; negative when it damps.
    """
    length, d, a_ref = geometry.length, geometry.diameter, geometry.reference_area
    x = np.linspace(0.0, length, n + 1)
    area = effective_body_areas(geometry, x, method)
    dx = np.diff(x)
    mid_area = 0.5 * (area[1:] + area[:-1])
    volume = float(np.sum(mid_area * dx))
    moment = float(np.sum(0.5 * (area[1:] * x[1:] + area[:-1] * x[:-1]) * dx))
    k = apparent_mass_factor(length / d) if method == "datcom" else 1.0
    xm = moment / volume if moment_reference is None else float(moment_reference)
    return -4.0 * k / (a_ref * d * d) * (float(area[-1]) * (length - xm) ** 2 - (moment - volume * xm))


# ------------------------------------------------------------------------ fins
def fin_span_ratio(finset: FinSet) -> float:
    """τ = r/(s + r): body radius over the semi-span measured from the axis."""
    return finset.body_radius / (finset.span + finset.body_radius)


#: Fin–body interference models of :func:`interference_factor` (``aero.fin_body_interference``).
FIN_BODY_INTERFERENCE = ("slender_body", "barrowman")


def interference_factor(finset: FinSet, model: str = "slender_body") -> float:
    """Fin–body interference factor of a fin panel.

    * ``"slender_body"``: ``K = K_W(B) + K_B(W) ≈ (1 + τ)²``, the slender-body
      value of NACA Report 1307 (Pitts, Nielsen, Kaattari). It counts the fin
      lift increased by the body and the lift the fins carry onto the body, so
      the fin tables include the carry-over. Digital DATCOM agrees with it.
    * ``"barrowman"``: ``K = 1 + τ``, Barrowman's factor (Barrowman 1967; Niskanen
      eq. (3.46)), used by OpenRocket and RocketPy. It has no carry-over onto
      the body, so the fins lift less and the CP lies further forward.

    τ is :func:`fin_span_ratio`.
    """
    tau = fin_span_ratio(finset)
    if model == "slender_body":
        return (1.0 + tau) ** 2
    if model == "barrowman":
        return 1.0 + tau
    raise ValueError(f"unknown fin-body interference model {model!r}; expected one of {', '.join(FIN_BODY_INTERFERENCE)}")


def fin_count_factor(count: int) -> float:
    """Fin–fin interference of sets with more than four fins (MIL-HDBK-762 via Niskanen sec. 3.2.2)."""
    table = {5: 0.948, 6: 0.913, 7: 0.854, 8: 0.810}
    if count <= 4:
        return 1.0
    return table.get(count, 0.75)


def fin_aspect_ratio(finset: FinSet) -> float:
    """Aspect ratio of two panels joined at the root, ``2 s²/A_fin``."""
    return 2.0 * finset.span**2 / finset.area


def _diederich(finset: FinSet, mach):
    """Per-fin-area subsonic slope, DATCOM 4.1.3.2 (Diederich) with κ = 1."""
    A = fin_aspect_ratio(finset)
    b2 = np.maximum(1.0 - np.asarray(mach, dtype=float) ** 2, 0.0)
    tan_c = math.tan(finset.mid_chord_sweep)
    return 2.0 * math.pi * A / (2.0 + np.sqrt(4.0 + A**2 * (b2 + tan_c**2)))


def _ackeret(finset: FinSet, mach):
    """Per-fin-area supersonic slope: ``(4/β)(1 − 1/(2βA))``; for βA < 1 a cubic
    from Jones' slender-wing ``πA/2`` (βA = 0) to the maximum ``2A`` (βA = 1)."""
    A = fin_aspect_ratio(finset)
    beta = np.sqrt(np.maximum(np.asarray(mach, dtype=float) ** 2 - 1.0, 0.0))
    ba = beta * A
    lin = 4.0 / np.maximum(beta, 1e-12) * (1.0 - 1.0 / (2.0 * np.maximum(ba, 1e-12)))
    t = np.clip(ba, 0.0, 1.0)
    # quadratic with value πA/2 at 0, value 2A and zero slope at 1
    c0 = 0.5 * math.pi * A
    c1 = 2.0 * A
    slender = c0 + (c1 - c0) * (2.0 * t - t * t)
    return np.where(ba >= 1.0, lin, slender)


def _hermite(x, x0, x1, y0, y1, d0, d1):
    h = x1 - x0
    t = (x - x0) / h
    h00 = 2 * t**3 - 3 * t**2 + 1
    h10 = t**3 - 2 * t**2 + t
    h01 = -2 * t**3 + 3 * t**2
    h11 = t**3 - t**2
    return h00 * y0 + h10 * h * d0 + h01 * y1 + h11 * h * d1


def _blend(f_sub, f_sup, mach, band=TRANSONIC_BAND):
    """Evaluate ``f_sub`` below the band, ``f_sup`` above, a C¹ Hermite cubic inside."""
    M = np.asarray(mach, dtype=float)
    m0, m1 = band
    eps = 1e-4
    y0, y1 = float(f_sub(m0)), float(f_sup(m1))
    d0 = float((f_sub(m0) - f_sub(m0 - eps)) / eps)
    d1 = float((f_sup(m1 + eps) - f_sup(m1)) / eps)
    mid = _hermite(np.clip(M, m0, m1), m0, m1, y0, y1, d0, d1)
    return np.where(M <= m0, f_sub(np.minimum(M, m0)), np.where(M >= m1, f_sup(np.maximum(M, m1)), mid))


def fin_normal_force_slope(finset: FinSet, mach, reference_area: float, *, interference: bool = True,
                           interference_model: str = "slender_body"):
    """Normal-force slope of ONE fin panel, per rad, on the rocket reference area.

    * Subsonic (M ≤ 0.9): Diederich's semi-empirical lift-curve slope of the
      two-panel wing (DATCOM 4.1.3.2, the formula of Barrowman and Niskanen eq. (3.33))
      ``2πA/(2 + √(4 + A²(β² + tan² Λ_c/2)))`` with Prandtl–Glauert β = √(1 − M²).
    * Supersonic (M ≥ 1.5): Ackeret's ``4/β`` with the tip-loss factor
      ``1 − 1/(2βA)``, β = √(M² − 1); below βA = 1 (where that factor stops
      being meaningful) a quadratic joins it to Jones' slender-wing value πA/2.
    * In between (:data:`TRANSONIC_BAND`): a cubic Hermite polynomial matching
      the value and slope of both methods at the band edges.

    Both are per panel area; the result is scaled by ``A_fin/A_ref``, times the
    fin–body interference :func:`interference_factor` and the fin-count factor
    :func:`fin_count_factor` if ``interference`` is set.

    Parameters
    ----------
    finset : FinSet
        The fin set.
    mach : float or array_like
        Mach number.
    reference_area : float
        Rocket reference area, m².
    interference : bool
        Include the fin–body and fin–fin interference factors.
    interference_model : {"slender_body", "barrowman"}
        The fin–body factor of :func:`interference_factor`.
    """
    cna = _blend(lambda m: _diederich(finset, m), lambda m: _ackeret(finset, m), mach)
    cna = cna * finset.area / reference_area
    if interference:
        cna = cna * interference_factor(finset, interference_model) * fin_count_factor(finset.count)
    return cna


def _fleeman_fraction(finset: FinSet, mach):
    A = fin_aspect_ratio(finset)
    beta = np.sqrt(np.maximum(np.asarray(mach, dtype=float) ** 2 - 1.0, 0.0))
    ba = beta * A
    with np.errstate(divide="ignore", invalid="ignore"):
        f = (ba - 0.67) / (2.0 * ba - 1.0)
    f = np.where(ba > 1.0, f, 0.25 + 0.08 * np.clip(ba, 0.0, 1.0))
    return np.clip(f, 0.25, 0.5)


def fin_cp_fraction(finset: FinSet, mach):
    """Chordwise CP of a fin as a fraction of its mean aerodynamic chord.

    * Subsonic (M ≤ 0.9): the quarter chord (Barrowman).
    * Supersonic (M ≥ 1.5): Fleeman's linear-theory fit
      ``(βA − 0.67)/(2βA − 1)`` (Fleeman, *Tactical Missile Design*, p. 33; as
      given by Niskanen eq. (3.31)), clamped to 0.25…0.5 (it tends to the
      Ackeret mid-chord at high βA; below βA = 1 it is replaced by a linear
      rise from 0.25 to 0.33).
    * In between: the same cubic Hermite join as the normal force.
    """
    return _blend(lambda m: 0.25 * np.ones_like(np.asarray(m, dtype=float)), lambda m: _fleeman_fraction(finset, m), mach)


def fin_cp(finset: FinSet, mach):
    """Station of a fin panel's CP, m from the nose tip: MAC leading edge + fraction × MAC.

    At subsonic speed this is Barrowman's
    ``X_f = X_LE + m (c_r + 2c_t)/(3(c_r + c_t)) + (c_r + c_t − c_r c_t/(c_r + c_t))/6``.
    """
    return finset.mac_leading_edge + fin_cp_fraction(finset, mach) * finset.mac


def fin_rcp(finset: FinSet) -> float:
    """Radial position of a fin panel's CP: body radius + spanwise MAC position, m."""
    return finset.body_radius + finset.mac_span_position


# ------------------------------------------------------------------------ tables
def estimate_tables(
    geometry: RocketGeometry,
    mach: np.ndarray | None = None,
    alpha: np.ndarray | None = None,
    *,
    altitude: float = 0.0,
    reference_length: float | None = None,
    fin_profile: str | None = None,
    exhaust_radius: float | None = None,
    fin_body_interference: str = "slender_body",
) -> AeroTables:
    """Estimate the aerodynamic tables of a rocket from its geometry.

    Parameters
    ----------
    geometry : RocketGeometry
        Outer mould line.
    mach : ndarray, optional
        Ascending Mach grid; default :func:`default_mach_grid`.
    alpha : ndarray, optional
        Ascending angle-of-attack grid from 0, rad; default
        :func:`default_alpha_grid`. Keep ``alpha[1]`` small: the slope queries
        of :class:`AeroTables` use it.
    altitude : float
        Altitude of the Reynolds number and speed of sound for the drag, m.
    reference_length : float, optional
        Reference length; the body diameter by default. The reference area is
        always π r².
    fin_profile : {"square", "rounded", "airfoil"}, optional
        Fin cross-section for the fin pressure drag; by default
        ``geometry.extra["fin_profile"]`` if present, else ``"rounded"``.
    exhaust_radius : float, optional
        Base radius the exhaust fills when the motor burns (power-on base drag);
        see :func:`gncsim.aero.drag_buildup.drag_breakdown`.
    fin_body_interference : {"slender_body", "barrowman"}
        The method family. ``"slender_body"``: the fin–body factor (1 + τ)² and
        DATCOM's body (:func:`body_components` with ``method="datcom"``), the
        pair Digital DATCOM agrees with. ``"barrowman"``: Barrowman's method
        throughout, as OpenRocket and RocketPy: the factor 1 + τ and the
        Barrowman body with the whole boat-tail lift (:func:`interference_factor`).

    Returns
    -------
    AeroTables
        ``body_cn``/``body_xcp`` from :func:`body_normal_force`; ``fin_cn`` of
        one panel ``CNα,panel(M) sin α`` (no stall model) with
        :func:`fin_normal_force_slope`; ``fin_xcp`` from :func:`fin_cp`; ``body_cmq`` from
        :func:`body_pitch_damping` about the centroid of the body's volume (a station of the
        geometry alone, so a dispersed CG leaves the tables shared; the flight applies it about
        the CG, and near the centroid it hardly depends on the axis);
        ``ca_power_off/on`` the zero-lift build-up times
        :func:`~gncsim.aero.drag_buildup.axial_alpha_factor`. ``source`` is
        ``"estimator"``; ``notes`` holds the component build-up.
    """
    if fin_body_interference not in FIN_BODY_INTERFERENCE:
        raise ValueError(f"unknown fin-body interference model {fin_body_interference!r}; "
                         f"expected one of {', '.join(FIN_BODY_INTERFERENCE)}")
    M = default_mach_grid() if mach is None else np.asarray(mach, dtype=float)
    a = default_alpha_grid() if alpha is None else np.asarray(alpha, dtype=float)
    a_ref = geometry.reference_area
    body_method = "datcom" if fin_body_interference == "slender_body" else "barrowman"
    body_cn, body_xcp = body_normal_force(geometry, M, a, body_method)

    n_sets = len(geometry.fin_sets)
    fin_cn = np.zeros((n_sets, len(M), len(a)))
    fin_xcp = np.zeros((n_sets, len(M)))
    fin_r = np.zeros(n_sets)
    fin_slopes = []
    for k, fs in enumerate(geometry.fin_sets):
        slope = np.asarray(fin_normal_force_slope(fs, M, a_ref, interference_model=fin_body_interference), dtype=float)
        fin_slopes.append(slope)
        fin_cn[k] = slope[:, None] * np.sin(a)[None, :]
        fin_xcp[k] = fin_cp(fs, M)
        fin_r[k] = fin_rcp(fs)

    if fin_profile is None:
        fin_profile = str((geometry.extra or {}).get("fin_profile", "rounded"))
    drag = drag_breakdown(geometry, M, altitude=altitude, fin_profile=fin_profile, exhaust_radius=exhaust_radius)
    factor = axial_alpha_factor(a)[None, :]
    ca_off = drag["ca0_power_off"][:, None] * factor
    ca_on = drag["ca0_power_on"][:, None] * factor

    cna_body, xcp_body = body_normal_force_slope(geometry, body_method)
    notes = {
        "method": "Barrowman/Jorgensen body, Diederich/Ackeret fins with K="
                  + ("(1+tau)^2" if fin_body_interference == "slender_body" else "1+tau") + ", OpenRocket-class drag build-up",
        "fin_body_interference": fin_body_interference,
        "transonic_band": TRANSONIC_BAND,
        "body_method": body_method,
        "body_components": body_components(geometry, body_method),
        "body_cn_alpha": cna_body,
        "body_xcp": xcp_body,
        "fin_interference": [interference_factor(fs, fin_body_interference) for fs in geometry.fin_sets],
        "fin_panel_cn_alpha": fin_slopes,
        "fin_profile": fin_profile,
        "altitude": altitude,
        "drag": drag,
    }
    return AeroTables(
        mach=M,
        alpha=a,
        body_cn=body_cn,
        body_xcp=body_xcp,
        fin_cn=fin_cn,
        fin_xcp=fin_xcp,
        fin_rcp=fin_r,
        ca_power_off=ca_off,
        ca_power_on=ca_on,
        reference_area=a_ref,
        reference_length=geometry.diameter if reference_length is None else float(reference_length),
        fin_counts=tuple(fs.count for fs in geometry.fin_sets),
        body_cmq=np.full(len(M), body_pitch_damping(geometry, None, body_method)),
        source="estimator",
        notes=notes,
    )
