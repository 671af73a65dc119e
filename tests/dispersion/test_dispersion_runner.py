"""Execution: bit-for-bit reproducibility, streaming, resume, Ctrl-C, killed workers, failures."""

import os
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from gncsim.dispersion.batch import evaluate_batch
from gncsim.dispersion.runner import design, run_montecarlo
from gncsim.errors import GncsimInputError

N = 10


def _numeric(table):
    return {c: table.column(c).to_numpy(zero_copy_only=False) for c in table.column_names}


def _same(a, b):
    ta, tb = _numeric(a), _numeric(b)
    assert list(ta) == list(tb)
    for c in ta:
        if ta[c].dtype == object:
            assert list(ta[c]) == list(tb[c]), c
        else:
            assert np.array_equal(ta[c], tb[c], equal_nan=True), c


@pytest.fixture(scope="module")
def reference(calisto_study, tmp_path_factory):
    out = tmp_path_factory.mktemp("ref") / "run"
    return run_montecarlo(calisto_study, N, seed=11, out=out, workers=1, batch_size=3, progress=False)


def test_reference_run_writes_parts_and_tables(reference):
    d = reference.directory
    assert reference.n_done == N and not reference.interrupted
    assert len(list((d / "parts").glob("part-*.parquet"))) == 4       # 3 + 3 + 3 + 1
    table = pq.read_table(d / "results.parquet")
    assert table.num_rows == N and list(table.column("sample").to_numpy()) == list(range(N))
    for col in ("k_ca", "wet_mass", "status", "reason", "apogee_m", "landing_radius_m", "turbulence_seed"):
        assert col in table.column_names
    assert (d / "results.csv").read_text().count("\n") == N + 1
    apogee = table.column("apogee_m").to_numpy()
    assert 3000 < apogee.min() < apogee.max() < 3600
    values, _ = design(reference.study, N, 11)
    assert np.array_equal(table.column("k_ca").to_numpy(), values[:, 0])


def test_same_seed_same_samples_whatever_workers_and_batches(reference, calisto_study, tmp_path):
    other = run_montecarlo(calisto_study, N, seed=11, out=tmp_path / "p", workers=2, batch_size=4, progress=False)
    _same(reference.table, other.table)


def _interrupt_at_six(study, indices, values, seeds):
    if indices[0] >= 6:
        raise KeyboardInterrupt
    return evaluate_batch(study, indices, values, seeds)


def test_ctrl_c_keeps_finished_batches_and_resume_completes(reference, calisto_study, tmp_path):
    out = tmp_path / "run"
    part = run_montecarlo(calisto_study, N, seed=11, out=out, workers=1, batch_size=3, progress=False,
                          task=_interrupt_at_six)
    assert part.interrupted and part.n_done == 6
    assert sorted(pq.read_table(out / "results.parquet").column("sample").to_numpy()) == list(range(6))
    with pytest.raises(GncsimInputError, match="already holds"):
        run_montecarlo(calisto_study, N, seed=11, out=out, workers=1, progress=False)
    with pytest.raises(GncsimInputError, match="seed = 11, not 12"):
        run_montecarlo(calisto_study, seed=12, resume=out, workers=1, progress=False)
    done = run_montecarlo(calisto_study, resume=out, workers=1, batch_size=2, progress=False)
    assert done.n_computed == 4 and not done.interrupted
    _same(reference.table, done.table)


def _die_once(study, indices, values, seeds):
    marker = Path(os.environ["GNCSIM_TEST_KILL_MARKER"])
    if 3 in list(indices) and not marker.exists():
        marker.write_text("killed")
        os._exit(1)
    return evaluate_batch(study, indices, values, seeds)


def _start_method(monkeypatch, method):
    import multiprocessing as mp

    import gncsim.dispersion.runner as runner

    if method not in mp.get_all_start_methods():
        pytest.skip(f"no {method} start method here")
    monkeypatch.setattr(runner, "worker_context", lambda: mp.get_context(method))


@pytest.mark.parametrize("method", ["fork", "spawn"])
def test_killed_worker_loses_nothing(method, reference, calisto_study, tmp_path, monkeypatch):
    """Whether the first pool's workers were forked or spawned, a dead worker's batch runs again in a new pool."""
    _start_method(monkeypatch, method)
    monkeypatch.setenv("GNCSIM_TEST_KILL_MARKER", str(tmp_path / "marker"))
    run = run_montecarlo(calisto_study, N, seed=11, out=tmp_path / "k", workers=2, batch_size=2, progress=False,
                         task=_die_once)
    assert (tmp_path / "marker").exists()
    _same(reference.table, run.table)


def test_dask_local_cluster_on_loopback(reference, calisto_study, tmp_path):
    pytest.importorskip("dask.distributed")
    run = run_montecarlo(calisto_study, N, seed=11, out=tmp_path / "d", workers=2, dask="local", batch_size=3,
                         progress=False)
    _same(reference.table, run.table)


def test_a_local_run_prepares_the_compiled_plant_before_its_workers_start(calisto_study, tmp_path, monkeypatch):
    """The driver builds the plant compiled ahead of time (``prepare_compiled_plant``) once, before any batch;
    a resumed run with nothing left to fly does not."""
    import gncsim.dispersion.runner as runner

    events = []
    monkeypatch.setattr(runner, "prepare_compiled_plant", lambda study: events.append("prepare"))
    real = runner.run_batches

    def batches(*a, **k):
        events.append("batches")
        yield from real(*a, **k)

    monkeypatch.setattr(runner, "run_batches", batches)
    run = run_montecarlo(calisto_study, 4, seed=3, out=tmp_path / "run", workers=1, progress=False)
    assert events == ["prepare", "batches"] and run.n_done == 4
    events.clear()
    run_montecarlo(calisto_study, resume=tmp_path / "run", workers=1, progress=False)
    assert "prepare" not in events


@pytest.mark.parametrize("method", ["fork", "spawn"])
def test_forked_and_spawned_workers_fly_the_same_samples(method, reference, calisto_study, tmp_path, monkeypatch):
    _start_method(monkeypatch, method)
    run = run_montecarlo(calisto_study, N, seed=11, out=tmp_path / method, workers=2, batch_size=2, progress=False)
    _same(reference.table, run.table)


THREAD_PROBE = """
import threading
from gncsim.dispersion.runner import worker_context
methods = [worker_context().get_start_method()]
release = threading.Event()
other = threading.Thread(target=release.wait)
other.start()
methods.append(worker_context().get_start_method())
release.set()
other.join()
methods.append(worker_context().get_start_method())
print(" ".join(methods))
"""


def test_workers_are_forked_only_from_a_process_without_other_threads(tmp_path):
    """In a fresh process (this one may run other threads, a Dask cluster's): fork, spawn while a thread runs, fork."""
    import subprocess
    import sys

    if not sys.platform.startswith("linux"):
        pytest.skip("fork is taken on Linux only")
    root = Path(__file__).resolve().parents[2]
    done = subprocess.run([sys.executable, "-c", THREAD_PROBE], cwd=tmp_path, capture_output=True, text=True,
                          env=dict(os.environ, PYTHONPATH=str(root)), timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.split() == ["fork", "spawn", "fork"]


def test_the_run_starts_its_pool_before_its_progress_bar(calisto_study, tmp_path, monkeypatch):
    """The pool is started (and so can be forked) before the progress bar's thread exists."""
    import gncsim.dispersion.runner as runner

    events = []
    real_pool, real_progress = runner.start_pool, runner._progress

    def pool(study, workers):
        events.append(("pool", workers))
        return real_pool(study, workers)

    def progress(enabled):
        events.append(("progress", enabled))
        return real_progress(enabled)

    monkeypatch.setattr(runner, "start_pool", pool)
    monkeypatch.setattr(runner, "_progress", progress)
    run = run_montecarlo(calisto_study, 8, seed=4, out=tmp_path / "run", workers=2, batch_size=2, progress=True)
    assert events == [("pool", 2), ("progress", True)] and run.n_done == 8
