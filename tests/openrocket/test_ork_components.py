"""The component tree: every number equals the XML, placements resolve to the right stations."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import pytest

from gncsim.errors import GncsimInputError
from gncsim.openrocket.components import read_components
from gncsim.openrocket.reader import parse_ork_bytes, read_ork

from openrocket_helpers import BELLA, DESIGNS, ELLIPTICAL, xml_components


def _xml_number(text: str) -> float:
    text = text.strip()
    return float(text[4:]) if text.startswith("auto") else float(text)


@pytest.mark.parametrize("name", list(DESIGNS))
def test_every_number_of_every_component_equals_the_xml(name):
    path = DESIGNS[name]
    design = read_components(read_ork(path))
    elements = xml_components(path)
    components = list(design.components())
    assert [c.kind for c in components] == [e.tag for e in elements]
    checked = 0
    for comp, el in zip(components, elements):
        assert comp.name == el.findtext("name")
        for child in el:
            text = (child.text or "").strip()
            if len(child) or not text or text == "auto":
                continue
            try:
                expected = _xml_number(text)
            except ValueError:
                continue
            if child.tag in ("axialoffset", "position", "radialdirection", "radiusoffset", "angleoffset"):
                continue
            assert comp.values[child.tag] == expected, (comp.kind, child.tag)
            checked += 1
        mat = el.find("material")
        if mat is not None:
            assert comp.material.density == float(mat.get("density"))
    assert checked > 25


def test_bella_lui_stations_from_the_placements():
    design = read_components(read_ork(BELLA))
    nose, tube, tail = design.body
    fins, ballast = tube.children
    assert (nose.station, tube.station, tail.station) == (0.0, 0.242, 0.242 + 2.3856)
    assert tube.values["radius"] == 0.078          # 'auto': from the nose cone's aft radius
    assert tail.values["foreradius"] == 0.078      # 'auto': from the body tube
    assert fins.station == pytest.approx(0.242 + 2.3856 - 0.28, abs=1e-12)   # bottom, offset 0
    assert ballast.station == 0.242                                          # top, offset 0


def test_elliptical_stations_from_the_placements():
    design = read_components(read_ork(ELLIPTICAL))
    lengths = [0.15000000000000002, 0.05000000000000004, 0.02500000000000002, 0.2, 0.11, 0.2]
    stations = [sum(lengths[:k]) for k in range(len(lengths))]
    assert [c.station for c in design.body] == pytest.approx(stations, abs=1e-15)
    fins = design.of_kind("ellipticalfinset")[0]
    assert fins.station == pytest.approx(stations[5] + 0.2 - 0.09 - 0.02, abs=1e-12)  # bottom, offset −0.02
    assert design.length == pytest.approx(sum(lengths), abs=1e-15)
    assert design.reference_radius == 0.025


def _design_with_mass(placement_xml: str) -> bytes:
    return f"""<?xml version='1.0'?>
<openrocket version="1.9" creator="test"><rocket><name>r</name>
<motorconfiguration configid="c" default="true"/>
<subcomponents><stage><name>s</name><subcomponents>
<nosecone><name>n</name><length>0.3</length><thickness>0.002</thickness><shape>conical</shape><aftradius>0.05</aftradius></nosecone>
<bodytube><name>t</name><length>1.0</length><thickness>0.002</thickness><radius>auto</radius>
<motormount><overhang>0.0</overhang><motor configid="c"><designation>X</designation><diameter>0.029</diameter><length>0.1</length></motor></motormount>
<subcomponents>
<masscomponent><name>a</name><packedlength>0.1</packedlength><packedradius>0.01</packedradius><mass>0.1</mass></masscomponent>
<masscomponent><name>m</name>{placement_xml}<packedlength>0.2</packedlength><packedradius>0.01</packedradius><mass>0.5</mass></masscomponent>
</subcomponents></bodytube></subcomponents></stage></subcomponents></rocket></openrocket>""".encode()


# the body tube spans 0.3–1.3 m; the component is 0.2 m long; the one before it ('a', top 0) ends at 0.4 m
PLACEMENTS = {"top": 0.3 + 0.05, "middle": 0.3 + (1.0 - 0.2) / 2 + 0.05, "bottom": 0.3 + 1.0 - 0.2 + 0.05,
              "after": 0.4 + 0.05, "absolute": 0.05}


@pytest.mark.parametrize("method", list(PLACEMENTS))
@pytest.mark.parametrize("form", ["position", "axialoffset"])
def test_placement_methods(method, form):
    attr = "type" if form == "position" else "method"
    data = _design_with_mass(f'<{form} {attr}="{method}">0.05</{form}>')
    design = read_components(parse_ork_bytes(data))
    mass = [c for c in design.of_kind("masscomponent") if c.name == "m"][0]
    assert mass.station == pytest.approx(PLACEMENTS[method], abs=1e-12)


def test_newer_axialoffset_wins_over_the_legacy_position():
    data = _design_with_mass('<axialoffset method="bottom">0.0</axialoffset><position type="top">0.0</position>')
    mass = [c for c in read_components(parse_ork_bytes(data)).of_kind("masscomponent") if c.name == "m"][0]
    assert mass.station == pytest.approx(1.1)


@pytest.mark.parametrize("what,snippet,message", [
    ("unknown placement", '<position type="sideways">0</position>', "unknown placement"),
    ("non-numeric offset", '<position type="top">abc</position>', "not a number"),
])
def test_bad_placements(what, snippet, message):
    with pytest.raises(GncsimInputError, match=message):
        read_components(parse_ork_bytes(_design_with_mass(snippet)))


REFUSED = {
    "tube fins": ("<subcomponents>\n<masscomponent>", "<subcomponents><tubefinset><name>tf</name></tubefinset>\n<masscomponent>",
                  "tube fins"),
    "pods": ("<subcomponents>\n<masscomponent>", "<subcomponents><podset><name>p</name></podset>\n<masscomponent>", "pods"),
    "boosters": ("<subcomponents>\n<masscomponent>", "<subcomponents><parallelstage><name>b</name></parallelstage>\n<masscomponent>",
                 "parallel stages"),
    "two stages": ("</stage></subcomponents>", "</stage><stage><name>booster</name></stage></subcomponents>", "2 stages"),
    "cluster": ("<overhang>0.0</overhang>", "<overhang>0.0</overhang><clusterconfiguration>double</clusterconfiguration>",
                "clusters"),
}


@pytest.mark.parametrize("name", list(REFUSED))
def test_what_gncsim_cannot_fly_is_refused(name):
    old, new, message = REFUSED[name]
    text = _design_with_mass("").decode()
    assert old in text
    with pytest.raises(GncsimInputError, match=message):
        read_components(parse_ork_bytes(text.replace(old, new, 1).encode()))


def test_unknown_components_are_listed_not_ignored():
    text = _design_with_mass("").decode().replace("<subcomponents>\n<masscomponent>",
                                                  "<subcomponents><sparkler><name>s</name></sparkler>\n<masscomponent>", 1)
    design = read_components(parse_ork_bytes(text.encode()))
    assert any("sparkler" in d for d in design.dropped)


def test_the_plain_elementtree_and_the_safe_reader_agree_on_the_components():
    safe = read_ork(ELLIPTICAL).root
    plain = ET.parse(ELLIPTICAL).getroot()
    assert [e.tag for e in safe.iter()] == [e.tag for e in plain.iter()]
