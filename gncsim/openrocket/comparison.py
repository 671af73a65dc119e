"""The imported rocket flown by gncsim beside OpenRocket's stored simulation.

:func:`compare_with_openrocket` takes a flown gncsim flight and the stored
simulation of the .ork file it came from and sets side by side: apogee and
its time, max velocity, CG, CP and stability margin at rail exit and at
burnout (and against time), and the drag coefficient against Mach on the
ascent. :func:`comparison_table` prints them; :func:`plot_openrocket_comparison`
draws them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .stored_simulation import StoredSimulation

__all__ = ["ComparedQuantity", "OpenRocketComparison", "compare_with_openrocket", "comparison_table",
           "plot_openrocket_comparison"]


@dataclass(frozen=True)
class ComparedQuantity:
    """One quantity: gncsim's value, OpenRocket's, and the difference."""

    name: str
    unit: str
    gncsim: float
    openrocket: float

    @property
    def difference(self) -> float:
        """gncsim − OpenRocket."""
        return self.gncsim - self.openrocket

    @property
    def relative(self) -> float:
        """(gncsim − OpenRocket) / |OpenRocket| (NaN for a zero reference)."""
        return self.difference / abs(self.openrocket) if self.openrocket else math.nan

    def to_dict(self) -> dict:
        """As plain numbers."""
        return {"gncsim": self.gncsim, "openrocket": self.openrocket, "difference": self.difference,
                "relative": self.relative, "unit": self.unit}


@dataclass
class OpenRocketComparison:
    """The comparison of one flight with one stored simulation.

    Attributes
    ----------
    quantities : list of ComparedQuantity
    series : dict
        Time histories for the plot: ``gncsim`` and ``openrocket`` dicts of ``time``, ``altitude``,
        ``speed``, ``cg``, ``cp``, ``margin``, ``mach``, ``cd``.
    """

    title: str
    quantities: list = field(default_factory=list)
    series: dict = field(default_factory=dict)

    def quantity(self, name: str) -> ComparedQuantity:
        """A quantity by name."""
        for q in self.quantities:
            if q.name == name:
                return q
        raise KeyError(name)

    def to_dict(self) -> dict:
        """Name → values."""
        return {q.name: q.to_dict() for q in self.quantities}


def _at(t_query: float, t: np.ndarray, y: np.ndarray) -> float:
    ok = np.isfinite(y)
    if not ok.any() or t_query is None or not math.isfinite(t_query):
        return math.nan
    return float(np.interp(t_query, t[ok], y[ok]))


def compare_with_openrocket(result, sim: StoredSimulation, title: str = "") -> OpenRocketComparison:
    """Compare a flown gncsim flight (a :class:`~gncsim.flight.log.BatchResult`) with ``sim``."""
    rocket = result.plant.model.rocket
    log = result.flight_log()
    t = log["time_s"]
    mach = log["mach"]
    xcg = log["xcg_m"]
    ascent = t <= result.event("apogee_time")
    powered = np.asarray([rocket.motor(ti - rocket.ignition_time) > 0 for ti in t])
    cp = np.array([rocket.aero.cp(float(m)) for m in mach])
    margin = (cp - xcg) / rocket.geometry.diameter
    cd = np.array([rocket.aero.ca(float(m), 0.0, bool(p)) for m, p in zip(mach, powered)])
    g = {"time": t, "altitude": log["altitude_agl_m"], "speed": log["speed_mps"], "cg": xcg, "cp": cp,
         "margin": margin, "mach": mach, "cd": cd, "ascent": ascent}
    c = sim.columns
    ot = c["Time"]
    o_apogee_t = sim.time_to_optimum if sim.time_to_optimum is not None else sim.event_time("apogee")
    o_ascent = ot <= (o_apogee_t if o_apogee_t is not None else ot[-1])
    o = {"time": ot, "altitude": c.get("Altitude"), "speed": c.get("Total velocity"), "cg": c.get("CG location"),
         "cp": c.get("CP location"), "margin": c.get("Stability margin calibers"), "mach": c.get("Mach number"),
         "cd": c.get("Drag coefficient"), "ascent": o_ascent}
    out = OpenRocketComparison(title, series={"gncsim": g, "openrocket": o})
    q = out.quantities
    o_apogee = sim.optimum_altitude if sim.optimum_altitude is not None else float(np.nanmax(o["altitude"]))
    q.append(ComparedQuantity("apogee", "m", result.event("apogee_altitude"), o_apogee))
    if o_apogee_t is not None:
        q.append(ComparedQuantity("apogee time", "s", result.event("apogee_time"), o_apogee_t))
    if o["speed"] is not None:
        q.append(ComparedQuantity("max velocity", "m/s", result.event("max_speed"), float(np.nanmax(o["speed"]))))
    rail_g, rail_o = result.event("rail_exit_time"), sim.event_time("launchrod")
    burn_g, burn_o = result.event("burnout_time"), sim.event_time("burnout")
    if rail_o is not None:
        q.append(ComparedQuantity("rail exit velocity", "m/s", _at(rail_g, t, g["speed"]), _at(rail_o, ot, o["speed"])))
    for label, tg, to in (("rail exit", rail_g, rail_o), ("burnout", burn_g, burn_o)):
        if to is None:
            continue
        for key, name, unit in (("cg", "CG", "m"), ("cp", "CP", "m"), ("margin", "stability margin", "cal")):
            if o[key] is not None:
                q.append(ComparedQuantity(f"{name} at {label}", unit, _at(tg, t, g[key]), _at(to, ot, o[key])))
    if o["cd"] is not None and o["mach"] is not None:
        om, ocd = o["mach"][o_ascent], o["cd"][o_ascent]
        ok = np.isfinite(om) & np.isfinite(ocd) & (om > 0.05)
        coast_o = ok & (ot[o_ascent] > (burn_o if burn_o is not None else 0.0))
        for m_ref in (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8):
            sel = coast_o & (np.abs(om - m_ref) < 0.01)
            if sel.sum() >= 1:
                q.append(ComparedQuantity(f"Cd at Mach {m_ref:g} (coast)", "", rocket.aero.ca(m_ref, 0.0, False),
                                          float(np.median(ocd[sel]))))
    return out


def _fmt(v: float, unit: str) -> str:
    if not math.isfinite(v):
        return "—"
    return f"{v:.4g} {unit}".strip()


def comparison_table(cmp: OpenRocketComparison) -> str:
    """A plain-text table: quantity, gncsim, OpenRocket, difference."""
    rows = [("quantity", "gncsim", "OpenRocket", "difference")]
    for q in cmp.quantities:
        rel = f" ({100 * q.relative:+.1f} %)" if math.isfinite(q.relative) and q.unit not in ("cal",) else ""
        rows.append((q.name, _fmt(q.gncsim, q.unit), _fmt(q.openrocket, q.unit), _fmt(q.difference, q.unit) + rel))
    widths = [max(len(r[k]) for r in rows) for k in range(4)]
    lines = [cmp.title] if cmp.title else []
    for i, r in enumerate(rows):
        lines.append("  ".join(s.ljust(w) if k == 0 else s.rjust(w) for k, (s, w) in enumerate(zip(r, widths))))
        if i == 0:
            lines.append("  ".join("-" * w for w in widths))
    return "\n".join(lines)


def plot_openrocket_comparison(cmp: OpenRocketComparison, path: str | Path) -> Path:
    """Four panels: altitude and speed, CG and CP, stability margin (against time), Cd against Mach."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    g, o = cmp.series["gncsim"], cmp.series["openrocket"]
    fig, axes = plt.subplots(2, 2, figsize=(12, 8))
    ax = axes[0, 0]
    ax.plot(g["time"], g["altitude"], label="gncsim altitude")
    if o["altitude"] is not None:
        ax.plot(o["time"], o["altitude"], "--", label="OpenRocket altitude")
    ax.set_xlabel("time, s")
    ax.set_ylabel("altitude AGL, m")
    ax2 = ax.twinx()
    ax2.plot(g["time"], g["speed"], color="tab:green", label="gncsim speed")
    if o["speed"] is not None:
        ax2.plot(o["time"], o["speed"], "--", color="tab:red", label="OpenRocket speed")
    ax2.set_ylabel("speed, m/s")
    ax.legend(loc="upper left", fontsize=8)
    ax2.legend(loc="upper right", fontsize=8)
    ga, oa = g["ascent"], o["ascent"]
    ax = axes[0, 1]
    ax.plot(g["time"][ga], g["cg"][ga], label="gncsim CG")
    ax.plot(g["time"][ga], g["cp"][ga], label="gncsim CP")
    if o["cg"] is not None:
        ax.plot(o["time"][oa], o["cg"][oa], "--", label="OpenRocket CG")
    if o["cp"] is not None:
        ax.plot(o["time"][oa], o["cp"][oa], "--", label="OpenRocket CP")
    ax.set_xlabel("time, s")
    ax.set_ylabel("station from the nose tip, m")
    ax.legend(fontsize=8)
    ax = axes[1, 0]
    ax.plot(g["time"][ga], g["margin"][ga], label="gncsim")
    if o["margin"] is not None:
        ax.plot(o["time"][oa], o["margin"][oa], "--", label="OpenRocket")
    ax.set_xlabel("time, s")
    ax.set_ylabel("stability margin, cal")
    ax.legend(fontsize=8)
    ax = axes[1, 1]
    ax.plot(g["mach"][ga], g["cd"][ga], ".", ms=2, label="gncsim (ascent)")
    if o["cd"] is not None and o["mach"] is not None:
        ax.plot(o["mach"][oa], o["cd"][oa], ".", ms=2, label="OpenRocket (ascent)")
    ax.set_xlabel("Mach")
    ax.set_ylabel("drag coefficient")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=8)
    fig.suptitle(cmp.title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
