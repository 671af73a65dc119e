"""Benchmark: ``gncsim report`` of a 1000-sample Monte Carlo run of rockets/calisto.yaml.

Makes the run once (with its plots and requirements, as ``gncsim montecarlo`` does; or reuses
``--run DIR``), then times the report: in process (``--repeats`` times, median) and as the whole
``gncsim report`` command, and prints the size of the HTML. Targets: ≤ 10 s and ≤ 5 MB.

    python benchmarks/report.py [--n 1000] [--repeats 3] [--workers 2] [--run DIR]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MC_FILE = ROOT / "rockets" / "calisto_montecarlo.yaml"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--run", type=Path, default=None, help="An existing Monte Carlo run folder to report.")
    args = ap.parse_args()

    from gncsim.dispersion.commands import montecarlo_command
    from gncsim.report import report_command

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        run = args.run
        if run is None:
            run = tmp / "run"
            t0 = time.perf_counter()
            with contextlib.redirect_stdout(io.StringIO()):  # its JSON summary
                montecarlo_command(MC_FILE, args.n, seed=1, out=run, json_output=True, workers=args.workers,
                                   progress=False, require=["apogee_m.p05 > 3000", "landing_radius_m.p99 < 3000"])
            print(f"Monte Carlo run of {args.n} samples: {time.perf_counter() - t0:.1f} s", file=sys.stderr)
        out = tmp / "report.html"
        walls = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            report_command([run], out, kml=True)
            walls.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        cpu0 = os.times()
        subprocess.run([sys.executable, "-m", "gncsim.cli", "report", str(run), "-o", str(out)], check=True,
                       capture_output=True)
        process = time.perf_counter() - t0
        cpu = os.times().children_user - cpu0.children_user + os.times().children_system - cpu0.children_system
        size = out.stat().st_size / 1e6
        kml = out.with_suffix(".kml").stat().st_size / 1e6
    print(f"report of a {args.n}-sample Monte Carlo run: median {statistics.median(walls):.2f} s in process "
          f"(with --kml; runs {', '.join(f'{w:.2f}' for w in walls)} s), {process:.2f} s for the whole "
          f"`gncsim report` process ({cpu:.2f} s CPU, load average {os.getloadavg()[0]:.1f}); HTML {size:.2f} MB, KML {kml:.2f} MB "
          f"(targets ≤ 10 s, ≤ 5 MB: {'met' if max(statistics.median(walls), process) <= 10 and size <= 5 else 'NOT met'})")


if __name__ == "__main__":
    main()
