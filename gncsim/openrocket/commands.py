"""The ``gncsim import`` and ``gncsim export`` commands, behind the thin CLI functions.

Both check everything before they write: the imported rocket file is
written to a scratch folder, loaded and validated there with the rocket-file
loader, and only then copied to its place; an export is built in memory
first. A problem raises :class:`~gncsim.errors.GncsimInputError` and leaves
nothing behind.
"""

from __future__ import annotations

import json
import shutil
import sys
import tempfile
from pathlib import Path

from ..errors import GncsimInputError

__all__ = ["run_import", "run_export"]


def _echo(msg: str, err: bool = False) -> None:
    (sys.stderr if err else sys.stdout).write(msg + "\n")


def run_import(design: Path, output: Path | None = None, *, simulation: int | None = None,
               motor: Path | None = None, mass_from_simulation: bool = False, compare: bool = False,
               as_json: bool = False) -> int:
    """Import ``design`` to ``output`` (default: ``<design stem>.yaml`` here); with ``compare``, fly it beside
    the stored simulation. Returns the exit status (0, or 3 for a diverged flight)."""
    from ..config.loader import load_rocket_file
    from .mapping import import_design

    design = Path(design)
    output = Path(output) if output is not None else Path(design.stem + ".yaml")
    if output.suffix.lower() not in (".yaml", ".yml"):
        raise GncsimInputError("the output rocket file must end in .yaml or .yml", file=output)
    result = import_design(design, simulation=simulation, motor_file=motor, mass_from_simulation=mass_from_simulation,
                           motor_out_name=(motor.name if motor is not None else f"{output.stem}_thrust.csv"))
    with tempfile.TemporaryDirectory(prefix="gncsim-import-") as scratch:
        staged = result.write(Path(scratch) / output.name)
        try:
            load_rocket_file(staged[-1])
        except GncsimInputError as exc:
            raise GncsimInputError(f"the imported rocket file does not validate: {exc.format()}", file=design) from None
        output.parent.mkdir(parents=True, exist_ok=True)
        written = []
        for p in staged:
            target = output.parent / p.name if p != staged[-1] else output
            shutil.copyfile(p, target)
            written.append(target)
    for w in result.warnings:
        _echo(f"warning: {w}", err=True)
    for d in result.dropped:
        _echo(f"not imported: {d}", err=True)
    if not compare:
        if as_json:
            _echo(json.dumps({"written": [str(p) for p in written], "warnings": result.warnings,
                              "dropped": result.dropped}))
        else:
            for p in written:
                _echo(f"wrote {p}")
        return 0
    if result.simulation is None or not result.simulation.columns:
        raise GncsimInputError("--compare needs a stored simulation with data (run it in OpenRocket and save)",
                               file=design)
    from ..build import build_plant, load_model
    from ..flight.simulation import simulate
    from .comparison import comparison_table, compare_with_openrocket, plot_openrocket_comparison

    model = load_model(output)
    flown = simulate(build_plant(model))
    cmp = compare_with_openrocket(flown, result.simulation,
                                  title=f"{model.rocket.name}: gncsim vs OpenRocket ({design.name}, "
                                        f"simulation {result.simulation.index})")
    png = plot_openrocket_comparison(cmp, output.with_name(output.stem + "_openrocket.png"))
    written.append(png)
    if as_json:
        _echo(json.dumps({"written": [str(p) for p in written], "warnings": result.warnings,
                          "dropped": result.dropped, "comparison": cmp.to_dict()},
                         default=lambda v: None))
    else:
        for p in written:
            _echo(f"wrote {p}")
        _echo(comparison_table(cmp))
    if flown.failed():
        _echo(f"flight stopped: {flown.failure_reason()}", err=True)
        return 3
    return 0


def run_export(rocket: Path, ork: Path) -> int:
    """Write ``rocket`` (a rocket file) as the OpenRocket design ``ork``. Returns 0."""
    from ..build import build_model
    from ..config.loader import load_rocket_file
    from .export import export_rocket

    ork = Path(ork)
    if ork.suffix.lower() != ".ork":
        raise GncsimInputError("the OpenRocket file must end in .ork", file=ork)
    loaded = load_rocket_file(rocket)
    model = build_model(loaded)
    notes = export_rocket(loaded, model, ork)
    for n in notes:
        _echo(f"warning: {n}", err=True)
    _echo(f"wrote {ork}")
    return 0
