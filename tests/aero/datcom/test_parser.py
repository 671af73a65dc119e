"""Parser and export on the real DATCOM output files."""

import csv
import json
import math

import numpy as np
import pytest

from gncsim.aero.datcom.export import output_to_dict, table_rows, write_csv
from gncsim.aero.datcom.parser import parse_output
from gncsim.errors import GncsimInputError


@pytest.mark.parametrize("stem", ["rocket_4fin_st", "rocket_wb"])
def test_reproduces_reference_static_csv(data, stem):
    out = parse_output(data / "rocket" / f"{stem}.out")
    with open(data / "rocket" / f"{stem}.static_tables.csv", newline="") as fh:
        expected = list(csv.reader(fh))
    assert list(table_rows(out)) == expected
    assert out.ok and len(out.cases) == 1


def test_static_table_values_and_tokens(data):
    out = parse_output(data / "rocket" / "rocket_wb.out")
    t = [t for t in out.static_tables("WING-BODY") if t.condition.mach == 0.7 and t.condition.altitude == 0.0][0]
    assert t.deriv_units == "RADIAN"
    assert t.condition.xcg == pytest.approx(0.9) and t.condition.velocity == pytest.approx(238.18)
    assert t.text[0][3] == "NDM" and t.flags[0][3] == "NDM" and math.isnan(t.column("CM")[0])
    assert t.flags[1][1] == "blank" and not t.is_complete("CN")
    assert t.column("CL")[1] == pytest.approx(0.466)
    assert t.column("CLA")[0] == pytest.approx(13.35)
    first = out.static_tables()[0]
    assert first.text[0][6] == "******" and not first.mask[0, 6]


def test_build_output_configurations_dynamic_and_drag(data):
    out = parse_output(data / "rocket" / "rocket_4fin.out")
    case = out.cases[0]
    assert case.configurations == [
        "DATCOM BODY ALONE CONFIGURATION", "WING ALONE CONFIGURATION", "VERTICAL TAIL CONFIGURATION",
        "VENTRAL FIN CONFIGURATION", "WING-BODY CONFIGURATION", "BODY-VERTICAL TAIL-VENTRAL FIN CONFIGURATION",
        "WING-BODY-VERTICAL TAIL-VENTRAL FIN CONFIGURATION",
    ]
    assert len(case.static) == 7 * 16 and len(case.dynamic) == 7 * 16
    body = case.static[0]
    assert body.column("CN")[1] == pytest.approx(0.079) and body.column("XCP")[1] == pytest.approx(6.367)
    dyn = case.dynamic[0]
    assert dyn.column("CMQ")[0] == pytest.approx(-2735.0) and dyn.flags[0][5] == "NDM"
    props = case.body_properties[(0.0, 0.1)]
    assert props["base_drag"] == pytest.approx(0.06329) and math.isnan(props["pressure_drag"])


@pytest.mark.parametrize("n", range(1, 12))
def test_reads_every_sample(data, n):
    out = parse_output(data / "samples" / f"ex{n}.out")
    assert out.end_of_job and out.cases and not out.failures
    for t in out.static_tables():
        assert t.values.shape[1] == 12 and t.values.shape[0] >= 1


def test_sample_counts(data):
    ex1 = parse_output(data / "samples" / "ex1.out")
    assert len(ex1.cases) == 4 and len(ex1.static_tables()) == 6
    assert ex1.static_tables()[0].deriv_units == "DEGREE"
    assert ex1.static_tables()[0].values.shape[0] == 10  # the NDM-alpha row is dropped
    assert len(parse_output(data / "samples" / "ex3.out").static_tables()) == 38
    ex4 = parse_output(data / "samples" / "ex4.out")
    assert any("syntax error" in w for w in ex4.cases[0].warnings)


@pytest.mark.parametrize(
    "stem, kind, text, card",
    [
        ("err1_mixed", "not_run", "UNKNOWN NAMELIST NAME", "* a comment line"),
        ("err2_comment_card", "not_run", "ILLEGAL CONTROL CARD", "* comment"),
        ("err3_line_over_80_cols", "crashed", "END OF JOB", "$BODY NX=3.0"),
        ("err4_unknown_variable", "namelist_error", "FOO", "R(1)=0.0,0.05,0.05, FOO=2.0$"),
        ("err5_dollar_in_col1", "not_run", "ILLEGAL CONTROL CARD", "$BODY NX=3.0"),
        ("err6_no_section", "aborted", "SECTION CHARACTERISTICS ABSENT", None),
        ("err7_bad_wgschr", "invalid_values", "Inf/NaN", None),
        ("err8_loop_nalt_nmach", "grid_reduced", "LOOP=1", None),
    ],
)
def test_error_cases_are_reported(data, stem, kind, text, card):
    out = parse_output(data / "errors" / f"{stem}.out")
    assert not out.ok
    (failure,) = out.failures
    assert failure.kind == kind and failure.case == 1
    assert text in failure.reason
    assert failure.caseid == out.cases[0].caseid != ""
    if card is None:
        assert failure.card is None
    else:
        assert failure.card.strip().startswith(card)
    with pytest.raises(GncsimInputError, match="DATCOM case 1"):
        out.raise_for_failures()


def test_not_datcom_output_is_refused(tmp_path):
    p = tmp_path / "x.out"
    p.write_text("hello\nworld\n")
    with pytest.raises(GncsimInputError, match="not Digital DATCOM"):
        parse_output(p)
    with pytest.raises(GncsimInputError, match="cannot read"):
        parse_output(tmp_path / "missing.out")


def test_csv_and_json_export(data, tmp_path):
    out = parse_output(data / "rocket" / "rocket_4fin.out")
    files = write_csv(out, tmp_path / "csv")
    assert [f.name for f in files] == ["static_tables.csv", "dynamic_tables.csv", "cases.csv"]
    rows = list(csv.reader(open(files[1])))
    assert rows[0][:6] == ["CONFIG", "CASEID", "MACH", "ALT", "DERIV_UNITS", "ALPHA"]
    assert rows[1][6] == "348.3" and rows[1][10] == "NDM"
    d = json.loads(json.dumps(output_to_dict(out)))
    st = d["cases"][0]["static"][0]
    assert st["columns"]["CN"][1] == pytest.approx(0.079) and st["columns"]["XCP"][0] is None
    assert st["flags"]["XCP"][0] == "******"
    assert d["cases"][0]["status"] == "ok"
    assert np.isclose(d["cases"][0]["body_properties"][0]["base_drag"], 0.06329)


# ----------------------------------------------------------------------------- what is DATCOM output
_NOT_OUTPUT = [
    "DATCOM\n",
    "Digital DATCOM is a USAF program.\nIt prints tables.\n",
    "USAF DIGITAL DATCOM notes\n" + "line\n" * 100,
    "CASEID DATCOM TEST\nNEXT CASE\n",
]


@pytest.mark.parametrize("text", _NOT_OUTPUT + ["docs/datcom.md", "SOURCES.md", "FORMAT.md"])
def test_text_that_mentions_datcom_is_not_output(data, tmp_path, text):
    """A file that only mentions DATCOM is "not DATCOM output", never "DATCOM stopped with a runtime error"."""
    from datcom_helpers import ROOT

    if "\n" not in text:
        path = ROOT / text if text.startswith("docs/") else data / text
    else:
        path = tmp_path / "notes.out"
        path.write_text(text)
    assert "DATCOM" in path.read_text()
    with pytest.raises(GncsimInputError, match="not Digital DATCOM output") as err:
        parse_output(path)
    assert "runtime error" not in str(err.value)


@pytest.mark.parametrize("keep", [0.3, 0.6, 0.9])
def test_truncated_real_output_is_still_a_crash(data, keep):
    text = (data / "rocket" / "rocket_4fin_st.out").read_text()
    out = parse_output(text[: int(keep * len(text))])
    assert not out.end_of_job and out.failures[0].kind == "crashed"
    assert "runtime error" in out.failures[0].reason


# ----------------------------------------------------------------------------- CN at α = 0
def _with_cn_at_zero_alpha(text: str, table: int, cn: float) -> str:
    """The output with the α = 0 CN of static table number ``table`` changed to ``cn``."""
    lines = text.split("\n")
    seen = -1
    for i, ln in enumerate(lines):
        if "CHARACTERISTICS AT ANGLE OF ATTACK AND IN SIDESLIP" in ln:
            seen += 1
        if seen == table and ln[:8].strip() == "0.0" and ln[0] == " ":
            lines[i] = ln[:36] + f"{cn:8.3f}" + ln[44:]
            return "\n".join(lines)
    raise AssertionError("table not found")


@pytest.mark.parametrize("table", [0, 3, 7, 11, 15])
@pytest.mark.parametrize("cn", [-0.016, 0.001, 0.25])
def test_non_zero_cn_at_zero_alpha_is_flagged(data, rocket, table, cn):
    from gncsim.aero.datcom.convert import to_aero_tables

    clean = parse_output(data / "rocket" / "rocket_4fin_st.out")
    assert not any(c.zero_alpha_cn for c in clean.cases)
    out = parse_output(_with_cn_at_zero_alpha((data / "rocket" / "rocket_4fin_st.out").read_text(), table, cn))
    ((config, mach, alt, value),) = out.cases[0].zero_alpha_cn
    t = out.cases[0].static[table]
    assert (config, mach, alt) == (t.configuration, t.condition.mach, t.condition.altitude)
    assert value == pytest.approx(cn)
    assert any("at alpha = 0" in w and "four angles" in w for w in out.cases[0].warnings)
    with pytest.raises(GncsimInputError, match="at least four angles"):
        to_aero_tables([parse_output(data / "rocket" / "rocket_4fin.out"), out], rocket)


@pytest.mark.parametrize("n", range(1, 12))
def test_cambered_or_asymmetric_samples_are_not_flagged(data, n):
    """The aircraft samples have camber, incidence or section data: CN at α = 0 may be anything there."""
    out = parse_output(data / "samples" / f"ex{n}.out")
    assert not any(c.zero_alpha_cn for c in out.cases)


@pytest.mark.parametrize("cards, symmetric", [
    (["DIM M", " $BODY NX=2.0, X(1)=0.0,1.0, R(1)=0.0,0.05$", "NACA-W-4-0009"], True),
    ([" $BODY NX=2.0, X(1)=0.0,1.0, R(1)=0.0,0.05, ZU(1)=0.0,0.01$"], False),
    (["NACA-W-4-2412"], False),
    (["NACA-W-6-63-012"], False),
    ([" $SYNTHS XCG=1.0, ALIW=2.0$"], False),
    ([" $SYNTHS XCG=1.0, ZCG=-0.2$"], False),
    ([" $WGPLNF CHRDR=0.1, TWISTA=-1.0$"], False),
    ([" $WGSCHR TOVC=0.06$"], False),
    ([" $SYMFLP NDELTA=1.0$"], False),
    ([" $SYNTHS XCG=1.0, ALIW=0.0, ZCG=0.0$", "NACA-F-4-0005"], True),
])
def test_symmetric_cards(cards, symmetric):
    from gncsim.aero.datcom.parser import symmetric_cards

    assert symmetric_cards(cards) is symmetric
