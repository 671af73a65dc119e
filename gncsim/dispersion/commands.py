"""The ``gncsim montecarlo`` and ``gncsim sweep`` commands, as library functions.

The CLI calls :func:`montecarlo_command` and :func:`sweep_command` with its
options and exits with the status they return: 0 when done, 1 when a
``--require`` does not hold, 130 when interrupted. Input errors raise
:class:`~gncsim.errors.GncsimInputError` (the CLI prints them and exits with 2).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from ..analysis.statistics import summarize
from ..console import console, text_table
from ..errors import GncsimInputError
from ..jsonsafe import dumps, json_safe
from ..outputs import StagedFolder, atomic_file, check_output_folder
from .batch import OUTCOME_KEYS, fly_logged
from .options import check_dask_address, check_samples, check_seed, check_workers
from .requirements import check_requirements, parse_requirement
from .runner import design, probe_dask_scheduler, run_montecarlo
from .software import metric_columns
from .store import ResultStore
from .study import load_study
from .sweep import check_grid, parse_sweep_param, run_sweep

__all__ = ["montecarlo_command", "sweep_command", "montecarlo_outputs", "TRAJECTORY_SUBSET"]

#: Samples whose 3-D trajectories are plotted.
TRAJECTORY_SUBSET = 30
_TABLE_OUTCOMES = ("apogee_m", "apogee_time_s", "max_speed_mps", "max_mach", "max_acceleration_mps2",
                   "rail_exit_speed_mps", "static_margin_rail_exit_cal", "landing_time_s", "landing_east_m",
                   "landing_north_m", "landing_radius_m")


def montecarlo_outputs(run, *, plots: bool = True) -> dict:
    """Summary, ellipses, confidence intervals and plots of a run, written to its directory.

    Returns
    -------
    dict
        The summary (as ``--json`` prints it).
    """
    cols = run.columns()  # read column by column from results.parquet
    summary = summarize(cols, OUTCOME_KEYS + tuple(metric_columns(run.study)))
    summary = {"n": summary.pop("n"), "n_failed": summary.pop("n_failed"), "n_planned": run.n, "seed": run.seed,
               "sampling": run.study.sampling, "interrupted": run.interrupted, "directory": str(run.directory),
               "parameters": run.study.names, **summary}
    summary = json_safe(summary)
    store = ResultStore.open(run.directory, check=False)
    store.write_json("summary.json", summary)
    if plots:
        from ..analysis.dispersion_plots import plot_apogee_histogram, plot_landing, plot_trajectories

        ok = cols["status"] == "ok"
        with atomic_file(run.directory / "landing_dispersion.png") as png:
            plot_landing(cols["landing_east_m"][ok], cols["landing_north_m"][ok], summary["landing_ellipses"],
                         png, title=f"{run.study.loaded.config.name}: landing dispersion ({int(ok.sum())} samples)")
        with atomic_file(run.directory / "apogee_histogram.png") as png:
            plot_apogee_histogram(cols["apogee_m"][ok], png, title=f"{run.study.loaded.config.name}: apogee")
        subset = cols["sample"][ok][:TRAJECTORY_SUBSET]
        if subset.size:
            values, seeds = design(run.study, run.n, run.seed)
            logs = fly_logged(run.study, subset, values[subset], seeds[subset])
            with atomic_file(run.directory / "trajectories.png") as png:
                plot_trajectories(logs, png, title=run.study.loaded.config.name)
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


def _print_summary(summary: dict, con) -> None:
    stats = ("mean", "std", "min", "p01", "p05", "p50", "p95", "p99", "max")
    fmt = lambda v: "—" if v is None else f"{v:.5g}"  # noqa: E731
    rows = [(name, *[fmt(summary[name][k]) for k in stats]) for name in _TABLE_OUTCOMES if summary.get(name)]
    t = text_table([("outcome", "left")] + [(k, "right") for k in stats], rows,
                   title=f"Monte Carlo: {summary['n']} samples, {summary['n_failed']} failed (seed {summary['seed']})")
    con.print(t)
    lvl = summary.get("confidence_level", 0.95)
    for name in ("apogee_m", "landing_radius_m"):
        s = summary.get(name) or {}
        ci = s.get("ci") or {}
        parts = [f"{k} [{v[0]:.5g}, {v[1]:.5g}]" for k, v in ci.items() if v]
        if parts:
            con.print(f"{lvl:.0%} confidence, {name}: " + "; ".join(parts))
    for el in summary.get("landing_ellipses", []):
        con.print(f"landing ellipse {el['probability']:.0%}: centre ({el['center_east']:.1f} E, "
                      f"{el['center_north']:.1f} N) m, semi-axes {el['semi_major']:.1f} × {el['semi_minor']:.1f} m, "
                      f"major axis {el['angle_deg']:.1f}° from East, holds {el['coverage']:.1%} of the samples")
    if summary.get("failures"):
        for reason, count in summary["failures"].items():
            con.print(f"[yellow]{count} failed:[/yellow] {reason}")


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
    [--resume DIR] [--require EXPR]... [--kml]``: run, summarise, plot and print a Monte Carlo analysis.

    Parameters
    ----------
    file : str or Path
        A rocket file with a ``dispersions:`` section, or a Monte Carlo file naming a rocket file.
    n : int, optional
        Number of samples (default: the file's ``samples``, else 100).
    seed : int, optional
        Seed of the design and of the per-sample turbulence seeds (default: the file's); the
        same seed reproduces every sample bit for bit.
    out : str or Path, optional
        Run folder (default ``montecarlo-<file stem>``).
    json_output : bool
        Print the summary as one strict JSON object on stdout instead of the tables.
    workers : int, optional
        Local worker processes (default: the cores); at least 1.
    dask : str, optional
        A Dask scheduler address, or ``"local"`` for a local cluster, instead of local processes.
    resume : str or Path, optional
        Continue the interrupted run in this folder (same rocket, dispersions, n and seed).
    require : iterable of str
        Requirements such as ``"apogee_m.p05 > 3000"``, checked on the summary.
    plots : bool
        Write the landing, apogee and trajectory plots.
    progress : bool, optional
        Show a progress bar on stderr (default: when stderr is a terminal).
    kml : bool
        Also write ``montecarlo.kml`` (landing points and ellipses, trajectories) in the run folder.

    Returns
    -------
    int
        Exit status: 0, 1 if a requirement fails, 130 if interrupted.

    Raises
    ------
    GncsimInputError
        For a bad file, option or requirement, before any flight.
    """
    requirements = [parse_requirement(r) for r in require]  # malformed → exit 2 before any flight
    n = check_samples(n) if n is not None else None  # every option is checked before any file is read
    seed = check_seed(seed) if seed is not None else None
    workers = check_workers(workers) if workers is not None else None
    if dask is not None:
        check_dask_address(dask)
    if resume is None:
        check_output_folder(out if out is not None else Path(f"montecarlo-{Path(file).stem}"), "--out")
    else:
        ResultStore.check_folder(resume)
    if dask is not None:
        probe_dask_scheduler(dask)  # a refused connection is reported before any file is read
    study = load_study(file)
    if progress is None:
        progress = sys.stderr.isatty()
    run = run_montecarlo(study, n, seed=seed, out=out, workers=workers, dask=dask, resume=resume, progress=progress)
    err = console(stderr=True)
    if run.n_done == 0:
        err.print("interrupted before any sample finished; nothing was saved")
        return 130
    summary = montecarlo_outputs(run, plots=plots)
    results = check_requirements(requirements, summary)
    if results:
        summary["requirements"] = [{"requirement": r.requirement.text, "value": r.value, "passed": r.passed,
                                    "margin": r.margin} for r in results]
        ResultStore.open(run.directory, check=False).write_json("summary.json", json_safe(summary))
    _write_run_provenance(run, file)
    if kml:
        from ..report.kml import write_montecarlo_kml
        from ..report.sources import read_trajectories

        ok = run.column("status") == "ok"
        write_montecarlo_kml(run.directory / "montecarlo.kml", summary, run.study.model.environment.site,
                             run.column("landing_east_m")[ok], run.column("landing_north_m")[ok],
                             read_trajectories(run.directory), name=run.study.loaded.config.name)
    if json_output:
        sys.stdout.write(dumps(summary) + "\n")
    else:
        con = console()
        _print_summary(summary, con)
        con.print(f"results: {run.directory}/results.parquet, results.csv, summary.json, plots")
    for r in results:
        (err if json_output else console()).print(r.message(), markup=False, highlight=False)
    if run.interrupted:
        err.print(f"interrupted: {run.n_done} of {run.n} samples are saved; continue with --resume {run.directory}")
        return 130
    return 1 if any(not r.passed for r in results) else 0


def sweep_command(file: str | Path, params, *, json_output: bool = False, out: str | Path | None = None,
                  workers: int | None = None, progress: bool | None = None) -> int:
    """``gncsim sweep FILE --param PATH=START:STOP:COUNT [--param ...] [--json] [--out DIR]``: fly a grid.

    Parameters
    ----------
    file : str or Path
        Rocket file (YAML).
    params : sequence of str
        One or two ``NAME=START:STOP:COUNT`` axes; NAME is a dispersion short name or a
        rocket-file path (``environment.rail.elevation_deg``).
    json_output : bool
        Print the grid as one strict JSON object on stdout instead of the table.
    out : str or Path, optional
        Folder for ``sweep.parquet``, ``sweep.csv``, ``sweep.json`` and ``sweep.png``
        (default ``sweep-<file stem>``).
    workers : int, optional
        Local worker processes.
    progress : bool, optional
        Show a progress bar on stderr (default: when stderr is a terminal).

    Returns
    -------
    int
        Exit status: 0.

    Raises
    ------
    GncsimInputError
        For a bad file or axis.
    """
    import pyarrow.csv as pacsv
    import pyarrow.parquet as pq

    axes = [parse_sweep_param(p) for p in params]
    check_grid(axes)
    workers = check_workers(workers) if workers is not None else None
    if progress is None:
        progress = sys.stderr.isatty()
    out = Path(out) if out is not None else Path(f"sweep-{Path(file).stem}")
    folder = StagedFolder(out, "--out")  # refused before any flight
    result = run_sweep(file, axes, workers=workers, progress=progress)
    shown = ("apogee_m", "max_speed_mps", "rail_exit_speed_mps", "landing_east_m", "landing_north_m",
             "landing_radius_m")
    points = []
    for i in range(result.table.num_rows):
        row = {a.name: float(result.column(a.name)[i]) for a in result.axes}
        row["status"] = str(result.column("status")[i])
        row["reason"] = str(result.column("reason")[i])
        row.update({k: float(result.column(k)[i]) for k in OUTCOME_KEYS})
        points.append(row)
    payload = json_safe({"parameters": [{"name": a.name, "start": a.start, "stop": a.stop, "count": a.count}
                                        for a in result.axes], "n": len(points),
                         "n_failed": sum(p["status"] != "ok" for p in points), "points": points,
                         "directory": str(out)})
    from ..analysis.dispersion_plots import plot_sweep

    with folder as stage:  # all four files appear together, or none
        pq.write_table(result.table, stage / "sweep.parquet")
        pacsv.write_csv(result.table, stage / "sweep.csv")
        (stage / "sweep.json").write_text(dumps(payload, indent=2))
        plot_sweep(result, stage / "sweep.png")
        from ..provenance import file_record, write_provenance

        write_provenance(stage, "sweep", [file_record("rocket", file, keep_text=True)])
    if json_output:
        sys.stdout.write(dumps(payload) + "\n")
    else:
        columns = [(a.name, "right") for a in result.axes] + [(k, "right") for k in shown] + [("status", "left")]
        rows = [(*[f"{p[a.name]:.5g}" for a in result.axes], *["—" if p[k] is None else f"{p[k]:.5g}" for k in shown],
                 p["status"] + (f" ({p['reason']})" if p["reason"] else "")) for p in payload["points"]]
        t = text_table(columns, rows, title=f"Sweep of {', '.join(a.name for a in result.axes)} ({len(points)} points)")
        con = console()
        con.print(t)
        con.print(f"results: {out}/sweep.parquet, sweep.csv, sweep.json, sweep.png")
    return 0
