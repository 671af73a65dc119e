"""Start-up of the whole process ``gncsim fly rockets/calisto.yaml --json --no-log``.

Prints, as medians of alternated runs in this session (compiled code cached):

* the bare interpreter ``python -c pass``, ``python -c "import numba"``, and the process;
* with ``--before DIR``, the same process with the ``gncsim`` of another checkout
  (for example the main branch) first on ``PYTHONPATH``, run alternately with this one;
* which heavy packages the process loaded (none of scipy's own users, pyarrow,
  matplotlib, rich, dask or xarray should load for this command; numba itself imports
  ``scipy.linalg`` to find a BLAS when its compiler context starts);
* the compiled entry points the flight loaded from numba's cache, and their signatures;
* the apogee and landing point of both, and their change (start-up work must not change results).

Run: ``python benchmarks/startup.py [--runs 9] [--before /path/to/other/checkout]``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ROCKET = ROOT / "rockets" / "calisto.yaml"
HEAVY = ("scipy", "pyarrow", "matplotlib", "rich", "dask", "xarray", "pandas", "pydantic", "typer", "yaml")

PROBE = """
import json, sys
from numba.core.registry import CPUDispatcher
from gncsim.cli import main
sys.argv = ["gncsim", "fly", {rocket!r}, "--json", "--no-log"]
try:
    main()
except SystemExit:
    pass
loaded = {{}}
for name, mod in list(sys.modules.items()):
    if name.startswith("gncsim") and mod is not None:
        for key, obj in vars(mod).items():
            if isinstance(obj, CPUDispatcher) and obj.__module__ == name and obj.signatures:
                loaded[name + "." + key] = len(obj.signatures)
heavy = sorted({{n.split(".")[0] for n in sys.modules}} & set({heavy!r}))
sys.stderr.write("PROBE " + json.dumps({{"loaded": loaded, "heavy": heavy}}) + "\\n")
"""


def env_for(root: Path) -> dict:
    """The environment that makes ``root``'s ``gncsim`` the one imported."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(root)
    return env


def run(cmd, env) -> tuple[float, subprocess.CompletedProcess]:
    t0 = time.perf_counter()
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=ROOT)
    dt = time.perf_counter() - t0
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(map(str, cmd))} failed: {done.stderr[-2000:]}")
    return dt, done


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=9, help="alternated runs of each (median; at least 7)")
    ap.add_argument("--before", type=Path, help="another checkout to compare with (its gncsim on PYTHONPATH)")
    args = ap.parse_args()
    py = sys.executable
    fly = [py, "-m", "gncsim.cli", "fly", str(ROCKET), "--json", "--no-log"]
    variants = {"this checkout": env_for(ROOT)}
    if args.before is not None:
        variants["before (" + str(args.before) + ")"] = env_for(args.before.resolve())
    for env in variants.values():  # warm the caches (numba's cache is per source file)
        run(fly, env)
    times = {name: [] for name in ["python -c pass", "python -c 'import numba'", *variants]}
    outputs = {}
    for _ in range(max(args.runs, 7)):
        times["python -c pass"].append(run([py, "-c", "pass"], env_for(ROOT))[0])
        times["python -c 'import numba'"].append(run([py, "-c", "import numba"], env_for(ROOT))[0])
        for name, env in variants.items():
            dt, done = run(fly, env)
            times[name].append(dt)
            outputs[name] = json.loads(done.stdout)
    print(f"whole process, medians of {max(args.runs, 7)} alternated runs (s):")
    base = statistics.median(times["python -c pass"])
    for name, ts in times.items():
        med = statistics.median(ts)
        print(f"  {name:48s} {med:6.3f}  ({med / base:4.1f}x bare python; min {min(ts):.3f}, max {max(ts):.3f})")
    for name, env in variants.items():
        done = subprocess.run([py, "-c", PROBE.format(rocket=str(ROCKET), heavy=HEAVY)], env=env,
                              capture_output=True, text=True, cwd=ROOT)
        line = [ln for ln in done.stderr.splitlines() if ln.startswith("PROBE ")]
        probe = json.loads(line[-1][6:]) if line else {"loaded": "?", "heavy": "?"}
        print(f"{name}: packages loaded {probe['heavy']}; compiled entry points loaded {probe['loaded']}")
    names = list(variants)
    ref = outputs[names[-1]]
    print("results (change against the last one listed):")
    for key in ("apogee_m", "landing_east_m", "landing_north_m"):
        vals = "  ".join(f"{outputs[n][key]:12.4f}" for n in names)
        print(f"  {key:16s} {vals}  change {outputs[names[0]][key] - ref[key]:+.1e}")


if __name__ == "__main__":
    main()
