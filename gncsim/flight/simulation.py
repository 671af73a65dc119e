"""The flight loop: the compiled plant stepped between flight-software samples.

:func:`simulate` runs a :class:`~gncsim.flight.plant.Plant` (a batch of
flights) from ignition to landing. Without flight software the plant runs
in one compiled call. With it, the loop advances every flight to the next
sample instant of any component, then runs the components that are due,
vectorised over the batch: sensors, navigation, controller, actuators
(paper Fig. 1, section VI.A). Fin deflections are held between samples.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..dynamics import kernel as K
from ..dynamics import layout as L
from ..gnc.interfaces import FlightSoftware, TruthNavigation
from .log import BatchResult
from .plant import Plant
from .truth import truth_sample

__all__ = ["simulate", "truth_sample"]


def _rows_needed(plant: Plant, log_interval: float) -> int:
    ix = L.param_index
    p = plant.params
    dt = max(float(np.min(p[:, ix("dt")])), 1e-4)
    dtd = max(float(np.min(p[:, ix("dt_descent")])), dt)
    t_max = float(np.max(p[:, ix("t_max")]))
    step = max(log_interval, dt)
    # ascent at dt, descent at dt_descent; bounded by the time limit
    ascent = min(t_max, 120.0) / step
    descent = t_max / max(log_interval, dtd)
    return int(ascent + descent) + 64


def simulate(plant: Plant, software: FlightSoftware | None = None, *, log: bool = True,
             log_interval: float | None = None, t_end: float | None = None) -> BatchResult:
    """Fly every flight of ``plant`` from ignition to landing.

    Parameters
    ----------
    plant : Plant
        The batch to fly.
    software : FlightSoftware, optional
        Sensors, navigation, controller and actuators. Default: none (truth
        navigation, no control).
    log : bool
        Keep the time history (set False for large Monte Carlo batches).
    log_interval : float, optional
        Minimum time between log rows, s. Default: the model's setting.
    t_end : float, optional
        Stop every flight at this time even if it has not landed.

    Returns
    -------
    BatchResult
        Events, summaries and (if ``log``) the time history of every flight.
    """
    software = software or FlightSoftware()
    states, phases, aux, events = plant.initial_state()
    n = plant.n
    deltas = np.zeros((n, max(plant.n_fins, 1)))
    actuator_fm = np.zeros((n, 6))
    if log_interval is None:
        log_interval = plant.model.settings.log_interval
    rows = _rows_needed(plant, log_interval) if log else 0
    logbuf = np.zeros((n, rows, L.N_LOG))
    log_n = np.zeros(n, dtype=np.int64)
    t_stop = float(np.max(plant.params[:, L.param_index("t_max")])) if t_end is None else float(t_end)

    tables = plant.tables

    def run_to(t_target):
        return K.advance(t_target, states, phases, aux, events, plant.params, tables, deltas, actuator_fm,
                         logbuf, log_n, float(log_interval))

    if software.is_passive and isinstance(software.navigation, TruthNavigation):
        run_to(t_stop)
    else:
        comps = software.components()
        periods = [1.0 / c.rate_hz for _, c in comps]
        counts = [0] * len(comps)
        estimate = None
        commands = None
        measurements: dict[str, np.ndarray] = {}
        t = 0.0
        while True:
            due = [k for k in range(len(comps)) if counts[k] * periods[k] <= t + 1e-9]
            if due:
                truth = truth_sample(plant, t, states, phases, aux, deltas, actuator_fm)
                for k in due:
                    name, comp = comps[k]
                    counts[k] += 1
                    if name.startswith("sensor:"):
                        measurements[name[7:]] = comp.measure(truth)
                        out = measurements[name[7:]]
                    elif name == "navigation":
                        estimate = comp.update(t, measurements, truth)
                        out = estimate
                    elif name == "controller":
                        commands = comp.command(t, estimate if estimate is not None else truth.state)
                        out = commands
                    else:
                        cmd = commands if commands is not None else np.zeros((n, plant.n_fins))
                        deltas[:, :plant.n_fins] = comp.deflections(t, cmd)
                        # no deflection once a flight is under its parachute or down
                        deltas[phases >= L.DESCENT] = 0.0
                        out = deltas.copy()
                    if software.record:
                        software.records.setdefault(name, []).append((t, np.array(out, copy=True)))
            t_next = min(counts[k] * periods[k] for k in range(len(comps)))
            t_next = min(t_next, t_stop)
            running = run_to(t_next)
            t = t_next
            if running == 0 or t >= t_stop - 1e-12:
                break
    return BatchResult(plant=plant, states=states, phases=phases, events=events,
                       log=logbuf, log_rows=log_n)
