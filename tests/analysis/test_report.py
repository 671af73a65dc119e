"""The flight table that ``gncsim fly`` prints."""

from __future__ import annotations

import pytest

from gncsim.analysis.report import SUMMARY_LABELS, flight_table


def _rows(text: str) -> dict[str, list[str]]:
    """label → the cells after it (the longest label that starts the line: 'rail exit speed', not 'rail exit')."""
    rows = {}
    for line in text.splitlines():
        cell = line.strip()
        labels = [lbl for _, lbl, _, _ in SUMMARY_LABELS if cell.startswith(lbl + " ")]
        if labels:
            label = max(labels, key=len)
            rows[label] = cell[len(label):].split()
    return rows


def test_every_outcome_with_its_value_and_unit(calisto_result):
    s = calisto_result.summary()
    text = flight_table(s, "Calisto")
    lines = text.splitlines()
    assert lines[0] == "Calisto"
    rows = _rows(text)
    for key, label, unit, fmt in SUMMARY_LABELS:
        assert rows[label] == [fmt.format(s[key])] + ([unit] if unit else []), label
    for chute in s["parachutes"]:
        assert any(line.split()[:3] == [chute["name"], "open", f"{chute['open_time_s']:.2f}"] for line in lines)
    assert lines[-1].split() == ["status", "ok"]
    assert all(line == line.rstrip() for line in lines)


@pytest.mark.parametrize("missing", [k for k, *_ in SUMMARY_LABELS])
def test_a_missing_outcome_is_a_dash_and_a_failure_gives_its_reason(calisto_result, missing):
    s = {**calisto_result.summary(), missing: None, "status": "failed", "reason": "tumbled"}
    text = flight_table(s)
    label = next(lbl for k, lbl, _, _ in SUMMARY_LABELS if k == missing)
    assert _rows(text)[label][0] == "—"
    assert text.splitlines()[-1].split() == ["status", "failed:", "tumbled"]
