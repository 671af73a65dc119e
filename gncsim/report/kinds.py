"""Section kinds of a report: which output folders they read, and what they take from them.

A section kind is a :class:`SectionKind`: a name, a template partial
(``templates/sections/<name>.html``), a test that tells whether a folder holds
that kind of output, and a loader that turns the folder into the partial's
context. :data:`SECTION_KINDS` lists them in the order sections appear; one
folder may hold several kinds (``fly`` and ``compare`` both default to
``flights/<rocket>``). A new kind (the ``design`` output of a later
``gncsim design``) is one more loader registered with :func:`register` plus one
template partial; nothing else changes.

The loaders read only the files the commands write (``summary.json``,
``log.parquet``, ``manifest.json``, ``results.parquet``, ``sweep.json``,
``comparison.json``, ``provenance-<command>.json``, the PNG plots) and raise
:class:`~gncsim.errors.GncsimInputError` for a missing or corrupt one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ..analysis.report import SUMMARY_LABELS
from ..errors import GncsimInputError
from ..flight.log import SUMMARY_KEYS
from .figures import Figure, histogram_figure, png_file_uri
from .sources import read_json, read_provenance, read_table, read_trajectories, rocket_source

__all__ = ["OutputFolder", "Section", "SectionKind", "SECTION_KINDS", "register", "load_sections",
           "FLIGHT_PLOTS", "OUTCOME_LABELS"]

#: Plots of ``gncsim fly --plots``, in the order shown, with their captions.
FLIGHT_PLOTS = {
    "altitude": "Altitude above ground, with the flight phases",
    "speed_mach": "Speed, vertical speed and Mach number",
    "attitude": "Attitude (roll, pitch, yaw), angle of attack and body rates",
    "trajectory_3d": "3-D trajectory",
    "ground_track": "Ground track",
}
#: Outcome key → (label, unit, format), from the flight summary table.
OUTCOME_LABELS = {k: (label, unit, fmt) for k, label, unit, fmt in SUMMARY_LABELS}
OUTCOME_LABELS.update({
    "burnout_altitude_m": ("burnout altitude", "m", "{:.1f}"),
    "apogee_east_m": ("apogee east", "m", "{:.1f}"), "apogee_north_m": ("apogee north", "m", "{:.1f}"),
    "landing_vertical_speed_mps": ("landing vertical speed", "m/s", "{:.2f}"),
    "end_time_s": ("end of simulation", "s", "{:.2f}"),
    "max_vertical_speed_mps": ("max vertical speed", "m/s", "{:.2f}"),
})
_MC_TABLE = ("apogee_m", "apogee_time_s", "max_speed_mps", "max_mach", "max_acceleration_mps2",
             "rail_exit_speed_mps", "static_margin_rail_exit_cal", "landing_time_s", "landing_radius_m",
             "landing_speed_mps")
_MC_HISTOGRAMS = ("landing_radius_m", "max_speed_mps", "rail_exit_speed_mps", "static_margin_rail_exit_cal")
_LOG_COLUMNS = ("time_s", "x_east_m", "y_north_m", "altitude_agl_m", "speed_mps")
#: Failed samples listed one by one (the rest are counted by reason).
MAX_FAILED_ROWS = 200


@dataclass
class OutputFolder:
    """One output folder given to ``gncsim report``, with its provenance."""

    path: Path
    provenance: dict | None = None


@dataclass
class Section:
    """One section of the report: its kind, folder, title and template context."""

    kind: "SectionKind"
    folder: OutputFolder
    title: str
    context: dict
    rocket_source: object = None
    anchor: str = ""
    rocket: object = None  # the RocketView, attached by the renderer


@dataclass(frozen=True)
class SectionKind:
    """A kind of output folder and how to show it.

    Attributes
    ----------
    name : str
        Short name (``flight``); the partial is ``sections/<name>.html``.
    command : str
        The gncsim command that writes this output (its provenance is ``provenance-<command>.json``).
    claims : callable
        ``claims(path) -> bool``: whether the folder holds this kind of output.
    load : callable
        ``load(folder) -> (title, context, rocket_source)``.
    """

    name: str
    command: str
    claims: Callable[[Path], bool]
    load: Callable[[OutputFolder], tuple]

    @property
    def template(self) -> str:
        """Template partial of the section."""
        return f"sections/{self.name}.html"


SECTION_KINDS: list[SectionKind] = []


def register(kind: SectionKind) -> SectionKind:
    """Add a section kind (sections appear in registration order)."""
    SECTION_KINDS.append(kind)
    return kind


def _fmt(v, fmt="{:.4g}"):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    return fmt.format(v)


def _label(key):
    return OUTCOME_LABELS.get(key, (key.replace("_", " "), "", "{:.4g}"))


def _png(path: Path, caption: str) -> Figure:
    return Figure(png_file_uri(path), caption, path.name)


# ------------------------------------------------------------------------------------------ flight
def _is_flight(path: Path) -> bool:
    return (path / "summary.json").is_file() and not _is_montecarlo(path)


def _columns(table) -> dict:
    """A pyarrow table as numpy columns (text as object arrays, without pyarrow's pandas shim)."""
    import pyarrow as pa

    out = {}
    for name in table.column_names:
        col = table.column(name)
        if pa.types.is_string(col.type) or pa.types.is_large_string(col.type) or pa.types.is_dictionary(col.type):
            out[name] = np.array([str(v) if v is not None else "" for v in col.to_pylist()], dtype=object)
        else:
            out[name] = col.to_numpy()
    return out


def _read_log(path: Path):
    for name in ("log.parquet", "log.csv"):
        if (path / name).exists():
            table = read_table(path / name, _LOG_COLUMNS)
            return {c: v for c, v in _columns(table).items() if c != "phase_name"}
    return None


def _load_flight(folder: OutputFolder):
    from .kml import flight_events

    path = folder.path
    summary = read_json(path / "summary.json", SUMMARY_KEYS + ("status",))
    log = _read_log(path)
    rows = []
    for key, label, unit, fmt in SUMMARY_LABELS:
        v = summary.get(key)
        if v is not None and not isinstance(v, (int, float)):
            raise GncsimInputError(f"{key} must be a number, found {v!r}", file=path / "summary.json")
        rows.append({"key": key, "label": label, "unit": unit, "value": _fmt(v, fmt), "raw": v})
    events = flight_events(summary, log)
    figures = []
    known = set()
    for stem, caption in FLIGHT_PLOTS.items():
        if (path / f"{stem}.png").exists():
            figures.append(_png(path / f"{stem}.png", caption))
            known.add(f"{stem}.png")
    if not figures and log is not None and "q0" in log:
        figures = _draw_flight_plots(log)
    # any other plot in the folder (sensors, navigation, control), except the comparison's
    for p in sorted(path.glob("*.png")):
        if p.name not in known and p.name != "comparison.png":
            figures.append(_png(p, p.stem.replace("_", " ")))
    prov = folder.provenance
    title = "Flight"
    ctx = {"summary": summary, "rows": rows, "events": events, "figures": figures, "has_log": log is not None,
           "status": summary.get("status", "ok"), "reason": summary.get("reason", "")}
    return title, ctx, rocket_source(prov), log


def _draw_flight_plots(log) -> list:
    """The ``--plots`` figures drawn from the log, for a folder written without ``--plots``."""
    import tempfile

    from ..analysis.plots import plot_flight

    with tempfile.TemporaryDirectory() as tmp:
        paths = plot_flight(log, tmp)
        return [Figure(png_file_uri(p), FLIGHT_PLOTS.get(p.stem, p.stem), "") for p in paths]


def _flight_loader(folder):
    title, ctx, src, log = _load_flight(folder)
    ctx["log"] = log
    return title, ctx, src


# -------------------------------------------------------------------------------------- Monte Carlo
def _is_montecarlo(path: Path) -> bool:
    return any((path / name).exists() for name in ("manifest.json", "results.parquet", "parts"))


def _distribution_text(spec: dict) -> str:
    if "uniform" in spec:
        lo, hi = spec["uniform"]
        return f"uniform on [{lo:.6g}, {hi:.6g}]"
    if "gaussian" in spec:
        three = spec["gaussian"]
        return f"normal, mean {spec.get('mean', float('nan')):.6g}, σ {three / 3:.4g} (3σ = {three:.4g})"
    if "value" in spec:
        return f"fixed at {spec['value']:.6g}"
    return ", ".join(f"{k} {v}" for k, v in spec.items())


def _load_montecarlo(folder: OutputFolder):
    from ..dispersion.parameters import PARAMETERS
    from ..dispersion.store import FORMAT

    path = folder.path
    manifest = read_json(path / "manifest.json", ("format", "n", "seed", "parameters"))
    if manifest["format"] != FORMAT:
        raise GncsimInputError(f"unknown Monte Carlo run format {manifest['format']!r}", file=path / "manifest.json")
    summary = read_json(path / "summary.json", ("n", "n_failed", "seed", "landing_ellipses", "apogee_m"))
    results = read_table(path / "results.parquet", ("sample", "status", "reason") + SUMMARY_KEYS)
    cols = _columns(results)
    ok = cols["status"] == "ok"
    dispersion = []
    for name, spec in manifest["parameters"].items():
        p = PARAMETERS.get(name)
        dispersion.append({"name": name, "description": p.description if p else "rocket-file field",
                           "unit": p.unit if p else "", "distribution": _distribution_text(spec)})
    level = summary.get("confidence_level", 0.95)
    stats = []
    for key in _MC_TABLE:
        s = summary.get(key)
        if not isinstance(s, dict):
            continue
        label, unit, _ = _label(key)
        ci = s.get("ci") or {}
        stats.append({"key": key, "label": label, "unit": unit, "count": s.get("count"),
                      **{k: _fmt(s.get(k), "{:.5g}") for k in ("mean", "std", "min", "p01", "p05", "p50", "p95", "p99",
                                                                "max")},
                      "raw": {k: s.get(k) for k in ("mean", "p05", "p50", "p95")},
                      "ci": {k: (f"[{_fmt(v[0], '{:.5g}')}, {_fmt(v[1], '{:.5g}')}]" if v else "—")
                             for k, v in ((k, ci.get(k)) for k in ("mean", "p05", "p50", "p95"))}})
    ellipses = [{"probability": f"{e['probability']:.0%}", "center": f"{e['center_east']:.1f} E, {e['center_north']:.1f} N",
                 "axes": f"{e['semi_major']:.1f} × {e['semi_minor']:.1f}", "angle": f"{e['angle_deg']:.1f}",
                 "coverage": f"{e['coverage']:.1%}"} for e in summary["landing_ellipses"]]
    figures = {}
    for stem, caption in (("landing_dispersion", "Landing points and dispersion ellipses"),
                          ("apogee_histogram", "Apogee"), ("trajectories", "3-D trajectories of the first samples")):
        if (path / f"{stem}.png").exists():
            figures[stem] = _png(path / f"{stem}.png", caption)
    histograms = [Figure(histogram_figure(cols[k][ok], f"{_label(k)[0]} [{_label(k)[1]}]"), _label(k)[0])
                  for k in _MC_HISTOGRAMS if k in cols and ok.any()]
    failed_idx = np.nonzero(~ok)[0]
    failed = [{"sample": int(cols["sample"][i]), "status": str(cols["status"][i]), "reason": str(cols["reason"][i])}
              for i in failed_idx[:MAX_FAILED_ROWS]]
    reasons = summary.get("failures") or {}
    requirements = [{"requirement": r.get("requirement", ""), "value": _fmt(r.get("value"), "{:.6g}"),
                     "passed": bool(r.get("passed")), "margin": _fmt(r.get("margin"), "{:+.6g}")}
                    for r in summary.get("requirements", []) or []]
    ctx = {"manifest": manifest, "summary": summary, "dispersion": dispersion, "stats": stats, "level": level,
           "ellipses": ellipses, "figures": figures, "histograms": histograms, "failed": failed,
           "n_failed_hidden": max(0, failed_idx.size - MAX_FAILED_ROWS), "reasons": reasons,
           "requirements": requirements, "landing_east": cols["landing_east_m"][ok],
           "landing_north": cols["landing_north_m"][ok], "trajectories": read_trajectories(path)}
    return "Monte Carlo", ctx, rocket_source(folder.provenance, manifest.get("rocket"))


# ------------------------------------------------------------------------------------------- sweep
def _is_sweep(path: Path) -> bool:
    return (path / "sweep.json").is_file()


def _load_sweep(folder: OutputFolder):
    path = folder.path
    data = read_json(path / "sweep.json", ("parameters", "points", "n", "n_failed"))
    if not isinstance(data["parameters"], list) or not isinstance(data["points"], list):
        raise GncsimInputError("'parameters' and 'points' must be lists", file=path / "sweep.json")
    axes = [p["name"] for p in data["parameters"]]
    shown = ("apogee_m", "max_speed_mps", "rail_exit_speed_mps", "static_margin_rail_exit_cal", "landing_radius_m")
    points = []
    for p in data["points"]:
        missing = [k for k in (*axes, "status", *shown) if k not in p]
        if missing:
            raise GncsimInputError(f"a point lacks {', '.join(missing)}", file=path / "sweep.json")
        points.append({"axis_cells": [_fmt(p[a], "{:.5g}") for a in axes],
                       "outcome_cells": [_fmt(p[k], _label(k)[2]) for k in shown],
                       "status": p["status"], "reason": p.get("reason", "")})
    figures = [_png(path / "sweep.png", "Outcomes against the swept parameters")] if (path / "sweep.png").exists() else []
    ctx = {"parameters": data["parameters"], "axes": axes, "columns": [_label(k) for k in shown], "points": points,
           "n": data["n"], "n_failed": data["n_failed"], "figures": figures}
    return "Sweep", ctx, rocket_source(folder.provenance)


# -------------------------------------------------------------------------------------- comparison
def _is_comparison(path: Path) -> bool:
    return (path / "comparison.json").is_file()


def _load_comparison(folder: OutputFolder):
    path = folder.path
    data = read_json(path / "comparison.json", ("quantities", "measured_source"))
    if not isinstance(data["quantities"], dict):
        raise GncsimInputError("'quantities' must be an object", file=path / "comparison.json")
    rows = []
    for key, q in data["quantities"].items():
        if not isinstance(q, dict):
            raise GncsimInputError(f"quantity {key!r} must be an object", file=path / "comparison.json")
        rel = q.get("relative_error")
        rows.append({"key": key, "label": q.get("label", key), "unit": q.get("unit", ""),
                     "measured": _fmt(q.get("measured"), "{:.4g}"), "simulated": _fmt(q.get("simulated"), "{:.4g}"),
                     "error": _fmt(q.get("error"), "{:+.3g}"), "relative": _fmt(None if rel is None else 100 * rel,
                                                                                 "{:+.2f} %")})
    figures = [_png(path / "comparison.png", "Simulated against measured")] if (path / "comparison.png").exists() else []
    ctx = {"data": data, "rows": rows, "figures": figures}
    return "Comparison with a measured flight", ctx, rocket_source(folder.provenance)


register(SectionKind("flight", "fly", _is_flight, _flight_loader))
register(SectionKind("montecarlo", "montecarlo", _is_montecarlo, _load_montecarlo))
register(SectionKind("sweep", "sweep", _is_sweep, _load_sweep))
register(SectionKind("comparison", "compare", _is_comparison, _load_comparison))


def load_sections(directories) -> list[Section]:
    """The sections of every folder, in the order given (and, within a folder, in kind order).

    Raises
    ------
    GncsimInputError
        For a folder that is not a gncsim output, or a missing or corrupt file in one.
    """
    sections = []
    for d in directories:
        path = Path(d)
        if not path.is_dir():
            raise GncsimInputError("not a folder" if path.exists() else "folder not found", file=path)
        kinds = [k for k in SECTION_KINDS if k.claims(path)]
        if not kinds:
            raise GncsimInputError("not a gncsim output folder (no summary.json, manifest.json, sweep.json or "
                                   "comparison.json)", file=path)
        for kind in kinds:
            folder = OutputFolder(path, read_provenance(path, kind.command))
            title, ctx, src = kind.load(folder)
            sections.append(Section(kind, folder, title, ctx, src))
    return sections
