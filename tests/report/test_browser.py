"""The reports in a real browser: headless Chromium (issue 13, section 4).

The page is opened with a probe script placed before the report's Content-Security-Policy. It records
errors, console errors, policy violations (which any network request or injected script would cause)
and alerts, decodes every image, and writes its findings into the DOM, which ``--dump-dom`` returns.
Skipped, with the reason, where Chromium is not installed (``.ci/run`` installs it).
"""

from __future__ import annotations

import json
import re

import pytest
from report_helpers import chromium, cli, hostile_rocket_text, keyed_cells, run_in_browser

from gncsim.analysis.report import SUMMARY_LABELS

pytestmark = pytest.mark.skipif(chromium() is None, reason="headless Chromium is not installed "
                                "(apt-get install chromium; .ci/run installs it)")


@pytest.fixture(scope="module")
def rendered(flight_dir, mc_dir, tmp_path_factory):
    work = tmp_path_factory.mktemp("browser")
    out = work / "report.html"
    r = cli("report", flight_dir, mc_dir, "-o", out)
    assert r.exit_code == 0, r.stderr
    shot = work / "report.png"
    found = run_in_browser(out, work, screenshot=shot)
    return out, found, shot


def test_every_image_decodes_and_nothing_fails(rendered):
    out, found, _ = rendered
    n_img = len(re.findall(r"<img\b", out.read_text()))
    assert n_img >= 5 + 3 + 4 + 2  # flight plots, Monte Carlo plots and histograms, thrust and aero
    assert len(found["images"]) == n_img
    assert all(i["ok"] for i in found["images"]), found["images"]
    assert found["svgs"] and all(found["svgs"])  # the rocket drawing has a size
    assert found["errors"] == [] and found["alerts"] == []
    assert found["scripts"] == 1  # the probe alone


def test_key_numbers_in_the_browser_equal_the_summaries(rendered, flight_dir, mc_dir, tmp_path):
    """The numbers as the browser parsed the page (the dumped DOM), against the summary files."""
    out, _, _ = rendered
    dom = out.read_text()
    flight = json.loads((flight_dir / "summary.json").read_text())
    mc = json.loads((mc_dir / "summary.json").read_text())
    fl = keyed_cells(dom[dom.index('data-kind="flight"'):dom.index('data-kind="montecarlo"')])
    for key, _, _, fmt in SUMMARY_LABELS:
        (raw, text), = fl[key]
        assert float(raw) == flight[key] and text == fmt.format(flight[key])
    mcc = keyed_cells(dom[dom.index('data-kind="montecarlo"'):])
    (raw, text), = mcc["apogee_m.mean"]
    assert float(raw) == mc["apogee_m"]["mean"] and text == f"{mc['apogee_m']['mean']:.5g}"


def test_screenshot(rendered):
    from PIL import Image

    _, _, shot = rendered
    im = Image.open(shot).convert("L")
    assert im.size == (1200, 2400)
    lo, hi = im.getextrema()
    assert lo < 60 and hi > 240  # text and background, not a blank page
    hist = im.histogram()
    assert sum(hist[:128]) > 0.005 * sum(hist)  # a page of content, not a few specks


def test_hostile_names_are_text_and_no_script_runs(write_rocket, rocket_text, tmp_path):
    name = "<script>alert(1)</script>"
    desc = 'Look: <b>bold</b> <img src=x onerror="alert(2)"> <svg onload="alert(3)"></svg>'
    rocket = write_rocket(hostile_rocket_text(rocket_text, name, desc))
    assert cli("fly", rocket, "--out", tmp_path / "f").exit_code == 0
    out = tmp_path / "r.html"
    assert cli("report", tmp_path / "f", "-o", out).exit_code == 0
    found = run_in_browser(out, tmp_path)
    assert found["alerts"] == [] and found["errors"] == []
    assert found["scripts"] == 1
    assert found["rocketName"] == name
    assert found["description"] == desc and found["descriptionElements"] == 0


def test_the_probe_sees_broken_images_scripts_and_requests(rendered, tmp_path):
    """Negative controls: the checks above would fail for a broken image, a script or a network request."""
    import base64

    out, _, _ = rendered
    html = out.read_text()
    uri = re.search(r'src="(data:image/png;base64,[^"]+)"', html).group(1)
    truncated = base64.b64encode(base64.b64decode(uri.split(",", 1)[1])[:300]).decode()
    bad = html.replace(uri, "data:image/png;base64," + truncated, 1)
    bad = bad.replace("</main>", '<script>alert(1)</script><img src="http://127.0.0.1:9/x.png"></main>', 1)
    page = tmp_path / "bad.html"
    page.write_text(bad)
    found = run_in_browser(page, tmp_path)
    assert [i["ok"] for i in found["images"]].count(False) == 2  # the truncated one and the blocked request
    assert found["alerts"] == []  # the policy stops the script...
    assert any(e.startswith("csp: script-src") for e in found["errors"])  # ...and the probe reports it
    assert any(e.startswith("csp: img-src") and "127.0.0.1" in e for e in found["errors"])
