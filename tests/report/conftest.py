"""Output folders of every kind, made once per session by the real commands."""

from __future__ import annotations

import pytest
from report_helpers import CALISTO, CALISTO_MC, NDRT, NDRT_LOG, cli


@pytest.fixture(scope="session")
def flight_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("fly") / "calisto"
    r = cli("fly", CALISTO, "--out", d, "--plots", "--kml")
    assert r.exit_code == 0, r.stderr
    return d


@pytest.fixture(scope="session")
def mc_dir(tmp_path_factory):
    from gncsim.dispersion.commands import montecarlo_command

    d = tmp_path_factory.mktemp("mc") / "run"
    code = montecarlo_command(CALISTO_MC, 8, seed=3, out=d, json_output=True, workers=1, progress=False, kml=True,
                              require=["apogee_m.p05 > 3000", "landing_radius_m.p95 < 100"])
    assert code == 1  # the second requirement fails
    return d


@pytest.fixture(scope="session")
def sweep_dir(tmp_path_factory):
    from gncsim.dispersion.commands import sweep_command

    d = tmp_path_factory.mktemp("sweep") / "wind"
    assert sweep_command(CALISTO, ["environment.wind.speed=0:6:2"], json_output=True, out=d, workers=1,
                         progress=False) == 0
    return d


@pytest.fixture(scope="session")
def compare_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("compare") / "ndrt"
    r = cli("compare", NDRT, "--log", NDRT_LOG, "--preset", "ndrt_2020", "--out", d)
    assert r.exit_code == 0, r.stderr
    return d


@pytest.fixture(scope="session")
def folders(flight_dir, mc_dir, sweep_dir, compare_dir):
    return {"flight": flight_dir, "montecarlo": mc_dir, "sweep": sweep_dir, "comparison": compare_dir}
