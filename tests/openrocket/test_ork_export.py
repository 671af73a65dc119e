"""Export to .ork and back: the same rocket file."""

from __future__ import annotations

import zipfile

import numpy as np
import pytest
import yaml

from gncsim.build import build_model
from gncsim.config.loader import load_rocket_file
from gncsim.openrocket.export import export_rocket
from gncsim.openrocket.mapping import import_design
from gncsim.openrocket.reader import read_ork

from openrocket_helpers import DESIGNS, ROOT


def _content(path):
    cfg = yaml.safe_load(path.read_text())
    motor_file = cfg["motor"].pop("file")
    return cfg, (path.parent / motor_file).read_text()


@pytest.mark.parametrize("name", list(DESIGNS))
def test_import_export_import_gives_the_same_rocket_file(tmp_path, name):
    first = tmp_path / "first.yaml"
    import_design(DESIGNS[name], motor_out_name="first_thrust.csv").write(first)
    loaded = load_rocket_file(first)
    ork = tmp_path / "exported.ork"
    export_rocket(loaded, build_model(loaded), ork)
    assert zipfile.is_zipfile(ork)
    second = tmp_path / "second.yaml"
    again = import_design(ork, motor_out_name="second_thrust.csv")
    again.write(second)
    assert _content(second) == _content(first)
    assert load_rocket_file(second).config == load_rocket_file(first).config.model_copy(
        update={"motor": load_rocket_file(second).config.motor})


def test_calisto_components_survive_the_round_trip(tmp_path):
    src = ROOT / "rockets" / "calisto.yaml"
    loaded = load_rocket_file(src)
    model = build_model(loaded)
    ork = tmp_path / "calisto.ork"
    notes = export_rocket(loaded, model, ork)
    back = import_design(ork, motor_out_name="calisto_thrust.csv")
    back.write(tmp_path / "calisto.yaml")
    cfg = load_rocket_file(tmp_path / "calisto.yaml").config
    orig = loaded.config
    assert cfg.body.model_dump() == orig.body.model_dump()
    assert [f.model_dump() for f in cfg.fins] == [f.model_dump() for f in orig.fins]
    assert cfg.mass.wet.mass == orig.mass.wet.mass and cfg.mass.dry.cg == orig.mass.dry.cg
    assert cfg.environment.rail.model_dump() == orig.environment.rail.model_dump()
    # parachutes: the drag areas survive (OpenRocket has no Cd·A, so Cd 0.8 and the matching diameter)
    for a, b in zip(cfg.parachutes, orig.parachutes):
        assert a.cd * np.pi * a.diameter**2 / 4 == pytest.approx(b.cd_area if b.cd_area else b.cd * np.pi * b.diameter**2 / 4)
        assert a.trigger == b.trigger
    # the thrust curve is the built one, point for point
    t, f = np.loadtxt(tmp_path / cfg.motor.file, delimiter=",", skiprows=1).T
    assert np.array_equal(t, model.rocket.motor.time) and np.array_equal(f, model.rocket.motor.thrust)
    assert any("cd_area" in n for n in notes)


def test_exported_document_is_an_openrocket_19_design(tmp_path):
    loaded = load_rocket_file(ROOT / "rockets" / "calisto.yaml")
    ork = tmp_path / "c.ork"
    export_rocket(loaded, build_model(loaded), ork)
    doc = read_ork(ork)
    assert (doc.container, doc.version) == ("zip", "1.9")
    stage = doc.root.find("rocket/subcomponents/stage")
    assert [c.tag for c in stage.find("subcomponents")] == ["nosecone", "bodytube", "transition"]
    fins = stage.find(".//trapezoidfinset")
    assert fins.findtext("fincount") == "4"            # an integer, as OpenRocket reads it
    assert doc.root.find(".//motor/designation").text == "M1670-BS"
