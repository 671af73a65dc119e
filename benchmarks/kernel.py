"""Where the time of one Calisto flight goes, piece by piece of the compiled plant.

Prints, as medians on this machine (named in the header), the cost of:

* one derivative evaluation (eqs. (1)–(5) with the forces of eqs. (14)–(16)) in each phase;
* one RK4 step in each phase (rail, powered, coast, descent);
* the event machinery: detection on every step, and locating an apogee and a landing inside a step;
* one log row, and one running-maxima update;
* loading the rocket file and building the plant (Python);
* the flight-software loop per sample, for a batch of 1 and of 1000 flights (plant advance
  between samples, the compiled truth and the blocks), and its share outside the plant;
* the whole flight in process, without and with the log.

The compiled functions are called from compiled loops (the loops are compiled here, once),
so the figures are the kernel's cost and not Python's call overhead. The states are taken
from a real Calisto flight at a time inside each phase. The benchmark changes no setting:
it prints the apogee and landing point of the default flight and their change against the
same flight flown by :func:`gncsim.flight.simulation.simulate` (zero unless something is wrong).

With ``--baseline DIR`` (a checkout of another commit, e.g. ``git worktree add /tmp/base 9f2793b``)
every figure is measured in fresh processes for both trees, alternated ``--rounds`` times, and
printed before/after with the ratio; the summary values of the default flight (apogee, landing
point, event times) must agree to 1e-6 relative, or the benchmark fails.

Run: ``python benchmarks/kernel.py [--repeat N] [--batch N] [--baseline DIR [--rounds N]]``.
"""

from __future__ import annotations

import argparse
import inspect
import json
import os
import subprocess
import sys
import platform
import statistics
import time
from pathlib import Path

import numpy as np
from numba import njit

ROOT = Path(__file__).resolve().parents[1]
ROCKET = ROOT / "rockets" / "calisto.yaml"


def machine() -> str:
    """CPU model, core count, OS and Python of this machine."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (f"{platform.node()}: {cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}, "
            f"Python {platform.python_version()}")


def median_time(fn, repeat: int) -> float:
    """Median CPU time of ``fn()`` over ``repeat`` calls, s (steadier than wall time on a loaded machine)."""
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        times.append(time.process_time() - t0)
    return statistics.median(times)


def make_loops():
    """Compiled loops that call each kernel piece ``n`` times (compiled on first use)."""
    from gncsim.dynamics import kernel as K
    from gncsim.dynamics.events import detect_event, locate
    from gncsim.dynamics.record import log_row, update_maxima

    @njit
    def derivatives_loop(n, t, x, phase, aux, prm, tab, delta, act, dx, diag):
        s = 0.0
        for _ in range(n):
            K.derivatives(t, x, phase, aux, prm, tab, delta, act, dx, diag)
            s += dx[3]
        return s

    @njit
    def rk4_loop(n, t, x, h, phase, aux, prm, tab, delta, act, out, diag):
        s = 0.0
        for _ in range(n):
            K.rk4_step(t, x, h, phase, aux, prm, tab, delta, act, out, diag)
            s += out[0]
        return s

    @njit
    def detect_loop(n, phase, x, x_new, prm, aux):
        s = 0
        for _ in range(n):
            kind, value = detect_event(phase, x, x_new, prm, aux)
            s += kind
        return s

    if len(inspect.signature(locate.py_func).parameters) == 14:  # the RK4 scratch is an argument
        @njit
        def locate_loop(n, kind, value, t, x, h, phase, prm, aux, tab, delta, act, out, diag):
            s = 0.0
            work = np.empty((6, 21))
            for _ in range(n):
                s += locate(kind, value, t, x, h, phase, prm, aux, tab, delta, act, out, diag, work)
            return s
    else:
        @njit
        def locate_loop(n, kind, value, t, x, h, phase, prm, aux, tab, delta, act, out, diag):
            s = 0.0
            for _ in range(n):
                s += locate(kind, value, t, x, h, phase, prm, aux, tab, delta, act, out, diag)
            return s

    @njit
    def log_loop(n, log, t, x, phase, prm, diag, three_dof):
        s = 0
        for _ in range(n):
            s += log_row(log, 0, t, x, phase, prm, diag, three_dof)
        return s

    @njit
    def maxima_loop(n, ev, phase, diag, x_new, t_new, aux):
        s = 0.0
        for _ in range(n):
            s += update_maxima(ev, phase, diag, x_new, t_new, aux)
        return s

    return derivatives_loop, rk4_loop, detect_loop, locate_loop, log_loop, maxima_loop


def per_call(loop, args, n: int, repeat: int) -> float:
    """Median cost of one call inside ``loop``, µs."""
    loop(1, *args)  # compile
    return 1e6 * median_time(lambda: loop(n, *args), repeat) / n


def state_at(plant, t):
    """State, phase and bookkeeping of flight 0 of ``plant`` flown to time ``t``."""
    from gncsim.dynamics import kernel as K
    from gncsim.dynamics import layout as L

    states, phases, aux, events = plant.initial_state()
    n = plant.n
    deltas = np.zeros((n, max(plant.n_fins, 1)))
    fm = np.zeros((n, 6))
    log = np.zeros((n, 0, L.N_LOG))
    K.advance(t, states, phases, aux, events, plant.params, plant.tables, deltas, fm, log,
              np.zeros(n, dtype=np.int64), 0.0)
    return states[0].copy(), int(phases[0]), aux[0].copy(), events[0].copy(), deltas[0].copy(), fm[0].copy()


def software(n_fins: int, rate_hz: float):
    """A closed loop at ``rate_hz``: truth navigation, fixed (zero) deflections, ideal fins."""
    from gncsim.gnc.blocks import FixedDeflection, IdealFinActuator, TruthNavigation
    from gncsim.gnc.software import FlightSoftware

    return FlightSoftware([TruthNavigation(rate_hz=rate_hz),
                           FixedDeflection(rate_hz=rate_hz, deflections=np.zeros(n_fins)),
                           IdealFinActuator(rate_hz=rate_hz, n_fins=n_fins)])


def measure(args) -> dict:
    """Every figure of this benchmark for the ``gncsim`` on the path: ``{"rows": [(section, what, value, unit)], "summary": {...}}``."""
    from gncsim.build import build_plant, load_model
    from gncsim.dynamics import kernel as K
    from gncsim.dynamics import layout as L
    from gncsim.dynamics.events import EVENT_APOGEE, EVENT_LANDING, EVENT_NONE, detect_event
    from gncsim.flight.simulation import simulate

    model = load_model(ROCKET)
    plant = build_plant(model)
    result = simulate(plant, log=False)  # warm-up: compiles or loads the cache
    s = result.summary()
    rep, calls = args.repeat, args.calls
    derivatives_loop, rk4_loop, detect_loop, locate_loop, log_loop, maxima_loop = make_loops()
    tab = plant.flight_tables(0)
    prm = plant.params[0]
    dt = float(prm[L.param_index("dt")])
    dtd = float(prm[L.param_index("dt_descent")])
    dx = np.empty(14)
    out = np.empty(14)
    diag = np.empty(K.N_DIAG)

    rows = []  # (what, µs)
    names = {L.RAIL: "rail", L.POWERED: "powered", L.COAST: "coast", L.DESCENT: "descent"}
    t_apogee = s["apogee_time_s"]
    samples = {L.RAIL: 0.1, L.POWERED: 1.5, L.COAST: 0.5 * (s["burnout_time_s"] + t_apogee),
               L.DESCENT: 0.5 * (t_apogee + s["landing_time_s"])}
    for want, t in samples.items():
        x, phase, aux, ev, delta, act = state_at(plant, t)
        if phase != want:
            raise SystemExit(f"flight is in phase {phase} at t = {t} s, expected {want}")
        h = dtd if phase == L.DESCENT else dt
        rows.append((f"derivatives, {names[phase]}",
                     per_call(derivatives_loop, (t, x, phase, aux, prm, tab, delta, act, dx, diag), calls, rep)))
        rows.append((f"RK4 step, {names[phase]} (h = {h:g} s)",
                     per_call(rk4_loop, (t, x, h, phase, aux, prm, tab, delta, act, out, diag), calls, rep)))
        if phase == L.COAST:
            K.rk4_step(t, x, h, phase, aux, prm, tab, delta, act, out, diag)
            rows.append(("event detection, every step",
                         per_call(detect_loop, (phase, x, out.copy(), prm, aux), calls, rep)))
            rows.append(("running maxima, every step",
                         per_call(maxima_loop, (ev.copy(), phase, diag.copy(), out.copy(), t + h, aux), calls, rep)))
            log = np.zeros((1, L.N_LOG))
            rows.append(("log row, 6-DOF", per_call(log_loop, (log, t, x, phase, prm, diag, False), calls, rep)))

    # locating apogee and landing inside the step that crosses them
    for kind, t_event, label in ((EVENT_APOGEE, t_apogee, "locate apogee in its step"),
                                 (EVENT_LANDING, s["landing_time_s"], "locate landing in its step")):
        h = dt if kind == EVENT_APOGEE else dtd
        x, phase, aux, ev, delta, act = state_at(plant, t_event - 0.5 * h)
        t = float(aux[K.A_T])
        K.rk4_step(t, x, h, phase, aux, prm, tab, delta, act, out, diag)
        found, value = detect_event(phase, x, out, prm, aux)
        if found != kind:
            raise SystemExit(f"no event {kind} in the step at t = {t} s (found {found})")
        rows.append((label, per_call(locate_loop, (kind, value, t, x, h, phase, prm, aux, tab, delta, act,
                                                   out, diag), max(calls // 10, 10), rep)))
    assert EVENT_NONE == 0

    # the kernel's own loop (the scratch reused between steps): ascent and descent of the default flight
    for label, (t0, t1) in (("advance, ascent, per step", (0.5, 0.9 * t_apogee)),
                            ("advance, descent, per step", (t_apogee + 15.0, s["landing_time_s"] - 1.0))):
        timed = [advance_steps(plant, t0, t1) for _ in range(rep)]
        rows.append((label, 1e6 * statistics.median(c for c, _ in timed) / timed[0][1]))
    out_rows = [("compiled piece (Calisto, one flight)", what, us, "µs") for what, us in rows]

    t_load = median_time(lambda: load_model(ROCKET), max(3, rep // 3))
    t_build = median_time(lambda: build_plant(model), rep)
    t_nolog = median_time(lambda: simulate(build_plant(model), log=False), rep)
    t_log = median_time(lambda: simulate(build_plant(model)), rep)
    sec = "Python and whole flights"
    out_rows += [(sec, "load the rocket file + build the model", 1e3 * t_load, "ms"),
                 (sec, "build the plant (1 flight)", 1e3 * t_build, "ms"),
                 (sec, "flight in process, no log", 1e3 * t_nolog, "ms"),
                 (sec, "flight in process, with log", 1e3 * t_log, "ms")]

    # the flight-software loop: same plant with and without a 100 Hz closed loop, over the first 2 s
    n_fins = plant.n_fins
    rate, t_end = 100.0, 2.0
    n_samples = int(round(rate * t_end)) + 1
    sec = "flight-software loop, 100 Hz, first 2 s, per sample"
    for n in (1, args.batch):
        big = build_plant(model, n)
        sw = software(n_fins, rate)
        simulate(big, sw, log=False, t_end=t_end)  # warm-up
        r = rep if n == 1 else 3
        t_sw = median_time(lambda: simulate(big, sw, log=False, t_end=t_end), r)
        t_pass = median_time(lambda: simulate(big, log=False, t_end=t_end), r)
        out_rows.append((sec, f"batch of {n}: whole loop", 1e6 * t_sw / n_samples, "µs"))
        out_rows.append((sec, f"batch of {n}: outside the plant, per flight", 1e6 * (t_sw - t_pass) / n_samples / n, "µs"))

    keys = [k for k, v in s.items() if isinstance(v, float) and k.endswith(("_m", "_s", "_mps"))]
    return {"rows": out_rows, "summary": {k: s[k] for k in keys}}


def advance_steps(plant, t0: float, t1: float) -> tuple[float, float]:
    """CPU time (s) and steps of :func:`~gncsim.dynamics.kernel.advance` from ``t0`` to ``t1`` (flown to ``t0`` untimed)."""
    from gncsim.dynamics import kernel as K
    from gncsim.dynamics import layout as L

    states, phases, aux, events = plant.initial_state()
    n = plant.n
    deltas = np.zeros((n, max(plant.n_fins, 1)))
    fm = np.zeros((n, 6))
    log = np.zeros((n, 0, L.N_LOG))
    log_n = np.zeros(n, dtype=np.int64)
    K.advance(t0, states, phases, aux, events, plant.params, plant.tables, deltas, fm, log, log_n, 0.0)
    before = aux[0, K.A_STEPS]
    c0 = time.process_time()
    K.advance(t1, states, phases, aux, events, plant.params, plant.tables, deltas, fm, log, log_n, 0.0)
    return time.process_time() - c0, float(aux[0, K.A_STEPS] - before)


def run_child(tree: Path, args) -> dict:
    """:func:`measure` in a fresh interpreter importing ``gncsim`` from ``tree``."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    cmd = [sys.executable, str(Path(__file__).resolve()), "--child", "--repeat", str(args.repeat), "--calls",
           str(args.calls), "--batch", str(args.batch)]
    out = subprocess.run(cmd, env=env, cwd=tree, capture_output=True, text=True, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=15, help="timed repeats per figure (median)")
    ap.add_argument("--calls", type=int, default=2000, help="calls per timed repeat of a compiled piece")
    ap.add_argument("--batch", type=int, default=1000, help="large batch of the flight-software figure")
    ap.add_argument("--baseline", type=Path, help="a checkout of an earlier gncsim: figures before/after, alternated")
    ap.add_argument("--rounds", type=int, default=2, help="alternated runs per tree with --baseline (median)")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        print(json.dumps(measure(args)))
        return
    print(f"machine: {machine()}  (CPU-time medians; the machine may be shared)")
    trees = [("after", ROOT)] + ([("before", args.baseline.resolve())] if args.baseline else [])
    runs = {name: [] for name, _ in trees}
    for r in range(args.rounds if args.baseline else 1):
        for name, tree in (trees if r % 2 == 0 else trees[::-1]):
            runs[name].append(run_child(tree, args))
    med = {name: {(r[0], r[1]): statistics.median(run["rows"][k][2] for run in rs) for k, r in enumerate(rs[0]["rows"])}
           for name, rs in runs.items()}
    section = None
    for sec, what, _, unit in runs["after"][0]["rows"]:
        if sec != section:
            section = sec
            head = f"{'before':>10s} {'after':>10s} {'ratio':>7s}" if args.baseline else f"{'median':>10s}"
            print(f"\n{sec:52s} {head}")
        after = med["after"][(sec, what)]
        if args.baseline:
            before = med["before"].get((sec, what), float("nan"))
            print(f"{what:52s} {before:8.2f}{unit:2s} {after:8.2f}{unit:2s} {before / after:6.2f}×")
        else:
            print(f"{what:52s} {after:8.2f} {unit}")
    summary = runs["after"][0]["summary"]
    print("\naccuracy: this benchmark changes no setting (default dt, dt_descent)")
    if args.baseline:
        ref = runs["before"][0]["summary"]
        worst = 0.0
        for key in ("apogee_m", "apogee_time_s", "landing_east_m", "landing_north_m", "landing_time_s",
                    "rail_exit_time_s", "burnout_time_s"):
            change = summary[key] - ref[key]
            rel = abs(change) / max(abs(ref[key]), 1.0)
            worst = max(worst, rel)
            print(f"  {key:18s} before {ref[key]:12.6f}  after {summary[key]:12.6f}  change {change:+.1e}")
        for key in ref:
            if key in summary:
                worst = max(worst, abs(summary[key] - ref[key]) / max(abs(ref[key]), 1.0))
        print(f"  largest relative change over {len(ref)} summary values: {worst:.1e} (limit 1e-6)")
        assert worst <= 1e-6, "the kernel's results moved"
    else:
        for key in ("apogee_m", "landing_east_m", "landing_north_m"):
            print(f"  {key:16s} {summary[key]:12.4f}")


if __name__ == "__main__":
    main()
