"""Render output folders into one self-contained HTML file (jinja2, autoescaped).

The templates are package data (``gncsim/templates/``): ``base.html`` is the page
(inline styles with a print layout, a Content-Security-Policy that allows no script
and no request other than the embedded ``data:`` images), ``report.html`` extends
it, and each kind of section has its partial ``sections/<kind>.html`` extending
``section.html``. Every value from an output folder or rocket file goes through
autoescaping, so a rocket named ``<script>`` is shown as text.
"""

from __future__ import annotations

import datetime as dt
import os
import shlex
import sys
from dataclasses import dataclass, field
from pathlib import Path

from markupsafe import Markup

from ..errors import GncsimInputError
from .kinds import Section, load_sections
from .kml import flight_events
from .rocket import RocketView, rocket_view

__all__ = ["Report", "build_report", "render_report", "write_report", "check_writable", "template_environment"]


_KIND_WORDS = {"flight": "flight", "montecarlo": "Monte Carlo", "sweep": "sweep", "comparison": "comparison"}


@dataclass
class Report:
    """A report before rendering: its sections and the rockets they flew."""

    title: str
    sections: list[Section]
    rockets: list[RocketView] = field(default_factory=list)
    created: str = ""
    command_line: str = ""


def template_environment():
    """The jinja2 environment of the report templates (found through the installed package)."""
    import jinja2

    env = jinja2.Environment(loader=jinja2.PackageLoader("gncsim", "templates"),
                             autoescape=jinja2.select_autoescape(["html", "svg"], default_for_string=True,
                                                                 default=True),
                             undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True)
    env.filters["yaml"] = _highlight_yaml
    return env


def _highlight_yaml(text: str) -> Markup:
    """The rocket file as highlighted HTML (pygments, inline styles; the text is escaped by pygments)."""
    from pygments import highlight
    from pygments.formatters import HtmlFormatter
    from pygments.lexers import YamlLexer

    return Markup(highlight(text, YamlLexer(), HtmlFormatter(noclasses=True, nowrap=True, style="friendly")))


def build_report(directories, title: str | None = None) -> Report:
    """Load every folder, rebuild the rockets they name, and lay out the report.

    Raises
    ------
    GncsimInputError
        For a folder that is not a gncsim output, or a missing or corrupt file in one.
    """
    if not directories:
        raise GncsimInputError("give at least one output folder")
    sections = load_sections(directories)
    rockets: dict[str, RocketView] = {}
    for k, s in enumerate(sections, 1):
        s.anchor = f"section-{k}-{s.kind.name}"
        if s.rocket_source is not None:
            key = s.rocket_source.key
            if key not in rockets:
                rockets[key] = rocket_view(s.rocket_source, f"rocket-{len(rockets) + 1}")
            s.rocket = rockets[key]
        if s.kind.name == "flight":
            model = s.rocket.model if s.rocket is not None else None
            ignition = model.rocket.ignition_time if model is not None else 0.0
            s.context["events"] = flight_events(s.context["summary"], s.context.get("log"), ignition)
    names = list(dict.fromkeys(r.name for r in rockets.values() if r.name))
    if title is None:
        kinds = ", ".join(dict.fromkeys(_KIND_WORDS.get(s.kind.name, s.kind.name) for s in sections))
        title = f"{' / '.join(names) or 'gncsim'}: {kinds} report"
    argv = sys.argv[1:] if sys.argv and sys.argv[0] else []
    return Report(title, sections, list(rockets.values()),
                  created=dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
                  command_line="gncsim " + shlex.join(argv) if argv else "")


def render_report(report: Report) -> str:
    """The report as one HTML document."""
    from .. import __version__

    env = template_environment()
    return env.get_template("report.html").render(report=report, version=__version__)


def check_writable(path: str | Path) -> Path:
    """Fail early (before any work) if the report cannot be written to ``path``."""
    path = Path(path)
    if path.is_dir():
        raise GncsimInputError("is a folder; give a file name for the report", file=path)
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise GncsimInputError(f"cannot write the report: folder {parent} does not exist", file=path)
    if not os.access(parent, os.W_OK | os.X_OK) or (path.exists() and not os.access(path, os.W_OK)):
        raise GncsimInputError("cannot write the report: permission denied", file=path)
    return path


def write_report(html: str, path: str | Path) -> Path:
    """Write ``html`` to ``path`` through a temporary file in the same folder, then move it into place.

    Raises
    ------
    GncsimInputError
        If ``path`` cannot be written (missing folder, a folder in its place, no permission).
    """
    path = check_writable(path)
    tmp = path.parent / f".{path.name}.{os.getpid()}.tmp"
    try:
        tmp.write_text(html, encoding="utf-8")
        os.replace(tmp, path)
    except OSError as exc:
        raise GncsimInputError(f"cannot write the report: {exc.strerror or exc}", file=path) from None
    finally:
        if tmp.exists():
            tmp.unlink()
    return path
