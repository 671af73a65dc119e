"""The estimator's drag build-up against the published drag of the example rockets; writes docs/aero.md.

For each rocket file of ``rockets/`` that flies with a published drag (Calisto: RocketPy's Cd(Mach)
curve; NDRT 2020: the team's constant Cd 0.44; Bella Lui 2020: the Cd(Mach) table of RocketPy's
acceptance case), this compares

* Cd(Mach) of the estimator's build-up (power off, α = 0) with the published value at Mach 0.1–0.8;
* the apogee flown with the estimator's drag with the apogee flown with the published drag (the same
  file, atmosphere and wind; only the axial coefficient differs);
* the estimator's component breakdown at Mach 0.3, in OpenRocket's categories;
* CA0 at Mach 0.3 against the skin roughness (OpenRocket's finishes), the largest single term.

Run: ``python benchmarks/aero_drag_vs_curves.py [--write]``.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

from gncsim.analysis.aero_characteristics import DRAG_CATEGORIES as BREAKDOWN  # OpenRocket's categories

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "aero.md"
ROCKETS = ("calisto", "ndrt_2020", "bella_lui_2020")
MACH = np.round(np.arange(0.1, 0.81, 0.1), 2)
#: Skin roughness heights of the sensitivity table, m, with OpenRocket's names of the finishes.
ROUGHNESS = ((0.0, "0 (smooth)"), (2e-6, "2 µm (polished)"), (20e-6, "20 µm (smooth paint)"),
             (60e-6, "60 µm (regular paint, the default)"), (150e-6, "150 µm (unfinished)"))


def compare(name: str) -> dict:
    """Cd(Mach), apogees and the Mach 0.3 breakdown of one rocket file."""
    from gncsim.build import build_model, build_plant, estimator_source
    from gncsim.config.loader import load_rocket_file
    from gncsim.flight.simulation import simulate

    loaded = load_rocket_file(ROOT / "rockets" / f"{name}.yaml")
    published = build_model(loaded)
    est = estimator_source(loaded, published.rocket.geometry, published.rocket.mass.dry_cg)
    estimated = dataclasses.replace(published, rocket=dataclasses.replace(published.rocket, aero=est))
    cd_est = np.array([est.ca(m) for m in MACH])
    cd_pub = np.array([published.rocket.aero.ca(m) for m in MACH])
    apogees = [float(simulate(build_plant(m), log=False).summary(0)["apogee_m"]) for m in (published, estimated)]
    from gncsim.aero.drag_buildup import drag_breakdown

    fin_profile = str(est.notes["fin_profile"])
    d = drag_breakdown(published.rocket.geometry, [0.3], fin_profile=fin_profile)
    parts = {label: float(sum(d[k][0] for k in keys)) for label, keys in BREAKDOWN}
    geometry = published.rocket.geometry
    rough = [float(drag_breakdown(dataclasses.replace(geometry, surface_roughness=eps), [0.3],
                                  fin_profile=fin_profile)["ca0_power_off"][0]) for eps, _ in ROUGHNESS]
    return {"roughness": rough, "name": published.rocket.name, "cd_est": cd_est, "cd_pub": cd_pub, "apogee_published": apogees[0],
            "apogee_estimator": apogees[1], "breakdown": parts, "ca0": float(d["ca0_power_off"][0])}


def tables(results: list[dict]) -> tuple[str, str]:
    """The Cd/apogee table and the breakdown table (markdown)."""
    head = "| rocket | " + " | ".join(f"M {m:.1f}" for m in MACH) + " | worst Cd | apogee, published drag | apogee, estimator | diff |"
    rows = [head, "|---" * (len(MACH) + 5) + "|"]
    for r in results:
        err = 100.0 * (r["cd_est"] / r["cd_pub"] - 1.0)
        cells = " | ".join(f"{e:.3f} / {p:.3f}" for e, p in zip(r["cd_est"], r["cd_pub"]))
        worst = err[np.argmax(np.abs(err))]
        da = 100.0 * (r["apogee_estimator"] / r["apogee_published"] - 1.0)
        rows.append(f"| {r['name']} | {cells} | {worst:+.0f} % | {r['apogee_published']:.0f} m | "
                    f"{r['apogee_estimator']:.0f} m | {da:+.1f} % |")
    labels = [label for label, _ in BREAKDOWN]
    brows = ["| rocket | " + " | ".join(labels) + " | total CA0 | published Cd |", "|---" * (len(labels) + 3) + "|"]
    for r in results:
        i = int(np.argmin(np.abs(MACH - 0.3)))
        total = r["ca0"]
        cells = " | ".join(f"{r['breakdown'][k]:.3f} ({100 * r['breakdown'][k] / total:.0f} %)" for k in labels)
        brows.append(f"| {r['name']} | {cells} | {total:.3f} | {r['cd_pub'][i]:.3f} |")
    rrows = ["| CA0 at Mach 0.3 with a skin roughness of | " + " | ".join(label for _, label in ROUGHNESS) + " | published |",
             "|---" * (len(ROUGHNESS) + 2) + "|"]
    for r in results:
        i = int(np.argmin(np.abs(MACH - 0.3)))
        rrows.append(f"| {r['name']} | " + " | ".join(f"{c:.3f}" for c in r["roughness"]) + f" | {r['cd_pub'][i]:.3f} |")
    return "\n".join(rows), "\n".join(brows), "\n".join(rrows)


def _replace(text: str, name: str, table: str) -> str:
    start, end = f"<!-- {name}:start -->", f"<!-- {name}:end -->"
    return text[: text.index(start) + len(start)] + "\n" + table + "\n" + text[text.index(end):]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true", help=f"write {DOC.relative_to(ROOT)}")
    args = ap.parse_args()
    results = [compare(n) for n in ROCKETS]
    cd_table, breakdown, roughness = tables(results)
    print(cd_table, breakdown, roughness, sep="\n\n")
    if args.write:
        text = DOC.read_text()
        text = _replace(_replace(text, "drag-curves", cd_table), "drag-breakdown", breakdown)
        text = _replace(text, "drag-roughness", roughness)
        DOC.write_text(text)


if __name__ == "__main__":
    main()
