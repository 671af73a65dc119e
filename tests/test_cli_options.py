"""Sizes and option values out of range: exit 2 before any work, one line that states the limit.

Run in this process with the work functions replaced (:mod:`cli_in_process`), so each case also
proves that the refusal comes before any file is read or any flight flown.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from cli_in_process import block_work, one_error_line, run_cli

ROOT = Path(__file__).resolve().parents[1]
ROCKETS = ROOT / "rockets"
CALISTO = ROCKETS / "calisto.yaml"
MC = ROCKETS / "calisto_montecarlo.yaml"
BELLA = ROCKETS / "bella_lui_2020.yaml"
BELLA_LOG = ROCKETS / "data" / "bella_lui_flight_data_filtered.csv"

MONTECARLO = ["montecarlo", MC]
SWEEP = ["sweep", CALISTO]
COMPARE = ["compare", BELLA, "--log", BELLA_LOG, "--preset", "bella_lui_2020"]

#: (command, option, values, text the one line must hold: the limit)
CLASSES = [
    (MONTECARLO, "--n", ["10^12", "1000000000000", "1000001", "0", "-5", "1e6", "1.5", "ten", "", "0x10"],
     "from 1 to 1,000,000"),
    (MONTECARLO, "--seed", ["-1", "9223372036854775808", "1e3", "1.5", "seed"], "from 0 to 9,223,372,036,854,775,807"),
    (MONTECARLO, "--workers", ["0", "-1", "100000", "two", "1.5"], "from 1 to"),
    ([*SWEEP, "--param", "wind_speed=0:1:2"], "--workers", ["0", "-3", "100000", "many"], "from 1 to"),
    (MONTECARLO, "--dask", ["foo://127.0.0.1:8786", "http://127.0.0.1:8786", "file:///tmp/x", "inproc://x:1"],
     "unknown scheme"),
    (MONTECARLO, "--dask", ["tcp://127.0.0.1", "127.0.0.1", "tcp://:8786", "tcp://127.0.0.1:0",
                            "tcp://127.0.0.1:65536", "tcp://127.0.0.1:99999", "tcp://127.0.0.1:port",
                            "tcp://127.0.0.1:8786/path", "tcp://127.0.0.1:8786?x=1", ""],
     "PORT from 1 to 65535"),
    (SWEEP, "--param", ["wind_speed=0:1:1e11", "wind_speed=0:1:100000000000", "wind_speed=0:1:10001",
                        "wind_speed=0:1:0", "wind_speed=0:1:1.5", "wind_speed=0:1:-3", "wind_speed=0:1:2e0"],
     "COUNT must be a whole number from 1 to 10,000"),
    (SWEEP, "--param", ["wind_speed=0:1e400:3", "wind_speed=-1e999:1:3"], "finite"),
    (COMPARE, "--time-offset", ["nan", "inf", "-inf", "86400.5", "-1e9", "1e308"], "from -86400 to 86400"),
]
CASES = [(cmd, opt, value, limit) for cmd, opt, values, limit in CLASSES for value in values]


@pytest.mark.parametrize("command,option,value,limit", CASES,
                         ids=[f"{c[0]}{o}={v or 'empty'}" for c, o, v, _ in CASES])
def test_out_of_range_options_are_refused_with_their_limit(command, option, value, limit, tmp_path, monkeypatch,
                                                           capsys):
    block_work(monkeypatch)
    monkeypatch.chdir(tmp_path)
    code, out, err = run_cli([*command, f"{option}={value}" if value.startswith("-") else option,
                              *([] if value.startswith("-") else [value]), "--out", tmp_path / "out"], capsys)
    assert code == 2, err
    line = one_error_line(err)
    assert limit in line and out == ""
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("axes", [["wind_speed=0:1:1000", "k_ca=0.9:1.1:1000"],
                                  ["wind_speed=0:1:400", "k_ca=0.9:1.1:251"]])
def test_a_sweep_grid_larger_than_the_limit_is_refused(axes, tmp_path, monkeypatch, capsys):
    block_work(monkeypatch)
    args = [a for p in axes for a in ("--param", p)]
    code, _, err = run_cli([*SWEEP, *args, "--out", tmp_path / "out"], capsys)
    assert code == 2 and "at most 100,000" in one_error_line(err)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("args", [["fly", CALISTO, "--bogus"], ["fly"], ["montecarlo", MC, "--json", "extra"],
                                  ["compare", BELLA], ["sweep", CALISTO], ["fly", CALISTO, "--out"],
                                  ["aero"], ["aero", CALISTO, "--datcom"]],
                         ids=["unknown-option", "missing-file", "extra-argument", "missing-log", "missing-param",
                              "option-without-value", "aero-missing-file", "aero-option-without-value"])
def test_usage_errors_are_one_line(args, monkeypatch, capsys):
    block_work(monkeypatch)
    code, out, err = run_cli(args, capsys)
    assert code == 2 and one_error_line(err) and out == ""
