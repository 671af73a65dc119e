"""The RocketPy 1.13 baseline of the speed benchmarks: Calisto, ISA, no wind, drogue and main.

Run with an interpreter that has RocketPy installed (it is not a gncsim dependency)::

    python -m venv /tmp/rp && /tmp/rp/bin/pip install rocketpy==1.13.0
    /tmp/rp/bin/python benchmarks/rocketpy_calisto.py [--repeat 5]      # prints JSON: median Flight() time
    /tmp/rp/bin/python benchmarks/rocketpy_calisto.py --once            # one flight: what a user's script costs

The inputs are those of rockets/calisto.yaml (the same motor and drag files, masses, inertias, stations
and rail). ``benchmarks/fly.py --rocketpy /tmp/rp/bin/python`` runs this script in the same session and
prints the ratios.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

DATA = Path(__file__).resolve().parents[1] / "rockets" / "data"


def build():
    """Environment and rocket, set up the way RocketPy's getting-started example sets up Calisto."""
    from rocketpy import Environment, Rocket, SolidMotor

    env = Environment(latitude=32.990254, longitude=-106.974998, elevation=1400)
    env.set_atmospheric_model(type="standard_atmosphere")
    motor = SolidMotor(
        thrust_source=str(DATA / "Cesaroni_M1670.eng"), dry_mass=1.815, dry_inertia=(0.125, 0.125, 0.002),
        nozzle_radius=33 / 1000, grain_number=5, grain_density=1815, grain_outer_radius=33 / 1000,
        grain_initial_inner_radius=15 / 1000, grain_initial_height=120 / 1000, grain_separation=5 / 1000,
        grains_center_of_mass_position=0.397, center_of_dry_mass_position=0.317, nozzle_position=0,
        burn_time=3.9, throat_radius=11 / 1000, coordinate_system_orientation="nozzle_to_combustion_chamber")
    rocket = Rocket(radius=127 / 2000, mass=14.426, inertia=(6.321, 6.321, 0.034),
                    power_off_drag=str(DATA / "calisto_power_off_drag.csv"),
                    power_on_drag=str(DATA / "calisto_power_on_drag.csv"),
                    center_of_mass_without_motor=0, coordinate_system_orientation="tail_to_nose")
    rocket.add_motor(motor, position=-1.255)
    rocket.set_rail_buttons(upper_button_position=0.0818, lower_button_position=-0.6182, angular_position=45)
    rocket.add_nose(length=0.55829, kind="von karman", position=1.278)
    rocket.add_trapezoidal_fins(n=4, root_chord=0.120, tip_chord=0.060, span=0.110, position=-1.04956,
                                cant_angle=0.5)
    rocket.add_tail(top_radius=0.0635, bottom_radius=0.0435, length=0.060, position=-1.194656)
    rocket.add_parachute("Drogue", cd_s=1.0, trigger="apogee", sampling_rate=105, lag=1.5,
                         noise=(0, 8.3, 0.5))
    rocket.add_parachute("Main", cd_s=10.0, trigger=800, sampling_rate=105, lag=1.5, noise=(0, 8.3, 0.5))
    return env, rocket


def fly(env, rocket):
    """One flight from ignition to impact."""
    from rocketpy import Flight

    return Flight(rocket=rocket, environment=env, rail_length=5.2, inclination=85, heading=0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--once", action="store_true", help="one flight, as a user's script would (no timing output)")
    args = ap.parse_args()
    env, rocket = build()
    if args.once:
        fly(env, rocket)
        return
    fly(env, rocket)  # warm-up
    times = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        flight = fly(env, rocket)
        times.append(time.perf_counter() - t0)
    print(json.dumps({"flight_s": statistics.median(times), "repeat": args.repeat,
                      "apogee_m": float(flight.apogee - env.elevation), "apogee_time_s": float(flight.apogee_time)}))


if __name__ == "__main__":
    main()
