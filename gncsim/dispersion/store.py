"""The results store: a run directory that results stream into, batch by batch.

Layout of a run directory::

    manifest.json        what was run: source file, n, seed, sampling, fingerprint of rocket + uncertainty
    parts/part-*.parquet one file per finished batch (written to a temporary name, then renamed)
    results.parquet      every finished sample, sorted by sample index (rewritten at the end of a run)
    results.csv          the same table as CSV
    summary.json         statistics (written by the command)

A batch is on disk as soon as it finishes, and a part file is either whole
or absent, so Ctrl-C or a killed worker loses no finished sample.
:meth:`ResultStore.completed` lists the samples already done, which is how
``--resume`` skips them.

A new run writes nothing until its first batch finishes: a run that fails
before (a Dask scheduler that cannot be reached, Ctrl-C during start-up)
leaves no folder behind, and the same ``--out`` can be used again. On
``--resume`` the manifest and every part file are read and checked before
any sample is run; a damaged one is refused with a message that names it.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq

from ..errors import GncsimInputError
from ..outputs import check_output_folder
from .options import MAX_SAMPLES, MAX_SEED

__all__ = ["ResultStore", "ParquetColumns", "columns_to_table", "CHUNK_ROWS"]

FORMAT = "gncsim-montecarlo-1"
#: Largest manifest.json read (a real one is about 2 kB).
MAX_MANIFEST_BYTES = 1_000_000
_PART_NAME = re.compile(r"^part-(\d+)-\d+\.parquet$")
#: Rows per chunk when the results are streamed from the part files (memory: rows × row width).
CHUNK_ROWS = 8192


def columns_to_table(columns: dict) -> pa.Table:
    """A pyarrow table from a dict of numpy columns (object arrays become strings)."""
    arrays = {}
    for name, col in columns.items():
        col = np.asarray(col)
        arrays[name] = pa.array(col.tolist(), pa.string()) if col.dtype == object else pa.array(col)
    return pa.table(arrays)


class ResultStore:
    """A run directory (see the module docstring).

    Parameters
    ----------
    directory : Path
        The run directory.
    manifest : dict
        Its manifest.
    """

    def __init__(self, directory: Path, manifest: dict, *, written: bool = True):
        self.directory = Path(directory)
        self.manifest = manifest
        self._written = written
        self._part = max((int(m.group(1)) for f in self._part_files() if (m := _PART_NAME.match(f.name))), default=0)

    def _part_files(self) -> list[Path]:
        return sorted(self.parts_dir.glob("part-*.parquet")) if self.parts_dir.is_dir() else []

    @property
    def parts_dir(self) -> Path:
        """Folder of the part files."""
        return self.directory / "parts"

    @classmethod
    def create(cls, directory: str | Path, manifest: dict) -> "ResultStore":
        """A new run in ``directory``; nothing is written before the first :meth:`write_part`.

        Raises
        ------
        GncsimInputError
            If ``directory`` cannot be written (:func:`~gncsim.outputs.check_output_folder`), or already
            holds a run or part files.
        """
        directory = check_output_folder(directory, "--out")
        if (directory / "manifest.json").exists():
            raise GncsimInputError(f"{directory} already holds a Monte Carlo run: continue it with --resume {directory}, "
                                   "or choose another --out", field="--out")
        store = cls(directory, dict(manifest, format=FORMAT), written=False)
        if store._part_files():
            raise GncsimInputError(f"{directory} holds Monte Carlo part files but no manifest.json: choose another --out",
                                   field="--out")
        return store

    @classmethod
    def open(cls, directory: str | Path, *, check: bool = True) -> "ResultStore":
        """Open an existing run directory (for ``--resume``).

        Parameters
        ----------
        directory : str or Path
        check : bool
            Read and check the manifest and every part file, and that the folder can be written.

        Raises
        ------
        GncsimInputError
            For a folder that is not a run, a damaged manifest or part file, or a folder that cannot be written.
        """
        directory = Path(directory)
        if check:
            cls.check_folder(directory)
        manifest = _read_manifest(directory / "manifest.json")
        store = cls(directory, manifest)
        if check:
            store.check_parts()
        store.parts_dir.mkdir(exist_ok=True)
        return store

    @staticmethod
    def check_folder(directory: str | Path) -> Path:
        """Refuse a ``--resume`` folder that is not a writable run folder (the parts are not read).

        Raises
        ------
        GncsimInputError
            If ``directory`` is not a folder, has no ``manifest.json``, or cannot be written.
        """
        directory = Path(directory)
        try:
            is_dir = directory.is_dir()
        except OSError:
            is_dir = False
        if not is_dir:
            raise GncsimInputError(f"{directory} is not a folder", field="--resume")
        if not (directory / "manifest.json").is_file():
            raise GncsimInputError(f"{directory} is not a Monte Carlo run directory (no manifest.json)", field="--resume")
        check_output_folder(directory, "--resume")
        return directory

    def check_parts(self) -> None:
        """Read every part file and check its samples (``--resume`` refuses a damaged one).

        Raises
        ------
        GncsimInputError
            Naming the first part file that is not readable Parquet or lacks the columns of a run, or whose
            sample indices lie outside ``[0, n)``.
        """
        n = int(self.manifest["n"])
        needed = ["sample", "status", *self.manifest["parameters"]]
        for f in self._part_files():
            fix = "delete it and resume again to run its samples again"
            try:
                table = pq.read_table(f)
            except Exception:  # noqa: BLE001 - arrow raises many types for a damaged file
                raise GncsimInputError(f"damaged part file: not readable as Parquet; {fix}", file=f) from None
            missing = [c for c in needed if c not in table.column_names]
            if missing:
                raise GncsimInputError(f"damaged part file: no column {missing[0]!r}; {fix}", file=f)
            samples = table.column("sample")
            if not pa.types.is_integer(samples.type) or samples.null_count:
                raise GncsimInputError(f"damaged part file: the sample column is not whole numbers; {fix}", file=f)
            values = samples.to_numpy()
            if values.size and (values.min() < 0 or values.max() >= n):
                raise GncsimInputError(f"damaged part file: sample indices outside 0..{n - 1}; {fix}", file=f)

    def _write_manifest(self) -> None:
        if not self._written:
            self.parts_dir.mkdir(parents=True, exist_ok=True)
            _atomic_write(self.directory / "manifest.json", json.dumps(self.manifest, indent=2, default=str).encode())
            self._written = True

    def write_part(self, columns: dict) -> Path:
        """Write one finished batch (atomically); the first one also writes the manifest."""
        table = columns_to_table(columns)
        self._write_manifest()
        self._part += 1
        first = int(np.min(columns["sample"])) if len(columns["sample"]) else 0
        path = self.parts_dir / f"part-{self._part:06d}-{first:08d}.parquet"
        tmp = path.with_suffix(".tmp")
        pq.write_table(table, tmp)
        os.replace(tmp, path)
        return path

    def table(self) -> pa.Table | None:
        """Every finished sample, sorted by index (a sample found twice is kept once)."""
        files = self._part_files()
        if not files:
            return None
        table = pa.concat_tables([pq.read_table(f) for f in files], promote_options="default")
        samples = table.column("sample").to_numpy()
        _, first = np.unique(samples, return_index=True)
        table = table.take(pa.array(first))
        return table.sort_by("sample")

    def _order(self) -> tuple[list[Path], np.ndarray, np.ndarray]:
        """The part files and, for every kept sample in sample order, its part and row in that part.

        Only the ``sample`` column is read. A sample found twice is kept where it is first found
        (in part-file order), as :meth:`table` does.
        """
        files = self._part_files()
        samples, parts, rows = [], [], []
        for k, f in enumerate(files):
            s = pq.read_table(f, columns=["sample"]).column("sample").to_numpy()
            samples.append(s)
            parts.append(np.full(s.size, k, dtype=np.int64))
            rows.append(np.arange(s.size, dtype=np.int64))
        if not files:
            return files, np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
        _, first = np.unique(np.concatenate(samples), return_index=True)
        return files, np.concatenate(parts)[first], np.concatenate(rows)[first]

    def iter_results(self, columns=None, chunk_rows: int = CHUNK_ROWS):
        """Yield the finished samples in sample order as tables of at most ``chunk_rows`` rows.

        The same rows, columns and types as :meth:`table`, without holding every part at once:
        memory is one chunk plus two integers per sample.

        Parameters
        ----------
        columns : sequence of str, optional
            Columns to read (default: all).
        chunk_rows : int
            Rows per yielded table.
        """
        files, part, row = self._order()
        if not files:
            return
        part_names = [set(pq.read_schema(f).names) for f in files]
        schema = pa.unify_schemas([pq.read_schema(f) for f in files], promote_options="default")
        if columns is not None:
            schema = pa.schema([schema.field(c) for c in columns])
        for start in range(0, part.size, chunk_rows):
            p, r = part[start:start + chunk_rows], row[start:start + chunk_rows]
            pieces, where = [], []
            for k in np.unique(p):
                sel = np.nonzero(p == k)[0]
                t = _conform(pq.read_table(files[k], columns=[c for c in schema.names if c in part_names[k]]),
                             schema)
                pieces.append(t.take(pa.array(r[sel])))
                where.append(sel)
            chunk = pa.concat_tables(pieces)
            yield chunk.take(pa.array(np.argsort(np.concatenate(where), kind="stable")))

    def completed(self) -> np.ndarray:
        """Indices of the finished samples."""
        files = self._part_files()
        if not files:
            return np.zeros(0, dtype=np.int64)
        return np.unique(np.concatenate([pq.read_table(f, columns=["sample"]).column("sample").to_numpy()
                                         for f in files]))

    def write_results(self, table: pa.Table | None = None, chunk_rows: int = CHUNK_ROWS) -> tuple[Path, Path] | None:
        """``results.parquet`` and ``results.csv``: ``table``, or else every part streamed in sample order.

        Streaming holds one chunk of ``chunk_rows`` rows at a time (:meth:`iter_results`).
        Returns None when there is no finished sample (nothing is written).
        """
        pq_path, csv_path = self.directory / "results.parquet", self.directory / "results.csv"
        pq_tmp, csv_tmp = pq_path.with_suffix(".tmp"), csv_path.with_suffix(".csvtmp")
        if table is not None:
            pq.write_table(table, pq_tmp)
            pacsv.write_csv(table, csv_tmp)
        else:
            pq_writer = csv_writer = None
            try:
                for chunk in self.iter_results(chunk_rows=chunk_rows):
                    if pq_writer is None:
                        pq_writer = pq.ParquetWriter(pq_tmp, chunk.schema)
                        csv_writer = pacsv.CSVWriter(csv_tmp, chunk.schema)
                    pq_writer.write_table(chunk)
                    csv_writer.write_table(chunk)
            finally:
                for w in (pq_writer, csv_writer):
                    if w is not None:
                        w.close()
            if pq_writer is None:
                return None
        os.replace(pq_tmp, pq_path)
        os.replace(csv_tmp, csv_path)
        return pq_path, csv_path

    def write_json(self, name: str, obj) -> Path:
        """A JSON file in the run directory."""
        path = self.directory / name
        _atomic_write(path, json.dumps(obj, indent=2, default=_json_default).encode())
        return path


def _conform(table: pa.Table, schema: pa.Schema) -> pa.Table:
    """``table`` with the columns and types of ``schema`` (a column it lacks is all null)."""
    arrays = [table.column(f.name).cast(f.type) if f.name in table.column_names else pa.nulls(table.num_rows, f.type)
              for f in schema]
    return pa.table(arrays, schema=schema)


class ParquetColumns(Mapping):
    """The columns of a Parquet file as a read-only mapping name → numpy array, read one at a time.

    Each access reads that column only, so a summary that walks the outcomes one by one holds
    one column at a time, not the whole table.

    Parameters
    ----------
    path : Path
        A Parquet file (``results.parquet``).
    """

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self._names = list(pq.read_schema(self.path).names)

    def __getitem__(self, name: str) -> np.ndarray:
        if name not in self._names:
            raise KeyError(name)
        return pq.read_table(self.path, columns=[name]).column(name).to_numpy(zero_copy_only=False)

    def __iter__(self):
        return iter(self._names)

    def __len__(self) -> int:
        return len(self._names)


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    return str(o)


def _read_manifest(path: Path) -> dict:
    """The manifest of a run folder, checked; a damaged one is refused with its line."""
    fix = "this folder cannot be resumed; start a new run with another --out"
    if path.stat().st_size > MAX_MANIFEST_BYTES:
        raise GncsimInputError(f"damaged manifest: larger than {MAX_MANIFEST_BYTES:,} bytes; {fix}", file=path)
    try:
        manifest = json.loads(path.read_bytes().decode("utf-8"))
    except UnicodeDecodeError:
        raise GncsimInputError(f"damaged manifest: not UTF-8 text; {fix}", file=path) from None
    except json.JSONDecodeError as exc:
        raise GncsimInputError(f"damaged manifest: not valid JSON ({exc.msg}); {fix}", file=path,
                               line=exc.lineno) from None
    except RecursionError:
        raise GncsimInputError(f"damaged manifest: nested too deeply; {fix}", file=path) from None
    if not isinstance(manifest, dict):
        raise GncsimInputError(f"damaged manifest: not a JSON object; {fix}", file=path)
    if manifest.get("format") != FORMAT:
        raise GncsimInputError(f"unknown run format {str(manifest.get('format'))[:40]!r} (expected {FORMAT!r}); {fix}",
                               file=path, field="format")
    for key, low, high in (("n", 1, MAX_SAMPLES), ("seed", 0, MAX_SEED)):
        v = manifest.get(key)
        if isinstance(v, bool) or not isinstance(v, int) or not low <= v <= high:
            raise GncsimInputError(f"damaged manifest: {key} must be a whole number from {low} to {high:,}; {fix}",
                                   file=path, field=key)
    if not isinstance(manifest.get("fingerprint"), str):
        raise GncsimInputError(f"damaged manifest: no fingerprint; {fix}", file=path, field="fingerprint")
    params = manifest.get("parameters")
    if not isinstance(params, dict) or not all(isinstance(k, str) for k in params):
        raise GncsimInputError(f"damaged manifest: parameters must be an object; {fix}", file=path, field="parameters")
    return manifest


def _atomic_write(path: Path, data: bytes) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)
