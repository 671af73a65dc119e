"""The whole design from a rocket file: reference trajectory, breakpoints, linear models, gains, the schedule.

:func:`run_design` does the work (no files); :func:`write_design` writes what it
found into an output folder (the reference trajectory as Parquet and CSV,
``schedule.json`` in the format of contract C4, ``summary.json``, the
controller snippet and, on request, the plots).

The velocity fraction is f(t) = V_acc(t) / V with V_acc(t) = ∫ ‖f_B‖ dτ from
lift-off (the rail part from the open-loop 6-DOF flight, the rest along the
collocated reference) and V its value at apogee. The breakpoints are evenly
spaced in f from rail exit to 95 % of the way to apogee (past that the
dynamic pressure, and with it the fins' authority, vanishes; the schedule
holds the last gain).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..dynamics import layout as L

__all__ = ["DesignResult", "DesignFailure", "run_design", "write_design", "write_last_iterate", "schedule_document",
           "controller_snippet", "with_controller_section", "write_controller",
           "SCHEDULE_STATES", "SCHEDULE_AXES", "LAST_FRACTION", "SNIPPET_RATE_HZ"]

#: The states and axes of the schedule a design writes.
SCHEDULE_STATES = ("roll_angle", "roll_rate", "pitch_angle", "pitch_rate", "yaw_angle", "yaw_rate")
SCHEDULE_AXES = ("roll", "pitch", "yaw")
#: Rate of the controller the snippet writes, Hz (and of the sampled-loop check).
SNIPPET_RATE_HZ = 200.0
#: The last breakpoint's velocity fraction.
LAST_FRACTION = 0.95


class DesignFailure(RuntimeError):
    """The optimisation did not converge, or a breakpoint's closed loop is unstable (exit 1).

    Attributes
    ----------
    collocation : Collocation or None
        The last iterate, written for inspection.
    """

    def __init__(self, message: str, collocation=None, result=None):
        super().__init__(message)
        self.collocation = collocation
        self.result = result


@dataclass
class DesignResult:
    """What :func:`run_design` found."""

    name: str
    collocation: object
    reference: dict
    open_loop: object
    total_velocity: float
    breakpoints: list = field(default_factory=list)
    timings: dict = field(default_factory=dict)
    forward_error: float = math.nan
    model: object = None

    def summary(self) -> dict:
        """Solver status, iterations, time, objective, maximum defect, and per breakpoint the poles and margins
        (and ``sampled_radius``: the loop with the servo lag sampled at :data:`SNIPPET_RATE_HZ`;
        ``sampled_radius_delayed``: the same with the measurement one sample late)."""
        c = self.collocation
        return {
            "rocket": self.name, "solver_status": c.status, "converged": c.success, "iterations": c.iterations,
            "solve_time_s": c.solve_time, "objective": c.objective, "max_defect": c.max_defect,
            "forward_integration_max_error": self.forward_error, "segments": int(c.t_mid.size),
            "apogee_m_asl": float(c.x_nodes[-1, 1]), "apogee_time_s": float(c.t_nodes[-1]),
            "open_loop_apogee_m_asl": self.open_loop.apogee_height,
            "drift_m": float(c.x_nodes[-1, 0]), "open_loop_drift_m": float(self.open_loop.planar[-1, 0]),
            "accumulated_velocity_total_mps": self.total_velocity, "active_constraints": list(c.active),
            "timings_s": dict(self.timings),
            "breakpoints": [{k: b[k] for k in ("velocity_fraction", "time", "K", "poles", "gain_margin_db",
                                               "phase_margin_deg", "hankel_kept", "hankel_dropped",
                                               "sampled_radius", "sampled_radius_delayed")}
                            | ({"roll": b["roll"]} if "roll" in b else {})
                            for b in self.breakpoints],
        }


def _fin_servos(software):
    from ..gnc.actuators import FinServoActuator

    for b in (software.blocks if software is not None else []):
        if isinstance(b, FinServoActuator):
            return b
    return None


def _weights(loaded, weights, name, states, command):
    """Q (2×2, positive semi-definite) and R (1×1, positive) of ``design.gains.<name>``, or exit 2 at the field."""
    Q, R = np.asarray(weights.Q, float), np.asarray(weights.R, float)
    if Q.shape != (2, 2):
        raise loaded.error(f"Q must be 2x2 ({states}), got {Q.shape[0]}x{Q.shape[1]}", "design", "gains", name, "Q")
    if R.shape != (1, 1):
        raise loaded.error(f"R must be 1x1 ({command}), got {R.shape[0]}x{R.shape[1]}", "design", "gains", name, "R")
    if np.any(np.linalg.eigvalsh(0.5 * (Q + Q.T)) < -1e-12):
        raise loaded.error("Q must be positive semi-definite", "design", "gains", name, "Q")
    if R[0, 0] <= 0.0:
        raise loaded.error("R must be positive", "design", "gains", name, "R")
    return Q, R


def _problem(cfg, pm, ol):
    from .collocation import Problem

    con = cfg.constraints
    max_cmd = math.radians(con.max_deflection_deg) if con.max_deflection_deg is not None else pm.max_deflection
    max_rate = math.radians(con.max_rate_deg_s) if con.max_rate_deg_s is not None else pm.rate_limit
    scale = float(np.max(np.abs(pm.mixer_yaw))) or 1.0
    target = None
    if cfg.target_apogee_m is not None:
        target = cfg.target_apogee_m + float(pm.prm[L.P_Z_GROUND])
    return Problem(pm, ol.rail_exit_time, ol.state_at(ol.rail_exit_time), cfg.segments,
                   cfg.objective.control_effort, cfg.objective.tilt, cfg.objective.drift, cfg.objective.control_rate,
                   target, math.radians(con.max_alpha_deg),
                   con.max_dynamic_pressure_pa if con.max_dynamic_pressure_pa is not None else math.inf,
                   max_cmd / scale, max_rate / scale, ol.t, ol.planar, max_iterations=cfg.solver.max_iterations,
                   tolerance=cfg.solver.tolerance, guess_qbar=ol.qbar)


def run_design(loaded, segments: int | None = None, breakpoints: int | None = None) -> DesignResult:
    """Design the reference trajectory and the gain schedule of a rocket file's ``design:`` section.

    Raises
    ------
    GncsimInputError
        If the file has no ``design:`` section or no fin servos to design for.
    DesignFailure
        If IPOPT does not converge (with the last iterate) or a breakpoint is unstable.
    """
    from ..build import build_flight_software, build_model
    from .collocation import solve
    from .linearise import Linearisation
    from .model import PlanarModel
    from .reduction import reduce_attitude
    from .reference import accumulated_velocity, dense_reference, design_plant, forward_integrate, open_loop
    from .roll import RollModel, roll_gain
    from .synthesis import design_gain, sampled_radius

    cfg = loaded.config.design
    if cfg is None:
        raise loaded.error("the rocket file has no design: section (see docs/design.md)", "design")
    if segments is not None or breakpoints is not None:
        cfg = cfg.model_copy(update={k: v for k, v in (("segments", segments), ("breakpoints", breakpoints))
                                     if v is not None})
    Q, R = _weights(loaded, cfg.gains.weights, "weights", "yaw_angle, yaw_rate", "the yaw command")
    roll_QR = None
    if cfg.gains.roll is None:
        roll_QR = _weights(loaded, cfg.gains.roll_weights, "roll_weights", "roll_angle, roll_rate", "the roll command")
    if cfg.gains.python is not None:            # refused before any work
        from ..registry import RegistryError
        from .synthesis import GAIN_FUNCTIONS

        try:
            GAIN_FUNCTIONS.get(cfg.gains.python)
        except RegistryError as exc:
            raise loaded.error(str(exc), "design", "gains", "python") from None
    timings = {}
    start = time.perf_counter()
    model = build_model(loaded)
    software = build_flight_software(loaded, model)
    servos = _fin_servos(software)
    if servos is None:
        raise loaded.error("the design needs fin servos (an actuators: entry of type fin_servos)", "design")
    plant = design_plant(model)
    pm = PlanarModel.from_plant(plant, servos)
    ol = open_loop(plant, pm.heading)
    timings["model_and_open_loop"] = time.perf_counter() - start
    t0 = time.perf_counter()
    col = solve(_problem(cfg, pm, ol))
    timings["collocation"] = time.perf_counter() - t0
    if not col.success:
        raise DesignFailure(f"the trajectory optimisation did not converge: IPOPT {col.status} after "
                            f"{col.iterations} iterations; active: {', '.join(col.active) or 'none'}", col)
    t0 = time.perf_counter()
    ref = dense_reference(pm, col)
    vacc = accumulated_velocity(ref["t"], ref["specific_force"], ol.rail_velocity)
    total = float(vacc[-1])
    ref["accumulated_velocity"] = vacc
    ref["velocity_fraction"] = vacc / total
    result = DesignResult(model.rocket.name, col, ref, ol, total, timings=timings, model=pm)
    result.forward_error = float(np.abs((forward_integrate(pm, col) - col.x_nodes) / _scale()).max())
    timings["reference"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    lin = Linearisation(pm)
    roll_model = RollModel(pm) if roll_QR is not None else None
    nav = loaded.config.navigation
    on_estimate = nav is not None and nav.type != "truth"      # the controller reads a filter's estimate
    frac = ref["velocity_fraction"]
    for j, f in enumerate(np.linspace(frac[0], LAST_FRACTION, cfg.breakpoints)):
        t = float(np.interp(f, frac, ref["t"]))
        x = np.array([np.interp(t, ref["t"], ref["x"][:, i]) for i in range(7)])
        u = float(np.interp(t, ref["t"], ref["u"]))
        powered = t < pm.burnout
        lm = lin(x, u, t, powered)
        reduced = reduce_attitude(lm.A_att, lm.B_att, lm.C_att, lm.D_att)
        info = {"index": j, "velocity_fraction": float(f), "time": t, "state": x.tolist(), "command": u}
        try:
            gain = design_gain(reduced, lm, Q, R, cfg.gains.python, info, cfg.gains.pole_placement)
        except ValueError as exc:
            raise loaded.error(str(exc), "design", "gains", "python") from None
        radius = sampled_radius(lm, gain.K, servos.servo.tau, SNIPPET_RATE_HZ)
        bp = {"velocity_fraction": float(f), "time": t, "x": x, "u": u, "linear": lm, "reduced": reduced,
              "sampled_radius": radius,
              "sampled_radius_delayed": sampled_radius(lm, gain.K, servos.servo.tau, SNIPPET_RATE_HZ, 1),
              "K": gain.K.ravel().tolist(), "poles": [[float(p.real), float(p.imag)] for p in gain.poles],
              "gain_margin_db": gain.gain_margin_db, "phase_margin_deg": gain.phase_margin_deg,
              "hankel_kept": reduced.hankel_kept.tolist(), "hankel_dropped": reduced.hankel_dropped.tolist(),
              "stable": gain.stable}
        if roll_model is not None:
            rl = roll_model(x, u)
            try:
                rg = roll_gain(rl, *roll_QR)
            except ValueError as exc:
                raise loaded.error(str(exc), "design", "gains", "roll_weights") from None
            bp["roll"] = {"K": rg.K.ravel().tolist(), "poles": [[float(p.real), float(p.imag)] for p in rg.poles],
                          "gain_margin_db": rg.gain_margin_db, "phase_margin_deg": rg.phase_margin_deg,
                          "sampled_radius": sampled_radius(rl, rg.K, servos.servo.tau, SNIPPET_RATE_HZ),
                          "sampled_radius_delayed": sampled_radius(rl, rg.K, servos.servo.tau, SNIPPET_RATE_HZ, 1),
                          "trim_rad": rl.trim, "disturbance_radps2": rl.disturbance, "ixx_kgm2": rl.ixx,
                          "cl_delta_per_rad": rl.cl_delta, "cl_p": rl.cl_p, "A": rl.A.tolist(), "B": rl.B.tolist()}
            bp["stable"] = gain.stable and rg.stable
        result.breakpoints.append(bp)
        where = f"breakpoint {j} (velocity fraction {f:.3f}, t = {t:.2f} s)"
        for axis, g in (("yaw", gain), ("roll", rg if roll_model is not None else None)):
            if g is not None and not g.stable:
                worst = max(g.poles, key=lambda p: p.real)
                raise DesignFailure(f"{where} is unstable in closed loop ({axis}): pole "
                                    f"{worst.real:.4g}{worst.imag:+.4g}j", col, result)
        radius_key = "sampled_radius_delayed" if on_estimate else "sampled_radius"
        if on_estimate and not bp[radius_key] < 1.0:
            # the pitch and yaw gains on an estimate one sample late: flown past this, the in-plane loop grows into
            # a limit cycle that holds the shared tabs at their deflection and rate limits, and roll goes with it
            raise DesignFailure(f"{where} is unstable in closed loop (yaw, with the {servos.servo.tau * 1e3:g} ms servo "
                                f"lag sampled at {SNIPPET_RATE_HZ:g} Hz, on an estimate one sample late): spectral "
                                f"radius {bp[radius_key]:.4f}; lower the angle weight or raise R in design.gains.weights",
                                col, result)
        if roll_model is not None and not bp["roll"][radius_key] < 1.0:
            # the roll loop is fast enough for the servo lag and the sampling (and, on a navigation estimate, its
            # sample of delay) to break it: flown, such gains lose the roll axis, so the sampled loop is a
            # stability condition here
            late = ", on an estimate one sample late" if on_estimate else ""
            raise DesignFailure(f"{where} is unstable in closed loop (roll, with the {servos.servo.tau * 1e3:g} ms servo "
                                f"lag sampled at {SNIPPET_RATE_HZ:g} Hz{late}): spectral radius "
                                f"{bp['roll'][radius_key]:.4f}; lower the roll-rate weight", col, result)
    timings["breakpoints"] = time.perf_counter() - t0
    result.roll_gains = list(cfg.gains.roll) if cfg.gains.roll is not None else None
    return result


def _scale():
    from .collocation import STATE_SCALE

    return STATE_SCALE


def schedule_document(result: DesignResult, roll_gains=None) -> dict:
    """The schedule in the format of contract C4 (states: roll, pitch and yaw angles and rates; axes: roll, pitch, yaw).

    The roll row is the breakpoint's roll LQR gain and its u_ref the roll trim, or, with ``roll_gains``
    ``(kp, kd)``, those fixed gains and no trim. A, B, C, D, the poles and the margins are the in-plane
    attitude loop's (the roll loop's are in the summary).
    """
    from ..config.schedule import SCHEDULE_FORMAT, SCHEDULE_VERSION

    bps = []
    for b in result.breakpoints:
        ky = b["K"]
        if roll_gains is not None:
            kr, trim = list(roll_gains), 0.0
        else:
            kr, trim = b["roll"]["K"], float(b["roll"]["trim_rad"])
        K = [[kr[0], kr[1], 0, 0, 0, 0],
             [0, 0, ky[0], ky[1], 0, 0],
             [0, 0, 0, 0, ky[0], ky[1]]]
        lm = b["linear"]
        bps.append({"velocity_fraction": b["velocity_fraction"], "time": b["time"],
                    "x_ref": [0.0, 0.0, 0.0, 0.0, float(b["x"][4]), float(b["x"][5])],
                    "u_ref": [trim, 0.0, float(b["u"])], "K": K,
                    "A": lm.A_att.tolist(), "B": lm.B_att.tolist(), "C": lm.C_att.tolist(), "D": lm.D_att.tolist(),
                    "poles": b["poles"], "gain_margin_db": _finite(b["gain_margin_db"], 1e6),
                    "phase_margin_deg": _finite(b["phase_margin_deg"], 360.0)})
    return {"format": SCHEDULE_FORMAT, "version": SCHEDULE_VERSION, "variable": "velocity_fraction",
            "accumulated_velocity_total_mps": result.total_velocity, "states": list(SCHEDULE_STATES),
            "axes": list(SCHEDULE_AXES), "breakpoints": bps, "rocket": result.name,
            "notes": "gncsim design: yaw gains by LQR on the reduced in-plane attitude model; pitch the same gains "
                     "about zero; roll " + ("fixed gains on roll angle and rate." if roll_gains is not None else
                                           "LQR gains on roll angle and rate per breakpoint, trim in u_ref; A, B, C, "
                                           "D, poles and margins are the in-plane loop's.")}


def _finite(v, cap):
    return float(max(-cap, min(cap, v))) if not math.isnan(v) else None


def controller_snippet(schedule_path: str, rate_hz: float = SNIPPET_RATE_HZ) -> str:
    """The ``controller:`` section that flies the schedule (200 Hz: the gains are designed in continuous time,
    and the fin-tab loop chatters at 100 Hz)."""
    return ("controller:\n  type: scheduled\n  name: attitude\n"
            f"  rate_hz: {rate_hz:g}\n  enable: rail_exit\n  disable: apogee\n  schedule: {schedule_path}\n")


def with_controller_section(text: str, snippet: str) -> str:
    """The rocket-file ``text`` with its top-level ``controller:`` block replaced by ``snippet`` (or added at the end).

    The block runs from the ``controller:`` line to the next line that starts a top-level key or comment.
    """
    import re

    lines = text.splitlines(keepends=True)
    start = next((i for i, ln in enumerate(lines) if re.match(r"^controller\s*:", ln)), None)
    if start is None:
        return text + ("" if text.endswith("\n") else "\n") + "\n" + snippet
    end = start + 1
    while end < len(lines) and (lines[end].strip() == "" or lines[end][:1] in (" ", "\t")):
        end += 1
    return "".join(lines[:start]) + snippet + ("\n" if end < len(lines) else "") + "".join(lines[end:])


def write_controller(rocket_path, schedule_path) -> None:
    """Put the scheduled controller that flies ``schedule_path`` into the rocket file (checked, then atomically)."""
    import os
    from pathlib import Path

    from ..config.loader import parse_rocket_text
    from ..outputs import write_text_atomic
    from ..textfile import read_user_text

    rocket_path = Path(rocket_path)
    rel = os.path.relpath(Path(schedule_path).resolve(), rocket_path.resolve().parent)
    text = with_controller_section(read_user_text(rocket_path, "rocket file"), controller_snippet(rel))
    parse_rocket_text(text, rocket_path)            # the edited file must still be a valid rocket file
    write_text_atomic(rocket_path, text, "--write")


def write_design(result: DesignResult, stage, plots: bool = False) -> list:
    """Write the reference (Parquet and CSV), ``schedule.json``, ``summary.json``, the snippet and plots into ``stage``."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from ..jsonsafe import dumps
    from .model import STATE_NAMES

    written = []
    ref = result.reference
    cols = {"time_s": ref["t"]}
    units = {"s": "m", "h": "m_asl", "u": "mps", "v": "mps", "theta": "rad", "r": "radps", "m": "kg"}
    for i, n in enumerate(STATE_NAMES):
        cols[f"{n}_{units[n]}"] = ref["x"][:, i]
    cols.update({"yaw_command_rad": ref["u"], "alpha_rad": ref["alpha"], "dynamic_pressure_pa": ref["qbar"],
                 "thrust_n": ref["thrust"], "accumulated_velocity_mps": ref["accumulated_velocity"],
                 "velocity_fraction": ref["velocity_fraction"]})
    table = pa.table({k: np.asarray(v, float) for k, v in cols.items()})
    pq.write_table(table, stage / "reference.parquet")
    header = ",".join(cols)
    data = np.column_stack([np.asarray(v, float) for v in cols.values()])
    np.savetxt(stage / "reference.csv", data, delimiter=",", header=header, comments="", fmt="%.10g")
    written += [stage / "reference.parquet", stage / "reference.csv"]
    (stage / "schedule.json").write_text(dumps(schedule_document(result, getattr(result, "roll_gains", None)),
                                               indent=1) + "\n")
    (stage / "summary.json").write_text(dumps(result.summary(), indent=2) + "\n")
    (stage / "controller.yaml").write_text(controller_snippet("schedule.json"))
    written += [stage / "schedule.json", stage / "summary.json", stage / "controller.yaml"]
    if plots:
        from .plots import plot_design

        written += plot_design(result, stage)
    return written


def write_last_iterate(collocation, stage) -> list:
    """The last iterate of a failed solve: node times, states and controls (CSV)."""
    from .model import STATE_NAMES

    c = collocation
    data = np.column_stack([c.t_nodes, c.x_nodes, c.u_nodes])
    np.savetxt(stage / "last_iterate.csv", data, delimiter=",", header=",".join(("time_s",) + STATE_NAMES +
                                                                              ("yaw_command_rad",)),
               comments="", fmt="%.10g")
    return [stage / "last_iterate.csv"]
