"""``motor.nozzle_diameter``: the nozzle exit carries no base drag while the motor burns (the estimator's power-on CA)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from gncsim.aero.drag_buildup import base_drag_coefficient
from gncsim.build import build_geometry, estimator_source
from gncsim.config.loader import load_rocket_file
from gncsim.cli import app

ROCKETS = Path(__file__).resolve().parents[2] / "rockets"

#: rocket file -> RocketPy's nozzle exit radius of its acceptance case (../shared/data/rocketpy/FLIGHTS.md)
NOZZLE_RADIUS = {"calisto.yaml": 0.033, "ndrt_2020.yaml": 0.02475, "bella_lui_2020.yaml": 0.04445}


@pytest.mark.parametrize("name", sorted(NOZZLE_RADIUS))
def test_power_on_base_drag_leaves_out_the_nozzle_exit(name):
    loaded = load_rocket_file(ROCKETS / name)
    geometry = build_geometry(loaded.config)
    assert geometry.extra["exhaust_radius"] == pytest.approx(NOZZLE_RADIUS[name])
    tables = estimator_source(loaded, geometry, 0.0)
    a_ref = geometry.reference_area
    for m in (0.3, 0.7, 1.5):
        if m > tables.mach[-1]:
            continue
        saved = float(base_drag_coefficient(m)) * math.pi * NOZZLE_RADIUS[name] ** 2 / a_ref
        assert tables.ca(m) - tables.ca(m, power_on=True) == pytest.approx(saved, rel=1e-4)


def test_without_it_half_the_aft_diameter(write_rocket, rocket_text):
    p = write_rocket(rocket_text.replace("  nozzle_diameter: 0.066", "  # no nozzle diameter"))
    loaded = load_rocket_file(p)
    geometry = build_geometry(loaded.config)
    assert "exhaust_radius" not in geometry.extra
    tables = estimator_source(loaded, geometry, 0.0)
    saved = float(base_drag_coefficient(0.3)) * math.pi * (0.5 * geometry.aft_radius) ** 2 / geometry.reference_area
    assert tables.ca(0.3) - tables.ca(0.3, power_on=True) == pytest.approx(saved, rel=1e-4)


@pytest.mark.parametrize("value", ["0.0871", "0.2", "9.9"])
def test_a_nozzle_wider_than_the_base_is_refused_with_its_line(value, write_rocket, rocket_text):
    text = rocket_text.replace("  nozzle_diameter: 0.066", f"  nozzle_diameter: {value}")
    p = write_rocket(text)
    line = next(i for i, l in enumerate(text.splitlines(), 1) if "nozzle_diameter" in l)
    res = CliRunner().invoke(app, ["validate", str(p)])
    assert res.exit_code == 2
    lines = [l for l in res.stderr.splitlines() if l.strip()]
    assert len(lines) == 1 and f"{p}:{line}: motor.nozzle_diameter:" in lines[0] and "aft diameter (0.087 m)" in lines[0]


def test_at_the_aft_diameter_it_is_accepted(write_rocket, rocket_text):
    p = write_rocket(rocket_text.replace("  nozzle_diameter: 0.066", "  nozzle_diameter: 0.087"))
    assert CliRunner().invoke(app, ["validate", str(p)]).exit_code == 0
