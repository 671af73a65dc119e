"""The ``gncsim`` command line: one thin function per subcommand.

Every command calls the library and turns its errors into exit codes:
0 success, 1 a requirement not met, 2 bad input (one message naming the
file, line and field, no traceback), 3 a flight that diverged (its log is
kept). Heavy modules are imported inside the commands so that the process
starts fast.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import List, Optional

import typer

__all__ = ["app", "main"]

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="gncsim: closed-loop 6-DOF simulator for sounding and high-power rockets.")

EXIT_REQUIREMENT, EXIT_INPUT, EXIT_DIVERGED = 1, 2, 3


def _fail_input(exc) -> None:
    typer.echo(f"error: {exc.format() if hasattr(exc, 'format') else exc}", err=True)
    raise typer.Exit(EXIT_INPUT)


def _print_json(obj) -> None:
    from .jsonsafe import dumps

    sys.stdout.write(dumps(obj) + "\n")


@app.command()
def fly(
    rocket: Path = typer.Argument(..., help="Rocket file (YAML)."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="Folder for the log (CSV and Parquet) and plots. "
                                                                  "Default: flights/<rocket file name>."),
    as_json: bool = typer.Option(False, "--json", help="Print the summary as one JSON object on stdout."),
    plots: bool = typer.Option(False, "--plots", help="Write PNG plots: altitude, speed and Mach, attitude, 3-D trajectory, ground track; with a controller, command against actual per actuator and the attitude with and without control."),
    no_log: bool = typer.Option(False, "--no-log", help="Do not write the time-history log."),
    kml: bool = typer.Option(False, "--kml", help="Write flight.kml (trajectory, events, landing) for Google Earth."),
) -> None:
    """Simulate one flight from ignition to landing and report it."""
    from .errors import GncsimInputError

    out_dir = out if out is not None else Path("flights") / rocket.stem
    try:
        from .build import build_flight_software, build_model
        from .config.loader import load_rocket_file
        from .outputs import StagedFolder

        folder = StagedFolder(out_dir, "--out") if (not no_log or plots or kml) else None  # refused before flying
        loaded = load_rocket_file(rocket)
        model = build_model(loaded)
        software = build_flight_software(loaded, model)
    except GncsimInputError as exc:
        _fail_input(exc)
    from .build import build_plant

    if software is None:  # no flight software: the plant compiled ahead of time, numba not imported
        from .flight.passive import fly_passive as simulate
    else:
        from .flight.simulation import simulate
    controlled = software is not None and loaded.config.controller is not None
    if plots and controlled:  # command against actual: from the actuators' recorded states
        software.record = True
    # the summary comes from the events, not the log: keep the time history only when it is written
    try:
        result = simulate(build_plant(model), software, log=not no_log or plots or kml)
    except RuntimeError as exc:  # flight code that breaks its interface in flight: named, no traceback
        section = "controller" if loaded.config.controller is not None else "sensors"
        _fail_input(loaded.error(str(exc), section))
    summary = result.summary()
    if software is not None:  # control effort, peak deflection and rate, saturation time, per actuator
        summary["actuators"] = {b.name: b.metrics(0) for b in software.blocks if hasattr(b, "metrics")
                                and getattr(b, "kind", "") == "actuator"}
        # the attitude error and peak roll rate while each controller acts
        summary["controllers"] = {b.name: b.metrics(0) for b in software.blocks if hasattr(b, "metrics")
                                  and getattr(b, "kind", "") == "controller"}
        # navigation error at apogee and landing, alignment error, innovations (contract C1)
        summary["navigation"] = {b.name: b.metrics(0) for b in software.blocks if hasattr(b, "metrics")
                                 and getattr(b, "kind", "") not in ("actuator", "controller")}
    written = []
    if folder is not None:
        try:
            with folder as stage:
                from .provenance import file_record, write_provenance

                write_provenance(stage, "fly", [file_record("rocket", rocket, keep_text=True)],
                                 seed=model.environment.wind.seed)
                if not no_log:
                    flog = result.flight_log()
                    written.append(flog.to_csv(stage / "log.csv"))
                    written.append(flog.to_parquet(stage / "log.parquet"))
                    from .jsonsafe import dumps

                    (stage / "summary.json").write_text(dumps(summary, indent=2) + "\n")
                    written.append(stage / "summary.json")
                tables = {}
                if software is not None and software.records and (not no_log or plots):
                    from .flight.software_log import software_tables, write_software_tables

                    tables = software_tables(software.records)  # one table per block, contract C2
                    if not no_log:
                        written.extend(write_software_tables(tables, stage))
                if plots:
                    from .analysis.plots import plot_flight

                    written.extend(plot_flight(result.flight_log(), stage, title=model.rocket.name))
                    if tables:
                        from .analysis.software_plots import plot_software

                        written.extend(plot_software(software, tables, stage, title=model.rocket.name))
                    if controlled:  # command against actual, and the same rocket flown without its controller
                        from .analysis.control_plots import plot_actuators, plot_control_comparison

                        written.extend(plot_actuators(software.records, stage, title=model.rocket.name))
                        passive = simulate(build_plant(model), None).flight_log()
                        written.append(plot_control_comparison(result.flight_log(), passive, stage,
                                                               title=model.rocket.name))
                if kml:
                    from .report.kml import write_flight_kml

                    written.append(write_flight_kml(stage / "flight.kml", result.flight_log(), summary,
                                                    model.environment.site, name=model.rocket.name,
                                                    ignition_time_s=model.rocket.ignition_time))
                written = [folder.final(p) for p in written]
        except GncsimInputError as exc:
            _fail_input(exc)
    if as_json:
        _print_json(summary)
    else:
        from .analysis.report import flight_table

        typer.echo(flight_table(summary, model.rocket.name))
        for p in written:
            typer.echo(f"wrote {p}")
    if result.failed():
        typer.echo(f"flight stopped: {result.failure_reason()} at t = {summary['end_time_s']:.3f} s; "
                   f"the log up to that point is kept" + (f" in {out_dir}" if not no_log else ""), err=True)
        raise typer.Exit(EXIT_DIVERGED)


def _file_kind(path: Path) -> str:
    """``"montecarlo"`` for a Monte Carlo file (it names a ``rocket:`` and has no ``body:``, the rule of
    :func:`gncsim.dispersion.study.load_study`), ``"dispersed"`` for a rocket file with a
    ``dispersions:`` section, else ``"rocket"``."""
    from .config.loader import read_yaml_file
    from .errors import GncsimInputError

    try:
        data, _ = read_yaml_file(path, "file")
    except GncsimInputError:
        return "rocket"  # unreadable: the rocket-file loader reports it in its own words
    if isinstance(data, dict) and "rocket" in data and "body" not in data:
        return "montecarlo"
    return "dispersed" if isinstance(data, dict) and "dispersions" in data else "rocket"


def _validate_dispersions(path: Path) -> Path:
    """Check the dispersions of a Monte Carlo file or a rocket file against the rocket, print their
    OK line and return the rocket file's path."""
    from .dispersion.study import load_study

    study = load_study(path)
    k = len(study.parameters)
    text = f"{k} dispersed parameter{'' if k == 1 else 's'} ({', '.join(study.names) or 'none'}), {study.sampling} sampling"
    if study.source == study.loaded.path:
        typer.echo(f"{path}: OK — dispersions: {text}")
    else:
        typer.echo(f"{path}: OK — Monte Carlo file: {text}, "
                   f"{study.samples if study.samples is not None else 'default'} samples, "
                   f"seed {study.seed if study.seed is not None else 'random'}; its rocket file is {study.loaded.path}")
    return study.loaded.path


@app.command()
def validate(rocket: Path = typer.Argument(..., help="Rocket file, or Monte Carlo file naming one (YAML).")) -> None:
    """Check a rocket file, or a Monte Carlo file and its rocket, and report the first problem, or OK (with a
    warning if the rocket is unstable)."""
    from .errors import GncsimInputError

    try:
        if _file_kind(rocket) != "rocket":
            rocket = _validate_dispersions(rocket)  # then the rocket file it names, as below
        from .build import build_flight_software, build_model
        from .config.loader import load_rocket_file

        loaded = load_rocket_file(rocket)
        model = build_model(loaded)
        build_flight_software(loaded, model)  # sensors and navigation, checked against the rocket
        r = model.rocket
        margins = {which: r.static_margin(0.3, mass) for which, mass in (("wet", r.mass.wet_mass), ("dry", r.mass.dry_mass))}
        for which, margin in margins.items():
            if not math.isfinite(margin):
                raise loaded.error(f"the static margin at Mach 0.3 ({which} mass) is not a number: check the mass, CG "
                                   f"and geometry", "mass", which, "cg")
    except GncsimInputError as exc:
        _fail_input(exc)
    warnings = [loaded.error(f"static margin at Mach 0.3 is {margin:.2f} cal with the {which} mass: the CG is aft of "
                             f"the CP and the rocket is unstable", "mass", which, "cg")
                for which, margin in margins.items() if margin < 0]
    warnings += _flat_earth_warnings(loaded, model)
    typer.echo(f"{rocket}: OK{' (with warnings)' if warnings else ''} — {r.name}: length {r.geometry.length:.3f} m, "
               f"diameter {r.geometry.diameter:.4f} m, "
               f"{sum(f.count for f in r.geometry.fin_sets)} fins, motor {r.motor.name} "
               f"({r.motor.total_impulse:.0f} N·s, {r.motor.burn_time:.2f} s), static margin at Mach 0.3 "
               f"{margins['wet']:.2f} cal{_interference_margins_text(r)}, {len(r.parachutes)} parachute(s)")
    for w in warnings:
        typer.echo(f"warning: {w.format()}", err=True)


def _flat_earth_warnings(loaded, model) -> list:
    """A warning when the drag-free apogee bound passes the flat-Earth limit and the Earth model is flat."""
    from .environment.gravity import FLAT_EARTH_LIMIT_M, drag_free_apogee

    r, env = model.rocket, loaded.config.environment
    bound = drag_free_apogee(r.motor.total_impulse, r.mass.wet_mass, r.mass.dry_mass, model.environment.gravity)
    wgs84 = not isinstance(env.gravity, float) and env.gravity.model == "wgs84"
    if bound <= FLAT_EARTH_LIMIT_M or (env.earth_rotation and wgs84):
        return []
    return [loaded.error(f"the apogee may reach {bound / 1000:.0f} km (drag-free bound) where a flat, non-rotating "
                         f"Earth is questionable above {FLAT_EARTH_LIMIT_M / 1000:.0f} km: set earth_rotation: true "
                         f"and gravity: {{model: wgs84}}", "environment")]


def _interference_margins_text(rocket) -> str:
    """The estimator's static margin at Mach 0.3 (wet mass) with each fin–body interference model."""
    import numpy as np

    from .aero.estimator import FIN_BODY_INTERFERENCE, estimate_tables

    parts = []
    for model in FIN_BODY_INTERFERENCE:
        tables = estimate_tables(rocket.geometry, mach=np.array([0.2, 0.3, 0.4]), fin_body_interference=model)
        margin = (tables.cp(0.3) - rocket.mass.cg(rocket.mass.wet_mass)) / rocket.geometry.diameter
        parts.append(f"{model}{' (OpenRocket)' if model == 'barrowman' else ''} {margin:.2f} cal")
    return f" (estimator, fin-body interference {' / '.join(parts)})"


def _aero_table_text(tables, title: str) -> str:
    rows = [f"{title}", f"  {'Mach':>5}  {'CNα [1/rad]':>11}  {'CP [m]':>7}  {'CA0':>6}"]
    for m in tables.mach:
        rows.append(f"  {m:5.2f}  {tables.cn_alpha(m):11.3f}  {tables.cp(m):7.3f}  {tables.ca(m):6.3f}")
    return "\n".join(rows)


@app.command()
def datcom(
    rocket: Optional[Path] = typer.Argument(None, help="Rocket file to write a DATCOM deck for."),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="Write the deck (for005) here instead of stdout."),
    run: bool = typer.Option(False, "--run", help="Run DATCOM on the deck and print the tables it gives (cached)."),
    exe: Optional[Path] = typer.Option(None, "--exe", help="DATCOM executable (default: $GNCSIM_DATCOM, then PATH; "
                                                            "never the rocket file)."),
    parse: Optional[Path] = typer.Option(None, "--parse", help="Parse a DATCOM output file (for006/datcom.out) instead."),
    csv_dir: Optional[Path] = typer.Option(None, "--csv", help="With --parse: write the tables as CSV files to this folder."),
    as_json: bool = typer.Option(False, "--json", help="With --parse: print the parsed output as JSON."),
) -> None:
    """Write a Digital DATCOM deck from a rocket file, run it, or read DATCOM output into tables."""
    from .errors import GncsimInputError

    try:
        if output is not None:
            from .outputs import check_output_file

            check_output_file(output, "-o")  # refused before any work
        if parse is not None:
            from .aero.datcom import output_to_dict, parse_output, write_csv

            if not parse.is_file():
                raise GncsimInputError("DATCOM output file not found", file=parse)
            out = parse_output(parse)
            for case in out.cases:
                for warning in case.warnings:
                    typer.echo(f"warning: {parse}: DATCOM case {case.index}: {warning}", err=True)
            if csv_dir is not None:
                for p in write_csv(out, csv_dir):
                    typer.echo(f"wrote {p}", err=as_json)
            if as_json:
                _print_json(output_to_dict(out))
            else:
                for case in out.cases:
                    configs = sorted({t.configuration for t in case.static})
                    typer.echo(f"case {case.index}: {case.caseid or '(no CASEID)'}: {len(case.static)} static tables"
                               f" ({', '.join(configs) or 'none'})")
            if not out.ok:
                for f in out.failures:
                    typer.echo(f"error: {parse}: {f.message()}", err=True)
                raise typer.Exit(EXIT_INPUT)
            return
        if rocket is None:
            raise GncsimInputError("give a rocket file, or --parse OUTPUT")
        from .aero.datcom import write_deck
        from .build import build_geometry, build_mass, datcom_grid, datcom_tables, locate_error
        from .config.loader import load_rocket_file

        loaded = load_rocket_file(rocket)
        geometry = build_geometry(loaded.config)
        grid = datcom_grid(loaded, build_mass(loaded).dry_cg)
        try:
            deck = write_deck(geometry, grid.mach, grid.altitude, grid.alpha_deg, grid.xcg,
                              caseid=loaded.config.name.upper()[:60], stmach=grid.stmach, tsmach=grid.tsmach)
        except GncsimInputError as exc:
            raise locate_error(loaded, exc) from None
        # with --run, DATCOM's tables first: a failed run leaves no deck file behind
        tables = datcom_tables(loaded, geometry, grid.xcg, exe) if run else None
        if output is not None:
            from .outputs import write_text_atomic

            write_text_atomic(output, deck, "-o")
            typer.echo(f"wrote {output}", err=run and as_json)
        elif not run:
            sys.stdout.write(deck)
        if run:
            if loaded.config.aero.tables is not None:
                origin = f"read from aero.tables {loaded.resolve(loaded.config.aero.tables)}; DATCOM not run"
            else:
                cache = tables.notes.get("datcom", {}).get("cache", {})
                origin = (f"moment reference {grid.xcg:.3f} m; {'from the cache' if cache.get('hit') else 'run now'}: "
                          f"{cache.get('file', '?')}")
            typer.echo(_aero_table_text(tables, f"DATCOM tables for {loaded.config.name} ({origin}). CP: DATCOM's, "
                                                "at the first α > 0 (docs/datcom.md)"))
    except GncsimInputError as exc:
        _fail_input(exc)


@app.command()
def aero(
    rocket: Path = typer.Argument(..., help="Rocket file (YAML)."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="Folder for aero.json and the plots (written with "
                                                                  "--out or --plots; default aero-<rocket file name>)."),
    as_json: bool = typer.Option(False, "--json", help="Print everything as one JSON object on stdout."),
    plots: bool = typer.Option(False, "--plots", help="Write PNG plots: coefficients, drag build-up, static margin."),
    datcom_file: Optional[Path] = typer.Option(None, "--datcom", help="A stored DATCOM output (for006) or gncsim "
                                                                      "table file to compare with the estimator."),
) -> None:
    """CNα, CP, CA0 and the drag build-up against Mach (estimator and DATCOM), and the static margin along the flight."""
    from .errors import GncsimInputError

    try:
        from .outputs import StagedFolder

        folder = StagedFolder(out if out is not None else Path(f"aero-{rocket.stem}"), "--out") \
            if (plots or out is not None) else None  # refused before flying
        if datcom_file is not None and not datcom_file.is_file():
            raise GncsimInputError("DATCOM file not found", file=datcom_file, field="--datcom")
        from .analysis.aero_characteristics import aero_characteristics
        from .build import build_flight_software, build_model
        from .config.loader import load_rocket_file

        loaded = load_rocket_file(rocket)
        model = build_model(loaded)
        ch = aero_characteristics(loaded, model, build_flight_software(loaded, model), datcom_file)
        written = []
        if folder is not None:
            with folder as stage:
                from .jsonsafe import dumps
                from .provenance import file_record, write_provenance

                (stage / "aero.json").write_text(dumps(ch.to_dict(), indent=2) + "\n")
                written.append(stage / "aero.json")
                write_provenance(stage, "aero", [file_record("rocket", rocket, keep_text=True)])
                if plots:
                    from .analysis.aero_characteristics import plot_aero

                    written.extend(plot_aero(ch, stage))
                written = [folder.final(p) for p in written]
    except GncsimInputError as exc:
        _fail_input(exc)
    if as_json:
        _print_json(ch.to_dict())
    else:
        from .analysis.aero_characteristics import aero_text

        typer.echo(aero_text(ch))
        for p in written:
            typer.echo(f"wrote {p}")


@app.command()
def compare(
    rocket: Path = typer.Argument(..., help="Rocket file (YAML) of the flight that was logged."),
    log: Path = typer.Option(..., "--log", help="Measured flight log (CSV)."),
    columns: Optional[str] = typer.Option(None, "--columns", help="Column mapping: 'time=COL,altitude=COL,altitude_unit=ft,"
                                                                  "vertical_speed=COL|derive,...' or a mapping file."),
    preset: Optional[str] = typer.Option(None, "--preset", help="A known log layout: ndrt_2020, bella_lui_2020."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="Folder for the plot (default flights/<rocket file name>)."),
    time_offset: float = typer.Option(0.0, "--time-offset", help="Seconds to add to the log's time (align ignition); "
                                                                 "finite, at most a day (86400 s) either way."),
    as_json: bool = typer.Option(False, "--json", help="Print the errors as one JSON object."),
) -> None:
    """Fly the rocket and overlay the simulation on a measured flight log."""
    from .errors import GncsimInputError

    out_dir = out if out is not None else Path("flights") / rocket.stem
    try:
        from .analysis.compare import check_time_offset, compare_flight, comparison_table, plot_comparison
        from .analysis.measured_log import load_measured_log, parse_column_mapping
        from .build import build_plant, load_flight
        from .flight.simulation import simulate
        from .outputs import StagedFolder

        check_time_offset(time_offset)
        folder = StagedFolder(out_dir, "--out")  # refused before flying
        mapping = parse_column_mapping(columns) if columns else None
        measured = load_measured_log(log, mapping, preset=preset)
        model, software = load_flight(rocket)
        result = simulate(build_plant(model), software)
        cmp = compare_flight(result, measured, time_offset_s=time_offset)
    except GncsimInputError as exc:
        _fail_input(exc)
    try:
        with folder as stage:
            png = folder.final(plot_comparison(result, measured, stage / "comparison.png",
                                               title=f"{model.rocket.name} vs {log.name}", time_offset_s=time_offset))
            from .jsonsafe import dumps
            from .provenance import file_record, write_provenance

            (stage / "comparison.json").write_text(dumps(cmp.to_dict(), indent=2) + "\n")
            write_provenance(stage, "compare", [file_record("rocket", rocket, keep_text=True),
                                                file_record("measured log", log, keep_text=False)],
                             seed=model.environment.wind.seed)
    except GncsimInputError as exc:
        _fail_input(exc)
    if as_json:
        _print_json({**cmp.to_dict(), "plot": str(png)})
    else:
        typer.echo(comparison_table(cmp, title=f"{model.rocket.name}: simulation − measured ({log.name})"))
        typer.echo(f"wrote {png}")
    if result.failed():
        typer.echo(f"flight stopped: {result.failure_reason()}", err=True)
        raise typer.Exit(EXIT_DIVERGED)



@app.command()
def montecarlo(
    file: Path = typer.Argument(..., help="Rocket file with a dispersions section, or a Monte Carlo file naming one."),
    n: Optional[str] = typer.Option(None, "--n", metavar="N", help="Number of samples, 1 to 1,000,000 "
                                                                   "(default: the file's)."),
    seed: Optional[str] = typer.Option(None, "--seed", metavar="S", help="Seed, 0 to 2^63-1: reproduces every sample "
                                                                        "bit for bit."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="Run folder (default montecarlo-<file name>)."),
    as_json: bool = typer.Option(False, "--json", help="Print the summary as one JSON object."),
    workers: Optional[str] = typer.Option(None, "--workers", metavar="N", help="Local worker processes (default: the "
                                                                              "cores; at most four per core)."),
    dask: Optional[str] = typer.Option(None, "--dask", help="Dask scheduler address [tcp|tls|ws|wss|ucx://]HOST:PORT, "
                                                            "or 'local' for a LocalCluster."),
    resume: Optional[Path] = typer.Option(None, "--resume", help="Continue an interrupted run in this folder."),
    require: List[str] = typer.Option([], "--require", help="A requirement such as 'apogee_m.p05 > 3000' (repeatable)."),
    no_plots: bool = typer.Option(False, "--no-plots", help="Skip the dispersion plots."),
    kml: bool = typer.Option(False, "--kml", help="Write montecarlo.kml (landing points and ellipses, trajectories)."),
) -> None:
    """Monte Carlo dispersion analysis with Latin Hypercube sampling (paper section VII)."""
    from .errors import GncsimInputError

    try:
        from .dispersion.commands import montecarlo_command

        code = montecarlo_command(file, n, seed=seed, out=out, json_output=as_json, workers=workers, dask=dask,
                                  resume=resume, require=require, plots=not no_plots, kml=kml)
    except GncsimInputError as exc:
        _fail_input(exc)
    raise typer.Exit(code)


@app.command()
def sweep(
    file: Path = typer.Argument(..., help="Rocket file (YAML)."),
    param: List[str] = typer.Option(..., "--param", help="PATH=START:STOP:COUNT, e.g. environment.wind.speed=0:10:6 "
                                                         "(one or two; COUNT at most 10,000, the grid at most "
                                                         "100,000 points)."),
    as_json: bool = typer.Option(False, "--json", help="Print the table as one JSON object."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="Folder for the table and plot (default sweep-<file name>)."),
    workers: Optional[str] = typer.Option(None, "--workers", metavar="N", help="Local worker processes (at most four "
                                                                              "per core)."),
) -> None:
    """Run a one- or two-parameter grid and tabulate and plot the outcomes."""
    from .errors import GncsimInputError

    try:
        from .dispersion.commands import sweep_command

        code = sweep_command(file, param, json_output=as_json, out=out, workers=workers)
    except GncsimInputError as exc:
        _fail_input(exc)
    raise typer.Exit(code)


@app.command("import")
def import_command(
    design: Path = typer.Argument(..., help="OpenRocket design (.ork, plain XML or ZIP)."),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="Rocket file to write (default <design>.yaml "
                                                                       "here); data files go beside it."),
    simulation: Optional[int] = typer.Option(None, "--simulation", help="Stored simulation for launch conditions, "
                                                                        "thrust and masses (1-based; default 1)."),
    motor: Optional[Path] = typer.Option(None, "--motor", help="Thrust curve (.eng or CSV); default: the stored "
                                                               "simulation's Thrust column."),
    mass_from_simulation: bool = typer.Option(False, "--mass-from-simulation", help="Wet and dry mass properties "
                                              "from the stored simulation's first and last data points."),
    compare: bool = typer.Option(False, "--compare", help="Fly the imported rocket beside the stored OpenRocket "
                                                          "simulation: table and plot."),
    as_json: bool = typer.Option(False, "--json", help="Print what was written (and the comparison) as JSON."),
) -> None:
    """Import an OpenRocket design as a commented gncsim rocket file."""
    from .errors import GncsimInputError

    try:
        from .openrocket.commands import run_import

        code = run_import(design, output, simulation=simulation, motor=motor,
                          mass_from_simulation=mass_from_simulation, compare=compare, as_json=as_json)
    except GncsimInputError as exc:
        _fail_input(exc)
    raise typer.Exit(code)


@app.command("export")
def export_command(
    rocket: Path = typer.Argument(..., help="Rocket file (YAML)."),
    ork: Path = typer.Option(..., "--ork", help="OpenRocket design to write (.ork)."),
) -> None:
    """Write a rocket file as an OpenRocket design, to look at it in OpenRocket."""
    from .errors import GncsimInputError

    try:
        from .openrocket.commands import run_export

        code = run_export(rocket, ork)
    except GncsimInputError as exc:
        _fail_input(exc)
    raise typer.Exit(code)


@app.command()
def report(
    dirs: List[Path] = typer.Argument(..., help="Output folders of fly, montecarlo, sweep or compare (one section each)."),
    output: Path = typer.Option(Path("report.html"), "-o", "--output", help="The HTML file to write."),
    title: Optional[str] = typer.Option(None, "--title", help="Title of the report (default: the rockets and kinds)."),
    pdf: bool = typer.Option(False, "--pdf", help="Also print it to PDF (same name, .pdf) with headless Chromium."),
    kml: bool = typer.Option(False, "--kml", help="Also write the trajectories, events and landing ellipses as KML."),
) -> None:
    """Write one self-contained HTML report (figures and styles embedded, opens offline) from output folders."""
    from .errors import GncsimInputError

    try:
        from .report import report_command

        written = report_command(dirs, output, title=title, pdf=pdf, kml=kml)
    except GncsimInputError as exc:
        _fail_input(exc)
    for p in written:
        typer.echo(f"wrote {p}")


@app.command()
def design(
    rocket: Path = typer.Argument(..., help="Rocket file with a design: section (YAML)."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="Output folder. Default: designs/<rocket file name>."),
    as_json: bool = typer.Option(False, "--json", help="Print the summary as one JSON object on stdout."),
    plots: bool = typer.Option(False, "--plots", help="Write the reference, gain and pole, and Bode plots."),
    write: bool = typer.Option(False, "--write", help="Replace the rocket file's controller: section by the "
                                                      "scheduled controller that flies the new schedule."),
) -> None:
    """Design the reference trajectory (Hermite–Simpson collocation) and the gain schedule (schedule.json)."""
    from .errors import GncsimInputError

    out_dir = out if out is not None else Path("designs") / rocket.stem
    try:
        from .config.loader import load_rocket_file
        from .design.pipeline import DesignFailure, run_design, write_controller, write_design, write_last_iterate
        from .outputs import StagedFolder

        folder = StagedFolder(out_dir, "--out")
        loaded = load_rocket_file(rocket)
        try:
            result = run_design(loaded)
        except DesignFailure as exc:
            with folder as stage:
                written = write_last_iterate(exc.collocation, stage) if exc.collocation is not None else []
                written = [folder.final(p) for p in written]
            typer.echo(f"error: {exc}" + (f"; the last iterate is in {written[0]}" if written else ""), err=True)
            raise typer.Exit(EXIT_REQUIREMENT)
        with folder as stage:
            written = [folder.final(p) for p in write_design(result, stage, plots=plots)]
        if write:
            write_controller(rocket, folder.path / "schedule.json")
            written.append(rocket)
    except GncsimInputError as exc:
        _fail_input(exc)
    if as_json:
        _print_json(result.summary())
    else:
        s = result.summary()
        typer.echo(f"{s['rocket']}: IPOPT {s['solver_status']} in {s['iterations']} iterations, "
                   f"{s['solve_time_s']:.2f} s; objective {s['objective']:.6g}; max defect {s['max_defect']:.2e}")
        for j, b in enumerate(s["breakpoints"]):
            worst = max(p[0] for p in b["poles"])
            typer.echo(f"  breakpoint {j}: f = {b['velocity_fraction']:.3f}, t = {b['time']:.2f} s, "
                       f"K = [{b['K'][0]:.4g}, {b['K'][1]:.4g}], slowest pole {worst:.3g}/s, "
                       f"GM {b['gain_margin_db']:.1f} dB, PM {b['phase_margin_deg']:.1f}°")
        for p in written:
            typer.echo(f"wrote {p}")


@app.command()
def schema() -> None:
    """Print the JSON Schema of the rocket file (for editor autocompletion)."""
    from .config.schema import RocketFile

    sys.stdout.write(json.dumps(RocketFile.model_json_schema(), indent=2) + "\n")


def _use_file_backend() -> None:
    """The command writes PNG files and opens no window: matplotlib's Agg backend, set
    before matplotlib is imported (the library modules draw on Figure objects and never
    choose a backend themselves)."""
    import os

    os.environ["MPLBACKEND"] = "Agg"
    if "matplotlib" in sys.modules:  # imported by a caller of main()
        sys.modules["matplotlib"].use("Agg")


def main(args: Optional[List[str]] = None) -> None:
    """Entry point of the ``gncsim`` script.

    A usage error (an unknown option, a value of the wrong type, a missing argument) is one line on
    stderr and exit status 2, like every other input error.
    """
    _use_file_backend()
    try:
        code = app(args=args, prog_name="gncsim", standalone_mode=False)
    except typer.TyperException as exc:
        ctx = getattr(exc, "ctx", None)
        if type(exc).__name__ == "NoArgsIsHelpError" and ctx is not None:
            text = ctx.get_help()  # typer prints its formatted help itself and returns what is left
            if text.strip():
                typer.echo(text, err=True)
            sys.exit(EXIT_INPUT)
        where = f"{ctx.command_path}: " if ctx is not None else ""
        hint = f" (see {ctx.command_path} --help)" if ctx is not None else ""
        typer.echo(f"error: {where}{' '.join(exc.format_message().split())}{hint}", err=True)
        sys.exit(getattr(exc, "exit_code", EXIT_INPUT))
    except typer.Abort:
        typer.echo("aborted", err=True)
        sys.exit(1)
    sys.exit(code if isinstance(code, int) else 0)


if __name__ == "__main__":  # pragma: no cover
    main()
