"""Measured flight logs: reading altimeter CSVs and deriving reference values.

A team compares every simulated flight with what its altimeter recorded
(``gncsim compare``). Altimeter exports differ in column names, units and
time bases, so a *column mapping* says which column is which:

==========================  =================================================================
key                         meaning
==========================  =================================================================
``time``                    column of the time (s) of the altitude samples (required)
``altitude``                column of the altitude above the launch site (required)
``altitude_unit``           ``m`` (default) or ``ft``
``vertical_speed``          column of the vertical speed, or ``derive``: finite
                            difference of the altitude, then a Savitzky–Golay filter
``vertical_speed_unit``     ``mps`` (default) or ``fps``
``vertical_speed_time``     time column of the vertical speed if it has its own time base
``acceleration``            column of the acceleration, or ``derive``: finite
                            difference of the vertical speed, then a Savitzky–Golay filter
``acceleration_unit``       ``mps2`` (default), ``g`` (× 9.80665) or ``fps2``
``acceleration_time``       time column of the acceleration if it has its own time base
``max_rows``                keep only the first N data rows of the file
``savgol_window``           window of the Savitzky–Golay filter of derived series (51)
``savgol_order``            polynomial order of that filter (3)
``preset``                  start from a preset (``ndrt_2020``, ``bella_lui_2020``)
==========================  =================================================================

Column names are compared with their surrounding spaces stripped, on both
sides, so ``' Time (s)'`` and ``'Time (s)'`` are the same column. A mapping can
be written inline (``time=Time (s),altitude=Altitude (Ft-AGL),altitude_unit=ft``)
or in a small file of ``key=value`` lines or YAML (:func:`parse_column_mapping`).

The two presets reproduce the processing of RocketPy's acceptance tests for
the NDRT 2020 and EPFL Bella Lui 2020 flights (validation data, MIT licence):

* ``ndrt_2020`` (Raven altimeter): altitude in feet AGL at 20 Hz over its own
  time column, converted by ft / 3.28084; vertical speed derived (difference
  of successive samples, the first set to 0, then Savitzky–Golay window 51,
  order 3); acceleration is the axial
  accelerometer at 400 Hz over the first time column, in g. That reading is a
  specific force along the body axis: it reads about +1 g on the pad.
* ``bella_lui_2020`` (already filtered log): the first 573 rows (touchdown);
  altitude and vertical speed in m and m/s; acceleration derived from the
  vertical speed the same way (difference, Savitzky–Golay 51, 3).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gncsim.errors import GncsimInputError
from gncsim.textfile import looks_numeric, read_user_text

__all__ = [
    "FT_PER_M",
    "LOG_PRESETS",
    "MeasuredLog",
    "derived_references",
    "load_measured_log",
    "parse_column_mapping",
]

FT_PER_M = 3.28084
"""Feet per metre used to convert altimeter feet (the factor of the reference processing)."""
_G0 = 9.80665

LOG_PRESETS: dict[str, dict[str, str]] = {
    "ndrt_2020": {
        "time": "Time (s)",
        "altitude": "Altitude (Ft-AGL)",
        "altitude_unit": "ft",
        "vertical_speed": "derive",
        "acceleration": "Axial Accel (Gs)",
        "acceleration_unit": "g",
        "acceleration_time": "Time-Axial Accel (Gs)",
    },
    "bella_lui_2020": {
        "time": "time aprox (s)",
        "altitude": "z (m)",
        "altitude_unit": "m",
        "vertical_speed": "v (m/s)",
        "vertical_speed_unit": "mps",
        "acceleration": "derive",
        "max_rows": "573",
    },
}
"""Column mappings of the example logs (see the module docstring)."""

_KEYS = {
    "time",
    "altitude",
    "altitude_unit",
    "altitude_time",
    "vertical_speed",
    "vertical_speed_unit",
    "vertical_speed_time",
    "acceleration",
    "acceleration_unit",
    "acceleration_time",
    "max_rows",
    "savgol_window",
    "savgol_order",
    "preset",
}
_ALTITUDE_UNITS = {"m": 1.0, "ft": 1.0 / FT_PER_M}
_SPEED_UNITS = {"mps": 1.0, "m/s": 1.0, "fps": 1.0 / FT_PER_M, "ft/s": 1.0 / FT_PER_M}
_ACCEL_UNITS = {"mps2": 1.0, "m/s2": 1.0, "m/s^2": 1.0, "g": _G0, "fps2": 1.0 / FT_PER_M, "ft/s2": 1.0 / FT_PER_M}


@dataclass(frozen=True, eq=False)
class MeasuredLog:
    """A measured flight, in SI units, ready to overlay on a simulation.

    Parameters
    ----------
    time_s : ndarray
        Time of the altitude samples, s.
    altitude_agl_m : ndarray
        Altitude above the launch site, m.
    vertical_speed_mps : ndarray, optional
        Vertical speed, m/s, up positive.
    acceleration_mps2 : ndarray, optional
        Acceleration, m/s² (what the log gives: a derived vertical
        acceleration or an accelerometer's axial reading).
    vertical_speed_time_s, acceleration_time_s : ndarray, optional
        Own time bases of those series; ``None`` means ``time_s``.
    source : str
        The file and the mapping used.
    columns_found : tuple of str
        Every column header of the file (stripped).
    """

    time_s: np.ndarray
    altitude_agl_m: np.ndarray
    vertical_speed_mps: np.ndarray | None = None
    acceleration_mps2: np.ndarray | None = None
    vertical_speed_time_s: np.ndarray | None = None
    acceleration_time_s: np.ndarray | None = None
    source: str = ""
    columns_found: tuple[str, ...] = field(default_factory=tuple)

    def series(self, quantity: str) -> tuple[np.ndarray, np.ndarray] | None:
        """One measured series with its own time base.

        Parameters
        ----------
        quantity : {"altitude", "vertical_speed", "acceleration"}

        Returns
        -------
        (ndarray, ndarray) or None
            ``(time_s, values)``, or ``None`` if the log has no such series.
        """
        if quantity == "altitude":
            return self.time_s, self.altitude_agl_m
        if quantity == "vertical_speed":
            if self.vertical_speed_mps is None:
                return None
            t = self.vertical_speed_time_s if self.vertical_speed_time_s is not None else self.time_s
            return t, self.vertical_speed_mps
        if quantity == "acceleration":
            if self.acceleration_mps2 is None:
                return None
            t = self.acceleration_time_s if self.acceleration_time_s is not None else self.time_s
            return t, self.acceleration_mps2
        raise ValueError(f"unknown quantity {quantity!r}; use altitude, vertical_speed or acceleration")


def _unquote(s: str) -> str:
    s = s.strip()
    if len(s) >= 2 and s[0] == s[-1] and s[0] in "'\"":
        s = s[1:-1]
    return s


def parse_column_mapping(spec: str | Path) -> dict[str, str]:
    """Read a column mapping given inline or as a file.

    Parameters
    ----------
    spec : str or Path
        Either the path of an existing file, or an inline mapping
        ``key=value,key=value``. A file ending in ``.yaml``/``.yml`` holds a
        YAML mapping; any other file holds ``key=value`` lines (blank lines and
        ``#`` comments are skipped). Values may be quoted with ``'`` or ``"``;
        inline values cannot contain commas (use a file for those).

    Returns
    -------
    dict
        Mapping key to value (strings), for :func:`load_measured_log`.

    Raises
    ------
    GncsimInputError
        If a line or item is not ``key=value``, a key is unknown, or the YAML
        is not a mapping.

    Examples
    --------
    The mapping of a Raven altimeter log that gives altitude in feet:

    >>> parse_column_mapping("time=Time (s),altitude=Altitude (Ft-AGL),altitude_unit=ft")
    {'time': 'Time (s)', 'altitude': 'Altitude (Ft-AGL)', 'altitude_unit': 'ft'}
    """
    path = Path(spec) if not isinstance(spec, Path) else spec
    is_file = False
    try:
        is_file = path.is_file()
    except OSError:
        is_file = False
    out: dict[str, str] = {}
    if is_file:
        text = read_user_text(path, "column-mapping file", max_bytes=1 << 20)
        if path.suffix.lower() in (".yaml", ".yml"):
            from gncsim.config.loader import read_yaml_with_lines

            data, _ = read_yaml_with_lines(text, path)
            if data is None:
                data = {}
            if not isinstance(data, dict):
                raise GncsimInputError("a column mapping must be a YAML mapping of key: value", file=path)
            items = [(str(k), "" if v is None else str(v), None) for k, v in data.items()]
        else:
            items = []
            for lineno, line in enumerate(text.splitlines(), start=1):
                if not line.strip() or line.lstrip().startswith("#"):
                    continue
                if "=" not in line:
                    raise GncsimInputError("expected key=value on this line", file=path, line=lineno)
                key, value = line.split("=", 1)
                items.append((key.strip(), _unquote(value), lineno))
        where = path
    else:
        items = []
        for part in str(spec).split(","):
            if not part.strip():
                continue
            if "=" not in part:
                raise GncsimInputError(f"column mapping: expected key=value, found {part.strip()!r}", field="columns")
            key, value = part.split("=", 1)
            items.append((key.strip(), _unquote(value), None))
        where = None
    for key, value, lineno in items:
        if key not in _KEYS:
            raise GncsimInputError(
                f"unknown column-mapping key {key!r}; known keys: {', '.join(sorted(_KEYS))}",
                file=where,
                line=lineno,
                field=None if where else "columns",
            )
        out[key] = value
    return out


def _savgol(values: np.ndarray, window: int, order: int) -> np.ndarray:
    from scipy.signal import savgol_filter

    if values.size < window:
        window = values.size if values.size % 2 == 1 else values.size - 1
        if window <= order:
            return values
    return savgol_filter(values, window, order)


def _difference(t: np.ndarray, y: np.ndarray, path: Path, what: str) -> np.ndarray:
    """Derivative by finite differences on the samples' own time base.

    Sample i ≥ 1 is (y[i] − y[i−1]) / (t[i] − t[i−1]), the slope over the
    interval that ends at t[i]; sample 0 is 0 (the rocket at rest on the pad).
    This is the processing of the reference logs.
    """
    dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.argmax(dt <= 0))
        raise GncsimInputError(
            f"cannot derive {what}: the time column does not increase at data row {i + 2} "
            f"({t[i]:g} s then {t[i + 1]:g} s)",
            file=path,
        )
    return np.concatenate(([0.0], np.diff(y) / dt))


def load_measured_log(
    path: str | Path, mapping: dict | None = None, *, preset: str | None = None
) -> MeasuredLog:
    """Read a measured flight log from a CSV file.

    Parameters
    ----------
    path : str or Path
        CSV file with one header line.
    mapping : dict, optional
        Column mapping (keys in the module docstring). Its entries override
        those of the preset.
    preset : str, optional
        Name of a preset in :data:`LOG_PRESETS` (also settable as
        ``mapping["preset"]``).

    Returns
    -------
    MeasuredLog
        Series in SI units. A derived series (``derive``) lives on the time
        base of the series it is derived from: sample i ≥ 1 is the slope
        (y[i] − y[i−1]) / (t[i] − t[i−1]) and sample 0 is 0 (at rest on the
        pad), then the Savitzky–Golay filter is applied. A log that starts in
        flight should give its vertical speed as a column instead.

    Raises
    ------
    GncsimInputError
        If the mapping names a column the file lacks, or a value cannot be
        read as a number (with its line); the message lists the columns found.
    """
    path = Path(path)
    merged: dict[str, str] = {}
    mapping = {str(k): ("" if v is None else str(v)) for k, v in (mapping or {}).items()}
    preset = preset or mapping.get("preset") or None
    if preset is not None:
        if preset not in LOG_PRESETS:
            raise GncsimInputError(
                f"unknown log preset {preset!r}; known: {', '.join(sorted(LOG_PRESETS))}", field="preset"
            )
        merged.update(LOG_PRESETS[preset])
    for key, value in mapping.items():
        if key not in _KEYS:
            raise GncsimInputError(
                f"unknown column-mapping key {key!r}; known keys: {', '.join(sorted(_KEYS))}", field=f"columns.{key}"
            )
        merged[key] = value
    merged.pop("preset", None)

    text = read_user_text(path, "flight log")
    reader = csv.reader(text.splitlines())
    header = None
    rows: list[tuple[int, list[str]]] = []
    for lineno, cells in enumerate(reader, start=1):
        if header is None:
            if not cells or all(not c.strip() for c in cells):
                continue
            header = [c.strip() for c in cells]
            continue
        if not cells or all(not c.strip() for c in cells):
            continue
        rows.append((lineno, cells))
    if header is None:
        raise GncsimInputError("the flight log is empty (no header line)", file=path)
    columns_found = tuple(header)
    # the header is quoted in messages only when the file is a table of numbers (never another kind of file)
    if rows and looks_numeric(rows[0][1]):
        found = ", ".join(repr(h[:40]) for h in header[:60])
    else:
        found = "none usable (the first line is not a CSV header followed by rows of numbers)"

    for key in ("time", "altitude"):
        if not merged.get(key):
            raise GncsimInputError(
                f"the column mapping needs {key}=<column>; columns found: {found}", file=path, field=f"columns.{key}"
            )

    def unit(key: str, table: dict[str, float], default: str) -> float:
        name = merged.get(key, default).strip().lower() or default
        if name not in table:
            raise GncsimInputError(
                f"unknown unit {name!r}; use one of {', '.join(table)}", file=path, field=f"columns.{key}"
            )
        return table[name]

    def integer(key: str, default: int | None) -> int | None:
        raw = merged.get(key)
        if raw is None or raw == "":
            return default
        try:
            value = int(raw)
        except ValueError:
            raise GncsimInputError(f"must be a whole number, not {raw!r}", file=path, field=f"columns.{key}") from None
        if value <= 0:
            raise GncsimInputError(f"must be positive, not {value}", file=path, field=f"columns.{key}")
        return value

    max_rows = integer("max_rows", None)
    window = integer("savgol_window", 51)
    order = integer("savgol_order", 3)
    if window % 2 == 0 or order >= window:
        raise GncsimInputError(
            f"the Savitzky–Golay window must be odd and larger than the order (window {window}, order {order})",
            file=path,
            field="columns.savgol_window",
        )
    if max_rows is not None:
        rows = rows[:max_rows]
    if not rows:
        raise GncsimInputError("the flight log has a header but no data rows", file=path)

    def index_of(key: str) -> int:
        name = merged[key].strip()
        hits = [i for i, h in enumerate(header) if h == name]
        if not hits:
            raise GncsimInputError(
                f"column {merged[key]!r} (for {key}) is not in the log; columns found: {found}",
                file=path,
                field=f"columns.{key}",
            )
        if len(hits) > 1:
            raise GncsimInputError(
                f"column {name!r} (for {key}) appears {len(hits)} times in the header; columns found: {found}",
                file=path,
                field=f"columns.{key}",
            )
        return hits[0]

    def paired(time_key: str, value_key: str) -> tuple[np.ndarray, np.ndarray]:
        """Rows where both cells are filled (a shorter series may stop early)."""
        it, iv = index_of(time_key), index_of(value_key)
        ts, vs = [], []
        for lineno, cells in rows:
            ct = cells[it].strip() if it < len(cells) else ""
            cv = cells[iv].strip() if iv < len(cells) else ""
            if not ct and not cv:
                continue
            pair = []
            for cell, idx in ((ct, it), (cv, iv)):
                try:
                    x = float(cell)
                except ValueError:
                    what = "not a number" if cell else "the cell is empty"
                    raise GncsimInputError(f"column {header[idx]!r}: {what}", file=path, line=lineno) from None
                if not math.isfinite(x):
                    raise GncsimInputError(f"column {header[idx]!r}: not a finite number", file=path, line=lineno)
                pair.append(x)
            if ts and pair[0] <= ts[-1]:
                raise GncsimInputError(
                    f"column {header[it]!r}: the time does not increase ({ts[-1]:g} s, then {pair[0]:g} s)",
                    file=path, line=lineno)
            ts.append(pair[0])
            vs.append(pair[1])
        if len(ts) < 2:
            raise GncsimInputError(
                f"column {header[iv]!r} has fewer than two values", file=path, field=f"columns.{value_key}"
            )
        return np.asarray(ts), np.asarray(vs)

    t_alt, alt = paired("time", "altitude")
    if "altitude_time" in merged and merged["altitude_time"]:
        t_alt, alt = paired("altitude_time", "altitude")
    alt = alt * unit("altitude_unit", _ALTITUDE_UNITS, "m")

    vz = t_vz = None
    vz_spec = merged.get("vertical_speed", "").strip()
    if vz_spec.lower() == "derive":
        t_vz = t_alt
        vz = _savgol(_difference(t_alt, alt, path, "the vertical speed"), window, order)
    elif vz_spec:
        t_key = "vertical_speed_time" if merged.get("vertical_speed_time") else "time"
        t_vz, vz = paired(t_key, "vertical_speed")
        vz = vz * unit("vertical_speed_unit", _SPEED_UNITS, "mps")

    acc = t_acc = None
    acc_spec = merged.get("acceleration", "").strip()
    if acc_spec.lower() == "derive":
        if vz is None:
            raise GncsimInputError(
                "acceleration=derive needs a vertical speed (a column or derive)",
                file=path,
                field="columns.acceleration",
            )
        t_acc = t_vz
        acc = _savgol(_difference(t_vz, vz, path, "the acceleration"), window, order)
    elif acc_spec:
        t_key = "acceleration_time" if merged.get("acceleration_time") else "time"
        t_acc, acc = paired(t_key, "acceleration")
        acc = acc * unit("acceleration_unit", _ACCEL_UNITS, "mps2")

    def own(t: np.ndarray | None) -> np.ndarray | None:
        if t is None or (t.shape == t_alt.shape and np.array_equal(t, t_alt)):
            return None
        return t

    desc = ", ".join(f"{k}={v}" for k, v in merged.items())
    source = f"{path.name}" + (f" (preset {preset})" if preset else "") + f": {desc}"
    return MeasuredLog(
        time_s=t_alt,
        altitude_agl_m=alt,
        vertical_speed_mps=vz,
        acceleration_mps2=acc,
        vertical_speed_time_s=own(t_vz),
        acceleration_time_s=own(t_acc),
        source=source,
        columns_found=columns_found,
    )


def derived_references(log: MeasuredLog) -> dict[str, float | None]:
    """Reference values of a measured flight, as the acceptance tests compare them.

    Parameters
    ----------
    log : MeasuredLog
        A loaded log.

    Returns
    -------
    dict
        ``apogee_m`` (largest altitude AGL) and ``apogee_time_s`` (time of its
        first occurrence); ``max_vertical_speed_mps`` and
        ``max_vertical_speed_time_s``; ``max_acceleration_mps2`` and
        ``max_acceleration_time_s``; ``impact_vertical_speed_mps``, the mean of
        the last 5 vertical-speed samples; ``landing_time_s``, the last time of
        the altitude series. An entry is ``None`` when the log lacks the series.
    """
    i = int(np.argmax(log.altitude_agl_m))
    out: dict[str, float | None] = {
        "apogee_m": float(log.altitude_agl_m[i]),
        "apogee_time_s": float(log.time_s[i]),
        "max_vertical_speed_mps": None,
        "max_vertical_speed_time_s": None,
        "max_acceleration_mps2": None,
        "max_acceleration_time_s": None,
        "impact_vertical_speed_mps": None,
        "landing_time_s": float(log.time_s[-1]),
    }
    vz = log.series("vertical_speed")
    if vz is not None:
        t, v = vz
        k = int(np.argmax(v))
        out["max_vertical_speed_mps"] = float(v[k])
        out["max_vertical_speed_time_s"] = float(t[k])
        out["impact_vertical_speed_mps"] = float(np.mean(v[-5:]))
    acc = log.series("acceleration")
    if acc is not None:
        t, a = acc
        k = int(np.argmax(a))
        out["max_acceleration_mps2"] = float(a[k])
        out["max_acceleration_time_s"] = float(t[k])
    return out
