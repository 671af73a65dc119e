"""Tests of gncsim.environment.weather: ERA5 NetCDF files and CSV soundings.

Reference values: the profiles that RocketPy 1.13.0 builds from the same ERA5
files (bilinear in latitude/longitude at the launch hour), as listed in the
validation fact sheet of the RocketPy data (NDRT 2020 §2.1, Bella Lui §3.1).
"""

from datetime import datetime, timedelta, timezone
from pathlib import Path

import numpy as np
import pytest

from gncsim.environment.weather import load_era5, load_sounding_csv, wind_components
from gncsim.errors import GncsimInputError

xr = pytest.importorskip("xarray")

DATA = Path(__file__).resolve().parents[2] / "rockets" / "data"  # the example rockets' data (SOURCES.md there)
NDRT = DATA / "ndrt_2020_weather_data_ERA5.nc"
BELLA = DATA / "bella_lui_weather_data_ERA5.nc"
NDRT_SITE = (41.775447, -86.572467, datetime(2020, 2, 23, 16, 0))
BELLA_SITE = (47.213476, 9.003336, datetime(2020, 2, 22, 13, 0))

# altitude ASL m: (P Pa or None, T K or None, u, v) from RocketPy 1.13.0
NDRT_REF = {206.0: (99109.4, 278.03, 2.66, 5.00), 706.0: (None, None, 10.42, 5.78), 1706.0: (82375.0, 273.95, 16.20, 4.14)}
BELLA_REF = {407.0: (98043.3, 286.63, 0.69, 1.05), 907.0: (None, None, 0.85, 1.59), 1407.0: (None, None, 4.93, 3.39)}


@pytest.fixture(scope="module")
def hdf5_new_cds(tmp_path_factory):
    """A NetCDF-4/HDF5 file with the new CDS names, longitudes 0-360 and float32 data.

    Built from the launch hour of the classic NDRT file, the way the new CDS
    delivers it (valid_time, pressure_level in descending order, extra
    scalar coordinates number and expver).
    """
    path = tmp_path_factory.mktemp("era5") / "ndrt_new_cds.nc"
    with xr.open_dataset(NDRT) as ds:
        sub = ds.sel(time=[np.datetime64("2020-02-23T16:00")]).load()
    sub = sub.rename({"time": "valid_time", "level": "pressure_level"})
    sub = sub.assign_coords(
        pressure_level=sub.pressure_level.astype("float64"),
        longitude=(sub.longitude % 360.0).astype("float64"),
        number=0,
        expver="0001",
    )
    sub = sub.isel(pressure_level=slice(None, None, -1))
    for name in ("z", "t", "u", "v"):
        sub[name] = sub[name].astype("float32")
        sub[name].encoding = {}
    sub.to_netcdf(path, engine="netcdf4", format="NETCDF4")
    assert path.read_bytes()[:4] == b"\x89HDF"
    return path


def _check_against_rocketpy(profile, ref, *, p_tol_interp=10.0):
    for z, (p, t, u, v) in ref.items():
        s = profile.at(z)
        if p is not None:
            # the pressure levels themselves agree: linear interpolation as in
            # RocketPy reproduces its number; gncsim's log-linear one is within 10 Pa
            assert np.interp(z, profile.altitude, profile.pressure) == pytest.approx(p, abs=0.5)
            assert float(s.pressure) == pytest.approx(p, abs=p_tol_interp)
        if t is not None:
            assert float(s.temperature) == pytest.approx(t, abs=0.006)
        assert float(s.wind_east) == pytest.approx(u, abs=0.006)
        assert float(s.wind_north) == pytest.approx(v, abs=0.006)


def test_ndrt_classic_file_matches_rocketpy_profile():
    with xr.open_dataset(NDRT) as ds:  # the classic files hold packed int16 variables
        assert ds["t"].encoding["dtype"] == np.dtype("int16") and "scale_factor" in ds["t"].encoding
    prof = load_era5(NDRT, *NDRT_SITE)
    assert prof.altitude.size == 14
    assert np.all(np.diff(prof.altitude) > 0)
    assert "2020-02-23 16:00:00" in prof.source
    _check_against_rocketpy(prof, NDRT_REF)
    pad = prof.at(206.0)
    assert float(pad.density) == pytest.approx(1.2418, abs=2e-4)
    assert float(pad.speed_of_sound) == pytest.approx(334.26, abs=0.01)


def test_bella_lui_file_matches_rocketpy_profile():
    prof = load_era5(BELLA, *BELLA_SITE)
    _check_against_rocketpy(prof, BELLA_REF)
    pad = prof.at(407.0)
    assert float(pad.density) == pytest.approx(1.1916, abs=2e-4)
    assert float(pad.speed_of_sound) == pytest.approx(339.39, abs=0.01)


def test_hdf5_file_with_new_names_loads_the_same(hdf5_new_cds):
    new = load_era5(hdf5_new_cds, *NDRT_SITE)
    old = load_era5(NDRT, *NDRT_SITE)
    np.testing.assert_allclose(new.altitude, old.altitude, atol=1e-3)
    np.testing.assert_allclose(new.pressure, old.pressure)
    np.testing.assert_allclose(new.temperature, old.temperature, atol=1e-4)
    np.testing.assert_allclose(new.wind_east, old.wind_east, atol=1e-5)
    _check_against_rocketpy(new, NDRT_REF)


def test_site_longitude_in_either_convention():
    lat, lon, t = NDRT_SITE
    a = load_era5(NDRT, lat, lon, t)
    b = load_era5(NDRT, lat, lon + 360.0, t)
    np.testing.assert_allclose(a.wind_north, b.wind_north, rtol=1e-12)


def test_nearest_takes_the_grid_column():
    lat, lon, t = NDRT_SITE
    prof = load_era5(NDRT, lat, lon, t, horizontal="nearest")
    with xr.open_dataset(NDRT) as ds:
        col = ds.sel(time=np.datetime64("2020-02-23T16:00"), latitude=41.75, longitude=-86.5)
        order = np.argsort(col["z"].values)
        np.testing.assert_allclose(prof.temperature, col["t"].values[order])
        np.testing.assert_allclose(prof.wind_east, col["u"].values[order])
        np.testing.assert_allclose(prof.pressure, col["level"].values[order] * 100.0)
    # the nearest grid point is 0.07° away: its winds differ from the bilinear ones by < 0.4 m/s
    s = prof.at(206.0)
    assert float(s.wind_north) == pytest.approx(5.00, abs=0.4)


def test_time_zone_and_nearest_record():
    lat, lon, _ = NDRT_SITE
    eastern = timezone(timedelta(hours=-5))
    a = load_era5(NDRT, lat, lon, datetime(2020, 2, 23, 11, 0, tzinfo=eastern))
    assert "2020-02-23 16:00:00" in a.source
    late = load_era5(NDRT, lat, lon, datetime(2020, 2, 23, 18, 50))  # within 1 h after the last record
    assert "2020-02-23 18:00:00" in late.source


@pytest.mark.parametrize(
    "site, match",
    [
        ((44.0, -86.57, datetime(2020, 2, 23, 16)), "latitude 44"),
        ((41.77, -80.0, datetime(2020, 2, 23, 16)), "longitude -80"),
        ((41.77, -86.57, datetime(2020, 2, 24, 12)), "outside the file's time range"),
        ((41.77, -86.57, datetime(2020, 2, 22, 22, 30)), "outside the file's time range"),
    ],
)
def test_refuses_site_or_time_not_covered(site, match):
    with pytest.raises(GncsimInputError, match=match) as err:
        load_era5(NDRT, *site)
    assert err.value.file == str(NDRT)


def test_refuses_missing_variable(tmp_path):
    path = tmp_path / "no_wind.nc"
    with xr.open_dataset(NDRT) as ds:
        ds.drop_vars(["v"]).isel(time=[3]).to_netcdf(path)
    with pytest.raises(GncsimInputError, match=r"missing variable\(s\) v .*the file has: t, u, z") as err:
        load_era5(path, *NDRT_SITE)
    assert err.value.file == str(path)


def test_refuses_missing_or_unreadable_file(tmp_path):
    with pytest.raises(GncsimInputError, match="not found"):
        load_era5(tmp_path / "nope.nc", *NDRT_SITE)
    bad = tmp_path / "bad.nc"
    bad.write_text("not a netcdf file")
    with pytest.raises(GncsimInputError, match="is not NetCDF"):
        load_era5(bad, *NDRT_SITE)


# --------------------------------------------------------------------------- CSV soundings


def test_wind_components_meteorological_convention():
    east, north = wind_components([10.0, 10.0, 10.0], [270.0, 0.0, 45.0])
    np.testing.assert_allclose(east, [10.0, 0.0, -7.0710678], atol=1e-6)  # from the West blows east
    np.testing.assert_allclose(north, [0.0, -10.0, -7.0710678], atol=1e-6)  # from the North blows south


def test_sounding_si_components(tmp_path):
    path = tmp_path / "s.csv"
    path.write_text(
        "# a hand-made sounding\n"
        "altitude,pressure,temperature,wind_east,wind_north\n"
        "200,98900,285.0,1.0,2.0\n"
        "1200,87900,279.0,5.0,-1.0\n"
    )
    prof = load_sounding_csv(path)
    np.testing.assert_allclose(prof.altitude, [200.0, 1200.0])
    s = prof.at(700.0)
    assert float(s.wind_east) == pytest.approx(3.0)
    assert float(s.wind_north) == pytest.approx(0.5)
    assert float(s.temperature) == pytest.approx(282.0)
    assert float(prof.density[0]) == pytest.approx(98900 / (287.05287 * 285.0))


def test_sounding_hpa_celsius_speed_direction_descending(tmp_path):
    path = tmp_path / "s.csv"
    path.write_text(
        "Height (m), Pressure (hPa), Temperature (C), Wind speed (m/s), Wind direction\n"
        "1500, 850.0, 5.0, 10.0, 270\n"
        "500, 955.0, 12.0, 4.0, 180\n"
    )
    prof = load_sounding_csv(path)
    np.testing.assert_allclose(prof.altitude, [500.0, 1500.0])
    np.testing.assert_allclose(prof.pressure, [95500.0, 85000.0])
    np.testing.assert_allclose(prof.temperature, [285.15, 278.15])
    np.testing.assert_allclose(prof.wind_east, [0.0, 10.0], atol=1e-12)
    np.testing.assert_allclose(prof.wind_north, [4.0, 0.0], atol=1e-12)


def test_sounding_explicit_columns_u_v(tmp_path):
    path = tmp_path / "s.csv"
    path.write_text("HGHT,PRES,TEMP,u,v\n0,1013.25,15,0,0\n1000,898.7,8.5,3,4\n")
    prof = load_sounding_csv(path, columns={"altitude": "HGHT", "pressure_hpa": "PRES", "temperature_c": "TEMP"})
    assert prof.pressure[0] == pytest.approx(101325.0)
    assert prof.wind_north[1] == pytest.approx(4.0)


def test_sounding_missing_column_lists_columns(tmp_path):
    path = tmp_path / "s.csv"
    path.write_text("altitude,pressure,temp,u,v\n0,101325,288,0,0\n")
    with pytest.raises(GncsimInputError, match=r"temperature.*columns found: 'altitude', 'pressure', 'temp'") as err:
        load_sounding_csv(path)
    assert err.value.file == str(path) and err.value.line == 1


def test_sounding_missing_wind_and_unknown_mapping(tmp_path):
    path = tmp_path / "s.csv"
    path.write_text("altitude,pressure,temperature,wind_speed\n0,101325,288,3\n10,101200,288,3\n")
    with pytest.raises(GncsimInputError, match="wind_direction"):
        load_sounding_csv(path)
    with pytest.raises(GncsimInputError, match="unknown sounding column 'pressure_psi'"):
        load_sounding_csv(path, columns={"pressure_psi": "pressure"})


def test_sounding_bad_value_names_line(tmp_path):
    path = tmp_path / "s.csv"
    path.write_text("altitude,pressure,temperature,u,v\n0,101325,288,0,0\n\n500,95000,n/a,1,1\n")
    with pytest.raises(GncsimInputError, match="column 'temperature': not a number") as err:
        load_sounding_csv(path)
    assert err.value.line == 4
    assert "n/a" not in str(err.value)  # the file's content is never quoted
    assert f"{path}:4:" in str(err.value)


def test_sounding_duplicate_altitude_and_bad_unit(tmp_path):
    dup = tmp_path / "dup.csv"
    dup.write_text("altitude,pressure,temperature,u,v\n0,101325,288,0,0\n0,101300,288,0,0\n")
    with pytest.raises(GncsimInputError, match="same altitude 0 m"):
        load_sounding_csv(dup)
    hpa = tmp_path / "hpa.csv"
    hpa.write_text("altitude,pressure,temperature,u,v\n0,1013,288,0,0\n1000,-1,281,0,0\n")
    with pytest.raises(GncsimInputError, match="must be positive") as err:
        load_sounding_csv(hpa)
    assert err.value.line == 3
