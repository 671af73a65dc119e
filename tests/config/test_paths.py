"""Rocket-file paths: parsing, schema introspection, reading and dropping fields."""

import math

import pytest

from gncsim.config.loader import format_path, load_rocket_file
from gncsim.config.paths import field_type, parse_path, set_value_at, value_at
from gncsim.interval import Interval


@pytest.mark.parametrize("text, path", [
    ("fins[0].span", ("fins", 0, "span")),
    ("mass.wet.inertia[1]", ("mass", "wet", "inertia", 1)),
    ("environment.rail.elevation_deg", ("environment", "rail", "elevation_deg")),
    ("mass.wet.inertia[1][2]", ("mass", "wet", "inertia", 1, 2)),
    ("k_ca", ("k_ca",)),
])
def test_paths_round_trip(text, path):
    assert parse_path(text) == path
    assert format_path(path) == text


@pytest.mark.parametrize("text", ["", "a..b", ".a", "a.", "fins[x].span", "1abc", "a b", "fins[-1]"])
def test_malformed_paths_are_not_paths(text):
    assert parse_path(text) is None


@pytest.mark.parametrize("path, leaf, interval", [
    (("body", "diameter"), float, Interval(0.0, 5.0, lower_open=True)),
    (("environment", "rail", "elevation_deg"), float, Interval(0.0, 90.0, lower_open=True)),
    (("environment", "rail", "azimuth_deg"), float, Interval(0.0, 360.0, upper_open=True)),
    (("environment", "site", "elevation"), float, Interval(-500.0, 9000.0)),
    (("fins", 0, "span"), float, Interval(0.0, 10.0, lower_open=True)),
    (("environment", "wind", "turbulence", "correlation"), float, Interval(0.0, 1.0, upper_open=True)),
])
def test_field_types_and_intervals_come_from_the_schema(path, leaf, interval):
    assert field_type(path) == (leaf, interval)


@pytest.mark.parametrize("path", [("body", "colour"), ("fins", "span"), ("body", 0), ("fins",), ("name", "x")])
def test_paths_the_schema_does_not_have(path):
    assert field_type(path) is None


def test_reading_and_writing_fields(calisto_path):
    cfg = load_rocket_file(calisto_path).config
    assert value_at(cfg, ("fins", 0, "span")) == 0.11
    data = cfg.model_dump()
    assert value_at(data, ("environment", "rail", "length")) == 5.2
    with pytest.raises(KeyError):
        value_at(cfg, ("fins", 3, "span"))
    set_value_at(data, ("fins", 0, "span"), 0.2)
    assert data["fins"][0]["span"] == 0.2
