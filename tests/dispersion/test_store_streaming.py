"""Results streamed from the part files: the same table as loading every part, one chunk at a time.

The parts are built the way runs build them: batches in completion order, a resumed run's batches
interleaved with the first run's, a sample found twice (kept where first found), and parts whose
``reason`` column is all null (another type) beside parts with text in it.
"""

from __future__ import annotations

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from gncsim.analysis.statistics import summarize
from gncsim.dispersion.store import ParquetColumns, ResultStore

N = 60


def _columns(samples, rng, fail_every=0):
    samples = np.asarray(samples, dtype=np.int64)
    status = np.array(["ok"] * samples.size, dtype=object)
    reason = np.array([None] * samples.size, dtype=object)
    if fail_every:
        bad = samples % fail_every == 0
        status[bad] = "failed"
        reason[bad] = "diverged"
    return {"sample": samples, "k_ca": 1.0 + 0.01 * samples, "status": status, "reason": reason,
            "apogee_m": 3000.0 + rng.standard_normal(samples.size),
            "landing_east_m": rng.standard_normal(samples.size),
            "landing_north_m": 600.0 + rng.standard_normal(samples.size)}


def _store(tmp_path, batches, fail_every=7):
    rng = np.random.default_rng(5)
    store = ResultStore.create(tmp_path / "run", {"n": N, "seed": 1, "parameters": {"k_ca": {}}, "fingerprint": "test"})
    for batch in batches:
        store.write_part(_columns(batch, rng, fail_every))
    return ResultStore.open(tmp_path / "run", check=True)


LAYOUTS = {
    "contiguous, in order": [range(0, 20), range(20, 40), range(40, 60)],
    "completion order": [range(40, 60), range(0, 20), range(20, 40)],
    "resumed, interleaved": [list(range(0, 10)) + list(range(30, 35)), list(range(10, 30)) + list(range(35, 60))],
    "a sample twice": [range(0, 30), range(25, 60)],
    "null reason beside text": [range(1, 7), range(8, 14), range(0, 1), range(7, 8), range(14, 60)],
}


@pytest.mark.parametrize("layout", LAYOUTS, ids=list(LAYOUTS))
@pytest.mark.parametrize("chunk_rows", [1, 7, 8192])
def test_streamed_results_equal_the_loaded_table(tmp_path, layout, chunk_rows):
    store = _store(tmp_path, LAYOUTS[layout])
    whole = store.table()
    chunks = list(store.iter_results(chunk_rows=chunk_rows))
    assert all(c.num_rows <= chunk_rows for c in chunks)
    streamed = pa.concat_tables(chunks)
    assert streamed.schema == whole.schema
    assert streamed.equals(whole)
    assert list(streamed.column("sample").to_numpy()) == sorted(set().union(*map(set, LAYOUTS[layout])))


@pytest.mark.parametrize("layout", LAYOUTS, ids=list(LAYOUTS))
def test_streamed_files_equal_the_files_of_the_loaded_table(tmp_path, layout):
    store = _store(tmp_path, LAYOUTS[layout])
    store.write_results(store.table())
    pq_ref = pq.read_table(store.directory / "results.parquet")
    csv_ref = (store.directory / "results.csv").read_bytes()
    assert store.write_results(chunk_rows=4) is not None
    assert pq.read_table(store.directory / "results.parquet").equals(pq_ref)
    assert (store.directory / "results.csv").read_bytes() == csv_ref


def test_streaming_selected_columns(tmp_path):
    store = _store(tmp_path, LAYOUTS["resumed, interleaved"])
    whole = store.table().select(["sample", "apogee_m"])
    assert pa.concat_tables(store.iter_results(columns=["sample", "apogee_m"], chunk_rows=5)).equals(whole)


def test_no_part_writes_nothing(tmp_path):
    store = ResultStore.create(tmp_path / "run", {"n": N, "seed": 1, "parameters": {"k_ca": {}}, "fingerprint": "test"})
    assert store.write_results() is None
    assert list(store.iter_results()) == []
    assert not (tmp_path / "run" / "results.parquet").exists()


def test_summary_from_columns_read_one_at_a_time_equals_in_memory_summary(tmp_path):
    store = _store(tmp_path, LAYOUTS["resumed, interleaved"])
    store.write_results()
    table = store.table()
    in_memory = {c: table.column(c).to_numpy(zero_copy_only=False) for c in table.column_names}
    lazy = ParquetColumns(store.directory / "results.parquet")
    assert set(lazy) == set(in_memory) and len(lazy) == len(in_memory) and "reason" in lazy
    outcomes = ["apogee_m", "landing_east_m", "landing_north_m"]
    assert summarize(lazy, outcomes) == summarize(in_memory, outcomes)
    assert summarize(lazy, outcomes)["n_failed"] == len([s for s in range(N) if s % 7 == 0])
    with pytest.raises(KeyError):
        lazy["no_such_column"]
