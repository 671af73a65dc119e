"""The flight software's log: one table per block, at the block's own rate, every message field a column.

From :attr:`gncsim.gnc.software.FlightSoftware.records` (contract C2), :func:`software_tables` makes a
table per block: a row per sample of the block, the column ``t`` and one column per number of every
message it output, named ``<port>.<field>`` for a scalar, ``<port>.<field>_x|_y|_z`` for a 3-vector and
``<port>.<field>_<k>`` for any other array (flattened), for one flight of the batch. Booleans are 0/1.

A :class:`~gncsim.gnc.messages.NavEstimate`'s covariance is written as its diagonal's square roots
(``<port>.sigma_<state>_x|_y|_z``, the error state of :data:`gncsim.gnc.sensors.base.ERROR_STATE`) and
the estimate is compared with the truth recorded at the same instant (``records["plant"]``):
``<port>.error_position_x|_y|_z`` (ENU, m), ``error_velocity_*`` (ENU, m/s), ``error_attitude_*``
(body, rad; NaN under the parachute, where the plant has no attitude), truth − estimate.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..gnc.messages import NavEstimate
from ..gnc.sensors.base import ERROR_STATE

__all__ = ["SoftwareTable", "software_tables", "write_software_tables"]

_AXES = ("x", "y", "z")


@dataclass
class SoftwareTable:
    """One block's samples: column names and a (rows, columns) array."""

    name: str
    columns: list[str]
    data: np.ndarray

    def __getitem__(self, column: str) -> np.ndarray:
        return self.data[:, self.columns.index(column)]

    def __len__(self) -> int:
        return self.data.shape[0]

    def to_csv(self, path: str | Path) -> Path:
        """Write the table as CSV (one header line)."""
        path = Path(path)
        with path.open("w") as f:
            f.write(",".join(self.columns) + "\n")
            for row in self.data:
                f.write(",".join(f"{v:.9g}" for v in row) + "\n")
        return path

    def to_parquet(self, path: str | Path) -> Path:
        """Write the table as Parquet (pyarrow)."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        path = Path(path)
        pq.write_table(pa.table({c: self.data[:, k] for k, c in enumerate(self.columns)}), path)
        return path


def _names(prefix: str, value: np.ndarray) -> list[str]:
    if value.ndim == 0:
        return [prefix]
    if value.shape == (3,):
        return [f"{prefix}_{a}" for a in _AXES]
    return [f"{prefix}_{k}" for k in range(value.size)]


def _flight_value(value, n: int, i: int):
    """Flight ``i``'s part of a message field (arrays with leading axis N), or the field itself."""
    if isinstance(value, np.ndarray):
        return np.asarray(value[i] if value.ndim >= 1 and value.shape[0] == n else value, dtype=float)
    if isinstance(value, (bool, int, float, np.number)):
        return np.asarray(float(value))
    return None


def _message_columns(port: str, msg, i: int) -> tuple[list[str], list[np.ndarray]]:
    names, values = [], []
    n = msg.n
    for f in dataclasses.fields(msg):
        if f.name == "t":
            continue
        raw = getattr(msg, f.name)
        if isinstance(msg, NavEstimate) and f.name == "covariance":
            if raw is None:
                continue
            cov = np.asarray(raw[i], dtype=float)
            sigma = np.sqrt(np.clip(np.diagonal(cov) if cov.ndim == 2 else cov, 0.0, None))
            for key, sl in ERROR_STATE.items():
                names += [f"{port}.sigma_{key}_{a}" for a in _AXES]
                values.append(sigma[sl])
            continue
        v = _flight_value(raw, n, i)
        if v is None:
            continue
        names += _names(f"{port}.{f.name}", v)
        values.append(v.ravel())
    return names, values


def software_tables(records: dict, flight: int = 0) -> dict[str, SoftwareTable]:
    """One table per block of ``records`` (``FlightSoftware.records``) for flight ``flight``.

    Parameters
    ----------
    records : dict
        ``{block name: [(t, {port: message})]}`` with ``records["plant"]`` the truth at every instant.
    flight : int
        Which flight of the batch.

    Returns
    -------
    dict
        Block name → :class:`SoftwareTable` (blocks that output nothing have no table).
    """
    from ..gnc.navigation.monitor import estimation_errors

    truths = {t: m["truth"] for t, m in records.get("plant", [])}
    tables = {}
    for block, rows in records.items():
        if block == "plant" or not rows or not rows[0][1]:
            continue
        columns = None
        data = []
        for t, out in rows:
            names, values = ["t"], [np.array([t])]
            for port, msg in out.items():
                cn, cv = _message_columns(port, msg, flight)
                names += cn
                values += cv
                if isinstance(msg, NavEstimate) and t in truths:
                    errors = estimation_errors(_one(msg, flight), _one_truth(truths[t], flight))
                    for key, e in zip(("position", "velocity", "attitude"), errors):
                        names += [f"{port}.error_{key}_{a}" for a in _AXES]
                        values.append(e[0])
            row = np.concatenate(values)
            if columns is None:
                columns = names
            elif len(names) != len(columns):
                raise ValueError(f"block {block!r} changed its messages' shape during the flight")
            data.append(row)
        tables[block] = SoftwareTable(block, columns, np.array(data))
    return tables


def _one(msg: NavEstimate, i: int) -> NavEstimate:
    return NavEstimate(msg.t, msg.state[i:i + 1], None)


def _one_truth(truth, i: int):
    fields = {}
    for f in dataclasses.fields(truth):
        v = getattr(truth, f.name)
        fields[f.name] = v[i:i + 1] if isinstance(v, np.ndarray) and v.ndim >= 1 else v
    return type(truth)(**fields)


def write_software_tables(tables: dict[str, SoftwareTable], folder: Path) -> list[Path]:
    """Write every table as ``software_<block>.csv`` and ``software_<block>.parquet`` in ``folder``."""
    written = []
    for name, table in tables.items():
        written.append(table.to_csv(folder / f"software_{name}.csv"))
        written.append(table.to_parquet(folder / f"software_{name}.parquet"))
    return written
