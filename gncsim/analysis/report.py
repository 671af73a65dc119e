"""Text reports of a flight: the summary table printed by ``gncsim fly``."""

from __future__ import annotations

__all__ = ["flight_table", "SUMMARY_LABELS"]

#: (key, label, unit, format) of the rows of the flight summary table.
SUMMARY_LABELS = (
    ("rail_exit_time_s", "rail exit", "s", "{:.3f}"),
    ("rail_exit_speed_mps", "rail exit speed", "m/s", "{:.2f}"),
    ("static_margin_rail_exit_cal", "static margin at rail exit", "cal", "{:.2f}"),
    ("burnout_time_s", "burnout", "s", "{:.3f}"),
    ("max_speed_mps", "max speed", "m/s", "{:.2f}"),
    ("max_mach", "max Mach", "", "{:.3f}"),
    ("max_acceleration_mps2", "max acceleration", "m/s²", "{:.2f}"),
    ("max_dynamic_pressure_pa", "max dynamic pressure", "Pa", "{:.0f}"),
    ("apogee_m", "apogee (AGL)", "m", "{:.1f}"),
    ("apogee_time_s", "apogee time", "s", "{:.3f}"),
    ("landing_time_s", "landing time", "s", "{:.2f}"),
    ("landing_east_m", "landing east", "m", "{:.1f}"),
    ("landing_north_m", "landing north", "m", "{:.1f}"),
    ("landing_radius_m", "landing distance", "m", "{:.1f}"),
    ("landing_speed_mps", "landing speed", "m/s", "{:.2f}"),
)


def flight_table(summary: dict, title: str = "") -> str:
    """The flight summary as an aligned text table, as ``gncsim fly`` prints it.

    Parameters
    ----------
    summary : dict
        :meth:`~gncsim.flight.log.BatchResult.summary` of the flight.
    title : str
        First line (the rocket name); none if empty.

    Returns
    -------
    str
        One row per :data:`SUMMARY_LABELS` entry (``—`` where the value is
        missing), one per parachute opening, then the status. Rendered by
        :func:`gncsim.console.render_text`: full width, never cut.
    """
    from ..console import render_text, text_table

    rows = []
    for key, label, unit, fmt in SUMMARY_LABELS:
        v = summary.get(key)
        rows.append((label, "—" if v is None else fmt.format(v), unit))
    for chute in summary.get("parachutes", []):
        t = chute.get("open_time_s")
        rows.append((f"{chute['name']} open", "—" if t is None else f"{t:.2f}", "s"))
    status = summary.get("status", "ok")
    rows.append(("status", status if status == "ok" else f"{status}: {summary.get('reason', '')}", ""))
    table = text_table([("quantity", "left"), ("value", "right"), ("unit", "left")], rows, title=title or None,
                       header=False)
    return render_text(table)
