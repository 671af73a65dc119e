"""Requirements on Monte Carlo statistics, for CI pipelines (``--require``).

A requirement reads ``OUTCOME.STAT OP NUMBER``, for example
``apogee_m.p05 > 3000`` or ``landing_radius_m.p99 < 1500``:

* OUTCOME is an outcome column (``apogee_m``, ``landing_radius_m``, …);
* STAT is ``mean``, ``std``, ``min``, ``max``, ``p01``, ``p05``, ``p50``,
  ``p95`` or ``p99``;
* OP is ``<``, ``<=``, ``>``, ``>=``;
* NUMBER is a number in the outcome's SI unit.

The whole-run counts ``n_failed`` and ``failed_fraction`` stand alone:
``n_failed <= 2``. A malformed requirement raises
:class:`~gncsim.errors.GncsimInputError` (exit status 2); a requirement
that does not hold makes ``gncsim montecarlo`` exit with status 1.
"""

from __future__ import annotations

import math
import operator
import re
from dataclasses import dataclass

from ..errors import GncsimInputError
from ..textfile import NUMBER_PATTERN
from .batch import OUTCOME_KEYS

__all__ = ["STATS", "Requirement", "RequirementResult", "parse_requirement", "check_requirements"]

#: Statistics a requirement may name.
STATS = ("mean", "std", "min", "max", "p01", "p05", "p50", "p95", "p99")
_RUN = ("n_failed", "failed_fraction")
_OPS = {"<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge}
_NUM = NUMBER_PATTERN
_RE = re.compile(rf"^\s*([A-Za-z_][A-Za-z0-9_]*)(?:\.([A-Za-z0-9_]+))?\s*(<=|>=|<|>)\s*({_NUM})\s*$")


@dataclass(frozen=True)
class Requirement:
    """A parsed requirement ``outcome.stat op threshold`` (``stat`` is None for run counts)."""

    text: str
    outcome: str
    stat: str | None
    op: str
    threshold: float

    @property
    def label(self) -> str:
        """``outcome.stat`` as written."""
        return self.outcome if self.stat is None else f"{self.outcome}.{self.stat}"


@dataclass(frozen=True)
class RequirementResult:
    """The verdict on one requirement.

    Attributes
    ----------
    requirement : Requirement
    value : float or None
        The statistic (None if it could not be computed, e.g. every sample failed).
    passed : bool
    margin : float or None
        By how much it holds (positive) or fails (negative), in the outcome's unit.
    """

    requirement: Requirement
    value: float | None
    passed: bool
    margin: float | None

    def message(self) -> str:
        """One line for the terminal."""
        r = self.requirement
        if self.value is None:
            return f"FAIL  {r.text}: {r.label} is undefined (no successful sample)"
        word = "ok  " if self.passed else "FAIL"
        how = "holds" if self.passed else "fails"
        return (f"{word}  {r.label} = {self.value:.6g} {r.op} {r.threshold:g}: {how} by "
                f"{abs(self.margin):.6g}")


def parse_requirement(text: str, outcomes=OUTCOME_KEYS) -> Requirement:
    """Parse ``'apogee_m.p05 > 3000'``.

    Parameters
    ----------
    text : str
        ``OUTCOME.STATISTIC OP VALUE``, with an outcome key, a statistic of the summary (``mean``, ``std``,
        ``p05``, ...), one of ``< <= > >= ==`` and a number.
    outcomes : tuple of str
        The outcome keys a requirement may name.

    Returns
    -------
    Requirement

    Raises
    ------
    GncsimInputError
        If the text is malformed or names an unknown outcome or statistic."""
    m = _RE.match(text)
    if not m:
        raise GncsimInputError(f"malformed requirement {text!r}: write OUTCOME.STAT OP NUMBER, "
                               "e.g. 'apogee_m.p05 > 3000' (OP one of < <= > >=)", field="--require")
    outcome, stat, op, num = m.groups()
    if outcome in _RUN:
        if stat is not None:
            raise GncsimInputError(f"requirement {text!r}: {outcome} takes no statistic", field="--require")
    else:
        if outcome not in outcomes:
            raise GncsimInputError(f"requirement {text!r}: unknown outcome {outcome!r} "
                                   f"(one of {', '.join(outcomes)}, n_failed, failed_fraction)", field="--require")
        if stat is None or stat not in STATS:
            raise GncsimInputError(f"requirement {text!r}: the statistic must be one of {', '.join(STATS)}",
                                   field="--require")
    return Requirement(text.strip(), outcome, stat, op, float(num))


def check_requirements(requirements, summary: dict) -> list[RequirementResult]:
    """Evaluate parsed requirements against a summary (:func:`gncsim.analysis.statistics.summarize`).

    Parameters
    ----------
    requirements : iterable of Requirement
        From :func:`parse_requirement`.
    summary : dict
        A Monte Carlo summary.

    Returns
    -------
    list of RequirementResult
        One per requirement: the value found, whether it passed and the margin."""
    out = []
    for r in requirements:
        if r.stat is None:
            value = float(summary["n_failed"]) if r.outcome == "n_failed" else \
                (summary["n_failed"] / summary["n"] if summary["n"] else math.nan)
        else:
            value = summary.get(r.outcome, {}).get(r.stat)
        if value is None or not math.isfinite(value):
            out.append(RequirementResult(r, None, False, None))
            continue
        passed = _OPS[r.op](value, r.threshold)
        margin = value - r.threshold if r.op in (">", ">=") else r.threshold - value
        out.append(RequirementResult(r, float(value), bool(passed), float(margin)))
    return out
