"""Running ``gncsim.cli.main`` in this process, with the work functions replaced by failures.

A plain module (conftest names collide). :func:`block_work` replaces the functions that would
fly, load a study, run a sweep or load a rocket for DATCOM by one that raises
:class:`WorkStarted`, which propagates out of ``main`` and fails the test: a refusal that must
come before any work is thereby proven to.
"""

from __future__ import annotations

import pytest

from gncsim.cli import main


class WorkStarted(AssertionError):
    """Raised by the replaced work functions: the command started working before refusing."""


def _no_work(*args, **kwargs):
    raise WorkStarted("the command started working before checking its options")


def block_work(monkeypatch) -> None:
    """Replace every function that starts a command's work by :func:`_no_work`."""
    import gncsim.build
    import gncsim.config.loader
    import gncsim.dispersion.commands
    import gncsim.flight.simulation

    monkeypatch.setattr(gncsim.flight.simulation, "simulate", _no_work)
    monkeypatch.setattr(gncsim.build, "load_model", _no_work)
    monkeypatch.setattr(gncsim.dispersion.commands, "load_study", _no_work)
    monkeypatch.setattr(gncsim.dispersion.commands, "run_sweep", _no_work)
    monkeypatch.setattr(gncsim.config.loader, "load_rocket_file", _no_work)


def run_cli(args, capsys) -> tuple[int, str, str]:
    """Exit status, stdout and stderr of ``gncsim ARGS``."""
    with pytest.raises(SystemExit) as info:
        main([str(a) for a in args])
    out, err = capsys.readouterr()
    return info.value.code, out, err


def one_error_line(err: str) -> str:
    """The single non-empty line of ``err`` (asserts there is exactly one, and no traceback)."""
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    assert lines[0].startswith("error: "), err
    return lines[0]
