"""A rocket's aerodynamic characteristics against Mach, and its static margin along the flight.

What ``gncsim aero`` prints, writes and plots:

* CNα, CP and the zero-lift axial coefficient CA0 (power off and on) against
  Mach number, for the built-in estimator (:mod:`gncsim.aero.estimator`) and,
  when there are DATCOM tables (``aero.source: datcom``, ``aero.tables``, or a
  stored DATCOM output given on the command line), for DATCOM side by side;
  with ``aero.drag_curve``, the CA0 the flight uses as well;
* the estimator's drag build-up (:func:`gncsim.aero.drag_buildup.drag_breakdown`)
  in OpenRocket's categories (:data:`DRAG_CATEGORIES`);
* the static margin ``(x_cp(M) − x_cg(t))/d`` against time from lift-off to
  apogee of the flight, with the CP of the tables the flight uses at the flight's
  Mach number and the CG of the mass model (eq. (17)) at the flight's mass.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = [
    "DISPLAY_MACH",
    "DRAG_CATEGORIES",
    "AERO_PLOTS",
    "coefficient_curves",
    "drag_categories",
    "StaticMarginHistory",
    "static_margin_history",
    "AeroCharacteristics",
    "aero_characteristics",
    "aero_text",
    "plot_aero",
]

#: Mach numbers of the printed tables (those up to the tables' highest Mach are shown).
DISPLAY_MACH = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 1.05, 1.1, 1.2, 1.5, 2.0, 2.5, 3.0)

#: OpenRocket's categories of the drag build-up: (label, keys of ``drag_breakdown`` summed).
DRAG_CATEGORIES = (
    ("body friction", ("friction_body",)),
    ("fin friction", ("friction_fins",)),
    ("nose pressure", ("nose_pressure",)),
    ("fin pressure", ("fin_leading_edge", "fin_trailing_edge")),
    ("boat tail", ("boattail_pressure",)),
    ("base", ("base",)),
)

#: PNG files written by :func:`plot_aero`, in order.
AERO_PLOTS = ("aero_coefficients", "drag_breakdown", "static_margin")


def coefficient_curves(tables, mach) -> dict:
    """CNα, CP and CA0 of a set of :class:`~gncsim.aero.tables.AeroTables` at the Mach numbers ``mach``.

    Parameters
    ----------
    tables : AeroTables
        Any source's tables.
    mach : array_like
        Mach numbers (the tables are interpolated, and held at their last value beyond their grid).

    Returns
    -------
    dict
        ``mach``, ``cn_alpha`` (1/rad, whole rocket, α → 0), ``cp_m`` (m from the nose tip),
        ``ca0_power_off`` and ``ca0_power_on`` (α = 0), each a list of floats.
    """
    m = [float(x) for x in np.atleast_1d(mach)]
    return {
        "mach": m,
        "cn_alpha": [tables.cn_alpha(x) for x in m],
        "cp_m": [tables.cp(x) for x in m],
        "ca0_power_off": [tables.ca(x, 0.0, False) for x in m],
        "ca0_power_on": [tables.ca(x, 0.0, True) for x in m],
    }


def drag_categories(drag: dict) -> dict:
    """The drag build-up summed into :data:`DRAG_CATEGORIES`, power off.

    Parameters
    ----------
    drag : dict
        The result of :func:`gncsim.aero.drag_buildup.drag_breakdown` (``notes["drag"]`` of the
        estimator's tables).

    Returns
    -------
    dict
        One list of coefficients (on the reference area) per category label, plus ``total``
        (``ca0_power_off``) and ``base, power on``. The categories add up to ``total``.
    """
    out = {label: [float(v) for v in sum(np.asarray(drag[k], dtype=float) for k in keys)]
           for label, keys in DRAG_CATEGORIES}
    out["total"] = [float(v) for v in drag["ca0_power_off"]]
    out["base, power on"] = [float(v) for v in drag["base_power_on"]]
    return out


@dataclass(frozen=True)
class StaticMarginHistory:
    """The static margin along a flight, from the first log row to apogee.

    Attributes
    ----------
    time_s, mach, xcg_m, cp_m, margin_cal : ndarray
        Time, Mach number, CG station (eq. (17)), CP station of the flown tables at that
        Mach, and the margin ``(cp − cg)/d`` in calibres, row by row.
    rail_exit_time_s, rail_exit_margin_cal : float
        The instant the rocket leaves the rail and its margin (the flight summary's
        ``static_margin_rail_exit_cal``).
    source : str
        The tables whose CP is used (the flight's: ``estimator``, ``datcom``, with
        ``+ drag curve`` when one replaces CA).
    """

    time_s: np.ndarray
    mach: np.ndarray
    xcg_m: np.ndarray
    cp_m: np.ndarray
    margin_cal: np.ndarray
    rail_exit_time_s: float
    rail_exit_margin_cal: float
    source: str

    def at(self, t: float) -> float:
        """The margin at time ``t``, calibres (linear between rows)."""
        return float(np.interp(t, self.time_s, self.margin_cal))

    def minimum(self) -> tuple[float, float]:
        """``(time_s, margin_cal)`` of the smallest margin after rail exit."""
        after = self.time_s >= self.rail_exit_time_s
        if not np.any(after):
            return float("nan"), float("nan")
        k = int(np.argmin(np.where(after, self.margin_cal, np.inf)))
        return float(self.time_s[k]), float(self.margin_cal[k])


def static_margin_history(result, rocket, i: int = 0) -> StaticMarginHistory:
    """The static margin of flight ``i`` of ``result`` against time, up to apogee.

    Parameters
    ----------
    result : BatchResult
        A flown batch with its log (:func:`gncsim.flight.simulation.simulate` with ``log=True``).
    rocket : Rocket
        The flight's rocket (its tables give the CP, its geometry the calibre).
    i : int
        Flight index.

    Returns
    -------
    StaticMarginHistory
        The rows from the log's start to apogee (or to the log's end) where the CG is
        defined (the log leaves it undefined under a parachute).
    """
    from gncsim.dynamics import layout as L

    log = result.flight_log(i)
    t, mach, xcg, phase = log["time_s"], log["mach"], log["xcg_m"], log["phase"]
    apogee = result.event("apogee_time", i)
    keep = np.isfinite(xcg) & np.isin(phase, (L.RAIL, L.POWERED, L.COAST))
    if np.isfinite(apogee):
        keep &= t <= apogee + 1e-9
    t, mach, xcg = t[keep], mach[keep], xcg[keep]
    cp = np.array([rocket.aero.cp(float(m)) for m in mach])
    return StaticMarginHistory(t, mach, xcg, cp, (cp - xcg) / rocket.geometry.diameter,
                               result.event("rail_exit_time", i), float(result.static_margin_at_rail_exit(i)),
                               rocket.aero.source)


@dataclass(frozen=True)
class AeroCharacteristics:
    """Everything ``gncsim aero`` reports for one rocket file.

    Attributes
    ----------
    name : str
        The rocket's name.
    estimator : dict
        :func:`coefficient_curves` of the estimator's tables on their own Mach grid, plus
        ``fin_body_interference`` and ``drag_breakdown`` (:func:`drag_categories`).
    datcom : dict or None
        :func:`coefficient_curves` of DATCOM's tables on their own Mach grid, plus ``origin``
        (where they came from); None without DATCOM tables.
    drag_curve : dict or None
        :func:`coefficient_curves` of the flown tables when ``aero.drag_curve`` replaces CA
        (the CA0 columns are the curve's), on the estimator's grid; else None.
    margin : StaticMarginHistory
        The static margin along the flight.
    """

    name: str
    estimator: dict
    datcom: dict | None
    drag_curve: dict | None
    margin: StaticMarginHistory

    def to_dict(self) -> dict:
        """A JSON-ready dict (through :func:`gncsim.jsonsafe.json_safe`; NaN becomes null)."""
        from gncsim.jsonsafe import json_safe

        m = self.margin
        t_min, margin_min = m.minimum()
        return json_safe({
            "rocket": self.name,
            "estimator": self.estimator,
            "datcom": self.datcom,
            "drag_curve": self.drag_curve,
            "static_margin": {
                "source": m.source,
                "rail_exit_time_s": m.rail_exit_time_s,
                "rail_exit_cal": m.rail_exit_margin_cal,
                "min_after_rail_exit_cal": margin_min,
                "min_after_rail_exit_time_s": t_min,
                "time_s": m.time_s, "mach": m.mach, "xcg_m": m.xcg_m, "cp_m": m.cp_m, "margin_cal": m.margin_cal,
            },
        })


def _check_reference_area(path: Path, reference_area: float) -> None:
    """Refuse a DATCOM output run for another rocket: its SREF must be this rocket's π r².

    DATCOM prints SREF with three decimals, so the test allows half a unit of the last printed digit
    plus 1 %.
    """
    from gncsim.aero.datcom import parse_output
    from gncsim.errors import GncsimInputError

    srefs = {round(t.condition.sref, 9) for c in parse_output(path).cases for t in c.static
             if np.isfinite(t.condition.sref) and t.condition.sref > 0}
    for sref in sorted(srefs):
        if abs(sref - reference_area) > 0.0005 + 0.01 * reference_area:
            raise GncsimInputError(f"this DATCOM output is for another rocket: its reference area SREF is {sref:.6g} m², "
                                   f"this rocket's is {reference_area:.6g} m² (π r²); give the output of the deck "
                                   f"`gncsim datcom` writes for this file", file=path)


def _datcom_tables(loaded, geometry, moment_reference: float, datcom_file: Path | None):
    """DATCOM's own tables and where they came from, or ``(None, None)``."""
    from gncsim.aero.datcom import load_tables
    from gncsim.build import datcom_tables, locate_error
    from gncsim.errors import GncsimInputError

    cfg = loaded.config.aero
    if datcom_file is not None:
        try:
            if datcom_file.suffix.lower() != ".json":
                _check_reference_area(datcom_file, geometry.reference_area)
            return load_tables(datcom_file, geometry), f"{datcom_file} (--datcom)"
        except GncsimInputError as exc:
            raise GncsimInputError(exc.message, file=exc.file or datcom_file, line=exc.line,
                                   field="--datcom" if exc.field in (None, "aero.tables") else exc.field) from None
    if cfg.source == "datcom":
        tables = datcom_tables(loaded, geometry, moment_reference)
        origin = (f"aero.tables {loaded.resolve(cfg.tables)}" if cfg.tables is not None
                  else f"DATCOM run ({tables.notes.get('datcom', {}).get('cache', {}).get('file', '?')})")
        return tables, origin
    if cfg.tables is not None:
        try:
            return load_tables(loaded.resolve(cfg.tables), geometry), f"aero.tables {loaded.resolve(cfg.tables)}"
        except GncsimInputError as exc:
            raise locate_error(loaded, exc) from None
    return None, None


def aero_characteristics(loaded, model, software=None, datcom_file: Path | None = None) -> AeroCharacteristics:
    """Compute what ``gncsim aero`` reports, flying the rocket to apogee for the margin.

    Parameters
    ----------
    loaded : LoadedRocket
        The validated rocket file.
    model : FlightModel
        Its model (:func:`gncsim.build.build_model`).
    software : FlightSoftware, optional
        Its flight software (the margin follows the flight it flies).
    datcom_file : Path, optional
        A stored DATCOM output (for006) or gncsim table file to compare with, for a rocket
        whose file names none.

    Returns
    -------
    AeroCharacteristics

    Raises
    ------
    GncsimInputError
        An unreadable DATCOM file, or DATCOM tables the file asks for that cannot be made.
    """
    from gncsim.build import build_plant, estimator_source
    from gncsim.flight.simulation import simulate

    rocket = model.rocket
    geometry = rocket.geometry
    est = estimator_source(loaded, geometry, rocket.mass.dry_cg)
    estimator = coefficient_curves(est, est.mach)
    estimator["fin_body_interference"] = est.notes["fin_body_interference"]
    estimator["drag_breakdown"] = drag_categories(est.notes["drag"])
    dat, origin = _datcom_tables(loaded, geometry, rocket.mass.dry_cg, datcom_file)
    datcom = None
    if dat is not None:
        datcom = coefficient_curves(dat, dat.mach)
        datcom["origin"] = origin
    drag_curve = coefficient_curves(rocket.aero, est.mach) if "drag curve" in rocket.aero.source else None
    to_apogee = dataclasses.replace(model, settings=dataclasses.replace(model.settings, stop_at_apogee=True))
    result = simulate(build_plant(to_apogee), software, log=True)
    return AeroCharacteristics(rocket.name, estimator, datcom, drag_curve, static_margin_history(result, rocket))


def _at(curves: dict | None, key: str, mach: float) -> float:
    if curves is None or mach > curves["mach"][-1] + 1e-9:
        return float("nan")
    return float(np.interp(mach, curves["mach"], curves[key]))


def _cell(value: float, fmt: str) -> str:
    return "—" if not np.isfinite(value) else format(value, fmt)


def aero_text(ch: AeroCharacteristics) -> str:
    """The three tables ``gncsim aero`` prints: coefficients, drag breakdown, static margin.

    The coefficients are printed at :data:`DISPLAY_MACH` and at DATCOM's own Mach numbers; the
    DATCOM columns only at DATCOM's Mach numbers ("—" elsewhere).

    Built with :func:`gncsim.console.text_table` and rendered with :func:`gncsim.console.render_text`.
    """
    from rich.markup import escape

    from gncsim.console import render_text, text_table

    def table(title, columns, rows):  # the title on its own line (never wrapped), headers taken literally
        return title + "\n" + render_text(text_table([(escape(c), j) for c, j in columns], rows))

    est, dat, dc = ch.estimator, ch.datcom, ch.drag_curve
    top = est["mach"][-1] + 1e-9
    machs = sorted({round(m, 6) for m in DISPLAY_MACH if m <= top} | {round(m, 6) for m in (dat or {}).get("mach", [])
                                                                     if 0.0 < m <= top})

    def at_datcom(key, m):  # DATCOM only at its own Mach numbers: no values between them are printed
        return _at(dat, key, m) if any(abs(m - x) < 1e-6 for x in dat["mach"]) else float("nan")

    cols = [("Mach", "right"), ("CNα est [1/rad]", "right")] + ([("CNα DATCOM", "right")] if dat else [])
    cols += [("CP est [m]", "right")] + ([("CP DATCOM", "right")] if dat else [])
    cols += [("CA0 est off", "right"), ("CA0 est on", "right")] + ([("CA0 DATCOM", "right")] if dat else [])
    cols += [("CA0 drag curve", "right")] if dc else []
    rows = []
    for m in machs:
        row = [f"{m:.2f}", _cell(_at(est, "cn_alpha", m), ".3f")] + ([_cell(at_datcom("cn_alpha", m), ".3f")] if dat else [])
        row += [_cell(_at(est, "cp_m", m), ".3f")] + ([_cell(at_datcom("cp_m", m), ".3f")] if dat else [])
        row += [_cell(_at(est, "ca0_power_off", m), ".3f"), _cell(_at(est, "ca0_power_on", m), ".3f")]
        row += [_cell(at_datcom("ca0_power_off", m), ".3f")] if dat else []
        row += [_cell(_at(dc, "ca0_power_off", m), ".3f")] if dc else []
        rows.append(row)
    title = (f"{ch.name}: aerodynamics against Mach (estimator, fin-body interference "
             f"{est['fin_body_interference']}" + (f"; DATCOM from {dat['origin']}" if dat else "; no DATCOM tables")
             + "; CP from the nose tip, CA0 at α = 0, sea level)")
    parts = [table(title, cols, rows)]

    drag = est["drag_breakdown"]
    labels = [label for label, _ in DRAG_CATEGORIES] + ["total", "base, power on"]
    drows = [[f"{m:.2f}"] + [_cell(float(np.interp(m, est["mach"], drag[k])), ".3f") for k in labels] for m in machs]
    parts.append(table("Estimator's drag build-up, power off (coefficients on the reference area)",
                       [("Mach", "right")] + [(k, "right") for k in labels], drows))

    mg = ch.margin
    t_min, m_min = mg.minimum()
    k_max = int(np.argmax(mg.mach)) if len(mg.mach) else None
    events = [("rail exit", mg.rail_exit_time_s), ("max Mach", float(mg.time_s[k_max]) if k_max is not None else np.nan),
              ("least margin", t_min), ("apogee", float(mg.time_s[-1]) if len(mg.time_s) else np.nan)]
    mrows = []
    for label, t in events:
        if not np.isfinite(t):
            mrows.append([label, "—", "—", "—", "—", "—"])
            continue
        vals = [float(np.interp(t, mg.time_s, a)) for a in (mg.mach, mg.xcg_m, mg.cp_m, mg.margin_cal)]
        if label == "rail exit":
            vals[3] = mg.rail_exit_margin_cal
        mrows.append([label, f"{t:.2f}", f"{vals[0]:.3f}", f"{vals[1]:.3f}", f"{vals[2]:.3f}", f"{vals[3]:.2f}"])
    parts.append(table(f"Static margin along the flight (CP of the flown tables: {mg.source})",
                       [("", "left"), ("time [s]", "right"), ("Mach", "right"), ("CG [m]", "right"), ("CP [m]", "right"),
                        ("margin [cal]", "right")], mrows))
    return "\n\n".join(parts)


def plot_aero(ch: AeroCharacteristics, folder: str | Path) -> list[Path]:
    """Write the PNG figures of :data:`AERO_PLOTS` into ``folder`` and return their paths.

    ``aero_coefficients.png``: CNα, CP and CA0 against Mach, estimator and DATCOM (and the
    drag curve); ``drag_breakdown.png``: the estimator's build-up stacked by category;
    ``static_margin.png``: the margin and the Mach number against time.
    """
    from matplotlib.figure import Figure

    folder = Path(folder)
    est, dat, dc = ch.estimator, ch.datcom, ch.drag_curve
    written = []

    fig = Figure(figsize=(8, 10), constrained_layout=True)
    axes = fig.subplots(3, 1, sharex=True)
    for ax, key, label in zip(axes, ("cn_alpha", "cp_m", "ca0_power_off"), ("CNα [1/rad]", "CP [m from nose]", "CA0")):
        ax.plot(est["mach"], est[key], label="estimator" + (" (power off)" if key.startswith("ca0") else ""))
        if key.startswith("ca0"):
            ax.plot(est["mach"], est["ca0_power_on"], "--", label="estimator (power on)")
        if dat:
            ax.plot(dat["mach"], dat[key], "o-", ms=3, label="DATCOM")
        if dc and key.startswith("ca0"):
            ax.plot(dc["mach"], dc["ca0_power_off"], ":", label="drag curve (flown)")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    axes[1].invert_yaxis()  # aft is down, as on a drawing of the rocket standing
    axes[-1].set_xlabel("Mach")
    fig.suptitle(f"{ch.name}: aerodynamic coefficients")
    written.append(folder / "aero_coefficients.png")
    fig.savefig(written[-1], dpi=110)

    fig = Figure(figsize=(8, 5), constrained_layout=True)
    ax = fig.subplots()
    drag = est["drag_breakdown"]
    labels = [label for label, _ in DRAG_CATEGORIES]
    ax.stackplot(est["mach"], *[drag[label] for label in labels], labels=labels)
    ax.set_xlabel("Mach")
    ax.set_ylabel("CA0 (power off)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(f"{ch.name}: estimator's drag build-up")
    written.append(folder / "drag_breakdown.png")
    fig.savefig(written[-1], dpi=110)

    fig = Figure(figsize=(8, 5), constrained_layout=True)
    ax = fig.subplots()
    mg = ch.margin
    ax.plot(mg.time_s, mg.margin_cal, label="static margin")
    ax.axvline(mg.rail_exit_time_s, color="grey", ls=":", lw=1)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("static margin [cal]")
    ax.grid(True, alpha=0.3)
    ax2 = ax.twinx()
    ax2.plot(mg.time_s, mg.mach, color="tab:orange", lw=1, label="Mach")
    ax2.set_ylabel("Mach")
    ax.set_title(f"{ch.name}: static margin to apogee (CP: {mg.source}; dotted: rail exit)")
    written.append(folder / "static_margin.png")
    fig.savefig(written[-1], dpi=110)
    return written
