"""A to-scale side view of the rocket as inline SVG, drawn from its :class:`RocketGeometry`.

The view looks along body −z at the x–y plane (body +y up on the page, the nose to
the left). A fin at roll position θ (from body +y toward +z, paper Fig. 3) shows its
planform with the span foreshortened by cos θ; fins on the far side (sin θ < 0) are
drawn behind the body, those on the near side in front, and fins seen edge-on
(|cos θ| small) as a strip of their thickness. The CG (wet and dry) and CP marks sit
on the axis, and the static margin is written under the drawing.
"""

from __future__ import annotations

import math

from markupsafe import Markup, escape

from ..vehicle.geometry import RocketGeometry

__all__ = ["side_view_svg", "outline"]

_WIDTH = 960.0
_MARGIN = 30.0
_EDGE_ON = 0.05


def outline(geometry: RocketGeometry, n_nose: int = 80) -> list[tuple[float, float]]:
    """Stations and radii ``(x, r)`` of the outer mould line, tip to base, m."""
    nose = geometry.nose
    xs = [nose.length * (1.0 - math.cos(0.5 * math.pi * i / n_nose)) for i in range(n_nose + 1)]
    xs += [nose.length + geometry.body_length]
    for t in sorted(geometry.transitions, key=lambda t: t.station):
        xs += [t.station, t.station + t.length]
    xs = sorted(set(x for x in xs if 0.0 <= x <= geometry.length))
    pts = [(x, geometry.radius_at(x)) for x in xs]
    # the aft end closes the outline down to the axis
    return pts + [(geometry.length, 0.0)]


def _fin_polygons(geometry: RocketGeometry):
    """``(points, in_front)`` of every fin, in metres (x station, y up)."""
    out = []
    for fs in geometry.fin_sets:
        r = fs.body_radius
        for theta in fs.angles:
            c, s = math.cos(theta), math.sin(theta)
            if abs(c) < _EDGE_ON:
                h = 0.5 * fs.thickness
                pts = [(fs.station, -h), (fs.station + fs.root_chord, -h), (fs.station + fs.root_chord, h),
                       (fs.station, h)]
            else:
                pts = [(fs.station, r * c), (fs.station + fs.sweep_length, (r + fs.span) * c),
                       (fs.station + fs.sweep_length + fs.tip_chord, (r + fs.span) * c),
                       (fs.station + fs.root_chord, r * c)]
            out.append((pts, s >= 0.0))
    return out


def side_view_svg(geometry: RocketGeometry, *, cg_wet: float, cg_dry: float, cp: float,
                  static_margin_cal: float, cp_note: str = "Mach 0.3") -> Markup:
    """The side view as an ``<svg>`` element, to scale, with a scale bar.

    Parameters
    ----------
    geometry : RocketGeometry
        The outer mould line and fin sets.
    cg_wet, cg_dry, cp : float
        Stations of the CG (wet and dry) and of the centre of pressure, m from the nose tip.
    static_margin_cal : float
        Static margin (CP − CG wet) / d, calibres, written under the drawing.
    cp_note : str
        Where the CP was evaluated (shown in the legend).
    """
    L = geometry.length
    fins = _fin_polygons(geometry)
    y_extent = max([geometry.radius] + [abs(y) for pts, _ in fins for _, y in pts])
    scale = (_WIDTH - 2 * _MARGIN) / L
    top = _MARGIN
    cy = top + y_extent * scale
    legend_y = cy + y_extent * scale + 34
    height = legend_y + 64

    def X(x):
        return _MARGIN + x * scale

    def Y(y):
        return cy - y * scale

    def poly(pts, cls):
        return f'<polygon class="{cls}" points="' + " ".join(f"{X(x):.2f},{Y(y):.2f}" for x, y in pts) + '"/>'

    line = outline(geometry)
    body = [(x, r) for x, r in line] + [(x, -r) for x, r in reversed(line)]
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" class="rocket-drawing" role="img" '
             f'viewBox="0 0 {_WIDTH:.0f} {height:.0f}" width="100%">',
             "<title>Side view of the rocket, to scale</title>",
             "<style>.body{fill:#dfe6ee;stroke:#223;stroke-width:1.2}.fin{fill:#9fb3c8;stroke:#223;stroke-width:1}"
             ".finb{fill:#c9d4df;stroke:#556;stroke-width:0.8}.axis{stroke:#889;stroke-dasharray:4 3;stroke-width:0.8}"
             ".lbl{font:12px sans-serif;fill:#223}.dim{stroke:#223;stroke-width:0.8}</style>"]
    parts += [poly(p, "finb") for p, front in fins if not front]
    parts.append(poly(body, "body"))
    parts += [poly(p, "fin") for p, front in fins if front]
    parts.append(f'<line class="axis" x1="{X(0):.2f}" y1="{cy:.2f}" x2="{X(L):.2f}" y2="{cy:.2f}"/>')

    def cg_mark(x, fill, label, dy):
        r = 7.0
        px = X(x)
        return (f'<g class="mark" data-station="{x:.4f}"><circle cx="{px:.2f}" cy="{cy:.2f}" r="{r}" fill="white" '
                f'stroke="#000" stroke-width="1.2"/>'
                f'<path d="M{px:.2f},{cy:.2f} L{px + r:.2f},{cy:.2f} A{r},{r} 0 0 1 {px:.2f},{cy + r:.2f} Z '
                f'M{px:.2f},{cy:.2f} L{px - r:.2f},{cy:.2f} A{r},{r} 0 0 1 {px:.2f},{cy - r:.2f} Z" fill="{fill}"/>'
                f'<line class="dim" x1="{px:.2f}" y1="{cy + r:.2f}" x2="{px:.2f}" y2="{legend_y - 14 + dy:.2f}"/>'
                f'<text class="lbl" x="{px:.2f}" y="{legend_y + dy:.2f}" text-anchor="middle">{escape(label)}</text></g>')

    parts.append(cg_mark(cg_wet, "#000", f"CG wet {cg_wet:.3f} m", 0))
    parts.append(cg_mark(cg_dry, "#777", f"CG dry {cg_dry:.3f} m", 16))
    px = X(cp)
    parts.append(f'<g class="mark" data-station="{cp:.4f}"><circle cx="{px:.2f}" cy="{cy:.2f}" r="7" fill="white" '
                 f'stroke="#c00" stroke-width="1.6"/><circle cx="{px:.2f}" cy="{cy:.2f}" r="2.2" fill="#c00"/>'
                 f'<line class="dim" x1="{px:.2f}" y1="{cy + 7:.2f}" x2="{px:.2f}" y2="{legend_y + 18:.2f}" '
                 f'stroke="#c00"/><text class="lbl" x="{px:.2f}" y="{legend_y + 32:.2f}" text-anchor="middle" '
                 f'fill="#c00">{escape(f"CP {cp:.3f} m ({cp_note})")}</text></g>')
    # scale bar: the largest of 0.1, 0.2, 0.5, 1, 2 m ... that fits a fifth of the length
    step = max(v for v in (0.05, 0.1, 0.2, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0) if v <= max(L / 5, 0.05))
    y0 = height - 10
    parts.append(f'<g class="scale"><line class="dim" x1="{X(0):.2f}" y1="{y0:.2f}" x2="{X(step):.2f}" y2="{y0:.2f}" '
                 f'stroke-width="2"/><text class="lbl" x="{X(step) + 6:.2f}" y="{y0 + 4:.2f}">{step:g} m</text></g>')
    parts.append(f'<text class="lbl" x="{X(L):.2f}" y="{y0 + 4:.2f}" text-anchor="end">'
                 f'{escape(f"length {L:.3f} m, diameter {geometry.diameter * 1000:.1f} mm, static margin {static_margin_cal:.2f} cal")}'
                 "</text>")
    parts.append("</svg>")
    return Markup("".join(parts))
