"""Registry of uncertain parameters, distributions and their checks."""

import math

import numpy as np
import pytest
from dispersion_helpers import CALISTO, write_mc

from gncsim.dispersion.distributions import Gaussian, Uniform
from gncsim.dispersion.parameters import resolve_parameter
from gncsim.flight.parameters import PARAMETERS
from gncsim.interval import Interval
from gncsim.dispersion.study import load_study
from gncsim.errors import GncsimInputError


@pytest.fixture(scope="module")
def rocket():
    from gncsim.build import build_model
    from gncsim.config.loader import load_rocket_file

    loaded = load_rocket_file(CALISTO)
    return loaded, build_model(loaded)


def test_registry_covers_the_existing_paper_parameters():
    for name in ("k_ca", "k_cn", "k_cm", "wet_mass", "dry_mass", "wet_cg", "dry_cg", "wet_roll_inertia",
                 "wet_pitch_inertia", "total_impulse", "burn_time", "ignition_time", "nose_length", "body_length",
                 "diameter", "chute0_cda", "parachute_cd_scale", "rail_length", "rail_elevation", "rail_azimuth",
                 "wind_speed", "wind_direction", "turbulence_intensity"):
        assert name in PARAMETERS and PARAMETERS[name].kind != "fixed"
    assert not any("sensor" in n or "actuator" in n for n in PARAMETERS)


def test_nominal_values_and_aliases(rocket):
    loaded, model = rocket
    assert resolve_parameter("wet_mass", loaded, model).nominal == pytest.approx(19.196912)
    assert resolve_parameter("rail_elevation", loaded, model).nominal == pytest.approx(85.0)
    assert resolve_parameter("total_impulse", loaded, model).nominal == pytest.approx(6026.35, rel=1e-6)
    alias = resolve_parameter("environment.rail.elevation_deg", loaded, model)
    assert alias.name == "rail_elevation" and alias.kind == "row"
    p = resolve_parameter("fins[0].span", loaded, model)
    assert (p.kind, p.path, p.nominal) == ("file", ("fins", 0, "span"), 0.11)
    assert p.interval.lower == 0 and p.interval.lower_open
    g = resolve_parameter("environment.gravity", loaded, model)
    assert (g.name, g.kind, g.nominal) == ("gravity", "row", loaded.config.environment.gravity)
    assert resolve_parameter("diameter", loaded, model).nominal == loaded.config.body.diameter
    ref = resolve_parameter("environment.wind.reference_height", loaded, model)   # packed, but shapes tables
    assert (ref.kind, ref.nominal) == ("file", 10.0)


@pytest.mark.parametrize("name, message", [
    ("wet_mas", "did you mean wet_mass"),
    ("fins[0].name", "not a numeric field"),
    ("fins[5].span", "does not exist"),
    ("chute3_cda", "has 2 parachute"),
    ("body.colour", "no such field"),
    ("dt", "cannot be dispersed by this name; disperse simulation.dt instead"),
    ("chute0_deployment", "cannot be dispersed by this name"),
])
def test_unknown_names_are_refused(rocket, name, message):
    loaded, model = rocket
    with pytest.raises(GncsimInputError, match=message):
        resolve_parameter(name, loaded, model)


def test_distribution_numbers():
    u = np.array([0.0, 0.25, 0.5, 1.0])
    assert np.allclose(Uniform(2.0, 6.0).ppf(u), [2.0, 3.0, 4.0, 6.0])
    g = Gaussian(10.0, 3.0)
    assert g.sigma == 1.0
    assert g.ppf(np.array([0.5]))[0] == 10.0
    assert g.ppf(np.array([0.975]))[0] == pytest.approx(11.959964, abs=1e-6)
    positive = Interval(0.0, math.inf, lower_open=True)
    assert Gaussian(1.0, 0.99).check(positive, "m") is None
    assert "strictly positive" in Gaussian(1.0, 1.0).check(positive, "m")
    assert "impossible" in Uniform(-1.0, 2.0).check(positive, "m")
    assert "below the upper" in Uniform(2.0, 2.0).check(positive, "m")


@pytest.mark.parametrize("spec, message, line", [
    ("    wet_mass: {uniform: [-1.0, 20.0]}\n", "uniform bound -1 is impossible for wet_mass", 4),
    ("    k_ca: {gaussian: 0.1}\n    wet_mass: {gaussian: 25}\n", "3σ = 25 is not smaller than the value", 5),
    ("    nope: {gaussian: 1}\n", "unknown parameter 'nope'", 4),
    ("    k_ca: {gaussian: 0.1, uniform: [0.9, 1.1]}\n", "exactly one of", 4),
    ("    k_ca: {sigma: 0.1}\n", "unknown key 'sigma'", 4),
    ("    rail_elevation: {gaussian: 9}\n", "reaches outside", 4),
    ("    wind_speed: {gaussian: 2}\n", "3σ range -2 to 2 reaches outside", 4),
    ("    wet_mass: {gaussian: 0.1}\n    dry_mass: {gaussian: 0.1}\n", "not both", 5),
])
def test_impossible_distributions_name_file_line_and_field(tmp_path, spec, message, line):
    path = write_mc(tmp_path, "dispersions:\n  parameters:\n" + spec)
    with pytest.raises(GncsimInputError, match=message) as info:
        load_study(path)
    assert info.value.file == str(path)
    assert info.value.line == line
    assert info.value.field.startswith("dispersions.parameters")


def test_dispersions_inside_the_rocket_file(tmp_path):
    text = CALISTO.read_text().replace("data/", str(CALISTO.parent / "data") + "/")
    p = tmp_path / "rocket.yaml"
    p.write_text(text + "\ndispersions:\n  sampling: random\n  parameters:\n    k_ca: {uniform: [0.9, 1.1]}\n"
                 "    environment.rail.elevation_deg: {gaussian: 1.0, mean: 84}\n")
    study = load_study(p)
    assert study.sampling == "random"
    assert study.names == ["k_ca", "rail_elevation"]
    assert study.parameters[1].distribution == Gaussian(84.0, 1.0)
    bad = tmp_path / "bad.yaml"
    bad.write_text(text + "\ndispersions:\n  parameters:\n    k_ca: {uniform: [0.9]}\n")
    with pytest.raises(GncsimInputError) as info:
        load_study(bad)
    assert info.value.line == len(text.splitlines()) + 4


@pytest.mark.parametrize("elevation, azimuth, direction", [(84, 29, 57), (57, 3, 30), (85, 0, 0)])
def test_nominal_values_are_the_numbers_of_the_file(write_rocket, rocket_text, elevation, azimuth, direction):
    """The mean of a gaussian about the rocket's value is exactly what the file says, not a value re-derived
    from the packed row (asin of the rail's unit vector is 1 ulp off for many angles)."""
    from gncsim.build import build_model
    from gncsim.config.loader import load_rocket_file

    text = rocket_text.replace("elevation_deg: 85, azimuth_deg: 0", f"elevation_deg: {elevation}, azimuth_deg: {azimuth}")
    text = text.replace("environment:\n", f"environment:\n  wind: {{speed: 3, direction_deg: {direction}}}\n", 1)
    loaded = load_rocket_file(write_rocket(text))
    model = build_model(loaded)
    for name, value in (("rail_elevation", elevation), ("rail_azimuth", azimuth), ("wind_direction", direction)):
        assert resolve_parameter(name, loaded, model).nominal == float(value)
