"""Processes: workers exit when the driver is killed; a refused Dask connection is reported at once."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from dispersion_helpers import CALISTO_MC
from process_helpers import alive, children, closed_loopback_port, cmdline

from gncsim.dispersion.runner import PARENT_CHECK_INTERVAL_S, connect_dask, probe_dask_scheduler
from gncsim.errors import GncsimInputError

ROOT = Path(__file__).resolve().parents[2]
#: Seconds the workers may take to notice that the driver is gone (the check runs every 0.5 s).
EXIT_WITHIN_S = 5.0


def _wait(condition, timeout_s: float, step_s: float = 0.2):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        value = condition()
        if value:
            return value
        time.sleep(step_s)
    return condition()


@pytest.mark.parametrize("executor", ["processes", "dask-local"])
def test_killing_the_driver_ends_its_workers(executor, tmp_path):
    """A real run in a subprocess; ``kill -9`` of the driver; every worker is gone within a few seconds."""
    if executor == "dask-local":
        pytest.importorskip("dask.distributed")
    args = [sys.executable, "-m", "gncsim.cli", "montecarlo", str(CALISTO_MC), "--n", "2000", "--seed", "1",
            "--workers", "2", "--out", str(tmp_path / "run"), "--no-plots", "--json"]
    if executor == "dask-local":
        args += ["--dask", "local"]
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    driver = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env, cwd=tmp_path)
    workers: list[int] = []
    try:
        # The workers: the driver's children that run Python (multiprocessing's resource tracker too).
        def started():
            kids = [p for p in children(driver.pid) if "python" in cmdline(p)]
            return kids if len(kids) >= 2 else None

        workers = _wait(started, 240.0) or []
        assert len(workers) >= 2, "the run did not start its workers"
        # Let them get to work (the first parts appear), so that they are busy or idle-waiting, not starting.
        assert _wait(lambda: list((tmp_path / "run" / "parts").glob("part-*.parquet")), 240.0), "no batch finished"
        workers = sorted(set(workers) | {p for p in children(driver.pid) if "python" in cmdline(p)})
        os.kill(driver.pid, signal.SIGKILL)
        driver.wait(timeout=10)
        t0 = time.monotonic()
        left = _wait(lambda: not [p for p in workers if alive(p)], EXIT_WITHIN_S + 2 * PARENT_CHECK_INTERVAL_S,
                     step_s=0.1)
        survivors = [p for p in workers if alive(p)]
        assert left and not survivors, f"workers {survivors} still alive {time.monotonic() - t0:.1f} s after kill -9"
    finally:
        if driver.poll() is None:
            driver.kill()
        for p in workers:  # only the processes this test started
            if alive(p):
                os.kill(p, signal.SIGKILL)


def test_a_refused_connection_is_reported_at_once():
    port = closed_loopback_port()
    for call in (probe_dask_scheduler, connect_dask):
        t0 = time.perf_counter()
        with pytest.raises(GncsimInputError) as info:
            call(f"tcp://127.0.0.1:{port}")
        assert time.perf_counter() - t0 < 2.0
        message = info.value.format()
        assert message.startswith("--dask: ") and "connection refused" in message and "Timed out" not in message
    with pytest.raises(GncsimInputError, match="connection refused: no scheduler listens on port 1 of 127.0.0.1"):
        probe_dask_scheduler("tcp://127.0.0.1:1")


def test_a_server_that_is_not_a_scheduler_is_reported_as_such():
    """Something listens on the port but never speaks the Dask protocol."""
    pytest.importorskip("dask.distributed")
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as server:
        server.bind(("127.0.0.1", 0))
        server.listen()
        port = server.getsockname()[1]
        accepted = []
        threading.Thread(target=lambda: accepted.append(server.accept()), daemon=True).start()
        t0 = time.perf_counter()
        with pytest.raises(GncsimInputError, match="cannot reach the Dask scheduler") as info:
            connect_dask(f"tcp://127.0.0.1:{port}", timeout_s=1.0)
        assert time.perf_counter() - t0 < 10.0
        assert "\n" not in info.value.format()
        for conn, _ in accepted:
            conn.close()


def _must_not_load(*args, **kwargs):
    raise AssertionError("the file was read before the connection was checked")


def test_the_command_reports_a_refused_connection_before_reading_the_file(tmp_path, monkeypatch, capsys):
    import gncsim.dispersion.commands
    from gncsim.cli import main

    monkeypatch.setattr(gncsim.dispersion.commands, "load_study", _must_not_load)
    t0 = time.perf_counter()
    with pytest.raises(SystemExit) as info:
        main(["montecarlo", str(CALISTO_MC), "--n", "2", "--dask", f"tcp://127.0.0.1:{closed_loopback_port()}",
              "--out", str(tmp_path / "run")])
    assert time.perf_counter() - t0 < 5.0
    out, err = capsys.readouterr()
    lines = [line for line in err.splitlines() if line.strip()]
    assert info.value.code == 2 and len(lines) == 1 and "connection refused" in lines[0] and "Traceback" not in err
    assert out == "" and list(tmp_path.iterdir()) == []
