"""Compare the built-in estimator with Digital DATCOM on the test rocket and on Calisto; write docs/aero.md.

DATCOM's numbers are read from its printed output in tests/data/datcom/rocket/: rocket_4fin_st.out
(the test rocket, whole rocket, STMACH 0.95 / TSMACH 1.05) and calisto.out.xz (the deck gncsim writes for
rockets/calisto.yaml). CNα is CLA + CD at α = 0 (FORMAT.md §4.4); the CP is gncsim's one DATCOM CP,
XCG − XCP·CBARR at the first α > 0 (:func:`gncsim.aero.datcom.printed_cp`, the CP that ``gncsim datcom
--run`` prints and flights use); CA0 is CA at α = 0; all at sea level.

Run: ``python benchmarks/aero_vs_datcom.py [--write]``.
"""

from __future__ import annotations

import argparse
import lzma
import math
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data" / "datcom" / "rocket"
DOC = ROOT / "docs" / "aero.md"


def test_rocket():
    """The DATCOM test rocket as a RocketGeometry."""
    from gncsim.vehicle.geometry import FinSet, Nose, RocketGeometry

    fins = FinSet(4, 0.12, 0.06, 0.10, 0.10 * math.tan(math.radians(30)), 0.005, 1.38, 0.05)
    return RocketGeometry(Nose("tangent_ogive", 0.30, 0.05), 1.20, (), (fins,), extra={"fin_profile": "airfoil"})


def datcom_rows(source, configuration: str = "WING-BODY-VERTICAL TAIL-VENTRAL FIN CONFIGURATION") -> dict[float, dict]:
    """CNα, CP and CA0 per Mach at sea level, from one configuration's printed tables."""
    from gncsim.aero.datcom import parse_output, printed_cp

    out = parse_output(source)
    rows = {}
    for t in out.static_tables(configuration):
        c = t.condition
        if c.altitude != 0.0 or t.configuration != configuration:
            continue
        i0 = int(np.argmin(abs(t.alpha)))
        cla, cd0, ca0 = t.column("CLA")[i0], t.column("CD")[i0], t.column("CA")[i0]
        if not np.isfinite(cla + cd0 + ca0):
            continue
        rows[round(c.mach, 3)] = {"cna": cla + cd0, "cp": printed_cp(t), "ca0": ca0}
    return rows


def comparison_table(est, rows: dict, caliber: float) -> str:
    """The Markdown table of the estimator against DATCOM."""
    lines = [
        "| Mach | CNα estimator | CNα DATCOM | diff | CP estimator [m] | CP DATCOM [m] | diff [cal] | CA0 estimator | CA0 DATCOM | diff |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for m, d in sorted(rows.items()):
        cna, cp, ca0 = est.cn_alpha(m), est.cp(m), est.ca(m)
        lines.append(f"| {m:.2f} | {cna:.2f} | {d['cna']:.2f} | {100 * (cna - d['cna']) / d['cna']:+.1f} % | {cp:.3f} | "
                     f"{d['cp']:.3f} | {(cp - d['cp']) / caliber:+.2f} | {ca0:.3f} | {d['ca0']:.3f} | "
                     f"{100 * (ca0 - d['ca0']) / d['ca0']:+.0f} % |")
    return "\n".join(lines)


def _replace(text: str, name: str, table: str) -> str:
    start, end = f"<!-- {name}:start -->", f"<!-- {name}:end -->"
    return text[: text.index(start) + len(start)] + "\n" + table + "\n" + text[text.index(end):]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true", help=f"write {DOC.relative_to(ROOT)}")
    args = ap.parse_args()
    from gncsim.aero.estimator import estimate_tables
    from gncsim.build import build_geometry
    from gncsim.config.loader import load_rocket_file

    test = comparison_table(estimate_tables(test_rocket()), datcom_rows(DATA / "rocket_4fin_st.out"), 0.10)
    calisto_geometry = build_geometry(load_rocket_file(ROOT / "rockets" / "calisto.yaml").config)
    with lzma.open(DATA / "calisto.out.xz", "rt") as fh:
        calisto_rows = datcom_rows(fh.read())
    calisto = comparison_table(estimate_tables(calisto_geometry), calisto_rows, calisto_geometry.diameter)
    print("test rocket\n" + test + "\n\nCalisto\n" + calisto)
    if args.write:
        text = _replace(_replace(DOC.read_text(), "table", test), "calisto", calisto)
        DOC.write_text(text)
        print(f"wrote {DOC}")


if __name__ == "__main__":
    main()
