"""Cached DATCOM tables: run once per geometry, grid and program, reuse afterwards.

:func:`cached_tables` writes the deck (refusing geometry DATCOM cannot take),
then finds the DATCOM executable (no executable, no tables: a cache file never
stands in for a missing program), and only then reuses the cache file whose key matches, or runs DATCOM, converts
the output and stores the resulting :class:`~gncsim.aero.tables.AeroTables` as
JSON in ``cache_dir`` (normally the folder of the rocket file, as
``.gncsim-datcom-<key>.json``; the repository's ``.gitignore`` lists them). The
key is a SHA-256 hash of the geometry, the grid, the deck text, the program
file's own SHA-256 and this format's version, so a changed rocket, grid or
DATCOM build gives a new key and a stale table is never reused. :func:`tables_to_dict`/:func:`tables_from_dict`
are the JSON form; :func:`load_tables` reads either such a JSON file or a
DATCOM output file (``aero: {source: datcom, tables: FILE}``).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path

import numpy as np

from gncsim.aero.datcom.convert import to_aero_tables
from gncsim.aero.datcom.deck import DatcomGrid, write_deck
from gncsim.aero.datcom.parser import parse_output
from gncsim.aero.datcom.runner import find_executable, run_datcom
from gncsim.aero.tables import AeroTables
from gncsim.errors import GncsimInputError
from gncsim.vehicle.geometry import RocketGeometry

__all__ = ["CACHE_VERSION", "cache_key", "program_digest", "cached_tables", "tables_to_dict", "tables_from_dict",
           "load_tables"]

#: Bumped whenever the conversion changes, so that old cache files are not reused.
CACHE_VERSION = 2

_ARRAYS = ("mach", "alpha", "body_cn", "body_xcp", "fin_cn", "fin_xcp", "fin_rcp", "ca_power_off", "ca_power_on")


def _geometry_dict(geometry: RocketGeometry) -> dict:
    d = dataclasses.asdict(geometry)
    d.pop("extra", None)
    return d


def cache_key(geometry: RocketGeometry, grid: DatcomGrid, deck: str = "", program: str = "") -> str:
    """SHA-256 hex digest of the geometry, the grid, the deck text, the program's digest
    (:func:`program_digest`) and :data:`CACHE_VERSION`."""
    blob = json.dumps({"v": CACHE_VERSION, "geometry": _geometry_dict(geometry), "grid": grid.as_dict(),
                       "deck": deck, "program": program}, sort_keys=True, default=float)
    return hashlib.sha256(blob.encode()).hexdigest()


def program_digest(executable: str | Path) -> str:
    """SHA-256 hex digest of the DATCOM program file (a rebuilt program gives a new cache key)."""
    h = hashlib.sha256()
    try:
        with open(executable, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
    except OSError as exc:
        raise GncsimInputError(f"cannot read the DATCOM executable: {exc.strerror}", file=executable) from None
    return h.hexdigest()


def tables_to_dict(tables: AeroTables) -> dict:
    """JSON-able form of an :class:`AeroTables`.

    Parameters
    ----------
    tables : AeroTables

    Returns
    -------
    dict
        Every grid and table as nested lists, with the source and reference values."""
    d: dict = {name: np.asarray(getattr(tables, name), dtype=float).tolist() for name in _ARRAYS}
    d["fin_cn_shape"] = list(np.shape(tables.fin_cn))
    d.update({
        "reference_area": float(tables.reference_area), "reference_length": float(tables.reference_length),
        "fin_counts": list(tables.fin_counts), "source": tables.source,
        "body_cmq": None if tables.body_cmq is None else np.asarray(tables.body_cmq, dtype=float).tolist(),
        "notes": tables.notes,
    })
    return d


def tables_from_dict(d: dict, file: str | Path | None = None) -> AeroTables:
    """Rebuild an :class:`AeroTables` from :func:`tables_to_dict` output.

    Parameters
    ----------
    d : dict
        The output of :func:`tables_to_dict`.
    file : str or Path, optional
        The file it was read from, for error messages.

    Returns
    -------
    AeroTables

    Raises
    ------
    GncsimInputError
        If the data is not a table file of this version."""
    try:
        arrays = {name: np.asarray(d[name], dtype=float) for name in _ARRAYS}
        arrays["fin_cn"] = arrays["fin_cn"].reshape(d["fin_cn_shape"])
        arrays["fin_xcp"] = arrays["fin_xcp"].reshape(d["fin_cn_shape"][:2])
        return AeroTables(
            **arrays, reference_area=float(d["reference_area"]), reference_length=float(d["reference_length"]),
            fin_counts=tuple(int(n) for n in d.get("fin_counts", ())),
            body_cmq=None if d.get("body_cmq") is None else np.asarray(d["body_cmq"], dtype=float),
            source=d.get("source", "datcom"), notes=d.get("notes", {}),
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise GncsimInputError(f"not a gncsim aero-table file: {exc}", file=file) from None


def cached_tables(
    geometry: RocketGeometry,
    grid: DatcomGrid,
    executable: str | Path | None,
    cache_dir: str | Path,
    *,
    timeout: float = 300.0,
    caseid: str = "GNCSIM ROCKET",
) -> AeroTables:
    """DATCOM tables for a rocket, from the cache or from a fresh run.

    Parameters
    ----------
    geometry : RocketGeometry
        The rocket.
    grid : DatcomGrid
        Mach, altitude and α grid, moment reference and STMACH/TSMACH.
    executable : str, Path or None
        DATCOM program (``--exe``; None: ``GNCSIM_DATCOM``, then PATH). It is
        looked up before the cache is read.
    cache_dir : str or Path
        Folder of the cache files (the rocket file's folder).
    timeout : float
        Seconds allowed for the DATCOM run.
    caseid : str
        Case title in the deck (part of the key, since it is in the deck).

    Returns
    -------
    AeroTables
        ``notes["datcom"]["cache"]`` gives the cache file and whether it was a hit.

    Raises
    ------
    GncsimInputError
        Geometry DATCOM cannot take (checked first), no executable (checked
        before the cache), or a failed DATCOM case.
    """
    deck = write_deck(geometry, grid.mach, grid.altitude, grid.alpha_deg, grid.xcg, caseid=caseid,
                      stmach=grid.stmach, tsmach=grid.tsmach)
    exe = find_executable(executable)
    key = cache_key(geometry, grid, deck, program_digest(exe))
    folder = Path(cache_dir)
    path = folder / f".gncsim-datcom-{key[:20]}.json"
    if path.is_file():
        try:
            stored = json.loads(path.read_text())
        except (OSError, ValueError):
            stored = None
        if stored and stored.get("key") == key:
            tables = tables_from_dict(stored["tables"], file=path)
            tables.notes.setdefault("datcom", {})["cache"] = {"file": str(path), "hit": True}
            return tables
    text = run_datcom(deck, exe, timeout=timeout)
    output = parse_output(text)
    tables = to_aero_tables(output, geometry, altitude=grid.altitude[0])
    folder.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps({"key": key, "grid": grid.as_dict(), "tables": tables_to_dict(tables)}))
    tmp.replace(path)
    tables.notes.setdefault("datcom", {})["cache"] = {"file": str(path), "hit": False}
    return tables


def load_tables(path: str | Path, geometry: RocketGeometry, *, altitude: float | None = None) -> AeroTables:
    """Read aero tables from a gncsim JSON table file or a DATCOM output file.

    Parameters
    ----------
    path : str or Path
        ``.json`` written by :func:`tables_to_dict` (or a cache file), or DATCOM output.
    geometry : RocketGeometry
        The rocket (needed to convert DATCOM output).
    altitude : float, optional
        Altitude of the DATCOM tables to use.

    Returns
    -------
    AeroTables
    """
    p = Path(path)
    if not p.is_file():
        raise GncsimInputError("aero table file not found", file=p, field="aero.tables")
    if p.suffix.lower() == ".json":
        try:
            d = json.loads(p.read_text())
        except ValueError as exc:
            raise GncsimInputError(f"invalid JSON: {exc}", file=p, field="aero.tables") from None
        return tables_from_dict(d.get("tables", d), file=p)
    return to_aero_tables(parse_output(p), geometry, altitude=altitude)
