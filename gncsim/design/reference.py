"""The open-loop 6-DOF flight the design starts from, and the reference trajectory the design produces.

* :func:`design_plant`: the compiled plant of the rocket in still air (the design's conditions).
* :func:`open_loop`: its open-loop 6-DOF flight, projected on the plane of the rail: the rail-exit
  state (the boundary condition), the initial guess, and the accumulated velocity on the rail.
* :func:`dense_reference`: the collocated solution between nodes, by the Hermite cubic of the states
  and the quadratic of the control that the transcription implies.
* :func:`forward_integrate`: the continuous model flown with the optimal control, to check the collocation.
* :func:`accumulated_velocity`: V_acc(t) = ∫ ‖f_B‖ dτ along the reference (contract C4).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..dynamics import layout as L
from .model import project_state

__all__ = ["design_plant", "OpenLoop", "open_loop", "dense_reference", "forward_integrate",
           "accumulated_velocity", "control_at"]

_STATE_COLUMNS = ("x_east_m", "y_north_m", "z_asl_m", "u_body_mps", "v_body_mps", "w_body_mps", "q0", "q1", "q2",
                  "q3", "p_radps", "q_radps", "r_radps", "mass_kg")


def design_plant(model):
    """The plant of ``model`` in still air: no mean wind, no turbulence, no Earth rotation (one flight)."""
    from ..build import build_plant

    plant = build_plant(model)
    params = plant.params.copy()
    for name in ("wind_u0", "turb_intensity", "earth_rate_e", "earth_rate_n", "earth_rate_u"):
        params[:, L.param_index(name)] = 0.0
    values = plant.env.values.copy()
    values[:, 4:6] = 0.0                              # the profile wind of a weather file
    return replace(plant, params=params, env=type(plant.env)(plant.env.grid, values))


@dataclass(frozen=True)
class OpenLoop:
    """The open-loop 6-DOF flight in still air.

    Attributes
    ----------
    t : ndarray (k,)
        Log times from lift-off to apogee, s.
    states : ndarray (k, 14)
        Plant states.
    planar : ndarray (k, 7)
        Their projection on the plane of the rail (:func:`gncsim.design.model.project_state`).
    rail_exit_time, apogee_time, apogee_height : float
        s, s, m above sea level.
    rail_velocity : float
        ∫ ‖f_B‖ dt from lift-off to rail exit, m/s.
    qbar : ndarray (k,)
        Dynamic pressure, Pa.
    result : BatchResult
        The whole flight.
    """

    t: np.ndarray
    states: np.ndarray
    planar: np.ndarray
    rail_exit_time: float
    apogee_time: float
    apogee_height: float
    rail_velocity: float
    qbar: np.ndarray
    result: object

    def state_at(self, t: float) -> np.ndarray:
        """The planar state at ``t`` (linear between log rows)."""
        return np.array([np.interp(t, self.t, self.planar[:, j]) for j in range(7)])


def open_loop(plant, heading: np.ndarray, software=None) -> OpenLoop:
    """Fly ``plant`` open loop (or with ``software``) to apogee and project it on the plane of the rail."""
    from ..flight.simulation import simulate

    result = simulate(plant, software, log_interval=0.0)
    log = result.log[0, :result.log_rows[0]]
    cols = [L.LOG_COLUMNS.index(c) for c in _STATE_COLUMNS]
    t = log[:, 0]
    t_exit = float(result.event("rail_exit_time", 0))
    t_apo = float(result.event("apogee_time", 0))
    keep = t <= t_apo + 1e-9
    states = log[keep][:, cols]
    ts = t[keep]
    planar = project_state(states, heading)
    # specific force on the rail: the kinematic acceleration minus gravity
    acc = log[keep][:, [L.LOG_COLUMNS.index(c) for c in ("ax_east_mps2", "ay_north_mps2", "az_up_mps2")]]
    g = plant.params[0, L.P_GRAVITY]
    sf = np.linalg.norm(acc + np.array([0.0, 0.0, g]), axis=1)
    phase = log[keep][:, L.LOG_COLUMNS.index("phase")]
    flying = phase >= L.RAIL
    on_rail = flying & (ts <= t_exit)
    tr, sr = ts[on_rail], sf[on_rail]
    if tr.size and tr[-1] < t_exit:
        tr, sr = np.append(tr, t_exit), np.append(sr, np.interp(t_exit, ts, sf))
    rail_v = float(np.trapezoid(sr, tr)) if tr.size > 1 else 0.0
    h_apo = float(result.event("apogee_altitude", 0)) + float(plant.params[0, L.P_Z_GROUND])
    qbar = log[keep][:, L.LOG_COLUMNS.index("dynamic_pressure_pa")]
    return OpenLoop(ts, states, planar, t_exit, t_apo, h_apo, rail_v, qbar, result)


def control_at(col, t, segment=None) -> np.ndarray:
    """The optimal control at times ``t``: the quadratic through u_k, u_{k+½}, u_{k+1} of each segment.

    This is the control that eqs. (19)–(21) imply: the transcription evaluates the dynamics with u_k,
    u_{k+½} and u_{k+1} at a segment's start, middle and end, and its objective's control-rate term
    differentiates the same quadratic. ``segment`` fixes the segment (else the one that holds each time).
    """
    t = np.atleast_1d(np.asarray(t, float))
    if segment is None:
        k = np.clip(np.searchsorted(col.t_nodes, t, side="right") - 1, 0, col.t_mid.size - 1)
    else:
        k = np.full(t.shape, int(segment))
    h = col.t_nodes[k + 1] - col.t_nodes[k]
    s = np.clip((t - col.t_nodes[k]) / h, 0.0, 1.0)
    u0, um, u1 = col.u_nodes[k], col.u_mid[k], col.u_nodes[k + 1]
    return u0 * (1 - s) * (1 - 2 * s) + um * 4 * s * (1 - s) + u1 * s * (2 * s - 1)


def dense_reference(model, col, per_segment: int = 10) -> dict[str, np.ndarray]:
    """The reference between nodes: times, states (Hermite cubic of eqs. (20)–(21)), control and outputs.

    Returns
    -------
    dict
        ``t``, ``x (k, 7)``, ``u``, ``alpha``, ``qbar``, ``thrust``, ``specific_force (k,)`` (magnitude),
        ``powered`` (bool).
    """
    ts, xs, us, pw = [], [], [], []
    for k in range(col.t_mid.size):
        t0, t1 = col.t_nodes[k], col.t_nodes[k + 1]
        h = t1 - t0
        p = bool(col.powered[k])
        f0 = model.derivative(col.x_nodes[k], col.u_nodes[k], t0, p)
        f1 = model.derivative(col.x_nodes[k + 1], col.u_nodes[k + 1], t1, p)
        last = k == col.t_mid.size - 1
        for s in np.linspace(0.0, 1.0, per_segment + 1)[: None if last else -1]:
            h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
            h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
            ts.append(t0 + s * h)
            xs.append(h00 * col.x_nodes[k] + h10 * h * f0 + h01 * col.x_nodes[k + 1] + h11 * h * f1)
            pw.append(p)
    t = np.array(ts)
    x = np.array(xs)
    u = control_at(col, t)
    sf, alpha, qbar, thrust = [], [], [], []
    for i in range(t.size):
        f, a, q, th = model.outputs(x[i], u[i], t[i], float(pw[i]))
        sf.append(float(np.linalg.norm(np.asarray(f))))
        alpha.append(float(a))
        qbar.append(float(q))
        thrust.append(float(th))
    return {"t": t, "x": x, "u": u, "alpha": np.array(alpha), "qbar": np.array(qbar), "thrust": np.array(thrust),
            "specific_force": np.array(sf), "powered": np.array(pw)}


def accumulated_velocity(t: np.ndarray, specific_force: np.ndarray, start: float = 0.0) -> np.ndarray:
    """V_acc(t) = start + ∫ ‖f_B‖ dτ along a dense reference (trapezoidal), m/s."""
    steps = 0.5 * (specific_force[1:] + specific_force[:-1]) * np.diff(t)
    return start + np.concatenate([[0.0], np.cumsum(steps)])


def forward_integrate(model, col, rtol: float = 1e-10, atol: float = 1e-9) -> np.ndarray:
    """The continuous model flown from the first node with the optimal control; states at the nodes ``(K, 7)``.

    The flight is integrated segment by segment, each with its own control (the quadratic of
    :func:`control_at`) and phase (burnout ends the powered one), by an adaptive Runge–Kutta method
    (scipy's DOP853) that starts afresh at every node, so a corner on a node is met exactly; the state is
    carried from one segment to the next (not reset to the nodes), so the error accumulates as a flight's would.
    """
    from scipy.integrate import solve_ivp

    out = [col.x_nodes[0].copy()]
    x = col.x_nodes[0].copy()
    for k in range(col.t_mid.size):
        p = bool(col.powered[k])
        sol = solve_ivp(lambda t, y, k=k, p=p: model.derivative(y, control_at(col, t, k)[0], t, p),
                        (col.t_nodes[k], col.t_nodes[k + 1]), x, method="DOP853", rtol=rtol, atol=atol)
        x = sol.y[:, -1]
        out.append(x.copy())
    return np.array(out)
