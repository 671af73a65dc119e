"""The run folder: nothing written before the first batch, damaged folders refused on --resume."""

from __future__ import annotations

import json
import shutil
import time

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from process_helpers import closed_loopback_port

from gncsim.dispersion.batch import evaluate_batch
from gncsim.dispersion.runner import run_montecarlo
from gncsim.dispersion.store import MAX_MANIFEST_BYTES
from gncsim.errors import GncsimInputError

N = 6


def _must_not_run(study, indices, values, seeds):
    raise AssertionError("a sample ran although the run folder should have been refused")


def _ctrl_c(study, indices, values, seeds):
    raise KeyboardInterrupt


def _files(folder):
    return {str(p.relative_to(folder)): (p.stat().st_size, p.stat().st_mtime_ns) if p.is_file() else "folder"
            for p in folder.rglob("*")} if folder.exists() else None


@pytest.fixture(scope="module")
def finished(calisto_study, tmp_path_factory):
    out = tmp_path_factory.mktemp("finished") / "run"
    return run_montecarlo(calisto_study, N, seed=3, out=out, workers=1, batch_size=2, progress=False)


@pytest.fixture
def copy(finished, tmp_path):
    """A copy of the finished run folder, without its results (as a killed run leaves it)."""
    dst = tmp_path / "run"
    shutil.copytree(finished.directory, dst)
    for name in ("results.parquet", "results.csv"):
        (dst / name).unlink()
    return dst


def _manifest(copy) -> dict:
    return json.loads((copy / "manifest.json").read_text())


def _set(key, value):
    def edit(copy):
        m = _manifest(copy)
        m[key] = value
        (copy / "manifest.json").write_text(json.dumps(m))
    return edit


def _drop(key):
    def edit(copy):
        m = _manifest(copy)
        del m[key]
        (copy / "manifest.json").write_text(json.dumps(m))
    return edit


def _text(data: bytes):
    def edit(copy):
        (copy / "manifest.json").write_bytes(data)
    return edit


def _truncated_manifest(copy):
    p = copy / "manifest.json"
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])


MANIFEST_DAMAGE = {
    "empty": (_text(b""), "not valid JSON"),
    "truncated": (_truncated_manifest, "not valid JSON"),
    "binary": (_text(b"\xff\xfe\x00garbage"), "not UTF-8"),
    "a list": (_text(b"[1, 2, 3]"), "not a JSON object"),
    "null": (_text(b"null"), "not a JSON object"),
    "deeply nested": (_text(b"[" * 100_000 + b"]" * 100_000), "nested too deeply"),
    "too large": (_text(b" " * (MAX_MANIFEST_BYTES + 1) + b"{}"), f"{MAX_MANIFEST_BYTES:,} bytes"),
    "other format": (_set("format", "something-else"), "unknown run format"),
    "no format": (_drop("format"), "unknown run format"),
    "no n": (_drop("n"), "n must be a whole number from 1 to 1,000,000"),
    "n text": (_set("n", "six"), "n must be"),
    "n float": (_set("n", 6.5), "n must be"),
    "n bool": (_set("n", True), "n must be"),
    "n zero": (_set("n", 0), "n must be"),
    "n huge": (_set("n", 10**12), "n must be"),
    "no seed": (_drop("seed"), "seed must be"),
    "seed negative": (_set("seed", -1), "seed must be"),
    "seed huge": (_set("seed", 2**64), "seed must be"),
    "no fingerprint": (_drop("fingerprint"), "fingerprint"),
    "parameters a list": (_set("parameters", ["k_ca"]), "parameters"),
    "other fingerprint": (_set("fingerprint", "0123456789abcdef"), "another rocket or other dispersions"),
}


def _first_part(copy):
    return sorted((copy / "parts").glob("part-*.parquet"))[0]


def _part_bytes(data: bytes):
    def edit(copy):
        _first_part(copy).write_bytes(data)
    return edit


def _truncated_part(copy):
    p = _first_part(copy)
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])


def _flipped_footer(copy):
    p = _first_part(copy)
    data = bytearray(p.read_bytes())
    data[-12:-4] = b"\x00" * 8
    p.write_bytes(bytes(data))


def _table_edit(fn):
    def edit(copy):
        p = _first_part(copy)
        pq.write_table(fn(pq.read_table(p)), p)
    return edit


def _replace(name, array):
    return _table_edit(lambda t: t.set_column(t.column_names.index(name), name, array(t)))


PART_DAMAGE = {
    "empty": (_part_bytes(b""), "not readable as Parquet"),
    "truncated": (_truncated_part, "not readable as Parquet"),
    "footer zeroed": (_flipped_footer, "not readable as Parquet"),
    "text": (_part_bytes(b"sample,status\n0,ok\n"), "not readable as Parquet"),
    "no sample column": (_table_edit(lambda t: t.drop_columns(["sample"])), "no column 'sample'"),
    "no status column": (_table_edit(lambda t: t.drop_columns(["status"])), "no column 'status'"),
    "no parameter column": (_table_edit(lambda t: t.drop_columns(["k_ca"])), "no column 'k_ca'"),
    "sample as text": (_replace("sample", lambda t: pa.array([str(v) for v in t.column("sample").to_pylist()])),
                       "not whole numbers"),
    "sample as float": (_replace("sample", lambda t: pa.array(np.asarray(t.column("sample"), float))),
                        "not whole numbers"),
    "sample missing value": (_replace("sample", lambda t: pa.array([None] * t.num_rows, pa.int64())),
                             "not whole numbers"),
    "sample past n": (_replace("sample", lambda t: pa.array(np.arange(t.num_rows) + N)), "outside 0..5"),
    "sample negative": (_replace("sample", lambda t: pa.array(-1 - np.arange(t.num_rows))), "outside 0..5"),
}


@pytest.mark.parametrize("damage", sorted(MANIFEST_DAMAGE))
def test_a_damaged_manifest_is_refused_before_any_sample(damage, copy, calisto_study):
    edit, text = MANIFEST_DAMAGE[damage]
    edit(copy)
    before = _files(copy)
    with pytest.raises(GncsimInputError) as info:
        run_montecarlo(calisto_study, resume=copy, workers=1, progress=False, task=_must_not_run)
    message = info.value.format()
    assert "\n" not in message and str(copy) in message and text in message
    assert _files(copy) == before


@pytest.mark.parametrize("damage", sorted(PART_DAMAGE))
def test_a_damaged_part_file_is_refused_naming_it(damage, copy, calisto_study):
    edit, text = PART_DAMAGE[damage]
    edit(copy)
    before = _files(copy)
    with pytest.raises(GncsimInputError) as info:
        run_montecarlo(calisto_study, resume=copy, workers=1, progress=False, task=_must_not_run)
    message = info.value.format()
    assert "\n" not in message and _first_part(copy).name in message and text in message
    assert "delete it" in message
    assert _files(copy) == before


def test_deleting_the_damaged_part_then_resuming_completes_the_run(finished, copy, calisto_study):
    """What the message advises works: the deleted part's samples run again and nothing is overwritten."""
    _truncated_part(copy)
    _first_part(copy).unlink()
    kept = {p.name: p.read_bytes() for p in (copy / "parts").iterdir()}
    run = run_montecarlo(calisto_study, resume=copy, workers=1, progress=False)
    assert run.n_computed == 2 and run.n_done == N
    assert all((copy / "parts" / name).read_bytes() == data for name, data in kept.items())
    for name in finished.table.column_names:
        a, b = finished.column(name), run.column(name)
        assert list(a) == list(b) if a.dtype == object else np.array_equal(a, b, equal_nan=True), name


@pytest.mark.parametrize("what", ["a file", "no manifest", "missing"])
def test_resume_of_something_that_is_not_a_run_is_refused(what, tmp_path, calisto_study):
    target = tmp_path / "target"
    if what == "a file":
        target.write_text("x")
    elif what == "no manifest":
        target.mkdir()
    with pytest.raises(GncsimInputError, match="not a folder|not a Monte Carlo run directory"):
        run_montecarlo(calisto_study, resume=target, workers=1, progress=False, task=_must_not_run)


def test_ctrl_c_before_the_first_batch_leaves_no_folder(calisto_study, tmp_path):
    out = tmp_path / "deeper" / "run"
    run = run_montecarlo(calisto_study, 4, seed=1, out=out, workers=1, progress=False, task=_ctrl_c)
    assert run.table is None and run.interrupted
    assert list(tmp_path.iterdir()) == []


def test_a_refused_dask_connection_leaves_no_folder_and_the_same_out_works_after(calisto_study, tmp_path):
    out = tmp_path / "run"
    t0 = time.perf_counter()
    with pytest.raises(GncsimInputError, match="connection refused"):
        run_montecarlo(calisto_study, 2, seed=1, out=out, dask=f"tcp://127.0.0.1:{closed_loopback_port()}",
                       progress=False)
    assert time.perf_counter() - t0 < 5.0
    assert list(tmp_path.iterdir()) == []
    run = run_montecarlo(calisto_study, 2, seed=1, out=out, workers=1, progress=False, task=evaluate_batch)
    assert run.n_done == 2 and (out / "manifest.json").is_file()


def test_a_folder_with_parts_but_no_manifest_is_not_a_new_run(finished, tmp_path, calisto_study):
    out = tmp_path / "run"
    shutil.copytree(finished.directory, out)
    (out / "manifest.json").unlink()
    with pytest.raises(GncsimInputError, match="part files but no manifest"):
        run_montecarlo(calisto_study, N, seed=3, out=out, workers=1, progress=False, task=_must_not_run)
