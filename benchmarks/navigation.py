"""Speed and accuracy of the navigation stack: Calisto with its example sensors and the EKF.

``rockets/calisto_sensors.yaml``: IMU 100 Hz, barometer 50 Hz, GPS 10 Hz (95 % of fixes, 0.1 s latency),
magnetometer 50 Hz, pad alignment over 30 s and the error-state EKF at 100 Hz. Prints, as medians of
repeated in-process runs after a warm-up (``fly.median_time``):

* the flight as the Monte Carlo flies it (no records), with the EKF (GPS, barometer and filter go on to
  landing at 10 Hz under the parachute) and, measured in the same run, with truth navigation (the same
  sensors; the flight software stops at the parachute and the descent is one compiled call), and the
  time spent in the EKF's own steps;
* the flight recorded to landing (what ``gncsim fly`` does), with the EKF;
* the attitude error at apogee and the position error at landing of the example flight (its seed), and
  their spread over 20 seeds.

Run: ``python benchmarks/navigation.py [--repeat N]``.
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gncsim.build import build_flight_software, build_model, build_plant  # noqa: E402
from gncsim.config.loader import load_rocket_file  # noqa: E402
from gncsim.flight.simulation import simulate  # noqa: E402

ROCKET = ROOT / "rockets" / "calisto_sensors.yaml"


def _median(fn, repeat):
    from fly import median_time  # benchmarks/fly.py: this script's folder is on sys.path

    fn()
    return median_time(fn, repeat)


def _software(loaded, model, record, truth=False, seeds=None):
    from gncsim.gnc.blocks import TruthNavigation
    from gncsim.gnc.software import FlightSoftware

    sw = build_flight_software(loaded, model, seeds)
    blocks = sw.blocks
    if truth:
        blocks = [b for b in blocks if b.kind == "sensor" and b.name != "alignment"] + [TruthNavigation("navigation", 100.0)]
    return FlightSoftware(blocks, record=record)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args(argv)
    loaded = load_rocket_file(ROCKET)
    model = build_model(loaded)
    print(f"machine: {platform.processor() or platform.machine()}, {platform.python_implementation()} "
          f"{platform.python_version()}; {time.strftime('%Y-%m-%d')}")

    ekf_time = [0.0]

    def timed(sw):
        nav = next(b for b in sw.blocks if b.name == "navigation")
        step = nav.step

        def wrapped(t, inputs):
            t0 = time.perf_counter()
            out = step(t, inputs)
            ekf_time[0] += time.perf_counter() - t0
            return out

        nav.step = wrapped
        return sw

    def with_ekf():
        ekf_time[0] = 0.0
        simulate(build_plant(model), timed(_software(loaded, model, record=False)), log=False)

    flight = _median(with_ekf, args.repeat)
    in_ekf = ekf_time[0]
    truth = _median(lambda: simulate(build_plant(model), _software(loaded, model, False, truth=True), log=False),
                    args.repeat)
    recorded = _median(lambda: simulate(build_plant(model), _software(loaded, model, record=True), log=False),
                       max(args.repeat // 2, 3))
    print(f"Calisto, sensors + EKF, no records (Monte Carlo path): {flight * 1e3:.0f} ms "
          f"(the EKF's steps {in_ekf * 1e3:.0f} ms); same sensors with truth navigation {truth * 1e3:.0f} ms "
          f"(x{flight / truth:.2f})")
    print(f"Calisto, sensors + EKF, recorded to landing (gncsim fly): {recorded:.2f} s")

    errors = []
    for seeds in ([loaded.config.sensors.seed], list(range(20))):
        sw = _software(loaded, model, record=True, seeds=seeds)
        simulate(build_plant(model, len(seeds)), sw, log=False)
        monitor = next(b for b in sw.blocks if b.name == "navigation_error")
        m = [monitor.metrics(i) for i in range(len(seeds))]
        errors.append((np.array([x["apogee_attitude_error_deg"] for x in m]),
                       np.array([x["landing_position_error_m"] for x in m]),
                       np.array([x["apogee_position_error_m"] for x in m])))
    (att, land, apo), (att20, land20, _) = errors
    print(f"example flight (seed {loaded.config.sensors.seed}): attitude error at apogee {att[0]:.2f} deg, "
          f"position error at apogee {apo[0]:.2f} m, at landing {land[0]:.2f} m")
    print(f"20 seeds: attitude error at apogee median {np.median(att20):.2f} deg (max {att20.max():.2f}), "
          f"position error at landing median {np.median(land20):.2f} m (max {land20.max():.2f})")


if __name__ == "__main__":
    main()
