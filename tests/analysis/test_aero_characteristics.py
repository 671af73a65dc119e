"""``gncsim aero``: the estimator's and DATCOM's coefficients against Mach, the drag build-up, the margin in flight."""

from __future__ import annotations

import importlib.util
import json
import lzma
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from gncsim.cli import app

ROOT = Path(__file__).resolve().parents[2]
ROCKETS = ROOT / "rockets"
DATCOM = ROOT / "tests" / "data" / "datcom"


def _aero(*args):
    res = CliRunner().invoke(app, ["aero", *map(str, args)])
    return res


def _at(curves: dict, key: str, mach: float) -> float:
    i = int(np.argmin(np.abs(np.asarray(curves["mach"]) - mach)))
    assert abs(curves["mach"][i] - mach) < 1e-9, f"Mach {mach} not on the grid"
    return curves[key][i]


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("aero_vs_datcom", ROOT / "benchmarks" / "aero_vs_datcom.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def calisto_json():
    res = _aero(ROCKETS / "calisto.yaml", "--json")
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


def test_estimator_curves_are_the_estimators_tables(calisto_json):
    from gncsim.aero.drag_buildup import drag_breakdown
    from gncsim.aero.estimator import estimate_tables
    from gncsim.build import build_geometry
    from gncsim.config.loader import load_rocket_file

    g = build_geometry(load_rocket_file(ROCKETS / "calisto.yaml").config)
    est = estimate_tables(g)
    e = calisto_json["estimator"]
    for m in (0.3, 0.9, 2.0):
        assert _at(e, "cn_alpha", m) == pytest.approx(est.cn_alpha(m), rel=1e-12)
        assert _at(e, "cp_m", m) == pytest.approx(est.cp(m), rel=1e-12)
    assert _at(e, "cn_alpha", 0.3) == pytest.approx(10.67, abs=0.01)  # docs/aero.md, against DATCOM's 10.69
    d = drag_breakdown(g, [0.3], fin_profile=est.notes["fin_profile"])
    parts = {k: _at({"mach": e["mach"], **{k: v}}, k, 0.3) for k, v in e["drag_breakdown"].items()}
    assert parts["total"] == pytest.approx(float(d["ca0_power_off"][0]), rel=1e-12)
    assert _at(e, "ca0_power_off", 0.3) == pytest.approx(parts["total"], rel=1e-9)
    categories = sum(v for k, v in parts.items() if k not in ("total", "base, power on"))
    assert categories == pytest.approx(parts["total"], rel=1e-12)
    assert parts["body friction"] == pytest.approx(float(d["friction_body"][0]))


def test_drag_curve_column_is_the_published_curve(calisto_json):
    mach, cd = np.loadtxt(ROCKETS / "data" / "calisto_power_off_drag.csv", delimiter=",", unpack=True)
    for m in (0.3, 0.6, 1.5):
        assert _at(calisto_json["drag_curve"], "ca0_power_off", m) == pytest.approx(np.interp(m, mach, cd), rel=1e-6)


def test_margin_at_rail_exit_is_the_flights(calisto_json, calisto_result):
    """The margin of ``aero`` is the one ``fly`` reports, and its curve passes through it."""
    m = calisto_json["static_margin"]
    summary = calisto_result.summary()
    assert m["rail_exit_cal"] == pytest.approx(summary["static_margin_rail_exit_cal"], rel=1e-9)
    assert m["rail_exit_time_s"] == pytest.approx(summary["rail_exit_time_s"], rel=1e-9)
    t, margin, xcg, cp = (np.asarray(m[k]) for k in ("time_s", "margin_cal", "xcg_m", "cp_m"))
    assert np.interp(m["rail_exit_time_s"], t, margin) == pytest.approx(m["rail_exit_cal"], abs=0.02)
    assert t[-1] == pytest.approx(summary["apogee_time_s"], abs=0.02)  # flown to apogee only
    np.testing.assert_allclose(margin, (cp - xcg) / 0.127, rtol=1e-12)
    # burning moves the CG forward from the wet CG (1.499 m) to the dry one (1.383 m): the margin grows
    assert xcg[0] == pytest.approx(1.498798, abs=1e-6) and xcg[-1] == pytest.approx(1.382825, abs=1e-6)
    assert margin[-1] > m["rail_exit_cal"] + 0.5
    assert m["min_after_rail_exit_cal"] <= margin[t >= m["rail_exit_time_s"]].min() + 1e-12


def test_validate_margin_is_the_margin_on_the_pad_at_mach_0_3(calisto_json):
    """``validate``'s margin (wet mass, Mach 0.3) is the aero command's pad CG against its Mach 0.3 CP."""
    import re

    res = CliRunner().invoke(app, ["validate", str(ROCKETS / "calisto.yaml")])
    validate = float(re.search(r"static margin at Mach 0.3 (-?[0-9.]+) cal", res.stdout).group(1))
    m = calisto_json["static_margin"]
    cp03 = _at(calisto_json["drag_curve"], "cp_m", 0.3)  # the flown tables' CP
    assert (cp03 - m["xcg_m"][0]) / 0.127 == pytest.approx(validate, abs=0.005)


def test_datcom_tables_of_the_rocket_file_side_by_side(bench):
    """``aero.source: datcom`` with ``tables``: DATCOM's columns are its printed CNα (CLA + CD) and CP."""
    res = _aero(DATCOM / "rocket_4fin.yaml", "--json")
    assert res.exit_code == 0, res.output
    d = json.loads(res.stdout)
    printed = bench.datcom_rows(DATCOM / "rocket" / "rocket_4fin.out")
    for m in (0.3, 1.5, 2.0):
        assert _at(d["datcom"], "cn_alpha", m) == pytest.approx(printed[m]["cna"], rel=0.005), m
        assert _at(d["datcom"], "cp_m", m) == pytest.approx(printed[m]["cp"], abs=0.005), m
        assert _at(d["datcom"], "ca0_power_off", m) == pytest.approx(printed[m]["ca0"], abs=0.002), m
    assert "aero.tables" in d["datcom"]["origin"]
    assert d["static_margin"]["source"] == "datcom" and d["drag_curve"] is None
    text = _aero(DATCOM / "rocket_4fin.yaml").stdout
    assert "CNα DATCOM" in text and "13.470" in text  # DATCOM's value at Mach 0.3, printed


def test_a_stored_datcom_output_given_on_the_command_line(tmp_path, bench):
    out = tmp_path / "calisto.out"
    with lzma.open(DATCOM / "rocket" / "calisto.out.xz", "rt") as fh:
        out.write_text(fh.read())
    res = _aero(ROCKETS / "calisto.yaml", "--datcom", out, "--json")
    assert res.exit_code == 0, res.output
    d = json.loads(res.stdout)
    printed = bench.datcom_rows(out.read_text())
    for m in (0.3, 2.0):
        assert _at(d["datcom"], "cn_alpha", m) == pytest.approx(printed[m]["cna"], rel=0.005)
    assert d["static_margin"]["source"] == "estimator + drag curve"  # the flight still flies its own source


def test_plots_and_json_file(tmp_path):
    from gncsim.analysis.aero_characteristics import AERO_PLOTS

    res = _aero(ROCKETS / "calisto.yaml", "--plots", "--out", tmp_path / "a")
    assert res.exit_code == 0, res.output
    for name in AERO_PLOTS:
        assert (tmp_path / "a" / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    saved = json.loads((tmp_path / "a" / "aero.json").read_text())
    rail = next(line for line in res.stdout.splitlines() if line.strip().startswith("rail exit")).split()
    assert float(rail[-1]) == pytest.approx(saved["static_margin"]["rail_exit_cal"], abs=0.005)
    assert float(rail[2]) == pytest.approx(saved["static_margin"]["rail_exit_time_s"], abs=0.005)
    assert [l for l in res.stdout.splitlines() if l.startswith("wrote ")]


#: (what is wrong, arguments after ``aero``, text of the one error line)
BAD = [
    ("missing rocket file", ["nope.yaml"], "not found"),
    ("bad rocket field", ["{bad}"], "fins[0].count"),
    ("missing --datcom file", [str(ROCKETS / "calisto.yaml"), "--datcom", "missing.out"], "--datcom"),
    ("--datcom not DATCOM output", [str(ROCKETS / "calisto.yaml"), "--datcom", str(ROCKETS / "calisto.yaml")],
     "not Digital DATCOM output"),
    ("--datcom a failed DATCOM case", [str(ROCKETS / "calisto.yaml"), "--datcom",
                                       str(DATCOM / "errors" / "err1_mixed.out")], "--datcom"),
    ("--datcom of another rocket", [str(ROCKETS / "calisto.yaml"), "--datcom",
                                    str(DATCOM / "rocket" / "rocket_4fin_st.out")], "for another rocket"),
    ("--out is a file", [str(ROCKETS / "calisto.yaml"), "--out", "{file}"], "--out"),
]


@pytest.mark.parametrize("what,args,text", BAD, ids=[b[0] for b in BAD])
def test_bad_input_exits_2_with_one_line_and_writes_nothing(what, args, text, tmp_path, monkeypatch, rocket_text):
    monkeypatch.chdir(tmp_path)
    bad = tmp_path / "bad.yaml"
    bad.write_text(rocket_text.replace("count: 4", "count: -4"))
    a_file = tmp_path / "a_file"
    a_file.write_text("x")
    args = [a.format(bad=bad, file=a_file) for a in args]
    before = sorted(p.name for p in tmp_path.iterdir())
    res = CliRunner().invoke(app, ["aero", *args, "--plots"])
    assert res.exit_code == 2, res.output
    lines = [line for line in res.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in res.stderr and text in lines[0], res.stderr
    assert res.stdout == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == before
