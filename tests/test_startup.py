"""Start-up: each command imports only what it needs.

``gncsim fly FILE --json --no-log`` writes nothing and prints JSON, so the
writers (pyarrow), plotting (matplotlib), the terminal tables (rich), the
distributed runner (dask), the weather readers (xarray), the measured-log
comparison and the flight software must not load; with a C compiler, the plant
compiled ahead of time flies it, so neither numba nor the ``scipy.linalg`` that
numba loads is imported (:mod:`gncsim.dynamics.aot`). The process's JSON must
equal the in-process summary of the same flight (start-up work must not change results).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ROCKET = ROOT / "rockets" / "calisto.yaml"

PROBE = """
import json, sys
from gncsim.cli import main
sys.argv = ["gncsim"] + json.loads(sys.argv[1])
code = 0
try:
    main()
except SystemExit as exc:
    code = exc.code or 0
sys.stderr.write("MODULES " + json.dumps(sorted(sys.modules)) + "\\n")
sys.exit(code)
"""

#: Packages (or gncsim modules) that ``fly --json --no-log`` has no use for.
NOT_NEEDED = ["pyarrow", "matplotlib", "rich", "dask", "distributed", "xarray", "pandas", "jinja2",
              "gncsim.analysis.compare", "gncsim.analysis.measured_log", "gncsim.analysis.plots",
              "gncsim.analysis.report", "gncsim.environment.weather", "gncsim.dispersion", "gncsim.report",
              "gncsim.openrocket", "gncsim.provenance", "gncsim.gnc", "gncsim.flight.truth",
              "gncsim.flight.simulation"]
#: What the plant compiled ahead of time spares it (numba's JIT needs them).
NOT_NEEDED_WITH_AOT = ["numba", "llvmlite", "scipy"]


def run_cli(args, cwd):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    done = subprocess.run([sys.executable, "-c", PROBE, json.dumps(args)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=600)
    lines = [ln for ln in done.stderr.splitlines() if ln.startswith("MODULES ")]
    assert lines, done.stderr[-2000:]
    return done, set(json.loads(lines[-1][len("MODULES "):]))


@pytest.fixture(scope="module")
def fly_json(tmp_path_factory):
    cwd = tmp_path_factory.mktemp("fly")
    done, modules = run_cli(["fly", str(ROCKET), "--json", "--no-log"], cwd)
    assert done.returncode == 0, done.stderr[-2000:]
    return cwd, json.loads(done.stdout), modules


@pytest.mark.parametrize("name", NOT_NEEDED)
def test_fly_json_no_log_does_not_load(fly_json, name):
    _, _, modules = fly_json
    loaded = sorted(m for m in modules if m == name or m.startswith(name + "."))
    assert not loaded, f"`fly --json --no-log` loaded {loaded}"


@pytest.mark.parametrize("name", NOT_NEEDED_WITH_AOT)
def test_fly_json_no_log_with_the_compiled_plant_does_not_load(fly_json, name):
    import importlib.util

    from gncsim.dynamics import aot

    if aot._c_compiler() is None or importlib.util.find_spec("setuptools") is None:
        pytest.skip("no C compiler or no setuptools: the flight takes numba's JIT")
    _, _, modules = fly_json
    loaded = sorted(m for m in modules if m == name or m.startswith(name + "."))
    assert not loaded, f"`fly --json --no-log` loaded {loaded}"


def test_fly_json_no_log_writes_nothing(fly_json):
    cwd, _, _ = fly_json
    assert list(cwd.iterdir()) == []


def test_fly_json_equals_in_process_summary_with_log(fly_json):
    """The flight without the time history gives the summary of the flight with it, key for key."""
    from gncsim.build import build_plant, load_model
    from gncsim.flight.simulation import simulate

    _, printed, _ = fly_json
    model = load_model(ROCKET)
    with_log = json.loads(json.dumps(simulate(build_plant(model)).summary(),
                                     default=float, allow_nan=True))
    assert printed.keys() == with_log.keys()
    for key, value in with_log.items():
        got = printed[key]
        if isinstance(value, float) and math.isnan(value):
            assert got is None, key
        else:
            assert got == value, key


def test_fly_table_still_loads_the_table(tmp_path):
    """Without ``--json`` the table module is loaded (the lazy import is not skipped)."""
    done, modules = run_cli(["fly", str(ROCKET), "--no-log"], tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "gncsim.analysis.report" in modules
    assert "apogee" in done.stdout


@pytest.mark.parametrize("package, names", [
    ("gncsim.analysis", ["compare_flight", "MeasuredLog", "LOG_PRESETS", "parse_column_mapping"]),
    ("gncsim.environment", ["isa", "isa_profile", "AtmosphereProfile", "load_era5", "wind_components"]),
])
def test_lazy_package_names_resolve(package, names):
    import importlib

    pkg = importlib.import_module(package)
    for name in names:
        assert name in pkg.__all__ and name in dir(pkg)
        module = importlib.import_module(f"{package}.{pkg._EXPORTS[name]}")
        assert getattr(pkg, name) is getattr(module, name)
    with pytest.raises(AttributeError):
        getattr(pkg, "no_such_name")
