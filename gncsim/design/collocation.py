"""Hermite–Simpson direct collocation of the ascent, eqs. (19)–(21), solved with IPOPT (paper section V.A).

The ascent from rail exit to apogee is two phases that meet at burnout: the
powered phase (fixed duration: the motor's) and the coast (free duration,
ending where the vertical velocity is zero). Each phase has N_p segments of
equal length h; its decision variables are the states and controls at the
nodes x_k, u_k and at the midpoints x_{k+½}, u_{k+½}. The transcription is,
per segment k,

* objective, eq. (19): ∫ w dτ ≈ Σ h/6 (w_k + 4 w_{k+½} + w_{k+1});
* defect, eq. (20): x_{k+1} − x_k − h/6 (f_k + 4 f_{k+½} + f_{k+1}) = 0;
* midpoint, eq. (21): x_{k+½} − ½ (x_k + x_{k+1}) − h/8 (f_k − f_{k+1}) = 0;

with the path constraints (|α|, dynamic pressure, command and its rate) at
nodes and midpoints and the boundary conditions (rail-exit state fixed,
vertical velocity zero at apogee, optionally the apogee height). States are
scaled to order one for the solver; the defects are reported in those scaled
units (:attr:`Collocation.max_defect`) and in SI.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Problem", "Collocation", "solve", "corner_mesh", "residuals", "active_constraints", "CONVERGED", "MAX_DEFECT", "hermite_simpson_objective", "hermite_simpson_defect",
           "hermite_simpson_midpoint", "STATE_SCALE"]

#: IPOPT statuses taken as converged (with the defects below :data:`MAX_DEFECT`).
CONVERGED = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
#: Largest defect of eqs. (20)–(21), in scaled units, of a converged solution.
MAX_DEFECT = 1e-6

#: Scale of each state (s, h, u, v, θ, r, m) for the solver.
STATE_SCALE = np.array([1000.0, 1000.0, 100.0, 10.0, 0.1, 0.1, 10.0])


def hermite_simpson_objective(h, w_k, w_mid, w_next):
    """∫ over one segment of w, eq. (19): h/6 (w_k + 4 w_{k+½} + w_{k+1})."""
    return h / 6.0 * (w_k + 4.0 * w_mid + w_next)


def hermite_simpson_defect(h, x_k, x_next, f_k, f_mid, f_next):
    """The defect of eq. (20): x_{k+1} − x_k − h/6 (f_k + 4 f_{k+½} + f_{k+1})."""
    return x_next - x_k - h / 6.0 * (f_k + 4.0 * f_mid + f_next)


def hermite_simpson_midpoint(h, x_k, x_mid, x_next, f_k, f_next):
    """The midpoint condition of eq. (21): x_{k+½} − ½ (x_k + x_{k+1}) − h/8 (f_k − f_{k+1})."""
    return x_mid - 0.5 * (x_k + x_next) - h / 8.0 * (f_k - f_next)


@dataclass
class Problem:
    """The optimal-control problem: model, start, weights, bounds and the mesh.

    Attributes
    ----------
    model : PlanarModel
        The dynamics.
    t0 : float
        Rail-exit time, s. x0 : ndarray (7,) the rail-exit state (fixed).
    segments : int
        Segments in all (split between the phases in proportion to the guess's durations, with at least half
        in the burn, and at least 2 in each phase; the burn's mesh is :meth:`mesh`).
    w_control, w_tilt, w_drift, w_rate : float
        Objective weights (:class:`gncsim.config.design.ObjectiveConfig`).
    target_height : float or None
        Apogee height above sea level, m (a boundary condition), or None.
    max_alpha, max_qbar, max_command, max_rate : float
        Path bounds (rad, Pa, rad, rad/s; inf for none).
    guess_t, guess_x : ndarray
        An initial guess: times ``(k,)`` and states ``(k, 7)`` from rail exit to apogee.
    """

    model: object
    t0: float
    x0: np.ndarray
    segments: int
    w_control: float
    w_tilt: float
    w_drift: float
    w_rate: float
    target_height: float | None
    max_alpha: float
    max_qbar: float
    max_command: float
    max_rate: float
    guess_t: np.ndarray
    guess_x: np.ndarray
    max_iterations: int = 500
    tolerance: float = 1e-9
    guess_qbar: np.ndarray | None = None
    alpha_qbar_fraction: float = 0.05

    def alpha_applies(self, t: float) -> bool:
        """Whether the |α| bound applies at ``t``: where the guess's dynamic pressure is above
        :attr:`alpha_qbar_fraction` of its peak (near apogee the airspeed vanishes and α means nothing)."""
        if self.guess_qbar is None:
            return True
        q = np.interp(t, self.guess_t, self.guess_qbar)
        return bool(q >= self.alpha_qbar_fraction * np.max(self.guess_qbar))

    def split(self) -> tuple[int, int]:
        """Segments of the powered phase and of the coast."""
        t_b = self.model.burnout
        coast = max(self.guess_t[-1] - t_b, 1e-3)
        burn = max(t_b - self.t0, 1e-3)
        # the burn changes fastest (the thrust curve, the mass, the rail-exit weathercock oscillation at up to
        # 3.4 Hz for the fin-tab rocket): it gets at least half of the segments
        n_p = int(round(self.segments * max(burn / (burn + coast), 0.5)))
        n_p = min(max(n_p, 2), self.segments - 2)
        return n_p, self.segments - n_p

    def mesh(self) -> tuple[np.ndarray, np.ndarray]:
        """The mesh: node times of the powered phase ``(n_p + 1,)`` and node fractions of the coast ``(n_c + 1,)``.

        The burn's nodes include the thrust curve's corners (:func:`corner_mesh`, with the corners of
        :meth:`gncsim.design.model.PlanarModel.thrust_corners` between rail exit and burnout); the coast's are
        uniform, at fractions of its free duration.
        """
        n_p, n_c = self.split()
        times, kinks = self.model.thrust_corners(self.t0, self.model.burnout)
        return corner_mesh(self.t0, self.model.burnout, n_p, times, kinks), np.linspace(0.0, 1.0, n_c + 1)


@dataclass
class Collocation:
    """The solved transcription.

    Attributes
    ----------
    status : str
        IPOPT's return status (``Solve_Succeeded`` at convergence).
    success : bool
        IPOPT converged (:data:`CONVERGED`) and the defects are below :data:`MAX_DEFECT`.
    iterations : int
    solve_time : float
        Wall time of the solve, s.
    objective : float
        J at the solution.
    t_nodes, x_nodes, u_nodes : ndarray
        Node times ``(K,)``, states ``(K, 7)`` and controls ``(K,)`` of both phases (burnout node once).
    t_mid, x_mid, u_mid : ndarray
        Midpoints ``(K-1,)``, ``(K-1, 7)``, ``(K-1,)``.
    powered : ndarray (K-1,) of bool
        Whether each segment is in the powered phase.
    defects : ndarray (K-1, 7)
        Eq. (20) defects in scaled units; ``midpoint_defects`` those of eq. (21).
    active : list of str
        The path constraints and boundary conditions that are active (at their bound) at the solution.
    """

    status: str
    success: bool
    iterations: int
    solve_time: float
    objective: float
    t_nodes: np.ndarray
    x_nodes: np.ndarray
    u_nodes: np.ndarray
    t_mid: np.ndarray
    x_mid: np.ndarray
    u_mid: np.ndarray
    powered: np.ndarray
    defects: np.ndarray
    midpoint_defects: np.ndarray
    active: list = field(default_factory=list)

    @property
    def max_defect(self) -> float:
        """Largest |defect| of eqs. (20) and (21), in scaled state units."""
        return float(max(np.abs(self.defects).max(), np.abs(self.midpoint_defects).max()))


def corner_mesh(start: float, end: float, n: int, corners, kinks) -> np.ndarray:
    """``n`` segments from ``start`` to ``end`` whose nodes include the sharpest corners of the thrust curve.

    Hermite–Simpson is fourth order where the dynamics are smooth, but a corner of the thrust curve
    inside a segment (a jump in dT/dt) cuts it to second order there. The corners become nodes, the
    sharpest first (largest |Δ dT/dt|), at most one per two segments (``n // 2``; a corner within 1 % of a
    segment of a node already chosen is left where it is); the sub-intervals
    between them then share the ``n`` segments so that the longest segment is as short as possible
    (each sub-interval at least one, uniform within it).

    Parameters
    ----------
    start, end : float
        The phase's ends, s.
    n : int
        Its segments.
    corners, kinks : array_like
        Corner times strictly inside (start, end) and their slope changes (the ranking).

    Returns
    -------
    ndarray (n + 1,)
        Node times, ascending, from ``start`` to ``end``.
    """
    corners = np.asarray(corners, float)
    gap = 0.01 * (end - start) / n                 # a corner this close to a node is as good as on it
    chosen = []
    for i in np.argsort(-np.asarray(kinks, float), kind="stable"):
        if len(chosen) == n // 2:
            break
        if min(abs(corners[i] - e) for e in [start, end, *chosen]) > gap:
            chosen.append(float(corners[i]))
    chosen = np.sort(np.asarray(chosen, float))
    edges = np.concatenate([[start], chosen, [end]])
    lengths = np.diff(edges)
    counts = np.ones(lengths.size, dtype=int)
    for _ in range(n - counts.sum()):
        counts[np.argmax(lengths / counts)] += 1
    nodes = [np.linspace(a, b, c + 1)[:-1] for a, b, c in zip(edges[:-1], edges[1:], counts)]
    return np.concatenate(nodes + [[end]])


def _guess_at(problem: Problem, times: np.ndarray) -> np.ndarray:
    return np.column_stack([np.interp(times, problem.guess_t, problem.guess_x[:, j]) for j in range(7)])


def solve(problem: Problem) -> Collocation:
    """Transcribe with eqs. (19)–(21) and solve with IPOPT.

    Returns
    -------
    Collocation
        Whatever IPOPT ended with (check :attr:`Collocation.success`; the last iterate is returned on failure).
    """
    import casadi as ca

    model = problem.model
    S = STATE_SCALE
    burn_mesh, coast_frac = problem.mesh()
    n_p, n_c = burn_mesh.size - 1, coast_frac.size - 1
    t_b = model.burnout
    opti = ca.Opti()
    t_final = opti.variable()
    phases = [(n_p, problem.t0, t_b, 1.0), (n_c, t_b, None, 0.0)]
    node_z, mid_z, node_u, mid_u, seg_info = [], [], [], [], []
    J = 0
    z_prev_end = None
    f_exp = model.f.expand()
    o_exp = model.outputs.expand()
    f_map = lambda k: f_exp.map(k)        # noqa: E731
    out_map = lambda k: o_exp.map(k)      # noqa: E731
    tf_guess = float(max(problem.guess_t[-1], t_b + 2.0))
    guesses = []
    for p, (n, ta, tb, powered) in enumerate(phases):
        Z = opti.variable(7, n + 1)
        Zm = opti.variable(7, n)
        Uk = opti.variable(1, n + 1)
        Um = opti.variable(1, n)
        if tb is not None:                             # the burn: fixed nodes, on the thrust curve's corners
            mesh = burn_mesh
            h = ca.DM(np.diff(mesh)).T
            tn = ca.DM(mesh).T
            tm = ca.DM(0.5 * (mesh[:-1] + mesh[1:])).T
        else:                                          # the coast: uniform, ending at the free apogee time
            mesh = ta + coast_frac * (tf_guess - ta)
            h = (t_final - ta) * ca.DM(np.diff(coast_frac)).T
            tn = ta + ca.DM(coast_frac).T * (t_final - ta)
            tm = ta + ca.DM(0.5 * (coast_frac[:-1] + coast_frac[1:])).T * (t_final - ta)
        hx = ca.repmat(h, 7, 1)                        # h of every segment, per state row
        if z_prev_end is None:
            opti.subject_to(Z[:, 0] == problem.x0 / S)
        else:
            opti.subject_to(Z[:, 0] == z_prev_end[0])
            opti.subject_to(Uk[0, 0] == z_prev_end[1])
        Sc = ca.DM(S)
        Fn = f_map(n + 1)(Z * ca.repmat(Sc, 1, n + 1), Uk, tn, powered) / ca.repmat(Sc, 1, n + 1)
        Fm = f_map(n)(Zm * ca.repmat(Sc, 1, n), Um, tm, powered) / ca.repmat(Sc, 1, n)
        # eq. (20) and eq. (21), every segment at once
        opti.subject_to(ca.vec(hermite_simpson_defect(hx, Z[:, :-1], Z[:, 1:], Fn[:, :-1], Fm, Fn[:, 1:])) == 0)
        opti.subject_to(ca.vec(hermite_simpson_midpoint(hx, Z[:, :-1], Zm, Z[:, 1:], Fn[:, :-1], Fn[:, 1:])) == 0)
        # the control's rate, from the quadratic through u_k, u_{k+½}, u_{k+1}, at the node, midpoint and next node
        d0 = (-3 * Uk[:, :-1] + 4 * Um - Uk[:, 1:]) / h
        dm = (Uk[:, 1:] - Uk[:, :-1]) / h
        d1 = (Uk[:, :-1] - 4 * Um + 3 * Uk[:, 1:]) / h
        w0 = problem.w_control * Uk[:, :-1] ** 2 + problem.w_tilt * (Z[4, :-1] * S[4]) ** 2 + problem.w_rate * d0 ** 2
        wm = problem.w_control * Um ** 2 + problem.w_tilt * (Zm[4, :] * S[4]) ** 2 + problem.w_rate * dm ** 2
        w1 = problem.w_control * Uk[:, 1:] ** 2 + problem.w_tilt * (Z[4, 1:] * S[4]) ** 2 + problem.w_rate * d1 ** 2
        J = J + ca.sum2(hermite_simpson_objective(h, w0, wm, w1))                                      # eq. (19)
        if math.isfinite(problem.max_rate):
            lim = ca.vec(problem.max_rate * h / 2)
            opti.subject_to(opti.bounded(-lim, ca.vec(Um - Uk[:, :-1]), lim))
            opti.subject_to(opti.bounded(-lim, ca.vec(Uk[:, 1:] - Um), lim))
        if math.isfinite(problem.max_command):
            opti.subject_to(opti.bounded(-problem.max_command, ca.vec(ca.horzcat(Uk, Um)), problem.max_command))
        _, a_n, q_n, _ = out_map(n + 1)(Z * ca.repmat(Sc, 1, n + 1), Uk, tn, powered)
        _, a_m, q_m, _ = out_map(n)(Zm * ca.repmat(Sc, 1, n), Um, tm, powered)
        # |α| is bounded where the air is dense enough for it to mean something (see alpha_nodes)
        for a_row, tg in ((a_n, mesh), (a_m, 0.5 * (mesh[:-1] + mesh[1:]))):
            keep = [i for i, tt in enumerate(tg) if problem.alpha_applies(tt)]
            if keep:
                opti.subject_to(opti.bounded(-problem.max_alpha, ca.vec(a_row[:, keep]), problem.max_alpha))
        if math.isfinite(problem.max_qbar):
            opti.subject_to(ca.vec(ca.horzcat(q_n, q_m)) / 1e4 <= problem.max_qbar / 1e4)
        opti.subject_to(Z[6, :] * S[6] >= model.prm_dry_mass - 1e-6)
        z_prev_end = (Z[:, n], Uk[0, n])
        node_z.append(Z)
        mid_z.append(Zm)
        node_u.append(Uk)
        mid_u.append(Um)
        seg_info.append((n, ta, tb, powered))
        guesses.append((Z, Zm, Uk, Um, n, ta, tb, mesh))
    # apogee: zero vertical velocity, optionally at the target height
    Zf = node_z[-1][:, -1] * S
    opti.subject_to(Zf[2] * ca.cos(Zf[4]) - Zf[3] * ca.sin(Zf[4]) == 0)
    if problem.target_height is not None:
        opti.subject_to(Zf[1] / 1000.0 == problem.target_height / 1000.0)
    J = J + problem.w_drift * (Zf[0] / 1000.0) ** 2
    opti.subject_to(opti.bounded(t_b + 1.0, t_final, t_b + 200.0))
    opti.minimize(J)
    # initial guess: the open-loop flight
    opti.set_initial(t_final, tf_guess)
    for Z, Zm, Uk, Um, n, ta, tb, tn in guesses:
        tm = 0.5 * (tn[:-1] + tn[1:])
        opti.set_initial(Z, (_guess_at(problem, tn) / S).T)
        opti.set_initial(Zm, (_guess_at(problem, tm) / S).T)
        opti.set_initial(Uk, np.zeros((1, n + 1)))
        opti.set_initial(Um, np.zeros((1, n)))
    opti.solver("ipopt", {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes"},
                {"max_iter": int(problem.max_iterations), "tol": problem.tolerance,
                 "constr_viol_tol": problem.tolerance})
    start = time.perf_counter()
    try:
        sol = opti.solve()
        value, ok = sol.value, True
    except RuntimeError:
        value, ok = opti.debug.value, False
    elapsed = time.perf_counter() - start
    stats = opti.stats()
    status = str(stats.get("return_status", "unknown"))
    tf = float(value(t_final))
    t_nodes, x_nodes, u_nodes, t_mid, x_mid, u_mid, powered_seg = [], [], [], [], [], [], []
    for (Z, Zm, Uk, Um, n, ta, tb, mesh), (_, _, _, pw) in zip(guesses, seg_info):
        tn = mesh if tb is not None else ta + coast_frac * (tf - ta)
        z = np.asarray(value(Z)).reshape(7, n + 1).T * S
        zm = np.asarray(value(Zm)).reshape(7, n).T * S
        uk = np.asarray(value(Uk)).reshape(-1)
        um = np.asarray(value(Um)).reshape(-1)
        skip = 1 if t_nodes else 0
        t_nodes.append(tn[skip:])
        x_nodes.append(z[skip:])
        u_nodes.append(uk[skip:])
        t_mid.append(0.5 * (tn[:-1] + tn[1:]))
        x_mid.append(zm)
        u_mid.append(um)
        powered_seg.append(np.full(n, bool(pw)))
    result = Collocation(status, ok and status in CONVERGED, int(stats.get("iter_count", -1)), elapsed,
                         float(value(J)), np.concatenate(t_nodes), np.vstack(x_nodes), np.concatenate(u_nodes),
                         np.concatenate(t_mid), np.vstack(x_mid), np.concatenate(u_mid), np.concatenate(powered_seg),
                         np.zeros((0, 7)), np.zeros((0, 7)))
    result.defects, result.midpoint_defects = residuals(model, result)
    result.active = active_constraints(problem, result)
    result.success = result.success and result.max_defect < MAX_DEFECT
    return result


def residuals(model, c: Collocation) -> tuple[np.ndarray, np.ndarray]:
    """Eq. (20) and eq. (21) residuals of every segment, in scaled state units."""
    S = STATE_SCALE
    d20, d21 = [], []
    for k in range(c.t_mid.size):
        h = c.t_nodes[k + 1] - c.t_nodes[k]
        pw = bool(c.powered[k])
        fk = model.derivative(c.x_nodes[k], c.u_nodes[k], c.t_nodes[k], pw)
        f1 = model.derivative(c.x_nodes[k + 1], c.u_nodes[k + 1], c.t_nodes[k + 1], pw)
        fm = model.derivative(c.x_mid[k], c.u_mid[k], c.t_mid[k], pw)
        d20.append(hermite_simpson_defect(h, c.x_nodes[k], c.x_nodes[k + 1], fk, fm, f1) / S)
        d21.append(hermite_simpson_midpoint(h, c.x_nodes[k], c.x_mid[k], c.x_nodes[k + 1], fk, f1) / S)
    return np.array(d20), np.array(d21)


def active_constraints(problem: Problem, c: Collocation, tol: float = 1e-5) -> list[str]:
    """Names of the path constraints and boundary conditions at their bound at the (last) iterate."""
    out = []
    model = problem.model
    alphas, qbars = [], []
    for k in range(c.t_nodes.size):
        pw = bool(c.powered[min(k, c.powered.size - 1)]) if k < c.powered.size else False
        _, a, q, _ = model.outputs(c.x_nodes[k], c.u_nodes[k], c.t_nodes[k], float(pw))
        alphas.append(abs(float(a)) if problem.alpha_applies(c.t_nodes[k]) else 0.0)
        qbars.append(float(q))
    if max(alphas) >= problem.max_alpha * (1 - tol):
        out.append(f"max_alpha_deg ({math.degrees(problem.max_alpha):g}°) at t = "
                   f"{c.t_nodes[int(np.argmax(alphas))]:.2f} s")
    if math.isfinite(problem.max_qbar) and max(qbars) >= problem.max_qbar * (1 - tol):
        out.append(f"max_dynamic_pressure_pa ({problem.max_qbar:g} Pa) at t = {c.t_nodes[int(np.argmax(qbars))]:.2f} s")
    u = np.concatenate([c.u_nodes, c.u_mid])
    if math.isfinite(problem.max_command) and np.abs(u).max() >= problem.max_command * (1 - tol):
        out.append(f"max_deflection_deg ({math.degrees(problem.max_command):g}°)")
    if problem.target_height is not None:
        out.append(f"target_apogee_m (apogee reached {c.x_nodes[-1, 1]:.1f} m ASL for {problem.target_height:.1f})")
    return out
