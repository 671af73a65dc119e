"""provenance-<command>.json: what every output folder records so that its result can be reproduced."""

from __future__ import annotations

import hashlib
import json
import shlex
import sys

import pytest

from gncsim import __version__
from gncsim.provenance import PROVENANCE_FORMAT, file_record, write_provenance


@pytest.mark.parametrize("keep_text", [True, False])
def test_file_record(tmp_path, keep_text):
    p = tmp_path / "r.yaml"
    p.write_text("name: Ünïcode rocket\n")
    rec = file_record("rocket", p, keep_text=keep_text)
    assert rec["sha256"] == hashlib.sha256(p.read_bytes()).hexdigest()
    assert rec["bytes"] == len(p.read_bytes()) and rec["path"] == str(p.resolve())
    assert ("text" in rec) is keep_text and (not keep_text or rec["text"] == p.read_text())


def test_write_provenance(tmp_path, monkeypatch):
    monkeypatch.setattr(sys, "argv", ["/usr/bin/gncsim", "fly", "my rocket.yaml", "--out", "x"])
    p = tmp_path / "r.yaml"
    p.write_text("name: x\n")
    path = write_provenance(tmp_path, "fly", [file_record("rocket", p, keep_text=True)], seed=42)
    assert path == tmp_path / "provenance-fly.json"
    rec = json.loads(path.read_text())
    assert rec["format"] == PROVENANCE_FORMAT and rec["command"] == "fly" and rec["seed"] == 42
    assert rec["command_line"] == "gncsim fly 'my rocket.yaml' --out x"  # quoted so that it can be pasted
    assert rec["gncsim_version"] == __version__
    assert {"numpy", "scipy", "numba", "pydantic", "pyarrow"} <= set(rec["dependencies"])
    assert rec["machine"]["cpus"] >= 1 and rec["date"].endswith("+00:00")
    assert not list(tmp_path.glob("*.tmp"))


def test_command_line_of_a_real_run(calisto_path, tmp_path):
    """As a user runs it: the recorded command line is the one typed (after the program name)."""
    import os
    import subprocess

    out = tmp_path / "o ut"
    p = subprocess.run([sys.executable, "-m", "gncsim.cli", "fly", str(calisto_path), "--out", str(out), "--no-log",
                        "--kml"], capture_output=True, text=True, timeout=300,
                       env=dict(os.environ, PYTHONWARNINGS="ignore"))
    assert p.returncode == 0, p.stderr
    rec = json.loads((out / "provenance-fly.json").read_text())
    assert rec["command_line"] == "gncsim " + shlex.join(["fly", str(calisto_path), "--out", str(out), "--no-log",
                                                           "--kml"])
    assert f"'{out}'" in rec["command_line"]  # the space is quoted
    assert rec["seed"] is not None and rec["files"][0]["text"] == calisto_path.read_text()
    assert sorted(q.name for q in out.iterdir()) == ["flight.kml", "provenance-fly.json"]
