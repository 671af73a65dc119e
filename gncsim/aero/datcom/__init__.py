"""USAF Digital DATCOM for gncsim: write the deck, run the program, read its output.

* :func:`write_deck` — for005 deck from a :class:`~gncsim.vehicle.geometry.RocketGeometry`
  (:mod:`.deck`, card rules in :mod:`.cards`).
* :func:`run_datcom` — run an installed executable (:mod:`.runner`).
* :func:`parse_output` — read the printed output into a :class:`DatcomOutput` (:mod:`.parser`),
  exported with :func:`write_csv` / :func:`output_to_dict` (:mod:`.export`).
* :func:`to_aero_tables` — the simulator's :class:`~gncsim.aero.tables.AeroTables`
  (:mod:`.convert`), cached per geometry and grid by :func:`cached_tables` (:mod:`.cache`).

No DATCOM code or binary is part of gncsim; see ``docs/datcom.md``.
"""

from gncsim.aero.datcom.cache import cached_tables, load_tables, tables_from_dict, tables_to_dict
from gncsim.aero.datcom.convert import printed_cp, to_aero_tables
from gncsim.aero.datcom.deck import DatcomGrid, write_deck
from gncsim.aero.datcom.export import output_to_dict, write_csv
from gncsim.aero.datcom.parser import CaseFailure, DatcomCase, DatcomOutput, Table, parse_output
from gncsim.aero.datcom.runner import find_executable, run_datcom

__all__ = [
    "DatcomGrid",
    "write_deck",
    "run_datcom",
    "find_executable",
    "parse_output",
    "DatcomOutput",
    "DatcomCase",
    "Table",
    "CaseFailure",
    "write_csv",
    "output_to_dict",
    "to_aero_tables",
    "printed_cp",
    "cached_tables",
    "load_tables",
    "tables_to_dict",
    "tables_from_dict",
]
