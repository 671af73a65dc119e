"""docs/aero.md's drag tables are what the benchmark computes from the published drag of the example rockets."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("aero_drag_vs_curves", ROOT / "benchmarks" / "aero_drag_vs_curves.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def results(bench):
    return [bench.compare(name) for name in bench.ROCKETS]


def test_docs_tables_are_the_benchmark_output(bench, results):
    doc = (ROOT / "docs" / "aero.md").read_text()
    for table in bench.tables(results):
        assert table in doc, "run: python benchmarks/aero_drag_vs_curves.py --write"


def test_published_drag_is_what_the_files_fly(results):
    """The "published" column is the rocket files' own drag data (rockets/data/SOURCES.md)."""
    by_name = {r["name"]: r for r in results}
    assert by_name["NDRT 2020"]["cd_pub"] == pytest.approx(0.44)
    bella = dict(zip((0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8), by_name["Bella Lui 2020"]["cd_pub"]))
    # the acceptance-case table: 0.43 from M 0.04 to 0.28, 0.44 from 0.29 to 0.45, 0.46 from 0.49 up
    assert bella[0.1] == pytest.approx(0.43) and bella[0.4] == pytest.approx(0.44) and bella[0.8] == pytest.approx(0.46)
    # RocketPy's Calisto curve (FLIGHTS.md): Cd(0.1) = 0.4019, Cd(0.3) = 0.3815, Cd(0.5) = 0.3812, Cd(0.8) = 0.4011
    cal = by_name["Calisto"]["cd_pub"]
    assert [cal[0], cal[2], cal[4], cal[7]] == pytest.approx([0.4019, 0.3815, 0.3812, 0.4011], abs=1e-3)


def test_breakdown_adds_up(results):
    for r in results:
        assert sum(r["breakdown"].values()) == pytest.approx(r["ca0"], rel=1e-12)
        # a smoother skin never adds drag, and friction is the largest single term at the default finish
        assert r["roughness"] == sorted(r["roughness"])
        assert max(r["breakdown"], key=r["breakdown"].get) == "body friction"
