"""The roll axis at a breakpoint: the fin panels' roll moment linearised, and an LQR gain on (roll angle, roll rate).

The planar design model (:mod:`gncsim.design.model`) has no roll. At a
breakpoint's reference (planar state X, yaw command u_yaw) the roll model is
the compiled plant's roll equation, eq. (5) about body x with diagonal inertia,

    ṗ = (M_x + (I_yy − I_zz) q r) / I_xx,    φ̇ = p,

with M_x the sum of the fin panels' moments (section IV.B; the plant's body
carries no roll moment): every panel at its roll position θ_i with its cant
and its deflection δ_i (the mixer's roll column times the roll command plus
its yaw column times the reference's yaw command), its local velocity at its
centre of pressure including ω × r with the roll rate p, its local Mach
number, and the same tables (fin CN, CP station and radius, atmosphere) and
scale factors (k_CN, k_CM) as the plant. I_xx, I_yy, I_zz come from the mass
model at the reference mass (eq. (17), eq. (18)). A body rolled by φ from the
plane sees the in-plane velocity and rate as v_B = (u, v cos φ, −v sin φ) and
ω_B = (p, r sin φ, r cos φ).

Linearised by casadi's automatic differentiation about φ = p = δ_roll = 0,

    d/dt (φ, p) = A (φ, p) + B δ_roll + (0, c),
    A = [[0, 1], [∂ṗ/∂φ, ∂ṗ/∂p]],  B = [[0], [∂ṗ/∂δ_roll]],

c is the roll acceleration of the canted panels at the reference, and the trim
δ_trim = −c / B[1] cancels it (the schedule's roll ``u_ref``). In coefficient
form the roll authority and damping are C_lδ = (∂M_x/∂δ) / (q̄ S d) and
C_lp = (∂M_x/∂p) / (q̄ S d · d / 2V). φ̇ = p is the small-angle kinematics of
the controller's ``roll_angle`` signal (:mod:`gncsim.gnc.controllers.signals`).

:func:`plant_roll_jacobians` differentiates the compiled plant's ṗ
(:func:`gncsim.dynamics.motion.derivatives`) by central differences at the
same rolled states, for the check.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..dynamics import layout as L

__all__ = ["RollModel", "RollLinear", "roll_gain", "plant_roll_derivative", "plant_roll_jacobians"]


@dataclass(frozen=True)
class RollLinear:
    """The roll axis about a breakpoint's reference: d/dt (φ, p) = A (φ, p) + B δ_roll + (0, c).

    Attributes
    ----------
    A, B : ndarray
        2×2 and 2×1.
    disturbance : float
        c, the roll acceleration at φ = p = δ_roll = 0 (the canted panels'), rad/s².
    trim : float
        δ_trim = −c / B[1], the roll command that cancels it, rad (nan without roll authority).
    ixx : float
        Roll inertia at the reference mass, kg·m².
    cl_delta, cl_p : float
        C_lδ per rad of roll command and C_lp, the roll authority and damping coefficients.
    qbar, mach : float
        Dynamic pressure (Pa) and Mach number of the reference.
    """

    A: np.ndarray
    B: np.ndarray
    disturbance: float
    trim: float
    ixx: float
    cl_delta: float
    cl_p: float
    qbar: float
    mach: float

    # the names :func:`gncsim.design.synthesis.sampled_radius` reads: the whole (φ, p) model is measured
    @property
    def A_att(self):
        """A, 2×2."""
        return self.A

    @property
    def B_att(self):
        """B, 2×1."""
        return self.B

    @property
    def C_att(self):
        """C = I: the controller measures roll_angle and roll_rate."""
        return np.eye(2)


class RollModel:
    """ṗ of a :class:`~gncsim.design.model.PlanarModel`'s plant as a casadi function, and its linearisation.

    Parameters
    ----------
    model : PlanarModel
        Its parameter row, fin tables, atmosphere and mixer columns are the roll model's numbers.
    """

    def __init__(self, model):
        import casadi as ca

        self.model = model
        X = ca.MX.sym("X", 7)
        phi, p, d_roll, u_yaw = (ca.MX.sym(n) for n in ("phi", "p", "d_roll", "u_yaw"))
        pdot, qbar, mach = self._pdot(ca, X, phi, p, d_roll, u_yaw)
        z = ca.vertcat(phi, p, d_roll)
        self._f = ca.Function("roll_pdot", [X, phi, p, d_roll, u_yaw], [pdot, qbar, mach])
        self._jac = ca.Function("roll_jacobian", [X, phi, p, d_roll, u_yaw], [ca.jacobian(pdot, z), pdot])

    def _pdot(self, ca, X, phi, p, d_roll, u_yaw):
        m_ = self.model
        prm, tab = m_.prm, m_.tables
        h, u, v, r, m = X[1], X[2], X[3], X[5], X[6]
        rho, a_snd = tab["air"](h)
        span = prm[L.P_M_WET] - prm[L.P_M_DRY]
        frac = ca.fmin(ca.fmax((m - prm[L.P_M_DRY]) / span, 0.0), 1.0) if span > 0 else 0.0
        xcg = prm[L.P_XCG_DRY] + frac * (prm[L.P_XCG_WET] - prm[L.P_XCG_DRY])
        inertia = [prm[dry] + frac * (prm[wet] - prm[dry])
                   for dry, wet in ((L.P_IXX_DRY, L.P_IXX_WET), (L.P_IYY_DRY, L.P_IYY_WET), (L.P_IZZ_DRY, L.P_IZZ_WET))]
        cphi, sphi = ca.cos(phi), ca.sin(phi)
        vb, wb = v * cphi, -v * sphi                     # the in-plane velocity and rate seen by the rolled body
        qb, rb = r * sphi, r * cphi
        vair = ca.sqrt(u * u + v * v + 1e-12)
        mach = vair / a_snd
        sref = prm[L.P_REF_AREA]
        delta = m_.mixer_roll * d_roll + m_.mixer_yaw * u_yaw
        mx = 0.0
        for j in range(tab["fin_theta"].size):
            s = int(tab["fin_set"][j])
            ct, st = math.cos(tab["fin_theta"][j]), math.sin(tab["fin_theta"][j])
            rcp = tab["fin_rcp"][s]
            ry, rz = rcp * ct, rcp * st
            xf = xcg - tab["fin_xcp"][s](mach)
            lu = u + qb * rz - rb * ry
            lv = vb + rb * xf - p * rz
            lw = wb + p * ry - qb * xf
            wn = -st * lv + ct * lw
            lspeed = ca.sqrt(lu * lu + lv * lv + lw * lw + 1e-12)
            alf = ca.atan2(wn, ca.fabs(lu)) - (tab["fin_cant"][j] + delta[j])
            fmag = -0.5 * rho * lspeed * lspeed * sref * tab["fin_cn"][s](lspeed / a_snd, alf) * prm[L.P_K_CN]
            mx = mx + ry * (ct * fmag) - rz * (-st * fmag)
        mx = mx * prm[L.P_K_CM]
        pdot = (mx + (inertia[1] - inertia[2]) * qb * rb) / inertia[0]
        return pdot, 0.5 * rho * vair * vair, mach

    def ixx(self, mass: float) -> float:
        """Roll inertia at ``mass``, kg·m² (the plant's mass model)."""
        prm = self.model.prm
        span = prm[L.P_M_WET] - prm[L.P_M_DRY]
        f = min(max((mass - prm[L.P_M_DRY]) / span, 0.0), 1.0) if span > 0 else 0.0
        return float(prm[L.P_IXX_DRY] + f * (prm[L.P_IXX_WET] - prm[L.P_IXX_DRY]))

    def pdot(self, x, phi: float, p: float, d_roll: float, u_yaw: float) -> float:
        """ṗ at a planar state ``x`` rolled by ``phi``, roll rate ``p``, roll and yaw commands, rad/s²."""
        return float(self._f(np.asarray(x, float), phi, p, d_roll, u_yaw)[0])

    def __call__(self, x, u_yaw: float) -> RollLinear:
        """The roll axis linearised about φ = p = δ_roll = 0 at the planar state ``x`` and yaw command ``u_yaw``."""
        x = np.asarray(x, float)
        jac, c = self._jac(x, 0.0, 0.0, 0.0, float(u_yaw))
        jac = np.asarray(jac, float).ravel()
        c = float(c)
        _, qbar, mach = self._f(x, 0.0, 0.0, 0.0, float(u_yaw))
        qbar, mach = float(qbar), float(mach)
        A = np.array([[0.0, 1.0], [jac[0], jac[1]]])
        B = np.array([[0.0], [jac[2]]])
        ixx = self.ixx(x[6])
        prm = self.model.prm
        qsd = qbar * prm[L.P_REF_AREA] * prm[L.P_REF_LENGTH]
        vair = math.hypot(x[2], x[3])
        trim = -c / jac[2] if jac[2] != 0.0 else math.nan
        cl_delta = jac[2] * ixx / qsd if qsd > 0 else math.nan
        cl_p = jac[1] * ixx / (qsd * prm[L.P_REF_LENGTH] / (2.0 * vair)) if qsd > 0 and vair > 0 else math.nan
        return RollLinear(A, B, c, trim, ixx, cl_delta, cl_p, qbar, mach)


def roll_gain(linear: RollLinear, Q, R):
    """LQR gain K = [k_φ, k_p] on (roll_angle, roll_rate) by ``control.lqr``, with its closed-loop poles and margins.

    Returns
    -------
    GainDesign
        K (1×2), the poles of A − B K and the margins of the loop broken at the roll command.

    Raises
    ------
    ValueError
        If the tabs have no roll authority at this reference (B = 0: the roll angle cannot be stabilised).
    """
    from .synthesis import GainDesign, _margins, lqr_gain

    if not abs(float(linear.B[1, 0])) > 0.0:
        raise ValueError("the fin servos have no roll authority (their mixer's roll column moves no panel that "
                         "rolls the rocket); give fixed roll gains (design.gains.roll: [kp, kd])")
    K = lqr_gain(linear.A, linear.B, Q, R)
    poles = np.linalg.eigvals(linear.A - linear.B @ K)
    gm, pm = _margins(linear.A, linear.B, np.eye(2), K)
    return GainDesign(K, poles, gm, pm)


def plant_roll_derivative(plant, model, x, phi, p, d_roll, u_yaw, t, powered, flight: int = 0) -> float:
    """ṗ of the compiled plant at the planar state ``x`` rolled by ``phi`` about body x, with roll rate ``p``."""
    from ..dynamics import kernel as K
    from ..dynamics.frames import dcm_bi
    from ..dynamics.motion import N_DIAG, derivatives
    from .model import embed_state

    prm = plant.params[flight]
    x14 = embed_state(x, prm, model.heading)
    c_pi = np.zeros((3, 3))
    dcm_bi(x14[6:10], c_pi)
    cp, sp = math.cos(phi), math.sin(phi)
    roll = np.array([[1.0, 0.0, 0.0], [0.0, cp, sp], [0.0, -sp, cp]])
    x14[6:10] = K.quat_from_dcm_bi(roll @ c_pi)
    x14[3:6] = roll @ x14[3:6]
    x14[10:13] = roll @ x14[10:13]
    x14[10] = p
    delta = model.mixer_roll * float(d_roll) + model.mixer_yaw * float(u_yaw)
    dx = np.zeros(14)
    derivatives(float(t), x14, L.POWERED if powered else L.COAST, np.zeros(K.N_AUX), prm,
                plant.flight_tables(flight), delta, np.zeros(6), dx, np.zeros(N_DIAG))
    return float(dx[10])


def plant_roll_jacobians(plant, model, x, u_yaw, t, powered, step: float = 1e-5) -> tuple[np.ndarray, np.ndarray, float]:
    """A and B of the compiled plant's roll axis by central differences (steps ``step`` in φ, p (×10) and δ_roll),
    and its ṗ at φ = p = δ_roll = 0."""
    def f(phi, p, d):
        return plant_roll_derivative(plant, model, x, phi, p, d, u_yaw, t, powered)

    dphi = (f(step, 0.0, 0.0) - f(-step, 0.0, 0.0)) / (2 * step)
    hp = 10 * step
    dp = (f(0.0, hp, 0.0) - f(0.0, -hp, 0.0)) / (2 * hp)
    dd = (f(0.0, 0.0, step) - f(0.0, 0.0, -step)) / (2 * step)
    return np.array([[0.0, 1.0], [dphi, dp]]), np.array([[0.0], [dd]]), f(0.0, 0.0, 0.0)
