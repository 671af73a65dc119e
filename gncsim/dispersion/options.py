"""The limits of the ``montecarlo`` and ``sweep`` options, and their checks.

Every option is checked before any file is read or any flight is flown, and a
value out of its range is refused with a message that states the range
(:class:`~gncsim.errors.GncsimInputError`, exit status 2):

========================  ==================================================================
option                    accepted values
========================  ==================================================================
``--n``                   a whole number from 1 to :data:`MAX_SAMPLES` (1,000,000: about
                          nine hours on two cores, a results table of a few hundred MB)
``--seed``                a whole number from 0 to :data:`MAX_SEED` (2**63 − 1)
``--workers``             a whole number from 1 to four per usable core (:func:`max_workers`):
                          more processes than cores do not run faster, and each one holds
                          the compiled plant (about 250 MB)
``--dask``                ``local``, or a scheduler address ``[SCHEME://]HOST:PORT`` with a
                          scheme of :data:`DASK_SCHEMES` (``tcp`` when omitted) and a port
                          from 1 to 65535
sweep ``COUNT``           a whole number from 1 to :data:`MAX_SWEEP_COUNT` per parameter, and
                          at most :data:`MAX_SWEEP_POINTS` grid points in all
========================  ==================================================================

This module imports nothing heavy, so that the command line can use it at once.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from urllib.parse import urlsplit

from ..errors import GncsimInputError

__all__ = ["MAX_SAMPLES", "MAX_SEED", "MAX_SWEEP_COUNT", "MAX_SWEEP_POINTS", "DASK_SCHEMES", "DaskAddress",
           "usable_cores", "max_workers", "parse_whole_number", "check_samples", "check_seed", "check_workers",
           "check_dask_address"]

#: Largest number of Monte Carlo samples of one run.
MAX_SAMPLES = 1_000_000
#: Largest seed (the seeds are stored as signed 64-bit integers).
MAX_SEED = 2**63 - 1
#: Largest number of values of one sweep parameter.
MAX_SWEEP_COUNT = 10_000
#: Largest number of points of a sweep grid (the product of the counts).
MAX_SWEEP_POINTS = 100_000
#: Dask communication schemes a scheduler address may name.
DASK_SCHEMES = ("tcp", "tls", "ws", "wss", "ucx")

_WHOLE = re.compile(r"^\s*[-+]?[0-9]+\s*$")


def usable_cores() -> int:
    """Number of cores this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def max_workers() -> int:
    """Largest ``--workers``: four per usable core."""
    return 4 * usable_cores()


def parse_whole_number(text: str | int, option: str, low: int, high: int, what: str, note: str = "") -> int:
    """``text`` as a whole number in ``[low, high]``, or a :class:`GncsimInputError` that states the range.

    Parameters
    ----------
    text : str or int
        The option's value as typed (``"1000"``), or an int.
    option : str
        The option's name, for the message (``--n``).
    low, high : int
        The accepted range, both included.
    what : str
        What the number is, for the message (``"the number of samples"``).
    note : str
        Why the range is what it is, appended to the message.
    """
    rule = f"{what} must be a whole number from {low:,} to {high:,}{note}"
    if isinstance(text, bool) or not isinstance(text, (int, str)) or (isinstance(text, str) and not _WHOLE.match(text)):
        raise GncsimInputError(f"{str(text)[:40]!r} is not a whole number: {rule}", field=option)
    value = int(text)
    if not low <= value <= high:
        raise GncsimInputError(f"{value:,} is out of range: {rule}", field=option)
    return value


def check_samples(n: int | str, option: str = "--n") -> int:
    """The number of samples, from 1 to :data:`MAX_SAMPLES`."""
    return parse_whole_number(n, option, 1, MAX_SAMPLES, "the number of samples")


def check_seed(seed: int | str, option: str = "--seed") -> int:
    """A seed, from 0 to :data:`MAX_SEED`."""
    return parse_whole_number(seed, option, 0, MAX_SEED, "a seed")


def check_workers(workers: int | str, option: str = "--workers") -> int:
    """A number of worker processes, from 1 to :func:`max_workers`."""
    cores = usable_cores()
    return parse_whole_number(workers, option, 1, max_workers(), "the number of worker processes",
                              f" (four per usable core; this machine has {cores})")


@dataclass(frozen=True)
class DaskAddress:
    """A checked ``--dask`` value.

    Attributes
    ----------
    address : str
        As given to ``dask.distributed.Client`` (``local`` for a ``LocalCluster``).
    scheme : str
        ``local`` or one of :data:`DASK_SCHEMES`.
    host : str or None
    port : int or None
    """

    address: str
    scheme: str
    host: str | None = None
    port: int | None = None

    @property
    def is_local(self) -> bool:
        """Whether a ``LocalCluster`` is started for the run."""
        return self.scheme == "local"


def check_dask_address(address: str, option: str = "--dask") -> DaskAddress:
    """Check a ``--dask`` value: ``local`` or ``[SCHEME://]HOST:PORT``.

    Raises
    ------
    GncsimInputError
        For an unknown scheme, a missing host or port, or a port outside 1–65535.
    """
    text = str(address).strip()
    if text == "local":
        return DaskAddress("local", "local")
    usage = (f"give 'local' or a scheduler address [SCHEME://]HOST:PORT, with SCHEME one of "
             f"{', '.join(DASK_SCHEMES)} (default tcp) and PORT from 1 to 65535 (a scheduler listens on 8786)")
    full = text if "://" in text else f"tcp://{text}"
    try:
        parts = urlsplit(full)
        port = parts.port
    except ValueError:
        raise GncsimInputError(f"{text!r} is not a valid address: {usage}", field=option) from None
    if parts.scheme not in DASK_SCHEMES:
        raise GncsimInputError(f"unknown scheme {parts.scheme!r} in {text!r}: {usage}", field=option)
    if not parts.hostname or port is None or parts.path not in ("", "/") or parts.query or parts.fragment:
        raise GncsimInputError(f"{text!r} is not a valid address: {usage}", field=option)
    if not 1 <= port <= 65535:
        raise GncsimInputError(f"port {port} in {text!r} is out of range: {usage}", field=option)
    return DaskAddress(f"{parts.scheme}://{parts.netloc}", parts.scheme, parts.hostname, port)
