"""The design model: the compiled plant's physics in the vertical plane of the rail, as casadi functions.

The trajectory design and the linear models use the same physics as the
6-DOF plant (:func:`gncsim.dynamics.motion.derivatives`): the thrust curve
with its scale factors, the mass model of eq. (1), eq. (17) and eq. (18), the
atmosphere table, gravity g(z), the rocket's aerodynamic tables (body CA, CN,
CP and C_mq, and every fin panel's CN, CP and radius, per panel at its roll
position and with its local angle of attack) and the actuators' authority
(the fin servos' mixer, deflection and rate limits). It restricts them to the
plane that holds the rail and the vertical.

The state is ``X = (s, h, u, v, θ, r, m)``:

* s: distance travelled along the rail's heading from the launch point, m;
  h: height above sea level, m;
* u, v: body-frame velocity along body x and body y (body y lies in the
  plane: :func:`gncsim.flight.model.rail_attitude`), m/s;
* θ: tilt of body x from the vertical toward the heading, rad (the
  controller's ``yaw_angle`` signal, :mod:`gncsim.gnc.controllers.signals`);
* r: body rate about body z (``yaw_rate``), rad/s; m: mass, kg.

The control is the ``yaw`` command of the fin servos (rad of virtual
deflection), which the mixer turns into panel deflections as in flight.

Simplifications, each exact for the planar flight of a symmetric rocket or
small for this one:

* planar: no roll, no out-of-plane motion (p = q = w = 0); the panels' cant
  enters each panel's angle of attack, but the roll it drives and the
  out-of-plane forces of canted panels (which cancel for symmetric cant) are
  left out;
* no wind and no turbulence (the design is on the nominal still-air
  trajectory; wind is what the controller rejects);
* no Earth rotation; diagonal inertia (the plant's cross products are zero for
  the example rockets);
* the servos follow the command instantly (their lag, 10 ms for the fin-tab
  rocket, is left to the closed loop); deflection and rate limits are path
  constraints.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..dynamics import layout as L

__all__ = ["PlanarModel", "STATE_NAMES", "CONTROL_NAMES", "embed_state", "project_state"]

#: The design model's states, in order.
STATE_NAMES = ("s", "h", "u", "v", "theta", "r", "m")
#: Its control.
CONTROL_NAMES = ("yaw_command",)


def _mirror(grid: np.ndarray, values: np.ndarray, odd: bool) -> tuple[np.ndarray, np.ndarray]:
    """A table on α ≥ 0 (last axis) extended to negative α, odd (CN) or even (CA, CP)."""
    if grid[0] != 0.0:
        raise ValueError("the aerodynamic α grid must start at 0")
    neg = -values[..., :0:-1] if odd else values[..., :0:-1]
    return np.concatenate([-grid[:0:-1], grid]), np.concatenate([neg, values], axis=-1)


def _clamp(x, lo, hi):
    import casadi as ca

    return ca.fmin(ca.fmax(x, lo), hi)


@dataclass
class PlanarModel:
    """Planar rigid-body dynamics of one flight of a plant, in casadi (see the module docstring).

    Build it with :meth:`from_plant`. :attr:`f` is the casadi function
    ``f(X, U, t, powered) -> Ẋ`` (``powered`` is 1 before burnout and 0 after);
    :attr:`outputs` gives the specific force, the angle of attack, the dynamic
    pressure and the thrust.
    """

    prm: np.ndarray
    heading: np.ndarray           # unit vector of the rail's heading in ENU (horizontal)
    f: object = None
    outputs: object = None
    burn_time: float = 0.0
    ignition: float = 0.0
    mixer_yaw: np.ndarray = None  # δ per panel per unit yaw command
    mixer_roll: np.ndarray = None  # δ per panel per unit roll command
    max_deflection: float = math.inf
    rate_limit: float = math.inf
    motor_time: np.ndarray = None   # the thrust table's breakpoints in flight time, s (ignition + scaled time)
    motor_thrust: np.ndarray = None  # its thrust there, N (scaled)
    tables: dict = None             # the fin tables and the air (density, speed of sound) the roll model uses

    @classmethod
    def from_plant(cls, plant, actuator=None, flight: int = 0) -> "PlanarModel":
        """The planar model of flight ``flight`` of ``plant``; ``actuator`` is the fin-servo block (or None).

        Parameters
        ----------
        plant : Plant
            The compiled plant (its parameter row and tables are the model's numbers).
        actuator : FinServoActuator, optional
            Whose mixer, deflection limit and rate limit give the control authority.
        flight : int
            The flight of the batch.
        """
        import casadi as ca

        prm = np.asarray(plant.params[flight], dtype=float)
        tab = plant.flight_tables(flight)
        az = math.atan2(prm[L.P_RAIL_EX], prm[L.P_RAIL_EY])
        heading = np.array([math.sin(az), math.cos(az), 0.0])
        n_fins = plant.n_fins
        mixer_yaw = np.zeros(n_fins)
        mixer_roll = np.zeros(n_fins)
        max_defl, rate_lim = math.inf, math.inf
        if actuator is not None:
            mixer_yaw[np.asarray(actuator.panels)] = np.asarray(actuator.mixer)[:, 2]
            mixer_roll[np.asarray(actuator.panels)] = np.asarray(actuator.mixer)[:, 0]
            max_defl, rate_lim = actuator.servo.max_deflection, actuator.servo.rate_limit
        model = cls(prm, heading, burn_time=float(prm[L.P_BURN_TIME]), ignition=float(prm[L.P_T_IGNITION]),
                    mixer_yaw=mixer_yaw, mixer_roll=mixer_roll, max_deflection=float(max_defl), rate_limit=float(rate_lim))
        model._build(ca, tab)
        return model

    # ------------------------------------------------------------------ casadi expressions
    def _build(self, ca, tab) -> None:
        prm = self.prm
        aero = tab.aero
        mach_g = np.asarray(aero.mach, float)
        alpha_g = np.asarray(aero.alpha, float)
        m_lo, m_hi = float(mach_g[0]), float(mach_g[-1])
        a_mirror, _ = _mirror(alpha_g, alpha_g, odd=True)
        a_lo, a_hi = float(a_mirror[0]), float(a_mirror[-1])

        def table2(name, values, odd):
            ag, v = _mirror(alpha_g, np.asarray(values, float), odd)
            if mach_g.size == 1:
                f = ca.interpolant(name, "linear", [ag], v[0])
                return lambda mach, a: f(_clamp(a, a_lo, a_hi))
            f = ca.interpolant(name, "linear", [mach_g, ag], v.ravel(order="F"))
            return lambda mach, a: f(ca.vertcat(_clamp(mach, m_lo, m_hi), _clamp(a, a_lo, a_hi)))

        def table1(name, values):
            if mach_g.size == 1:
                return lambda mach: float(np.asarray(values, float)[0])
            f = ca.interpolant(name, "linear", [mach_g], np.asarray(values, float))
            return lambda mach: f(_clamp(mach, m_lo, m_hi))

        ca_on = table2("ca_on", aero.ca_on, odd=False)
        ca_off = table2("ca_off", aero.ca_off, odd=False)
        body_cn = table2("body_cn", aero.body_cn, odd=True)
        body_xcp = table2("body_xcp", aero.body_xcp, odd=False)
        body_cmq = table1("body_cmq", aero.body_cmq)
        n_sets = np.asarray(aero.fin_cn).shape[0]
        fin_cn = [table2(f"fin_cn{s}", aero.fin_cn[s], odd=True) for s in range(n_sets)]
        fin_xcp = [table1(f"fin_xcp{s}", aero.fin_xcp[s]) for s in range(n_sets)]
        fin_rcp = np.asarray(aero.fin_rcp, float)
        fin_set = np.asarray(tab.fins.fin_set)
        fin_theta = np.asarray(tab.fins.theta, float)
        fin_cant = np.asarray(tab.fins.cant, float)
        # what the roll model (gncsim.design.roll) builds on: the same tables, not copies
        self.tables = {"fin_cn": fin_cn, "fin_xcp": fin_xcp, "fin_rcp": fin_rcp, "fin_set": fin_set,
                       "fin_theta": fin_theta, "fin_cant": fin_cant}

        # atmosphere: density and speed of sound on the plant's uniform grid (clamped like the plant)
        z0, dz = float(tab.atmosphere.grid[0]), float(tab.atmosphere.grid[1])
        atm = np.asarray(tab.atmosphere.values, float)
        zg = z0 + dz * np.arange(atm.shape[0])
        rho_f = ca.interpolant("rho", "linear", [zg], atm[:, 2])
        snd_f = ca.interpolant("a", "linear", [zg], atm[:, 3])
        # thrust curve, scaled in magnitude and time (section VII)
        mt = np.asarray(tab.motor.time, float)
        mth = np.asarray(tab.motor.thrust, float)
        thrust_f = ca.interpolant("thrust", "linear", [mt], mth)
        self.motor_time = prm[L.P_T_IGNITION] + prm[L.P_TIME_SCALE] * mt
        self.motor_thrust = prm[L.P_THRUST_SCALE] * mth

        X = ca.MX.sym("X", 7)
        U = ca.MX.sym("U", 1)
        t = ca.MX.sym("t")
        powered = ca.MX.sym("powered")               # 1 in the powered phase, 0 in the coast (burnout ends it)
        h, u, v, th, r, m = X[1], X[2], X[3], X[4], X[5], X[6]
        zc = _clamp(h, float(zg[0]), float(zg[-1]))
        rho, a_snd = rho_f(zc), snd_f(zc)
        self.tables["air"] = lambda height: (rho_f(_clamp(height, float(zg[0]), float(zg[-1]))),
                                             snd_f(_clamp(height, float(zg[0]), float(zg[-1]))))
        g = prm[L.P_GRAVITY] * (1.0 - prm[L.P_GRAVITY_K1] * h + prm[L.P_GRAVITY_K2] * h * h)
        tau = t - prm[L.P_T_IGNITION]
        burning = ca.logic_and(tau >= 0.0, tau <= prm[L.P_BURN_TIME])
        thrust = powered * ca.if_else(burning, prm[L.P_THRUST_SCALE]
                            * thrust_f(_clamp(tau / prm[L.P_TIME_SCALE], float(mt[0]), float(mt[-1]))), 0.0)
        # mass model, eq. (17) and eq. (18): linear in mass between dry and wet, clamped
        span = prm[L.P_M_WET] - prm[L.P_M_DRY]
        frac = _clamp((m - prm[L.P_M_DRY]) / span, 0.0, 1.0) if span > 0 else 0.0
        xcg = prm[L.P_XCG_DRY] + frac * (prm[L.P_XCG_WET] - prm[L.P_XCG_DRY])
        izz = prm[L.P_IZZ_DRY] + frac * (prm[L.P_IZZ_WET] - prm[L.P_IZZ_DRY])

        sref, dref = prm[L.P_REF_AREA], prm[L.P_REF_LENGTH]
        vair = ca.sqrt(u * u + v * v + 1e-12)
        mach = vair / a_snd
        qbar = 0.5 * rho * vair * vair
        alpha = ca.atan2(v, u)                       # signed: positive v is positive α in this plane
        ca_tab = ca.if_else(thrust > 0.0, ca_on(mach, alpha), ca_off(mach, alpha))
        fax = -prm[L.P_K_CA] * qbar * sref * ca_tab
        fay = -qbar * sref * body_cn(mach, alpha) * prm[L.P_K_CN]
        maz = (xcg - body_xcp(mach, alpha)) * fay
        maz = maz + qbar * sref * dref * body_cmq(mach) * dref / (2.0 * vair) * r
        # fins: every panel at its roll position, its local velocity (v_air + ω × r) and its δ
        delta = self.mixer_yaw * U[0] if self.mixer_yaw is not None else np.zeros(fin_theta.size)
        for j in range(fin_theta.size):
            s = int(fin_set[j])
            ct, st = math.cos(fin_theta[j]), math.sin(fin_theta[j])
            ry = fin_rcp[s] * ct
            xf = xcg - fin_xcp[s](mach)
            lu = u - r * ry
            lv = v + r * xf
            wn = -st * lv
            lspeed = ca.sqrt(lu * lu + lv * lv + 1e-12)
            alf = ca.atan2(wn, ca.fabs(lu)) - (fin_cant[j] + delta[j])
            qf = 0.5 * rho * lspeed * lspeed
            fmag = -qf * sref * fin_cn[s](lspeed / a_snd, alf) * prm[L.P_K_CN]
            fyj = -st * fmag
            fay = fay + fyj
            maz = maz + xf * fyj
        maz = maz * prm[L.P_K_CM]
        # gravity in the body frame: body x = (sin θ) d + (cos θ) up, body y = (cos θ) d − (sin θ) up
        fx = fax + thrust - m * g * ca.cos(th)
        fy = fay + m * g * ca.sin(th)
        mdot = ca.if_else(ca.logic_and(thrust > 0.0, prm[L.P_IMPULSE] > 0.0),
                          -thrust * span / max(prm[L.P_IMPULSE], 1e-300), 0.0)      # eq. (1)
        xdot = ca.vertcat(
            u * ca.sin(th) + v * ca.cos(th),        # eq. (2), along the heading
            u * ca.cos(th) - v * ca.sin(th),        # eq. (2), up
            fx / m + r * v,                         # eq. (3) with ω = (0, 0, r)
            fy / m - r * u,
            r,                                      # eq. (4) in the plane
            maz / izz,                              # eq. (5) with diagonal inertia
            mdot)
        specific_force = ca.vertcat(fax + thrust, fay) / m
        self.f = ca.Function("f", [X, U, t, powered], [xdot], ["X", "U", "t", "powered"], ["Xdot"])
        self.outputs = ca.Function("outputs", [X, U, t, powered], [specific_force, alpha, qbar, thrust],
                                   ["X", "U", "t", "powered"], ["specific_force", "alpha", "qbar", "thrust"])

    # ------------------------------------------------------------------ numbers
    def derivative(self, x, u, t, powered: bool = True) -> np.ndarray:
        """Ẋ at one state, control and time, as numbers (``powered`` False after burnout)."""
        return np.asarray(self.f(np.asarray(x, float), np.atleast_1d(u), float(t), float(powered))).ravel()

    @property
    def prm_dry_mass(self) -> float:
        """Dry mass, kg."""
        return float(self.prm[L.P_M_DRY])

    @property
    def burnout(self) -> float:
        """Burnout time, s (ignition plus burn time)."""
        return self.ignition + self.burn_time

    def thrust_corners(self, start: float, end: float, min_fraction: float = 0.01) -> tuple[np.ndarray, np.ndarray]:
        """The thrust curve's corners strictly between ``start`` and ``end``: times and slope changes.

        A corner is a breakpoint of the (piecewise-linear) thrust table where the slope changes, in flight
        time; those whose slope change is below ``min_fraction`` of the largest in the window are left out.

        Returns
        -------
        times : ndarray
            Corner times, s, ascending.
        kinks : ndarray
            |change of dT/dt| there, N/s.
        """
        t = np.asarray(self.motor_time, float)
        thr = np.asarray(self.motor_thrust, float)
        if t.size < 3:
            return np.zeros(0), np.zeros(0)
        slope = np.diff(thr) / np.maximum(np.diff(t), 1e-300)
        kink = np.abs(np.diff(slope))
        tc = t[1:-1]
        inside = (tc > start) & (tc < end) & (tc < self.burnout)
        tc, kink = tc[inside], kink[inside]
        if kink.size == 0:
            return tc, kink
        keep = kink > min_fraction * kink.max()
        return tc[keep], kink[keep]


def embed_state(x, prm: np.ndarray, heading: np.ndarray) -> np.ndarray:
    """The plant's 14-state (p_I, v_B, q_IB, ω_B, m) of a planar state ``x`` (launch point at the origin)."""
    from ..dynamics import kernel as K

    s, h, u, v, th, r, m = [float(a) for a in x]
    up = np.array([0.0, 0.0, 1.0])
    xb = math.sin(th) * heading + math.cos(th) * up
    yb = math.cos(th) * heading - math.sin(th) * up
    zb = np.cross(xb, yb)
    c = np.vstack([xb, yb, zb])
    out = np.zeros(14)
    out[0:3] = s * heading + np.array([0.0, 0.0, h])
    out[3:6] = (u, v, 0.0)
    out[6:10] = K.quat_from_dcm_bi(c)
    out[10:13] = (0.0, 0.0, r)
    out[13] = m
    return out


def project_state(state: np.ndarray, heading: np.ndarray) -> np.ndarray:
    """Planar states ``(k, 7)`` of plant states ``(k, 14)``: their parts in the plane of the rail."""
    from ..gnc.controllers.signals import dcm_bi_batch

    state = np.atleast_2d(np.asarray(state, float))
    c = dcm_bi_batch(state[:, 6:10])
    xb = c[:, 0, :]
    v_i = np.einsum("nji,nj->ni", c, state[:, 3:6])
    out = np.empty((state.shape[0], 7))
    out[:, 0] = state[:, 0:3] @ heading
    out[:, 1] = state[:, 2]
    out[:, 4] = np.arctan2(xb @ heading, xb[:, 2])
    th = out[:, 4]
    xb_p = np.sin(th)[:, None] * heading + np.cos(th)[:, None] * np.array([0.0, 0.0, 1.0])
    yb_p = np.cos(th)[:, None] * heading - np.sin(th)[:, None] * np.array([0.0, 0.0, 1.0])
    out[:, 2] = np.einsum("ni,ni->n", v_i, xb_p)
    out[:, 3] = np.einsum("ni,ni->n", v_i, yb_p)
    zb_p = np.cross(xb_p, yb_p)
    omega_i = np.einsum("nji,nj->ni", c, state[:, 10:13])
    out[:, 5] = np.einsum("ni,ni->n", omega_i, zb_p)
    out[:, 6] = state[:, 13]
    return out
