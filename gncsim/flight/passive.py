"""A batch without flight software flown in one call of the plant compiled ahead of time (numba not imported).

:func:`fly_passive` does what :func:`gncsim.flight.simulation.simulate` does when there is no flight
software (one :func:`gncsim.dynamics.kernel.advance` call from ignition to the end, zero plant
inputs), with the same buffers and the same result, bit for bit; the call goes to the extension
module of :mod:`gncsim.dynamics.aot` when it can be had, so ``gncsim fly`` of such a rocket imports
neither numba nor the flight-software packages. Without the module it is numba's JIT, as in
``simulate``.
"""

from __future__ import annotations

import numpy as np

from ..dynamics import layout as L
from ..dynamics.aot import advance_function
from .log import BatchResult
from .plant import Plant

__all__ = ["rows_needed", "flight_buffers", "fly_passive", "build_compiled_plant"]


def rows_needed(plant: Plant, log_interval: float) -> int:
    """Rows of the log buffer a flight of ``plant`` can fill (the bound ``simulate`` allocates)."""
    ix = L.param_index
    p = plant.params
    dt = max(float(np.min(p[:, ix("dt")])), 1e-4)
    dtd = max(float(np.min(p[:, ix("dt_descent")])), dt)
    t_max = float(np.max(p[:, ix("t_max")]))
    step = max(log_interval, dt)
    # ascent at dt, descent at dt_descent; bounded by the time limit
    ascent = min(t_max, 120.0) / step
    descent = t_max / max(log_interval, dtd)
    rate = float(np.max(p[:, ix("altimeter_rate")]))
    if rate > 0.0:  # the steps also end at every altimeter sample
        descent += t_max / max(log_interval, 1.0 / rate)
    return int(ascent + descent) + 64


def flight_buffers(plant: Plant, log: bool, log_interval: float | None, t_end: float | None) -> tuple:
    """What a flight of ``plant`` starts from: its initial state and log buffers, the log interval and the end time.

    Returns ``(states, phases, aux, events, logbuf, log_n, log_interval, t_stop)``, as
    :func:`fly_passive` and :func:`gncsim.flight.simulation.simulate` hand them to the plant
    (``log_interval`` default: the model's setting; ``t_stop`` default: the latest time limit of the batch).
    """
    states, phases, aux, events = plant.initial_state()
    if log_interval is None:
        log_interval = plant.model.settings.log_interval
    rows = rows_needed(plant, log_interval) if log else 0
    logbuf = np.zeros((plant.n, rows, L.N_LOG))
    log_n = np.zeros(plant.n, dtype=np.int64)
    t_stop = float(np.max(plant.params[:, L.param_index("t_max")])) if t_end is None else float(t_end)
    return states, phases, aux, events, logbuf, log_n, float(log_interval), t_stop


def fly_passive(plant: Plant, software=None, *, log: bool = True, log_interval: float | None = None,
                t_end: float | None = None, build: bool = True) -> BatchResult:
    """Fly every flight of ``plant``, without flight software, from ignition to landing.

    Parameters
    ----------
    plant : Plant
        The batch to fly.
    software : None
        Must be None (the parameter keeps :func:`~gncsim.flight.simulation.simulate`'s signature).
    log : bool
        Keep the time history.
    log_interval : float, optional
        Minimum time between log rows, s. Default: the model's setting.
    t_end : float, optional
        Stop every flight at this time even if it has not landed.
    build : bool
        Build the plant compiled ahead of time if it is not there yet (False: numba's JIT then).

    Returns
    -------
    BatchResult
        Events, summaries and (if ``log``) the time history of every flight.
    """
    if software is not None:
        raise ValueError("fly_passive flies without flight software; use gncsim.flight.simulation.simulate")
    states, phases, aux, events, logbuf, log_n, log_interval, t_stop = flight_buffers(plant, log, log_interval, t_end)
    args = _advance_arguments(plant, states, phases, aux, events, logbuf, log_n, log_interval, t_stop)
    advance_function(args, build=build)(*args)
    return BatchResult(plant=plant, states=states, phases=phases, events=events, log=logbuf, log_rows=log_n)


def build_compiled_plant(plant: Plant) -> None:
    """Build the plant compiled ahead of time for flights of ``plant``'s kind, if it is not there yet.

    What a Monte Carlo driver does before its workers start: a worker never builds the module
    (:func:`fly_passive` with ``build=False``), and without it every worker pays numba's start-up. Nothing
    is flown; with ``GNCSIM_AOT=0`` nothing is done. A build that fails says so once, as for a flight.

    Parameters
    ----------
    plant : Plant
        A batch of the flights to come (its argument types name the module).
    """
    from ..dynamics import aot

    if aot.disabled():
        return
    states, phases, aux, events, logbuf, log_n, log_interval, t_stop = flight_buffers(plant, False, None, None)
    advance_function(_advance_arguments(plant, states, phases, aux, events, logbuf, log_n, log_interval, t_stop),
                     build=True)


def _advance_arguments(plant, states, phases, aux, events, logbuf, log_n, log_interval, t_stop) -> tuple:
    """The arguments of the one :func:`gncsim.dynamics.kernel.advance` call of a passive flight of ``plant``."""
    n = plant.n
    return (t_stop, states, phases, aux, events, plant.params, plant.tables, np.zeros((n, max(plant.n_fins, 1))),
            np.zeros((n, 6)), logbuf, log_n, log_interval)
