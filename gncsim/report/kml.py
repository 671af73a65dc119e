"""KML for Google Earth: trajectories, events and landing ellipses in geodetic coordinates.

Positions are ENU metres from the launch point (the pad at the site's elevation);
:func:`enu_to_geodetic` turns them into WGS-84 latitude, longitude and altitude with
``pymap3d`` (the site elevation is taken as the height of the ENU origin, so the
KML altitudes are the site elevation plus the height above the pad). The files are
written with ``simplekml``.

* :func:`write_flight_kml` — one flight: its trajectory as a 3-D line with absolute
  altitude and a placemark per event (launch, rail exit, burnout, apogee, each
  parachute, landing);
* :func:`write_montecarlo_kml` — a Monte Carlo run: the landing ellipses as polygons,
  the landing points and the plotted samples' trajectories;
* :func:`add_flight`, :func:`add_montecarlo` — the same into an open document
  (``gncsim report --kml`` puts several sections in one file).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

__all__ = ["enu_to_geodetic", "geodetic_to_enu", "flight_events", "add_flight", "add_montecarlo",
           "write_flight_kml", "write_montecarlo_kml", "new_document", "save_document"]

_LINE_STEP_S = 0.1
_ELLIPSE_COLORS = {0.5: "ff00c000", 0.95: "ff00a5ff", 0.99: "ff0000ff"}  # aabbggrr


def enu_to_geodetic(site, east, north, up):
    """WGS-84 latitude, longitude (deg) and altitude (m) of ENU points from the launch site."""
    import pymap3d

    return pymap3d.enu2geodetic(np.asarray(east, float), np.asarray(north, float), np.asarray(up, float),
                                site.latitude, site.longitude, site.elevation)


def geodetic_to_enu(site, lat, lon, alt):
    """Inverse of :func:`enu_to_geodetic`: east, north, up (m) from the launch site."""
    import pymap3d

    return pymap3d.geodetic2enu(lat, lon, alt, site.latitude, site.longitude, site.elevation)


def _coords(site, east, north, up):
    lat, lon, alt = enu_to_geodetic(site, east, north, up)
    return list(zip(np.atleast_1d(lon).tolist(), np.atleast_1d(lat).tolist(), np.atleast_1d(alt).tolist()))


def _thin(t: np.ndarray, step: float) -> np.ndarray:
    """Row indices about ``step`` seconds apart, always keeping the first and last rows."""
    if t.size == 0:
        return np.zeros(0, dtype=int)
    keep = np.searchsorted(t, np.arange(t[0], t[-1], step))
    return np.unique(np.concatenate([keep, [t.size - 1]]))


def flight_events(summary: dict, log=None, ignition_time_s: float = 0.0) -> list[dict]:
    """The events of a flight in time order: ``name``, ``time_s`` and, with a log, ``east/north/up/speed``.

    Apogee and landing take their position from the summary; the others are interpolated in the log.
    """
    ev = [("ignition", ignition_time_s), ("rail exit", summary.get("rail_exit_time_s")),
          ("burnout", summary.get("burnout_time_s")), ("apogee", summary.get("apogee_time_s"))]
    for chute in summary.get("parachutes", []) or []:
        ev.append((f"{chute['name']} trigger", chute.get("trigger_time_s")))
        ev.append((f"{chute['name']} open", chute.get("open_time_s")))
    ev.append(("landing", summary.get("landing_time_s")))
    out = []
    for name, t in ev:
        if t is None:
            continue
        e = {"name": name, "time_s": float(t)}
        if log is not None:
            tt = log["time_s"]
            for key, col in (("east", "x_east_m"), ("north", "y_north_m"), ("up", "altitude_agl_m"),
                             ("speed", "speed_mps")):
                e[key] = float(np.interp(t, tt, log[col]))
        if name == "apogee" and summary.get("apogee_east_m") is not None:
            e.update(east=summary["apogee_east_m"], north=summary["apogee_north_m"], up=summary["apogee_m"])
        if name == "landing" and summary.get("landing_east_m") is not None:
            e.update(east=summary["landing_east_m"], north=summary["landing_north_m"], up=0.0)
        out.append(e)
    out.sort(key=lambda e: e["time_s"])
    return out


def new_document(name: str):
    """An empty ``simplekml.Kml`` document."""
    import simplekml

    return simplekml.Kml(name=name)


def save_document(kml, path: str | Path) -> Path:
    """Write the document to ``path`` through a temporary file (no partial file is left)."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(kml.kml(), encoding="utf-8")
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def add_flight(container, log, summary: dict, site, name: str = "flight", ignition_time_s: float = 0.0):
    """Add one flight's trajectory and events to a ``simplekml`` document or folder."""
    import simplekml

    folder = container.newfolder(name=name)
    t = np.asarray(log["time_s"])
    keep = _thin(t, _LINE_STEP_S)
    up = np.asarray(log["altitude_agl_m"])[keep]
    line = folder.newlinestring(name=f"{name}: trajectory",
                                coords=_coords(site, np.asarray(log["x_east_m"])[keep],
                                               np.asarray(log["y_north_m"])[keep], up))
    line.altitudemode = simplekml.AltitudeMode.absolute
    line.style.linestyle.width = 3
    line.style.linestyle.color = "ff0000ff"
    for e in flight_events(summary, log, ignition_time_s):
        pt = folder.newpoint(name=e["name"], coords=_coords(site, e["east"], e["north"], e["up"]))
        pt.altitudemode = simplekml.AltitudeMode.absolute
        pt.description = f"t = {e['time_s']:.2f} s, {e['up']:.0f} m above the pad"
    return folder


def add_montecarlo(container, summary: dict, site, east, north, trajectories=None, name: str = "Monte Carlo"):
    """Add a run's landing ellipses, landing points and trajectories (``{sample: columns}``)."""
    import simplekml

    from ..analysis.statistics import Ellipse, ellipse_points

    folder = container.newfolder(name=name)
    for el in summary.get("landing_ellipses", []) or []:
        el = Ellipse(**el)
        x, y = ellipse_points(el, 121)
        poly = folder.newpolygon(name=f"{el.probability:.0%} landing ellipse",
                                 outerboundaryis=_coords(site, x, y, np.zeros_like(x)))
        poly.altitudemode = simplekml.AltitudeMode.clamptoground
        poly.description = (f"semi-axes {el.semi_major:.0f} × {el.semi_minor:.0f} m, major axis {el.angle_deg:.1f}° "
                            f"from East; holds {el.coverage:.1%} of the samples")
        color = _ELLIPSE_COLORS.get(round(el.probability, 2), "ffff00ff")
        poly.style.linestyle.color = color
        poly.style.linestyle.width = 2
        poly.style.polystyle.color = "33" + color[2:]
    points = folder.newfolder(name="landing points")
    style = simplekml.Style()
    style.iconstyle.scale = 0.4
    style.labelstyle.scale = 0
    east, north = np.asarray(east, float), np.asarray(north, float)
    for k, (lon, lat, alt) in enumerate(_coords(site, east, north, np.zeros_like(east))):
        pt = points.newpoint(name=f"landing {k}", coords=[(lon, lat, alt)])
        pt.style = style
    pad = folder.newpoint(name="launch site", coords=_coords(site, 0.0, 0.0, 0.0))
    pad.altitudemode = simplekml.AltitudeMode.absolute
    if trajectories:
        tf = folder.newfolder(name="trajectories")
        for sample, cols in sorted(trajectories.items()):
            line = tf.newlinestring(name=f"sample {sample}", coords=_coords(site, cols["x_east_m"], cols["y_north_m"],
                                                                            cols["altitude_agl_m"]))
            line.altitudemode = simplekml.AltitudeMode.absolute
            line.style.linestyle.width = 1
    return folder


def write_flight_kml(path: str | Path, log, summary: dict, site, name: str = "flight",
                     ignition_time_s: float = 0.0) -> Path:
    """A KML file of one flight (see :func:`add_flight`)."""
    kml = new_document(name)
    add_flight(kml, log, summary, site, name=name, ignition_time_s=ignition_time_s)
    return save_document(kml, path)


def write_montecarlo_kml(path: str | Path, summary: dict, site, east, north, trajectories=None,
                         name: str = "Monte Carlo") -> Path:
    """A KML file of a Monte Carlo run (see :func:`add_montecarlo`)."""
    kml = new_document(name)
    add_montecarlo(kml, summary, site, east, north, trajectories, name=name)
    return save_document(kml, path)
