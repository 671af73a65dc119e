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


def test_killed_worker_loses_nothing(reference, calisto_study, tmp_path, monkeypatch):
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
