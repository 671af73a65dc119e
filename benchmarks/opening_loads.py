"""NDRT 2020's main-parachute opening load with and without canopy inflation and added mass.

Usage::

    python benchmarks/opening_loads.py

Prints, for an instant opening and for filling times and a filling distance with and without added
air mass, the main parachute's peak riser force, peak deceleration and the landing time (the table
of ``docs/validation.md``, *Opening loads*).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from gncsim.build import build_plant, load_model
from gncsim.flight.simulation import simulate
from gncsim.vehicle.parachute import Inflation

NDRT = Path(__file__).resolve().parents[1] / "rockets" / "ndrt_2020.yaml"


def main() -> None:
    """Fly the cases and print one line each."""
    model = load_model(NDRT)
    drogue, main_chute = model.rocket.parachutes
    cases = [("instant step", None)]
    for ka in (0.0, 1.0):
        for fill in ({"fill_time": 0.1}, {"fill_time": 0.3}, {"fill_distance": 24.4}):
            cases.append((f"{fill}, k_a = {ka}", Inflation(added_mass_coefficient=ka, **fill,
                                                           radius=Inflation.default_radius(main_chute.cd_area))))
    for name, inflation in cases:
        rocket = replace(model.rocket, parachutes=(drogue, replace(main_chute, inflation=inflation)))
        summary = simulate(build_plant(replace(model, rocket=rocket))).summary()
        p = summary["parachutes"][1]
        print(f"{name:36s} peak force {p['peak_opening_force_n']:7.0f} N   peak deceleration "
              f"{p['peak_opening_deceleration_mps2']:6.1f} m/s²   landing {summary['landing_time_s']:.2f} s")


if __name__ == "__main__":
    main()
