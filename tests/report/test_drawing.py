"""The to-scale side view: proportions, fin projection and marks, checked against the geometry."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import pytest

from gncsim.report.drawing import outline, side_view_svg

SVG = "{http://www.w3.org/2000/svg}"


def _points(poly):
    return [tuple(map(float, p.split(","))) for p in poly.get("points").split()]


def _draw(geometry, **kw):
    args = dict(cg_wet=1.5, cg_dry=1.38, cp=1.93, static_margin_cal=3.39)
    args.update(kw)
    return ET.fromstring(str(side_view_svg(geometry, **args)))


def test_outline_follows_the_geometry(calisto_model):
    g = calisto_model.rocket.geometry
    pts = outline(g)
    assert pts[0] == (0.0, 0.0) and pts[-1] == (pytest.approx(g.length), 0.0)
    for x, r in pts[:-1]:
        assert r == pytest.approx(g.radius_at(x))
    # the nose is sampled densely enough that its area is within 0.5 % of the exact profile's
    xs = [x for x, _ in pts if x <= g.nose.length]
    fine = [g.nose.length * i / 4000 for i in range(4001)]
    area = sum((b - a) * (g.radius_at(a) + g.radius_at(b)) / 2 for a, b in zip(xs, xs[1:]))
    exact = sum((b - a) * (g.radius_at(a) + g.radius_at(b)) / 2 for a, b in zip(fine, fine[1:]))
    assert area == pytest.approx(exact, rel=5e-3)


def test_drawing_is_to_scale(calisto_model):
    g = calisto_model.rocket.geometry
    svg = _draw(g)
    body = _points(svg.find(f"{SVG}polygon[@class='body']"))
    xs, ys = [p[0] for p in body], [p[1] for p in body]
    scale = (max(xs) - min(xs)) / g.length
    assert (max(ys) - min(ys)) / scale == pytest.approx(g.diameter, rel=1e-4)  # 0.01 px rounding
    # CG and CP marks sit at their stations on the same scale
    marks = svg.findall(f"{SVG}g[@class='mark']")
    for m, station in zip(marks, (1.5, 1.38, 1.93)):
        cx = float(m.find(f"{SVG}circle").get("cx"))
        assert (cx - min(xs)) / scale == pytest.approx(station, abs=1e-3)


def test_fins_are_projected_by_their_roll_angle(calisto_model):
    """Calisto's 4 fins at 0, 90, 180, 270°: two in full span (up, down), two edge-on as their thickness."""
    g = calisto_model.rocket.geometry
    fs = g.fin_sets[0]
    svg = _draw(g)
    body = _points(svg.find(f"{SVG}polygon[@class='body']"))
    xs, ys = [p[0] for p in body], [p[1] for p in body]
    scale = (max(xs) - min(xs)) / g.length
    axis_y = (max(ys) + min(ys)) / 2
    fins = svg.findall(f"{SVG}polygon[@class='fin']") + svg.findall(f"{SVG}polygon[@class='finb']")
    assert len(fins) == fs.count
    heights = sorted(round(max(abs(y - axis_y) for _, y in _points(f)) / scale, 6) for f in fins)
    half_t = fs.thickness / 2
    px = 0.01 / scale  # coordinates are written to 0.01 px
    assert heights == pytest.approx([half_t, half_t, fs.body_radius + fs.span, fs.body_radius + fs.span], abs=2 * px)
    for f in fins:
        fx = [x for x, _ in _points(f)]
        assert (min(fx) - min(xs)) / scale == pytest.approx(fs.station, abs=2 * px)
        assert (max(fx) - min(xs)) / scale == pytest.approx(
            max(fs.station + fs.root_chord, fs.station + fs.sweep_length + fs.tip_chord), abs=2 * px)


@pytest.mark.parametrize("theta_deg", [15.0, 30.0, 45.0, 60.0])
def test_span_is_foreshortened_by_cos_theta(calisto_model, theta_deg):
    from dataclasses import replace

    g = calisto_model.rocket.geometry
    fs = replace(g.fin_sets[0], count=3, theta0=math.radians(theta_deg))
    g3 = replace(g, fin_sets=(fs,))
    svg = _draw(g3)
    body = _points(svg.find(f"{SVG}polygon[@class='body']"))
    xs, ys = [p[0] for p in body], [p[1] for p in body]
    scale, axis_y = (max(xs) - min(xs)) / g.length, (max(ys) + min(ys)) / 2
    fins = svg.findall(f"{SVG}polygon[@class='fin']") + svg.findall(f"{SVG}polygon[@class='finb']")
    tips = sorted(max(abs(y - axis_y) for _, y in _points(f)) / scale for f in fins)
    # a fin nearly edge-on (|cos θ| < 0.05, here θ = 270° for θ0 = 30°) is drawn as its thickness
    expected = sorted(fs.thickness / 2 if abs(math.cos(a)) < 0.05 else (fs.body_radius + fs.span) * abs(math.cos(a))
                      for a in fs.angles)
    assert tips == pytest.approx(expected, abs=2 * 0.01 / scale)


def test_text_in_the_drawing_is_escaped(calisto_model):
    svg = str(side_view_svg(calisto_model.rocket.geometry, cg_wet=1.5, cg_dry=1.4, cp=1.9, static_margin_cal=3.0,
                            cp_note="<script>x</script>"))
    assert "<script>" not in svg and "&lt;script&gt;" in svg
