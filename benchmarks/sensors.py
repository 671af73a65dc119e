"""Speed of the flight software with sensors: one Calisto flight, its per-component cost, and a Monte Carlo.

``rockets/calisto_sensors.yaml`` (IMU 100 Hz, barometer 50 Hz, GPS 10 Hz, magnetometer 50 Hz, pad
alignment and the EKF at 100 Hz) is flown in process:

* the flight without records (as a Monte Carlo batch flies it: the EKF runs under the parachute, so GPS,
  barometer and filter go on to landing at 10 Hz), with records (as ``gncsim fly`` flies it), the whole ``gncsim fly``
  command with its log, and the passive flight (no flight software) for reference; medians after a
  warm-up;
* the cost of each component per call, from an instrumented flight (each block's ``step`` and the
  truth functions of :mod:`gncsim.flight.simulation` timed one by one), and the whole flight software's
  cost per 100 Hz sample: (flight without records − passive flight) / IMU samples;
* Monte Carlo runs of ``--n`` and ``--n``/4 samples (wet mass, GPS accuracy and accelerometer noise
  dispersed) on ``--workers`` processes: the time per sample is the slope between the two, the rest
  is the start-up, and the 1000-sample figure is start-up + 1000 × slope.

With ``--baseline DIR`` (a checkout of another commit, e.g. ``git worktree add /tmp/base <commit>``)
the same measurements run there too, in a subprocess, and both are printed side by side: on a loaded
machine only figures measured in the same run compare. A checkout whose Monte Carlo does not fly the
flight software flies the plant alone there (said in the output).

Run: ``python benchmarks/sensors.py [--repeat N] [--n N] [--workers N] [--baseline DIR] [--json]``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ROCKET = "rockets/calisto_sensors.yaml"


def _median(values):
    values = sorted(values)
    k = len(values)
    return values[k // 2] if k % 2 else 0.5 * (values[k // 2 - 1] + values[k // 2])


def _timed(fn, repeat):
    fn()
    out = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return _median(out)


def measure(repeat: int, n: int, workers: int) -> dict:
    """Every figure of this benchmark for the code on ``sys.path`` (seconds; microseconds per call)."""
    sys.path.insert(0, str(Path.cwd()))
    import gncsim
    from gncsim.build import build_flight_software, build_model, build_plant
    from gncsim.config.loader import load_rocket_file
    from gncsim.flight import simulation as S
    from gncsim.flight.simulation import simulate

    loaded = load_rocket_file(ROCKET)
    model = build_model(loaded)

    def flight(record, log=False):
        sw = build_flight_software(loaded, model)
        sw.record = record
        return simulate(build_plant(model), sw, log=log)

    out = {"gncsim": str(Path(gncsim.__file__).parent)}
    out["flight_no_records_s"] = _timed(lambda: flight(False), repeat)
    out["flight_records_s"] = _timed(lambda: flight(True), repeat)
    out["passive_s"] = _timed(lambda: simulate(build_plant(model), None, log=False), repeat)

    from typer.testing import CliRunner

    from gncsim.cli import app

    folder = tempfile.mkdtemp()

    def fly_command():
        res = CliRunner().invoke(app, ["fly", ROCKET, "--out", f"{folder}/f", "--json"])
        assert res.exit_code == 0, res.output[-1000:]

    out["fly_command_s"] = _timed(fly_command, max(1, repeat // 2))

    # per-component cost: every block's step and the truth functions, timed call by call
    cost = defaultdict(list)
    clock = time.perf_counter_ns
    sw = build_flight_software(loaded, model)
    sw.record = False
    for b in sw.blocks:
        def timed_step(t, inputs, f=b.step, name=b.name):
            t0 = clock()
            r = f(t, inputs)
            cost[name].append(clock() - t0)
            return r
        b.step = timed_step
    saved = {}
    for name in ("truth_sample", "truth_from_block", "advance_and_sample"):
        f = getattr(S, name, None)
        if f is None:
            continue
        saved[name] = f

        def timed(*a, f=f, name=name, **k):
            t0 = clock()
            r = f(*a, **k)
            cost[name].append(clock() - t0)
            return r
        setattr(S, name, timed)
    step = sw.step

    def timed_loop_step(*a):
        t0 = clock()
        r = step(*a)
        cost["FlightSoftware.step (all due blocks)"].append(clock() - t0)
        return r
    sw.step = timed_loop_step
    try:
        simulate(build_plant(model), sw, log=False)
    finally:
        for name, f in saved.items():
            setattr(S, name, f)
    out["components_us"] = {k: [len(v), _median(v) / 1e3] for k, v in cost.items()}
    samples = len(cost["imu"])
    out["imu_samples"] = samples
    out["software_per_sample_us"] = (out["flight_no_records_s"] - out["passive_s"]) / samples * 1e6

    # Monte Carlo
    from gncsim.dispersion.runner import run_montecarlo
    from gncsim.dispersion.study import make_study

    import importlib.util

    params = {"wet_mass": {"gaussian": 0.3}}
    out["mc_flies_software"] = importlib.util.find_spec("gncsim.dispersion.software") is not None
    if out["mc_flies_software"]:
        params.update(gps_horizontal_accuracy={"uniform": [1.0, 4.0]},
                      accelerometer_noise_scale={"uniform": [0.5, 2.0]})
    study = make_study(loaded, params, model=model)  # a checkout without them: the wet mass only
    small = max(workers, n // 4)
    times = {}
    for size in (small, n):
        t = time.perf_counter()
        run = run_montecarlo(study, size, seed=7, out=Path(folder) / f"mc{size}", workers=workers, progress=False)
        times[size] = time.perf_counter() - t
    out["mc_s"] = times[n]
    out["mc_ok"] = int((run.columns()["status"] == "ok").sum())
    out["mc_n"], out["mc_workers"], out["mc_small_n"], out["mc_small_s"] = n, workers, small, times[small]
    # the slope between the two sizes, and the start-up (processes, compiled-code cache, the study) it leaves
    out["mc_per_sample_s"] = (times[n] - times[small]) / (n - small) if n > small else times[n] / n
    out["mc_startup_s"] = max(0.0, times[small] - small * out["mc_per_sample_s"])
    out["mc_1000_s"] = out["mc_startup_s"] + 1000 * out["mc_per_sample_s"]
    return out


def _report(now: dict, base: dict | None) -> str:
    rows = [("flight, no records (Monte Carlo's loop)", "flight_no_records_s", "s"),
            ("flight, records to landing (gncsim fly's loop)", "flight_records_s", "s"),
            ("gncsim fly calisto_sensors.yaml, with log", "fly_command_s", "s"),
            ("passive flight (no flight software)", "passive_s", "s"),
            ("flight software per 100 Hz sample", "software_per_sample_us", "us"),
            (f"Monte Carlo {now['mc_n']} samples, {now['mc_workers']} workers", "mc_s", "s")]
    lines = [f"{'':50s} {'now':>10s}" + (f" {'baseline':>10s} {'ratio':>7s}" if base else "")]
    for label, key, unit in rows:
        text = f"{label:50s} {now[key]:9.3f}{unit[0]}" if unit == "s" else f"{label:50s} {now[key]:8.1f}us"
        if base:
            b = base[key]
            text += (f" {b:9.3f}{unit[0]}" if unit == "s" else f" {b:8.1f}us") + f" {b / now[key]:6.1f}x"
        lines.append(text)
    for tag, r in (("now", now), ("baseline", base)):
        if r is None:
            continue
        lines.append(f"Monte Carlo scaled to 1000 samples ({tag}): {r['mc_1000_s']:.0f} s = start-up "
                     f"{r['mc_startup_s']:.1f} s + 1000 x {r['mc_per_sample_s'] * 1e3:.1f} ms (slope between "
                     f"{r['mc_small_n']} and {r['mc_n']} samples on {r['mc_workers']} workers; "
                     f"{r['mc_ok']}/{r['mc_n']} ok)")
    if base:
        lines.append(f"baseline Monte Carlo flies the flight software: {base['mc_flies_software']}")
    lines.append("per call (median, instrumented flight without records):")
    names = sorted(set(now["components_us"]) | set((base or {}).get("components_us", {})))
    for name in names:
        c = now["components_us"].get(name)
        b = (base or {}).get("components_us", {}).get(name)
        text = f"  {name:40s} " + (f"{c[1]:7.1f}us x{c[0]:6d}" if c else f"{'-':>17s}")
        if base:
            text += f"   baseline " + (f"{b[1]:7.1f}us x{b[0]:6d}" if b else "-")
        lines.append(text)
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--n", type=int, default=100, help="Monte Carlo samples")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--baseline", type=Path, help="another checkout to measure in the same run")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON only")
    args = parser.parse_args(argv)
    now = measure(args.repeat, args.n, args.workers)
    base = None
    if args.baseline is not None:
        res = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--json", "--repeat", str(args.repeat),
                              "--n", str(args.n), "--workers", str(args.workers)], cwd=args.baseline,
                             env={"PYTHONPATH": str(args.baseline), "PATH": "/usr/bin:/bin"},
                             capture_output=True, text=True, check=True)
        base = json.loads(res.stdout.strip().splitlines()[-1])
    if args.json:
        print(json.dumps(now))
    else:
        print(_report(now, base))


if __name__ == "__main__":
    main()
