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


def _json_default(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if hasattr(v, "tolist"):
        return v.tolist()
    return str(v)


def _print_json(obj) -> None:
    def clean(o):
        if isinstance(o, float) and not math.isfinite(o):
            return None
        if isinstance(o, dict):
            return {k: clean(v) for k, v in o.items()}
        if isinstance(o, (list, tuple)):
            return [clean(v) for v in o]
        return o

    sys.stdout.write(json.dumps(clean(obj), default=_json_default) + "\n")


@app.command()
def fly(
    rocket: Path = typer.Argument(..., help="Rocket file (YAML)."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="Folder for the log (CSV and Parquet) and plots. "
                                                                  "Default: flights/<rocket file name>."),
    as_json: bool = typer.Option(False, "--json", help="Print the summary as one JSON object on stdout."),
    plots: bool = typer.Option(False, "--plots", help="Write PNG plots: altitude, speed and Mach, attitude, 3-D trajectory, ground track."),
    no_log: bool = typer.Option(False, "--no-log", help="Do not write the time-history log."),
    kml: bool = typer.Option(False, "--kml", help="Write flight.kml (trajectory, events, landing) for Google Earth."),
) -> None:
    """Simulate one flight from ignition to landing and report it."""
    from .errors import GncsimInputError

    try:
        from .build import load_model

        model = load_model(rocket)
    except GncsimInputError as exc:
        _fail_input(exc)
    from .analysis.report import flight_table
    from .build import build_plant
    from .flight.simulation import simulate

    result = simulate(build_plant(model))
    summary = result.summary()
    out_dir = out if out is not None else Path("flights") / rocket.stem
    written = []
    if not no_log or plots or kml:
        out_dir.mkdir(parents=True, exist_ok=True)
        from .provenance import file_record, write_provenance

        write_provenance(out_dir, "fly", [file_record("rocket", rocket, keep_text=True)],
                         seed=model.environment.wind.seed)
    if not no_log:
        flog = result.flight_log()
        written.append(flog.to_csv(out_dir / "log.csv"))
        written.append(flog.to_parquet(out_dir / "log.parquet"))
        (out_dir / "summary.json").write_text(json.dumps(summary, default=_json_default, indent=2) + "\n")
        written.append(out_dir / "summary.json")
    if plots:
        from .analysis.plots import plot_flight

        written.extend(plot_flight(result.flight_log(), out_dir, title=model.rocket.name))
    if kml:
        from .report.kml import write_flight_kml

        written.append(write_flight_kml(out_dir / "flight.kml", result.flight_log(), summary, model.environment.site,
                                        name=model.rocket.name, ignition_time_s=model.rocket.ignition_time))
    if as_json:
        _print_json(summary)
    else:
        typer.echo(flight_table(summary, model.rocket.name))
        for p in written:
            typer.echo(f"wrote {p}")
    if result.failed():
        typer.echo(f"flight stopped: {result.failure_reason()} at t = {summary['end_time_s']:.3f} s; "
                   f"the log up to that point is kept" + (f" in {out_dir}" if not no_log else ""), err=True)
        raise typer.Exit(EXIT_DIVERGED)


@app.command()
def validate(rocket: Path = typer.Argument(..., help="Rocket file (YAML).")) -> None:
    """Check a rocket file and report the first problem, or OK."""
    from .errors import GncsimInputError

    try:
        from .build import load_model

        model = load_model(rocket)
    except GncsimInputError as exc:
        _fail_input(exc)
    r = model.rocket
    typer.echo(f"{rocket}: OK — {r.name}: length {r.geometry.length:.3f} m, diameter {r.geometry.diameter:.4f} m, "
               f"{sum(f.count for f in r.geometry.fin_sets)} fins, motor {r.motor.name} "
               f"({r.motor.total_impulse:.0f} N·s, {r.motor.burn_time:.2f} s), static margin at Mach 0.3 "
               f"{r.static_margin(0.3, r.mass.wet_mass):.2f} cal, {len(r.parachutes)} parachute(s)")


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
    exe: Optional[Path] = typer.Option(None, "--exe", help="DATCOM executable (default: rocket file, $GNCSIM_DATCOM, PATH)."),
    parse: Optional[Path] = typer.Option(None, "--parse", help="Parse a DATCOM output file (for006/datcom.out) instead."),
    csv_dir: Optional[Path] = typer.Option(None, "--csv", help="With --parse: write the tables as CSV files to this folder."),
    as_json: bool = typer.Option(False, "--json", help="With --parse: print the parsed output as JSON."),
) -> None:
    """Write a Digital DATCOM deck from a rocket file, run it, or read DATCOM output into tables."""
    from .errors import GncsimInputError

    try:
        if parse is not None:
            from .aero.datcom import output_to_dict, parse_output, write_csv

            if not parse.is_file():
                raise GncsimInputError("DATCOM output file not found", file=parse)
            out = parse_output(parse)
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
        from .aero.datcom import cached_tables, write_deck
        from .build import build_geometry, build_mass, datcom_grid
        from .config.loader import load_rocket_file

        loaded = load_rocket_file(rocket)
        geometry = build_geometry(loaded.config)
        grid = datcom_grid(loaded, build_mass(loaded).dry_cg)
        deck = write_deck(geometry, grid.mach, grid.altitude, grid.alpha_deg, grid.xcg, caseid=loaded.config.name.upper()[:60],
                          stmach=grid.stmach, tsmach=grid.tsmach)
        if output is not None:
            output.write_text(deck)
            typer.echo(f"wrote {output}", err=run and as_json)
        elif not run:
            sys.stdout.write(deck)
        if run:
            cfg_exe = loaded.resolve(loaded.config.aero.executable) if loaded.config.aero.executable else None
            tables = cached_tables(geometry, grid, exe or cfg_exe, loaded.base_dir)
            typer.echo(_aero_table_text(tables, f"DATCOM tables for {loaded.config.name} (moment reference {grid.xcg:.3f} m)"))
    except GncsimInputError as exc:
        _fail_input(exc)



@app.command()
def compare(
    rocket: Path = typer.Argument(..., help="Rocket file (YAML) of the flight that was logged."),
    log: Path = typer.Option(..., "--log", help="Measured flight log (CSV)."),
    columns: Optional[str] = typer.Option(None, "--columns", help="Column mapping: 'time=COL,altitude=COL,altitude_unit=ft,"
                                                                  "vertical_speed=COL|derive,...' or a mapping file."),
    preset: Optional[str] = typer.Option(None, "--preset", help="A known log layout: ndrt_2020, bella_lui_2020."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="Folder for the plot (default flights/<rocket file name>)."),
    time_offset: float = typer.Option(0.0, "--time-offset", help="Seconds to add to the log's time (align ignition)."),
    as_json: bool = typer.Option(False, "--json", help="Print the errors as one JSON object."),
) -> None:
    """Fly the rocket and overlay the simulation on a measured flight log."""
    from .errors import GncsimInputError

    try:
        from .analysis.compare import compare_flight, comparison_table, plot_comparison
        from .analysis.measured_log import load_measured_log, parse_column_mapping
        from .build import build_plant, load_model
        from .flight.simulation import simulate

        mapping = parse_column_mapping(columns) if columns else None
        measured = load_measured_log(log, mapping, preset=preset)
        model = load_model(rocket)
        result = simulate(build_plant(model))
        cmp = compare_flight(result, measured, time_offset_s=time_offset)
    except GncsimInputError as exc:
        _fail_input(exc)
    out_dir = out if out is not None else Path("flights") / rocket.stem
    out_dir.mkdir(parents=True, exist_ok=True)
    png = plot_comparison(result, measured, out_dir / "comparison.png", title=f"{model.rocket.name} vs {log.name}",
                          time_offset_s=time_offset)
    from .provenance import file_record, write_provenance

    (out_dir / "comparison.json").write_text(json.dumps(cmp.to_dict(), default=_json_default, indent=2) + "\n")
    write_provenance(out_dir, "compare", [file_record("rocket", rocket, keep_text=True),
                                          file_record("measured log", log, keep_text=False)],
                     seed=model.environment.wind.seed)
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
    n: Optional[int] = typer.Option(None, "--n", help="Number of samples (default: the file's, else 100)."),
    seed: Optional[int] = typer.Option(None, "--seed", help="Seed: reproduces every sample bit for bit."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="Run folder (default montecarlo-<file name>)."),
    as_json: bool = typer.Option(False, "--json", help="Print the summary as one JSON object."),
    workers: Optional[int] = typer.Option(None, "--workers", help="Local worker processes (default: the cores)."),
    dask: Optional[str] = typer.Option(None, "--dask", help="Dask scheduler address, or 'local' for a LocalCluster."),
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
                                                         "(one or two)."),
    as_json: bool = typer.Option(False, "--json", help="Print the table as one JSON object."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="Folder for the table and plot (default sweep-<file name>)."),
    workers: Optional[int] = typer.Option(None, "--workers", help="Local worker processes."),
) -> None:
    """Run a one- or two-parameter grid and tabulate and plot the outcomes."""
    from .errors import GncsimInputError

    try:
        from .dispersion.commands import sweep_command

        code = sweep_command(file, param, json_output=as_json, out=out, workers=workers)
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
def schema() -> None:
    """Print the JSON Schema of the rocket file (for editor autocompletion)."""
    from .config.schema import RocketFile

    sys.stdout.write(json.dumps(RocketFile.model_json_schema(), indent=2) + "\n")


def main() -> None:
    """Entry point of the ``gncsim`` script."""
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
