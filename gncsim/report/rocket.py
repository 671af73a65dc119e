"""The rocket part of a report: drawing, mass, motor, parachutes, thrust curve and aerodynamics.

It is rebuilt from the rocket file's text as recorded in the output folder's
provenance (so it shows what flew, even if the file was edited since), with the
file's own folder for the motor and drag-curve files it names.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import GncsimInputError
from .drawing import side_view_svg
from .figures import aero_figure, thrust_figure
from .sources import RocketSource

__all__ = ["RocketView", "rocket_view", "STATIC_MARGIN_MACH", "AERO_TABLE_MACH"]

#: Mach numbers of the aerodynamic table (the figure shows the whole grid).
AERO_TABLE_MACH = (0.1, 0.3, 0.5, 0.7, 0.8, 0.9, 0.95, 1.0, 1.05, 1.1, 1.2, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0)
#: Mach number at which the drawing's CP and static margin are evaluated (as ``gncsim validate`` does).
STATIC_MARGIN_MACH = 0.3


@dataclass
class RocketView:
    """Everything the rocket partial shows (see ``templates/sections/rocket.html``).

    ``model`` is the :class:`~gncsim.flight.model.FlightModel`, or None when the rocket
    could not be rebuilt (``problem`` then says why).
    """

    source: RocketSource
    name: str = ""
    description: str = ""
    model: object = None
    problem: str = ""
    drawing: object = None
    tables: dict = field(default_factory=dict)
    figures: list = field(default_factory=list)
    anchor: str = ""


def _rows(*rows):
    return [{"label": a, "value": b, "unit": c} for a, b, c in rows]


def _trigger(p) -> str:
    if p.trigger == "apogee":
        return "at apogee"
    if p.trigger == "altitude":
        return f"below {p.trigger_value:g} m AGL on descent"
    return f"{p.trigger_value:g} s after the previous parachute opened (or apogee)"


def rocket_view(source: RocketSource, anchor: str) -> RocketView:
    """Rebuild the rocket of ``source`` and lay out its tables and figures."""
    from ..build import build_model
    from ..config.loader import check_consistency, parse_rocket_text

    view = RocketView(source=source, anchor=anchor)
    if source.text is None:
        view.problem = f"the rocket file {source.path} is not available"
        return view
    try:
        loaded = parse_rocket_text(source.text, source.path)
        view.name, view.description = loaded.config.name, loaded.config.description
        check_consistency(loaded)
        model = build_model(loaded)
    except GncsimInputError as exc:
        view.problem = f"the rocket could not be rebuilt: {exc.format()}"
        return view
    view.model = model
    r, env = model.rocket, model.environment
    g, m, mo = r.geometry, r.mass, r.motor
    cp = r.aero.cp(STATIC_MARGIN_MACH)
    margin = (cp - m.wet_cg) / g.diameter
    view.drawing = side_view_svg(g, cg_wet=m.wet_cg, cg_dry=m.dry_cg, cp=cp, static_margin_cal=margin,
                                 cp_note=f"Mach {STATIC_MARGIN_MACH:g}")
    view.tables["geometry"] = _rows(
        ("length", f"{g.length:.3f}", "m"), ("diameter", f"{g.diameter * 1000:.1f}", "mm"),
        ("nose", f"{g.nose.shape.replace('_', ' ')}, {g.nose.length:.3f} m", ""),
        *[(f"fin set {k + 1}", f"{fs.count} × root {fs.root_chord:.3f}, tip {fs.tip_chord:.3f}, span {fs.span:.3f} m "
           f"at {fs.station:.3f} m" + (f", cant {math.degrees(fs.cant):.2f}°" if fs.cant else ""), "")
          for k, fs in enumerate(g.fin_sets)],
        (f"CP (Mach {STATIC_MARGIN_MACH:g})", f"{cp:.3f}", "m"),
        (f"static margin (wet, Mach {STATIC_MARGIN_MACH:g})", f"{margin:.2f}", "cal"))
    view.tables["mass"] = [
        {"label": "mass", "wet": f"{m.wet_mass:.3f}", "dry": f"{m.dry_mass:.3f}", "unit": "kg"},
        {"label": "CG from nose tip", "wet": f"{m.wet_cg:.3f}", "dry": f"{m.dry_cg:.3f}", "unit": "m"},
        *[{"label": f"inertia I{ax}", "wet": f"{m.wet_inertia[k, k]:.4g}", "dry": f"{m.dry_inertia[k, k]:.4g}",
           "unit": "kg·m²"} for k, ax in enumerate(("xx (roll)", "yy (pitch)", "zz (yaw)"))],
    ]
    view.tables["motor"] = _rows(
        ("motor", mo.name or "—", ""), ("file", mo.source or "—", ""),
        ("total impulse", f"{mo.total_impulse:.0f}", "N·s"), ("burn time", f"{mo.burn_time:.3f}", "s"),
        ("maximum thrust", f"{mo.max_thrust:.0f}", "N"),
        ("average thrust", f"{mo.total_impulse / mo.burn_time:.0f}" if mo.burn_time > 0 else "—", "N"),
        ("propellant mass (wet − dry)", f"{m.propellant_mass:.3f}", "kg"),
        ("nozzle station", f"{r.nozzle_station:.3f}", "m"), ("ignition time", f"{r.ignition_time:.3f}", "s"))
    view.tables["parachutes"] = [{"name": p.name, "cd_area": f"{p.cd_area:.3f}", "trigger": _trigger(p),
                                  "delay": f"{p.delay:g}"} for p in r.parachutes]
    site, rail = env.site, env.rail
    view.tables["launch"] = _rows(
        ("site", f"{site.latitude:.5f}° N, {site.longitude:.5f}° E, {site.elevation:.0f} m ASL", ""),
        ("date", site.date.isoformat() if site.date else "—", ""),
        ("rail", f"{rail.travel:.2f} m travel, elevation {math.degrees(rail.elevation):.1f}°, "
                 f"azimuth {math.degrees(rail.azimuth):.1f}°", ""),
        ("aerodynamics", r.aero.source, ""))
    mach = np.asarray(r.aero.mach, dtype=float)
    cna = np.array([r.aero.cn_alpha(x) for x in mach])
    cps = np.array([r.aero.cp(x) for x in mach])
    ca_off = np.array([r.aero.ca(x) for x in mach])
    ca_on = np.array([r.aero.ca(x, power_on=True) for x in mach])
    shown = [x for x in AERO_TABLE_MACH if mach[0] <= x <= mach[-1]]
    view.tables["aero"] = [{"mach": f"{x:.2f}", "cn_alpha": f"{r.aero.cn_alpha(x):.3f}", "cp": f"{r.aero.cp(x):.3f}",
                            "ca_off": f"{r.aero.ca(x):.3f}", "ca_on": f"{r.aero.ca(x, power_on=True):.3f}"}
                           for x in shown]
    view.figures = [
        ("Thrust curve", thrust_figure(mo.time, mo.thrust, mo.name or "thrust curve")),
        ("Aerodynamic coefficients against Mach (α → 0)", aero_figure(mach, cna, cps, ca_off, ca_on, m.wet_cg, m.dry_cg)),
    ]
    return view
