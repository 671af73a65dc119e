"""The flight log and summary: every column, CSV and Parquet round trips."""

from __future__ import annotations

import math

import numpy as np
import pyarrow.parquet as pq
import pytest

from gncsim.dynamics import layout as L
from gncsim.flight.log import SUMMARY_KEYS


def test_summary_has_every_key(calisto_result):
    s = calisto_result.summary()
    for k in SUMMARY_KEYS:
        assert k in s and s[k] is not None and math.isfinite(s[k]), k
    assert s["status"] == "ok"
    assert s["landing_radius_m"] == pytest.approx(math.hypot(s["landing_east_m"], s["landing_north_m"]))


def test_log_columns_are_consistent(calisto_result):
    log = calisto_result.flight_log()
    v = np.sqrt(log["vx_east_mps"] ** 2 + log["vy_north_mps"] ** 2 + log["vz_up_mps"] ** 2)
    np.testing.assert_allclose(v, log["speed_mps"], rtol=1e-12)
    np.testing.assert_allclose(log["altitude_agl_m"], log["z_asl_m"] - 1400.0, atol=1e-9)
    air = log["phase"] == L.COAST
    np.testing.assert_allclose(log["mach"][air], log["airspeed_mps"][air] / log["speed_of_sound_mps"][air])
    # maximum speed in the summary is the log's maximum before the canopy opens
    assert calisto_result.summary()["max_speed_mps"] == pytest.approx(log["speed_mps"].max(), rel=1e-9)


def test_csv_and_parquet_round_trip(calisto_result, tmp_path):
    log = calisto_result.flight_log()
    csv = log.to_csv(tmp_path / "log.csv")
    pq_path = log.to_parquet(tmp_path / "log.parquet")
    data = np.genfromtxt(csv, delimiter=",", names=True, dtype=None, encoding="utf-8")
    assert len(data) == len(log)
    np.testing.assert_allclose(data["altitude_agl_m"], log["altitude_agl_m"], rtol=1e-8, atol=1e-6)
    table = pq.read_table(pq_path)
    assert table.num_rows == len(log)
    np.testing.assert_array_equal(table.column("time_s").to_numpy(), log["time_s"])
    assert set(table.column("phase_name").to_pylist()) == {"rail", "powered", "coast", "descent", "landed"}


UNDEFINED_UNDER_CANOPY = ("q0", "q1", "q2", "q3", "p_radps", "q_radps", "r_radps", "xcg_m", "alpha_deg",
                          "u_body_mps", "v_body_mps", "w_body_mps", "aero_mx_nm", "aero_my_nm", "aero_mz_nm")


@pytest.mark.parametrize("column", UNDEFINED_UNDER_CANOPY)
def test_columns_the_point_mass_descent_does_not_define_are_nan_under_canopy(calisto_result, column):
    log = calisto_result.flight_log()
    descent = log["phase"] >= L.DESCENT
    assert descent.sum() > 100
    assert np.all(np.isnan(log[column][descent]))
    assert np.all(np.isfinite(log[column][~descent]))


def test_plots_skip_the_nan_of_the_descent(calisto_result, tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    from gncsim.analysis.plots import plot_flight

    plot_flight(calisto_result.flight_log(), tmp_path)
    assert len(list(tmp_path.glob("*.png"))) >= 5
