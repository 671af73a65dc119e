"""Zero-lift axial force (drag) build-up of a finned rocket.

The method is the component build-up of the OpenRocket technical
documentation (Niskanen, ch. 3.4), which itself follows Barrowman's thesis,
Hoerner's *Fluid-Dynamic Drag* and Fleeman's *Tactical Missile Design*:
turbulent skin friction with compressibility and roughness corrections,
body and fin pressure drag, base drag and nose wave drag. Every coefficient
returned here uses the rocket reference area π r² unless the docstring says
otherwise. Mach numbers may be scalars or arrays.
"""

from __future__ import annotations

import math

import numpy as np

from gncsim.environment.atmosphere import isa
from gncsim.vehicle.geometry import Nose, RocketGeometry

__all__ = [
    "FIN_PROFILES",
    "air_properties",
    "reynolds_number",
    "skin_friction_coefficient",
    "stagnation_drag_coefficient",
    "base_drag_coefficient",
    "fin_leading_edge_drag_coefficient",
    "airfoil_wave_drag_coefficient",
    "nose_pressure_drag_coefficient",
    "boattail_pressure_factor",
    "axial_alpha_factor",
    "body_wetted_area",
    "drag_breakdown",
]

#: Fin cross-sections understood by the fin pressure-drag model.
FIN_PROFILES = ("square", "rounded", "airfoil")

def air_properties(altitude: float) -> dict:
    """Standard-atmosphere air properties for the Reynolds number.

    Temperature, pressure, density and speed of sound come from
    :func:`gncsim.environment.atmosphere.isa`; the dynamic viscosity from
    Sutherland's law ``μ = 1.458e-6 T^1.5/(T + 110.4)`` (U.S. Standard
    Atmosphere 1976).

    Parameters
    ----------
    altitude : float
        Geometric altitude, m.

    Returns
    -------
    dict
        ``temperature`` (K), ``pressure`` (Pa), ``density`` (kg/m³),
        ``speed_of_sound`` (m/s), ``viscosity`` (Pa s) and
        ``kinematic_viscosity`` (m²/s).
    """
    st = isa(float(altitude))
    T = float(st.temperature)
    rho = float(st.density)
    mu = 1.458e-6 * T**1.5 / (T + 110.4)
    return {
        "temperature": T,
        "pressure": float(st.pressure),
        "density": rho,
        "speed_of_sound": float(st.speed_of_sound),
        "viscosity": mu,
        "kinematic_viscosity": mu / rho,
    }


def reynolds_number(mach, length: float, altitude: float = 0.0):
    """Reynolds number ``V L / ν`` at Mach ``mach`` in the ISA at ``altitude``.

    Parameters
    ----------
    mach : float or array_like
        Mach number.
    length : float
        Characteristic length (the rocket length), m.
    altitude : float
        Geometric altitude, m.
    """
    atm = air_properties(altitude)
    return np.asarray(mach, dtype=float) * atm["speed_of_sound"] * length / atm["kinematic_viscosity"]


def skin_friction_coefficient(reynolds, mach, roughness: float, length: float):
    """Turbulent skin-friction coefficient with roughness limit and compressibility.

    Niskanen (OpenRocket technical documentation, sec. 3.4.2): fully turbulent
    ``Cf = 1/(1.50 ln R − 5.6)²`` (``1.48e-2`` below R = 10⁴); above the
    roughness-critical Reynolds number ``51 (ε/L)^-1.039`` the roughness-limited
    value ``0.032 (ε/L)^0.2``. Compressibility: ``×(1 − 0.1 M²)`` subsonic for
    both; supersonic ``/(1 + 0.15 M²)^0.58`` (turbulent) and ``/(1 + 0.18 M²)``
    (roughness-limited). The roughness-limited value is never allowed below the
    smooth turbulent one.

    Parameters
    ----------
    reynolds : float or array_like
        Reynolds number based on ``length``.
    mach : float or array_like
        Mach number.
    roughness : float
        Equivalent sand roughness height, m.
    length : float
        Reference length of the Reynolds number, m.

    Returns
    -------
    ndarray
        Skin-friction coefficient based on the wetted area.
    """
    R = np.maximum(np.asarray(reynolds, dtype=float), 1.0)
    M = np.asarray(mach, dtype=float)
    with np.errstate(divide="ignore"):
        cf_turb = np.where(R < 1.0e4, 1.48e-2, 1.0 / (1.50 * np.log(np.maximum(R, 1.0e4)) - 5.6) ** 2)
    sub = M < 1.0
    cf_turb_c = np.where(sub, cf_turb * (1.0 - 0.1 * M**2), cf_turb / (1.0 + 0.15 * M**2) ** 0.58)
    if roughness <= 0.0:
        return cf_turb_c
    ratio = roughness / length
    r_crit = 51.0 * ratio**-1.039
    cf_rough = 0.032 * ratio**0.2
    cf_rough_c = np.where(sub, cf_rough * (1.0 - 0.1 * M**2), cf_rough / (1.0 + 0.18 * M**2))
    return np.where(R > r_crit, np.maximum(cf_rough_c, cf_turb_c), cf_turb_c)


def stagnation_drag_coefficient(mach):
    """Drag of a blunt cylinder face, per frontal area: ``0.85 q_stag / q``.

    Niskanen (OpenRocket technical documentation, app. B) with
    ``q_stag/q = 1 + M²/4 + M⁴/40`` subsonic and
    ``1.84 − 0.76/M² + 0.166/M⁴ + 0.035/M⁶`` supersonic.
    """
    M = np.asarray(mach, dtype=float)
    Ms = np.maximum(M, 1.0)
    ratio = np.where(M < 1.0, 1.0 + M**2 / 4.0 + M**4 / 40.0, 1.84 - 0.76 / Ms**2 + 0.166 / Ms**4 + 0.035 / Ms**6)
    return 0.85 * ratio


def base_drag_coefficient(mach):
    """Base drag per base area: ``0.12 + 0.13 M²`` for M < 1, ``0.25/M`` above (Fleeman, via Niskanen eq. (3.94))."""
    M = np.asarray(mach, dtype=float)
    return np.where(M < 1.0, 0.12 + 0.13 * M**2, 0.25 / np.maximum(M, 1.0))


def fin_leading_edge_drag_coefficient(mach):
    """Pressure drag of a rounded leading edge normal to the flow, per its frontal area.

    Barrowman's empirical fit (thesis pp. 48–57, as given by Niskanen):
    ``(1 − M²)^-0.417 − 1`` (M < 0.9), ``1 − 1.785 (M − 0.9)`` (0.9–1),
    ``1.214 − 0.502/M² + 0.1095/M⁴`` (M > 1).
    """
    M = np.asarray(mach, dtype=float)
    Mc = np.minimum(M, 0.9)
    Ms = np.maximum(M, 1.0)
    return np.where(
        M < 0.9,
        (1.0 - Mc**2) ** -0.417 - 1.0,
        np.where(M < 1.0, 1.0 - 1.785 * (M - 0.9), 1.214 - 0.502 / Ms**2 + 0.1095 / Ms**4),
    )


def airfoil_wave_drag_coefficient(mach, thickness_ratio: float):
    """Wave drag of a thin symmetric airfoil fin, per (one-side) panel area.

    Ackeret's linear theory for a biconvex section, ``(16/3)(t/c)²/β``
    (β = √(M² − 1)), used instead of the blunt leading-edge model when the fins
    have an airfoil section. It is faded in from zero at M 0.9 with a
    smoothstep up to M 1.3 and, below M 1.3, uses β at M 1.3 (linear theory
    is singular at M = 1). Sweep is ignored (conservative).

    Parameters
    ----------
    mach : float or array_like
        Mach number.
    thickness_ratio : float
        Thickness over (mean aerodynamic) chord.
    """
    M = np.asarray(mach, dtype=float)
    beta = np.sqrt(np.maximum(M**2, 1.3**2) - 1.0)
    return (16.0 / 3.0) * thickness_ratio**2 / beta * _smoothstep((M - 0.9) / 0.4)


def _smoothstep(t):
    t = np.clip(t, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def _nose_joint_angle(nose: Nose) -> float:
    """Angle between the nose surface and the body axis at the shoulder, rad."""
    h = 1e-4 * nose.length
    slope = (nose.radius(nose.length) - nose.radius(nose.length - h)) / h
    return math.atan(max(slope, 0.0))


def nose_pressure_drag_coefficient(nose: Nose, mach):
    """Nose pressure and wave drag, per the nose base area.

    * Subsonic (M ≤ 0.8): ``0.8 sin² φ`` with φ the joint angle at the shoulder
      (Niskanen eq. (3.86)): zero for noses tangent to the body.
    * Supersonic (M ≥ 1): Fleeman's sharp-nose wave drag
      ``(1.59 + 1.83/M²) [atan(0.5/(l_N/d))]^1.69``. It is used for every nose
      shape, which overestimates the wave drag of Haack-series noses a little.
    * 0.8 < M < 1: a smoothstep blend between the two.

    Parameters
    ----------
    nose : Nose
        The nose cone.
    mach : float or array_like
        Mach number.
    """
    M = np.asarray(mach, dtype=float)
    phi = _nose_joint_angle(nose)
    cd_sub = 0.8 * math.sin(phi) ** 2
    fineness = nose.length / (2.0 * nose.base_radius)
    k = math.atan(0.5 / fineness) ** 1.69
    Ms = np.maximum(M, 1.0)
    cd_sup = np.maximum((1.59 + 1.83 / Ms**2) * k, cd_sub)
    w = _smoothstep((M - 0.8) / 0.2)
    return np.where(M >= 1.0, cd_sup, cd_sub + w * (cd_sup - cd_sub))


def boattail_pressure_factor(length: float, fore_radius: float, aft_radius: float) -> float:
    """Fraction of the base drag a boat tail carries as pressure drag (Niskanen sec. 3.4.3).

    With ``γ = l/(d₁ − d₂)``: 1 for γ < 1, ``(3 − γ)/2`` for 1 < γ < 3, 0 above.
    """
    dd = 2.0 * (fore_radius - aft_radius)
    if dd <= 0.0:
        return 0.0
    g = length / dd
    if g < 1.0:
        return 1.0
    if g > 3.0:
        return 0.0
    return 0.5 * (3.0 - g)


def axial_alpha_factor(alpha):
    """Scaling of the zero-lift axial coefficient with angle of attack.

    The shape described in the OpenRocket technical documentation (sec. 3.4.7):
    1 at α = 0, rising to 1.3 at 17°, falling to 0 at 90°, with zero slope at
    those three points. gncsim realises it with two cubic (smoothstep) arcs.

    Parameters
    ----------
    alpha : float or array_like
        Angle of attack, rad (its magnitude is used).
    """
    a = np.abs(np.asarray(alpha, dtype=float))
    a17 = math.radians(17.0)
    up = 1.0 + 0.3 * _smoothstep(a / a17)
    down = 1.3 * (1.0 - _smoothstep((a - a17) / (0.5 * math.pi - a17)))
    return np.where(a <= a17, up, down)


def _profile(geometry: RocketGeometry, n: int = 2000):
    """Stations and radii sampled along the whole body."""
    x = np.linspace(0.0, geometry.length, n + 1)
    r = geometry.radii_at(x)
    return x, r


def body_wetted_area(geometry: RocketGeometry, n: int = 2000) -> float:
    """Wetted area of the body of revolution (nose, tube, transitions), m²."""
    x, r = _profile(geometry, n)
    ds = np.hypot(np.diff(x), np.diff(r))
    return float(np.sum(math.pi * (r[1:] + r[:-1]) * ds))


def drag_breakdown(
    geometry: RocketGeometry,
    mach,
    *,
    altitude: float = 0.0,
    fin_profile: str = "rounded",
    exhaust_radius: float | None = None,
) -> dict:
    """Zero-lift axial-force coefficient and its components.

    Component build-up of the OpenRocket technical documentation (Niskanen,
    sec. 3.4). The Reynolds number uses the ISA at ``altitude``, the speed at
    each Mach number and the rocket length; the boundary layer is fully
    turbulent.

    Parameters
    ----------
    geometry : RocketGeometry
        The rocket.
    mach : array_like
        Mach numbers.
    altitude : float
        Altitude of the Reynolds number and speed of sound, m.
    fin_profile : {"square", "rounded", "airfoil"}
        Fin cross-section: square edges (stagnation drag on the leading edge,
        full base drag on the trailing edge), rounded edges (Barrowman's
        leading-edge drag, half base drag) or airfoil (no trailing-edge base
        drag; instead of the blunt leading edge, the thin-airfoil wave drag
        of :func:`airfoil_wave_drag_coefficient`).
    exhaust_radius : float, optional
        Radius of the base area the motor exhaust fills when burning, m. The
        power-on base drag is carried only by the base annulus outside it
        (Fleeman; Niskanen sec. 3.4.5). The geometry does not know the motor,
        so by default ``geometry.extra["exhaust_radius"]`` is used if present,
        else half the base radius.

    Returns
    -------
    dict of ndarray
        ``friction_body``, ``friction_fins``, ``nose_pressure``,
        ``boattail_pressure``, ``fin_leading_edge``, ``fin_trailing_edge``,
        ``base`` (power off), ``base_power_on``, ``ca0_power_off``,
        ``ca0_power_on``, plus ``cf`` (the skin-friction coefficient) and
        ``reynolds``. For airfoil fins ``fin_leading_edge`` holds their wave drag.
    """
    if fin_profile not in FIN_PROFILES:
        raise ValueError(f"unknown fin profile {fin_profile!r}; expected one of {FIN_PROFILES}")
    M = np.atleast_1d(np.asarray(mach, dtype=float))
    a_ref = geometry.reference_area
    length = geometry.length
    re = reynolds_number(M, length, altitude)
    cf = skin_friction_coefficient(re, M, geometry.surface_roughness, length)

    # Skin friction (Niskanen eq. (3.84)): body corrected for its fineness, fins for their thickness.
    fineness = length / geometry.diameter
    friction_body = cf * (1.0 + 1.0 / (2.0 * fineness)) * body_wetted_area(geometry) / a_ref
    friction_fins = np.zeros_like(M)
    fin_le = np.zeros_like(M)
    fin_te = np.zeros_like(M)
    cd_base = base_drag_coefficient(M)
    for fs in geometry.fin_sets:
        wet = 2.0 * fs.count * fs.area
        friction_fins = friction_fins + cf * (1.0 + 2.0 * fs.thickness / fs.mac) * wet / a_ref
        frontal = fs.count * fs.thickness * fs.span / a_ref
        cos2 = math.cos(fs.sweep_angle) ** 2
        if fin_profile == "square":
            le = stagnation_drag_coefficient(M)
            te = cd_base
        elif fin_profile == "rounded":
            le = fin_leading_edge_drag_coefficient(M)
            te = 0.5 * cd_base
        else:
            le = None
            te = np.zeros_like(M)
        if le is None:
            fin_le = fin_le + airfoil_wave_drag_coefficient(M, fs.thickness / fs.mac) * fs.count * fs.area / a_ref
        else:
            fin_le = fin_le + le * cos2 * frontal
        fin_te = fin_te + te * frontal

    nose = geometry.nose
    nose_p = nose_pressure_drag_coefficient(nose, M) * (math.pi * nose.base_radius**2) / a_ref

    boattail = np.zeros_like(M)
    for t in geometry.transitions:
        if t.aft_radius < t.fore_radius:
            area = math.pi * (t.fore_radius**2 - t.aft_radius**2)
            boattail = boattail + boattail_pressure_factor(t.length, t.fore_radius, t.aft_radius) * cd_base * area / a_ref

    r_base = geometry.aft_radius
    a_base = math.pi * r_base**2
    base = cd_base * a_base / a_ref
    if exhaust_radius is None:
        exhaust_radius = float(geometry.extra.get("exhaust_radius", 0.5 * r_base)) if geometry.extra is not None else 0.5 * r_base
    r_e = min(max(exhaust_radius, 0.0), r_base)
    base_on = cd_base * (a_base - math.pi * r_e**2) / a_ref

    common = friction_body + friction_fins + nose_p + boattail + fin_le + fin_te
    return {
        "reynolds": re,
        "cf": cf,
        "friction_body": friction_body,
        "friction_fins": friction_fins,
        "nose_pressure": nose_p,
        "boattail_pressure": boattail,
        "fin_leading_edge": fin_le,
        "fin_trailing_edge": fin_te,
        "base": base,
        "base_power_on": base_on,
        "ca0_power_off": common + base,
        "ca0_power_on": common + base_on,
    }
