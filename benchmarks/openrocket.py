"""Import the two shared OpenRocket designs, fly them and print the comparison for ``docs/openrocket.md``.

For each design: the imported rocket (default import: components' masses,
the stored thrust column) flown beside OpenRocket's stored simulation; the
same with no wind (to separate the wind's effect); Bella Lui also with the
RASP motor file. Then the two explanations the doc gives, in numbers: the
CP with Barrowman's fin–body interference ``1 + τ`` instead of the
estimator's ``(1 + τ)²``, and the drag build-up beside OpenRocket's stored
friction, pressure and base drag.

Usage::

    python benchmarks/openrocket.py
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from gncsim.aero.drag_buildup import drag_breakdown
from gncsim.aero.estimator import fin_span_ratio
from gncsim.build import build_plant, load_model
from gncsim.flight.simulation import simulate
from gncsim.openrocket.comparison import compare_with_openrocket
from gncsim.openrocket.mapping import import_design

__all__ = ["DESIGNS", "fly_imported", "barrowman_cp", "barrowman_method_cp", "main"]

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data" / "openrocket"
DESIGNS = {"EPFL Bella Lui 2020 (OR 15.03)": DATA / "EPFL--BellaLui--2020" / "rocket.ork",
           "Elliptical fins (OR 23.09)": DATA / "rocket_with_elliptical_fins" / "rocket.ork"}


def fly_imported(path: Path, folder: Path, *, no_wind: bool = False, motor: Path | None = None):
    """Import, optionally without wind, fly; return (model, result, comparison, import result)."""
    res = import_design(path, motor_file=motor, motor_out_name=None if motor else "thrust.csv")
    if no_wind:
        res.rocket["environment"]["wind"].value["speed"] = 0.0
        res.rocket["environment"]["wind"].value.pop("turbulence", None)
    yaml_path = folder / "rocket.yaml"
    res.write(yaml_path)
    model = load_model(yaml_path)
    result = simulate(build_plant(model))
    return model, result, compare_with_openrocket(result, res.simulation), res


def barrowman_cp(model, mach: float) -> float:
    """The estimator's CP with each fin set's interference (1 + τ)² replaced by Barrowman's 1 + τ."""
    aero, geo = model.rocket.aero, model.rocket.geometry
    a1 = aero.alpha[1]
    from gncsim.aero.tables import _interp2

    cnb = aero.body_cn_alpha(mach)
    moment, total = cnb * _interp2(aero.mach, aero.alpha, aero.body_xcp, mach, a1), cnb
    for k, fs in enumerate(geo.fin_sets):
        cnf = 0.5 * aero._count(k) * aero.fin_cn_alpha(mach, k) / (1.0 + fin_span_ratio(fs))
        moment += cnf * float(np.interp(mach, aero.mach, aero.fin_xcp[k]))
        total += cnf
    return moment / total


def barrowman_method_cp(model, mach: float) -> float:
    """The estimator's CP with ``aero.fin_body_interference: barrowman``: 1 + τ and Barrowman's body, as OpenRocket."""
    from gncsim.aero.estimator import estimate_tables

    tables = estimate_tables(model.rocket.geometry, mach=np.array([0.01, mach, mach + 0.05]),
                             fin_body_interference="barrowman")
    return tables.cp(mach)


def _row(q):
    rel = f"{100 * q.relative:+.1f} %" if q.unit != "cal" and np.isfinite(q.relative) else ""
    return f"| {q.name} | {q.gncsim:.4g} | {q.openrocket:.4g} | {q.difference:+.3g} {q.unit} {rel} |"


def main() -> None:
    for title, path in DESIGNS.items():
        with tempfile.TemporaryDirectory() as tmp:
            model, result, cmp, res = fly_imported(path, Path(tmp))
            print(f"\n### {title}\n\n| quantity | gncsim | OpenRocket | difference |\n|---|---|---|---|")
            for q in cmp.quantities:
                print(_row(q))
            _, _, calm, _ = fly_imported(path, Path(tmp), no_wind=True)
            print(f"\nno wind: apogee {calm.quantity('apogee').gncsim:.1f} m, apogee time "
                  f"{calm.quantity('apogee time').gncsim:.3f} s")
            if "Bella" in title:
                _, _, eng, _ = fly_imported(path, Path(tmp), motor=ROOT / "rockets" / "data" / "AeroTech_K828FJ.eng")
                print(f"with AeroTech_K828FJ.eng: apogee {eng.quantity('apogee').gncsim:.1f} m "
                      f"({100 * eng.quantity('apogee').relative:+.1f} %), max velocity "
                      f"{eng.quantity('max velocity').gncsim:.1f} m/s")
            sim = res.simulation
            c = sim.columns
            t_b = sim.event_time("burnout")
            mach_b = float(np.interp(t_b, c["Time"], c["Mach number"]))
            aoa_b = float(np.degrees(np.interp(t_b, c["Time"], c["Angle of attack"])))
            t_r = sim.event_time("launchrod")
            aoa_r = float(np.degrees(np.interp(t_r, c["Time"], c["Angle of attack"])))
            print(f"\nburnout Mach {mach_b:.3f}, OpenRocket angle of attack {aoa_b:.2f}° at burnout, "
                  f"{aoa_r:.2f}° at rail exit")
            fs = model.rocket.geometry.fin_sets[0]
            tau = fin_span_ratio(fs)
            print(f"tau = {tau:.3f}: (1+tau)^2 = {(1 + tau) ** 2:.3f}, 1+tau = {1 + tau:.3f}")
            print(f"CP at burnout Mach: estimator {model.rocket.aero.cp(mach_b):.4f} m, with 1+tau "
                  f"{barrowman_cp(model, mach_b):.4f} m, with fin_body_interference: barrowman "
                  f"{barrowman_method_cp(model, mach_b):.4f} m, OpenRocket {cmp.quantity('CP at burnout').openrocket:.4f} m")
            coast = (c["Time"] > t_b) & (c["Time"] < sim.time_to_optimum) & (np.abs(c["Mach number"] - 0.3) < 0.01)
            if coast.any():
                br = drag_breakdown(model.rocket.geometry, np.array([0.3]),
                                    fin_profile=[f.profile for f in model.rocket.geometry.fin_sets][0]
                                    if hasattr(fs, "profile") else "square")
                friction = float(br["friction_body"][0] + br["friction_fins"][0])
                pressure = float(br["nose_pressure"][0] + br["boattail_pressure"][0] + br["fin_leading_edge"][0]
                                 + br["fin_trailing_edge"][0])
                base = float(br["base"][0])
                print(f"Cd at Mach 0.3 (sea-level Reynolds): gncsim friction {friction:.4f}, pressure {pressure:.4f}, "
                      f"base {base:.4f}, total {friction + pressure + base:.4f}")
                print(f"  OpenRocket (coast, stored): friction {np.median(c['Friction drag coefficient'][coast]):.4f}, "
                      f"pressure {np.median(c['Pressure drag coefficient'][coast]):.4f}, "
                      f"base {np.median(c['Base drag coefficient'][coast]):.4f}, "
                      f"total {np.median(c['Drag coefficient'][coast]):.4f}")


if __name__ == "__main__":
    main()
