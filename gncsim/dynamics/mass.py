"""The mass model in compiled form: eq. (1) for the mass flow, eq. (17) and eq. (18) for CG and inertia."""

from __future__ import annotations

from .jit import njit

from . import layout as L

__all__ = ["mass_properties", "mass_properties_tuple", "mass_flow", "cg_rate"]


@njit(cache=True, inline="always")
def _wet_fraction(m, prm):
    span = prm[L.P_M_WET] - prm[L.P_M_DRY]
    f = (m - prm[L.P_M_DRY]) / span if span > 0.0 else 0.0
    if f < 0.0:
        f = 0.0
    elif f > 1.0:
        f = 1.0
    return f


@njit(cache=True)
def mass_properties(m, prm, inertia):
    """CG station and inertia tensor at mass ``m``, eq. (17) and eq. (18).

    Fills ``inertia`` (3×3, body frame, about the CG) and returns x_cg (m from
    the nose tip). Both vary linearly with mass between their wet and dry values.
    """
    f = _wet_fraction(m, prm)
    xcg = prm[L.P_XCG_DRY] + f * (prm[L.P_XCG_WET] - prm[L.P_XCG_DRY])
    ixx = prm[L.P_IXX_DRY] + f * (prm[L.P_IXX_WET] - prm[L.P_IXX_DRY])
    iyy = prm[L.P_IYY_DRY] + f * (prm[L.P_IYY_WET] - prm[L.P_IYY_DRY])
    izz = prm[L.P_IZZ_DRY] + f * (prm[L.P_IZZ_WET] - prm[L.P_IZZ_DRY])
    ixy = prm[L.P_IXY_DRY] + f * (prm[L.P_IXY_WET] - prm[L.P_IXY_DRY])
    ixz = prm[L.P_IXZ_DRY] + f * (prm[L.P_IXZ_WET] - prm[L.P_IXZ_DRY])
    iyz = prm[L.P_IYZ_DRY] + f * (prm[L.P_IYZ_WET] - prm[L.P_IYZ_DRY])
    inertia[0, 0] = ixx
    inertia[1, 1] = iyy
    inertia[2, 2] = izz
    inertia[0, 1] = inertia[1, 0] = ixy
    inertia[0, 2] = inertia[2, 0] = ixz
    inertia[1, 2] = inertia[2, 1] = iyz
    return xcg


@njit(cache=True, inline="always")
def mass_properties_tuple(m, prm):
    """:func:`mass_properties` as numbers: ``(x_cg, Ixx, Iyy, Izz, Ixy, Ixz, Iyz)``, eq. (17) and eq. (18)."""
    f = _wet_fraction(m, prm)
    return (prm[L.P_XCG_DRY] + f * (prm[L.P_XCG_WET] - prm[L.P_XCG_DRY]),
            prm[L.P_IXX_DRY] + f * (prm[L.P_IXX_WET] - prm[L.P_IXX_DRY]),
            prm[L.P_IYY_DRY] + f * (prm[L.P_IYY_WET] - prm[L.P_IYY_DRY]),
            prm[L.P_IZZ_DRY] + f * (prm[L.P_IZZ_WET] - prm[L.P_IZZ_DRY]),
            prm[L.P_IXY_DRY] + f * (prm[L.P_IXY_WET] - prm[L.P_IXY_DRY]),
            prm[L.P_IXZ_DRY] + f * (prm[L.P_IXZ_WET] - prm[L.P_IXZ_DRY]),
            prm[L.P_IYZ_DRY] + f * (prm[L.P_IYZ_WET] - prm[L.P_IYZ_DRY]))


@njit(cache=True, inline="always")
def mass_flow(thrust, prm):
    """ṁ = −T (m_wet − m_dry) / I_total, eq. (1); zero without thrust or impulse."""
    if thrust > 0.0 and prm[L.P_IMPULSE] > 0.0:
        return -thrust * (prm[L.P_M_WET] - prm[L.P_M_DRY]) / prm[L.P_IMPULSE]
    return 0.0


@njit(cache=True)
def cg_rate(m, m_dot, prm):
    """d x_cg / dt = (x_cg,wet − x_cg,dry)/(m_wet − m_dry) · ṁ, the time derivative of eq. (17).

    Zero where eq. (17) is clamped (mass outside [m_dry, m_wet]) or the mass does not change.
    """
    span = prm[L.P_M_WET] - prm[L.P_M_DRY]
    if span <= 0.0 or m_dot == 0.0 or m < prm[L.P_M_DRY] or m > prm[L.P_M_WET]:
        return 0.0
    return (prm[L.P_XCG_WET] - prm[L.P_XCG_DRY]) / span * m_dot
