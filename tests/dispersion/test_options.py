"""Limits of the run options (gncsim/dispersion/options.py): good values pass, the rest state the limit."""

import pytest

from gncsim.dispersion.options import (MAX_SAMPLES, MAX_SEED, check_dask_address, check_samples, check_seed,
                                       check_workers, max_workers, parse_whole_number)
from gncsim.errors import GncsimInputError


@pytest.mark.parametrize("text,value", [("1", 1), (" 25 ", 25), ("+7", 7), (f"{MAX_SAMPLES}", MAX_SAMPLES),
                                        (12, 12)])
def test_whole_numbers_in_range_pass(text, value):
    assert check_samples(text) == value


@pytest.mark.parametrize("bad", ["0", "-1", str(MAX_SAMPLES + 1), "1e3", "1.0", "1_000", "", " ", "nan", True, 2.0,
                                 None, "１２"])
def test_other_sample_counts_state_the_range(bad):
    with pytest.raises(GncsimInputError, match="from 1 to 1,000,000") as info:
        check_samples(bad)
    assert info.value.field == "--n" and "\n" not in info.value.format()


def test_seed_and_worker_ranges():
    assert check_seed("0") == 0 and check_seed(MAX_SEED) == MAX_SEED
    with pytest.raises(GncsimInputError, match="from 0 to 9,223,372,036,854,775,807"):
        check_seed(MAX_SEED + 1)
    assert check_workers(1) == 1 and check_workers(max_workers()) == max_workers()
    with pytest.raises(GncsimInputError, match=f"from 1 to {max_workers()}"):
        check_workers(max_workers() + 1)


def test_a_long_bad_value_is_not_echoed_in_full():
    with pytest.raises(GncsimInputError) as info:
        parse_whole_number("x" * 10_000, "--n", 1, 10, "the number")
    assert len(info.value.format()) < 200


@pytest.mark.parametrize("text,address,scheme,host,port", [
    ("local", "local", "local", None, None),
    ("tcp://127.0.0.1:8786", "tcp://127.0.0.1:8786", "tcp", "127.0.0.1", 8786),
    ("127.0.0.1:8786", "tcp://127.0.0.1:8786", "tcp", "127.0.0.1", 8786),
    ("scheduler.example:1", "tcp://scheduler.example:1", "tcp", "scheduler.example", 1),
    ("tls://10.0.0.2:65535", "tls://10.0.0.2:65535", "tls", "10.0.0.2", 65535),
    ("tcp://[::1]:8786", "tcp://[::1]:8786", "tcp", "::1", 8786),
    ("ws://h:80", "ws://h:80", "ws", "h", 80),
    ("ucx://h:13337", "ucx://h:13337", "ucx", "h", 13337),
    (" tcp://h:8786/ ", "tcp://h:8786", "tcp", "h", 8786),
])
def test_dask_addresses_that_a_scheduler_prints_are_accepted(text, address, scheme, host, port):
    checked = check_dask_address(text)
    assert (checked.address, checked.scheme, checked.host, checked.port) == (address, scheme, host, port)
    assert checked.is_local == (scheme == "local")


@pytest.mark.parametrize("text,message", [
    ("foo://h:1", "unknown scheme 'foo'"), ("http://h:1", "unknown scheme 'http'"), ("LOCAL", "not a valid address"),
    ("tcp://h", "not a valid address"), ("tcp://h:0", "out of range"), ("tcp://h:70000", "not a valid address"),
    ("tcp://:1", "not a valid address"), ("tcp://h:1/x", "not a valid address"), ("", "not a valid address"),
])
def test_other_dask_values_are_refused_with_the_accepted_forms(text, message):
    with pytest.raises(GncsimInputError, match=message) as info:
        check_dask_address(text)
    assert "[SCHEME://]HOST:PORT" in info.value.format() and info.value.field == "--dask"
