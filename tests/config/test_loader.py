"""Every kind of bad rocket file is refused with one message naming the file, line and field."""

from __future__ import annotations

import json

import pytest

from gncsim.build import load_model
from gncsim.config.loader import load_rocket_file
from gncsim.config.schema import RocketFile
from gncsim.errors import GncsimInputError


def _error(path) -> GncsimInputError:
    with pytest.raises(GncsimInputError) as info:
        load_model(path)
    return info.value


def _line_of(text: str, needle: str) -> int:
    return text.splitlines().index(next(l for l in text.splitlines() if needle in l)) + 1


def test_the_example_is_valid(calisto_path):
    loaded = load_rocket_file(calisto_path)
    assert loaded.config.name == "Calisto"
    assert loaded.config.environment.wind.shear_exponent == 0.14  # the paper's default


def test_yaml_syntax_error_names_the_line(write_rocket, rocket_text):
    text = rocket_text.replace("  diameter: 0.127", "  diameter: [0.127")
    e = _error(write_rocket(text))
    assert "YAML syntax error" in e.message and e.line is not None and e.file.endswith("rocket.yaml")


def test_unknown_key(write_rocket, rocket_text):
    text = rocket_text.replace("  diameter: 0.127", "  diameter: 0.127\n  diamter: 0.1")
    e = _error(write_rocket(text))
    assert e.field == "body.diamter" and "unknown key" in e.message
    assert e.line == _line_of(text, "diamter")


def test_missing_key(write_rocket, rocket_text):
    text = rocket_text.replace("    span: 0.110\n", "")
    e = _error(write_rocket(text))
    assert e.field == "fins[0].span" and "missing" in e.message
    assert e.line == _line_of(text, "- name: fins")


def test_wrong_type(write_rocket, rocket_text):
    text = rocket_text.replace("count: 4", "count: four")
    e = _error(write_rocket(text))
    assert e.field == "fins[0].count" and e.line == _line_of(text, "count: four")


def test_negative_length(write_rocket, rocket_text):
    text = rocket_text.replace("tube_length: 1.914366", "tube_length: -1.9")
    e = _error(write_rocket(text))
    assert e.field == "body.tube_length" and "greater than 0" in e.message


def test_dry_mass_above_wet(write_rocket, rocket_text):
    text = rocket_text.replace("mass: 16.241", "mass: 20.0")
    e = _error(write_rocket(text))
    assert e.field == "mass.dry.mass" and "above the wet mass" in e.message
    assert e.line == _line_of(text, "mass: 20.0")


def test_cg_outside_body(write_rocket, rocket_text):
    text = rocket_text.replace("cg: 1.382825", "cg: 7.5")
    e = _error(write_rocket(text))
    assert e.field == "mass.dry.cg" and "outside the body" in e.message


def test_inertia_impossible(write_rocket, rocket_text):
    text = rocket_text.replace("[0.036, 7.864455, 7.864455]", "[20.0, 7.864455, 7.864455]")
    e = _error(write_rocket(text))
    assert e.field == "mass.dry.inertia" and "triangle" in e.message


def test_missing_motor_file(write_rocket, rocket_text):
    text = rocket_text.replace("Cesaroni_M1670.eng", "no_such_motor.eng")
    e = _error(write_rocket(text))
    assert e.field == "motor.file" and "not found" in e.message and e.line == _line_of(text, "no_such_motor")


def test_thrust_curve_time_must_increase(write_rocket, rocket_text, tmp_path):
    (tmp_path / "bad.eng").write_text("X 75 757 0 3.1 5.2 CTI\n0.1 100\n0.5 900\n0.4 800\n1.0 0\n")
    text = rocket_text.replace(rocket_text.split("\n  file: ")[1].split("\n")[0], "bad.eng")
    e = _error(write_rocket(text))
    assert e.file.endswith("bad.eng") and e.line == 4 and "does not increase" in e.message


def test_propellant_mass_mismatch(write_rocket, rocket_text):
    e = _error(write_rocket(rocket_text.replace("propellant_mass: 2.955912", "propellant_mass: 4.0")))
    assert e.field == "motor.propellant_mass"


def test_parachute_needs_an_area(write_rocket, rocket_text):
    e = _error(write_rocket(rocket_text.replace("    cd_area: 1.0\n", "    cd: 1.3\n")))
    assert e.field == "parachutes[0]" and "cd_area" in e.message


def test_bad_trigger(write_rocket, rocket_text):
    e = _error(write_rocket(rocket_text.replace("trigger: apogee", "trigger: burnout")))
    assert e.field.startswith("parachutes[0].trigger")


def test_rail_shorter_than_button_distance(write_rocket, rocket_text):
    e = _error(write_rocket(rocket_text.replace("length: 5.2", "length: 1.0")))
    assert e.field == "environment.rail.length"


def test_missing_drag_curve_file(write_rocket, rocket_text):
    e = _error(write_rocket(rocket_text.replace("calisto_power_on_drag.csv", "nope.csv")))
    assert e.field == "aero.drag_curve.power_on"


def test_empty_and_non_mapping_files(write_rocket):
    assert "empty" in _error(write_rocket("")).message
    assert "mapping" in _error(write_rocket("- a\n- b\n")).message


def test_json_schema_lists_every_section():
    schema = RocketFile.model_json_schema()
    for key in ("body", "fins", "mass", "motor", "parachutes", "environment", "aero", "simulation"):
        assert key in schema["properties"]
    assert schema["additionalProperties"] is False
    json.dumps(schema)


@pytest.mark.parametrize("inflation", ["{}", "{time: 0.5, distance: 20}", "{exponent: 2}", "{added_mass_coefficient: 1}"])
def test_an_inflation_needs_exactly_one_of_a_filling_time_and_distance(write_rocket, rocket_text, inflation):
    text = rocket_text.replace("    cd_area: 10.0\n", f"    cd_area: 10.0\n    inflation: {inflation}\n")
    e = _error(write_rocket(text))
    assert e.field == "parachutes[1].inflation" and "filling time or the filling distance" in e.message
    assert e.line == text.splitlines().index(f"    inflation: {inflation}") + 1


@pytest.mark.parametrize("gravity, field, words", [
    ("{model: wgs84, value: 9.8}", "environment.gravity.value", "constant model"),
    ("{model: j2}", "environment.gravity.model", "constant"),
    ("{value: 9.8, extra: 1}", "environment.gravity.extra", ""),
    ("\"9.81\"", "environment.gravity", ""),
])
def test_a_bad_gravity_names_its_field(write_rocket, rocket_text, gravity, field, words):
    e = _error(write_rocket(rocket_text.replace("  gravity: 9.79133\n", f"  gravity: {gravity}\n")))
    assert e.field == field and words in e.message


@pytest.mark.parametrize("gravity, g0", [("9.8", 9.8), ("{model: constant}", 9.81), ("{value: 9.7}", 9.7)])
def test_constant_gravity_in_every_form(write_rocket, rocket_text, gravity, g0):
    env = load_model(write_rocket(rocket_text.replace("  gravity: 9.79133\n", f"  gravity: {gravity}\n"))).environment
    assert (env.gravity, env.gravity_k1, env.gravity_k2, env.earth_rate) == (g0, 0.0, 0.0, (0.0, 0.0, 0.0))


@pytest.mark.parametrize("tag", __import__("gncsim.config.schema", fromlist=["UNION_TAGS"]).UNION_TAGS)
def test_a_key_named_like_a_union_tag_keeps_its_place_in_the_path(tag):
    from gncsim.config.loader import pydantic_location

    # pydantic's location of an error in a tagged-union member: section, member tag, field.
    data = {"section": {tag: "bad value"}}
    assert pydantic_location(("section", tag, tag), data) == ("section", tag)
    # the member tag alone (no such key in the data) is dropped, at any depth
    assert pydantic_location(("section", tag, "other"), {"section": {"other": 1}}) == ("section", "other")
    assert pydantic_location(("items", 0, tag, "x"), {"items": [{"x": 1}]}) == ("items", 0, "x")
    # below the data (a missing key), tags are still dropped and keys kept
    assert pydantic_location(("section", tag, "missing"), {"section": {}}) == ("section", "missing")


@pytest.mark.parametrize("rocket, old, new, field", [
    ("fin_tabs_114in.yaml", "    roll_weights:", "    python: 'not a path'\n    roll_weights:", "design.gains.python"),
    ("fin_tabs_114in.yaml", "controller:\n  type: pid\n", "controller:\n  type: python\n  python: 'not a path'\n",
     "controller.python"),
])
def test_a_field_named_python_is_named_in_the_error(tmp_path, rocket, old, new, field):
    from pathlib import Path

    src = Path(__file__).resolve().parents[2] / "rockets"
    text = (src / rocket).read_text()
    assert old in text
    text = text.replace(old, new, 1)
    (tmp_path / "data").symlink_to(src / "data")
    path = tmp_path / rocket
    path.write_text(text)
    e = _error(path)
    assert e.field == field and "not a path" in e.message
    assert e.line == _line_of(text, "'not a path'")
