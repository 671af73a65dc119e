"""The HTML report: self-contained, escaped, the numbers of the folders, provenance, pluggable sections."""

from __future__ import annotations

import hashlib
import json
import re
import shutil
import tomllib
from fnmatch import fnmatch
from pathlib import Path

import pytest
from report_helpers import ROOT, cli, hostile_rocket_text, keyed_cells

from gncsim.analysis.report import SUMMARY_LABELS


@pytest.fixture(scope="module")
def full_report(folders, tmp_path_factory):
    out = tmp_path_factory.mktemp("full") / "report.html"
    r = cli("report", *folders.values(), "-o", out, "--title", "All four")
    assert r.exit_code == 0, r.stderr
    return out.read_text()


def test_one_section_per_folder_and_kind(full_report, folders):
    kinds = re.findall(r'<section class="report-section kind-(\w+)"', full_report)
    assert kinds == ["rocket", "rocket", "flight", "montecarlo", "sweep", "comparison", "provenance"]  # Calisto, NDRT


def test_self_contained(full_report):
    """No reference to anything outside the file: every src is a data: URI, every href an anchor."""
    assert re.findall(r'\bsrc="([^"]*)"', full_report) and all(
        s.startswith("data:image/png;base64,") for s in re.findall(r'\bsrc="([^"]*)"', full_report))
    assert all(h.startswith("#") for h in re.findall(r'\bhref="([^"]*)"', full_report))
    assert not re.search(r"url\(|@import|<link\b|<script\b|<iframe\b", full_report)
    assert "Content-Security-Policy" in full_report and "default-src 'none'" in full_report
    anchors = set(re.findall(r'\bid="([^"]+)"', full_report))
    assert set(h[1:] for h in re.findall(r'\bhref="(#[^"]*)"', full_report)) <= anchors


def _section(html, kind):
    start = html.index(f'data-kind="{kind}"')
    return html[start:html.index("</section>", start)]


def test_flight_numbers_are_the_summary(full_report, flight_dir):
    summary = json.loads((flight_dir / "summary.json").read_text())
    cells = keyed_cells(_section(full_report, "flight"))
    for key, _, _, fmt in SUMMARY_LABELS:
        (raw, text), = cells[key]
        assert float(raw) == summary[key], key
        assert text == fmt.format(summary[key]), key


def test_montecarlo_numbers_are_the_summary(full_report, mc_dir):
    summary = json.loads((mc_dir / "summary.json").read_text())
    cells = keyed_cells(_section(full_report, "montecarlo"))
    for key in ("apogee_m", "landing_radius_m", "max_speed_mps"):
        for stat in ("mean", "p05", "p95"):
            (raw, text), = cells[f"{key}.{stat}"]
            assert float(raw) == summary[key][stat]
            assert text == f"{summary[key][stat]:.5g}"
    assert cells["requirement"] == [(None, "pass"), (None, "FAIL")]
    assert [int(cells["n_failed"][0][0])] == [summary["n_failed"]]


def test_comparison_numbers(full_report, compare_dir):
    data = json.loads((compare_dir / "comparison.json").read_text())
    cells = keyed_cells(_section(full_report, "comparison"))
    for key, q in data["quantities"].items():
        (_, text), = cells[key]
        assert text == f"{q['simulated']:.4g}"


def test_every_plot_of_the_folders_is_embedded(full_report, folders):
    import base64

    embedded = {base64.b64decode(u) for u in re.findall(r'src="data:image/png;base64,([^"]+)"', full_report)}
    for d in folders.values():
        for png in d.glob("*.png"):
            assert png.read_bytes() in embedded, png


def test_provenance_section(full_report, folders):
    for d in folders.values():
        prov = json.loads(next(d.glob("provenance-*.json")).read_text())
        assert prov["command_line"].startswith("gncsim ")
        assert prov["gncsim_version"] and prov["dependencies"]["numpy"]
        rocket = next(f for f in prov["files"] if f["role"] == "rocket")
        assert rocket["sha256"] == hashlib.sha256(Path(rocket["path"]).read_bytes()).hexdigest()
        assert rocket["sha256"] in full_report
    mc = json.loads((folders["montecarlo"] / "provenance-montecarlo.json").read_text())
    assert mc["seed"] == 3 and [f["role"] for f in mc["files"]] == ["montecarlo", "rocket"]


def test_escaping_in_the_markup(write_rocket, rocket_text, tmp_path):
    name = "<script>alert(1)</script>"
    desc = 'A <b>bold</b> claim & an <img src=x onerror="alert(2)">'
    rocket = write_rocket(hostile_rocket_text(rocket_text, name, desc))
    r = cli("fly", rocket, "--out", tmp_path / "f")
    assert r.exit_code == 0, r.stderr
    out = tmp_path / "r.html"
    assert cli("report", tmp_path / "f", "-o", out).exit_code == 0
    html = out.read_text()
    assert "<script" not in html and "<b>" not in html and "<img src=x" not in html
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in html and "&lt;b&gt;bold&lt;/b&gt;" in html


def test_changed_rocket_file_is_reported_as_it_flew(rocket_text, tmp_path):
    rocket = tmp_path / "rocket.yaml"
    rocket.write_text(rocket_text)
    assert cli("fly", rocket, "--out", tmp_path / "f").exit_code == 0
    rocket.write_text(rocket_text.replace("name: Calisto", "name: Edited later", 1))
    out = tmp_path / "r.html"
    assert cli("report", tmp_path / "f", "-o", out).exit_code == 0
    html = out.read_text()
    assert "has changed since this run" in html
    assert '<span class="rocket-name">Calisto</span>' in html and "Edited later" not in html


def test_templates_are_package_data():
    """Every template is declared as package data, so that a wheel installs it."""
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())
    globs = cfg["tool"]["setuptools"]["package-data"]["gncsim"]
    root = ROOT / "gncsim"
    files = [p.relative_to(root).as_posix() for p in (root / "templates").rglob("*") if p.is_file()]
    assert files and all(any(fnmatch(f, g) for g in globs) for f in files), files


def test_every_section_kind_has_its_partial():
    from gncsim.report.kinds import SECTION_KINDS
    from gncsim.report.render import template_environment

    env = template_environment()
    assert [k.name for k in SECTION_KINDS] == ["flight", "montecarlo", "sweep", "comparison"]
    for k in SECTION_KINDS:
        assert env.get_template(k.template)


def test_a_flight_folder_without_plots_still_gets_them(tmp_path, flight_dir):
    d = tmp_path / "f"
    shutil.copytree(flight_dir, d, ignore=shutil.ignore_patterns("*.png", "log.csv"))
    out = tmp_path / "r.html"
    assert cli("report", d, "-o", out).exit_code == 0
    html = out.read_text()
    section = html[html.index('data-kind="flight"'):html.index('data-kind="provenance"')]
    assert section.count("<img ") == 5


def test_report_is_deterministic_but_for_its_date(folders, tmp_path):
    a, b = tmp_path / "a.html", tmp_path / "b.html"
    for p in (a, b):
        assert cli("report", folders["flight"], "-o", p).exit_code == 0
    strip = lambda s: re.sub(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\+00:00", "", s)  # noqa: E731
    assert strip(a.read_text()) == strip(b.read_text())


def test_failed_samples_are_listed_with_their_reasons(tmp_path):
    """CG spread past the CP: some samples tumble; the report lists exactly those, with the reason."""
    import pyarrow.parquet as pq
    from report_helpers import CALISTO

    from gncsim.dispersion.commands import montecarlo_command

    mc = tmp_path / "mc.yaml"
    mc.write_text(f"rocket: {CALISTO}\ndispersions:\n  parameters:\n    wet_cg: {{uniform: [1.4, 2.3]}}\n"
                  "    dry_cg: {uniform: [1.3, 2.3]}\n")
    assert montecarlo_command(mc, 6, seed=1, out=tmp_path / "run", json_output=True, workers=1, plots=False,
                              progress=False) == 0
    res = pq.read_table(tmp_path / "run" / "results.parquet").to_pydict()
    failed = [(s, r) for s, st, r in zip(res["sample"], res["status"], res["reason"]) if st != "ok"]
    assert failed  # the case must exercise the table
    out = tmp_path / "r.html"
    assert cli("report", tmp_path / "run", "-o", out).exit_code == 0
    html = _section(out.read_text(), "montecarlo")
    rows = re.findall(r'<tr><td class="num">(\d+)</td><td>failed</td><td>([^<]+)</td></tr>', html)
    assert [(int(s), r) for s, r in rows] == failed
    assert f"{len(failed)} failed" in html


def test_fly_and_compare_in_one_folder_keep_their_own_provenance(tmp_path):
    """Both default to flights/<rocket>: one folder, two sections, each with its own command line."""
    from report_helpers import NDRT, NDRT_LOG

    d = tmp_path / "flights" / "ndrt"
    assert cli("fly", NDRT, "--out", d).exit_code == 0
    assert cli("compare", NDRT, "--log", NDRT_LOG, "--preset", "ndrt_2020", "--out", d).exit_code == 0
    out = tmp_path / "r.html"
    assert cli("report", d, "-o", out).exit_code == 0
    html = out.read_text()
    kinds = re.findall(r'<section class="report-section kind-(\w+)"', html)
    assert kinds == ["rocket", "flight", "comparison", "provenance"]
    prov = _section(html, "provenance")
    assert prov.count("<th scope=\"row\">command line</th>") == 2
    # the fly record names the rocket file; the compare record the rocket file and the measured log
    assert prov.count(">rocket file</th>") == 2 and prov.count(">measured log file</th>") == 1
    assert json.loads((d / "provenance-fly.json").read_text())["command"] == "fly"
    assert json.loads((d / "provenance-compare.json").read_text())["command"] == "compare"
