"""The flight loop: the compiled plant stepped between flight-software samples.

:func:`simulate` runs a :class:`~gncsim.flight.plant.Plant` (a batch of
flights) from ignition to landing. Without flight software the plant runs
in one compiled call. With it, the loop advances every flight to the next
sample instant of any component, then runs the components that are due,
vectorised over the batch: sensors, navigation, controller, actuators
(paper Fig. 1, section VI.A). The plant's inputs (fin deflections and the
actuator force and moment) are held between samples; the mass an actuator expels (RCS gas)
is taken off the plant's mass state as it is used.

Under the parachute (the 3-DOF descent takes no input and has no attitude):
when the flight software keeps no records and no navigation block runs in
the descent, each flight, from the first sample instant it is under its
parachute, is flown to the end alone in one compiled call, so a flight's
result does not depend on the other flights of its batch. Otherwise, once
every flight is under its parachute, each block runs at its descent rate
(:func:`gncsim.gnc.software.descent_rate`: the IMU and the magnetometer stop,
GPS and barometer go on to landing).
"""

from __future__ import annotations

import gc

import numpy as np

from ..dynamics import kernel as K
from ..dynamics import layout as L
from ..gnc.software import FlightSoftware
from .log import BatchResult
from .passive import flight_buffers
from .plant import Plant
from .servo_stretch import ServoStretch
from .truth import N_TRUTH, advance_and_sample, entry_point, truth_from_block, truth_sample

__all__ = ["simulate"]


def _finish(plant: Plant, idx: np.ndarray, t_stop: float, states, phases, aux, events, deltas, logbuf, log_n,
            log_interval: float) -> None:
    """Fly flights ``idx`` of the batch alone to ``t_stop`` with zero plant inputs (their arrays updated in place)."""
    sub = plant.select(idx)
    st, ph, ax, ev = states[idx], phases[idx], aux[idx], events[idx]
    lg, ln = logbuf[idx], log_n[idx]
    K.advance(t_stop, st, ph, ax, ev, sub.params, sub.tables, np.zeros((idx.size, deltas.shape[1])),
              np.zeros((idx.size, 6)), lg, ln, log_interval)
    states[idx], phases[idx], aux[idx], events[idx] = st, ph, ax, ev
    logbuf[idx], log_n[idx] = lg, ln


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
    states, phases, aux, events, logbuf, log_n, log_interval, t_stop = flight_buffers(plant, log, log_interval, t_end)
    n = plant.n
    deltas = np.zeros((n, max(plant.n_fins, 1)))
    actuator_fm = np.zeros((n, 6))

    tables = plant.tables

    def run_to(t_target):
        return K.advance(t_target, states, phases, aux, events, plant.params, tables, deltas, actuator_fm,
                         logbuf, log_n, float(log_interval))

    if software.is_passive:
        run_to(t_stop)
        return BatchResult(plant=plant, states=states, phases=phases, events=events, log=logbuf, log_rows=log_n)
    # The loop allocates small objects (messages, records) at every sample and makes no reference cycles: the
    # cyclic garbage collector, which would walk every kept record again and again, waits until it is done.
    collect = gc.isenabled()
    gc.disable()
    try:
        _fly(plant, software, n, states, phases, aux, events, deltas, actuator_fm, logbuf, log_n,
             float(log_interval), t_stop, run_to)
    finally:
        if collect:
            gc.enable()
    return BatchResult(plant=plant, states=states, phases=phases, events=events, log=logbuf, log_rows=log_n)


def _fly(plant, software, n, states, phases, aux, events, deltas, actuator_fm, logbuf, log_n, log_interval, t_stop,
         run_to):
    """The flight-software loop of :func:`simulate` (arrays updated in place)."""
    tables = plant.tables
    loop = software.start(n)
    # Without records and with no navigation under the parachute, nothing the flight software produces in
    # the descent is kept: each flight, from the first sample instant it is under its parachute, is flown
    # to the end alone, in one compiled call, exactly as if it were the only flight of the batch.
    finish_alone = not software.record and not software.runs_under_parachute()
    acts_on_plant = software.acts_on_plant
    expels = software.expels_mass
    expelled = np.zeros(n)
    # per-panel loads (hinge moments, the deflections' force and moment): look-ups made only when messages are kept
    fin_loads = software.record and any(getattr(b, "needs_fin_loads", False) for b in software.blocks)
    # the instants at which only the fin servos run are flown in compiled runs where that is exactly this loop
    stretch = ServoStretch.for_loop(software, loop, fin_loads)
    finished = np.zeros(n, dtype=bool)
    descent = False
    t = 0.0
    block = None  # the truth block at t, computed with the plant's step to t (None: compute it when needed)
    step_and_sample = None
    params = plant.params
    while True:
        if block is None or fin_loads:
            truth = lambda: truth_sample(plant, t, states, phases, aux, deltas, actuator_fm,  # noqa: E731
                                         fin_loads)
        else:
            truth = lambda: truth_from_block(t, states, phases, block)  # noqa: E731
        ran = software.step(loop, t, truth)
        if ran and acts_on_plant:
            delta, fm = software.plant_inputs(loop, n, plant.n_fins)
            # nothing acts once a flight is under its parachute or down
            off = phases >= L.DESCENT
            if off.any():
                delta[off] = 0.0
                fm[off] = 0.0
            deltas[:] = delta
            actuator_fm[:] = fm
            if expels:
                # gas the actuators threw overboard leaves the mass state: CG and inertia follow, eqs. (17)–(18)
                used = software.expelled_mass(loop, n)
                states[:, 13] -= used - expelled
                expelled = used
        t_next = float(min(software.next_time(loop), t_stop))
        block = np.empty((n, N_TRUTH))
        if step_and_sample is None:  # resolved once: the arguments keep their types for the whole flight
            step_and_sample = entry_point(advance_and_sample, t_next, states, phases, aux, events, params, tables,
                                          deltas, actuator_fm, logbuf, log_n, log_interval, block)
        if stretch is not None and stretch.ready(t_next):
            t, running = stretch.run(t_next, t_stop, states, phases, aux, events, params, tables, deltas,
                                     actuator_fm, logbuf, log_n, log_interval, block)
        else:
            running = step_and_sample(t_next, states, phases, aux, events, params, tables, deltas, actuator_fm,
                                      logbuf, log_n, log_interval, block)
            t = t_next
        if running == 0 or t >= t_stop - 1e-12:
            break
        if phases[0] < L.DESCENT and n == 1:
            continue  # (the common case of a single flight on ascent, without the batch's reductions)
        under = phases >= L.DESCENT
        if finish_alone:
            new = under & ~finished
            if new.any():
                finished |= new
                software.release(np.flatnonzero(new))
                if np.all(finished):
                    deltas[:] = 0.0
                    actuator_fm[:] = 0.0
                    run_to(t_stop)
                    break
                _finish(plant, np.flatnonzero(new), t_stop, states, phases, aux, events, deltas, logbuf,
                        log_n, log_interval)
                block = None
        elif not descent and under.all():
            # every flight is under its parachute: the blocks go to their descent rates (IMU and
            # magnetometer stop, GPS and barometer go on), the plant inputs are zero
            descent = True
            deltas[:] = 0.0
            actuator_fm[:] = 0.0
            software.enter_descent(loop)
            block = None
            if software.next_time(loop) == np.inf:
                run_to(t_stop)
                break
