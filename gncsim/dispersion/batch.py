"""One batch of samples through the batch-first core.

:func:`evaluate_batch` turns sampled values into parameter rows (rebuilding
the geometry and aerodynamic tables from the edited rocket file for file
parameters, see :mod:`.parameters`; row parameters go through the parameter
table, :func:`gncsim.flight.parameters.apply_values`), groups the samples that
can share a plant (:meth:`~gncsim.flight.plant.Plant.batch_key`; each keeps its
own row, table set and fin cant) into one :class:`~gncsim.flight.plant.Plant`,
flies each group with one :func:`~gncsim.flight.simulation.simulate` call, and
returns the results as columns. A rocket with sensors, navigation, a controller or actuators
flies them (:mod:`.software`): one flight software per plant, each flight with its own
sensor-noise seed and its own values of the dispersed flight-software fields. A sample that cannot
be built or that fails in flight is recorded with its reason; it never stops the others.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from pydantic import ValidationError

from ..build import build_model
from ..config.loader import LoadedRocket, check_consistency
from ..config.paths import set_value_at
from ..config.schema import RocketFile
from ..errors import GncsimInputError
from ..flight.log import SUMMARY_KEYS, FlightLog
from ..flight.parameters import apply_values, pack_params
from ..flight.plant import Plant
from ..flight.passive import build_compiled_plant, fly_passive
from .software import (batch_flight_software, block_metrics, check_software_values, has_flight_software,
                       metric_columns)

__all__ = ["OUTCOME_KEYS", "evaluate_batch", "fly_logged", "prepare_compiled_plant"]

#: Numeric outcomes recorded for every sample (the ``fly --json`` keys plus a few more).
OUTCOME_KEYS = SUMMARY_KEYS + ("max_dynamic_pressure_pa", "burnout_altitude_m", "apogee_east_m", "apogee_north_m",
                               "landing_vertical_speed_mps", "end_time_s")



def _edited_model(study, edits: dict):
    """The model of the rocket file with ``edits`` (path → value) applied.

    Only what the edited fields reach is rebuilt: the thrust curve, the drag curves and the atmosphere come from
    the study's cache (:func:`gncsim.build.build_model`), so a geometry sample costs its geometry and its
    aerodynamic tables.
    """
    data = study.loaded.config.model_dump()
    for path, value in edits.items():
        set_value_at(data, path, float(value))
    try:
        cfg = RocketFile.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        raise GncsimInputError(f"{'.'.join(str(p) for p in err['loc'])}: {err['msg']}") from None
    loaded = LoadedRocket(cfg, study.loaded.path, study.loaded.lines)
    check_consistency(loaded, check_files=False)
    return build_model(loaded, cache=study._cache.setdefault("components", {}))


def _nominal(study):
    c = study._cache
    if "row" not in c:
        c["row"] = pack_params(study.model)
        c["atmospheres"] = {}
        c["key"] = Plant.batch_key(study.model, c["atmospheres"])
    return c["row"], c["key"]


def _template(study) -> Plant:
    """The nominal plant of one flight, built once per study (its per-flight arrays repeat for a batch)."""
    c = study._cache
    if "template" not in c:
        c["template"] = Plant.from_model(study.model, 1)
    return c["template"]


def prepare_compiled_plant(study) -> None:
    """Build, before the workers start, the plant compiled ahead of time that the passive batches of ``study`` fly.

    A worker never builds it (:func:`~gncsim.flight.passive.fly_passive` with ``build=False``, so that no worker
    waits for another's build); without it each worker pays numba's start-up, about a second. The build
    happens once per installation and sources (:mod:`gncsim.dynamics.aot`); a rocket with flight software
    (numba's JIT) needs nothing.
    """
    if not has_flight_software(study.loaded):
        build_compiled_plant(_template(study))


def _prepare(study, values: np.ndarray, seeds: np.ndarray):
    """Plants and per-sample failure reasons for a batch.

    Samples whose models share what a plant shares (:meth:`Plant.batch_key`: thrust curve, atmosphere, table
    grids, fin layout) fly in one plant, each with its own parameter row and, when its geometry was
    dispersed, its own aerodynamic table set and fin cant (:meth:`Plant.from_models`).
    """
    row0, key0 = _nominal(study)
    memo = study._cache["atmospheres"]
    m = values.shape[0]
    reasons = [""] * m
    rows = np.tile(row0, (m, 1))
    groups: dict[tuple, list[tuple[int, object]]] = {}
    params = study.parameters
    file_cols = [j for j, p in enumerate(params) if p.parameter.kind == "file"]
    for i in range(m):
        bad = [p.name for j, p in enumerate(params) if not p.parameter.interval.contains(float(values[i, j]))]
        if bad:
            j = study.names.index(bad[0])
            reasons[i] = (f"{bad[0]} = {values[i, j]:.6g} is outside its valid values "
                          f"({params[j].parameter.interval.describe()})")
            continue
        model_i, key = study.model, key0
        if file_cols:
            edits = {params[j].parameter.path: values[i, j] for j in file_cols}
            try:
                model_i = _edited_model(study, edits)
                key = Plant.batch_key(model_i, memo)
            except GncsimInputError as exc:
                reasons[i] = f"rocket file with the sampled values is invalid: {exc.message}"
                continue
            except Exception as exc:  # a builder failure on a sampled geometry
                reasons[i] = f"model could not be built: {type(exc).__name__}: {exc}"
                continue
            rows[i] = pack_params(model_i)
        problem = check_software_values(study, values[i])
        if problem:
            reasons[i] = f"flight software with the sampled values is invalid: {problem}"
            continue
        row_values = {p.name: float(values[i, j]) for j, p in enumerate(params) if p.parameter.kind == "row"}
        problem = apply_values(rows[i], row_values, model_i)
        if problem:
            reasons[i] = problem
            continue
        groups.setdefault(key, []).append((i, model_i))
    plants = []
    for entries in groups.values():
        members = [i for i, _ in entries]
        models = [mdl for _, mdl in entries]
        flight_seeds = [int(s) for s in seeds[members]]
        if all(mdl is study.model for mdl in models):
            plant = replace(_template(study), params=np.ascontiguousarray(rows[members]))
            plant.draw_turbulence(flight_seeds)  # once, for the sampled rows
        else:
            plant = Plant.from_models(models, flight_seeds, params=rows[members])
        plants.append((plant, members, models[0]))
    return plants, reasons


def _fly(study, plant, members, model, values, seeds, reasons, log):
    """Fly one plant with its flight software; ``[(result, software, k, i)]`` for each flight k (sample i)."""
    try:
        software = batch_flight_software(study, model, values[members], seeds[members])
    except Exception as exc:
        for i in members:
            reasons[i] = f"flight software could not be built: {type(exc).__name__}: {exc}"
        return []
    try:
        if software is None:  # the plant compiled ahead of time when it is built (numba's JIT otherwise)
            res = fly_passive(plant, log=log, log_interval=1.0 if log else None, build=False)
        else:
            from ..flight.simulation import simulate

            res = simulate(plant, software, log=log, log_interval=1.0 if log else None)
    except Exception as exc:
        if len(members) == 1:
            reasons[members[0]] = f"simulation error: {type(exc).__name__}: {exc}"
            return []
        results = []
        for k, i in enumerate(members):
            results += _fly(study, plant.select([k]), [i], model, values, seeds, reasons, log)
        return results
    return [(res, software, k, i) for k, i in enumerate(members)]


def evaluate_batch(study, indices, values: np.ndarray, seeds) -> dict[str, np.ndarray]:
    """Fly samples ``indices`` with design ``values`` (one row per sample) and turbulence ``seeds``.

    Parameters
    ----------
    study : Study
        The rocket and its uncertain parameters.
    indices : array of int
        Sample indices (stored as the ``sample`` column).
    values : ndarray (m, d)
        Values of ``study.parameters``, one row per sample.
    seeds : array of int
        Turbulence seed of each sample.

    Returns
    -------
    dict of ndarray
        Columns ``sample``, one per parameter, ``turbulence_seed``, ``status`` ('ok' or 'failed'),
        ``reason``, every :data:`OUTCOME_KEYS` and the flight-software blocks' metrics
        ``<block>.<key>`` (contract C1, :func:`~.software.metric_columns`) (NaN where undefined).
    """
    indices = np.asarray(indices, dtype=np.int64)
    values = np.asarray(values, dtype=float).reshape(len(indices), len(study.parameters))
    seeds = np.asarray(seeds, dtype=np.int64)
    m = len(indices)
    out = {k: np.full(m, np.nan) for k in OUTCOME_KEYS + tuple(metric_columns(study))}
    plants, reasons = _prepare(study, values, seeds)
    for plant, members, model in plants:
        for res, software, k, i in _fly(study, plant, members, model, values, seeds, reasons, log=False):
            s = res.summary(k)
            for key in OUTCOME_KEYS:
                v = s.get(key)
                out[key][i] = math.nan if v is None else float(v)
            for key, v in block_metrics(software, k).items():
                if key in out:
                    out[key][i] = v
            if s["status"] != "ok":
                reasons[i] = s["reason"] or "failed"
    cols: dict[str, np.ndarray] = {"sample": indices}
    for j, name in enumerate(study.names):
        cols[name] = values[:, j].copy()
    cols["turbulence_seed"] = seeds.copy()
    cols["status"] = np.array(["failed" if r else "ok" for r in reasons], dtype=object)
    cols["reason"] = np.array(reasons, dtype=object)
    cols.update(out)
    return cols


def fly_logged(study, indices, values: np.ndarray, seeds) -> dict[int, FlightLog]:
    """Time histories (one row per second and at events) of the given samples, for trajectory plots."""
    indices = np.asarray(indices, dtype=np.int64)
    values = np.asarray(values, dtype=float).reshape(len(indices), len(study.parameters))
    seeds = np.asarray(seeds, dtype=np.int64)
    plants, reasons = _prepare(study, values, seeds)
    logs = {}
    for plant, members, model in plants:
        for res, _, k, i in _fly(study, plant, members, model, values, seeds, reasons, log=True):
            logs[int(indices[i])] = res.flight_log(k)
    return logs
