"""Hostile weather files (CSV soundings and ERA5 NetCDF), by class, through ``gncsim validate``."""

from __future__ import annotations

import pytest

from hostile_cases import DATA, FILE_KINDS, SECRET, bad_file, calisto_data, ndrt_data, refuse_validate

from gncsim.environment.weather import MAX_WEATHER_BYTES

FIELD = ("environment", "atmosphere", "file")


@pytest.mark.parametrize("model", ["sounding", "era5"])
@pytest.mark.parametrize("kind", FILE_KINDS)
def test_weather_path_that_is_not_a_weather_file(tmp_path, kind, model):
    bad = bad_file(kind, tmp_path, ".nc" if model == "era5" else ".csv", MAX_WEATHER_BYTES if model == "era5" else None)
    data = calisto_data()
    data["environment"]["atmosphere"] = {"model": model, "file": str(bad)}
    msg = refuse_validate(tmp_path, data, kind, bad, FIELD)
    assert "h5py" not in msg


HEADER = "altitude,pressure,temperature,wind_east,wind_north"
GOOD = ["0,101325,288,1,1", "1000,89876,281.6,2,2", "2000,79501,275.2,3,3"]
# name: (rows, row of the error (1 = first row), word of the message)
SOUNDINGS = {
    "nan pressure": ([GOOD[0], "1000,nan,281.6,2,2", GOOD[2]], 2, "finite"),
    "inf temperature": ([GOOD[0], "1000,89876,inf,2,2", GOOD[2]], 2, "finite"),
    "nan altitude": ([GOOD[0], "nan,89876,281.6,2,2", GOOD[2]], 2, "finite"),
    "negative pressure": ([GOOD[0], "1000,-89876,281.6,2,2", GOOD[2]], 2, "positive"),
    "absurd temperature": ([GOOD[0], "1000,89876,1e308,2,2", GOOD[2]], 2, "outside"),
    "absurd wind": ([GOOD[0], "1000,89876,281.6,1e308,2", GOOD[2]], 2, "outside"),
    "absurd altitude": ([GOOD[0], GOOD[1], "1e308,79501,275.2,3,3"], 3, "outside"),
    "pressure rising": ([GOOD[0], "1000,102000,281.6,2,2", GOOD[2]], 2, "rises"),
    "duplicate altitude": ([GOOD[0], "0,89876,281.6,2,2", GOOD[2]], 2, "same altitude"),
    "text in a row": ([GOOD[0], f"1000,{SECRET},281.6,2,2", GOOD[2]], 2, "not a number"),
    "no rows": ([], None, "no data rows"),
}


@pytest.mark.parametrize("name", list(SOUNDINGS))
def test_bad_sounding_content(tmp_path, name):
    rows, row, word = SOUNDINGS[name]
    path = tmp_path / "sounding.csv"
    path.write_text(HEADER + "\n" + "".join(r + "\n" for r in rows))
    data = calisto_data()
    data["environment"]["atmosphere"] = {"model": "sounding", "file": str(path)}
    msg = refuse_validate(tmp_path, data, None, path, FIELD, 1 + row if row else None)
    assert word in msg, msg


def test_a_sounding_that_is_another_file_does_not_quote_it(tmp_path):
    path = tmp_path / "notes.csv"
    path.write_text(f"{SECRET},x\nsome,text\n")
    data = calisto_data()
    data["environment"]["atmosphere"] = {"model": "sounding", "file": str(path)}
    msg = refuse_validate(tmp_path, data, None, path, FIELD)
    assert "missing column" in msg


def _era5_modified(tmp_path, change):
    import xarray as xr

    path = tmp_path / "era5.nc"
    with xr.open_dataset(DATA / "ndrt_2020_weather_data_ERA5.nc") as ds:
        change(ds.load()).to_netcdf(path)
    return path


def _prefix(n):
    def make(tmp_path):
        path = tmp_path / "truncated.nc"
        path.write_bytes((DATA / "ndrt_2020_weather_data_ERA5.nc").read_bytes()[:n])
        return path
    return make


def _raw(content: bytes):
    def make(tmp_path):
        path = tmp_path / "weather.nc"
        path.write_bytes(content)
        return path
    return make


ERA5 = {
    "text": (_raw(b"time,pressure\n0,1\n"), "not NetCDF"),
    "png": (_raw(b"\x89PNG\r\n\x1a\n" + bytes(300)), "not NetCDF"),
    "grib": (_raw(b"GRIB" + bytes(300)), "not NetCDF"),
    "truncated classic header": (_prefix(2000), "truncated"),
    "truncated classic data": (_prefix(40_000), "truncated"),
    "one byte missing": (_prefix(47_619), "truncated"),
    "header only": (_prefix(4), "truncated"),
    "fake hdf5": (_raw(b"\x89HDF\r\n\x1a\n" + bytes(600)), "cannot be read"),
    "absurd temperature": (lambda p: _era5_modified(p, lambda ds: ds.assign(t=ds.t * 1e6)), "outside"),
    "all nan": (lambda p: _era5_modified(p, lambda ds: ds.assign(t=ds.t * float("nan"))), "fewer than two"),
    "wind 1e308": (lambda p: _era5_modified(p, lambda ds: ds.assign(u=ds.u * 0 + 1e300)), "outside"),
}


@pytest.mark.parametrize("name", list(ERA5))
def test_bad_era5_file(tmp_path, name):
    make, word = ERA5[name]
    path = make(tmp_path)
    data = ndrt_data()
    data["environment"]["atmosphere"]["file"] = str(path)
    msg = refuse_validate(tmp_path, data, None, path, FIELD)
    assert word in msg and "h5py" not in msg, msg


def test_the_real_era5_files_still_read(tmp_path):
    from hostile_cases import invoke, write_rocket

    rocket, _ = write_rocket(tmp_path, ndrt_data())
    out = invoke(["validate", rocket], cwd=tmp_path)
    assert out.code == 0, out.stderr
