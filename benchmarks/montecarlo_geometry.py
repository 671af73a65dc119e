"""Benchmark: a geometry-dispersed Monte Carlo against a mass-dispersed one, same rocket, same run.

Geometry (nose length, body length, diameter, fin span, root chord and cant) changes the aerodynamic
tables of every sample; mass (wet mass, CGs, inertias) changes only the packed row. Both sets fly 1000
samples of rockets/calisto.yaml on 2 local worker processes, alternately (``--repeats`` times), and the
script prints the median wall times and their ratio (target: geometry within ±15 % of mass), with the
apogee spread of each set so that one can see the geometry really reached the flights.

    python benchmarks/montecarlo_geometry.py [--n 1000] [--repeats 3] [--workers 2]

It runs against whichever gncsim is imported, so the same command on an older checkout
(``PYTHONPATH=/path/to/checkout``) gives the before figure.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from gncsim.config.loader import load_rocket_file
from gncsim.dispersion.runner import run_montecarlo
from gncsim.dispersion.study import make_study

ROOT = Path(__file__).resolve().parents[1]
ROCKET = ROOT / "rockets" / "calisto.yaml"

MASS = {"wet_mass": {"gaussian": 0.30}, "wet_cg": {"gaussian": 0.02}, "dry_cg": {"gaussian": 0.02},
        "wet_pitch_inertia": {"gaussian": 0.50}, "dry_pitch_inertia": {"gaussian": 0.50},
        "wet_roll_inertia": {"gaussian": 0.003}}
GEOMETRY = {"nose_length": {"gaussian": 0.01}, "body_length": {"gaussian": 0.01}, "diameter": {"gaussian": 0.0005},
            "fins[0].span": {"gaussian": 0.003}, "fins[0].root_chord": {"gaussian": 0.003},
            "fins[0].cant_deg": {"gaussian": 0.2}}


def _run(study, n, workers, seed):
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        run = run_montecarlo(study, n, seed=seed, out=Path(tmp) / "run", workers=workers, progress=False)
        wall = time.perf_counter() - t0
        apogee = np.asarray(run.column("apogee_m"), dtype=float)
        failed = sum(s != "ok" for s in run.column("status"))
    return wall, failed, float(np.nanstd(apogee))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    import gncsim

    loaded = load_rocket_file(ROCKET)
    from gncsim.build import build_model

    model = build_model(loaded)
    studies = {"mass": make_study(loaded, MASS, model=model),
               "geometry": make_study(loaded, {**GEOMETRY, **MASS}, model=model)}
    print(f"gncsim from {Path(gncsim.__file__).parent}; {platform.processor() or platform.machine()}, "
          f"{args.workers} workers, {args.n} samples of {ROCKET.name}")
    times: dict[str, list[float]] = {k: [] for k in studies}
    for r in range(args.repeats):
        for name, study in studies.items():
            wall, failed, spread = _run(study, args.n, args.workers, seed=r + 1)
            times[name].append(wall)
            print(f"  {name:8s} seed {r + 1}: {wall:6.2f} s ({args.n / wall:5.1f} samples/s, {failed} failed, "
                  f"apogee std {spread:.1f} m)")
    med = {k: statistics.median(v) for k, v in times.items()}
    print(f"median: mass {med['mass']:.2f} s, geometry + mass {med['geometry']:.2f} s, "
          f"ratio {med['geometry'] / med['mass']:.2f} (target 0.85 to 1.15)")


if __name__ == "__main__":
    main()
