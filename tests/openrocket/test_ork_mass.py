"""Mass properties: closed forms, overrides, and OpenRocket's own stored values for both real designs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gncsim.openrocket.components import read_components
from gncsim.openrocket.mapping import import_design
from gncsim.openrocket.mass import MassPoint, combine, component_mass, shape_radius, structure_mass
from gncsim.openrocket.reader import parse_ork_bytes, read_ork
from gncsim.openrocket.stored_simulation import read_simulations

from openrocket_helpers import BELLA, ELLIPTICAL, K828FJ


def _first_last(path, column):
    sim = read_simulations(read_ork(path))[0]
    c = sim.columns[column]
    return c[0], c[-1]


def test_body_tube_is_the_exact_annulus():
    design = read_components(read_ork(BELLA))
    tube = design.body[1]
    m = component_mass(tube)
    r, t, length, rho = 0.078, 0.003, 2.3856, 1850.0
    assert m.mass == pytest.approx(rho * math.pi * (r**2 - (r - t) ** 2) * length, rel=1e-12)
    assert m.cg == pytest.approx(0.242 + length / 2, rel=1e-12)
    assert m.ixx == pytest.approx(m.mass * (r**2 + (r - t) ** 2) / 2, rel=1e-12)


def test_thin_conical_shell_matches_its_lateral_area():
    """A cone of slant s and base radius R with a thin wall t weighs ρ t π R s (to O(t/R))."""
    xml = open(BELLA).read().replace("<shape>ogive</shape>", "<shape>conical</shape>", 1) \
        .replace("<thickness>0.003</thickness>", "<thickness>0.0001</thickness>", 1)
    nose = read_components(parse_ork_bytes(xml.encode())).body[0]
    m = component_mass(nose)
    R, L, t = 0.078, 0.242, 0.0001
    s = math.hypot(R, L)
    assert m.mass == pytest.approx(1780.0 * t * math.pi * R * s, rel=2e-3)
    assert m.cg == pytest.approx(2 * L / 3, rel=2e-3)   # a cone's surface centroid is 2/3 of the way to the base


@pytest.mark.parametrize("shape,param", [("conical", 0), ("ogive", 1.0), ("ogive", 0.5), ("ellipsoid", 0),
                                         ("power", 0.5), ("parabolic", 0.75), ("haack", 0.0), ("haack", 1 / 3)])
def test_profiles_start_at_the_tip_and_end_at_the_radius(shape, param):
    r = shape_radius(shape, np.array([0.0, 0.5, 1.0]), 1.0, 0.1, param)
    assert r[0] == pytest.approx(0.0, abs=1e-12) and r[-1] == pytest.approx(0.1, rel=1e-9)
    assert 0 < r[1] < 0.1


def test_tangent_ogive_profile_is_the_circle_arc():
    L, R = 0.242, 0.078
    rho = (R * R + L * L) / (2 * R)
    x = np.linspace(0, L, 11)
    assert shape_radius("ogive", x, L, R, 1.0) == pytest.approx(np.sqrt(rho**2 - (L - x) ** 2) + R - rho, abs=1e-12)


def test_combine_is_the_parallel_axis_theorem():
    a, b = MassPoint(2.0, 0.0, 0.1, 0.2), MassPoint(1.0, 3.0, 0.05, 0.3)
    c = combine([a, b])
    assert (c.mass, c.cg) == (3.0, 1.0)
    assert c.iyy == pytest.approx(0.2 + 0.3 + 2.0 * 1.0 + 1.0 * 4.0)
    assert c.ixx == pytest.approx(0.15)


def test_mass_override_replaces_the_component_mass():
    text = ELLIPTICAL.read_text().replace("<mass>0.095</mass>", "<mass>0.095</mass><overridemass>0.5</overridemass>", 1)
    base = structure_mass(read_components(read_ork(ELLIPTICAL)))
    over = structure_mass(read_components(parse_ork_bytes(text.encode())))
    assert over.mass == pytest.approx(base.mass + 0.5 - 0.095, rel=1e-12)


def test_subcomponent_override_replaces_the_whole_branch():
    text = ELLIPTICAL.read_text()
    marker = "<radius>auto 0.025</radius>\n            <motormount>"
    text = text.replace(marker, "<radius>auto 0.025</radius><overridemass>1.0</overridemass>"
                                "<overridesubcomponentsmass>true</overridesubcomponentsmass>\n            <motormount>", 1)
    design = read_components(parse_ork_bytes(text.encode()))
    aft = design.body[-1]
    fins = aft.children[0]
    other = combine([structure_mass(design)])
    expected = sum(component_mass(c).mass for c in design.components() if c is not aft and c is not fins) + 1.0
    assert other.mass == pytest.approx(expected, rel=1e-12)


def test_elliptical_wet_and_dry_mass_and_cg_within_1_percent_of_openrocket():
    """The 23.09 file stores the motor's own mass column, so every kilogram of structure here is computed."""
    rocket = import_design(ELLIPTICAL).rocket
    mass = rocket["mass"].value
    for state, pick in (("wet", 0), ("dry", 1)):
        m = _first_last(ELLIPTICAL, "Mass")[pick]
        cg = _first_last(ELLIPTICAL, "CG location")[pick]
        assert mass[state]["mass"] == pytest.approx(m, rel=0.01)
        assert mass[state]["cg"] == pytest.approx(cg, rel=0.01)
    # inertia: OpenRocket 23.09's stored values, to 3 %
    assert mass["wet"]["inertia"][1] == pytest.approx(_first_last(ELLIPTICAL, "Longitudinal moment of inertia")[0], rel=0.03)
    assert mass["wet"]["inertia"][0] == pytest.approx(_first_last(ELLIPTICAL, "Rotational moment of inertia")[0], rel=0.03)


def test_bella_lui_wet_mass_and_cg_with_the_motor_file_within_1_percent():
    """With the RASP file's masses (not OpenRocket's database), the components plus the motor match OpenRocket."""
    mass = import_design(BELLA, motor_file=K828FJ).rocket["mass"].value
    assert mass["wet"]["mass"] == pytest.approx(_first_last(BELLA, "Mass")[0], rel=0.01)
    assert mass["wet"]["cg"] == pytest.approx(_first_last(BELLA, "CG location")[0], rel=0.01)
    assert mass["dry"]["cg"] == pytest.approx(_first_last(BELLA, "CG location")[1], rel=0.01)


def test_bella_lui_default_import_infers_the_casing_and_keeps_the_cg():
    result = import_design(BELLA)
    mass = result.rocket["mass"].value
    assert mass["wet"]["mass"] == pytest.approx(_first_last(BELLA, "Mass")[0], rel=1e-4)
    assert mass["wet"]["cg"] == pytest.approx(_first_last(BELLA, "CG location")[0], rel=0.01)
    assert any("casing" in w for w in result.warnings)


@pytest.mark.parametrize("path", [BELLA, ELLIPTICAL], ids=["bella_lui", "elliptical"])
def test_mass_from_simulation_takes_the_first_and_last_points(path):
    mass = import_design(path, mass_from_simulation=True).rocket["mass"].value
    assert mass["wet"]["mass"] == _first_last(path, "Mass")[0]
    assert mass["dry"]["cg"] == _first_last(path, "CG location")[1]
    assert mass["wet"]["inertia"] == [_first_last(path, "Rotational moment of inertia")[0]] + \
        [_first_last(path, "Longitudinal moment of inertia")[0]] * 2
