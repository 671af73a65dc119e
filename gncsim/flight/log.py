"""Flight results: the time-history log, the events and the summary.

:class:`BatchResult` holds what :func:`gncsim.flight.simulation.simulate`
returns for a batch; :class:`FlightLog` is one flight's time history with
CSV and Parquet writers; :func:`BatchResult.summary` gives the outcome keys
that ``gncsim fly --json`` prints.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..dynamics import layout as L
from ..jsonsafe import json_safe
from .parameters import row_mass_model

__all__ = ["FlightLog", "BatchResult", "SUMMARY_KEYS"]

#: Outcome keys of a flight summary (``gncsim fly --json``), all SI.
SUMMARY_KEYS = (
    "apogee_m", "apogee_time_s", "max_speed_mps", "max_mach", "max_acceleration_mps2",
    "rail_exit_speed_mps", "rail_exit_time_s", "static_margin_rail_exit_cal", "burnout_time_s",
    "landing_time_s", "landing_east_m", "landing_north_m", "landing_speed_mps", "landing_radius_m",
)


@dataclass
class FlightLog:
    """One flight's time history: a column name → array mapping (:data:`LOG_COLUMNS`)."""

    data: np.ndarray

    @property
    def columns(self) -> tuple[str, ...]:
        """Column names."""
        return L.LOG_COLUMNS

    def __getitem__(self, name: str) -> np.ndarray:
        return self.data[:, L.LOG_COLUMNS.index(name)]

    def __len__(self) -> int:
        return self.data.shape[0]

    @property
    def phase_names(self) -> list[str]:
        """Phase name of every row."""
        return [L.PHASE_NAMES[int(p)] for p in self["phase"]]

    def to_csv(self, path: str | Path) -> Path:
        """Write the log as CSV (one header line, SI units in the column names)."""
        path = Path(path)
        cols = list(L.LOG_COLUMNS)
        with path.open("w") as f:
            f.write(",".join(cols[:2] + ["phase_name"] + cols[2:]) + "\n")
            names = self.phase_names
            for r, row in enumerate(self.data):
                vals = [f"{row[0]:.6f}", f"{int(row[1])}", names[r]] + [f"{v:.9g}" for v in row[2:]]
                f.write(",".join(vals) + "\n")
        return path

    def to_parquet(self, path: str | Path) -> Path:
        """Write the log as Parquet (pyarrow)."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        path = Path(path)
        arrays = {name: self.data[:, k] for k, name in enumerate(L.LOG_COLUMNS)}
        arrays["phase"] = self.data[:, 1].astype(np.int8)
        arrays["phase_name"] = pa.array(self.phase_names).dictionary_encode()
        pq.write_table(pa.table(arrays), path)
        return path


@dataclass
class BatchResult:
    """Everything a batch of flights produced.

    Attributes
    ----------
    plant : Plant
        The batch that was flown.
    states, phases, events : ndarray
        Final states, final phases and the event table (:data:`EVENT_NAMES`).
    log : ndarray (N, rows, N_LOG)
        Time histories (rows may be 0).
    log_rows : ndarray (N,)
        Rows used per flight.
    """

    plant: object
    states: np.ndarray
    phases: np.ndarray
    events: np.ndarray
    log: np.ndarray
    log_rows: np.ndarray

    @property
    def n(self) -> int:
        """Number of flights."""
        return self.states.shape[0]

    def event(self, name: str, i: int = 0) -> float:
        """Value of event ``name`` for flight ``i`` (NaN if it did not happen)."""
        return float(self.events[i, L.EVENT_NAMES.index(name)])

    def flight_log(self, i: int = 0) -> FlightLog:
        """Time history of flight ``i``."""
        return FlightLog(self.log[i, : self.log_rows[i]].copy())

    def failed(self, i: int = 0) -> bool:
        """Whether flight ``i`` stopped early (diverged, tumbled or timed out)."""
        return int(self.events[i, L.E_FAILURE]) != 0

    def failure_reason(self, i: int = 0) -> str:
        """Why flight ``i`` stopped early ('' if it did not)."""
        return L.FAILURE_REASONS[int(self.events[i, L.E_FAILURE])]

    def static_margin_at_rail_exit(self, i: int = 0) -> float:
        """Static margin at rail exit (Mach and mass at that instant), calibres.

        The CG is that of flight ``i``'s own (possibly dispersed) mass model, eq. (17), and the CP that of its
        own aerodynamic tables and diameter (a geometry-dispersed batch flies several).
        """
        mach = self.event("rail_exit_mach", i)
        mass = self.event("rail_exit_mass", i)
        if not math.isfinite(mach):
            return math.nan
        rocket = self.plant.flight_model(i).rocket
        return rocket.static_margin(mach, mass, row_mass_model(self.plant.params[i]))

    def summary(self, i: int = 0) -> dict:
        """Outcome of flight ``i``: :data:`SUMMARY_KEYS` plus status and parachute events."""
        e = lambda name: self.event(name, i)  # noqa: E731
        out = {
            "apogee_m": e("apogee_altitude"),
            "apogee_time_s": e("apogee_time"),
            "max_speed_mps": e("max_speed"),
            "max_mach": e("max_mach"),
            "max_acceleration_mps2": e("max_accel"),
            "rail_exit_speed_mps": e("rail_exit_speed"),
            "rail_exit_time_s": e("rail_exit_time"),
            "static_margin_rail_exit_cal": self.static_margin_at_rail_exit(i),
            "burnout_time_s": e("burnout_time"),
            "landing_time_s": e("landing_time"),
            "landing_east_m": e("landing_x"),
            "landing_north_m": e("landing_y"),
            "landing_speed_mps": e("landing_speed"),
            "landing_radius_m": math.hypot(e("landing_x"), e("landing_y")),
            "max_dynamic_pressure_pa": e("max_q"),
            "burnout_altitude_m": e("burnout_altitude"),
            "apogee_east_m": e("apogee_x"),
            "apogee_north_m": e("apogee_y"),
            "landing_vertical_speed_mps": e("landing_vz"),
            "end_time_s": e("end_time"),
        }
        chutes = self.plant.model.rocket.parachutes
        out["parachutes"] = [
            {"name": c.name, "trigger_time_s": e(f"chute{k}_trigger_time"), "open_time_s": e(f"chute{k}_open_time"),
             "peak_opening_force_n": e(f"chute{k}_peak_force"),
             "peak_opening_deceleration_mps2": e(f"chute{k}_peak_deceleration")}
            for k, c in enumerate(chutes)
        ]
        reason = self.failure_reason(i)
        out["status"] = "failed" if reason else "ok"
        out["reason"] = reason
        out["final_phase"] = L.PHASE_NAMES[int(self.phases[i])]
        return json_safe(out)
