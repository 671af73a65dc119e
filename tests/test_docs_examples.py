"""Every YAML example of README.md and docs/*.md is a file that a test flies (or validates, if marked).

How the blocks are read (a block is the text between a line ```` ```yaml ```` or ```` ```yml ```` and
the next ```` ``` ````):

* A block whose first line starts with ``# fragment`` is a part of a rocket file. It is merged
  over ``rockets/calisto.yaml`` (each of its top-level keys replaces Calisto's) and the result
  must pass the schema and the consistency checks; the files it names need not exist.
* Any other block is a whole file, read as if it were saved in ``rockets/`` (``data/...`` and
  ``calisto.yaml`` resolve there). A rocket file must fly from ignition to landing with status
  ``ok``; a Monte Carlo file (one that names a ``rocket:``) must validate and fly two samples.
"""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
FRAGMENT = "# fragment"


def yaml_blocks(path: Path) -> list[tuple[int, str]]:
    """(first line number, text) of every YAML code block of a Markdown file."""
    blocks, lines = [], path.read_text(encoding="utf-8").splitlines()
    start = None
    for n, line in enumerate(lines, 1):
        if start is None and re.fullmatch(r"\s*```\s*ya?ml\s*", line):
            start = n + 1
        elif start is not None and re.fullmatch(r"\s*```\s*", line):
            blocks.append((start, "\n".join(lines[start - 1:n - 1]) + "\n"))
            start = None
    assert start is None, f"{path}: unclosed code block from line {start - 1}"
    return blocks


BLOCKS = [(doc, line, text) for doc in DOCUMENTS for line, text in yaml_blocks(doc)]
IDS = [f"{doc.relative_to(ROOT)}:{line}" for doc, line, _ in BLOCKS]


def test_the_examples_are_found():
    found = {doc.name for doc, _, _ in BLOCKS}
    assert {"README.md", "montecarlo.md", "datcom.md"} <= found
    assert sum(not text.startswith(FRAGMENT) for _, _, text in BLOCKS) >= 2


@pytest.fixture(scope="module")
def rockets_copy(tmp_path_factory) -> Path:
    """A copy of rockets/ (rocket files and data) to save the examples in."""
    dest = tmp_path_factory.mktemp("docs") / "rockets"
    shutil.copytree(ROOT / "rockets", dest, ignore=shutil.ignore_patterns(".gncsim-*"))
    return dest


@pytest.mark.parametrize("doc, line, text", BLOCKS, ids=IDS)
def test_yaml_example(doc, line, text, rockets_copy, tmp_path, capsys):
    from gncsim.build import build_plant, load_model
    from gncsim.config.loader import load_rocket_file
    from gncsim.flight.simulation import simulate

    where = f"{doc.relative_to(ROOT)}:{line}"
    data = yaml.safe_load(text)
    assert isinstance(data, dict), f"{where}: not a YAML mapping"
    path = rockets_copy / f"example_{doc.stem}_{line}.yaml"
    if text.startswith(FRAGMENT):
        base = yaml.safe_load((ROOT / "rockets" / "calisto.yaml").read_text())
        path.write_text(yaml.safe_dump({**base, **data}, sort_keys=False))
        load_rocket_file(path, check_files=False)
        return
    path.write_text(text)
    if "rocket" in data and "body" not in data:  # a Monte Carlo file
        from gncsim.dispersion.commands import montecarlo_command
        from gncsim.dispersion.study import load_study

        study = load_study(path)
        assert study.parameters, f"{where}: no dispersed parameter"
        code = montecarlo_command(path, 2, seed=1, out=tmp_path / "mc", json_output=True, workers=1, plots=False,
                                  progress=False)
        summary = json.loads(capsys.readouterr().out)
        assert code == 0 and summary["n"] == 2 and summary["n_failed"] == 0, where
        return
    summary = simulate(build_plant(load_model(path)), log=False).summary()
    assert summary["status"] == "ok", f"{where}: {summary['reason']}"
    assert summary["landing_time_s"] is not None and summary["apogee_m"] > 100.0, where
