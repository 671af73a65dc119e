"""Benchmark: Monte Carlo of rockets/calisto.yaml with its default dispersions.

Runs 1000 samples on 2 local worker processes (``--repeats`` times) and 4000
samples once, and prints the median wall times, the 4000/1000 ratio, and the
peak resident memory of the driver and of the largest worker. Targets: 1000
samples ≤ 30 s, 4000 samples ≤ 4.2 × the 1000 time, peak memory ≤ 2 GB.

With ``--rocketpy PYTHON`` (an interpreter with RocketPy 1.13 installed) it also times RocketPy's
``Flight()`` of the same rocket in the same run (``benchmarks/rocketpy_calisto.py``) and prints the
ratio of the 1000-sample time to 1000 such flights shared by the workers, ``Flight() × 1000 / workers``
(issue target ≤ 0.02). From the 1000 and 4000 runs it also gives the start-up and the time per sample
(the slope), and so what 100 000 samples should take.

    python benchmarks/montecarlo.py [--repeats 3] [--workers 2] [--rocketpy /tmp/rp/bin/python]
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

from gncsim.dispersion.runner import run_montecarlo
from gncsim.dispersion.study import load_study

ROOT = Path(__file__).resolve().parents[1]
MC_FILE = ROOT / "rockets" / "calisto_montecarlo.yaml"


def _run(study, n, workers, seed):
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        run = run_montecarlo(study, n, seed=seed, out=Path(tmp) / "run", workers=workers, progress=False)
        wall = time.perf_counter() - t0
        n_failed = sum(s != "ok" for s in run.column("status"))  # (read from the run folder, while it exists)
    return wall, n_failed


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--rocketpy", help="a Python interpreter with rocketpy 1.13 installed, for the baseline")
    args = ap.parse_args()
    study = load_study(MC_FILE)
    print(f"{MC_FILE.name}: {len(study.parameters)} dispersed parameters, {args.workers} workers")
    t1000 = []
    for k in range(args.repeats):
        wall, failed = _run(study, 1000, args.workers, seed=k + 1)
        t1000.append(wall)
        print(f"  1000 samples, seed {k + 1}: {wall:6.2f} s ({1000 / wall:5.1f} samples/s, {failed} failed)")
    wall4, failed4 = _run(study, 4000, args.workers, seed=99)
    print(f"  4000 samples, seed 99: {wall4:6.2f} s ({4000 / wall4:5.1f} samples/s, {failed4} failed)")
    med = statistics.median(t1000)
    self_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    child_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    print(f"median 1000 samples: {med:.2f} s  (target ≤ 30 s; {med / 1000 * 1e3:.1f} ms per flight wall)")
    slope = (wall4 - med) / 3000
    print(f"start-up {med - 1000 * slope:.1f} s + {1e3 * slope:.1f} ms per sample (the slope from 1000 to 4000): "
          f"100 000 samples should take about {med - 1000 * slope + 1e5 * slope:.0f} s")
    if args.rocketpy:
        script = str(ROOT / "benchmarks" / "rocketpy_calisto.py")
        out = subprocess.run([args.rocketpy, script, "--repeat", "5"], check=True, capture_output=True, text=True)
        flight_s = json.loads(out.stdout.strip().splitlines()[-1])["flight_s"]
        shared = flight_s * 1000 / args.workers
        print(f"RocketPy 1.13 Flight() in process, same run: {1e3 * flight_s:.1f} ms; x 1000 / {args.workers} workers = "
              f"{shared:.0f} s; gncsim 1000 samples / that = {med / shared:.4f}  (target ≤ 0.02)")
    print(f"4000 / 1000: {wall4 / med:.2f}  (target ≤ 4.2)")
    print(f"peak RSS: driver {self_mb:.0f} MB, largest worker {child_mb:.0f} MB, "
          f"bound on the total {self_mb + args.workers * child_mb:.0f} MB  (target ≤ 2048 MB)")


if __name__ == "__main__":
    main()
