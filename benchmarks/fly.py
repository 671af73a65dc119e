"""Speed and accuracy of one flight of rockets/calisto.yaml.

Prints, as medians over repeated runs on this machine:
* the in-process time of one flight, ignition to landing, drogue and main
  (after warm-up; with and without the time-history log);
* the wall time of the whole process ``gncsim fly rockets/calisto.yaml --json --no-log``
  with the compiled code cached, and the same for the bare interpreter start as a baseline;
* the apogee change when dt is halved;
* the errors against RocketPy 1.13 on the same inputs (FLIGHTS.md §1.6).

With ``--rocketpy PYTHON`` (an interpreter with RocketPy 1.13 installed) it also runs
``benchmarks/rocketpy_calisto.py`` in the same session and prints the ratios of the in-process flight
and of the whole process to RocketPy's.

Run: ``python benchmarks/fly.py [--repeat N] [--rocketpy /tmp/rp/bin/python]``.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ROCKET = ROOT / "rockets" / "calisto.yaml"
#: RocketPy 1.13.0, Calisto, ISA and no wind (FLIGHTS.md §1.6).
ROCKETPY = {"apogee_m": 3305.48, "apogee_time_s": 25.886, "max_speed_mps": 285.96, "rail_exit_speed_mps": 26.207,
            "landing_time_s": 298.44}


def median_time(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def median_cpu(fn, repeat):
    """Median CPU time of ``fn`` in this process: steadier than wall time on a loaded machine."""
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        times.append(time.process_time() - t0)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=21)
    ap.add_argument("--rocketpy", help="a Python interpreter with rocketpy 1.13 installed, for the baseline")
    args = ap.parse_args()
    import json
    import os
    import platform

    import gncsim

    print(f"gncsim from {Path(gncsim.__file__).parent}; {platform.machine()}, {os.cpu_count()} cores, "
          f"load average {os.getloadavg()[0]:.1f} at the start")

    from gncsim.build import build_plant, load_model
    from gncsim.flight.simulation import simulate

    model = load_model(ROCKET)
    simulate(build_plant(model))  # warm-up (compiles or loads the cache)
    t_log = median_time(lambda: simulate(build_plant(model)), args.repeat)
    t_nolog = median_time(lambda: simulate(build_plant(model), log=False), args.repeat)
    t_build = median_time(lambda: load_model(ROCKET), max(3, args.repeat // 3))
    c_log = median_cpu(lambda: simulate(build_plant(model)), args.repeat)
    c_nolog = median_cpu(lambda: simulate(build_plant(model), log=False), args.repeat)
    print(f"in-process flight, with log     : {1e3 * t_log:7.1f} ms wall, {1e3 * c_log:7.1f} ms CPU (medians of {args.repeat})")
    print(f"in-process flight, without log  : {1e3 * t_nolog:7.1f} ms wall, {1e3 * c_nolog:7.1f} ms CPU")
    print(f"load + build the model          : {1e3 * t_build:7.1f} ms")

    cmd = [sys.executable, "-m", "gncsim.cli", "fly", str(ROCKET), "--json", "--no-log"]
    t_proc = median_time(lambda: subprocess.run(cmd, check=True, capture_output=True), 7)
    t_py = median_time(lambda: subprocess.run([sys.executable, "-c", "pass"], check=True), 7)
    print(f"process `gncsim fly --json`     : {t_proc:7.2f} s (bare interpreter {t_py:.2f} s, ratio {t_proc / t_py:.1f}x)")

    if args.rocketpy:
        script = str(ROOT / "benchmarks" / "rocketpy_calisto.py")
        out = subprocess.run([args.rocketpy, script, "--repeat", "5"], check=True, capture_output=True, text=True)
        rp = json.loads(out.stdout.strip().splitlines()[-1])
        t_rp_proc = median_time(lambda: subprocess.run([args.rocketpy, script, "--once"], check=True,
                                                       capture_output=True), 5)
        print(f"RocketPy 1.13 Flight() in process  : {1e3 * rp['flight_s']:7.1f} ms (median of 5); "
              f"gncsim / RocketPy = {t_nolog / rp['flight_s']:.3f} (without log), {t_log / rp['flight_s']:.3f} (with log)")
        print(f"RocketPy 1.13 whole script         : {t_rp_proc:7.2f} s; gncsim process / RocketPy script = "
              f"{t_proc / t_rp_proc:.2f}")

    res = {}
    for dt in (0.01, 0.005):
        m = replace(model, settings=replace(model.settings, dt=dt))
        res[dt] = simulate(build_plant(m), log=False).summary()
    change = abs(res[0.01]["apogee_m"] - res[0.005]["apogee_m"]) / res[0.005]["apogee_m"]
    print(f"apogee change when dt 0.01 -> 0.005 s: {100 * change:.5f} %")

    s = res[0.01]
    print("against RocketPy 1.13 (ISA, no wind):")
    for key, ref in ROCKETPY.items():
        print(f"  {key:22s} gncsim {s[key]:9.3f}  RocketPy {ref:9.3f}  error {100 * (s[key] - ref) / ref:+.3f} %")


if __name__ == "__main__":
    main()
