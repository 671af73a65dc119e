"""The estimator's normal force against every valid real DATCOM output of tests/data/datcom/rocket/.

The ``*_r0`` runs are left out: their decks end the body at radius 0, and DATCOM's supersonic body
is wrong for them (tests/data/datcom/SOURCES.md).
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "aero" / "datcom"))
from datcom_helpers import CALISTO_RUNS, real_output_text  # noqa: E402

VALID = ("calisto", "calisto_notail", "calisto_long_boattail", "rocket_4fin_st")


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("aero_vs_datcom", ROOT / "benchmarks" / "aero_vs_datcom.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _case(bench, stem):
    from gncsim.aero.estimator import estimate_tables
    from gncsim.build import build_geometry
    from gncsim.config.loader import load_rocket_file

    g = bench.test_rocket() if stem == "rocket_4fin_st" else build_geometry(load_rocket_file(CALISTO_RUNS[stem]).config)
    return g, estimate_tables(g), bench.datcom_rows(real_output_text(stem))


@pytest.mark.parametrize("stem", VALID)
def test_subsonic_cn_alpha_and_cp_agree_with_datcom(bench, stem):
    """Within 2 % and 0.35 calibre at Mach 0.1–0.7, with or without a boat tail (the boat tail once cost 10–14 %)."""
    g, est, rows = _case(bench, stem)
    subsonic = {m: d for m, d in rows.items() if m <= 0.7}
    assert len(subsonic) >= 4
    for m, d in subsonic.items():
        assert est.cn_alpha(m) == pytest.approx(d["cna"], rel=0.02), m
        assert abs(est.cp(m) - d["cp"]) / g.diameter < 0.35, m


def test_boat_tail_no_longer_costs_normal_force(bench):
    """DATCOM gives Calisto with and without its boat tail nearly the same CNα; so does the estimator."""
    _, with_tail, rows_tail = _case(bench, "calisto")
    _, no_tail, rows_none = _case(bench, "calisto_notail")
    for m in (0.1, 0.3, 0.5, 0.7):
        datcom_ratio = rows_tail[m]["cna"] / rows_none[m]["cna"]
        assert with_tail.cn_alpha(m) / no_tail.cn_alpha(m) == pytest.approx(datcom_ratio, abs=0.015)


def test_barrowman_method_keeps_the_boat_tail_lift(bench):
    from gncsim.aero.estimator import estimate_tables

    g, est, rows = _case(bench, "calisto")
    barrowman = estimate_tables(g, mach=np.array([0.2, 0.3, 0.4]), fin_body_interference="barrowman")
    # RocketPy's Barrowman boat tail: −1.061/rad; the fins lose the carry-over
    assert est.cn_alpha(0.3) - barrowman.cn_alpha(0.3) > 1.0 + 1.5


@pytest.mark.parametrize("stem", ["calisto", "calisto_notail"])
def test_low_supersonic_cn_alpha_within_5_percent(bench, stem):
    """OpenRocket's transonic band (0.9–1.5) for the fin slope: Mach 1.1–1.2 within 5 % (it was +6 to +12 %)."""
    _, est, rows = _case(bench, stem)
    for m in (1.1, 1.2):
        assert est.cn_alpha(m) == pytest.approx(rows[m]["cna"], rel=0.05), m


#: stem -> largest |estimator/DATCOM − 1| of CNα at Mach 1.1–3 measured today (docs/aero.md, "supersonic"):
#: a regression guard, not the goal of 5 % (which the body's supersonic lift, missing, keeps out of reach).
SUPERSONIC_BOUND = {"calisto": 0.12, "calisto_notail": 0.10, "calisto_long_boattail": 0.20, "rocket_4fin_st": 0.085}


@pytest.mark.parametrize("stem", VALID)
def test_supersonic_cn_alpha_bounds(bench, stem):
    _, est, rows = _case(bench, stem)
    supersonic = {m: d for m, d in rows.items() if 1.1 <= m <= 3.0}
    assert len(supersonic) >= 3
    worst = max(abs(est.cn_alpha(m) / d["cna"] - 1.0) for m, d in supersonic.items())
    assert worst <= SUPERSONIC_BOUND[stem]


def test_docs_supersonic_table_is_the_benchmark_output(bench):
    text = (ROOT / "docs" / "aero.md").read_text()
    start, end = "<!-- supersonic:start -->\n", "\n<!-- supersonic:end -->"
    assert text[text.index(start) + len(start):text.index(end)] == bench.supersonic_table()
