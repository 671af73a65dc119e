"""`gncsim import` and `gncsim export` as a user runs them, and every class of bad input of issue 15 § 4.

Each bad input must exit with status 2, print exactly one line (``error: ...``) on stderr, no traceback,
and write nothing. The cases are generated: every numeric field of every component of a real design,
mutated in every way; every bomb; every broken container; every bad version.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest
import yaml
from typer.testing import CliRunner

from gncsim.cli import app

from openrocket_helpers import BELLA, ELLIPTICAL, K828FJ, as_zip

runner = CliRunner()
BASE = ELLIPTICAL.read_text()


def run(*args, cwd=None):
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    return subprocess.run([sys.executable, "-m", "gncsim.cli", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, env=env, timeout=300)


def _nth(text: str, tag: str, n: int) -> tuple[int, int]:
    spans = [m.span() for m in re.finditer(rf"<{tag}>[^<]*</{tag}>", text)]
    return spans[n]


def _mutations():
    cases = {}
    for tag in ("length", "rootchord", "height", "thickness", "aftradius", "foreradius", "fincount", "packedlength"):
        count = len(re.findall(rf"<{tag}>[^<]*</{tag}>", BASE))
        for n in range(count):
            a, b = _nth(BASE, tag, n)
            for how, repl in (("missing", ""), ("text", f"<{tag}>abc</{tag}>"), ("empty", f"<{tag}></{tag}>"),
                              ("nan", f"<{tag}>NaN</{tag}>"), ("infinite", f"<{tag}>1e999</{tag}>")):
                cases[f"{tag}[{n}] {how}"] = (BASE[:a] + repl + BASE[b:]).encode()
    return cases


MUTATIONS = _mutations()

NEGATIVE = {
    "mass component mass": BASE.replace("<mass>0.095</mass>", "<mass>-0.095</mass>", 1),
    "override mass": BASE.replace("<mass>0.095</mass>", "<mass>0.095</mass><overridemass>-1</overridemass>", 1),
    "material density": BASE.replace('density="680.0">Cardboard</material>', 'density="-680.0">Cardboard</material>', 1),
    "body length": BASE.replace("<length>0.2</length>", "<length>-0.2</length>", 1),
    "fin count zero": BASE.replace("<fincount>4</fincount>", "<fincount>0</fincount>", 1),
}

STRUCTURE = {
    "no stages": re.sub(r"<stage>.*</stage>", "", BASE, count=1, flags=re.S),
    "no rocket": re.sub(r"<rocket>.*</rocket>", "", BASE, count=1, flags=re.S),
    "empty stage": re.sub(r"(<stage>\s*<name>Sustainer</name>).*?(</stage>)", r"\1\2", BASE, count=1, flags=re.S),
    "no motor": re.sub(r"<motormount>.*?</motormount>", "", BASE, count=1, flags=re.S),
    "no nose cone": re.sub(r"<nosecone>.*?</nosecone>", "", BASE, count=1, flags=re.S),
    "tube fins": BASE.replace("<ellipticalfinset>", "<tubefinset><name>t</name></tubefinset><ellipticalfinset>", 1),
    "two stages": BASE.replace("</stage>", "</stage><stage><name>Booster</name></stage>", 1),
}

CONTAINERS = {
    "binary": bytes(range(256)) * 8,
    "plain text": b"this is not a rocket\n",
    "empty": b"",
    "truncated xml": BASE.encode()[:5000],
    "truncated zip": as_zip(BASE.encode())[:300],
    "zip bomb": as_zip(b"<openrocket version='1.9'>" + b" " * (4 << 20) + b"</openrocket>"),
    "billion laughs": b"""<?xml version="1.0"?><!DOCTYPE l [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">
<!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;">]><openrocket version="1.9"><rocket><name>&c;</name></rocket></openrocket>""",
    "external entity": b"""<?xml version="1.0"?><!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/hostname">]>
<openrocket version="1.9"><rocket><name>&x;</name></rocket></openrocket>""",
    "zipped billion laughs": as_zip(b"""<?xml version="1.0"?><!DOCTYPE l [<!ENTITY a "aaaa"><!ENTITY b "&a;&a;&a;">]>
<openrocket version="1.9"><rocket><name>&b;</name></rocket></openrocket>"""),
}

VERSIONS = {f"version {v!r}": BASE.replace('version="1.9"', f'version="{v}"', 1) for v in ("", "abc", "0.9", "1", "one.nine")}

BAD = {**{f"mutated {k}": v for k, v in MUTATIONS.items()},
       **{f"negative {k}": v.encode() for k, v in NEGATIVE.items()},
       **{f"structure: {k}": v.encode() for k, v in STRUCTURE.items()},
       **{f"container: {k}": v for k, v in CONTAINERS.items()},
       **{k: v.encode() for k, v in VERSIONS.items()}}


def test_the_generated_cases_really_differ_from_the_original():
    assert len(MUTATIONS) >= 100
    assert all(v != BASE.encode() for v in BAD.values())


@pytest.mark.parametrize("case", list(BAD))
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, case):
    src = tmp_path / "in" / "design.ork"
    src.parent.mkdir()
    src.write_bytes(BAD[case])
    out = tmp_path / "out"
    result = runner.invoke(app, ["import", str(src), "-o", str(out / "rocket.yaml")])
    assert result.exit_code == 2, (result.stdout, result.stderr, result.exception)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    assert str(src) in lines[0]
    assert "Traceback" not in result.stderr + result.stdout
    assert not out.exists()


@pytest.mark.parametrize("case", ["container: billion laughs", "container: zip bomb", "structure: no stages",
                                  "mutated length[1] text", "negative mass component mass", "version 'abc'"])
def test_bad_input_in_a_real_process(tmp_path, case):
    src = tmp_path / "design.ork"
    src.write_bytes(BAD[case])
    p = run("import", src, "-o", tmp_path / "out" / "rocket.yaml")
    assert p.returncode == 2
    assert len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr
    assert not (tmp_path / "out").exists()


def test_line_numbers_point_at_the_bad_element(tmp_path):
    a, _ = _nth(BASE, "rootchord", 0)
    line = BASE[:a].count("\n") + 1
    src = tmp_path / "d.ork"
    src.write_bytes(MUTATIONS["rootchord[0] text"])
    result = runner.invoke(app, ["import", str(src), "-o", str(tmp_path / "r.yaml")])
    assert f"{src}:{line}:" in result.stderr


def test_newer_version_imports_with_a_warning(tmp_path):
    src = tmp_path / "d.ork"
    src.write_text(BASE.replace('version="1.9"', 'version="1.12"', 1))
    result = runner.invoke(app, ["import", str(src), "-o", str(tmp_path / "r.yaml")])
    assert result.exit_code == 0, result.stderr
    assert "newer" in result.stderr and (tmp_path / "r.yaml").is_file()


def test_import_zip_ork_validate_and_fly(tmp_path):
    src = tmp_path / "zipped.ork"
    src.write_bytes(as_zip(BELLA.read_bytes()))
    p = run("import", src, "-o", tmp_path / "bella.yaml", "--motor", K828FJ)
    assert p.returncode == 0, p.stderr
    assert "wrote" in p.stdout and (tmp_path / K828FJ.name).is_file()
    assert run("validate", tmp_path / "bella.yaml").returncode == 0
    fly = run("fly", tmp_path / "bella.yaml", "--json", "--no-log")
    assert fly.returncode == 0, fly.stderr


def test_import_compare_prints_the_table_and_writes_the_plot(tmp_path):
    p = run("import", ELLIPTICAL, "-o", tmp_path / "ell.yaml", "--compare")
    assert p.returncode == 0, p.stderr
    for q in ("apogee", "max velocity", "CG at burnout", "CP at burnout", "stability margin at rail exit",
              "Cd at Mach 0.3"):
        assert q in p.stdout
    assert (tmp_path / "ell_openrocket.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_simulation_number_out_of_range(tmp_path):
    result = runner.invoke(app, ["import", str(ELLIPTICAL), "-o", str(tmp_path / "r.yaml"), "--simulation", "3"])
    assert result.exit_code == 2 and "stores 1 simulation" in result.stderr
    assert not (tmp_path / "r.yaml").exists()


def test_export_then_import_in_processes(tmp_path):
    assert run("import", ELLIPTICAL, "-o", tmp_path / "a.yaml").returncode == 0
    p = run("export", tmp_path / "a.yaml", "--ork", tmp_path / "a.ork")
    assert p.returncode == 0, p.stderr
    assert run("import", tmp_path / "a.ork", "-o", tmp_path / "b.yaml").returncode == 0
    a = yaml.safe_load((tmp_path / "a.yaml").read_text())
    b = yaml.safe_load((tmp_path / "b.yaml").read_text())
    assert a["motor"].pop("file") == "a_thrust.csv" and b["motor"].pop("file") == "b_thrust.csv"
    assert a == b


@pytest.mark.parametrize("args,message", [
    (["export", "missing.yaml", "--ork", "x.ork"], "not found"),
    (["export", "ROCKET", "--ork", "x.txt"], ".ork"),
    (["import", "ELL", "-o", "x.txt"], ".yaml"),
    (["import", "ELL", "-o", "r.yaml", "--motor", "missing.eng"], "not found"),
])
def test_bad_command_arguments(tmp_path, args, message):
    args = [str(ELLIPTICAL) if a == "ELL" else a for a in args]
    if "ROCKET" in args:
        assert runner.invoke(app, ["import", str(ELLIPTICAL), "-o", str(tmp_path / "r.yaml")]).exit_code == 0
        args = [str(tmp_path / "r.yaml") if a == "ROCKET" else a for a in args]
    args = [str(tmp_path / a) if a.endswith((".txt", ".ork", ".eng")) or a == "missing.yaml" or a == "r.yaml" else a
            for a in args]
    before = set(tmp_path.iterdir())
    result = runner.invoke(app, args)
    assert result.exit_code == 2 and message in result.stderr
    assert set(tmp_path.iterdir()) == before
