"""KML: the files parse, and positions converted back to ENU land where the flight did (issue 13, section 3)."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from report_helpers import cli

from gncsim.report.kml import enu_to_geodetic, geodetic_to_enu

K = "{http://www.opengis.net/kml/2.2}"


def _placemarks(root):
    out = {}
    for pm in root.iter(f"{K}Placemark"):
        name = pm.findtext(f"{K}name")
        out.setdefault(name, []).append(pm)
    return out


def _coords(el):
    text = el.find(f".//{K}coordinates").text
    return np.array([[float(v) for v in c.split(",")] for c in text.split()])


def _enu(site, coords):
    e, n, u = geodetic_to_enu(site, coords[:, 1], coords[:, 0], coords[:, 2])
    return np.column_stack([e, n, u])


@pytest.mark.parametrize("lat,lon,h", [(32.99, -106.97, 1400.0), (-45.0, 170.0, 0.0), (78.2, 15.6, 30.0)])
def test_geodetic_round_trip(lat, lon, h):
    from gncsim.flight.model import Site

    site = Site(lat, lon, h)
    e, n, u = np.array([0.0, 1500.0, -800.0]), np.array([0.0, -300.0, 2500.0]), np.array([0.0, 3000.0, 10.0])
    lat2, lon2, alt = enu_to_geodetic(site, e, n, u)
    assert lat2[0] == pytest.approx(lat) and lon2[0] == pytest.approx(lon) and alt[0] == pytest.approx(h, abs=1e-6)
    back = geodetic_to_enu(site, lat2, lon2, alt)
    np.testing.assert_allclose(np.column_stack(back), np.column_stack([e, n, u]), atol=1e-6)
    # 1 km north is about 1/111 of a degree of latitude
    assert enu_to_geodetic(site, 0.0, 1000.0, 0.0)[0] - lat == pytest.approx(1000 / 111_000, rel=0.01)


@pytest.fixture(scope="module", params=["fly --kml", "report --kml"])
def flight_kml(request, flight_dir, tmp_path_factory):
    if request.param == "fly --kml":
        return flight_dir / "flight.kml"
    out = tmp_path_factory.mktemp("rk") / "report.html"
    r = cli("report", flight_dir, "-o", out, "--kml")
    assert r.exit_code == 0, r.stderr
    return out.with_suffix(".kml")


def test_flight_kml_landing_and_apogee(flight_kml, flight_dir, calisto_model):
    site = calisto_model.environment.site
    summary = json.loads((flight_dir / "summary.json").read_text())
    root = ET.parse(flight_kml).getroot()
    pms = _placemarks(root)
    landing = _enu(site, _coords(pms["landing"][0]))[0]
    assert math.hypot(landing[0] - summary["landing_east_m"], landing[1] - summary["landing_north_m"]) < 1.0
    assert abs(landing[2]) < 1.0
    apogee = _enu(site, _coords(pms["apogee"][0]))[0]
    assert apogee[2] == pytest.approx(summary["apogee_m"], abs=1.0)
    for name in ("ignition", "rail exit", "burnout", "apogee", "drogue open", "main open", "landing"):
        assert name in pms, name
        assert pms[name][0].findtext(f".//{K}altitudeMode") == "absolute"


def test_flight_kml_trajectory_is_the_log(flight_kml, flight_dir, calisto_model):
    import pyarrow.parquet as pq

    site = calisto_model.environment.site
    log = pq.read_table(flight_dir / "log.parquet").to_pydict()
    line = next(pm for pm in ET.parse(flight_kml).getroot().iter(f"{K}Placemark") if pm.find(f".//{K}LineString"))
    assert line.findtext(f".//{K}altitudeMode") == "absolute"
    enu = _enu(site, _coords(line))
    t = np.asarray(log["time_s"])
    # every vertex lies on the logged path: compare with the log at the nearest logged time
    for e, n, u in enu[:: max(1, len(enu) // 50)]:
        k = np.argmin((np.asarray(log["x_east_m"]) - e) ** 2 + (np.asarray(log["y_north_m"]) - n) ** 2
                      + (np.asarray(log["altitude_agl_m"]) - u) ** 2)
        assert math.dist((e, n, u), (log["x_east_m"][k], log["y_north_m"][k], log["altitude_agl_m"][k])) < 0.05
    assert enu[:, 2].max() == pytest.approx(max(log["altitude_agl_m"]), abs=1.0)
    assert len(enu) <= (t[-1] - t[0]) / 0.1 + 2  # thinned to about one point per 0.1 s


def test_montecarlo_kml(mc_dir, calisto_model):
    import pyarrow.parquet as pq

    site = calisto_model.environment.site
    summary = json.loads((mc_dir / "summary.json").read_text())
    res = pq.read_table(mc_dir / "results.parquet").to_pydict()
    ok = [i for i, s in enumerate(res["status"]) if s == "ok"]
    root = ET.parse(mc_dir / "montecarlo.kml").getroot()
    pms = _placemarks(root)
    for i, k in enumerate(ok):
        p = _enu(site, _coords(pms[f"landing {i}"][0]))[0]
        assert math.hypot(p[0] - res["landing_east_m"][k], p[1] - res["landing_north_m"][k]) < 1.0
    for el in summary["landing_ellipses"]:
        poly = pms[f"{el['probability']:.0%} landing ellipse"][0]
        enu = _enu(site, _coords(poly))
        a = math.radians(el["angle_deg"])
        dx, dy = enu[:, 0] - el["center_east"], enu[:, 1] - el["center_north"]
        xm, ym = dx * math.cos(a) + dy * math.sin(a), -dx * math.sin(a) + dy * math.cos(a)
        np.testing.assert_allclose((xm / el["semi_major"]) ** 2 + (ym / el["semi_minor"]) ** 2, 1.0, atol=1e-3)
    lines = [pm for pm in root.iter(f"{K}Placemark") if pm.find(f".//{K}LineString") is not None]
    assert len(lines) == len(ok)  # the plotted subset (all 8 samples here)
