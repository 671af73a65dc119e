"""Start-up of the whole process ``gncsim fly rockets/calisto.yaml --json --no-log``.

Prints, as medians of alternated runs in this session (compiled code cached):

* the bare interpreter ``python -c pass``, ``python -c "import numba"``, and the process;
* the same process on numba's JIT (``GNCSIM_AOT=0``: the plant not compiled ahead of time,
  :mod:`gncsim.dynamics.aot`), run alternately with it;
* with ``--before DIR``, the same process with the ``gncsim`` of another checkout
  (for example the main branch) first on ``PYTHONPATH``, run alternately with this one;
* with ``--rocketpy PYTHON`` (an interpreter with RocketPy 1.13), the RocketPy script of the same
  flight (``benchmarks/rocketpy_calisto.py --once``), alternated too, and every process's ratio to it;
* which heavy packages the process loaded (none of scipy, numba, pyarrow, matplotlib, rich, dask
  or xarray should load for this command when the plant's module is compiled ahead of time);
* whether the flight took the compiled module, or else the JIT entry points it loaded from
  numba's cache, and their signatures;
* the apogee and landing point of each, and their change (start-up work must not change results).

Run: ``python benchmarks/startup.py [--runs 9] [--before /path/to/other/checkout] [--rocketpy /tmp/rp/bin/python]``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ROCKET = ROOT / "rockets" / "calisto.yaml"
HEAVY = ("numba", "llvmlite", "scipy", "pyarrow", "matplotlib", "rich", "dask", "xarray", "pandas", "pydantic",
         "typer", "yaml")

PROBE = """
import json, sys
from gncsim.cli import main
sys.argv = ["gncsim", "fly", {rocket!r}, "--json", "--no-log"]
try:
    main()
except SystemExit:
    pass
heavy = sorted({{n.split(".")[0] for n in sys.modules}} & set({heavy!r}))
aot = sys.modules.get("gncsim.dynamics.aot")
compiled = sorted(k.rsplit("/", 1)[-1] for k in getattr(aot, "_loaded", {{}}))
loaded = {{}}
if "numba" in sys.modules:
    from numba.core.registry import CPUDispatcher
    for name, mod in list(sys.modules.items()):
        if name.startswith("gncsim") and mod is not None:
            for key, obj in vars(mod).items():
                if isinstance(obj, CPUDispatcher) and obj.__module__ == name and obj.signatures:
                    loaded[name + "." + key] = len(obj.signatures)
sys.stderr.write("PROBE " + json.dumps({{"loaded": loaded, "heavy": heavy, "compiled": compiled}}) + "\\n")
"""


def env_for(root: Path, **extra) -> dict:
    """The environment that makes ``root``'s ``gncsim`` the one imported (plus ``extra`` variables)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(root)
    env.update(extra)
    return env


def run(cmd, env) -> tuple[float, subprocess.CompletedProcess]:
    """Time ``cmd`` in the checkout its ``PYTHONPATH`` names (``python -m`` puts the working folder first)."""
    t0 = time.perf_counter()
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=env.get("PYTHONPATH", ROOT))
    dt = time.perf_counter() - t0
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(map(str, cmd))} failed: {done.stderr[-2000:]}")
    return dt, done


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=9, help="alternated runs of each (median; at least 7)")
    ap.add_argument("--before", type=Path, help="another checkout to compare with (its gncsim on PYTHONPATH)")
    ap.add_argument("--rocketpy", help="an interpreter with RocketPy 1.13, to time its script of the same flight")
    args = ap.parse_args()
    py = sys.executable
    fly = [py, "-m", "gncsim.cli", "fly", str(ROCKET), "--json", "--no-log"]
    variants = {"this checkout": env_for(ROOT),
                "this checkout on numba's JIT (GNCSIM_AOT=0)": env_for(ROOT, GNCSIM_AOT="0")}
    if args.before is not None:
        variants["before (" + str(args.before) + ")"] = env_for(args.before.resolve())
    for env in variants.values():  # warm the caches (numba's, and the compiled module)
        run(fly, env)
    rocketpy = [args.rocketpy, str(ROOT / "benchmarks" / "rocketpy_calisto.py"), "--once"] if args.rocketpy else None
    rp_name = "RocketPy 1.13 script of the same flight"
    names = ["python -c pass", "python -c 'import numba'", *variants] + ([rp_name] if rocketpy else [])
    times = {name: [] for name in names}
    outputs = {}
    print(f"{platform.machine()}, {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at the start")
    for _ in range(max(args.runs, 7)):
        times["python -c pass"].append(run([py, "-c", "pass"], env_for(ROOT))[0])
        times["python -c 'import numba'"].append(run([py, "-c", "import numba"], env_for(ROOT))[0])
        for name, env in variants.items():
            dt, done = run(fly, env)
            times[name].append(dt)
            outputs[name] = json.loads(done.stdout)
        if rocketpy:
            times[rp_name].append(run(rocketpy, dict(os.environ))[0])
    print(f"whole process, medians of {max(args.runs, 7)} alternated runs (s):")
    base = statistics.median(times["python -c pass"])
    rp = statistics.median(times[rp_name]) if rocketpy else None
    for name, ts in times.items():
        med = statistics.median(ts)
        ratio = f"; {med / rp:.3f} of RocketPy's" if rp and name in variants else ""
        print(f"  {name:48s} {med:6.3f}  ({med / base:4.1f}x bare python; min {min(ts):.3f}, max {max(ts):.3f}{ratio})")
    print(f"load average {os.getloadavg()[0]:.1f} at the end")
    for name, env in variants.items():
        done = subprocess.run([py, "-c", PROBE.format(rocket=str(ROCKET), heavy=HEAVY)], env=env,
                              capture_output=True, text=True, cwd=env["PYTHONPATH"])
        line = [ln for ln in done.stderr.splitlines() if ln.startswith("PROBE ")]
        probe = json.loads(line[-1][6:]) if line else {"loaded": "?", "heavy": "?", "compiled": "?"}
        how = (f"the plant compiled ahead of time ({', '.join(probe['compiled'])})" if probe.get("compiled")
               else f"numba's JIT, entry points loaded {probe['loaded']}")
        print(f"{name}: packages loaded {probe['heavy']}; flew with {how}")
    names = list(variants)
    ref = outputs[names[-1]]
    print("results (change against the last one listed):")
    for key in ("apogee_m", "landing_east_m", "landing_north_m"):
        vals = "  ".join(f"{outputs[n][key]:12.4f}" for n in names)
        changes = "  ".join(f"{outputs[n][key] - ref[key]:+.1e}" for n in names[:-1])
        print(f"  {key:16s} {vals}  change {changes}")


if __name__ == "__main__":
    main()
