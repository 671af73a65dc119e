"""docs/aero.md says what the benchmark computes from the real DATCOM outputs, with gncsim's one DATCOM CP."""

import importlib.util
import lzma

import pytest
from datcom_helpers import DATA, ROOT


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("aero_vs_datcom", ROOT / "benchmarks" / "aero_vs_datcom.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_docs_tables_are_the_benchmark_output(bench):
    from gncsim.aero.estimator import estimate_tables
    from gncsim.build import build_geometry
    from gncsim.config.loader import load_rocket_file

    doc = (ROOT / "docs" / "aero.md").read_text()
    test = bench.comparison_table(estimate_tables(bench.test_rocket()), bench.datcom_rows(DATA / "rocket" / "rocket_4fin_st.out"), 0.10)
    geometry = build_geometry(load_rocket_file(ROOT / "rockets" / "calisto.yaml").config)
    rows = bench.datcom_rows(lzma.open(DATA / "rocket" / "calisto.out.xz", "rt").read())
    calisto = bench.comparison_table(estimate_tables(geometry), rows, geometry.diameter)
    assert test in doc and calisto in doc, "run: python benchmarks/aero_vs_datcom.py --write"


def test_docs_cp_is_the_cp_of_the_tables_flights_use(bench):
    """The "CP DATCOM" column is the small-α CP of the tables that `datcom --run` prints and flights use."""
    from datcom_helpers import CALISTO_RUNS, real_output_text

    from gncsim.aero.datcom import parse_output, to_aero_tables
    from gncsim.build import build_geometry
    from gncsim.config.loader import load_rocket_file

    geometry = build_geometry(load_rocket_file(CALISTO_RUNS["calisto"]).config)
    text = real_output_text("calisto")
    tables = to_aero_tables(parse_output(text), geometry)
    for mach, row in bench.datcom_rows(text).items():
        if mach not in (0.95, 1.05):  # transonic rows: the tables fly the wing-body's (FORMAT.md §5)
            assert tables.cp(mach) == pytest.approx(row["cp"], abs=2e-3), mach
            # the slope of the tables is the wing-body's CLA + CD: CD of the whole rocket is up to 0.04 higher
            assert tables.cn_alpha(mach) == pytest.approx(row["cna"], rel=6e-3), mach
