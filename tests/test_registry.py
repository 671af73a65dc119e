"""Registries: components by name, user components by Python path, with their interface checked."""

from __future__ import annotations

import sys
import textwrap

import pytest

from gncsim.gnc.blocks import Block, TruthNavigation
from gncsim.gnc.registry import ACTUATORS, CONTROLLERS, NAVIGATION, SENSORS
from gncsim.registry import Registry, RegistryError, is_python_path


def test_register_get_create_and_list():
    reg = Registry("widget", "(x) -> int")
    reg.register("double", lambda x: 2 * x)

    @reg.register("square")
    def square(x):
        return x * x

    assert reg.names() == ("double", "square") and "square" in reg
    assert reg.create("double", 4) == 8 and reg.get("square")(3) == 9
    with pytest.raises(ValueError, match="already registered"):
        reg.register("double", lambda x: x)
    reg.register("double", lambda x: 3 * x, replace=True)
    assert reg.create("double", 1) == 3


@pytest.mark.parametrize("bad", ["", "1abc", "with space", "dash-name", "a:b"])
def test_names_must_be_identifiers(bad):
    with pytest.raises(ValueError, match="letters, digits and underscores"):
        Registry("widget", "()").register(bad, lambda: 0)


def test_unknown_name_lists_the_choices():
    with pytest.raises(RegistryError, match=r"unknown navigation type 'ekf9': choose one of truth, ekf, or give a Python path"):
        NAVIGATION.get("ekf9")


@pytest.fixture
def user_module(tmp_path, monkeypatch):
    (tmp_path / "team_flight_code.py").write_text(textwrap.dedent("""
        from gncsim.gnc.blocks import Block
        from gncsim.gnc.messages import ControlCommand

        class Hold(Block):
            kind = "controller"
            outputs = {"command": ControlCommand}

        class NotABlock:
            pass

        value = 3
        """))
    (tmp_path / "team_broken.py").write_text("raise RuntimeError('boom at import')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    yield
    for m in ("team_flight_code", "team_broken"):
        sys.modules.pop(m, None)


def test_a_user_block_by_python_path(user_module):
    cls = CONTROLLERS.get("team_flight_code:Hold")
    assert issubclass(cls, Block)
    block = CONTROLLERS.create("team_flight_code:Hold", "hold", 20.0)
    assert block.name == "hold" and block.rate_hz == 20.0


@pytest.mark.parametrize("path, message", [
    ("no_such_team_module:Ctl", "cannot import module 'no_such_team_module'"),
    ("team_broken:Ctl", "importing 'team_broken' failed: RuntimeError: boom at import"),
    ("team_flight_code:Missing", "has no 'Missing'"),
    ("team_flight_code:NotABlock", "lacks inputs, outputs, step"),
    ("team_flight_code:value", "is not callable"),
])
def test_a_bad_python_path_says_why(user_module, path, message):
    with pytest.raises(RegistryError, match=message):
        CONTROLLERS.get(path)


@pytest.mark.parametrize("text, expected", [
    ("pkg.mod:Class", True), ("pkg:Outer.Inner", True), ("mod:f", True),
    ("estimator", False), ("/tmp/x.py:Class", False), ("pkg.mod:", False), (":Class", False), ("a b:C", False),
])
def test_python_path_form(text, expected):
    assert is_python_path(text) is expected


def test_built_in_block_types_are_registered_with_one_signature():
    assert NAVIGATION.get("truth") is TruthNavigation
    nav = NAVIGATION.create("truth", "nav", 50.0)
    ctl = CONTROLLERS.create("fixed", "ctl", 25.0, deflections=[0.0, 0.1])
    act = ACTUATORS.create("ideal_fins", "fins", 100.0, n_fins=2)
    assert (nav.rate_hz, ctl.rate_hz, act.rate_hz) == (50.0, 25.0, 100.0)
    assert SENSORS.kind == "sensor type"
