"""Run a Monte Carlo study: in this process, across local processes, or on a Dask cluster.

:func:`run_montecarlo` draws the whole design from the seed
(:mod:`.sampling`), skips the samples a resumed run directory already holds,
cuts the rest into batches, and sends each batch to
:func:`~gncsim.dispersion.batch.evaluate_batch` through one of three
executors:

* in this process (``workers=1``);
* a pool of local processes (``workers=N``, default: one per core);
* a ``dask.distributed`` cluster (``dask='tcp://host:8786'``), or a
  ``LocalCluster`` started for the run (``dask='local'``). The rocket's data
  files must be readable at the same path on the workers.

Each finished batch is written to the run directory at once
(:class:`~gncsim.dispersion.store.ResultStore`). A worker that dies is
replaced and its batches run again (a batch that keeps killing workers is
recorded as failed); Ctrl-C stops the run, keeping every finished batch.

The local processes are forked (on Linux, when this process runs no other thread: a forked worker
starts in milliseconds, with this process's imports and compiled plant) or else spawned; a pool that
replaces one whose worker died is always spawned (:func:`worker_context`).

A local worker process checks every :data:`PARENT_CHECK_INTERVAL_S` seconds
that the process that started it is alive, and exits if it is not, so that
killing the driver (``kill -9``) leaves no idle workers behind. The options
are checked before any work (:mod:`.options`), and a Dask scheduler that
cannot be reached is reported at once with the reason (connection refused,
unknown host, no answer within :data:`CONNECT_TIMEOUT_S` seconds).
"""

from __future__ import annotations

import math
import multiprocessing as mp
import os
import signal
import socket
import sys
import threading
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import GncsimInputError
from .batch import OUTCOME_KEYS, evaluate_batch, prepare_compiled_plant
from .software import FIXED_BATCH_SIZE, flies_under_parachute, metric_columns
from .options import check_dask_address, check_samples, check_seed, check_workers, usable_cores
from .sampling import random_seed, sample_values, turbulence_seeds, unit_design
from .store import ResultStore

__all__ = ["MonteCarloRun", "design", "run_montecarlo", "run_batches", "default_workers", "default_batch_size", "failed_columns",
           "connect_dask", "probe_dask_scheduler", "worker_context", "start_pool"]

#: Times a batch is retried after the worker running it died.
MAX_BATCH_ATTEMPTS = 3
#: Seconds between two checks, in a local worker process, that its parent is still alive.
PARENT_CHECK_INTERVAL_S = 0.5
#: Seconds to wait for a Dask scheduler to accept a connection.
CONNECT_TIMEOUT_S = 10.0


@dataclass
class MonteCarloRun:
    """What :func:`run_montecarlo` returns.

    The results stay on disk (``results.parquet``): :meth:`column` and :meth:`columns` read
    one column at a time, so a 100 000-sample run is summarised without loading its table.

    Attributes
    ----------
    study : Study
    n : int
        Planned number of samples.
    seed : int
        The seed that reproduces every sample.
    directory : Path
        Run directory.
    n_done : int
        Finished samples (rows of ``results.parquet``).
    interrupted : bool
        Whether the run stopped before all samples were done (Ctrl-C).
    n_computed : int
        Samples computed by this call (the rest came from a resumed directory).
    elapsed_s : float
        Wall time of this call.
    """

    study: object
    n: int
    seed: int
    directory: Path
    n_done: int
    interrupted: bool
    n_computed: int
    elapsed_s: float

    @property
    def results_path(self) -> Path:
        """``results.parquet``: every finished sample, sorted by index."""
        return Path(self.directory) / "results.parquet"

    @property
    def table(self):
        """The whole results table (pyarrow), or None before any sample finished; loads it all."""
        if self.n_done == 0:
            return None
        import pyarrow.parquet as pq

        return pq.read_table(self.results_path)

    def columns(self):
        """The results as a mapping name → numpy array, each column read when it is asked for."""
        from .store import ParquetColumns

        return ParquetColumns(self.results_path)

    def column(self, name: str) -> np.ndarray:
        """One column of the results table as a numpy array (only that column is read)."""
        return self.columns()[name]


def default_workers() -> int:
    """Number of usable cores."""
    return usable_cores()


def design(study, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Values ``(n, d)`` of every sample and their turbulence seeds, from the seed alone."""
    unit = unit_design(n, len(study.parameters), seed, study.sampling)
    values = sample_values([p.distribution for p in study.parameters], unit)
    return values, turbulence_seeds(seed, np.arange(n))


def failed_columns(study, indices, values, seeds, reason: str) -> dict:
    """Result columns for samples that could not be run at all."""
    indices = np.asarray(indices, dtype=np.int64)
    m = len(indices)
    cols = {"sample": indices}
    values = np.asarray(values, dtype=float).reshape(m, len(study.parameters))
    for j, name in enumerate(study.names):
        cols[name] = values[:, j].copy()
    cols["turbulence_seed"] = np.asarray(seeds, dtype=np.int64)
    cols["status"] = np.array(["failed"] * m, dtype=object)
    cols["reason"] = np.array([reason] * m, dtype=object)
    for k in OUTCOME_KEYS + tuple(metric_columns(study)):
        cols[k] = np.full(m, np.nan)
    return cols


# ------------------------------------------------------------------ executors
_WORKER_STUDY = None


def _exit_when_orphaned(parent_pid: int, interval_s: float) -> None:
    """Exit this process as soon as its parent is no longer ``parent_pid`` (the parent died)."""
    while True:
        if os.getppid() != parent_pid:
            os._exit(1)  # no clean-up: the queues to the dead parent are gone
        time.sleep(interval_s)


def _init_worker(study, parent_pid: int):
    global _WORKER_STUDY
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C
    threading.Thread(target=_exit_when_orphaned, args=(parent_pid, PARENT_CHECK_INTERVAL_S), daemon=True,
                     name="gncsim-parent-check").start()
    _WORKER_STUDY = study


def _pool_task(task, indices, values, seeds):
    return task(_WORKER_STUDY, indices, values, seeds)


def _dask_task(task, study, indices, values, seeds):
    return task(study, indices, values, seeds)


def _serial(study, batches, task):
    for b, args in batches.items():
        try:
            yield b, task(study, *args)
        except (KeyboardInterrupt, SystemExit):
            raise
        except Exception as exc:
            yield b, failed_columns(study, *args, reason=f"batch error: {type(exc).__name__}: {exc}")


def worker_context():
    """The start method of a pool of local workers: fork on Linux while this process runs no other thread, else spawn.

    A forked worker starts in milliseconds (a spawned one imports NumPy, the study's classes and the plant
    again, about 0.45 s) and flies the same batches to the same bits. Forking a process that runs other
    threads can leave a child with a lock one of them held, so a process with threads spawns.
    """
    if sys.platform.startswith("linux") and threading.active_count() == 1 and "fork" in mp.get_all_start_methods():
        return mp.get_context("fork")
    return mp.get_context("spawn")


def _ready():
    """A task that does nothing (it makes a new pool start its processes)."""
    return None


def start_pool(study, workers: int) -> ProcessPoolExecutor:
    """A pool of ``workers`` local processes for ``study``, started now (see :func:`worker_context`).

    :func:`run_montecarlo` starts its pool before its progress bar's thread, so that the workers can be forked.
    """
    ex = ProcessPoolExecutor(max_workers=workers, mp_context=worker_context(), initializer=_init_worker,
                             initargs=(study, os.getpid()))
    ex.submit(_ready)  # (a pool starts its processes at its first task)
    return ex


def _processes(study, batches, task, workers, pool=None):
    pending = dict(batches)
    attempts = {b: 0 for b in pending}
    while pending:
        if pool is not None:
            ex, pool = pool, None
        else:  # (a first pool, or the one that replaces a pool whose worker died: spawned, threads are running)
            ex = ProcessPoolExecutor(max_workers=min(workers, len(pending)), mp_context=mp.get_context("spawn"),
                                     initializer=_init_worker, initargs=(study, os.getpid()))
        broken = False
        try:
            futures = {ex.submit(_pool_task, task, *pending[b]): b for b in pending}
            for f in as_completed(futures):
                b = futures[f]
                try:
                    cols = f.result()
                except BrokenProcessPool:
                    broken = True
                    break
                except Exception as exc:
                    cols = failed_columns(study, *pending[b], reason=f"batch error: {type(exc).__name__}: {exc}")
                del pending[b]
                yield b, cols
        except BaseException:
            ex.shutdown(wait=True, cancel_futures=True)
            raise
        ex.shutdown(wait=not broken, cancel_futures=True)
        if broken:
            for b in list(pending):
                attempts[b] += 1
                if attempts[b] >= MAX_BATCH_ATTEMPTS:
                    cols = failed_columns(study, *pending.pop(b),
                                          reason="worker process died (killed or crashed) while running this batch")
                    yield b, cols


def _dask(study, batches, task, address, workers):
    try:
        from dask.distributed import Client, LocalCluster, as_completed as dask_completed
    except ImportError:  # pragma: no cover - optional dependency
        raise GncsimInputError("--dask needs dask.distributed: pip install 'gncsim[distributed]'") from None
    import logging

    cluster = None
    checked = check_dask_address(address)
    if checked.is_local:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                               silence_logs=logging.ERROR)
        client = Client(cluster)
    else:
        client = connect_dask(checked.address)
    futures = {}
    try:
        remote_study = client.scatter(study, broadcast=True)
        tag = f"{time.time_ns():x}"
        futures = {client.submit(_dask_task, task, remote_study, *args, key=f"gncsim-batch-{tag}-{b}",
                                 retries=MAX_BATCH_ATTEMPTS - 1, pure=False): b for b, args in batches.items()}
        for f in dask_completed(futures):
            b = futures[f]
            try:
                cols = f.result()
            except Exception as exc:
                reason = ("worker died (killed or crashed) while running this batch"
                          if type(exc).__name__ == "KilledWorker" else f"batch error: {type(exc).__name__}: {exc}")
                cols = failed_columns(study, *batches[b], reason=reason)
            yield b, cols
    finally:
        for f in futures:
            f.cancel()
        client.close()
        if cluster is not None:
            cluster.close()


def _unreachable(address: str, reason: str) -> GncsimInputError:
    return GncsimInputError(f"cannot reach the Dask scheduler at {address}: {reason}", field="--dask")


def probe_dask_scheduler(address: str, timeout_s: float = CONNECT_TIMEOUT_S) -> None:
    """Open and close a plain TCP connection to a scheduler address (nothing for ``local`` and ``ucx``).

    This reports a refused connection or an unknown host at once, where the Dask client would
    retry until its timeout.

    Raises
    ------
    GncsimInputError
        Connection refused, unknown host, or no answer within ``timeout_s``.
    """
    checked = check_dask_address(address)
    if checked.scheme not in ("local", "ucx"):
        try:
            with socket.create_connection((checked.host, checked.port), timeout=timeout_s):
                pass
        except ConnectionRefusedError:
            raise _unreachable(checked.address, f"connection refused: no scheduler listens on port {checked.port} "
                                                f"of {checked.host}") from None
        except socket.gaierror:
            raise _unreachable(checked.address, f"unknown host {checked.host!r}") from None
        except (socket.timeout, TimeoutError):
            raise _unreachable(checked.address, f"no answer within {timeout_s:g} s") from None
        except OSError as exc:
            raise _unreachable(checked.address, exc.strerror or type(exc).__name__) from None


def connect_dask(address: str, timeout_s: float = CONNECT_TIMEOUT_S):
    """A ``dask.distributed.Client`` of the scheduler at ``address``, or an error that says why not.

    Raises
    ------
    GncsimInputError
        Connection refused, unknown host, no answer within ``timeout_s`` (:func:`probe_dask_scheduler`),
        or a server that is not a Dask scheduler.
    """
    from dask.distributed import Client

    checked = check_dask_address(address)
    probe_dask_scheduler(checked.address, timeout_s)
    # The client's own timeout does not bound its handshake: a server that accepts the connection and
    # never answers would hold it for ever. Build it in a daemon thread and stop waiting after timeout_s.
    box: dict = {}

    def build():
        try:
            box["client"] = Client(checked.address, timeout=f"{timeout_s:g}s")
        except Exception as exc:  # noqa: BLE001 - reported below
            box["error"] = exc

    thread = threading.Thread(target=build, daemon=True, name="gncsim-dask-connect")
    thread.start()
    thread.join(timeout_s + 1.0)
    if "client" in box:
        return box["client"]
    if thread.is_alive() or isinstance(box.get("error"), TimeoutError):
        raise _unreachable(checked.address, f"no Dask scheduler answered within {timeout_s:g} s "
                                            "(something else may listen on that port)")
    raise _unreachable(checked.address, f"not a Dask scheduler, or it refused the client "
                                        f"({type(box['error']).__name__})")


def default_batch_size(study, n: int, workers: int) -> int:
    """Samples per batch: up to 25, at least four batches per worker; 25 whatever the workers when the flight
    software runs under the parachute (its flights' descents depend on their batch,
    :func:`~.software.flies_under_parachute`)."""
    if flies_under_parachute(study):
        return FIXED_BATCH_SIZE
    return max(1, min(25, math.ceil(n / (4 * workers))))


def run_batches(study, indices, values, seeds, *, workers: int | None = None, dask: str | None = None,
                batch_size: int | None = None, task=evaluate_batch, pool: ProcessPoolExecutor | None = None):
    """Yield ``(batch_indices, columns)`` as batches finish, in completion order.

    Parameters
    ----------
    study : Study
    indices : array of int
        Samples to run.
    values : ndarray (len(indices), d)
        Their parameter values.
    seeds : array of int
        Their turbulence seeds.
    workers : int, optional
        Local processes (default: one per core); 1 runs in this process.
        With ``dask='local'``, the number of Dask workers.
    dask : str, optional
        A scheduler address, or 'local' for a ``LocalCluster``.
    batch_size : int, optional
        Samples per batch (default: up to 25, at least four batches per worker; 25 whatever the workers when
        the flight software runs under the parachute, :func:`~.software.flies_under_parachute`).
    task : callable
        ``task(study, indices, values, seeds) -> columns`` (default :func:`evaluate_batch`).
    pool : ProcessPoolExecutor, optional
        Local processes already started (:func:`start_pool`) for the first batches; shut down when done.
        Without it a pool of spawned processes is started when local processes are used.
    """
    indices = np.asarray(indices, dtype=np.int64)
    n = len(indices)
    if n == 0:
        return
    workers = check_workers(workers) if workers is not None else default_workers()
    if batch_size is None:
        batch_size = default_batch_size(study, n, workers)
    batches = {}
    for b, start in enumerate(range(0, n, batch_size)):
        sl = slice(start, start + batch_size)
        batches[b] = (indices[sl], values[sl], seeds[sl])
    if dask:
        gen = _dask(study, batches, task, dask, workers)
    elif workers <= 1 or len(batches) == 1:
        gen = _serial(study, batches, task)
    else:
        gen = _processes(study, batches, task, workers, pool)
        pool = None
    if pool is not None:  # (not used)
        pool.shutdown(wait=False, cancel_futures=True)
    for b, cols in gen:
        yield batches[b][0], cols


def _progress(enabled: bool):
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    return Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                    TextColumn("{task.fields[rate]}"), TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
                    console=Console(stderr=True), disable=not enabled, transient=False)


def run_montecarlo(study, n: int | None = None, *, seed: int | None = None, out: str | Path | None = None,
                   workers: int | None = None, dask: str | None = None, resume: str | Path | None = None,
                   batch_size: int | None = None, progress: bool = True, task=evaluate_batch) -> MonteCarloRun:
    """Run ``n`` samples of ``study``, streaming results into a run directory.

    Parameters
    ----------
    study : Study
        From :func:`gncsim.dispersion.study.load_study`.
    n : int, optional
        Number of samples (default: the file's ``samples``).
    seed : int, optional
        Seed of the design and of every sample's turbulence (default: the file's, else a fresh one, recorded).
    out : path, optional
        Run directory (default ``montecarlo-<file stem>``). Refused if it already holds a run.
    workers : int, optional
        Local processes (default: one per core).
    dask : str, optional
        Dask scheduler address or 'local'.
    resume : path, optional
        A run directory to continue: samples already in it are not run again. ``n`` and ``seed``
        default to the directory's; if given they must match, as must the rocket and uncertainty.
    batch_size : int, optional
        Samples per batch.
    progress : bool
        Show a progress bar (samples done, rate, ETA) on stderr.
    task : callable
        The batch function (default :func:`~gncsim.dispersion.batch.evaluate_batch`).

    Returns
    -------
    MonteCarloRun
        Also when interrupted by Ctrl-C (``interrupted`` is then True).
    """
    t0 = time.perf_counter()
    if workers is not None:
        check_workers(workers)
    if dask:
        check_dask_address(dask)
    if resume is not None:
        if out is not None and Path(out).resolve() != Path(resume).resolve():
            raise GncsimInputError("--out and --resume name different directories; --resume continues in place")
        store = ResultStore.open(resume)
        m = store.manifest
        if m.get("fingerprint") != study.fingerprint():
            raise GncsimInputError(f"{resume} was run with another rocket or other dispersions "
                                   f"(fingerprint {m.get('fingerprint')} ≠ {study.fingerprint()})")
        for key, value, check in (("n", n, check_samples), ("seed", seed, check_seed)):
            if value is not None and check(value) != m[key]:
                raise GncsimInputError(f"{resume} was run with {key} = {m[key]}, not {value}")
        n, seed = int(m["n"]), int(m["seed"])
    else:
        option = "--n" if n is not None else "samples"
        n = n if n is not None else study.samples
        if n is None:
            raise GncsimInputError("give the number of samples (--n N, or samples: in the Monte Carlo file)")
        n = check_samples(n, option)
        seed = check_seed(seed if seed is not None else (study.seed if study.seed is not None else random_seed()))
        out = Path(out) if out is not None else Path(f"montecarlo-{Path(study.source).stem}")
        manifest = {"source": str(Path(study.source).resolve()), "rocket": str(study.loaded.path.resolve()),
                    "n": int(n), "seed": int(seed), "sampling": study.sampling, "fingerprint": study.fingerprint(),
                    "parameters": {p.name: p.distribution.to_dict() for p in study.parameters},
                    "created": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
        store = ResultStore.create(out, manifest)
    values, seeds = design(study, n, seed)
    done = store.completed()
    todo = np.setdiff1d(np.arange(n), done)
    if len(todo) and task is evaluate_batch and dask in (None, "local"):
        prepare_compiled_plant(study)  # (the workers of this machine then fly passive batches on it)
    pool = None
    n_workers = check_workers(workers) if workers is not None else default_workers()
    size = batch_size if batch_size is not None else (default_batch_size(study, len(todo), n_workers) if len(todo)
                                                      else 1)
    if not dask and n_workers > 1 and len(todo) > size:
        # started before the progress bar's thread, so that its processes can be forked
        pool = start_pool(study, min(n_workers, math.ceil(len(todo) / size)))
    interrupted = False
    computed = 0
    with _progress(progress) as bar:
        job = bar.add_task("Monte Carlo", total=n, completed=len(done), rate="")
        t_start = time.perf_counter()
        try:
            for idx, cols in run_batches(study, todo, values[todo], seeds[todo], workers=workers, dask=dask,
                                         batch_size=batch_size, task=task, pool=pool):
                store.write_part(cols)
                computed += len(idx)
                rate = computed / max(time.perf_counter() - t_start, 1e-9)
                bar.update(job, advance=len(idx), rate=f"{rate:.1f}/s")
        except KeyboardInterrupt:
            interrupted = True
        finally:
            if pool is not None:  # (already shut down when its batches ran)
                pool.shutdown(wait=False, cancel_futures=True)
    written = store.write_results()  # streamed from the parts, one chunk at a time
    n_done = 0
    if written is not None:
        import pyarrow.parquet as pq

        n_done = pq.read_metadata(written[0]).num_rows
    return MonteCarloRun(study, n, seed, store.directory, n_done, interrupted or computed < len(todo), computed,
                         time.perf_counter() - t0)
