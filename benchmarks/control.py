"""Speed of the closed loop: one flight of the control examples, ignition to landing, against the passive flight.

Prints medians over repeated in-process runs (after warm-up) of
``rockets/fin_tabs_114in.yaml`` (tab servos at 400 Hz, roll PID at 200 Hz, truth navigation), its
attitude-hold variant (three PID loops), ``rockets/tvc_model.yaml`` (gimbal at 200 Hz, attitude PID at
100 Hz), ``rockets/reaction_wheel_roll.yaml`` and ``rockets/rcs_roll.yaml`` (wheel or valves and a
roll PID at 200 Hz), each with and without its flight software, and the batch speed of 100 fin-tab
flights flown together. The estimate variants ``rockets/fin_tabs_114in_ekf.yaml`` (IMU 200 Hz, barometer,
GPS, pad alignment and EKF; roll PID at 200 Hz on the estimate) and ``rockets/tvc_model_ekf.yaml`` are timed
the same way, and so is the issue's speed case, the fin-tab rocket at 100 Hz with IMU + EKF (the EKF
variant with the IMU, the controller and the plant step at 100 Hz; built in memory: at 100 Hz the
example's roll gains lose their margin, so it is a speed figure only).

Run: ``python benchmarks/control.py [--repeat N]``.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gncsim.build import build_flight_software, build_model, build_plant  # noqa: E402
from gncsim.config.loader import load_rocket_file  # noqa: E402
from gncsim.flight.simulation import simulate  # noqa: E402


def _median(fn, repeat):
    """Median wall time of ``fn`` after one warm-up call (``fly.median_time``)."""
    from fly import median_time  # benchmarks/fly.py: this script's folder is on sys.path

    fn()
    return median_time(fn, repeat)


def _fin_tabs_ekf_at_100_hz():
    """The EKF fin-tab variant with the IMU, the roll PID and the plant at 100 Hz, as a loaded rocket."""
    path = ROOT / "rockets" / "fin_tabs_114in_ekf.yaml"
    data = yaml.safe_load(path.read_text())
    data["motor"]["file"] = str(path.parent / data["motor"]["file"])
    data["simulation"]["dt"] = 0.01
    data["sensors"]["imu"]["rate_hz"] = 100
    data["controller"]["rate_hz"] = 100
    out = Path(tempfile.mkdtemp()) / "fin_tabs_114in_ekf_100hz.yaml"
    out.write_text(yaml.safe_dump(data, sort_keys=False))
    return load_rocket_file(out)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args(argv)
    names = ("fin_tabs_114in", "fin_tabs_114in_ekf", "fin_tabs_114in_ekf_100hz", "fin_tabs_114in_attitude",
             "tvc_model", "tvc_model_ekf", "reaction_wheel_roll", "rcs_roll")
    for name in names:
        loaded = (_fin_tabs_ekf_at_100_hz() if name == "fin_tabs_114in_ekf_100hz"
                  else load_rocket_file(ROOT / "rockets" / f"{name}.yaml"))
        model = build_model(loaded)
        closed = _median(lambda: simulate(build_plant(model), build_flight_software(loaded, model), log=False),
                         args.repeat)
        passive = _median(lambda: simulate(build_plant(model), None, log=False), args.repeat)
        print(f"{name}: closed loop {closed * 1e3:.0f} ms, passive {passive * 1e3:.0f} ms "
              f"(x{closed / passive:.1f})")
    loaded = load_rocket_file(ROOT / "rockets" / "fin_tabs_114in.yaml")
    model = build_model(loaded)
    batch = _median(lambda: simulate(build_plant(model, 100), build_flight_software(loaded, model), log=False), 1)
    print(f"fin_tabs_114in: 100 closed-loop flights in one batch {batch:.2f} s ({batch * 10:.1f} ms per flight)")


if __name__ == "__main__":
    main()
