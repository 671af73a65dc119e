"""Atmosphere and wind profiles read from weather files.

Two sources feed an :class:`~gncsim.environment.atmosphere.AtmosphereProfile`:

* :func:`load_era5` reads an ERA5 reanalysis file on pressure levels
  (NetCDF, either classic/64-bit-offset or NetCDF-4/HDF5, with the old or the
  new Copernicus CDS names), and takes the profile above the launch site at
  the launch hour;
* :func:`load_sounding_csv` reads a plain CSV sounding (a radiosonde ascent,
  a forecast, a hand-made profile).

Both refuse a file that cannot give a profile with a
:class:`~gncsim.errors.GncsimInputError` that names the file. Reading NetCDF
needs the optional ``weather`` extra (xarray with netCDF4, which reads both
the classic and the NetCDF-4/HDF5 formats). A file is recognised by its
first bytes before any library opens it, so a file that is not NetCDF is
refused as such. Every value of a profile must be finite and physical
(:data:`PROFILE_LIMITS`), and the pressure must not increase with altitude.
"""

from __future__ import annotations

import csv
import math
import re
from datetime import datetime, timedelta, timezone
from pathlib import Path

import numpy as np

from gncsim.environment.atmosphere import G0, AtmosphereProfile, geometric_altitude
from gncsim.errors import GncsimInputError
from gncsim.textfile import check_user_file, looks_numeric, read_user_text

__all__ = ["ERA5_TIME_TOLERANCE", "MAX_WEATHER_BYTES", "PROFILE_LIMITS", "load_era5", "load_sounding_csv",
           "wind_components"]

MAX_WEATHER_BYTES = 4 << 30
"""Largest ERA5 file opened (4 GiB; a day of a 1°×1° region on 37 levels is about 10 MiB)."""

PROFILE_LIMITS = {
    "altitude": (-1000.0, 100_000.0, "m"),
    "pressure": (1e-3, 120_000.0, "Pa"),
    "temperature": (100.0, 400.0, "K"),
    "wind_east": (-200.0, 200.0, "m/s"),
    "wind_north": (-200.0, 200.0, "m/s"),
}
"""Physical range (lowest, highest, unit) of every quantity of a weather profile."""


def _check_profile(values: dict, path: Path, lines=None, names: dict | None = None) -> None:
    """Refuse values outside :data:`PROFILE_LIMITS` and a pressure that rises with altitude."""
    for q, (lo, hi, unit) in PROFILE_LIMITS.items():
        arr = np.asarray(values[q], dtype=float)
        bad = np.nonzero(~np.isfinite(arr) | (arr < lo) | (arr > hi))[0]
        if bad.size:
            k = int(bad[0])
            col = f"column {names[q]!r}: " if names and q in names else ""
            raise GncsimInputError(f"{col}{q} {arr[k]:g} {unit} is outside {lo:g} to {hi:g} {unit} (check its unit)",
                                   file=path, line=int(lines[k]) if lines is not None else None)
    alt = np.asarray(values["altitude"], dtype=float)
    order = np.argsort(alt, kind="stable")
    rise = np.nonzero(np.diff(np.asarray(values["pressure"], dtype=float)[order]) > 0)[0]
    if rise.size:
        k = int(order[rise[0] + 1])
        raise GncsimInputError(f"pressure rises with altitude at {alt[k]:g} m (it must fall as the altitude rises)",
                               file=path, line=int(lines[k]) if lines is not None else None)

ERA5_TIME_TOLERANCE = timedelta(hours=1)
"""How far outside a file's time range a launch time may be (ERA5's native step)."""

_ERA5_VARIABLES = {"z": "geopotential (m²/s²)", "t": "temperature (K)", "u": "eastward wind (m/s)", "v": "northward wind (m/s)"}
_TIME_NAMES = ("valid_time", "time")
_LEVEL_NAMES = ("pressure_level", "level", "isobaricInhPa", "plev")
_LAT_NAMES = ("latitude", "lat")
_LON_NAMES = ("longitude", "lon")


def wind_components(speed, direction_deg):
    """East and North wind components from a meteorological speed and direction.

    Parameters
    ----------
    speed : float or array_like
        Wind speed, m/s.
    direction_deg : float or array_like
        Direction the wind blows **from**, degrees clockwise from true North
        (meteorological convention: 90° is a wind from the East).

    Returns
    -------
    (ndarray, ndarray)
        ``(wind_east, wind_north)`` = (−s sin θ, −s cos θ), the components the
        air moves *towards*.

    Examples
    --------
    A 10 m/s wind from the East blows toward the West:

    >>> east, north = wind_components(10.0, 90.0)
    >>> float(east), abs(float(north)) < 1e-12
    (-10.0, True)
    """
    s = np.asarray(speed, dtype=float)
    th = np.radians(np.asarray(direction_deg, dtype=float))
    return -s * np.sin(th), -s * np.cos(th)


# --------------------------------------------------------------------------- ERA5


def _open_dataset(path: Path):
    try:
        import xarray as xr
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise GncsimInputError(
            "reading ERA5 NetCDF files needs xarray with netCDF4 "
            "(pip install 'gncsim[weather]')",
            file=path,
        ) from exc
    check_user_file(path, "weather file", MAX_WEATHER_BYTES)
    kind = _netcdf_kind(path)
    if kind is None:
        raise GncsimInputError("weather file is not NetCDF (neither classic NetCDF nor NetCDF-4/HDF5)", file=path)
    if kind == "classic":
        _check_classic_complete(path)
    engines = ("netcdf4", "scipy") if kind == "classic" else ("netcdf4",)
    problem = ""
    for engine in engines:
        try:
            return xr.open_dataset(path, engine=engine)
        except Exception as exc:  # noqa: BLE001 - try the next engine
            problem = problem or type(exc).__name__
    raise GncsimInputError(f"weather file looks like {kind} NetCDF but cannot be read ({problem}); "
                           f"is it complete? (reading NetCDF needs: pip install 'gncsim[weather]')", file=path)


def _check_classic_complete(path: Path) -> None:
    """Refuse a classic NetCDF file whose data stop before its header says they end.

    The netCDF library reads the missing part of a truncated classic file as fill values without an
    error, which would give a wrong profile; the header states where every variable lies, so a
    memory map of the file (nothing is read) shows whether the file holds all of it.
    """
    import gc
    import warnings

    from scipy.io import netcdf_file

    failure = None
    with warnings.catch_warnings():  # scipy warns when a map is closed while views of it live; they die here
        warnings.simplefilter("ignore", RuntimeWarning)
        try:
            f = netcdf_file(path, "r", mmap=True)
            f.variables.clear()
            f.close()
            del f
        except Exception as exc:  # noqa: BLE001 - any failure means the file is not complete
            failure = type(exc).__name__
        gc.collect()
    if failure is not None:
        raise GncsimInputError(f"weather file is damaged or truncated: its classic NetCDF header does not match "
                               f"its size ({failure})", file=path)


def _netcdf_kind(path: Path) -> str | None:
    """``"classic"``, ``"NetCDF-4/HDF5"`` or ``None``, from the signature at the start of the file."""
    with path.open("rb") as f:
        head = f.read(4)
        if head[:3] == b"CDF" and head[3:4] in (b"\x01", b"\x02", b"\x05"):
            return "classic"
        for offset in (0, 512, 1024, 2048, 4096):  # HDF5 superblock: 0 or a power of two >= 512
            f.seek(offset)
            if f.read(8) == b"\x89HDF\r\n\x1a\n":
                return "NetCDF-4/HDF5"
    return None


def _find_name(ds, candidates, what: str, path: Path) -> str:
    for name in candidates:
        if name in ds.variables:
            return name
    raise GncsimInputError(
        f"no {what} coordinate (looked for {', '.join(candidates)}); "
        f"the file has: {', '.join(sorted(map(str, ds.variables)))}",
        file=path,
    )


def _to_utc_naive(time: datetime) -> datetime:
    if time.tzinfo is not None:
        time = time.astimezone(timezone.utc).replace(tzinfo=None)
    return time


def _bracket(grid: np.ndarray, x: float):
    """Indices and weight of x between two points of an ascending grid, clamped at its ends."""
    if grid.size == 1:
        return 0, 0, 0.0
    x = min(max(x, grid[0]), grid[-1])
    i = int(np.clip(np.searchsorted(grid, x, side="right") - 1, 0, grid.size - 2))
    w = (x - grid[i]) / (grid[i + 1] - grid[i])
    return i, i + 1, float(w)


def load_era5(
    path: str | Path,
    latitude: float,
    longitude: float,
    time: datetime,
    *,
    horizontal: str = "bilinear",
) -> AtmosphereProfile:
    """Atmosphere profile above a launch site from an ERA5 pressure-level file.

    Parameters
    ----------
    path : str or Path
        NetCDF file with the ERA5 variables ``z`` (geopotential, m²/s²),
        ``t`` (K), ``u`` and ``v`` (m/s) on pressure levels. The old CDS names
        (``time``, ``level``) and the new ones (``valid_time``,
        ``pressure_level``) are both read, from classic NetCDF or NetCDF-4/HDF5.
        Packed variables (``scale_factor``/``add_offset``) are unpacked.
    latitude, longitude : float
        Launch site, degrees (longitude East, either −180…180 or 0…360; the
        file's convention does not matter).
    time : datetime
        Launch time; a naive datetime is taken as UTC.
    horizontal : {"bilinear", "nearest"}, optional
        ``"bilinear"`` (default) interpolates every level between the four grid
        points around the site, linearly in latitude and longitude degrees;
        ``"nearest"`` takes the nearest grid point.

    Returns
    -------
    AtmosphereProfile
        One row per pressure level, ascending in geometric altitude above sea
        level: z/g₀ is the geopotential altitude, converted to geometric with
        Earth radius 6356.766 km. The record nearest to ``time`` is used.
        ``source`` names the file, the record and the site.

    Raises
    ------
    GncsimInputError
        If the file cannot be read, lacks a variable or coordinate, if the site
        lies outside the grid by more than half a grid step (inside that margin
        the edge values are used), if the launch time is outside the file's
        time range by more than :data:`ERA5_TIME_TOLERANCE`, or if the profile
        is not usable (fewer than two levels, non-monotonic heights).
    """
    if horizontal not in ("bilinear", "nearest"):
        raise ValueError(f"horizontal must be 'bilinear' or 'nearest', not {horizontal!r}")
    path = Path(path)
    ds = _open_dataset(path)
    try:
        return _era5_profile(ds, path, float(latitude), float(longitude), time, horizontal)
    finally:
        ds.close()


def _era5_profile(ds, path: Path, lat: float, lon: float, time: datetime, horizontal: str) -> AtmosphereProfile:
    missing = [f"{name} ({what})" for name, what in _ERA5_VARIABLES.items() if name not in ds.data_vars]
    if missing:
        raise GncsimInputError(
            f"not an ERA5 pressure-level file: missing variable(s) {', '.join(missing)}; "
            f"the file has: {', '.join(sorted(map(str, ds.data_vars))) or 'no data variables'}",
            file=path,
        )
    tname = _find_name(ds, _TIME_NAMES, "time", path)
    lname = _find_name(ds, _LEVEL_NAMES, "pressure-level", path)
    latname = _find_name(ds, _LAT_NAMES, "latitude", path)
    lonname = _find_name(ds, _LON_NAMES, "longitude", path)

    # ---- time: nearest record, refused outside the range (plus tolerance)
    times = np.atleast_1d(ds[tname].values).astype("datetime64[s]")
    t_launch = np.datetime64(_to_utc_naive(time).replace(microsecond=0), "s")
    tol = np.timedelta64(int(ERA5_TIME_TOLERANCE.total_seconds()), "s")
    if t_launch < times.min() - tol or t_launch > times.max() + tol:
        raise GncsimInputError(
            f"launch time {t_launch} UTC is outside the file's time range "
            f"{times.min()} .. {times.max()} UTC (tolerance {ERA5_TIME_TOLERANCE})",
            file=path,
        )
    it = int(np.argmin(np.abs(times - t_launch)))

    # ---- horizontal grid, ascending, longitudes in the file's convention
    lats = np.asarray(ds[latname].values, dtype=float).reshape(-1)
    lons = np.asarray(ds[lonname].values, dtype=float).reshape(-1)
    lat_order = np.argsort(lats)
    lon_order = np.argsort(lons)
    lats_s, lons_s = lats[lat_order], lons[lon_order]
    lon_candidates = [((lon + 180.0) % 360.0) - 180.0, lon % 360.0]

    def margin(grid):
        return 0.5 * (float(np.min(np.diff(grid))) if grid.size > 1 else 0.25)

    lat_margin, lon_margin = margin(lats_s), margin(lons_s)
    if not (lats_s[0] - lat_margin - 1e-9 <= lat <= lats_s[-1] + lat_margin + 1e-9):
        raise GncsimInputError(
            f"the grid does not cover the launch site: latitude {lat:g}° is outside "
            f"{lats_s[0]:g}° .. {lats_s[-1]:g}°",
            file=path,
        )
    lon_site = None
    for cand in lon_candidates:
        if lons_s[0] - lon_margin - 1e-9 <= cand <= lons_s[-1] + lon_margin + 1e-9:
            lon_site = cand
            break
    if lon_site is None:
        raise GncsimInputError(
            f"the grid does not cover the launch site: longitude {lon:g}° is outside "
            f"{lons_s[0]:g}° .. {lons_s[-1]:g}°",
            file=path,
        )

    if horizontal == "nearest":
        i0 = i1 = int(np.argmin(np.abs(lats_s - lat)))
        j0 = j1 = int(np.argmin(np.abs(lons_s - lon_site)))
        wi = wj = 0.0
    else:
        i0, i1, wi = _bracket(lats_s, lat)
        j0, j1, wj = _bracket(lons_s, lon_site)

    # ---- the four columns, then the weighted sum, level by level
    def column(name):
        da = ds[name]
        dims = set(da.dims)
        needed = {lname, latname, lonname}
        if not needed <= dims:
            raise GncsimInputError(
                f"variable {name} has dimensions {tuple(da.dims)}; expected {tname}, {lname}, {latname}, {lonname}",
                file=path,
            )
        sel = {}
        if tname in dims:
            sel[tname] = it
        extra = [d for d in da.dims if d not in needed and d != tname]
        for d in extra:  # e.g. an ensemble 'number' or 'expver' dimension of length 1
            if da.sizes[d] != 1:
                raise GncsimInputError(
                    f"variable {name} has an extra dimension {d!r} of size {da.sizes[d]}; only size 1 is supported",
                    file=path,
                )
            sel[d] = 0
        da = da.isel(sel).transpose(lname, latname, lonname)
        out = 0.0
        for ii, wa in ((i0, 1.0 - wi), (i1, wi)):
            for jj, wb in ((j0, 1.0 - wj), (j1, wj)):
                w = wa * wb
                if w == 0.0:
                    continue
                vals = np.asarray(
                    da.isel({latname: int(lat_order[ii]), lonname: int(lon_order[jj])}).values, dtype=float
                )
                out = out + w * vals
        return np.asarray(out, dtype=float)

    z = column("z")
    t = column("t")
    u = column("u")
    v = column("v")
    levels = np.asarray(ds[lname].values, dtype=float).reshape(-1)
    units = str(ds[lname].attrs.get("units", "hPa")).strip().lower()
    pressure = levels if units in ("pa", "pascal", "pascals") else levels * 100.0

    good = np.isfinite(z) & np.isfinite(t) & np.isfinite(u) & np.isfinite(v)
    if good.sum() < 2:
        raise GncsimInputError(
            f"fewer than two pressure levels with values at the site (time {times[it]})", file=path
        )
    alt = geometric_altitude(z[good] / G0)
    _check_profile({"altitude": alt, "pressure": pressure[good], "temperature": t[good], "wind_east": u[good],
                    "wind_north": v[good]}, path)
    order = np.argsort(alt)
    when = str(times[it]).replace("T", " ")
    source = (
        f"ERA5 {path.name}: {when} UTC, {horizontal} at {lat:.6g}°, {lon:.6g}°, "
        f"{int(good.sum())} levels {pressure[good].min() / 100:g}-{pressure[good].max() / 100:g} hPa"
    )
    try:
        return AtmosphereProfile(
            alt[order], pressure[good][order], t[good][order], u[good][order], v[good][order], source=source
        )
    except GncsimInputError as exc:
        raise GncsimInputError(f"the profile at the site is not usable: {exc.message}", file=path, field=exc.field) from exc


# --------------------------------------------------------------------------- CSV sounding

# canonical column -> (quantity, factor, offset): value_SI = raw * factor + offset
_SOUNDING_COLUMNS = {
    "altitude": ("altitude", 1.0, 0.0),
    "altitude_m": ("altitude", 1.0, 0.0),
    "height": ("altitude", 1.0, 0.0),
    "height_m": ("altitude", 1.0, 0.0),
    "z": ("altitude", 1.0, 0.0),
    "altitude_ft": ("altitude", 0.3048, 0.0),
    "pressure": ("pressure", 1.0, 0.0),
    "pressure_pa": ("pressure", 1.0, 0.0),
    "pressure_hpa": ("pressure", 100.0, 0.0),
    "pressure_mbar": ("pressure", 100.0, 0.0),
    "pressure_mb": ("pressure", 100.0, 0.0),
    "temperature": ("temperature", 1.0, 0.0),
    "temperature_k": ("temperature", 1.0, 0.0),
    "temperature_c": ("temperature", 1.0, 273.15),
    "wind_east": ("wind_east", 1.0, 0.0),
    "u": ("wind_east", 1.0, 0.0),
    "wind_north": ("wind_north", 1.0, 0.0),
    "v": ("wind_north", 1.0, 0.0),
    "wind_speed": ("wind_speed", 1.0, 0.0),
    "wind_speed_mps": ("wind_speed", 1.0, 0.0),
    "wind_speed_kt": ("wind_speed", 1852.0 / 3600.0, 0.0),
    "wind_speed_knots": ("wind_speed", 1852.0 / 3600.0, 0.0),
    "wind_direction": ("wind_direction", 1.0, 0.0),
    "wind_direction_deg": ("wind_direction", 1.0, 0.0),
}


def _normalise_header(name: str) -> str:
    """``' Pressure (hPa)'`` → ``'pressure_hpa'``; ``'m/s'`` → ``'mps'``."""
    s = name.strip().lower().replace("m/s", "mps").replace("°c", "c").replace("°", "")
    s = re.sub(r"[()\[\]]", " ", s)
    s = re.sub(r"[^0-9a-z]+", "_", s).strip("_")
    return s


def load_sounding_csv(path: str | Path, *, columns: dict[str, str] | None = None) -> AtmosphereProfile:
    """Atmosphere profile from a plain CSV sounding.

    The first non-blank line that is not a ``#`` comment is the header. Header
    names are matched without case, spaces or brackets, so ``Pressure (hPa)``
    is ``pressure_hpa``. Recognised columns:

    ========================================  ==========================================
    quantity                                  column names (unit)
    ========================================  ==========================================
    altitude, geometric, above sea level      ``altitude``, ``altitude_m``, ``height``,
                                              ``height_m``, ``z`` (m); ``altitude_ft`` (ft)
    pressure                                  ``pressure``, ``pressure_pa`` (Pa);
                                              ``pressure_hpa``, ``pressure_mbar`` (hPa)
    temperature                               ``temperature``, ``temperature_k`` (K);
                                              ``temperature_c`` (°C)
    wind as components (towards)              ``wind_east`` and ``wind_north``, or ``u``
                                              and ``v`` (m/s)
    or wind as speed and direction            ``wind_speed`` (m/s) or ``wind_speed_kt``
                                              (knots), and ``wind_direction``
    ========================================  ==========================================

    ``wind_direction`` is meteorological: the direction the wind blows
    **from**, degrees clockwise from true North, converted by
    :func:`wind_components`. Rows may be ascending or descending in altitude.

    Parameters
    ----------
    path : str or Path
        The CSV file.
    columns : dict, optional
        Header names of the file for recognised column names, e.g.
        ``{"altitude": "HGHT", "pressure_hpa": "PRES", "temperature_c": "TEMP"}``;
        these take precedence over the automatic matching.

    Returns
    -------
    AtmosphereProfile
        The rows sorted by ascending altitude; ``source`` names the file.

    Raises
    ------
    GncsimInputError
        If a needed column is missing (the message lists the columns found),
        a value cannot be parsed (with its line and column), two rows have the
        same altitude, or the values are not physical.
    """
    path = Path(path)
    text = read_user_text(path, "sounding file")

    rows = []  # (line number, cells)
    header = None
    header_line = 0
    for lineno, cells in enumerate(csv.reader(text.splitlines()), start=1):
        if not cells or all(not c.strip() for c in cells) or cells[0].lstrip().startswith("#"):
            continue
        if header is None:
            header, header_line = [c.strip() for c in cells], lineno
        else:
            rows.append((lineno, cells))
    if header is None:
        raise GncsimInputError("the sounding is empty (no header line)", file=path)
    # the header is quoted in messages only when the file is a table of numbers (never another kind of file)
    if rows and looks_numeric(rows[0][1]):
        found = ", ".join(repr(h[:40]) for h in header[:40])
    else:
        found = f"none usable (line {header_line} is not a CSV header followed by rows of numbers)"

    # map quantity -> (column index, factor, offset, name used)
    chosen: dict[str, tuple[int, float, float, str]] = {}
    stripped = [h.strip() for h in header]
    for canonical, file_name in (columns or {}).items():
        key = _normalise_header(canonical)
        if key not in _SOUNDING_COLUMNS:
            raise GncsimInputError(
                f"unknown sounding column {canonical!r}; known: {', '.join(sorted(_SOUNDING_COLUMNS))}",
                file=path,
                field=f"columns.{canonical}",
            )
        if file_name.strip() not in stripped:
            raise GncsimInputError(
                f"column {file_name!r} (for {canonical}) is not in the file; columns found: {found}",
                file=path,
                line=header_line,
            )
        quantity, factor, offset = _SOUNDING_COLUMNS[key]
        chosen[quantity] = (stripped.index(file_name.strip()), factor, offset, file_name.strip())
    for idx, h in enumerate(header):
        key = _normalise_header(h)
        if key in _SOUNDING_COLUMNS:
            quantity, factor, offset = _SOUNDING_COLUMNS[key]
            chosen.setdefault(quantity, (idx, factor, offset, h))

    need = ["altitude", "pressure", "temperature"]
    if "wind_east" in chosen or "wind_north" in chosen:
        need += ["wind_east", "wind_north"]
    elif "wind_speed" in chosen or "wind_direction" in chosen:
        need += ["wind_speed", "wind_direction"]
    else:
        need += ["wind_east", "wind_north"]
    missing = [q for q in need if q not in chosen]
    if missing:
        raise GncsimInputError(
            f"missing column(s) for {', '.join(missing)} (wind as wind_east/wind_north, u/v, "
            f"or wind_speed/wind_direction); columns found: {found}",
            file=path,
            line=header_line,
        )
    if not rows:
        raise GncsimInputError("the sounding has a header but no data rows", file=path)

    data = {q: np.empty(len(rows)) for q in need}
    lines = np.empty(len(rows), dtype=int)
    for k, (lineno, cells) in enumerate(rows):
        lines[k] = lineno
        for q in need:
            idx, factor, offset, name = chosen[q]
            cell = cells[idx].strip() if idx < len(cells) else ""
            try:
                value = float(cell)
            except ValueError:
                raise GncsimInputError(
                    f"column {name!r}: not a number" if cell else f"column {name!r} is empty",
                    file=path,
                    line=lineno,
                ) from None
            if not math.isfinite(value):
                raise GncsimInputError(f"column {name!r}: not a finite number", file=path, line=lineno)
            data[q][k] = value * factor + offset

    if "wind_speed" in data:
        east, north = wind_components(data["wind_speed"], data["wind_direction"])
    else:
        east, north = data["wind_east"], data["wind_north"]
    alt = data["altitude"]
    order = np.argsort(alt, kind="stable")
    dup = np.nonzero(np.diff(alt[order]) == 0)[0]
    if dup.size:
        a, b = sorted((lines[order][dup[0]], lines[order][dup[0] + 1]))
        raise GncsimInputError(f"two rows have the same altitude {alt[order][dup[0]]:g} m (lines {a} and {b})", file=path, line=b)
    for q in ("pressure", "temperature"):
        bad = np.nonzero(data[q] <= 0)[0]
        if bad.size:
            raise GncsimInputError(
                f"column {chosen[q][3]!r}: {q} must be positive (check its unit)", file=path, line=int(lines[bad[0]])
            )
    names = {q: chosen[q][3] for q in ("altitude", "pressure", "temperature") if q in chosen}
    for q in ("wind_east", "wind_north"):
        if q in chosen:
            names[q] = chosen[q][3]
    _check_profile({"altitude": alt, "pressure": data["pressure"], "temperature": data["temperature"],
                    "wind_east": east, "wind_north": north}, path, lines, names)
    try:
        return AtmosphereProfile(
            alt[order], data["pressure"][order], data["temperature"][order], east[order], north[order],
            source=f"sounding {path.name}",
        )
    except GncsimInputError as exc:
        raise GncsimInputError(exc.message, file=path, field=exc.field) from exc
