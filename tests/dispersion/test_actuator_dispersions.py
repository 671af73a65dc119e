"""Contract C3 in a Monte Carlo: dispersed actuator fields and the navigation covariance scale reach each flight."""

from __future__ import annotations

import numpy as np
import pyarrow.parquet as pq
import yaml

from gncsim.build import build_model
from gncsim.config.loader import load_rocket_file, parse_rocket_text
from gncsim.dispersion.runner import run_montecarlo
from gncsim.dispersion.software import batch_flight_software
from gncsim.dispersion.study import make_study
from gncsim.gnc.navigation.kernels import N_NOMINAL, X_Q, propagate

from dispersion_helpers import ROOT

TABS = ROOT / "rockets" / "fin_tabs_114in.yaml"
SENSORS = ROOT / "rockets" / "calisto_sensors.yaml"
ACTUATOR = {"actuator_max_deflection": {"uniform": [0.3, 1.0]}, "actuator_rate_limit": {"uniform": [20.0, 300.0]},
            "actuator_time_constant": {"uniform": [0.005, 0.05]}}


def test_a_monte_carlo_disperses_the_actuator_and_each_flight_keeps_to_its_own_limit(tmp_path):
    """The roll loop saturates the tabs (limits of 0.3°–1°): each flight's peak is its own sampled limit; the
    flights of one batch of three give the table of three batches of one, bit for bit."""
    study = make_study(load_rocket_file(TABS), ACTUATOR)
    batch = run_montecarlo(study, 3, seed=3, out=tmp_path / "batch", workers=1, batch_size=3, progress=False)
    alone = run_montecarlo(study, 3, seed=3, out=tmp_path / "alone", workers=1, batch_size=1, progress=False)
    assert pq.read_table(batch.results_path).sort_by("sample").equals(pq.read_table(alone.results_path).sort_by("sample"))
    cols = batch.columns()
    assert list(cols["status"]) == ["ok"] * 3
    limit, peak = cols["actuator_max_deflection"], cols["tabs.peak_deflection_deg"]
    assert len(set(np.round(limit, 6))) == 3
    assert np.all(peak <= limit * (1.0 + 1e-12)) and np.all(peak >= limit * (1.0 - 1e-12))
    assert np.all(cols["tabs.saturation_time_s"] > 1.0)
    assert np.all(cols["tabs.peak_rate_dps"] <= cols["actuator_rate_limit"] * (1.0 + 1e-12))


def test_the_navigation_covariance_scale_disperses_and_scales_the_process_noise():
    data = yaml.safe_load(SENSORS.read_text())
    data["navigation"] = {"type": "ekf", "covariance_scale": 1.0}
    text = yaml.safe_dump(data).replace("data/", str(SENSORS.parent / "data") + "/")
    loaded = parse_rocket_text(text, SENSORS.parent / "scaled.yaml")
    model = build_model(loaded)
    study = make_study(loaded, {"navigation_covariance_scale": {"uniform": [0.5, 2.0]}}, model=model)
    values = np.array([[0.5], [1.0], [2.0]])
    sw = batch_flight_software(study, model, values, [1, 2, 3])
    ekf = next(b for b in sw.blocks if b.name == "navigation")
    ekf.reset(3)
    np.testing.assert_array_equal(ekf.scale, values[:, 0])
    # one strapdown step from the same state, no initial uncertainty: the process noise is the scale times the same Q
    x = np.zeros((3, N_NOMINAL))
    x[:, X_Q] = 1.0
    p = np.zeros((3, 15, 15))
    zero, accel = np.zeros((3, 3)), np.tile([0.0, 0.0, ekf.gravity], (3, 1))
    propagate(x, p, ekf.mode, zero, zero, accel, accel, 0.01, zero, ekf.gravity, 0.0, 0.0, *ekf._q, ekf._q_descent,
              ekf.scale, np.zeros((3, 14)), np.zeros((3, 3)), np.zeros(3, dtype=bool), 2.0 * ekf.gravity)
    assert p[0, 3, 3] > 0.0 and p[0, 6, 6] > 0.0
    for k in (3, 6, 9, 12):
        np.testing.assert_allclose(p[:, k, k] / p[1, k, k], values[:, 0], rtol=1e-12)
