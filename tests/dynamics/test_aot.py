"""The plant compiled ahead of time flies the JIT's flights bit for bit, is rebuilt for edited sources, and
falls back to the JIT, saying so once, whenever it cannot be had."""

from __future__ import annotations

import importlib.util
import json
import os
import shutil
import subprocess
import sys
from collections import namedtuple
from pathlib import Path

import numpy as np
import pytest

from gncsim.build import build_plant, load_model
from gncsim.dynamics import aot, cache
from gncsim.dynamics import kernel as K
from gncsim.dynamics import layout as L
from gncsim.flight.passive import fly_passive
from gncsim.flight.simulation import simulate

ROOT = Path(__file__).resolve().parents[2]
ROCKETS = ROOT / "rockets"
#: Passive flights of different physics: ISA and no wind; ERA5 weather; fins with cant and tabs; a gimbal.
FLIGHTS = ["calisto", "ndrt_2020", "bella_lui_2020", "fin_tabs_114in"]
COMPILER = aot._c_compiler() is not None
#: What a build needs besides the compiler (numba.pycc builds with setuptools).
BUILDABLE = COMPILER and importlib.util.find_spec("setuptools") is not None


def _arguments(plant):
    """The arguments of the one ``advance`` call of a passive flight of ``plant`` (as ``fly_passive`` makes them)."""
    states, phases, aux, events = plant.initial_state()
    n = plant.n
    log = np.zeros((n, 8, L.N_LOG))
    return (300.0, states, phases, aux, events, plant.params, plant.tables, np.zeros((n, max(plant.n_fins, 1))),
            np.zeros((n, 6)), log, np.zeros(n, dtype=np.int64), 0.05)


@pytest.fixture(scope="module")
def calisto_plant():
    return build_plant(load_model(ROCKETS / "calisto.yaml"))


@pytest.fixture(autouse=True)
def _fresh_process_state(monkeypatch):
    """Each test finds its modules itself (no module loaded by an earlier test), with the AOT path on."""
    monkeypatch.setattr(aot, "_loaded", {})
    monkeypatch.setattr(aot, "_modules", {})
    monkeypatch.setattr(aot, "_filters", {})
    monkeypatch.delenv(aot.ENV_SWITCH, raising=False)


def _same_batch(a, b):
    for name in ("states", "phases", "events", "log", "log_rows"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.shape == y.shape, name
        assert x.tobytes() == y.tobytes(), f"{name} differs"


# ----------------------------------------------------------------------------------------- argument types

Pair = namedtuple("Pair", "a b")


@pytest.mark.parametrize("value, why", [
    (np.zeros((3, 4), order="F"), "Fortran order"),
    (np.zeros((4, 4))[:, ::2], "a strided view"),
    (np.zeros(3, dtype=np.float32), "float32"),
    (np.zeros(3, dtype=np.int32), "int32"),
    (True, "a bool"),
    ("text", "a string"),
    ((np.zeros(2), np.zeros(2)), "a plain tuple"),
    (Pair(np.zeros(2), np.zeros((2, 2), order="F")), "a named tuple holding a Fortran array"),
])
def test_arguments_the_module_is_not_compiled_for_are_refused(value, why):
    assert aot.argument_spec((1.0, value)) is None, why


def test_the_spec_records_what_numbas_type_depends_on():
    ro = np.zeros((2, 3))
    ro.setflags(write=False)
    spec = aot.argument_spec((1.0, 2, np.zeros(3, dtype=np.int64), ro, Pair(np.zeros(1), 0.5)))
    assert spec == ["f8", "i8", ["array", "<i8", 1, True], ["array", "<f8", 2, False],
                    ["tuple", f"{__name__}:Pair", [["array", "<f8", 1, True], "f8"]]]
    json.dumps(spec)  # it travels to the builder as JSON


def test_the_builder_rebuilds_arguments_of_the_same_numba_types(calisto_plant):
    numba = pytest.importorskip("numba")
    from gncsim.dynamics.aot_build import example_arguments

    args = _arguments(calisto_plant)
    for real, example in zip(args, example_arguments(aot.argument_spec(args))):
        assert numba.typeof(example) == numba.typeof(real)


# --------------------------------------------------------------------------------------------------- key

def test_editing_a_compiled_source_changes_the_module_name(two_compiled_sources, calisto_plant):
    files = two_compiled_sources
    spec = aot.argument_spec(_arguments(calisto_plant))
    before = aot.module_name(spec)
    files[1].write_text("# forces.py, edited\n")
    after = aot.module_name(spec)
    assert before.split("_")[1] != after.split("_")[1]
    assert before.split("_")[2] == after.split("_")[2]  # the rest of the key is unchanged


def test_other_argument_types_get_another_module(calisto_plant):
    args = list(_arguments(calisto_plant))
    spec = aot.argument_spec(args)
    ro = args[1].copy()
    ro.setflags(write=False)
    args[1] = ro
    other = aot.argument_spec(args)
    assert aot.module_name(spec).split("_")[1] == aot.module_name(other).split("_")[1]
    assert aot.module_name(spec) != aot.module_name(other)


def test_the_loader_is_not_part_of_the_compiled_sources_key():
    names = {p.name for p in cache.COMPILED_SOURCES}
    assert "aot.py" not in names and {"aot_build.py", "kernel.py", "truth.py"} <= names


# ------------------------------------------------------------------------------------------ fallback

def _no_compiler(monkeypatch, folder):
    monkeypatch.setenv("CC", str(folder / "no-such-cc"))


def _builder_fails(monkeypatch, folder):
    def run(*a, **k):
        return subprocess.CompletedProcess(a, 1, "", "Traceback (most recent call last):\n  ...\n"
                                                      "distutils.errors.CompileError: command 'gcc' failed\n")
    monkeypatch.setattr(aot.subprocess, "run", run)


def _builder_hangs(monkeypatch, folder):
    def run(*a, **k):
        raise subprocess.TimeoutExpired(a, k.get("timeout"))
    monkeypatch.setattr(aot.subprocess, "run", run)


def _builder_writes_nothing(monkeypatch, folder):
    monkeypatch.setattr(aot.subprocess, "run", lambda *a, **k: subprocess.CompletedProcess(a, 0, "", ""))


def _no_setuptools(monkeypatch, folder):
    real = aot.importlib.util.find_spec
    monkeypatch.setattr(aot.importlib.util, "find_spec", lambda name, *a: None if name == "setuptools" else real(name, *a))


FAILURES = {
    "no C compiler": (_no_compiler, "no C compiler"),
    "the compiler fails": (_builder_fails, "CompileError: command 'gcc' failed"),
    "the build hangs": (_builder_hangs, "took more than"),
    "the build writes no module": (_builder_writes_nothing, "exit status 0"),
    "no setuptools": (_no_setuptools, "setuptools"),
}


@pytest.mark.parametrize("failure", list(FAILURES))
def test_a_failed_build_falls_back_to_the_jit_and_says_so_once(failure, tmp_path, monkeypatch, capsys, calisto_plant):
    make, reason = FAILURES[failure]
    needs = {"no C compiler": True, "no setuptools": COMPILER}.get(failure, BUILDABLE)
    if not needs:
        pytest.skip("no C compiler or no setuptools: the build stops before the step this case breaks")
    make(monkeypatch, tmp_path)
    args = _arguments(calisto_plant)
    assert aot.advance_function(args, directory=tmp_path) is K.advance
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "could not be compiled ahead of time" in err and reason in err
    name = aot.module_name(aot.argument_spec(args))
    assert "JIT" in err and f"delete {tmp_path / (name + '.failed')} to try again" in err
    assert reason in (tmp_path / (name + ".failed")).read_text()
    assert not list(tmp_path.glob("*.so")) and not [p for p in tmp_path.iterdir() if p.is_dir()]
    # said once: the next flight goes straight to the JIT
    assert aot.advance_function(args, directory=tmp_path) is K.advance
    assert capsys.readouterr().err == ""


def test_an_unwritable_folder_falls_back_to_the_jit(tmp_path, capsys, calisto_plant):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder\n")
    assert aot.advance_function(_arguments(calisto_plant), directory=blocker / "modules") is K.advance
    err = capsys.readouterr().err
    assert "not writable" in err and f"{aot.ENV_SWITCH}=0 skips the attempt" in err


def test_a_module_that_does_not_load_falls_back_to_the_jit_once(tmp_path, capsys, calisto_plant):
    args = _arguments(calisto_plant)
    name = aot.module_name(aot.argument_spec(args))
    (tmp_path / (name + aot._SUFFIX)).write_bytes(b"not a shared object")
    assert aot.advance_function(args, directory=tmp_path) is K.advance
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "does not load" in err
    assert aot.advance_function(args, directory=tmp_path) is K.advance
    assert capsys.readouterr().err == ""


def test_arguments_of_another_layout_take_the_jit_silently(tmp_path, capsys, calisto_plant):
    args = list(_arguments(calisto_plant))
    args[9] = np.asfortranarray(args[9])  # the log buffer (1, 8, N_LOG)
    assert not args[9].flags.c_contiguous
    assert aot.advance_function(tuple(args), directory=tmp_path) is K.advance
    assert capsys.readouterr().err == "" and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("value", ["0", "off", "no", "false", "OFF"])
def test_the_switch_takes_the_jit(value, tmp_path, monkeypatch, calisto_plant):
    monkeypatch.setenv(aot.ENV_SWITCH, value)
    assert aot.advance_function(_arguments(calisto_plant), directory=tmp_path) is K.advance
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("name", FLIGHTS)
def test_the_jit_fallback_flies_what_simulate_flies(name, monkeypatch):
    """``fly_passive`` (here on the JIT) allocates and flies exactly as ``simulate`` without flight software."""
    monkeypatch.setenv(aot.ENV_SWITCH, "0")
    model = load_model(ROCKETS / f"{name}.yaml")
    _same_batch(fly_passive(build_plant(model)), simulate(build_plant(model), None))
    _same_batch(fly_passive(build_plant(model), log=False), simulate(build_plant(model), None, log=False))


def test_fly_passive_refuses_flight_software(calisto_plant):
    with pytest.raises(ValueError, match="simulate"):
        fly_passive(calisto_plant, object())


def test_without_build_a_missing_module_takes_the_jit_silently_and_builds_nothing(tmp_path, capsys, monkeypatch,
                                                                                  calisto_plant):
    def no_build(*a, **k):
        raise AssertionError("a worker must not build the module")

    monkeypatch.setattr(aot, "build_module", no_build)
    aot._loaded.clear()
    assert aot.advance_function(_arguments(calisto_plant), directory=tmp_path, build=False) is K.advance
    assert list(tmp_path.iterdir()) == [] and capsys.readouterr().err == ""


# ------------------------------------------------------------------------------- the compiled module

@pytest.fixture(scope="module")
def built(tmp_path_factory, calisto_plant):
    """A folder holding the module for Calisto's argument types, built once."""
    if not BUILDABLE:
        pytest.skip("no C compiler or no setuptools: the module cannot be built here")
    folder = tmp_path_factory.mktemp("aot")
    aot._loaded.clear()
    fn = aot.advance_function(_arguments(calisto_plant), directory=folder)
    assert fn is not K.advance, "the module was not built"
    return folder


@pytest.mark.slow
@pytest.mark.parametrize("name", FLIGHTS)
def test_the_compiled_module_flies_the_jits_flight_bit_for_bit(name, built, monkeypatch):
    monkeypatch.setenv(aot.ENV_DIR, str(built))
    model = load_model(ROCKETS / f"{name}.yaml")
    plant = build_plant(model)
    assert aot.advance_function(_arguments(plant)) is not K.advance
    a, b = fly_passive(plant), simulate(build_plant(model), None)
    _same_batch(a, b)
    assert json.dumps(a.summary(), default=float) == json.dumps(b.summary(), default=float)
    assert len(list(built.glob("*" + aot._SUFFIX))) == 1  # every flight took the same module


@pytest.mark.slow
def test_a_monte_carlo_batch_flies_the_built_module_without_building(built, monkeypatch):
    from gncsim.dispersion.batch import evaluate_batch
    from gncsim.dispersion.runner import design
    from gncsim.dispersion.study import load_study

    study = load_study(ROCKETS / "calisto_montecarlo.yaml")
    values, seeds = design(study, 6, 3)
    monkeypatch.setenv(aot.ENV_SWITCH, "0")
    jit = evaluate_batch(study, np.arange(6), values, seeds)
    monkeypatch.delenv(aot.ENV_SWITCH)
    monkeypatch.setenv(aot.ENV_DIR, str(built))
    taken = []
    real = aot.advance_function

    def spy(args, directory=None, build=True):
        fn = real(args, directory, build)
        taken.append((build, fn is not K.advance))
        return fn

    monkeypatch.setattr("gncsim.flight.passive.advance_function", spy)
    compiled = evaluate_batch(study, np.arange(6), values, seeds)
    assert taken and all(t == (False, True) for t in taken)  # the built module, never a build
    for key in jit:
        np.testing.assert_array_equal(np.asarray(compiled[key]), np.asarray(jit[key]), err_msg=key)


@pytest.mark.slow
def test_the_compiled_module_flies_a_batch_of_different_flights_bit_for_bit(built, monkeypatch):
    """Five flights in one batch, each with its own wind, thrust, mass and drag (as a Monte Carlo batch)."""
    from dataclasses import replace

    from gncsim.flight.plant import Plant

    monkeypatch.setenv(aot.ENV_DIR, str(built))
    model = load_model(ROCKETS / "calisto.yaml")
    template = Plant.from_model(model, 5)
    params = template.params.copy()
    rng = np.random.default_rng(7)
    for name, sd in (("wind_u0", 3.0), ("thrust_scale", 0.03), ("m_dry", 0.2), ("k_ca", 0.05)):
        j = L.param_index(name)
        params[:, j] = params[:, j] + sd * rng.standard_normal(5) * (1.0 if name == "wind_u0" else params[:, j])
    plant = replace(template, params=np.ascontiguousarray(params))
    assert aot.advance_function(_arguments(plant)) is not K.advance
    a, b = fly_passive(plant), simulate(plant, None)
    _same_batch(a, b)
    assert len(set(a.events[:, L.E_APOGEE_ALTITUDE])) == 5  # five different flights


@pytest.mark.slow
def test_a_stale_module_is_rebuilt_and_removed(built, tmp_path, monkeypatch, calisto_plant):
    old = next(built.glob("*" + aot._SUFFIX))
    shutil.copy2(old, tmp_path / old.name)
    args = _arguments(calisto_plant)
    assert aot.advance_function(args, directory=tmp_path) is not K.advance  # the copy loads
    aot._loaded.clear()
    monkeypatch.setattr(aot, "sources_digest", lambda: "e" * 64)  # a compiled source was edited
    fn = aot.advance_function(args, directory=tmp_path)
    assert fn is not K.advance
    modules = sorted(p.name for p in tmp_path.glob("*" + aot._SUFFIX))
    assert modules == [aot.module_name(aot.argument_spec(args)) + aot._SUFFIX] and "eeeeeeee" in modules[0]
    a = fly_passive(calisto_plant)
    b = simulate(calisto_plant, None)
    _same_batch(a, b)


def _fly_json(env_extra, cwd):
    env = dict(os.environ, PYTHONPATH=str(ROOT), **env_extra)
    return subprocess.Popen([sys.executable, "-m", "gncsim.cli", "fly", str(ROCKETS / "calisto.yaml"), "--json",
                             "--no-log"], cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


@pytest.mark.slow
def test_two_processes_building_at_once_build_one_module_and_fly_alike(tmp_path):
    if not BUILDABLE:
        pytest.skip("no C compiler or no setuptools: the module cannot be built here")
    folder = tmp_path / "modules"
    procs = [_fly_json({aot.ENV_DIR: str(folder)}, tmp_path) for _ in range(2)]
    outs = [p.communicate(timeout=1200) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], [o[1][-2000:] for o in outs]
    assert outs[0][1] == outs[1][1] == ""  # nothing said: both flew the compiled module
    jit = _fly_json({aot.ENV_SWITCH: "0"}, tmp_path).communicate(timeout=600)
    assert json.loads(outs[0][0]) == json.loads(outs[1][0]) == json.loads(jit[0])
    assert len(list(folder.glob("*" + aot._SUFFIX))) == 1
    assert not [p for p in folder.iterdir() if p.is_dir()] and not list(folder.glob("*.failed"))


def test_the_cli_without_a_compiler_flies_the_same_and_says_why_once(tmp_path):
    env = {aot.ENV_DIR: str(tmp_path / "modules"), "CC": str(tmp_path / "no-such-cc")}
    out, err = _fly_json(env, tmp_path).communicate(timeout=600)
    jit, _ = _fly_json({aot.ENV_SWITCH: "0"}, tmp_path).communicate(timeout=600)
    assert json.loads(out) == json.loads(jit)
    assert err.count("\n") == 1 and "no C compiler" in err
    again, err2 = _fly_json(env, tmp_path).communicate(timeout=600)
    assert json.loads(again) == json.loads(jit) and err2 == ""


# ------------------------------------------------------------------ the turbulence draw's AR(1) filter

def _drives():
    rng = np.random.default_rng(11)
    return [(rng.standard_normal((4002, 3)) * rng.uniform(0.0, 4.0, (4002, 1)), rho) for rho in (0.0, 0.5, 0.9, 0.999)]


@pytest.mark.slow
def test_the_built_modules_ar1_filter_is_the_jits_and_lfilters_bit_for_bit(built):
    from scipy.signal import lfilter

    from gncsim.dynamics.environment import ar1_filter

    fn = aot.ar1_filter_function(built)
    assert fn is not ar1_filter
    for drive, rho in _drives():
        got = fn(drive, rho)
        assert got.tobytes() == ar1_filter(drive, rho).tobytes()
        assert got.tobytes() == lfilter([1.0], [1.0, -rho], drive, axis=0).tobytes()


def test_without_a_module_or_with_the_switch_the_ar1_filter_is_the_jits(tmp_path, monkeypatch):
    from gncsim.dynamics.environment import ar1_filter

    assert aot.ar1_filter_function(tmp_path) is ar1_filter
    assert list(tmp_path.iterdir()) == []  # nothing is built for it
    monkeypatch.setenv(aot.ENV_SWITCH, "0")
    assert aot.ar1_filter_function(tmp_path) is ar1_filter


def test_a_module_of_other_sources_is_not_taken_for_the_ar1_filter(tmp_path):
    from gncsim.dynamics.environment import ar1_filter

    (tmp_path / f"advance_{'0' * 16}_{'1' * 16}{aot._SUFFIX}").write_bytes(b"stale and broken")
    assert aot.ar1_filter_function(tmp_path) is ar1_filter


def test_a_module_that_does_not_load_is_not_taken_for_the_ar1_filter(tmp_path):
    from gncsim.dynamics.environment import ar1_filter

    (tmp_path / f"advance_{cache.sources_digest()[:16]}_{'1' * 16}{aot._SUFFIX}").write_bytes(b"not a shared object")
    assert aot.ar1_filter_function(tmp_path) is ar1_filter


WORKER_PROBE = """
import json, sys
import numpy as np
from gncsim.dispersion.batch import evaluate_batch
from gncsim.dispersion.study import load_study
study = load_study(sys.argv[1])
design = np.load(sys.argv[2])  # a worker is given its samples: it draws no design (scipy.stats.qmc)
cols = evaluate_batch(study, np.arange(4), design["values"], design["seeds"])
assert list(cols["status"]) == ["ok"] * 4, cols["status"]
print(json.dumps(sorted(sys.modules)))
"""


@pytest.mark.slow
def test_a_monte_carlo_batch_on_the_built_module_loads_neither_scipy_nor_numba(built, tmp_path):
    """What a worker imports for a passive batch: the turbulence draw and the flights take the built module and
    no flight software is loaded, so neither ``scipy.signal`` (with ``scipy.stats``) nor numba (with
    ``scipy.linalg``) is, about 0.8 s of each worker's start."""
    from gncsim.dispersion.runner import design
    from gncsim.dispersion.study import load_study

    source = ROCKETS / "calisto_montecarlo.yaml"
    values, seeds = design(load_study(source), 4, 5)
    np.savez(tmp_path / "design.npz", values=values, seeds=seeds)
    env = dict(os.environ, PYTHONPATH=str(ROOT), **{aot.ENV_DIR: str(built)})
    env.pop(aot.ENV_SWITCH, None)
    done = subprocess.run([sys.executable, "-c", WORKER_PROBE, str(source), str(tmp_path / "design.npz")],
                          cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    loaded = json.loads(done.stdout.strip().splitlines()[-1])
    for name in ("scipy.signal", "scipy.stats", "scipy.linalg", "numba"):
        assert not [m for m in loaded if m == name or m.startswith(name + ".")], f"the batch loaded {name}"


def test_the_monte_carlo_driver_builds_the_module_its_workers_look_for(tmp_path, monkeypatch):
    """``prepare_compiled_plant`` builds the module for the argument types of the study's batches (and a worker,
    which never builds, then finds it); with the module there or the switch off it builds nothing."""
    from gncsim.dispersion.batch import evaluate_batch, prepare_compiled_plant
    from gncsim.dispersion.runner import design
    from gncsim.dispersion.study import load_study

    study = load_study(ROCKETS / "calisto_montecarlo.yaml")
    monkeypatch.setenv(aot.ENV_DIR, str(tmp_path))
    built = []

    def build(spec, name, folder):
        built.append(name)
        raise aot.AotUnavailable("not built in this test")

    monkeypatch.setattr(aot, "build_module", build)
    monkeypatch.setenv(aot.ENV_SWITCH, "0")
    prepare_compiled_plant(study)
    assert built == []
    monkeypatch.delenv(aot.ENV_SWITCH)
    prepare_compiled_plant(study)
    assert len(built) == 1
    looked_for = []
    real = aot.advance_function

    def spy(args, directory=None, build=True):
        looked_for.append((aot.module_name(aot.argument_spec(args)), build))
        return real(args, directory, build)

    monkeypatch.setattr("gncsim.flight.passive.advance_function", spy)
    values, seeds = design(study, 5, 2)
    evaluate_batch(study, np.arange(5), values, seeds)
    assert looked_for == [(built[0], False)]


def test_a_rocket_with_flight_software_builds_nothing_for_its_monte_carlo(tmp_path, monkeypatch):
    from gncsim.dispersion.batch import prepare_compiled_plant
    from gncsim.dispersion.study import load_study

    monkeypatch.setenv(aot.ENV_DIR, str(tmp_path))
    monkeypatch.setattr(aot, "build_module", lambda *a: pytest.fail("built a module for flights that take the JIT"))
    prepare_compiled_plant(load_study(ROCKETS / "fin_tabs_114in_ekf_montecarlo.yaml"))
    assert list(tmp_path.iterdir()) == []
