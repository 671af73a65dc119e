"""A Monte Carlo of the fin-tab roll example closed on the EKF (rockets/fin_tabs_114in_ekf_montecarlo.yaml):
mass, motor, pad, wind, sensor, navigation and actuator dispersions, seeded, the same bit for bit on one worker
and on two."""

from __future__ import annotations

import numpy as np
import pyarrow.parquet as pq
import pytest

from gncsim.dispersion.runner import run_montecarlo
from gncsim.dispersion.study import load_study
from tests.hostile_cases import ROCKETS

STUDY = ROCKETS / "fin_tabs_114in_ekf_montecarlo.yaml"


@pytest.mark.slow
def test_the_fin_tab_monte_carlo_on_the_estimate_is_bit_identical_across_worker_counts(tmp_path):
    study = load_study(STUDY)
    # the EKF runs under the parachute, so its flights stay in the loop to landing and the batches are made
    # by sample index (docs/montecarlo.md): the same two batches of three, flown by one process or by two
    one = run_montecarlo(study, 6, seed=11, out=tmp_path / "one", workers=1, batch_size=3, progress=False)
    two = run_montecarlo(study, 6, seed=11, out=tmp_path / "two", workers=2, batch_size=3, progress=False)
    a = pq.read_table(one.results_path).sort_by("sample")
    b = pq.read_table(two.results_path).sort_by("sample")
    assert a.column_names == b.column_names and a.num_rows == b.num_rows == 6
    for name in a.column_names:       # bit for bit; NaN (the attitude under the parachute) equals NaN
        x, y = a.column(name).to_numpy(zero_copy_only=False), b.column(name).to_numpy(zero_copy_only=False)
        if x.dtype.kind == "f":
            np.testing.assert_array_equal(x.view(np.int64), y.view(np.int64), err_msg=name)
        else:
            assert list(x) == list(y), name
    cols = one.columns()
    assert list(cols["status"]) == ["ok"] * 6
    # the sensor fields were dispersed: every flight has its own GPS and barometer
    for name in ("gps_horizontal_accuracy", "gps_output_probability", "barometer_noise", "wind_speed",
                 "accelerometer_noise_scale", "navigation_covariance_scale", "actuator_max_deflection",
                 "actuator_rate_limit", "actuator_time_constant"):
        assert len(set(np.round(cols[name], 12))) == 6, name
    # every flight closed its roll loop on its own estimate: the roll rate stays near the rail-exit transient
    # (about 10 °/s on the rail, the open loop spins past 100 °/s), the tabs well inside their 10° limit
    assert np.all(cols["roll.roll_rate_max_dps"] < 20.0)
    # each flight's tabs stay inside its own sampled limit (8° to 10°)
    assert np.all((cols["tabs.peak_deflection_deg"] > 0.1)
                  & (cols["tabs.peak_deflection_deg"] <= cols["actuator_max_deflection"] + 1e-9))
    assert np.all(cols["tabs.saturation_time_s"] == 0.0)
    assert np.all(cols["navigation_error.apogee_attitude_error_deg"] < 2.0)
    assert np.all(cols["navigation_error.apogee_position_error_m"] < 10.0)
    # and the flights differ: the dispersions reach the trajectory
    assert np.ptp(cols["apogee_m"]) > 20.0 and np.ptp(cols["landing_east_m"]) > 1.0
