"""Export of parsed DATCOM output: CSV files and a JSON-able dictionary.

CSV layout (one row per table row):
``CONFIG, CASEID, MACH, ALT, DERIV_UNITS, ALPHA, CD, CL, CM, CN, CA, XCP, CLA, CMA, CYB, CNB, CLB``.
Numbers are written as Python floats (``1.941E+01`` → ``19.41``), tokens as
printed (``NDM``, ``NA``, ``******``, ``Inf``), and blank fields empty — the
layout of ``tests/data/datcom/rocket/*.static_tables.csv``.
:func:`write_csv` writes ``static_tables.csv``, ``dynamic_tables.csv`` (when
the output has ``DAMP`` tables) and ``cases.csv`` (status of every case).
:func:`output_to_dict` gives the same content as plain data for ``json.dump``
(blank and token cells become ``None``, tokens are kept in a ``flags`` list).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterator
from pathlib import Path

from gncsim.aero.datcom.parser import DYNAMIC_COLUMNS, STATIC_COLUMNS, DatcomOutput, Table, _number

__all__ = ["table_rows", "write_csv", "output_to_dict"]


def _cell(text: str) -> str:
    v = _number(text)
    return text if math.isnan(v) else repr(v)


def _num(v: float) -> str:
    return "" if math.isnan(v) else repr(float(v))


def table_rows(output: DatcomOutput, kind: str = "static") -> Iterator[list[str]]:
    """Rows of every table of one kind, header first.

    Parameters
    ----------
    output : DatcomOutput
        Parsed output (failed cases included, so that their tables can be inspected).
    kind : {"static", "dynamic"}
        Which tables.

    Yields
    ------
    list of str
        The header, then one row per table row.
    """
    columns = STATIC_COLUMNS if kind == "static" else DYNAMIC_COLUMNS
    yield ["CONFIG", "CASEID", "MACH", "ALT", "DERIV_UNITS", *columns]
    for case in output.cases:
        tables: list[Table] = case.static if kind == "static" else case.dynamic
        for t in tables:
            head = [t.configuration, t.caseid, _num(t.condition.mach), _num(t.condition.altitude), t.deriv_units]
            for row in t.text:
                yield head + [_cell(c) for c in row]


def write_csv(output: DatcomOutput, directory: str | Path) -> list[Path]:
    """Write the tables of ``output`` as CSV files into ``directory``.

    Parameters
    ----------
    output : DatcomOutput
        Parsed output.
    directory : str or Path
        Created if missing.

    Returns
    -------
    list of Path
        The files written.
    """
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    kinds = ["static"] + (["dynamic"] if any(c.dynamic for c in output.cases) else [])
    for kind in kinds:
        path = out / f"{kind}_tables.csv"
        with path.open("w", newline="") as fh:
            csv.writer(fh, lineterminator="\n").writerows(table_rows(output, kind))
        written.append(path)
    path = out / "cases.csv"
    with path.open("w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["CASE", "CASEID", "STATUS", "KIND", "REASON", "CARD"])
        for c in output.cases:
            f = c.failure
            w.writerow([c.index, c.caseid, "ok" if f is None else "failed", f.kind if f else "",
                        f.reason if f else "", (f.card or "").strip() if f else ""])
    written.append(path)
    return written


def _table_dict(t: Table) -> dict:
    cols = {}
    for j, name in enumerate(t.columns):
        cols[name] = [None if math.isnan(v) else float(v) for v in t.values[:, j]]
    return {
        "configuration": t.configuration,
        "caseid": t.caseid,
        "condition": t.condition.as_dict(),
        "deriv_units": t.deriv_units,
        "columns": cols,
        "flags": {name: [row[j] for row in t.flags] for j, name in enumerate(t.columns)},
    }


def output_to_dict(output: DatcomOutput) -> dict:
    """The parsed output as plain data (``json.dumps``-able).

    Parameters
    ----------
    output : DatcomOutput
        From :func:`gncsim.aero.datcom.parse_output`.

    Returns
    -------
    dict
        ``{"source", "end_of_job", "cases": [{"index", "caseid", "status",
        "failure", "warnings", "zero_alpha_cn", "static": [...], "dynamic": [...],
        "body_properties": [...]}]}``; ``zero_alpha_cn`` lists the tables of a
        symmetric configuration that print CN ≠ 0 at α = 0. Each table gives ``columns`` (name →
        list of numbers or ``None``) and ``flags`` (name → list of ``""``,
        ``"blank"`` or the printed token).
    """
    cases = []
    for c in output.cases:
        f = c.failure
        cases.append({
            "index": c.index,
            "caseid": c.caseid,
            "status": "ok" if f is None else "failed",
            "failure": None if f is None else {"kind": f.kind, "reason": f.reason, "card": f.card},
            "warnings": list(c.warnings),
            "zero_alpha_cn": [{"configuration": cfg, "mach": m, "altitude": h, "cn": cn}
                              for cfg, m, h, cn in c.zero_alpha_cn],
            "static": [_table_dict(t) for t in c.static],
            "dynamic": [_table_dict(t) for t in c.dynamic],
            "body_properties": [
                {"altitude": alt, "mach": m, **{k: (None if math.isnan(v) else v) for k, v in p.items()}}
                for (alt, m), p in c.body_properties.items()
            ],
        })
    return {"source": output.source, "end_of_job": output.end_of_job, "cases": cases}
