"""Deck writer: card rules and the namelist values of rocket_4fin_st.inp."""

import dataclasses
import math

import numpy as np
import pytest
from datcom_helpers import make_rocket

from gncsim.aero.datcom.cards import check_cards, format_real, namelist_cards, read_namelists
from gncsim.aero.datcom.deck import write_deck
from gncsim.errors import GncsimInputError
from gncsim.vehicle.geometry import Transition

MACH = [0.1, 0.3, 0.5, 0.7, 0.9, 1.1, 1.5, 2.0]
ALT = [0.0, 1000.0]
ALPHA = [0.0, 2.0, 4.0, 6.0, 8.0, 10.0]


def _deck(rocket, **kw):
    return write_deck(rocket, MACH, ALT, ALPHA, 0.90, caseid="rocket 4 fins", naca="0005", **kw)


def test_format_real_always_has_a_decimal_point():
    assert format_real(8) == "8.0"
    assert format_real(0.0) == "0.0"
    assert format_real(1.0e-5) == "1.0E-05"
    assert format_real(math.pi * 0.05**2) == "0.00785398"
    with pytest.raises(ValueError):
        format_real(float("nan"))


def test_namelist_cards_wrap_before_column_72():
    cards = namelist_cards("FLTCON", {"NMACH": 20.0, "MACH": [0.05 * (i + 1) + 0.123456 for i in range(20)]})
    assert len(cards) > 2
    assert all(len(c) <= 72 for c in cards)
    assert cards[0].startswith(" $FLTCON ") and cards[-1].endswith("$")
    assert all(c.endswith(",") for c in cards[:-1])
    back = read_namelists("\n".join(cards) + "\nNEXT CASE\n")[0]["FLTCON"]
    assert back["MACH"] == pytest.approx([0.05 * (i + 1) + 0.123456 for i in range(20)], rel=5e-6)


def test_deck_matches_reference_namelists(rocket, data):
    ref = read_namelists((data / "rocket" / "rocket_4fin_st.inp").read_text())[0]
    ours = read_namelists(_deck(rocket))[0]
    for name in ("FLTCON", "OPTINS", "SYNTHS", "WGPLNF", "VTPLNF", "VFPLNF"):
        for var, value in ref[name].items():
            assert var in ours[name], (name, var)
            if isinstance(value, list):
                assert ours[name][var] == pytest.approx(value, rel=1e-5, abs=1e-6), (name, var)
            elif isinstance(value, bool):
                assert ours[name][var] is value
            else:
                assert ours[name][var] == pytest.approx(value, rel=1e-5, abs=1e-6), (name, var)
    for var in ("BNOSE", "BLN", "BLA"):
        assert ours["BODY"][var] == pytest.approx(ref["BODY"][var])
    # body stations may differ: the radius at the reference stations must agree
    x, r = np.array(ours["BODY"]["X"]), np.array(ours["BODY"]["R"])
    assert len(x) == ours["BODY"]["NX"] <= 20
    assert 1.38 in x.tolist() and x[-1] == pytest.approx(1.50)
    ours_r = np.interp(ref["BODY"]["X"], x, r)
    assert np.max(np.abs(ours_r - np.array(ref["BODY"]["R"]))) < 6e-4
    cards = [c for c in ours["_cards"]]
    for card in ("DIM M", "DERIV RAD", "BUILD", "NACA-W-4-0005", "NACA-V-4-0005", "NACA-F-4-0005"):
        assert card in cards


def test_deck_obeys_card_rules(rocket):
    text = _deck(rocket)
    lines = text.splitlines()
    check_cards(lines)
    assert "\r" not in text and text.endswith("NEXT CASE\n")
    assert all(len(c) <= 72 for c in lines)
    assert lines[0] == "DIM M"
    assert [c for c in lines if c.startswith("CASEID")] == ["CASEID ROCKET 4 FINS"]


def test_two_fins_have_no_vertical_surfaces():
    ours = read_namelists(write_deck(make_rocket(2), [0.3], [0.0], [0.0, 2.0], 0.9))[0]
    assert "VTPLNF" not in ours and "XV" not in ours["SYNTHS"]
    assert ours["WGPLNF"]["CHRDR"] == pytest.approx(0.15)
    assert "NACA-W-4-0005" in ours["_cards"]  # 6 mm on a 120 mm root chord


def test_large_grid_is_split_into_cases(rocket):
    mach = [0.1 + 0.05 * i for i in range(25)]
    alpha = [float(a) for a in range(21)]
    cases = read_namelists(write_deck(rocket, mach, [0.0], alpha, 0.9))
    assert len(cases) == 4
    got = sorted({(m, a) for c in cases for m in c["FLTCON"]["MACH"] for a in c["FLTCON"]["ALSCHD"]})
    assert len(got) == 25 * 21
    assert all(c["FLTCON"]["NMACH"] == len(c["FLTCON"]["MACH"]) <= 20 for c in cases)
    assert cases[0]["_cards"][-1].endswith("PART 1/4")


def test_boat_tail_sets_btail(rocket):
    g = dataclasses.replace(rocket, transitions=(Transition(1.50, 0.10, 0.05, 0.04),),
                            fin_sets=(dataclasses.replace(rocket.fin_sets[0], station=1.36),))
    body = read_namelists(write_deck(g, [0.3], [0.0], [0.0, 2.0], 0.9))[0]["BODY"]
    assert body["BTAIL"] == 1.0
    assert body["X"][-1] == pytest.approx(1.60) and body["R"][-1] == pytest.approx(0.04)


@pytest.mark.parametrize(
    "change, field",
    [
        (lambda g: dataclasses.replace(g, fin_sets=g.fin_sets * 2), "fins[1]"),
        (lambda g: dataclasses.replace(g, fin_sets=(dataclasses.replace(g.fin_sets[0], count=3),)), "fins[0].count"),
        (lambda g: dataclasses.replace(g, transitions=(Transition(1.50, 0.1, 0.05, 0.06),)), "body.tail.aft_diameter"),
    ],
)
def test_refuses_geometry_datcom_cannot_take(rocket, change, field):
    with pytest.raises(GncsimInputError) as err:
        write_deck(change(rocket), [0.3], [0.0], [0.0, 2.0], 0.9)
    assert err.value.field == field


def test_refuses_bad_grid(rocket):
    with pytest.raises(GncsimInputError, match="ascending"):
        write_deck(rocket, [0.5, 0.3], [0.0], [0.0, 2.0], 0.9)
    with pytest.raises(GncsimInputError, match="STMACH"):
        write_deck(rocket, [0.3], [0.0], [0.0, 2.0], 0.9, stmach=0.5)


def test_check_cards_rejects_rule_breaks():
    with pytest.raises(GncsimInputError, match="80"):
        check_cards([" $BODY X(1)=" + "0.1," * 20 + "0.1$"])
    with pytest.raises(GncsimInputError, match="control card"):
        check_cards(["* comment"])
    with pytest.raises(GncsimInputError, match="column 2"):
        check_cards(["  $BODY NX=2.0$"])
    with pytest.raises(GncsimInputError, match="comma"):
        check_cards([" $BODY NX=2.0", "   X(1)=0.0,1.0$"])


def test_rocket_file_gives_the_same_deck_as_the_geometry(rocket, data):
    """The test rocket described in a rocket file writes the reference deck's namelist values."""
    from gncsim.build import build_geometry
    from gncsim.config.loader import load_rocket_file

    loaded = load_rocket_file(data / "rocket_4fin.yaml")
    from_file = read_namelists(_deck(build_geometry(loaded.config)))[0]
    ref = read_namelists((data / "rocket" / "rocket_4fin_st.inp").read_text())[0]
    for name in ("OPTINS", "WGPLNF", "VTPLNF", "VFPLNF"):
        for var, value in ref[name].items():
            assert from_file[name][var] == pytest.approx(value, rel=1e-5, abs=1e-6), (name, var)
    for var in ("XW", "XV", "XVF"):
        assert from_file["SYNTHS"][var] == pytest.approx(ref["SYNTHS"][var], rel=1e-5)
    for var in ("BNOSE", "BLN", "BLA"):
        assert from_file["BODY"][var] == pytest.approx(ref["BODY"][var])


# ----------------------------------------------------------------------------- body stations and radii
_TUBES = [1.914366, 1.2, 0.7000001, 1.0 / 3.0, 2.4726559999999997, 0.1 + 0.2]
_TAILS = [None, (0.06, 0.087), (0.30, 0.06), (0.011, 0.125), (1e-3, 0.1)]
_OVERHANG = [0.0, 0.03, -0.02]


def _calisto_like(tube: float, tail, overhang: float):
    """A Calisto-sized rocket (0.127 m, von Karman nose of 0.55829 m) with the fins' trailing edge
    ``overhang`` behind (positive) or ahead of the base."""
    from gncsim.vehicle.geometry import FinSet, Nose, RocketGeometry

    r = 0.0635
    nose = Nose("von_karman", 0.55829, r)
    trs = () if tail is None else (Transition(0.55829 + tube, tail[0], r, 0.5 * tail[1]),)
    length = RocketGeometry(nose, tube, trs).length
    station = min(length - 0.12 + overhang, 0.55829 + tube - 0.001)
    fins = FinSet(4, 0.12, 0.06, 0.11, 0.06, 0.005, station, r)
    return RocketGeometry(nose, tube, trs, (fins,))


@pytest.mark.parametrize("tube", _TUBES)
@pytest.mark.parametrize("tail", _TAILS)
@pytest.mark.parametrize("overhang", _OVERHANG)
def test_every_radius_is_positive_and_the_base_is_exact(tube, tail, overhang):
    """The R = 0.0 deck bug as a class: whatever float length the body has, the last station is the base
    (as printed) and its radius the base radius, and no radius aft of the tip is zero."""
    g = _calisto_like(tube, tail, overhang)
    body = read_namelists(write_deck(g, [0.3, 2.0], [0.0], ALPHA, 0.5 * g.length))[0]["BODY"]
    x, r = body["X"], body["R"]
    assert len(x) == len(r) == body["NX"] <= 20
    assert x[0] == 0.0 and r[0] == 0.0
    assert all(ri > 0.0 for ri in r[1:]), list(zip(x, r))
    assert all(b > a for a, b in zip(x, x[1:]))  # distinct on the card too
    assert x[-1] == pytest.approx(float(format_real(g.length)), abs=0.0)
    assert r[-1] == pytest.approx(g.aft_radius, rel=1e-5)
    # every printed radius is the body's radius at the station, within the card's 6 digits
    for xi, ri in zip(x, r):
        near = [g.radius_at(min(xi * f, g.length)) for f in (1.0 - 1e-5, 1.0, 1.0 + 1e-5)]
        assert min(near) - 2e-6 <= ri <= max(near) + 2e-6, (xi, ri, near)


@pytest.mark.parametrize("k", range(1, 20))
def test_deck_writer_refuses_a_zero_radius_on_the_body(rocket, monkeypatch, k):
    """The assertion behind the fix: any zero radius aft of the tip stops the deck."""
    from gncsim.aero.datcom import deck as deck_module
    from gncsim.vehicle.geometry import RocketGeometry

    xs, _ = deck_module.body_stations(rocket)
    target = xs[min(k, len(xs) - 1)]
    real = RocketGeometry.radius_at
    monkeypatch.setattr(RocketGeometry, "radius_at", lambda self, x: 0.0 if x == target else real(self, x))
    with pytest.raises(GncsimInputError, match="ends in a point") as err:
        write_deck(rocket, [0.3], [0.0], ALPHA, 0.9)
    assert err.value.field == "body"


@pytest.mark.parametrize("stem", ["calisto", "calisto_notail", "calisto_long_boattail"])
def test_rocket_file_writes_the_deck_real_datcom_ran(stem):
    """The deck gncsim writes now is the corrected deck of the real DATCOM runs (SOURCES.md): all
    namelists equal, and the body profile equal at DATCOM's stations (cylinder stations may differ)."""
    from datcom_helpers import CALISTO_RUNS, DATA

    from gncsim.build import build_geometry, build_mass, datcom_grid
    from gncsim.config.loader import load_rocket_file

    loaded = load_rocket_file(CALISTO_RUNS[stem])
    g = build_geometry(loaded.config)
    grid = datcom_grid(loaded, build_mass(loaded).dry_cg)
    ours = read_namelists(write_deck(g, grid.mach, grid.altitude, grid.alpha_deg, grid.xcg, caseid="CALISTO"))[0]
    ref = read_namelists((DATA / "rocket" / f"{stem}.inp").read_text())[0]
    assert ours.keys() == ref.keys() and ours["_cards"] == ref["_cards"]
    for name in ref:
        if name == "_cards":
            continue
        for var, value in ref[name].items():
            if name == "BODY" and var in ("X", "R"):
                continue
            assert ours[name][var] == pytest.approx(value, rel=1e-5, abs=1e-6), (name, var)
    x, r = np.array(ours["BODY"]["X"]), np.array(ours["BODY"]["R"])
    rx, rr = np.array(ref["BODY"]["X"]), np.array(ref["BODY"]["R"])
    assert x[-1] == pytest.approx(rx[-1], abs=1e-6) and r[-1] == pytest.approx(rr[-1], abs=1e-6)
    assert np.interp(rx, x, r) == pytest.approx(rr, abs=6e-4)
    # the decks DATCOM ran as gncsim used to write them end in R = 0.0
    old = DATA / "rocket" / f"{stem}_r0.inp"
    if old.is_file():
        assert read_namelists(old.read_text())[0]["BODY"]["R"][-1] == 0.0


# ----------------------------------------------------------------------------- angle-of-attack schedule
@pytest.mark.parametrize("alpha", [[0.0], [0.0, 2.0], [0.0, 2.0, 4.0], [0.0, 45.0, 90.0], [0.0, 89.0],
                                   [0.0, 30.0, 60.0], [-4.0, 0.0, 4.0], [0.0, 1.0, 2.0, 3.0],
                                   [float(a) for a in range(21)], [float(a) for a in range(23)],
                                   [0.5 * a for a in range(41)], [float(a) for a in range(61)]])
def test_every_case_has_at_least_four_angles(rocket, alpha):
    from gncsim.aero.datcom.deck import MIN_ALPHA

    cases = read_namelists(write_deck(rocket, [0.3], [0.0], alpha, 0.9))
    written = sorted({a for c in cases for a in c["FLTCON"]["ALSCHD"]})
    assert set(alpha) <= set(written) and max(written) <= 90.0
    for c in cases:
        a = c["FLTCON"]["ALSCHD"]
        assert MIN_ALPHA <= len(a) == c["FLTCON"]["NALPHA"] <= 20
        assert all(y > x for x, y in zip(a, a[1:]))
    if len(alpha) >= MIN_ALPHA:
        assert written == sorted(alpha)  # a long enough schedule is written as given


def test_split_grid_chunks_are_nearly_equal():
    from gncsim.aero.datcom.deck import split_grid

    for n in range(1, 90):
        chunks = split_grid(list(range(n)))
        assert [v for c in chunks for v in c] == list(range(n))
        assert len(chunks) == -(-n // 20) and max(map(len, chunks)) - min(map(len, chunks)) <= 1
