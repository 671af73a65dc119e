"""Unit tests of gncsim.analysis.compare on synthetic flights and logs."""

import json

import numpy as np
import pytest

from gncsim.analysis.compare import (
    QUANTITIES,
    compare_flight,
    comparison_table,
    measured_landing,
    plot_comparison,
    simulated_acceleration,
)
from gncsim.analysis.measured_log import MeasuredLog
from gncsim.dynamics import layout as L
from gncsim.errors import GncsimInputError
from gncsim.flight.log import FlightLog

G = 9.81
V0 = 100.0  # launch speed of the synthetic ballistic flight
T_APO = V0 / G
H_APO = V0**2 / (2 * G)
T_LAND = 2 * T_APO


def _sim_log(dt=0.01, landed=True):
    """A ballistic flight: up at V0, down to the ground, then one 'landed' row."""
    t = np.arange(0.0, T_LAND, dt)
    if landed:
        t = np.append(t, T_LAND)
    data = np.zeros((t.size, L.N_LOG))
    col = L.LOG_COLUMNS.index
    data[:, col("time_s")] = t
    data[:, col("altitude_agl_m")] = np.maximum(V0 * t - 0.5 * G * t**2, 0.0)
    data[:, col("vz_up_mps")] = V0 - G * t
    data[:, col("az_up_mps2")] = -G
    data[:, col("mass_kg")] = 10.0
    data[:, col("thrust_n")] = np.where(t < 1.0, 500.0, 0.0)
    data[:, col("aero_fx_n")] = -20.0
    data[:, col("phase")] = np.where(t < 1.0, L.POWERED, L.COAST)
    if landed:
        data[-1, col("phase")] = L.LANDED
    return FlightLog(data)


def _measured(scale=1.0, shift=0.0, ground_tail=0.0, vz=True, acc=False, source="synthetic", dt=0.05):
    """The same flight as measured: altitude × scale, times + shift, ``ground_tail`` s on the ground."""
    t = np.arange(0.0, T_LAND + ground_tail, dt)
    h = scale * np.maximum(V0 * t - 0.5 * G * t**2, 0.0)
    # the sample that reaches the ground still holds the impact speed, later ones are at rest
    v = np.where(t < T_LAND + dt, V0 - G * np.minimum(t, T_LAND), 0.0) * scale
    a = np.where(t <= T_LAND, -G, 0.0) if acc else None
    return MeasuredLog(time_s=t + shift, altitude_agl_m=h, vertical_speed_mps=v if vz else None,
                       acceleration_mps2=a, source=source)


def test_identical_flights_have_no_error():
    c = compare_flight(_sim_log(), _measured())
    assert c["apogee_m"].error == pytest.approx(0.0, abs=0.05)
    assert c["apogee_time_s"].error == pytest.approx(0.0, abs=0.03)
    assert c["max_vertical_speed_mps"].error == pytest.approx(0.0, abs=1e-9)
    assert c["landing_time_s"].error == pytest.approx(0.0, abs=0.1)


def test_known_apogee_offset_gives_that_error():
    c = compare_flight(_sim_log(), _measured(scale=1.05))
    q = c["apogee_m"]
    assert q.measured == pytest.approx(1.05 * H_APO, rel=1e-4)
    assert q.simulated == pytest.approx(H_APO, rel=1e-4)
    assert q.error == pytest.approx(q.simulated - q.measured)
    assert q.relative_error == pytest.approx(1 / 1.05 - 1, abs=1e-4)
    assert c["max_vertical_speed_mps"].relative_error == pytest.approx(1 / 1.05 - 1, abs=1e-9)


def test_time_shift_and_offset():
    c = compare_flight(_sim_log(), _measured(shift=0.5))
    assert c["apogee_time_s"].error == pytest.approx(-0.5, abs=0.03)
    assert c["max_vertical_speed_time_s"].error == pytest.approx(-0.5, abs=1e-9)
    back = compare_flight(_sim_log(), _measured(shift=0.5), time_offset_s=-0.5)
    assert back["apogee_time_s"].error == pytest.approx(0.0, abs=0.03)
    assert back.time_offset_s == -0.5


def test_landing_found_before_the_end_of_a_log_that_continues_on_the_ground():
    m = _measured(ground_tail=10.0)
    t_land, vz_land = measured_landing(m)
    assert t_land == pytest.approx(T_LAND, abs=0.1)
    assert vz_land == pytest.approx(-V0, abs=1.5)  # mean of the last five samples of the descent
    c = compare_flight(_sim_log(), m)
    assert c["landing_time_s"].error == pytest.approx(0.0, abs=0.1)
    assert c["landing_vertical_speed_mps"].simulated == pytest.approx(-V0, abs=1e-6)


def test_missing_vertical_speed_gives_none():
    c = compare_flight(_sim_log(), _measured(vz=False))
    for key in ("max_vertical_speed_mps", "landing_vertical_speed_mps"):
        assert c[key].measured is None
        assert c[key].error is None and c[key].relative_error is None
    assert c["max_vertical_speed_mps"].simulated == pytest.approx(V0)
    assert "—" in comparison_table(c)


def test_simulation_stopped_at_apogee():
    c = compare_flight(_sim_log(landed=False), _measured())
    assert c["landing_time_s"].simulated is None
    assert any("before landing" in n for n in c.notes)


def test_acceleration_kind_auto():
    derived = _measured(acc=True, source="log.csv: time=t, acceleration=derive")
    column = _measured(acc=True, source="log.csv: time=t, acceleration=Accel, acceleration_unit=g")
    assert compare_flight(_sim_log(), derived).acceleration == "vertical"
    assert compare_flight(_sim_log(), column).acceleration == "axial"
    c = compare_flight(_sim_log(), derived)
    assert c["max_acceleration_mps2"].simulated == pytest.approx(-G)
    assert c["max_acceleration_mps2"].measured == pytest.approx(-G)
    with pytest.raises(GncsimInputError):
        compare_flight(_sim_log(), derived, acceleration="sideways")


def test_axial_specific_force():
    log = _sim_log()
    a = simulated_acceleration(log, "axial")
    t = log["time_s"]
    assert a[t < 1.0] == pytest.approx((500.0 - 20.0) / 10.0)
    assert a[(t > 1.0) & (t < T_LAND)] == pytest.approx(-2.0)
    assert simulated_acceleration(log, "vertical") == pytest.approx(log["az_up_mps2"])


def test_max_acceleration_over_the_measured_span_only():
    log = _sim_log()
    m = _measured(acc=True, source="x: acceleration=Accel")
    short = MeasuredLog(time_s=m.time_s, altitude_agl_m=m.altitude_agl_m, vertical_speed_mps=m.vertical_speed_mps,
                        acceleration_mps2=np.full(11, 40.0), acceleration_time_s=np.linspace(2.0, 3.0, 11),
                        source=m.source)
    c = compare_flight(log, short)
    # the burn (48 m/s²) is before the measured span; after it the axial force is −2 m/s²
    assert c["max_acceleration_mps2"].simulated == pytest.approx(-2.0)
    assert 2.0 <= c["max_acceleration_time_s"].simulated <= 3.0


def test_to_dict_is_json_and_complete():
    c = compare_flight(_sim_log(), _measured(scale=1.02))
    d = json.loads(json.dumps(c.to_dict()))
    assert list(d["quantities"]) == [k for k, _, _ in QUANTITIES]
    q = d["quantities"]["apogee_m"]
    assert set(q) == {"label", "unit", "measured", "simulated", "error", "relative_error"}
    assert q["error"] == pytest.approx(q["simulated"] - q["measured"])
    assert d["measured_source"] == "synthetic"


def test_table_lists_every_quantity():
    c = compare_flight(_sim_log(), _measured(scale=1.02))
    text = comparison_table(c, title="synthetic")
    assert text.splitlines()[0] == "synthetic"
    for _, label, _ in QUANTITIES:
        assert label in text
    assert "-1.96 %" in text  # 1/1.02 − 1


def test_key_access():
    c = compare_flight(_sim_log(), _measured())
    assert "apogee_m" in c and "nonsense" not in c
    assert c.keys() == [k for k, _, _ in QUANTITIES]
    with pytest.raises(KeyError):
        c["nonsense"]


def test_wrong_flight_type():
    with pytest.raises(TypeError):
        compare_flight({"apogee_m": 1.0}, _measured())


def test_plot_writes_png(tmp_path):
    p = plot_comparison(_sim_log(), _measured(acc=True, source="acceleration=derive"), tmp_path / "sub" / "cmp.png")
    assert p.is_file() and p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    q = plot_comparison(_sim_log(), _measured(vz=False), tmp_path, title="no speed")
    assert q == tmp_path / "comparison.png" and q.is_file()


@pytest.mark.parametrize("offset", [float("nan"), float("inf"), -float("inf"), 86400.001, -1e9, "soon", None])
def test_time_offsets_that_are_not_finite_or_beyond_a_day_are_refused(offset):
    from gncsim.analysis.compare import check_time_offset

    with pytest.raises(GncsimInputError, match="from -86400 to 86400"):
        check_time_offset(offset)


@pytest.mark.parametrize("offset", [0, -86400, 86400, 12.5, "3"])
def test_time_offsets_within_a_day_pass(offset):
    from gncsim.analysis.compare import check_time_offset

    assert check_time_offset(offset) == float(offset)
