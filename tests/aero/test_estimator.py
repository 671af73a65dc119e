"""Tests of gncsim.aero.estimator against closed forms and the DATCOM test rocket."""

import math

import numpy as np
import pytest

from gncsim.aero.estimator import (
    TRANSONIC_BAND,
    body_components,
    body_normal_force,
    body_normal_force_slope,
    default_alpha_grid,
    default_mach_grid,
    estimate_tables,
    fin_aspect_ratio,
    fin_cp,
    fin_normal_force_slope,
    fin_rcp,
    fin_span_ratio,
    apparent_mass_factor,
    interference_factor,
    nose_properties,
    potential_flow_end,
)
from gncsim.vehicle.geometry import FinSet, Nose, RocketGeometry, Transition

R = 0.05
A_REF = math.pi * R**2

# DATCOM (FORMAT.md §6, rocket_4fin_st, sea level): Mach -> (CNα per rad, CP m from the nose, CA0)
DATCOM = {
    0.1: (13.38, 1.230, 0.363),
    0.3: (13.47, 1.233, 0.305),
    0.5: (13.78, 1.238, 0.283),
    0.7: (14.35, 1.245, 0.270),
    0.9: (14.36, 1.244, 0.258),
    1.1: (16.56, 1.206, 0.511),
    1.5: (12.55, 1.110, 0.470),
    2.0: (10.23, 1.018, 0.420),
}


def make_fins(**kw):
    args = dict(count=4, root_chord=0.12, tip_chord=0.06, span=0.10, sweep_length=0.10 * math.tan(math.radians(30.0)),
                thickness=0.005, station=1.38, body_radius=R)
    args.update(kw)
    return FinSet(**args)


def datcom_rocket(fins=True):
    """The DATCOM test rocket: 0.30 m tangent ogive, r 0.05, 1.50 m long, 4 fins (NACA 0005 ≈ 5 mm)."""
    return RocketGeometry(
        nose=Nose("tangent_ogive", 0.30, R),
        body_length=1.20,
        fin_sets=(make_fins(),) if fins else (),
        extra={"fin_profile": "airfoil"},
    )


@pytest.fixture(scope="module")
def tables():
    return estimate_tables(datcom_rocket())


# ------------------------------------------------------------ DATCOM acceptance
@pytest.mark.parametrize("mach", [0.3, 2.0])
def test_cn_alpha_within_10_percent_of_datcom(tables, mach):
    assert tables.cn_alpha(mach) == pytest.approx(DATCOM[mach][0], rel=0.10)


def test_cp_within_half_calibre_of_datcom_at_mach_0_3(tables):
    assert abs(tables.cp(0.3) - DATCOM[0.3][1]) < 0.05


def test_subsonic_build_up_reproduces_hand_check(tables):
    # Barrowman body 2.0 at 0.139 m + Diederich fins with K = (1+τ)² → 13.44/rad at 1.237 m (DESIGN.md);
    # DATCOM 4.2.1.1 scales the body by k₂ − k₁ = 0.968 (Lamb, l/d = 15): body 1.936, fins 11.44 at 1.38 + 0.0
    k = apparent_mass_factor(15.0)
    fins = 13.44 - 2.0
    assert tables.cn_alpha(0.3) == pytest.approx(2.0 * k + fins, abs=0.05)
    x_fins = (13.44 * 1.237 - 2.0 * 0.139) / fins
    assert tables.cp(0.3) == pytest.approx((2.0 * k * 0.139 + fins * x_fins) / (2.0 * k + fins), abs=0.003)


def test_supersonic_cn_alpha_hand_check(tables):
    # Ackeret 4/β (1 − 1/(2βA)) × K at M 2: 10.19/rad with the Barrowman body 2.0 (DESIGN.md); body 2(k₂ − k₁)
    assert tables.cn_alpha(2.0) == pytest.approx(10.19 - 2.0 * (1.0 - apparent_mass_factor(15.0)), abs=0.05)


def test_body_alone_matches_barrowman_and_datcom():
    t = estimate_tables(datcom_rocket(fins=False))
    assert t.n_fin_sets == 0
    # DATCOM's body alone (rocket_body_xcg0.out, Mach 0.3): CLA = 1.94/rad, from 2(k₂ − k₁) of 4.2.1.1
    assert t.cn_alpha(0.3) == pytest.approx(1.94, rel=0.005)
    assert t.cp(0.3) == pytest.approx(0.139, abs=0.002)


def test_axial_force_size_and_transonic_rise(tables):
    ca03 = tables.ca(0.3)
    assert 0.30 <= ca03 <= 0.45
    assert tables.ca(0.5) < tables.ca(0.9) < tables.ca(1.0)
    assert tables.ca(1.05) > 1.3 * tables.ca(0.7)
    peak = tables.mach[np.argmax(tables.ca_power_off[:, 0])]
    assert 0.95 <= peak <= 1.2
    assert tables.ca(2.0) < tables.ca(1.05)


def test_power_on_reduces_only_base_drag(tables):
    assert np.all(tables.ca_power_on <= tables.ca_power_off)
    d = tables.notes["drag"]
    diff = d["ca0_power_off"] - d["ca0_power_on"]
    # default exhaust radius: half the base radius -> a quarter of the base area
    np.testing.assert_allclose(diff, 0.25 * d["base"], rtol=1e-12)


# ------------------------------------------------------------ table structure
def test_table_shapes_and_grids(tables):
    nM, nA = len(tables.mach), len(tables.alpha)
    assert tables.source == "estimator"
    assert tables.fin_cn.shape == (1, nM, nA)
    assert tables.fin_counts == (4,)
    assert tables.reference_area == pytest.approx(A_REF)
    assert tables.reference_length == pytest.approx(0.1)
    m = default_mach_grid()
    assert m[0] == pytest.approx(0.01) and m[-1] == pytest.approx(3.0)
    band = m[(m >= 0.8) & (m <= 1.3)]
    assert np.max(np.diff(band)) <= 0.0201
    a = default_alpha_grid()
    assert a[0] == 0.0 and a[1] <= math.radians(0.2) and a[-1] >= math.radians(20.0)


def test_explicit_grids_are_used():
    t = estimate_tables(datcom_rocket(), mach=np.array([0.3, 2.0]), alpha=np.radians([0.0, 0.1, 5.0]), reference_length=0.2)
    assert t.body_cn.shape == (2, 3) and t.reference_length == 0.2


def test_cn_grows_with_alpha_and_cp_stays_on_body(tables):
    g = datcom_rocket()
    total = tables.body_cn + 2.0 * tables.fin_cn[0]
    assert np.all(np.diff(total, axis=1) > 0.0)
    assert np.all(tables.body_xcp >= 0.0) and np.all(tables.body_xcp <= g.length)
    assert np.all(tables.fin_xcp >= 1.38) and np.all(tables.fin_xcp <= 1.50)
    # the crossflow lift acts at the planform centroid, aft of the nose: the body CP moves aft with α
    assert np.all(np.diff(tables.body_xcp, axis=1) >= -1e-12)
    # the crossflow term makes body CN/α grow with α
    i = np.searchsorted(tables.mach, 0.3)
    j = np.searchsorted(tables.alpha, math.radians(10.0))
    assert tables.body_cn[i, j] / math.sin(tables.alpha[j]) > 2.1


def test_body_crossflow_is_second_order_at_small_alpha():
    g = datcom_rocket(fins=False)
    a = np.radians([0.0, 0.1, 1.0])
    cn, xcp = body_normal_force(g, [0.3], a)
    assert cn[0, 0] == 0.0 and xcp[0, 0] == pytest.approx(0.139, abs=0.002)
    # at 0.1° the slope is within 2 % of the potential value 2(k₂ − k₁), and the excess grows like α
    potential = 2.0 * apparent_mass_factor(g.length / g.diameter)
    excess_01 = cn[0, 1] / a[1] - potential
    excess_1 = cn[0, 2] / a[2] - potential
    assert 0.0 < excess_01 < 0.04
    assert excess_1 / excess_01 == pytest.approx(10.0, rel=0.02)


def test_fin_rcp_and_interference_of_test_rocket(tables):
    fs = make_fins()
    assert fin_span_ratio(fs) == pytest.approx(1.0 / 3.0)
    assert interference_factor(fs) == pytest.approx(16.0 / 9.0)
    assert tables.fin_rcp[0] == pytest.approx(0.05 + 0.10 / 3.0 * (0.12 + 0.12) / 0.18)
    assert fin_rcp(fs) == tables.fin_rcp[0]


# ------------------------------------------------------------ closed forms
def test_conical_nose_slope_two_and_cp_two_thirds():
    nose = Nose("conical", 0.4, R)
    g = RocketGeometry(nose=nose, body_length=0.0)
    cna, xcp = body_normal_force_slope(g, "barrowman")
    assert cna == pytest.approx(2.0, rel=1e-12)
    assert xcp == pytest.approx(2.0 / 3.0 * 0.4, rel=1e-4)
    cna_d, xcp_d = body_normal_force_slope(g)
    assert cna_d == pytest.approx(2.0 * apparent_mass_factor(4.0), rel=1e-12) and xcp_d == pytest.approx(xcp, rel=1e-12)
    props = nose_properties(nose)
    assert props["volume"] == pytest.approx(math.pi * R**2 * 0.4 / 3.0, rel=1e-5)
    assert props["planform_centroid"] == pytest.approx(2.0 / 3.0 * 0.4, rel=1e-4)


def test_tangent_ogive_cp_matches_closed_form_volume():
    L = 0.30
    rho = (R * R + L * L) / (2.0 * R)
    # closed-form volume of a tangent ogive
    vol = math.pi * (L * rho**2 - L**3 / 3.0 - (rho - R) * rho**2 * math.asin(L / rho))
    x_expected = L - vol / (math.pi * R**2)
    assert nose_properties(Nose("tangent_ogive", L, R))["cp"] == pytest.approx(x_expected, abs=1e-5)


def test_boat_tail_has_negative_slope_and_cp_inside_it():
    bt = Transition(station=1.5, length=0.1, fore_radius=R, aft_radius=0.035)
    g = RocketGeometry(nose=Nose("tangent_ogive", 0.3, R), body_length=1.2, transitions=(bt,))
    comps = body_components(g, "barrowman")
    tail = comps[1]
    assert tail["cn_alpha"] == pytest.approx(2.0 * (0.035**2 - R**2) / R**2)
    assert tail["cn_alpha"] < 0.0
    assert bt.station < tail["xcp"] < bt.station + bt.length
    cna, _ = body_normal_force_slope(g, "barrowman")
    assert cna == pytest.approx(2.0 + tail["cn_alpha"])
    # DATCOM 4.2.1.1: x₀ = 0.378 l + 0.527 x₁ = 0.378·1.6 + 0.527·1.5 = 1.395 m, ahead of the boat tail: no tail lift
    assert potential_flow_end(g) == pytest.approx(0.378 * 1.6 + 0.527 * 1.5)
    assert [c["name"] for c in body_components(g)] == ["nose"]


def test_boat_tail_lifts_ahead_of_the_end_of_potential_flow():
    # a long boat tail from 1.0 m to 1.6 m: x₀ = 0.378·1.6 + 0.527·1.0 = 1.1318 m, so 0.1318 m of it lifts
    bt = Transition(station=1.0, length=0.6, fore_radius=R, aft_radius=0.02)
    g = RocketGeometry(nose=Nose("tangent_ogive", 0.3, R), body_length=0.7, transitions=(bt,))
    x0 = potential_flow_end(g)
    assert x0 == pytest.approx(1.1318)
    r0 = R + (0.02 - R) * (x0 - 1.0) / 0.6
    k = apparent_mass_factor(g.length / g.diameter)
    tail = body_components(g)[1]
    assert tail["cn_alpha"] == pytest.approx(k * 2.0 * (r0**2 - R**2) / R**2, rel=1e-9)
    assert 1.0 < tail["xcp"] < x0
    # a flare keeps its whole slope
    flare = Transition(station=1.0, length=0.2, fore_radius=R, aft_radius=0.07)
    gf = RocketGeometry(nose=Nose("tangent_ogive", 0.3, R), body_length=0.7, transitions=(flare,))
    kf = apparent_mass_factor(gf.length / gf.diameter)
    assert body_components(gf)[1]["cn_alpha"] == pytest.approx(kf * 2.0 * (0.07**2 - R**2) / R**2, rel=1e-9)


@pytest.mark.parametrize("fineness, k1, k2", [(2.0, 0.209, 0.702), (4.0, 0.082, 0.860), (6.0, 0.045, 0.918), (10.0, 0.021, 0.960)])
def test_apparent_mass_factor_is_lambs_table(fineness, k1, k2):
    # Lamb, Hydrodynamics §373, the table of k₁, k₂ for prolate spheroids (a/b = 2, 4, 6, 10)
    assert apparent_mass_factor(fineness) == pytest.approx(k2 - k1, abs=2e-3)


def test_apparent_mass_factor_limits():
    assert apparent_mass_factor(1.0) == pytest.approx(0.0, abs=1e-3)  # a sphere: k₁ = k₂ = 1/2
    assert apparent_mass_factor(200.0) == pytest.approx(1.0, abs=1e-3)
    f = np.linspace(1.5, 40, 50)
    assert np.all(np.diff([apparent_mass_factor(x) for x in f]) > 0)


def _unswept(aspect):
    # zero mid-chord sweep: sweep_length = (c_r − c_t)/2; rectangular panels of given A = 2 s²/S
    c = 0.1
    s = aspect * c / 2.0
    return FinSet(count=4, root_chord=c, tip_chord=c, span=s, sweep_length=0.0, thickness=0.003, station=1.0, body_radius=R)


@pytest.mark.parametrize("aspect", [0.5, 1.0, 2.0, 4.0, 8.0])
def test_fin_slope_is_the_diederich_family_at_low_mach(aspect):
    fs = _unswept(aspect)
    per_area = float(fin_normal_force_slope(fs, 0.0, A_REF, interference=False)) * A_REF / fs.area
    assert fin_aspect_ratio(fs) == pytest.approx(aspect)
    assert per_area == pytest.approx(2.0 * math.pi * aspect / (2.0 + math.sqrt(4.0 + aspect**2)), rel=1e-12)


def test_fin_slope_limits_and_prandtl_glauert():
    # slender-wing limit πA/2 and high-aspect-ratio limit 2π
    fs = _unswept(0.01)
    assert float(fin_normal_force_slope(fs, 0.0, A_REF, interference=False)) * A_REF / fs.area == pytest.approx(math.pi * 0.01 / 2.0, rel=1e-3)
    fs = _unswept(1000.0)
    assert float(fin_normal_force_slope(fs, 0.0, A_REF, interference=False)) * A_REF / fs.area == pytest.approx(2.0 * math.pi, rel=3e-3)
    # compressibility raises the subsonic slope: A β in place of A
    fs = _unswept(2.0)
    b = math.sqrt(1.0 - 0.6**2)
    expect = 2.0 * math.pi * 2.0 / (2.0 + math.sqrt(4.0 + (2.0 * b) ** 2))
    assert float(fin_normal_force_slope(fs, 0.6, A_REF, interference=False)) * A_REF / fs.area == pytest.approx(expect, rel=1e-12)


def test_supersonic_fin_slope_is_ackeret_with_tip_loss():
    fs = make_fins()
    A = fin_aspect_ratio(fs)
    for m in (1.5, 2.0, 3.0):
        b = math.sqrt(m * m - 1.0)
        expect = 4.0 / b * (1.0 - 1.0 / (2.0 * b * A)) * fs.area / A_REF * interference_factor(fs)
        assert float(fin_normal_force_slope(fs, m, A_REF)) == pytest.approx(expect, rel=1e-12)


def test_transonic_blend_is_continuous_and_bounded():
    fs = make_fins()
    m = np.linspace(0.5, 2.5, 4001)
    cna = np.asarray(fin_normal_force_slope(fs, m, A_REF))
    assert np.all(np.isfinite(cna)) and np.all(cna > 0.0)
    assert np.max(np.abs(np.diff(cna))) < 0.01  # no jump on a 0.0005 Mach step
    for edge in TRANSONIC_BAND:
        lo, hi = fin_normal_force_slope(fs, [edge - 1e-7, edge + 1e-7], A_REF)
        assert lo == pytest.approx(hi, rel=1e-5)
    xf = np.asarray(fin_cp(fs, m))
    assert np.max(np.abs(np.diff(xf))) < 1e-3


def test_fin_cp_barrowman_subsonic_and_fleeman_supersonic():
    fs = make_fins()
    cr, ct, xt = fs.root_chord, fs.tip_chord, fs.sweep_length
    barrowman = fs.station + xt / 3.0 * (cr + 2 * ct) / (cr + ct) + (cr + ct - cr * ct / (cr + ct)) / 6.0
    assert float(fin_cp(fs, 0.3)) == pytest.approx(barrowman, abs=1e-12)
    A = fin_aspect_ratio(fs)
    b = math.sqrt(3.0**2 - 1.0)
    frac = (A * b - 0.67) / (2.0 * A * b - 1.0)
    assert float(fin_cp(fs, 3.0)) == pytest.approx(fs.mac_leading_edge + frac * fs.mac, abs=1e-12)
    assert float(fin_cp(fs, 3.0)) > float(fin_cp(fs, 0.3))


def test_more_than_four_fins_lose_lift_to_fin_fin_interference():
    four = float(fin_normal_force_slope(make_fins(count=4), 0.3, A_REF))
    six = float(fin_normal_force_slope(make_fins(count=6), 0.3, A_REF))
    assert six == pytest.approx(0.913 * four)


def test_calisto_barrowman_components():
    # RocketPy's Calisto: nose 2.0, boat tail −1.061 and, with the classic (1 + τ) factor, fins 6.28 at CP 1.778 m.
    r = 0.0635
    fs = FinSet(count=4, root_chord=0.120, tip_chord=0.060, span=0.110, sweep_length=0.060, thickness=0.005,
                station=2.32756, body_radius=r, cant=math.radians(0.5))
    bt = Transition(station=2.472656, length=0.060, fore_radius=r, aft_radius=0.0435)
    g = RocketGeometry(nose=Nose("von_karman", 0.55829, r), body_length=2.472656 - 0.55829, transitions=(bt,), fin_sets=(fs,))
    comps = body_components(g, "barrowman")
    assert comps[0]["cn_alpha"] == pytest.approx(2.0)
    assert comps[1]["cn_alpha"] == pytest.approx(-1.061, abs=1e-3)
    classic = 2.0 * float(fin_normal_force_slope(fs, 0.0, g.reference_area)) / interference_factor(fs) * (1.0 + fin_span_ratio(fs))
    assert classic == pytest.approx(6.28, abs=0.02)
    xf = float(fin_cp(fs, 0.0))
    total = sum(c["cn_alpha"] for c in comps) + classic
    cp = (sum(c["cn_alpha"] * c["xcp"] for c in comps) + classic * xf) / total
    assert cp == pytest.approx(1.778, abs=0.005)
    # the estimator itself uses (1 + τ)²: more fin lift, CP further aft
    t = estimate_tables(g, mach=np.array([0.01, 0.3]))
    assert t.cp(0.01) > cp + 0.1
