"""The builder's registries: aerodynamic sources and atmosphere models by name or by a user's Python path."""

from __future__ import annotations

import sys
import textwrap

import numpy as np
import pytest

from gncsim.build import AERO_SOURCES, ATMOSPHERE_MODELS, build_model
from gncsim.config.loader import load_rocket_file
from gncsim.errors import GncsimInputError


@pytest.fixture
def team_module(tmp_path, monkeypatch):
    (tmp_path / "team_models.py").write_text(textwrap.dedent("""
        from gncsim.build import estimator_source, isa_model

        def stiffer_fins(loaded, geometry, moment_reference):
            t = estimator_source(loaded, geometry, moment_reference)
            return t.with_axial(t.ca_power_off * 2.0, t.ca_power_on * 2.0, source="team: double drag")

        def hot_day(loaded, site):
            return isa_model(loaded, site)

        def wrong_type(loaded, geometry, moment_reference):
            return 42
        """))
    monkeypatch.syspath_prepend(str(tmp_path))
    yield
    sys.modules.pop("team_models", None)


def _with(rocket_text, old, new):
    assert old in rocket_text
    return rocket_text.replace(old, new, 1)


def test_built_in_names_are_registered():
    assert AERO_SOURCES.names() == ("estimator", "datcom")
    assert ATMOSPHERE_MODELS.names() == ("isa", "era5", "sounding")


def test_a_user_aero_source_by_python_path_is_used(team_module, write_rocket, rocket_text, calisto_model):
    text = _with(rocket_text, "source: estimator", "source: team_models:stiffer_fins")
    model = build_model(load_rocket_file(write_rocket(text)))
    # the user's drag doubling shows in the tables before the file's drag curve replaces the zero-alpha CA
    assert "team: double drag" in model.rocket.aero.source
    np.testing.assert_allclose(model.rocket.aero.fin_cn, calisto_model.rocket.aero.fin_cn)


def test_a_user_atmosphere_by_python_path(team_module, write_rocket, rocket_text):
    text = _with(rocket_text, "{model: isa}", "{model: team_models:hot_day}")
    model = build_model(load_rocket_file(write_rocket(text)))
    assert model.environment.atmosphere is not None


@pytest.mark.parametrize("value, message", [
    ("no_such_module_xyz:tables", "cannot import module 'no_such_module_xyz'"),
    ("team_models:missing", "has no 'missing'"),
    ("team_models:wrong_type", "returned int, not AeroTables"),
])
def test_a_bad_aero_source_names_the_field_and_line(team_module, write_rocket, rocket_text, value, message):
    text = _with(rocket_text, "source: estimator", f"source: {value}")
    path = write_rocket(text)
    with pytest.raises(GncsimInputError, match=message) as info:
        build_model(load_rocket_file(path))
    err = info.value
    assert err.field == "aero.source" and err.file == str(path)
    assert text.splitlines()[err.line - 1].strip().startswith("source:")
