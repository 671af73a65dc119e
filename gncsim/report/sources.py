"""Readers for the files of gncsim output folders, with one clear error for each bad file.

Every reader raises :class:`~gncsim.errors.GncsimInputError` naming the file when it
is missing, is not what it should be (JSON, Parquet, CSV) or lacks a key the report
needs; the CLI prints that one line and exits with status 2.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import GncsimInputError
from ..provenance import PROVENANCE_FORMAT, provenance_path, sha256_text

__all__ = ["read_json", "read_table", "read_provenance", "read_trajectories", "TRAJECTORY_COLUMNS", "RocketSource",
           "rocket_source"]

#: Columns of a Monte Carlo run's ``trajectories.parquet``.
TRAJECTORY_COLUMNS = ("sample", "time_s", "x_east_m", "y_north_m", "z_asl_m", "altitude_agl_m")


def read_json(path: Path, required: tuple[str, ...] = (), kind: type = dict):
    """Parse a JSON file; check its top-level type and required keys."""
    if not path.is_file():
        raise GncsimInputError("missing", file=path)
    try:
        data = json.loads(path.read_text())
    except UnicodeDecodeError:
        raise GncsimInputError("not UTF-8 text", file=path) from None
    except json.JSONDecodeError as exc:
        raise GncsimInputError(f"not valid JSON ({exc.msg} at column {exc.colno})", file=path, line=exc.lineno) from None
    if not isinstance(data, kind):
        raise GncsimInputError(f"expected a JSON {'object' if kind is dict else kind.__name__}, "
                               f"found {type(data).__name__}", file=path)
    missing = [k for k in required if k not in data]
    if missing:
        raise GncsimInputError(f"missing key{'s' if len(missing) > 1 else ''} {', '.join(map(repr, missing))}", file=path)
    return data


def read_table(path: Path, required: tuple[str, ...] = ()):
    """A Parquet (or CSV) table as a pyarrow Table, with its required columns checked."""
    import pyarrow as pa

    if not path.is_file():
        raise GncsimInputError("missing", file=path)
    try:
        if path.suffix == ".csv":
            import pyarrow.csv as pacsv

            table = pacsv.read_csv(path)
        else:
            import pyarrow.parquet as pq

            table = pq.ParquetFile(path).read()  # not pq.read_table: that imports pyarrow.dataset and pandas
    except (pa.ArrowException, OSError) as exc:
        what = "CSV" if path.suffix == ".csv" else "Parquet"
        raise GncsimInputError(f"not a readable {what} table ({str(exc).splitlines()[0][:120]})", file=path) from None
    missing = [c for c in required if c not in table.column_names]
    if missing:
        raise GncsimInputError(f"missing column{'s' if len(missing) > 1 else ''} {', '.join(missing)}", file=path)
    return table


def read_trajectories(directory: Path) -> dict | None:
    """``{sample: {column: array}}`` from a Monte Carlo run's ``trajectories.parquet``, or None if absent."""
    import numpy as np

    path = Path(directory) / "trajectories.parquet"
    if not path.exists():
        return None
    table = read_table(path, TRAJECTORY_COLUMNS)
    cols = {c: table.column(c).to_numpy() for c in TRAJECTORY_COLUMNS}
    out = {}
    for s in np.unique(cols["sample"]):
        rows = cols["sample"] == s
        out[int(s)] = {c: cols[c][rows] for c in TRAJECTORY_COLUMNS[1:]}
    return out


def read_provenance(directory: Path, command: str) -> dict | None:
    """``provenance-<command>.json`` of an output folder, or None for a folder written before it existed."""
    path = provenance_path(directory, command)
    if not path.exists():
        return None
    prov = read_json(path, ("format", "command", "files"))
    if prov["format"] != PROVENANCE_FORMAT or prov["command"] != command:
        raise GncsimInputError(f"unknown provenance format {prov['format']!r}", file=path)
    if not isinstance(prov["files"], list) or not all(isinstance(f, dict) and "role" in f for f in prov["files"]):
        raise GncsimInputError("'files' must be a list of file records", file=path)
    return prov


@dataclass
class RocketSource:
    """The rocket file behind an output folder, as it was when the command ran.

    Attributes
    ----------
    path : Path
        Where it was.
    text : str or None
        Its text then (from the provenance), or now (for older folders), or None if unknown.
    sha256 : str or None
        The hash recorded at run time.
    notes : list of str
        What the reader should know (file changed since, rebuilt from the recorded text, ...).
    """

    path: Path
    text: str | None
    sha256: str | None
    notes: list = field(default_factory=list)

    @property
    def key(self) -> str:
        """Identity of this rocket (the hash of its text), to show each rocket once."""
        return self.sha256 or sha256_text(self.text or str(self.path))


def rocket_source(provenance: dict | None, fallback_path: str | None = None) -> RocketSource | None:
    """The rocket file named by an output folder's provenance (or by a Monte Carlo manifest)."""
    rec = None
    if provenance is not None:
        rec = next((f for f in provenance["files"] if f.get("role") == "rocket"), None)
    if rec is not None and rec.get("path"):
        src = RocketSource(Path(rec["path"]), rec.get("text"), rec.get("sha256"))
        if src.path.is_file():
            now = sha256_text(src.path.read_bytes())
            if src.sha256 and now != src.sha256:
                src.notes.append(f"{src.path} has changed since this run (SHA-256 {src.sha256[:12]}… then, "
                                 f"{now[:12]}… now); the report shows the file as it was when it ran")
        elif src.text is not None:
            src.notes.append(f"{src.path} no longer exists; the report shows the file as it was when it ran")
        return src
    if fallback_path:
        path = Path(fallback_path)
        if path.is_file():
            text = path.read_text(errors="replace")
            return RocketSource(path, text, None, [f"the folder does not record the rocket file's text; "
                                                   f"{path} is shown as it is now"])
        return RocketSource(path, None, None, [f"{path} no longer exists"])
    return None
