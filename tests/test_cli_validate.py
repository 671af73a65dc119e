"""``gncsim validate`` takes rocket files, rocket files with dispersions, and Monte Carlo files."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from gncsim.cli import app

ROCKETS = Path(__file__).resolve().parents[1] / "rockets"
MC_BODY = """rocket: rocket.yaml
samples: 50
seed: 7
dispersions:
  sampling: random
  parameters:
    wet_mass: {gaussian: 0.3}
    k_ca: {uniform: [0.9, 1.1]}
    rail_elevation: {gaussian: 1.5, mean: 84}
"""


def _validate(path: Path):
    return CliRunner().invoke(app, ["validate", str(path)])


def _one_error_line(res) -> str:
    assert res.exit_code == 2, res.output
    assert res.exception is None or isinstance(res.exception, SystemExit)
    lines = [line for line in res.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in res.stderr, res.stderr
    return lines[0]


@pytest.fixture
def rocket(tmp_path, rocket_text) -> Path:
    p = tmp_path / "rocket.yaml"
    p.write_text(rocket_text)
    return p


def test_rocket_file():
    res = _validate(ROCKETS / "calisto.yaml")
    assert res.exit_code == 0
    assert res.stdout.splitlines() == [line for line in res.stdout.splitlines() if "OK — Calisto:" in line]
    assert len(res.stdout.splitlines()) == 1


def test_the_example_monte_carlo_file_and_its_rocket():
    res = _validate(ROCKETS / "calisto_montecarlo.yaml")
    assert res.exit_code == 0, res.output
    mc, rocket = res.stdout.splitlines()
    assert mc.startswith(f"{ROCKETS / 'calisto_montecarlo.yaml'}: OK — Monte Carlo file: 21 dispersed parameters (k_ca,")
    assert "lhs sampling, 1000 samples, seed 2026" in mc and mc.endswith(str(ROCKETS / "calisto.yaml"))
    assert rocket.startswith(f"{ROCKETS / 'calisto.yaml'}: OK — Calisto:")


def test_a_monte_carlo_file_with_defaults(tmp_path, rocket):
    mc = tmp_path / "mc.yaml"
    mc.write_text(f"rocket: {rocket.name}\ndispersions:\n  parameters:\n    wind_speed: {{uniform: [0, 5]}}\n")
    res = _validate(mc)
    assert res.exit_code == 0, res.output
    assert res.stdout.splitlines()[0] == (f"{mc}: OK — Monte Carlo file: 1 dispersed parameter (wind_speed), lhs "
                                          f"sampling, default samples, seed random; its rocket file is {rocket}")


def test_a_rocket_file_with_dispersions(tmp_path, rocket_text):
    p = tmp_path / "dispersed.yaml"
    p.write_text(rocket_text + "\ndispersions:\n  parameters:\n    wet_mass: {gaussian: 0.3}\n    k_ca: {gaussian: 0.1}\n")
    res = _validate(p)
    assert res.exit_code == 0, res.output
    disp, ok = res.stdout.splitlines()
    assert disp == f"{p}: OK — dispersions: 2 dispersed parameters (wet_mass, k_ca), lhs sampling"
    assert ok.startswith(f"{p}: OK — Calisto:")


# (what is broken, edit of the Monte Carlo text, which file the message names, its field)
MC_ERRORS = [
    ("unknown parameter", ("wet_mass:", "wet_mas:"), "mc", "dispersions.parameters.wet_mas"),
    ("negative 3 sigma", ("{gaussian: 0.3}", "{gaussian: -0.3}"), "mc", "dispersions.parameters.wet_mass.gaussian"),
    ("reversed bounds", ("[0.9, 1.1]", "[1.1, 0.9]"), "mc", "dispersions.parameters.k_ca"),
    ("unknown distribution key", ("{gaussian: 1.5, mean: 84}", "{gaussian: 1.5, median: 84}"), "mc",
     "dispersions.parameters.rail_elevation.median"),
    ("unknown sampling", ("sampling: random", "sampling: sobol"), "mc", "dispersions.sampling"),
    ("unknown top-level key", ("seed: 7", "seeds: 7"), "mc", "seeds"),
    ("missing rocket file", ("rocket: rocket.yaml", "rocket: nowhere.yaml"), "mc", "rocket"),
    ("rocket file with an error", ("count: 4", "count: -4"), "rocket", "fins[0].count"),
    ("rocket file with an unknown key", ("simulation:", "simulatoin:"), "rocket", "simulatoin"),
]


@pytest.mark.parametrize("what, edit, culprit, field", MC_ERRORS, ids=[e[0] for e in MC_ERRORS])
def test_a_broken_monte_carlo_file_or_rocket_exits_2_naming_file_line_and_field(tmp_path, rocket_text, what, edit,
                                                                               culprit, field):
    old, new = edit
    rocket = tmp_path / "rocket.yaml"
    mc_text = MC_BODY
    if old in rocket_text and culprit == "rocket":
        rocket_text = rocket_text.replace(old, new, 1)
    else:
        assert old in mc_text, what
        mc_text = mc_text.replace(old, new, 1)
    rocket.write_text(rocket_text)
    mc = tmp_path / "mc.yaml"
    mc.write_text(mc_text)
    line = _one_error_line(_validate(mc))
    target = mc if culprit == "mc" else rocket
    m = re.match(rf"error: {re.escape(str(target))}:(\d+): {re.escape(field)}: \S", line)
    assert m, line
    assert new in target.read_text().splitlines()[int(m.group(1)) - 1]  # the line of the edit


@pytest.mark.parametrize("body", ["rocket: [a, b]\n", "rocket: x.yaml\ndispersions: 3\n", "rocket: {}\n"])
def test_a_malformed_monte_carlo_file_exits_2(tmp_path, body):
    mc = tmp_path / "mc.yaml"
    mc.write_text(body)
    line = _one_error_line(_validate(mc))
    assert line.startswith(f"error: {mc}")


@pytest.mark.parametrize("content", [b"\xff\xfe not text", b"rocket: [\n", b"", None], ids=["not-utf8", "syntax",
                                                                                           "empty", "missing"])
def test_an_unreadable_file_exits_2_with_one_line(tmp_path, content):
    p = tmp_path / "file.yaml"
    if content is not None:
        p.write_bytes(content)
    assert _one_error_line(_validate(p)).startswith(f"error: {p}")


@pytest.mark.parametrize("impulse, earth, warned", [
    (None, "", False),                                   # Calisto: about 6 km at most
    (16000, "", True),                                   # Δv ≈ 900 m/s: up to 42 km
    (16000, "  earth_rotation: true\n  gravity: {model: wgs84}\n", False),
    (16000, "  earth_rotation: true\n", True),           # still constant gravity
])
def test_validate_warns_when_the_apogee_may_leave_the_flat_earth_range(tmp_path, rocket_text, impulse, earth, warned):
    text = rocket_text
    if impulse is not None:
        text = text.replace("  propellant_mass: 2.955912\n", f"  propellant_mass: 2.955912\n  total_impulse: {impulse}\n")
    text = text.replace("  gravity: 9.79133\n", earth or "  gravity: 9.79133\n")
    p = tmp_path / "rocket.yaml"
    p.write_text(text)
    res = _validate(p)
    assert res.exit_code == 0, res.output
    assert ("flat, non-rotating Earth" in res.stderr) == warned, res.stderr
    if warned:
        assert re.search(r"rocket\.yaml:\d+: environment: the apogee may reach 4\d km", res.stderr), res.stderr
