"""The imported rocket files: the geometry is the XML's, the schema accepts them, and they fly."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import yaml

from gncsim.config.loader import load_rocket_file
from gncsim.openrocket.mapping import equivalent_trapezoid, import_design
from gncsim.openrocket.components import read_components
from gncsim.openrocket.reader import read_ork

from openrocket_helpers import BELLA, DESIGNS, ELLIPTICAL, K828FJ


@pytest.fixture(scope="module")
def imported(tmp_path_factory):
    out = {}
    for name, path in DESIGNS.items():
        folder = tmp_path_factory.mktemp(name)
        result = import_design(path, motor_out_name=f"{name}_thrust.csv")
        result.write(folder / f"{name}.yaml")
        out[name] = (result, folder / f"{name}.yaml", yaml.safe_load((folder / f"{name}.yaml").read_text()))
    return out


def _x(el, tag):
    t = el.findtext(tag).strip()
    return float(t[4:]) if t.startswith("auto") else float(t)


def test_bella_lui_geometry_is_the_xml(imported):
    root = ET.parse(BELLA).getroot()
    nose, tube, tail = root.findall("rocket/subcomponents/stage/subcomponents/*")
    fins = tube.find("subcomponents/trapezoidfinset")
    cfg = imported["bella_lui"][2]
    body = cfg["body"]
    assert body["diameter"] == 2 * _x(nose, "aftradius")
    assert body["nose"] == {"shape": "tangent_ogive", "length": _x(nose, "length")}   # ogive, shape parameter 1
    assert _x(nose, "shapeparameter") == 1.0
    assert body["tube_length"] == _x(tube, "length")
    assert body["tail"] == {"length": _x(tail, "length"), "aft_diameter": 2 * _x(tail, "aftradius")}
    f = cfg["fins"][0]
    assert (f["count"], f["root_chord"], f["tip_chord"], f["span"], f["thickness"], f["cant_deg"], f["theta_deg"]) == \
        (int(_x(fins, "fincount")), _x(fins, "rootchord"), _x(fins, "tipchord"), _x(fins, "height"),
         _x(fins, "thickness"), _x(fins, "cant"), _x(fins, "rotation"))
    assert f["sweep_length"] == pytest.approx(_x(fins, "sweeplength"), rel=1e-11)
    assert f["profile"] == fins.findtext("crosssection")
    # position type="bottom" 0.0: the root trailing edge at the aft end of the tube
    assert f["station"] == pytest.approx(_x(nose, "length") + _x(tube, "length") - _x(fins, "rootchord"), abs=1e-12)
    assert cfg["motor"]["nozzle_station"] == pytest.approx(_x(nose, "length") + _x(tube, "length"), abs=1e-12)


def test_elliptical_geometry_is_the_xml(imported):
    root = ET.parse(ELLIPTICAL).getroot()
    parts = root.findall("rocket/subcomponents/stage/subcomponents/*")
    nose, aft = parts[0], parts[-1]
    fins = aft.find("subcomponents/ellipticalfinset")
    result, _, cfg = imported["elliptical"]
    body = cfg["body"]
    radii = [_x(p, t) for p in parts for t in ("aftradius", "foreradius", "radius") if p.find(t) is not None]
    assert body["diameter"] == 2 * max(radii)
    assert body["nose"] == {"shape": "tangent_ogive", "length": pytest.approx(_x(nose, "length"), rel=1e-11)}
    assert body["tube_length"] == pytest.approx(sum(_x(p, "length") for p in parts[1:]), rel=1e-11)
    assert "tail" not in body                       # the last component is a tube
    f = cfg["fins"][0]
    root_chord, height = _x(fins, "rootchord"), _x(fins, "height")
    assert (f["count"], f["span"], f["root_chord"], f["thickness"]) == (4, height, root_chord, _x(fins, "thickness"))
    # the equivalent trapezoid keeps the ellipse's area π/4·c·h
    assert (f["root_chord"] + f["tip_chord"]) / 2 * f["span"] == pytest.approx(math.pi / 4 * root_chord * height, rel=1e-6)
    station = sum(_x(p, "length") for p in parts[:-1]) + _x(aft, "length") - root_chord + _x(fins, "axialoffset")
    assert f["station"] == pytest.approx(station, abs=1e-12)
    # the narrow section and the planform are reported, not silently changed
    assert sum("reference diameter" in w for w in result.warnings) == 3
    assert any("elliptical planform" in w for w in result.warnings)


def test_equivalent_trapezoid_of_a_trapezoid_is_itself():
    fins = read_components(read_ork(BELLA)).of_kind("trapezoidfinset")[0]
    eq = equivalent_trapezoid(fins)
    assert eq["root_chord"] == 0.28
    assert eq["tip_chord"] == pytest.approx(0.125, rel=1e-9)
    assert eq["sweep_length"] == pytest.approx(0.09326153163099972, rel=1e-6)


def test_elliptical_equivalent_trapezoid_keeps_the_barrowman_cp():
    """The trapezoid's chord-weighted quarter-chord station equals the ellipse's (independent quadrature)."""
    fins = read_components(read_ork(ELLIPTICAL)).of_kind("ellipticalfinset")[0]
    eq = equivalent_trapezoid(fins)
    cr, h = 0.09, 0.08
    y = np.linspace(0, h, 200001)
    c = cr * np.sqrt(1 - (y / h) ** 2)
    le = (cr - c) / 2
    xcp_ellipse = np.trapezoid((le + c / 4) * c, y) / np.trapezoid(c, y)
    eta = np.linspace(0, 1, 200001)
    ct = eq["root_chord"] + (eq["tip_chord"] - eq["root_chord"]) * eta
    xcp_trap = np.trapezoid((eq["sweep_length"] * eta + ct / 4) * ct, eta) / np.trapezoid(ct, eta)
    assert xcp_trap == pytest.approx(xcp_ellipse, rel=1e-4)


@pytest.mark.parametrize("name", list(DESIGNS))
def test_imported_file_is_accepted_by_the_loader(imported, name):
    loaded = load_rocket_file(imported[name][1])
    assert loaded.config.name == read_ork(DESIGNS[name]).root.findtext("rocket/name")


@pytest.mark.parametrize("name,openrocket_apogee", [("bella_lui", 1190.045816967908), ("elliptical", 662.045183205973)])
def test_imported_rocket_flies_close_to_openrocket(imported, name, openrocket_apogee):
    from gncsim.build import build_plant, load_model
    from gncsim.flight.simulation import simulate

    result = simulate(build_plant(load_model(imported[name][1])))
    summary = result.summary()
    assert summary["status"] == "ok", summary["reason"]
    assert summary["apogee_m"] == pytest.approx(openrocket_apogee, rel=0.03)


def test_thrust_from_the_stored_simulation(imported):
    result, path, cfg = imported["bella_lui"]
    text = (path.parent / cfg["motor"]["file"]).read_text().splitlines()
    assert text[0] == "time_s,thrust_n"
    t, f = np.array([[float(v) for v in row.split(",")] for row in text[1:]]).T
    assert t[0] == 0.0 and f[0] == 556.03 and f[-1] == 0.0        # the stored Thrust column, from its first row
    assert np.all(np.diff(t) > 0)
    from gncsim.vehicle.motor import load_thrust_curve

    impulse = np.trapezoid(f, t)
    assert 1280 < impulse <= 2560                                                # a K motor
    assert impulse == pytest.approx(load_thrust_curve(K828FJ).total_impulse, rel=0.05)  # the same motor's RASP file
    assert t[np.nonzero(f)[0][-1] + 1] == pytest.approx(result.simulation.event_time("burnout"), abs=1e-3)  # first zero


def test_motor_file_is_copied_beside_the_rocket_file(tmp_path):
    result = import_design(BELLA, motor_file=K828FJ)
    written = result.write(tmp_path / "b.yaml")
    assert (tmp_path / K828FJ.name).read_bytes() == K828FJ.read_bytes()
    assert yaml.safe_load((tmp_path / "b.yaml").read_text())["motor"]["file"] == K828FJ.name
    assert len(written) == 2


def test_recovery_and_launch_lug_are_mapped(tmp_path):
    text = ELLIPTICAL.read_text()
    chute = """<parachute><name>Main</name><axialoffset method="top">0.0</axialoffset><packedlength>0.05</packedlength>
<packedradius>0.01</packedradius><cd>1.5</cd><deployevent>altitude</deployevent><deployaltitude>150</deployaltitude>
<deploydelay>0.5</deploydelay><diameter>0.6</diameter><material type="surface" density="0.05">Ripstop</material>
<linecount>6</linecount><linelength>0.5</linelength><linematerial type="line" density="0.002">Line</linematerial></parachute>
<streamer><name>Drogue</name><axialoffset method="top">0.0</axialoffset><packedlength>0.02</packedlength>
<packedradius>0.01</packedradius><cd>0.6</cd><deployevent>apogee</deployevent><deploydelay>0.0</deploydelay>
<striplength>1.0</striplength><stripwidth>0.05</stripwidth><material type="surface" density="0.1">Mylar</material></streamer>
<launchlug><name>Lug</name><axialoffset method="top">0.1</axialoffset><length>0.03</length><radius>0.005</radius>
<thickness>0.001</thickness><material type="bulk" density="1000">Plastic</material></launchlug>
"""
    text = text.replace("<subcomponents>\n              <masscomponent>", "<subcomponents>" + chute + "<masscomponent>", 1)
    src = tmp_path / "with_chutes.ork"
    src.write_text(text)
    result = import_design(src)
    chutes = [c.value for c in result.rocket["parachutes"]]
    assert [c["name"] for c in chutes] == ["Drogue", "Main"]           # apogee first, then by altitude
    assert chutes[0]["cd_area"] == pytest.approx(0.6 * 1.0 * 0.05)
    assert chutes[0]["trigger"] == "apogee"
    assert chutes[1] == {"name": "Main", "cd": 1.5, "diameter": 0.6, "trigger": {"altitude": 150.0}, "delay": 0.5,
                         "mass": pytest.approx(0.05 * math.pi * 0.36 / 4 + 6 * 0.5 * 0.002)}
    rail = result.rocket["environment"]["rail"].value
    assert rail["button_station"] == pytest.approx(0.15 + 0.1 + 0.03)   # aft end of the lug
    result.write(tmp_path / "with_chutes.yaml")
    load_rocket_file(tmp_path / "with_chutes.yaml")


NOSE_SHAPES = [("conical", 0.0, {"shape": "conical"}), ("ogive", 1.0, {"shape": "tangent_ogive"}),
               ("ogive", 0.0, {"shape": "conical"}), ("ogive", 0.6, {"shape": "tangent_ogive"}),
               ("ellipsoid", 0.0, {"shape": "elliptical"}), ("power", 0.5, {"shape": "power", "shape_parameter": 0.5}),
               ("parabolic", 0.75, {"shape": "parabolic", "shape_parameter": 0.75}),
               ("haack", 0.0, {"shape": "von_karman"}), ("haack", 0.333, {"shape": "haack", "shape_parameter": 0.333})]


@pytest.mark.parametrize("shape,param,expected", NOSE_SHAPES, ids=[f"{s}-{p}" for s, p, _ in NOSE_SHAPES])
def test_every_nose_shape_maps_and_loads(tmp_path, shape, param, expected):
    text = ELLIPTICAL.read_text().replace("<shape>ogive</shape>", f"<shape>{shape}</shape>", 1) \
        .replace("<shapeparameter>1.0</shapeparameter>", f"<shapeparameter>{param}</shapeparameter>", 1)
    src = tmp_path / "n.ork"
    src.write_text(text)
    result = import_design(src)
    nose = result.rocket["body"]["nose"]
    assert {k: v for k, v in nose.items() if k != "length"} == expected
    assert (shape == "ogive" and param not in (0.0, 1.0)) == any("secant ogive" in w for w in result.warnings)
    result.write(tmp_path / "n.yaml")
    load_rocket_file(tmp_path / "n.yaml")


def _freeform(points: str) -> str:
    return ELLIPTICAL.read_text().replace("<ellipticalfinset>", "<freeformfinset>", 1) \
        .replace("</ellipticalfinset>", f"<finpoints>{points}</finpoints></freeformfinset>", 1)


def test_free_form_trapezoid_is_the_same_trapezoid(tmp_path):
    pts = '<point x="0.0" y="0.0"/><point x="0.03" y="0.06"/><point x="0.07" y="0.06"/><point x="0.09" y="0.0"/>'
    src = tmp_path / "f.ork"
    src.write_text(_freeform(pts))
    result = import_design(src)
    fin = result.rocket["fins"][0].value
    assert (fin["root_chord"], fin["span"]) == (0.09, 0.06)
    assert fin["tip_chord"] == pytest.approx(0.04, rel=1e-6)
    assert fin["sweep_length"] == pytest.approx(0.03, rel=1e-4)
    assert any("free-form planform" in w for w in result.warnings)


def test_free_form_polygon_keeps_area_and_span(tmp_path):
    # a fin with a notch: area by the shoelace formula
    xy = [(0.0, 0.0), (0.02, 0.05), (0.05, 0.07), (0.08, 0.07), (0.07, 0.03), (0.1, 0.0)]
    area = 0.5 * abs(sum(x1 * y2 - x2 * y1 for (x1, y1), (x2, y2) in zip(xy, xy[1:] + xy[:1])))
    src = tmp_path / "f.ork"
    src.write_text(_freeform("".join(f'<point x="{x}" y="{y}"/>' for x, y in xy)))
    fin = import_design(src).rocket["fins"][0].value
    assert fin["span"] == 0.07
    assert (fin["root_chord"] + fin["tip_chord"]) / 2 * fin["span"] == pytest.approx(area, rel=1e-3)


@pytest.mark.parametrize("cant,rotation,count", [(2.5, 45.0, 3), (-1.0, 10.0, 6), (0.0, 0.0, 1)])
def test_cant_rotation_and_count(tmp_path, cant, rotation, count):
    text = ELLIPTICAL.read_text().replace("<cant>0.0</cant>", f"<cant>{cant}</cant>", 1) \
        .replace("<rotation>0.0</rotation>", f"<rotation>{rotation}</rotation>", 1) \
        .replace("<fincount>4</fincount>", f"<fincount>{count}</fincount>", 1)
    src = tmp_path / "c.ork"
    src.write_text(text)
    fin = import_design(src).rocket["fins"][0].value
    assert (fin["cant_deg"], fin["theta_deg"], fin["count"]) == (cant, rotation, count)


def test_shoulders_add_their_mass():
    from gncsim.openrocket.mass import structure_mass
    from gncsim.openrocket.reader import parse_ork_bytes

    base = structure_mass(read_components(read_ork(ELLIPTICAL))).mass
    text = ELLIPTICAL.read_text().replace(
        "<aftshoulderradius>0.0</aftshoulderradius>\n            <aftshoulderlength>0.0</aftshoulderlength>\n"
        "            <aftshoulderthickness>0.0</aftshoulderthickness>",
        "<aftshoulderradius>0.023</aftshoulderradius>\n            <aftshoulderlength>0.04</aftshoulderlength>\n"
        "            <aftshoulderthickness>0.002</aftshoulderthickness>", 1)
    with_shoulder = structure_mass(read_components(parse_ork_bytes(text.encode()))).mass
    assert with_shoulder - base == pytest.approx(680.0 * math.pi * (0.023**2 - 0.021**2) * 0.04, rel=1e-9)


def test_the_chosen_simulation_selects_its_motor_configuration(tmp_path):
    text = ELLIPTICAL.read_text()
    other = ('<motor configid="other"><type>reload</type><manufacturer>Test</manufacturer><designation>H100</designation>'
             '<diameter>0.038</diameter><length>0.15</length><delay>none</delay></motor>')
    text = text.replace("<ignitionconfiguration", other + "<ignitionconfiguration", 1)
    sim = text[text.index("<simulation "):text.index("</simulation>") + len("</simulation>")]
    text = text.replace("</simulations>", sim.replace("ec6edfa9-112a-476c-a523-dd9e6390c7e2", "other") + "</simulations>", 1)
    src = tmp_path / "two.ork"
    src.write_text(text)
    first = import_design(src, simulation=1)
    second = import_design(src, simulation=2)
    assert "G66-LR" in first.rocket["motor"].comment and "H100" in second.rocket["motor"].comment
    assert second.rocket["motor"].value["nozzle_station"] == first.rocket["motor"].value["nozzle_station"]
    # the longer motor sits further forward: its CG moves the wet CG forward
    assert second.rocket["mass"].value["wet"]["cg"] < first.rocket["mass"].value["wet"]["cg"]
