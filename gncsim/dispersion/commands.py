"""The ``gncsim montecarlo`` and ``gncsim sweep`` commands, as library functions.

The CLI calls :func:`montecarlo_command` and :func:`sweep_command` with its
options and exits with the status they return: 0 when done, 1 when a
``--require`` does not hold, 130 when interrupted. Input errors raise
:class:`~gncsim.errors.GncsimInputError` (the CLI prints them and exits with 2).
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

from ..analysis.statistics import summarize
from ..errors import GncsimInputError
from .batch import OUTCOME_KEYS, fly_logged
from .requirements import check_requirements, parse_requirement
from .runner import design, run_montecarlo
from .store import ResultStore
from .study import load_study
from .sweep import parse_sweep_param, run_sweep

__all__ = ["montecarlo_command", "sweep_command", "montecarlo_outputs", "TRAJECTORY_SUBSET"]

#: Samples whose 3-D trajectories are plotted.
TRAJECTORY_SUBSET = 30
_TABLE_OUTCOMES = ("apogee_m", "apogee_time_s", "max_speed_mps", "max_mach", "max_acceleration_mps2",
                   "rail_exit_speed_mps", "static_margin_rail_exit_cal", "landing_time_s", "landing_east_m",
                   "landing_north_m", "landing_radius_m")


def _clean(obj):
    """NaN/inf → None, numpy scalars → Python, so that the JSON is strict."""
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def montecarlo_outputs(run, *, plots: bool = True) -> dict:
    """Summary, ellipses, confidence intervals and plots of a run, written to its directory.

    Returns
    -------
    dict
        The summary (as ``--json`` prints it).
    """
    cols = {name: run.column(name) for name in run.table.column_names}
    summary = summarize(cols, OUTCOME_KEYS)
    summary = {"n": summary.pop("n"), "n_failed": summary.pop("n_failed"), "n_planned": run.n, "seed": run.seed,
               "sampling": run.study.sampling, "interrupted": run.interrupted, "directory": str(run.directory),
               "parameters": run.study.names, **summary}
    summary = _clean(summary)
    store = ResultStore.open(run.directory)
    store.write_json("summary.json", summary)
    if plots:
        from ..analysis.dispersion_plots import plot_apogee_histogram, plot_landing, plot_trajectories

        ok = cols["status"] == "ok"
        plot_landing(cols["landing_east_m"][ok], cols["landing_north_m"][ok], summary["landing_ellipses"],
                     run.directory / "landing_dispersion.png", title=f"{run.study.loaded.config.name}: landing "
                     f"dispersion ({int(ok.sum())} samples)")
        plot_apogee_histogram(cols["apogee_m"][ok], run.directory / "apogee_histogram.png",
                              title=f"{run.study.loaded.config.name}: apogee")
        subset = cols["sample"][ok][:TRAJECTORY_SUBSET]
        if subset.size:
            values, seeds = design(run.study, run.n, run.seed)
            logs = fly_logged(run.study, subset, values[subset], seeds[subset])
            plot_trajectories(logs, run.directory / "trajectories.png", title=run.study.loaded.config.name)
            _write_trajectories(run.directory / "trajectories.parquet", logs)
    return summary


def _write_trajectories(path: Path, logs: dict, step_s: float = 0.5) -> Path:
    """The plotted samples' trajectories (about one point per ``step_s``), for the report and KML."""
    import pyarrow.parquet as pq

    from .store import columns_to_table

    names = ("time_s", "x_east_m", "y_north_m", "z_asl_m", "altitude_agl_m")
    parts = {k: [] for k in ("sample", *names)}
    for sample, log in sorted(logs.items()):
        t = log["time_s"]
        keep = np.unique(np.concatenate([np.searchsorted(t, np.arange(t[0], t[-1], step_s)), [len(t) - 1]]))
        parts["sample"].append(np.full(keep.size, int(sample), dtype=np.int64))
        for k in names:
            parts[k].append(log[k][keep])
    table = columns_to_table({k: np.concatenate(v) for k, v in parts.items()})
    pq.write_table(table, path.with_suffix(".tmp"))
    path.with_suffix(".tmp").replace(path)
    return path


def _print_summary(summary: dict, console) -> None:
    from rich.table import Table

    t = Table(title=f"Monte Carlo: {summary['n']} samples, {summary['n_failed']} failed (seed {summary['seed']})")
    t.add_column("outcome")
    for k in ("mean", "std", "min", "p01", "p05", "p50", "p95", "p99", "max"):
        t.add_column(k, justify="right")
    fmt = lambda v: "—" if v is None else f"{v:.5g}"  # noqa: E731
    for name in _TABLE_OUTCOMES:
        s = summary.get(name)
        if s:
            t.add_row(name, *[fmt(s[k]) for k in ("mean", "std", "min", "p01", "p05", "p50", "p95", "p99", "max")])
    console.print(t)
    lvl = summary.get("confidence_level", 0.95)
    for name in ("apogee_m", "landing_radius_m"):
        s = summary.get(name) or {}
        ci = s.get("ci") or {}
        parts = [f"{k} [{v[0]:.5g}, {v[1]:.5g}]" for k, v in ci.items() if v]
        if parts:
            console.print(f"{lvl:.0%} confidence, {name}: " + "; ".join(parts))
    for el in summary.get("landing_ellipses", []):
        console.print(f"landing ellipse {el['probability']:.0%}: centre ({el['center_east']:.1f} E, "
                      f"{el['center_north']:.1f} N) m, semi-axes {el['semi_major']:.1f} × {el['semi_minor']:.1f} m, "
                      f"major axis {el['angle_deg']:.1f}° from East, holds {el['coverage']:.1%} of the samples")
    if summary.get("failures"):
        for reason, count in summary["failures"].items():
            console.print(f"[yellow]{count} failed:[/yellow] {reason}")


def _write_run_provenance(run, file) -> None:
    """``provenance-montecarlo.json`` of a Monte Carlo run: the files, with the rocket file's text, and the seed."""
    from ..provenance import file_record, write_provenance

    files = [file_record("rocket", run.study.loaded.path, keep_text=True)]
    if Path(file).resolve() != Path(run.study.loaded.path).resolve():
        files.insert(0, file_record("montecarlo", file, keep_text=True))
    write_provenance(run.directory, "montecarlo", files, seed=run.seed)


def montecarlo_command(file: str | Path, n: int | None = None, *, seed: int | None = None,
                       out: str | Path | None = None, json_output: bool = False, workers: int | None = None,
                       dask: str | None = None, resume: str | Path | None = None, require=(),
                       plots: bool = True, progress: bool | None = None, kml: bool = False) -> int:
    """``gncsim montecarlo FILE --n N [--seed S] [--out DIR] [--json] [--workers N] [--dask ADDRESS|local]
    [--resume DIR] [--require EXPR]... [--kml]``

    Returns
    -------
    int
        Exit status: 0, 1 if a requirement fails, 130 if interrupted.
    """
    from rich.console import Console

    requirements = [parse_requirement(r) for r in require]  # malformed → exit 2 before any flight
    if workers is not None and workers < 1:
        raise GncsimInputError(f"--workers must be at least 1, got {workers}", field="--workers")
    study = load_study(file)
    if progress is None:
        progress = sys.stderr.isatty()
    run = run_montecarlo(study, n, seed=seed, out=out, workers=workers, dask=dask, resume=resume, progress=progress)
    err = Console(stderr=True)
    if run.table is None:
        err.print(f"interrupted before any sample finished; resume with --resume {run.directory}")
        return 130
    summary = montecarlo_outputs(run, plots=plots)
    results = check_requirements(requirements, summary)
    if results:
        summary["requirements"] = [{"requirement": r.requirement.text, "value": r.value, "passed": r.passed,
                                    "margin": r.margin} for r in results]
        ResultStore.open(run.directory).write_json("summary.json", _clean(summary))
    _write_run_provenance(run, file)
    if kml:
        from ..report.kml import write_montecarlo_kml
        from ..report.sources import read_trajectories

        ok = run.column("status") == "ok"
        write_montecarlo_kml(run.directory / "montecarlo.kml", summary, run.study.model.environment.site,
                             run.column("landing_east_m")[ok], run.column("landing_north_m")[ok],
                             read_trajectories(run.directory), name=run.study.loaded.config.name)
    if json_output:
        sys.stdout.write(json.dumps(_clean(summary)) + "\n")
    else:
        con = Console()
        _print_summary(summary, con)
        con.print(f"results: {run.directory}/results.parquet, results.csv, summary.json, plots")
    for r in results:
        (err if json_output else Console()).print(r.message(), markup=False, highlight=False)
    if run.interrupted:
        err.print(f"interrupted: {run.n_done} of {run.n} samples are saved; continue with --resume {run.directory}")
        return 130
    return 1 if any(not r.passed for r in results) else 0


def sweep_command(file: str | Path, params, *, json_output: bool = False, out: str | Path | None = None,
                  workers: int | None = None, progress: bool | None = None) -> int:
    """``gncsim sweep FILE --param PATH=START:STOP:COUNT [--param ...] [--json] [--out DIR]``.

    Writes ``sweep.parquet``, ``sweep.csv``, ``sweep.json`` and ``sweep.png`` into ``out`` (default
    ``sweep-<file stem>``). Returns the exit status (0).
    """
    import pyarrow.csv as pacsv
    import pyarrow.parquet as pq
    from rich.console import Console
    from rich.table import Table

    axes = [parse_sweep_param(p) for p in params]
    if progress is None:
        progress = sys.stderr.isatty()
    result = run_sweep(file, axes, workers=workers, progress=progress)
    out = Path(out) if out is not None else Path(f"sweep-{Path(file).stem}")
    out.mkdir(parents=True, exist_ok=True)
    pq.write_table(result.table, out / "sweep.parquet")
    pacsv.write_csv(result.table, out / "sweep.csv")
    shown = ("apogee_m", "max_speed_mps", "rail_exit_speed_mps", "landing_east_m", "landing_north_m",
             "landing_radius_m")
    points = []
    for i in range(result.table.num_rows):
        row = {a.name: float(result.column(a.name)[i]) for a in result.axes}
        row["status"] = str(result.column("status")[i])
        row["reason"] = str(result.column("reason")[i])
        row.update({k: float(result.column(k)[i]) for k in OUTCOME_KEYS})
        points.append(row)
    payload = _clean({"parameters": [{"name": a.name, "start": a.start, "stop": a.stop, "count": a.count}
                                     for a in result.axes], "n": len(points),
                      "n_failed": sum(p["status"] != "ok" for p in points), "points": points,
                      "directory": str(out)})
    (out / "sweep.json").write_text(json.dumps(payload, indent=2))
    from ..provenance import file_record, write_provenance

    write_provenance(out, "sweep", [file_record("rocket", file, keep_text=True)])
    from ..analysis.dispersion_plots import plot_sweep

    plot_sweep(result, out / "sweep.png")
    if json_output:
        sys.stdout.write(json.dumps(payload) + "\n")
    else:
        t = Table(title=f"Sweep of {', '.join(a.name for a in result.axes)} ({len(points)} points)")
        for a in result.axes:
            t.add_column(a.name, justify="right")
        for k in shown:
            t.add_column(k, justify="right")
        t.add_column("status")
        for p in payload["points"]:
            t.add_row(*[f"{p[a.name]:.5g}" for a in result.axes],
                      *["—" if p[k] is None else f"{p[k]:.5g}" for k in shown],
                      p["status"] + (f" ({p['reason']})" if p["reason"] else ""))
        con = Console()
        con.print(t)
        con.print(f"results: {out}/sweep.parquet, sweep.csv, sweep.json, sweep.png")
    return 0
