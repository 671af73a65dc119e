"""Compare the built-in estimator with Digital DATCOM on the test rocket and on Calisto; write docs/aero.md.

DATCOM's numbers are read from its printed output in tests/data/datcom/rocket/: rocket_4fin_st.out
(the test rocket, whole rocket, STMACH 0.95 / TSMACH 1.05) and calisto.out.xz (the deck gncsim writes for
rockets/calisto.yaml); the supersonic CNα table covers every valid real output (:data:`VALID_OUTPUTS`). CNα is CLA + CD at α = 0 (FORMAT.md §4.4); the CP is gncsim's one DATCOM CP,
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


#: The valid real DATCOM outputs of tests/data/datcom/rocket/ (the *_r0 runs come from defective decks,
#: tests/data/datcom/SOURCES.md): stem -> (label, rocket file or None for the test rocket).
VALID_OUTPUTS = {
    "calisto": ("Calisto", ROOT / "rockets" / "calisto.yaml"),
    "calisto_notail": ("Calisto, no boat tail", DATA / "calisto_notail.yaml"),
    "calisto_long_boattail": ("Calisto, 0.30 m boat tail", DATA / "calisto_long_boattail.yaml"),
    "rocket_4fin_st": ("test rocket", None),
}
#: Supersonic Mach numbers of the CNα difference table.
SUPERSONIC = (1.05, 1.1, 1.2, 1.5, 2.0, 2.5, 3.0)


def output_text(stem: str) -> str:
    """The text of a real DATCOM output of tests/data/datcom/rocket/ (stored xz-compressed when large)."""
    plain = DATA / f"{stem}.out"
    if plain.is_file():
        return plain.read_text()
    with lzma.open(DATA / f"{stem}.out.xz", "rt") as fh:
        return fh.read()


def supersonic_table() -> str:
    """The estimator's CNα against DATCOM's above Mach 1 on every valid real output (Markdown)."""
    from gncsim.aero.estimator import estimate_tables
    from gncsim.build import build_geometry
    from gncsim.config.loader import load_rocket_file

    lines = ["| Mach | " + " | ".join(f"{m:.2f}" for m in SUPERSONIC) + " |", "|---" * (len(SUPERSONIC) + 1) + "|"]
    for stem, (label, path) in VALID_OUTPUTS.items():
        g = test_rocket() if path is None else build_geometry(load_rocket_file(path).config)
        est, rows = estimate_tables(g), datcom_rows(output_text(stem))
        cells = [f"{100 * (est.cn_alpha(m) / rows[m]['cna'] - 1):+.1f} %" if m in rows else "" for m in SUPERSONIC]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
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
    supersonic = supersonic_table()
    print("test rocket\n" + test + "\n\nCalisto\n" + calisto + "\n\nsupersonic CNα, estimator − DATCOM\n" + supersonic)
    if args.write:
        text = _replace(_replace(DOC.read_text(), "table", test), "calisto", calisto)
        text = _replace(text, "supersonic", supersonic)
        DOC.write_text(text)
        print(f"wrote {DOC}")


if __name__ == "__main__":
    main()
