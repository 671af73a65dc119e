"""Shared by the report tests (a plain module: conftest names collide): paths, the CLI runner, the browser probe."""

from __future__ import annotations

import html
import json
import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CALISTO = ROOT / "rockets" / "calisto.yaml"
CALISTO_MC = ROOT / "rockets" / "calisto_montecarlo.yaml"
NDRT = ROOT / "rockets" / "ndrt_2020.yaml"
NDRT_LOG = ROOT / "rockets" / "data" / "ndrt_2020_flight_data.csv"


def cli(*args):
    """Run ``gncsim ARGS`` in process; returns the click result (exit_code, stdout, stderr)."""
    from typer.testing import CliRunner

    from gncsim.cli import app

    return CliRunner().invoke(app, [str(a) for a in args])


def hostile_rocket_text(rocket_text: str, name: str, description: str) -> str:
    """The rocket file with another name and description (for the escaping tests)."""
    import yaml

    data = yaml.safe_load(rocket_text)
    data["name"], data["description"] = name, description
    return yaml.safe_dump(data, sort_keys=False)


def chromium() -> str | None:
    from gncsim.report.pdf import find_chromium

    return find_chromium()


#: Inserted as the first element of <head>, before the report's Content-Security-Policy, so that it runs
#: (the policy forbids every later script). It records errors, console errors, CSP violations (any
#: attempted request or script), alerts, then decodes every image (drawn on a canvas, its pixels read) and writes its findings into the DOM.
PROBE = """<script>
(function () {
  var errors = [], alerts = [];
  window.alert = function (m) { alerts.push(String(m)); };
  window.addEventListener('error', function (e) {
    errors.push('error: ' + (e.message || (e.target && (e.target.src || e.target.tagName)) || '?'));
  }, true);
  document.addEventListener('securitypolicyviolation', function (e) {
    errors.push('csp: ' + e.violatedDirective + ' ' + e.blockedURI);
  });
  var ce = console.error;
  console.error = function () { errors.push('console: ' + Array.prototype.join.call(arguments, ' ')); };
  window.addEventListener('load', function () {
    // every image has loaded by now; drawing it on a canvas decodes it in full, synchronously
    var res = Array.prototype.slice.call(document.images).map(function (i) {
      if (!i.complete || !i.naturalWidth || !i.naturalHeight) return {ok: false, err: 'not loaded'};
      try {
        var c = document.createElement('canvas');
        c.width = Math.min(i.naturalWidth, 400); c.height = Math.min(i.naturalHeight, 400);
        var ctx = c.getContext('2d');
        ctx.drawImage(i, 0, 0, c.width, c.height);
        var d = ctx.getImageData(0, 0, c.width, c.height).data, opaque = 0, dark = 0;
        for (var k = 0; k < d.length; k += 4) { if (d[k + 3] > 0) opaque++; if (d[k] + d[k + 1] + d[k + 2] < 300) dark++; }
        return {ok: opaque > 0.9 * d.length / 4 && dark > 0, w: i.naturalWidth, h: i.naturalHeight};
      } catch (e) { return {ok: false, err: String(e)}; }
    });
    var svgs = Array.prototype.slice.call(document.querySelectorAll('svg')).map(function (s) {
      var b = s.getBBox(); return b.width > 0 && b.height > 0; });
    var name = document.querySelector('.rocket-name'), desc = document.querySelector('.description');
    var out = document.createElement('pre');
    out.id = 'gncsim-probe';
    out.textContent = JSON.stringify({images: res, svgs: svgs, errors: errors, alerts: alerts,
      scripts: document.scripts.length, rocketName: name ? name.textContent : null,
      description: desc ? desc.textContent : null, descriptionElements: desc ? desc.childElementCount : null});
    document.body.appendChild(out);
  });
})();
</script>"""


def with_probe(report_html: str) -> str:
    head = report_html.index("<head>") + len("<head>")
    return report_html[:head] + PROBE + report_html[head:]


def run_in_browser(report: Path, work: Path, *, screenshot: Path | None = None) -> dict:
    """Open ``report`` (with the probe) in headless Chromium; return the probe's findings."""
    from gncsim.report.pdf import headless_command

    exe = chromium()
    page = work / f"probe-{report.name}"
    page.write_text(with_probe(report.read_text()))
    profile = work / "chromium-profile"
    shutil.rmtree(profile, ignore_errors=True)
    profile.mkdir()
    p = subprocess.run(headless_command(exe, profile, "--virtual-time-budget=15000", "--dump-dom", page.as_uri()),
                       capture_output=True, text=True, timeout=180)
    m = re.search(r'<pre id="gncsim-probe">(.*?)</pre>', p.stdout, re.S)
    assert m, f"the probe did not report (exit {p.returncode}): {p.stderr[-800:]}"
    found = json.loads(html.unescape(m.group(1)))
    if screenshot is not None:
        shutil.rmtree(profile, ignore_errors=True)
        profile.mkdir()
        subprocess.run(headless_command(exe, profile, "--window-size=1200,2400", f"--screenshot={screenshot}",
                                        report.resolve().as_uri()), capture_output=True, timeout=180)
    return found


class KeyedCells(HTMLParser):
    """Every element with a ``data-key``: key → (data-value or None, its text)."""

    def __init__(self):
        super().__init__()
        self.cells, self._open = {}, []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "data-key" in a:
            self._open.append([a["data-key"], a.get("data-value"), ""])
        elif self._open:
            self._open.append(None)

    def handle_endtag(self, tag):
        if self._open:
            top = self._open.pop()
            if top is not None:
                self.cells.setdefault(top[0], []).append((top[1], top[2].strip()))

    def handle_data(self, data):
        for o in self._open:
            if o is not None:
                o[2] += data


def keyed_cells(text: str) -> dict:
    parser = KeyedCells()
    parser.feed(text)
    return parser.cells
