"""Conversion of the BUILD outputs of the test rocket into AeroTables."""

import numpy as np
import pytest
from datcom_helpers import make_rocket

from gncsim.aero.datcom.convert import to_aero_tables
from gncsim.aero.datcom.parser import parse_output
from gncsim.errors import GncsimInputError


@pytest.fixture(scope="module")
def outputs():
    from datcom_helpers import DATA

    return [parse_output(DATA / "rocket" / "rocket_4fin.out"), parse_output(DATA / "rocket" / "rocket_4fin_st.out")]


def test_whole_rocket_slope_and_cp(outputs, rocket):
    t = to_aero_tables(outputs, rocket)
    assert t.source == "datcom" and t.fin_counts == (4,) and t.n_fin_sets == 1
    assert t.cn_alpha(0.3) == pytest.approx(13.47, abs=0.02)   # CLA + CD at α=0 (FORMAT.md §6)
    assert t.cn_alpha(2.0) == pytest.approx(10.23, abs=0.02)
    assert t.cp(0.3) == pytest.approx(1.233, abs=0.003)
    # at α → 0 body and fins keep their shares of the first row (CN 0.078 of 0.480 at 2°)
    assert t.body_cn_alpha(0.3) == pytest.approx(0.078 / 0.480 * t.cn_alpha(0.3), rel=1e-6)
    assert t.fin_rcp[0] == pytest.approx(0.05 + 0.1 / 3 * 0.24 / 0.18)
    assert t.fin_xcp[0, 1] == pytest.approx(0.9 + 0.1 * (1.6009 + 0.5034) / (0.480 - 0.078), abs=1e-3)


def test_axial_force_from_the_four_fin_configuration(outputs, rocket):
    t = to_aero_tables(outputs, rocket)
    assert t.ca(0.3) == pytest.approx(0.305)
    assert t.ca(2.0, np.radians(10.0)) == pytest.approx(0.376)
    # transonic α=0 values of the complete run are used, motor on drops the base drag
    assert t.ca(1.1) == pytest.approx(0.511)
    assert t.ca(0.3, power_on=True) == pytest.approx(0.305 - 0.06966)


def test_transonic_rows_are_interpolated_across_mach(outputs, rocket):
    t = to_aero_tables(outputs[0], rocket)  # default STMACH/TSMACH: 0.7, 0.9, 1.1 are transonic
    filled = t.notes["datcom"]["filled"]
    assert filled["body CN"] == [0.7, 0.9, 1.1]
    i5, i7, i15 = (list(t.mach).index(m) for m in (0.5, 0.7, 1.5))
    expect = t.body_cn[i5] + 0.2 / 1.0 * (t.body_cn[i15] - t.body_cn[i5])
    # DATCOM's own α rows (the small-α row, index 1, follows the interpolated slope instead)
    assert np.delete(t.body_cn[i7], 1) == pytest.approx(np.delete(expect, 1))
    # no transonic drag for the 4-fin configuration: the wing-body's CA0 change is applied
    # (0.243 printed vs 0.2972 interpolated); the complete-tables run gives 0.270
    assert t.ca(0.7) == pytest.approx(0.3204 + 0.243 - 0.2972, abs=1e-3)
    assert np.all(np.isfinite(t.fin_cn))


def test_small_angle_row_and_symmetry(outputs, rocket):
    t = to_aero_tables(outputs, rocket)
    assert t.alpha[1] == pytest.approx(np.radians(0.25))
    assert t.body_cn[:, 0] == pytest.approx(0.0) and np.all(t.fin_cn[0, :, 0] == 0.0)
    raw = to_aero_tables(outputs, rocket, slope_point_deg=None)
    assert raw.alpha[1] == pytest.approx(np.radians(2.0))
    assert raw.cn_alpha(0.3) == pytest.approx(0.480 / np.radians(2.0), rel=1e-3)  # wing-body CN at 2°


def test_two_fin_run(data):
    two = make_rocket(2)
    t = to_aero_tables(parse_output(data / "rocket" / "rocket_4fin.out"), two)
    assert t.fin_counts == (2,)
    assert t.ca(0.3) == pytest.approx(0.280)   # wing-body CA
    assert 2 * t.fin_cn_alpha(0.3) + t.body_cn_alpha(0.3) == pytest.approx(13.47, abs=0.02)


def test_needs_build_output(data, rocket):
    with pytest.raises(GncsimInputError, match="BUILD"):
        to_aero_tables(parse_output(data / "rocket" / "rocket_4fin_st.out"), rocket)
    with pytest.raises(GncsimInputError, match="DATCOM case 1"):
        to_aero_tables(parse_output(data / "errors" / "err7_bad_wgschr.out"), rocket)


# ----------------------------------------------------------------------------- real runs of gncsim's own decks
def _real(stem):
    from datcom_helpers import CALISTO_RUNS, real_output_text

    from gncsim.build import build_geometry
    from gncsim.config.loader import load_rocket_file

    geometry = build_geometry(load_rocket_file(CALISTO_RUNS[stem]).config)
    return parse_output(real_output_text(stem)), geometry


def _printed(out, configuration, altitude=0.0):
    return {t.condition.mach: t for t in out.static_tables() if t.configuration == configuration
            and t.condition.altitude == altitude}


@pytest.mark.parametrize("stem", ["calisto", "calisto_notail", "calisto_long_boattail", "rocket_4fin_st"])
def test_small_angle_cp_is_datcom_printed_cp(stem, data):
    """One DATCOM CP: the tables' CP at α → 0 is XCG − XCP·CBARR printed at the first α > 0, at every Mach,
    within the print resolution of XCP (0.001 CBARR) and CM/CN."""
    from gncsim.aero.datcom.convert import printed_cp

    if stem == "rocket_4fin_st":
        out, geometry = [parse_output(data / "rocket" / "rocket_4fin.out"),
                         parse_output(data / "rocket" / f"{stem}.out")], make_rocket(4)
        printed = _printed(out[1], "WING-BODY-VERTICAL TAIL-VENTRAL FIN CONFIGURATION")
    else:
        out, geometry = _real(stem)
        printed = _printed(out, "WING-BODY CONFIGURATION")
    t = to_aero_tables(out, geometry)
    assert len(printed) >= 8
    for mach, table in printed.items():
        i = int(np.flatnonzero(table.alpha > 0)[0])
        expect = table.condition.xcg - table.column("XCP")[i] * table.condition.cbarr
        assert printed_cp(table) == pytest.approx(expect, abs=1e-12)
        assert t.cp(mach) == pytest.approx(expect, abs=1.2e-3), mach
        # and CNα stays DATCOM's α = 0 slope of the same configuration
        k = int(np.flatnonzero(table.alpha == 0)[0])
        assert t.cn_alpha(mach) == pytest.approx(table.column("CLA")[k] + table.column("CD")[k], rel=4e-3), mach


@pytest.mark.parametrize("stem", ["calisto", "calisto_notail", "calisto_long_boattail"])
@pytest.mark.parametrize("alpha_deg", [2.0, 4.0, 8.0])
def test_tables_reproduce_printed_cn_and_cp_at_tabulated_angles(stem, alpha_deg):
    out, geometry = _real(stem)
    t = to_aero_tables(out, geometry)
    a = np.radians(alpha_deg)
    j = int(np.flatnonzero(np.isclose(t.alpha, a))[0])
    for mach, table in _printed(out, "WING-BODY CONFIGURATION").items():
        i = int(np.flatnonzero(table.alpha == alpha_deg)[0])
        cn_b = np.interp(mach, t.mach, t.body_cn[:, j])
        cn_f = 2.0 * np.interp(mach, t.mach, t.fin_cn[0, :, j])
        x_b, x_f = np.interp(mach, t.mach, t.body_xcp[:, j]), np.interp(mach, t.mach, t.fin_xcp[0])
        assert cn_b + cn_f == pytest.approx(table.column("CN")[i], abs=1.5e-3)
        if alpha_deg == 2.0:
            cp = (cn_b * x_b + cn_f * x_f) / (cn_b + cn_f)
            c = table.condition
            assert cp == pytest.approx(c.xcg - c.cbarr * table.column("CM")[i] / table.column("CN")[i], abs=1e-6)


@pytest.mark.parametrize("stem, mach, cna, cp", [
    ("calisto_notail", 1.5, 9.63, 1.737), ("calisto_notail", 2.0, 7.87, 1.572),
    ("calisto_notail_r0", 1.5, 7.02, 2.276), ("calisto_notail_r0", 2.0, 5.04, 2.235),
])
def test_the_zero_radius_deck_was_silently_wrong(stem, mach, cna, cp):
    """Real DATCOM on the deck with R = 0.0 at the base (as gncsim wrote it) and on the corrected deck
    (as gncsim writes it now; test_deck.py checks the deck): CNα 5.04 instead of 7.87 at Mach 2 and the CP
    0.66 m (5 calibres) aft, with DATCOM reporting no error (CP as gncsim defines it, printed_cp)."""
    out, geometry = _real(stem)
    assert out.ok
    t = to_aero_tables(out, geometry)
    assert t.cn_alpha(mach) == pytest.approx(cna, abs=0.01)
    assert t.cp(mach) == pytest.approx(cp, abs=0.003)
    body = _printed(out, "DATCOM BODY ALONE CONFIGURATION")[mach]
    body_slope = (body.column("CLA") + body.column("CD"))[body.alpha == 0][0]  # CNα of the body
    if stem.endswith("_r0"):
        assert body_slope == pytest.approx(0.0, abs=0.05)  # the body lost its linear normal force
    else:
        assert body_slope > 1.5
