"""--pdf: the report printed by headless Chromium (skipped where none is installed)."""

from __future__ import annotations

import pytest
from report_helpers import chromium, cli


@pytest.mark.skipif(chromium() is None, reason="headless Chromium is not installed (apt-get install chromium)")
def test_pdf(flight_dir, tmp_path):
    out = tmp_path / "report.html"
    r = cli("report", flight_dir, "-o", out, "--pdf")
    assert r.exit_code == 0, r.stderr
    pdf = out.with_suffix(".pdf").read_bytes()
    assert pdf.startswith(b"%PDF-") and pdf.rstrip().endswith(b"%%EOF")
    assert pdf.count(b"/Type /Page") - pdf.count(b"/Type /Pages") >= 3  # rocket, flight, provenance: one page each
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.html", "report.pdf"]
