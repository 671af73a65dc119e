"""Speed of ``gncsim design``: the whole process on the fin-tab example, 50 segments and 10 breakpoints.

Runs ``python -m gncsim design ROCKET --json``, ROCKET being ``rockets/fin_tabs_114in.yaml`` with its
``design.segments`` set to ``--segments`` (default 50, the issue's case; the example file itself has 80,
which its forward-integration check needs), in a fresh process (imports,
the open-loop flight, IPOPT, linearisation, reduction, LQR and the outputs; ``--plots`` with
``--plots``) ``--repeat`` times and prints the median wall time, with the median of
``gncsim fly`` of the same file measured in the same run as the baseline (the machine is shared:
compare the ratio). The target is 60 s for the design on this 2-core machine.

Run: ``python benchmarks/design.py [--repeat N] [--plots] [--segments N]``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time

import yaml
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _run(args, cwd) -> tuple[float, str]:
    start = time.perf_counter()
    out = subprocess.run([sys.executable, "-m", "gncsim.cli", *args], cwd=cwd, capture_output=True, text=True,
                         env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
    elapsed = time.perf_counter() - start
    if out.returncode != 0:
        raise SystemExit(f"{' '.join(args)} failed: {out.stderr.strip()}")
    return elapsed, out.stdout


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--plots", action="store_true")
    parser.add_argument("--segments", type=int, default=50)
    args = parser.parse_args(argv)
    example = ROOT / "rockets" / "fin_tabs_114in.yaml"
    designs, flights, summary = [], [], None
    with tempfile.TemporaryDirectory() as tmp:
        data = yaml.safe_load(example.read_text())
        data["motor"]["file"] = str(example.parent / data["motor"]["file"])
        data["design"]["segments"] = args.segments
        rocket = Path(tmp) / "fin_tabs_114in.yaml"
        rocket.write_text(yaml.safe_dump(data, sort_keys=False))
        for k in range(args.repeat):
            extra = ["--plots"] if args.plots else []
            t, out = _run(["design", str(rocket), "--json", "--out", f"{tmp}/d{k}", *extra], tmp)
            designs.append(t)
            summary = json.loads(out)
            t, _ = _run(["fly", str(rocket), "--json", "--no-log"], tmp)
            flights.append(t)
    d, f = statistics.median(designs), statistics.median(flights)
    print(f"gncsim design ({summary['segments']} segments, {len(summary['breakpoints'])} breakpoints"
          f"{', plots' if args.plots else ''}): median {d:.2f} s "
          f"over {args.repeat} processes (target 60 s)")
    print(f"  of which IPOPT {summary['solve_time_s']:.2f} s in {summary['iterations']} iterations; "
          f"stages {', '.join(f'{k} {v:.2f} s' for k, v in summary['timings_s'].items())}")
    print(f"  forward integration of the optimal control: {summary['forward_integration_max_error']:.4f} state "
          f"scales; largest defect {summary['max_defect']:.1e}")
    print(f"gncsim fly, same file, same run: median {f:.2f} s; design / fly = {d / f:.1f}")


if __name__ == "__main__":
    main()
