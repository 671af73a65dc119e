"""The documented API: numpydoc sections on every export, runnable examples, one equation format.

The packages checked here are those whose public functions carry the numpydoc sections
(``gncsim.analysis``, ``gncsim.environment`` and the two command functions of
``gncsim.dispersion``); the equation format is checked in every source and documentation file
in every module, document and example.
"""

from __future__ import annotations

import doctest
import importlib
import inspect
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCUMENTED_PACKAGES = ("gncsim.analysis", "gncsim.environment", "gncsim.gnc", "gncsim.dispersion", "gncsim.config",
                       "gncsim.aero.datcom")
DOCUMENTED_FUNCTIONS = ("gncsim.dispersion.commands:montecarlo_command", "gncsim.dispersion.commands:sweep_command")
DOCTEST_MODULES = ("gncsim.jsonsafe", "gncsim.console", "gncsim.analysis.plots", "gncsim.analysis.measured_log",
                   "gncsim.analysis.compare", "gncsim.environment.atmosphere", "gncsim.environment.weather",
                   "gncsim.registry", "gncsim.gnc.blocks", "gncsim.gnc.software", "gncsim.dispersion.sweep")


def _exports():
    for pkg in DOCUMENTED_PACKAGES:
        mod = importlib.import_module(pkg)
        for name in mod.__all__:
            obj = getattr(mod, name)
            if inspect.isfunction(obj) or inspect.isclass(obj):
                yield f"{pkg}.{name}", obj
    for spec in DOCUMENTED_FUNCTIONS:
        mod, name = spec.split(":")
        yield f"{mod}.{name}", getattr(importlib.import_module(mod), name)


def _sections(doc: str) -> set[str]:
    return set(re.findall(r"^\s*([A-Z][a-z]+)\n\s*-{3,}\s*$", doc, flags=re.M))


EXPORTS = dict(_exports())


@pytest.mark.parametrize("name", EXPORTS)
def test_exports_have_numpydoc_sections(name):
    obj = EXPORTS[name]
    doc = inspect.getdoc(obj) or ""
    summary = doc.split("\n\n")[0]
    assert summary and summary[0].isupper() or summary.startswith("``"), f"{name}: no summary line"
    found = _sections(doc)
    if inspect.isclass(obj):
        assert found & {"Parameters", "Attributes"}, f"{name}: no Parameters or Attributes section"
        return
    params = [p for p in inspect.signature(obj).parameters.values() if p.name not in ("self", "cls")]
    if params:
        assert "Parameters" in found, f"{name}: no Parameters section"
        documented = re.findall(r"^(\*{0,2}\w+(?:, \w+)*) ?:", doc.split("Parameters", 1)[1], flags=re.M)
        names = {n.strip("*") for entry in documented for n in entry.split(", ")}
        missing = [p.name for p in params if p.name not in names]
        assert not missing, f"{name}: parameters not documented: {missing}"
    assert "Returns" in found, f"{name}: no Returns section"


@pytest.mark.parametrize("module", DOCTEST_MODULES)
def test_examples_run(module):
    result = doctest.testmod(importlib.import_module(module), optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0


BAD_EQUATION = re.compile(
    r"\b[Ee]qs?\.?\s*\d"  # eq. 12, eq 12, eqs. 17–18
    r"|\b[Ee]quations?\s*\(?\d"  # equation 12, equations (8)
    r"|\b[Ee]qs?\.\s*\(\d+\)\s*[-–]\s*\d"  # eqs. (17)–18
    r"|\(\d{1,2}\)-\(\d{1,2}\)"  # a hyphen for a range: (17)-(18)
)


def _checked_files():
    for path in sorted([*ROOT.glob("gncsim/**/*.py"), *ROOT.glob("docs/*.md"), ROOT / "README.md",
                        *ROOT.glob("benchmarks/*.py"), *ROOT.glob("rockets/*.yaml")]):
        yield path.relative_to(ROOT).as_posix()


@pytest.mark.parametrize("rel", list(_checked_files()))
def test_equation_numbers_are_written_eq_n(rel):
    bad = [f"{rel}:{n}: {line.strip()}" for n, line in enumerate((ROOT / rel).read_text(encoding="utf-8").splitlines(), 1)
           if BAD_EQUATION.search(line)]
    assert not bad, "write eq. (N) or eqs. (N)–(M):\n" + "\n".join(bad)


@pytest.mark.parametrize("text, ok", [("eq. (15)", True), ("eqs. (17)–(18)", True), ("Niskanen eq. (3.94)", True),
                                      ("eq. 12", False), ("(eq. 12)", False), ("eqs. 17–18", False),
                                      ("eqs. (17)–18", False), ("equation 5", False), ("(17)-(18)", False)])
def test_the_equation_pattern_itself(text, ok):
    assert (BAD_EQUATION.search(text) is None) == ok
