"""Tests of gncsim.analysis.measured_log on the real NDRT 2020 and Bella Lui 2020 logs.

The reference numbers are those of RocketPy's acceptance-test processing of
the same logs, as listed in the fact sheet of the RocketPy data (§2.6–2.7 and
§3.6–3.7).
"""

from pathlib import Path

import numpy as np
import pytest

from gncsim.analysis.measured_log import (
    LOG_PRESETS,
    MeasuredLog,
    derived_references,
    load_measured_log,
    parse_column_mapping,
)
from gncsim.errors import GncsimInputError

LOGS = Path(__file__).resolve().parents[2] / "rockets" / "data"  # the example rockets' data (SOURCES.md there)
NDRT = LOGS / "ndrt_2020_flight_data.csv"
BELLA = LOGS / "bella_lui_flight_data_filtered.csv"


@pytest.fixture(scope="module")
def ndrt():
    return load_measured_log(NDRT, preset="ndrt_2020")


@pytest.fixture(scope="module")
def bella():
    return load_measured_log(BELLA, preset="bella_lui_2020")


def test_ndrt_preset_references(ndrt):
    assert ndrt.time_s.size == 1819
    assert ndrt.columns_found == (
        "Time-Axial Accel (Gs)", "Axial Accel (Gs)", "bILBA", "Time (s)", "Altitude (Ft-AGL)", "bILBA",
    )
    ref = derived_references(ndrt)
    assert ref["apogee_m"] == pytest.approx(4331.88 / 3.28084, rel=1e-9)
    assert ref["apogee_m"] == pytest.approx(1320.357, abs=5e-4)
    assert ref["apogee_time_s"] == pytest.approx(17.095, abs=1e-9)
    assert ref["max_vertical_speed_mps"] == pytest.approx(164.221, abs=5e-4)
    assert ref["max_vertical_speed_time_s"] == pytest.approx(3.595, abs=1e-9)
    assert ref["landing_time_s"] == pytest.approx(90.945)


def test_ndrt_two_time_bases(ndrt):
    t_acc, acc = ndrt.series("acceleration")
    assert ndrt.acceleration_time_s is not None and t_acc is ndrt.acceleration_time_s
    assert t_acc[0] == 0.0 and t_acc[-1] == pytest.approx(4.54625)
    assert np.median(np.diff(t_acc)) == pytest.approx(0.0025)  # 400 Hz
    assert np.median(np.diff(ndrt.time_s)) == pytest.approx(0.05)  # 20 Hz
    # axial accelerometer, 10.8 g at 0.424 s
    k = int(np.argmax(acc))
    assert acc[k] == pytest.approx(10.8 * 9.80665)
    assert t_acc[k] == pytest.approx(0.42375)
    assert ndrt.vertical_speed_time_s is None  # derived on the altitude's time base
    assert ndrt.vertical_speed_mps.size == ndrt.time_s.size


def test_bella_lui_preset_references(bella):
    assert bella.time_s.size == 573
    assert bella.time_s[-1] == pytest.approx(34.59)
    ref = derived_references(bella)
    assert ref["apogee_m"] == pytest.approx(458.971, abs=1e-9)
    assert ref["apogee_time_s"] == pytest.approx(10.53, abs=1e-9)
    assert ref["max_vertical_speed_mps"] == pytest.approx(90.0, abs=1e-9)
    assert ref["max_vertical_speed_time_s"] == pytest.approx(2.01)
    assert ref["max_acceleration_mps2"] == pytest.approx(59.534, abs=5e-4)
    assert ref["max_acceleration_time_s"] == pytest.approx(0.84)
    assert ref["impact_vertical_speed_mps"] == pytest.approx(-25.203, abs=5e-4)


def test_mapping_by_hand_equals_preset(ndrt):
    mapping = {
        "time": " Time (s)",
        "altitude": " Altitude (Ft-AGL)",
        "altitude_unit": "ft",
        "vertical_speed": "derive",
        "acceleration": " Axial Accel (Gs)",
        "acceleration_unit": "g",
        "acceleration_time": "Time-Axial Accel (Gs)",
    }
    log = load_measured_log(NDRT, mapping)
    np.testing.assert_array_equal(log.altitude_agl_m, ndrt.altitude_agl_m)
    np.testing.assert_array_equal(log.vertical_speed_mps, ndrt.vertical_speed_mps)
    # mapping entries override the preset's
    metres = load_measured_log(NDRT, {"altitude_unit": "m"}, preset="ndrt_2020")
    assert derived_references(metres)["apogee_m"] == pytest.approx(4331.88)


def test_altitude_only_log(tmp_path):
    path = tmp_path / "alt.csv"
    path.write_text("t,h\n0,0\n1,10\n2,15\n")
    log = load_measured_log(path, {"time": "t", "altitude": "h"})
    assert isinstance(log, MeasuredLog)
    assert log.vertical_speed_mps is None and log.series("acceleration") is None
    ref = derived_references(log)
    assert ref["apogee_m"] == 15.0 and ref["max_vertical_speed_mps"] is None


def test_parse_column_mapping_inline_and_files(tmp_path):
    inline = parse_column_mapping("time=' Time (s)', altitude=Altitude (Ft-AGL),altitude_unit=ft")
    assert inline == {"time": " Time (s)", "altitude": "Altitude (Ft-AGL)", "altitude_unit": "ft"}
    kv = tmp_path / "cols.txt"
    kv.write_text("# NDRT Raven\npreset=ndrt_2020\nmax_rows = 100\n")
    assert parse_column_mapping(kv) == {"preset": "ndrt_2020", "max_rows": "100"}
    log = load_measured_log(NDRT, parse_column_mapping(kv))
    assert log.time_s.size == 100
    yml = tmp_path / "cols.yaml"
    yml.write_text("time: time aprox (s)\naltitude: z (m)\nvertical_speed: v (m/s)\nmax_rows: 573\n")
    log = load_measured_log(BELLA, parse_column_mapping(yml))
    assert derived_references(log)["impact_vertical_speed_mps"] == pytest.approx(-25.203, abs=5e-4)
    bad = tmp_path / "bad.txt"
    bad.write_text("time=t\naltitude\n")
    with pytest.raises(GncsimInputError, match="expected key=value") as err:
        parse_column_mapping(bad)
    assert err.value.line == 2
    with pytest.raises(GncsimInputError, match="unknown column-mapping key 'altitdue'"):
        parse_column_mapping("time=t,altitdue=h")


def test_missing_column_lists_columns_found():
    with pytest.raises(GncsimInputError) as err:
        load_measured_log(BELLA, {"time": "time (s)", "altitude": "z (m)"})
    msg = str(err.value)
    assert "'time (s)' (for time) is not in the log" in msg
    assert "columns found: 'useless', 'time(not s)', 'time aprox (s)', 'z (m)', 'v (m/s)'" in msg
    assert err.value.file == str(BELLA)
    with pytest.raises(GncsimInputError, match="needs altitude=<column>; columns found"):
        load_measured_log(BELLA, {"time": "time aprox (s)"})


def test_unparsable_and_ambiguous_columns(tmp_path):
    with pytest.raises(GncsimInputError, match="column 'bILBA'.*appears 2 times"):
        load_measured_log(NDRT, {"time": "Time (s)", "altitude": "bILBA"})
    path = tmp_path / "log.csv"
    path.write_text("t,h,v\n0,0,0\n0.1,1,x\n")
    with pytest.raises(GncsimInputError, match=r"column 'v': not a number") as err:
        load_measured_log(path, {"time": "t", "altitude": "h", "vertical_speed": "v"})
    assert err.value.line == 3
    assert "'x'" not in str(err.value)  # the file's content is never quoted


def test_bad_options(tmp_path):
    with pytest.raises(GncsimInputError, match="unknown log preset 'ndrt'"):
        load_measured_log(NDRT, preset="ndrt")
    with pytest.raises(GncsimInputError, match="unknown unit 'yd'"):
        load_measured_log(NDRT, {"altitude_unit": "yd"}, preset="ndrt_2020")
    with pytest.raises(GncsimInputError, match="window must be odd"):
        load_measured_log(NDRT, {"savgol_window": "50"}, preset="ndrt_2020")
    with pytest.raises(GncsimInputError, match="not found"):
        load_measured_log(tmp_path / "none.csv", preset="ndrt_2020")
    path = tmp_path / "back.csv"
    path.write_text("t,h\n0,0\n1,10\n1,12\n")
    with pytest.raises(GncsimInputError, match="does not increase"):
        load_measured_log(path, {"time": "t", "altitude": "h", "vertical_speed": "derive"})
    assert set(LOG_PRESETS) == {"ndrt_2020", "bella_lui_2020"}
