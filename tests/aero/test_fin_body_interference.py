"""``aero.fin_body_interference``: the slender-body factor (1 + τ)² and Barrowman's 1 + τ.

The Barrowman option must reproduce what OpenRocket-class tools print. The references are RocketPy
1.13.0's own Barrowman results for the three rocket files of ``rockets/`` (CP at Mach 0 and the fins'
CNα; static margins at t = 0 and at rail exit), as recorded in the RocketPy validation notes that
ship with the flight data (``rockets/data/SOURCES.md``: RocketPy's test flights, MIT licence).
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from gncsim.aero.estimator import (
    FIN_BODY_INTERFERENCE,
    estimate_tables,
    fin_normal_force_slope,
    fin_span_ratio,
    interference_factor,
)
from gncsim.build import build_model
from gncsim.cli import app
from gncsim.config.loader import load_rocket_file
from gncsim.vehicle.geometry import FinSet

ROCKETS = Path(__file__).resolve().parents[2] / "rockets"

# RocketPy 1.13.0 (Barrowman, K = 1 + τ): whole-rocket CP at Mach 0 [m from the nose tip] and the
# fin set's CNα at Mach 0 [1/rad], for the rockets exactly as these files describe them.
ROCKETPY = {
    "calisto": {"cp_mach0": 1.778036, "fins_cn_alpha": 6.280},
    "ndrt_2020": {"cp_mach0": 1.570440, "fins_cn_alpha": 3.925},
    "bella_lui_2020": {"cp_mach0": 2.011383, "fins_cn_alpha": 10.281},
}


@pytest.fixture(scope="module", params=sorted(ROCKETPY))
def rocket(request):
    return request.param, build_model(load_rocket_file(ROCKETS / f"{request.param}.yaml")).rocket


@pytest.mark.parametrize("tau", [0.05, 0.2, 0.5, 0.8])
def test_factors_are_the_closed_forms(tau):
    # body radius r and span s with r/(s + r) = τ
    r = 0.05
    span = r / tau - r
    fs = FinSet(count=4, root_chord=0.1, tip_chord=0.05, span=span, sweep_length=0.03, thickness=0.004,
                station=1.0, body_radius=r)
    assert fin_span_ratio(fs) == pytest.approx(tau, abs=1e-9)
    assert interference_factor(fs, "slender_body") == pytest.approx((1 + tau) ** 2, abs=1e-9)
    assert interference_factor(fs, "barrowman") == pytest.approx(1 + tau, abs=1e-9)
    assert interference_factor(fs) == interference_factor(fs, "slender_body")


def test_unknown_model_is_refused():
    fs = FinSet(count=3, root_chord=0.1, tip_chord=0.05, span=0.1, sweep_length=0.03, thickness=0.004,
                station=1.0, body_radius=0.05)
    with pytest.raises(ValueError, match="slender_body, barrowman"):
        interference_factor(fs, "nielsen")


def test_barrowman_fins_and_cp_match_rocketpy(rocket):
    name, r = rocket
    ref = ROCKETPY[name]
    g = r.geometry
    t = estimate_tables(g, mach=np.array([0.005, 0.01, 0.05]), fin_body_interference="barrowman")
    fs = g.fin_sets[0]
    fins = 0.5 * fs.count * float(fin_normal_force_slope(fs, 0.005, g.reference_area, interference_model="barrowman"))
    assert fins == pytest.approx(ref["fins_cn_alpha"], rel=3e-3)
    assert (t.cp(0.005) - ref["cp_mach0"]) / g.diameter == pytest.approx(0.0, abs=0.02)
    # the slender-body default carries fin lift onto the body: more lift aft, CP further aft
    t_sb = estimate_tables(g, mach=np.array([0.005, 0.01, 0.05]))
    assert t_sb.cp(0.005) > t.cp(0.005) + 0.3 * g.diameter


def _with_aero(tmp_path: Path, name: str, line: str) -> Path:
    text = (ROCKETS / f"{name}.yaml").read_text()
    text = re.sub(r"^aero:\n  source: estimator\n", f"aero:\n  source: estimator\n  {line}\n", text, count=1, flags=re.M)
    assert line in text
    p = tmp_path / f"{name}.yaml"
    p.write_text(text)
    for f in (ROCKETS / "data").iterdir():
        (tmp_path / "data").mkdir(exist_ok=True)
        dst = tmp_path / "data" / f.name
        if not dst.exists():
            dst.symlink_to(f)
    return p


def test_the_file_chooses_the_model(tmp_path):
    p = _with_aero(tmp_path, "calisto", "fin_body_interference: barrowman")
    chosen = build_model(load_rocket_file(p)).rocket.aero
    assert chosen.notes["fin_body_interference"] == "barrowman"
    default = build_model(load_rocket_file(ROCKETS / "calisto.yaml")).rocket.aero
    assert default.notes["fin_body_interference"] == "slender_body"
    ratio = chosen.fin_cn_alpha(0.3, 0) / default.fin_cn_alpha(0.3, 0)
    assert ratio == pytest.approx(1.0 / (1.0 + fin_span_ratio(default_geometry_fins(p))), rel=1e-9)


def default_geometry_fins(path: Path) -> FinSet:
    return build_model(load_rocket_file(path)).rocket.geometry.fin_sets[0]


@pytest.mark.parametrize("value", ["nielsen", "1", "true", "[barrowman]", "null"])
def test_bad_values_exit_2_with_the_line(tmp_path, value):
    p = _with_aero(tmp_path, "calisto", f"fin_body_interference: {value}")
    line = next(i for i, s in enumerate(p.read_text().splitlines(), 1) if "fin_body_interference" in s)
    res = CliRunner().invoke(app, ["validate", str(p)])
    assert res.exit_code == 2, res.output
    err = [s for s in res.stderr.splitlines() if s.strip()]
    assert len(err) == 1 and "Traceback" not in res.stderr
    assert f"{p}:{line}: aero.fin_body_interference:" in err[0]


def test_validate_prints_both_margins_and_barrowman_is_rocketpys():
    res = CliRunner().invoke(app, ["validate", str(ROCKETS / "calisto.yaml")])
    assert res.exit_code == 0, res.output
    m = re.search(r"fin-body interference slender_body (-?\d+\.\d+) cal / barrowman \(OpenRocket\) (-?\d+\.\d+) cal",
                  res.stdout)
    assert m, res.stdout
    slender, barrowman = map(float, m.groups())
    # the file flies with the default, so its margin is the slender-body one
    assert f"static margin at Mach 0.3 {slender:.2f} cal" in res.stdout
    # RocketPy's Barrowman margin of Calisto (wet CG) is 2.199 cal at Mach 0 and 2.403 at Mach 0.5
    # (CP x = 1.80396 m); Mach 0.3 lies between
    assert 2.199 - 0.02 < barrowman < 2.403
    assert slender - barrowman > 1.0


def test_flight_rail_exit_margin_with_barrowman_is_rocketpys(tmp_path):
    """RocketPy flies Calisto with 2.276 cal of stability margin at rail exit."""
    p = _with_aero(tmp_path, "calisto", "fin_body_interference: barrowman")
    res = CliRunner().invoke(app, ["fly", str(p), "--json", "--no-log", "--out", str(tmp_path / "out")])
    assert res.exit_code == 0, res.output
    summary = json.loads(res.stdout)
    assert summary["static_margin_rail_exit_cal"] == pytest.approx(2.276, abs=0.05)


def test_models_are_the_schema_choices():
    from gncsim.config.schema import AeroConfig

    assert set(AeroConfig.model_json_schema()["properties"]["fin_body_interference"]["enum"]) == set(FIN_BODY_INTERFERENCE)
    assert AeroConfig().fin_body_interference == "slender_body"
    assert math.isfinite(interference_factor(FinSet(count=3, root_chord=0.1, tip_chord=0.05, span=0.1, sweep_length=0.03,
                                                    thickness=0.004, station=1.0, body_radius=0.05), "barrowman"))
