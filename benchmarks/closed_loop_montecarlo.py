"""The paper's Fig. 6 experiment: a Monte Carlo of the fin-tab rocket with the scheduled LQR on the EKF, against open loop.

1. ``gncsim design rockets/fin_tabs_114in.yaml`` writes the gain schedule (``schedule.json``) into the output
   folder (or ``--schedule FILE`` reuses one).
2. Closed loop: ``rockets/fin_tabs_114in_ekf.yaml`` (IMU 200 Hz, barometer, GPS, pad alignment and the EKF)
   with its controller replaced by the scheduled LQR at 200 Hz that reads the EKF's estimate.
3. Open loop: the same rocket without flight software (no sensors, controller or actuators).

Both fly ``N`` samples of the dispersions of ``rockets/fin_tabs_114in_ekf_montecarlo.yaml`` (mass, motor, pad,
wind; the sensor fields only in the closed loop, which has sensors) with the same seed, on ``--workers``
local processes. Prints the wall time and the time per sample of each run, the landing dispersion (CEP: the
median distance from the mean landing point; the 50 % and 95 % ellipses) both ways, and the same of the
point under apogee (the drift the controller acts on; the descent under the parachutes is not controlled), and writes into the
output folder each run's ``landing_dispersion.png`` and ``trajectories.png`` and ``fig6_landing.png``
(both landing clouds and their 95 % ellipses on one map).

Run: ``python benchmarks/closed_loop_montecarlo.py [--n 100] [--workers 2] [--out DIR] [--schedule FILE]``.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gncsim.analysis.statistics import dispersion_ellipse, ellipse_points  # noqa: E402
from gncsim.build import build_model  # noqa: E402
from gncsim.config.loader import load_rocket_file  # noqa: E402
from gncsim.dispersion.commands import montecarlo_outputs  # noqa: E402
from gncsim.dispersion.runner import run_montecarlo  # noqa: E402
from gncsim.dispersion.study import make_study  # noqa: E402

ROCKET = ROOT / "rockets" / "fin_tabs_114in_ekf.yaml"
STUDY = ROOT / "rockets" / "fin_tabs_114in_ekf_montecarlo.yaml"
SOFTWARE_SECTIONS = ("sensors", "navigation", "controller", "actuators")


def design_schedule(out: Path) -> Path:
    """Run ``gncsim design`` on the fin-tab example into ``out/design`` and return its schedule.json."""
    import subprocess

    folder = out / "design"
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", "import sys; from gncsim.cli import main; sys.exit(main())", "design",
                    str(ROOT / "rockets" / "fin_tabs_114in.yaml"), "--out", str(folder)],
                   check=True, cwd=ROOT, stdout=subprocess.DEVNULL, env={**__import__("os").environ,
                                                                        "PYTHONPATH": str(ROOT)})
    print(f"gncsim design: {time.perf_counter() - t0:.1f} s")
    return folder / "schedule.json"


def rocket_file(out: Path, name: str, schedule: Path | None) -> Path:
    """The EKF variant closed on the scheduled LQR (``schedule``) or, without one, with no flight software."""
    data = yaml.safe_load(ROCKET.read_text())
    data["motor"]["file"] = str(ROCKET.parent / data["motor"]["file"])
    data.pop("design", None)
    if schedule is None:
        for key in SOFTWARE_SECTIONS:
            data.pop(key, None)
        data["name"] += ", open loop"
    else:
        data["controller"] = {"type": "scheduled", "name": "attitude", "rate_hz": 200, "enable": "rail_exit",
                              "disable": "apogee", "schedule": str(schedule.resolve())}
        data["name"] += ", scheduled LQR"
    path = out / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def study_of(path: Path, software: bool):
    """The Monte Carlo file's dispersions on ``path`` (the sensor fields only where there are sensors)."""
    spec = yaml.safe_load(STUDY.read_text())["dispersions"]
    from gncsim.dispersion.software import SOFTWARE_PARAMETERS

    parameters = {k: v for k, v in spec["parameters"].items() if software or k not in SOFTWARE_PARAMETERS}
    loaded = load_rocket_file(path)
    return make_study(loaded, parameters, model=build_model(loaded), sampling=spec.get("sampling", "lhs"))


def landing_dispersion(cols, point: str = "landing") -> dict:
    """Mean ``point`` (landing or apogee), CEP (median distance from it) and the 50 % and 95 % ellipses of
    the ok samples."""
    ok = cols["status"] == "ok"
    east, north = cols[f"{point}_east_m"][ok], cols[f"{point}_north_m"][ok]
    centre = np.array([east.mean(), north.mean()])
    cep = float(np.median(np.hypot(east - centre[0], north - centre[1])))
    return {"n_ok": int(ok.sum()), "east": east, "north": north, "centre": centre, "cep": cep,
            "e50": dispersion_ellipse(east, north, 0.50), "e95": dispersion_ellipse(east, north, 0.95)}


def plot_fig6(closed: dict, open_: dict, path: Path) -> None:
    """Both landing clouds and their 95 % ellipses on one map (the paper's Fig. 6)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 6))
    for d, label, colour in ((open_, "open loop", "tab:red"), (closed, "scheduled LQR + EKF", "tab:blue")):
        ax.scatter(d["east"], d["north"], s=6, color=colour, alpha=0.6, label=f"{label} ({d['n_ok']})")
        if d["e95"] is not None:
            x, y = ellipse_points(d["e95"])
            ax.plot(x, y, color=colour, lw=1.5, label=f"{label}: 95 % ellipse, CEP {d['cep']:.0f} m")
    ax.plot([0], [0], "k^", label="pad")
    ax.set_xlabel("East (m)")
    ax.set_ylabel("North (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Fin-tab rocket: landing dispersion, closed loop vs open loop")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _describe(name: str, d: dict) -> str:
    text = f"{name}: CEP {d['cep']:.1f} m about ({d['centre'][0]:.1f} E, {d['centre'][1]:.1f} N)"
    for key, label in (("e50", "50 %"), ("e95", "95 %")):
        e = d[key]
        if e is not None:
            text += f"; {label} ellipse {e.semi_major:.1f} x {e.semi_minor:.1f} m"
    return text


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=114)
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--schedule", type=Path, default=None)
    args = ap.parse_args(argv)
    out = args.out or Path(tempfile.mkdtemp(prefix="fig6_"))
    out.mkdir(parents=True, exist_ok=True)
    schedule = args.schedule or design_schedule(out)
    results = {}
    for name, sched in (("closed_loop", schedule), ("open_loop", None)):
        study = study_of(rocket_file(out, name, sched), software=sched is not None)
        t0 = time.perf_counter()
        run = run_montecarlo(study, args.n, seed=args.seed, out=out / name, workers=args.workers, progress=False)
        wall = time.perf_counter() - t0
        montecarlo_outputs(run, plots=True)
        cols = run.columns()
        results[name] = landing_dispersion(cols)
        results[name + " apogee"] = landing_dispersion(cols, "apogee")
        print(f"{name}: {args.n} samples on {args.workers} workers in {wall:.1f} s "
              f"({wall / args.n * 1e3:.0f} ms per sample), {results[name]['n_ok']} ok")
    for name, d in results.items():
        print(_describe(name, d))
    plot_fig6(results["closed_loop"], results["open_loop"], out / "fig6_landing.png")
    print(f"plots in {out}")


if __name__ == "__main__":
    main()
