"""Rerun the validation flights and write ``docs/validation.md``.

Flies NDRT 2020, EPFL Bella Lui 2020 (real flights, compared with their
measured logs) and Calisto (compared with RocketPy 1.13.0), and writes the
table flight | quantity | measured | gncsim | RocketPy 1.13 | gncsim error |
RocketPy error, then the acceptance criteria of ``tests/acceptance``.

Usage::

    python benchmarks/validation.py [--out docs/validation.md]

The measured values are derived from the logs in ``rockets/data`` with the
``ndrt_2020`` and ``bella_lui_2020`` presets. The RocketPy 1.13.0 values are
simulation results recorded in the fact sheet of RocketPy's reference rockets
(``FLIGHTS.md``; sections given next to each number).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from gncsim.analysis.compare import compare_flight
from gncsim.analysis.measured_log import derived_references, load_measured_log
from gncsim.build import build_plant, load_model
from gncsim.flight.simulation import simulate

__all__ = ["ROCKETPY", "run_cases", "render", "main"]

ROOT = Path(__file__).resolve().parents[1]
ROCKETS = ROOT / "rockets"

#: RocketPy 1.13.0 simulation results with the same inputs (FLIGHTS.md).
ROCKETPY = {
    "NDRT 2020": {  # §2.7, ERA5.nc
        "apogee_m": 1309.655,
        "apogee_time_s": 16.800,
        "max_vertical_speed_mps": 172.65,
        "rail_exit_speed_mps": 8.910,
        "landing_time_s": 89.78,
        "landing_vertical_speed_mps": -4.530,
    },
    "Bella Lui 2020": {  # §3.7, ERA5
        "apogee_m": 460.913,
        "apogee_time_s": 10.611,
        "max_vertical_speed_mps": 86.214,
        "max_acceleration_mps2": 58.552,
        "rail_exit_speed_mps": 12.784,
        "landing_time_s": 35.295,
        "landing_vertical_speed_mps": -19.567,
    },
    "Calisto": {  # §1.6, ISA and no wind
        "apogee_m": 3305.48,
        "apogee_time_s": 25.886,
        "max_speed_mps": 285.96,
        "max_acceleration_mps2": 105.28,
        "rail_exit_speed_mps": 26.207,
        "landing_time_s": 298.44,
        "landing_vertical_speed_mps": -5.456,
    },
}

_LABELS = {
    "apogee_m": ("apogee (AGL)", "m", "{:.1f}"),
    "apogee_time_s": ("apogee time", "s", "{:.3f}"),
    "max_vertical_speed_mps": ("max vertical speed", "m/s", "{:.2f}"),
    "max_speed_mps": ("max speed", "m/s", "{:.2f}"),
    "max_acceleration_mps2": ("max acceleration", "m/s²", "{:.2f}"),
    "rail_exit_speed_mps": ("rail exit speed", "m/s", "{:.2f}"),
    "landing_time_s": ("landing time", "s", "{:.2f}"),
    "landing_vertical_speed_mps": ("landing vertical speed", "m/s", "{:.2f}"),
}

#: (flight, key, tolerance, divide by "measured" or "simulated") of tests/acceptance.
CRITERIA = (
    ("NDRT 2020", "apogee_m", 0.015, "measured"),
    ("NDRT 2020", "apogee_time_s", 0.02, "simulated"),
    ("NDRT 2020", "max_vertical_speed_mps", 0.06, "measured"),
    ("Bella Lui 2020", "apogee_m", 0.015, "measured"),
    ("Bella Lui 2020", "apogee_time_s", 0.02, "simulated"),
    ("Bella Lui 2020", "max_vertical_speed_mps", 0.06, "measured"),
    ("Bella Lui 2020", "max_acceleration_mps2", 0.05, "measured"),
    ("Bella Lui 2020", "landing_vertical_speed_mps", 0.30, "simulated"),
    ("Calisto", "apogee_m", 0.01, "RocketPy"),
    ("Calisto", "max_speed_mps", 0.01, "RocketPy"),
    ("Calisto", "apogee_time_s", 0.02, "RocketPy"),
    ("Calisto", "rail_exit_speed_mps", 0.03, "RocketPy"),
)


def _fly(rocket_file: str):
    t0 = time.perf_counter()
    result = simulate(build_plant(load_model(ROCKETS / rocket_file)))
    if result.failed():
        raise RuntimeError(f"{rocket_file}: the flight failed ({result.failure_reason()})")
    return result, time.perf_counter() - t0


def _descent_rate(log, t_land: float, window: float) -> float:
    """Slope of the measured altitude over ``window`` seconds before ``t_land``, m/s (negative down)."""
    import numpy as np

    h0 = float(np.interp(t_land - window, log.time_s, log.altitude_agl_m))
    h1 = float(np.interp(t_land, log.time_s, log.altitude_agl_m))
    return (h1 - h0) / window


def run_cases() -> list[dict]:
    """Fly the three cases and collect the values of every row.

    Returns
    -------
    list of dict
        One entry per flight: ``name``, ``file``, ``seconds`` (wall time of
        the flight), ``rows`` (key → (measured or None, gncsim, RocketPy or
        None)) and ``notes``.
    """
    cases = []
    for name, rocket_file, log_file, preset in (
        ("NDRT 2020", "ndrt_2020.yaml", "ndrt_2020_flight_data.csv", "ndrt_2020"),
        ("Bella Lui 2020", "bella_lui_2020.yaml", "bella_lui_flight_data_filtered.csv", "bella_lui_2020"),
    ):
        result, seconds = _fly(rocket_file)
        s = result.summary()
        log = load_measured_log(ROCKETS / "data" / log_file, preset=preset)
        ref = derived_references(log)
        cmp = compare_flight(result, log)
        rp = ROCKETPY[name]
        rows = {
            "apogee_m": (ref["apogee_m"], s["apogee_m"]),
            "apogee_time_s": (ref["apogee_time_s"], s["apogee_time_s"]),
            "max_vertical_speed_mps": (ref["max_vertical_speed_mps"], float(result.flight_log()["vz_up_mps"].max())),
        }
        if cmp.acceleration == "vertical":
            rows["max_acceleration_mps2"] = (ref["max_acceleration_mps2"], cmp["max_acceleration_mps2"].simulated)
        rows["rail_exit_speed_mps"] = (None, s["rail_exit_speed_mps"])
        rows["landing_time_s"] = (cmp["landing_time_s"].measured, s["landing_time_s"])
        # Bella Lui's log stops at touchdown: RocketPy's processing (mean of its last 5 rows) applies;
        # NDRT's altimeter kept logging on the ground, so the landing is found in the log
        landing_vz = ref["impact_vertical_speed_mps"] if preset == "bella_lui_2020" else cmp[
            "landing_vertical_speed_mps"].measured
        rows["landing_vertical_speed_mps"] = (landing_vz, s["landing_vertical_speed_mps"])
        cases.append({
            "name": name, "file": f"rockets/{rocket_file}", "seconds": seconds, "log": f"rockets/data/{log_file}",
            "rows": {k: (m, g, rp.get(k)) for k, (m, g) in rows.items()},
            "static_margin_rail_exit_cal": s["static_margin_rail_exit_cal"],
            "descent_rate_3s_mps": _descent_rate(log, cmp["landing_time_s"].measured, 3.0),
        })
    result, seconds = _fly("calisto.yaml")
    s = result.summary()
    rp = ROCKETPY["Calisto"]
    cases.append({
        "name": "Calisto", "file": "rockets/calisto.yaml", "seconds": seconds, "log": None,
        "rows": {k: (None, s[k], rp[k]) for k in rp},
        "static_margin_rail_exit_cal": s["static_margin_rail_exit_cal"],
    })
    return cases


def _rel(value, reference) -> float | None:
    if value is None or reference is None or reference == 0:
        return None
    return (value - reference) / abs(reference)


def _pct(x: float | None, suffix: str = "") -> str:
    return "—" if x is None else f"{100 * x:+.2f} %{suffix}"


def render(cases: list[dict]) -> str:
    """The Markdown text of ``docs/validation.md``.

    Parameters
    ----------
    cases : list of dict
        From :func:`run_cases`.

    Returns
    -------
    str
        The document.
    """
    by_name = {c["name"]: c for c in cases}
    out = [
        "# Validation against real flights",
        "",
        "<!-- Written by benchmarks/validation.py; rerun it to regenerate this file. -->",
        "",
        "gncsim is checked against two measured flights and one reference simulation:",
        "",
        "* **NDRT 2020** (Notre Dame Rocket Team, Cesaroni L1395, Raven altimeter log) and",
        "  **EPFL Bella Lui 2020** (AeroTech K828FJ, filtered log): real flights, flown with the ERA5",
        "  reanalysis of the launch hour;",
        "* **Calisto** (RocketPy's getting-started rocket, ISA and no wind): no measured data, so",
        "  gncsim is compared with RocketPy 1.13.0.",
        "",
        "These are the acceptance cases of RocketPy (data under the MIT licence, see",
        "`rockets/data/SOURCES.md`). The rocket files enter the rockets exactly as RocketPy models",
        "them, including its legacy motor positions for NDRT and Bella Lui (see the comments in",
        "`rockets/ndrt_2020.yaml` and `rockets/bella_lui_2020.yaml`).",
        "",
        "## Results",
        "",
        "Errors are (value − measured) / |measured|; for Calisto, which has no measurement, the",
        "gncsim error is taken against RocketPy 1.13.0.",
        "",
        "| flight | quantity | measured | gncsim | RocketPy 1.13 | gncsim error | RocketPy error |",
        "|---|---|---|---|---|---|---|",
    ]
    for case in cases:
        for key, (meas, sim, rp) in case["rows"].items():
            label, unit, fmt = _LABELS[key]
            f = lambda v: "—" if v is None else fmt.format(v)  # noqa: E731
            if meas is None and case["log"] is None:
                g_err, r_err = _pct(_rel(sim, rp), " (vs RocketPy)"), "—"
            else:
                g_err, r_err = _pct(_rel(sim, meas)), _pct(_rel(rp, meas))
            out.append(f"| {case['name']} | {label} [{unit}] | {f(meas)} | {f(sim)} | {f(rp)} | {g_err} | {r_err} |")
    out += [
        "",
        "How the measured values are derived (the processing of RocketPy's acceptance tests,",
        "`gncsim.analysis.measured_log` presets `ndrt_2020` and `bella_lui_2020`):",
        "",
        "* apogee and its time: the largest logged altitude AGL (NDRT: feet / 3.28084);",
        "* max vertical speed: NDRT, the difference of successive altitudes smoothed by a",
        "  Savitzky–Golay filter (window 51, order 3); Bella Lui, the logged vertical speed;",
        "* max acceleration (Bella Lui): the difference of the vertical speed, smoothed the same",
        "  way, against gncsim's vertical acceleration. NDRT's accelerometer reads an axial",
        "  specific force at 400 Hz with vibration peaks; it is overlaid by `gncsim compare` but",
        "  not tabulated;",
        "* landing vertical speed: Bella Lui, the mean of the last 5 of the 573 rows kept (the log",
        "  stops at touchdown); NDRT, whose altimeter kept logging on the ground, the mean of the",
        "  5 samples up to the first sample within 1 m of the ground",
        "  (`gncsim.analysis.compare.measured_landing`). The filter smooths that speed across the",
        "  touchdown; the plain slope of the altitude over the 3 s before landing is "
        f"{by_name['NDRT 2020']['descent_rate_3s_mps']:.2f} m/s,",
        "  so both simulations do descend faster under the main parachute than the rocket did;",
        "* landing time: that first sample within 1 m of the ground.",
        "",
        "## Acceptance criteria (`tests/acceptance/test_real_flights.py`)",
        "",
        "Tolerances and error formulas of RocketPy's own acceptance tests. \"divided by\" says",
        "what the absolute difference is divided by.",
        "",
        "| flight | quantity | tolerance | divided by | gncsim | pass |",
        "|---|---|---|---|---|---|",
    ]
    for name, key, tol, denom in CRITERIA:
        meas, sim, rp = by_name[name]["rows"][key]
        ref = rp if denom == "RocketPy" else meas
        base = {"measured": meas, "simulated": sim, "RocketPy": rp}[denom]
        err = abs(sim - ref) / abs(base)
        label = _LABELS[key][0]
        what = "RocketPy 1.13 value" if denom == "RocketPy" else denom
        out.append(f"| {name} | {label} | {100 * tol:.1f} % | {what} | {100 * err:.2f} % | "
                   f"{'yes' if err < tol else '**no**'} |")
    ndrt = by_name["NDRT 2020"]
    out += [
        "",
        "## Notes",
        "",
        "* **NDRT static margin.** As RocketPy models it (propellant CG and nozzle 1.19 m aft of the",
        "  boat tail), NDRT has a static margin of −0.18 calibres at lift-off in RocketPy, whose",
        "  fin normal force uses Barrowman's interference factor 1 + r/(s + r). gncsim's estimator",
        "  uses the slender-body factor (1 + r/(s + r))² (fin lift plus its carry-over onto the",
        "  body), which gives the three fins 38 % more normal force; with DATCOM's boat-tail rule",
        "  (docs/aero.md) the centre of pressure lies about 0.3 m aft: gncsim's margin at rail exit is "
        f"{ndrt['static_margin_rail_exit_cal']:+.2f} calibres",
        "  (RocketPy −0.135). The flight is near vertical in both; gncsim's apogee and apogee time",
        f"  differ from RocketPy's by {_pct(_rel(*ndrt['rows']['apogee_m'][1:]))} and "
        f"{_pct(_rel(*ndrt['rows']['apogee_time_s'][1:]))}.",
        "* **Landing time and speed** depend on the parachute model: by default gncsim, like RocketPy, opens a",
        "  canopy fully after its delay with no inflation transient, so the NDRT main parachute",
        "  gives a short acceleration peak that a real canopy does not (see *Opening loads*).",
        "* The NDRT log's time zero is the altimeter's, not necessarily ignition; no offset is",
        "  applied (`gncsim compare` has `time_offset_s` for that).",
        "",
        *MODEL_NOTES,
        "## Reproducing",
        "",
        "```",
        "python benchmarks/validation.py          # rewrites docs/validation.md",
        "pytest tests/acceptance                  # the acceptance tests (marked slow)",
        "```",
        "",
    ]
    return "\n".join(out)


#: Measured once with the commands they quote; they do not depend on the validation flights above.
MODEL_NOTES = [
    "## Opening loads",
    "",
    "A parachute with `inflation:` opens over a filling time t_f (or a filling distance over the",
    "airspeed at the opening). Its drag area grows as C_D S (t/t_f)^n from the canopy it replaces,",
    "and it carries the air mass m_a = k_a ρ (4/3) π R³ (default R = √(C_D S / (1.4 π)),",
    "k_a = 1), growing as the cube of its diameter. The momentum balance of rocket and air is",
    "(m + m_a) dv/dt = F_D + m g − (v − w) dm_a/dt: the air the canopy takes in is brought to its",
    "speed. The summary gives, per parachute, the peak riser force m |dv/dt − g| from the start of",
    "its opening to the next one (`peak_opening_force_n`) and that force over the rocket's mass",
    "(`peak_opening_deceleration_mps2`). `tests/dynamics/test_canopy.py` checks the peak against",
    "Pflanz's closed form (Knacke, NWC TP 6575, sect. 5) for n = 1, 2, 6 and ballistic parameters",
    "from 0.04 to 2.3 (within 0.2 %), and the captured air against the inelastic-capture speed",
    "m v0 / (m + m_a) (within 1e-5).",
    "",
    "NDRT 2020, main parachute (C_D S = 16.05 m², opening at 167.6 m under the drogue at about",
    "23 m/s; `python benchmarks/opening_loads.py`):",
    "",
    "| main opening | peak riser force | peak deceleration | landing time |",
    "|---|---|---|---|",
    "| instant step (default; before) | 7540 N | 361.7 m/s² (‖a‖ 351.9) | 90.22 s |",
    "| t_f = 0.1 s, no added mass | 3134 N | 150.3 m/s² | 89.99 s |",
    "| t_f = 0.1 s, k_a = 1 | 6010 N | 288.3 m/s² | 90.06 s |",
    "| t_f = 0.3 s, k_a = 1 | 2566 N | 123.1 m/s² | 89.81 s |",
    "| 24.4 m (8 D0), no added mass | 1154 N | 55.3 m/s² | 88.81 s |",
    "| 24.4 m (8 D0), k_a = 1 | 1317 N | 63.2 m/s² | 89.14 s |",
    "",
    "RocketPy 1.13 reports 187 m/s². It steps the drag area too, and divides the drag by m + m_a",
    "with m_a fixed from the open canopy (about 17 kg for its 1.5 m default radius): 7540 N /",
    "(20.9 + 17) kg ≈ 199 m/s² less gravity. It has no intake term (v − w) dm_a/dt, which is why a",
    "step with added mass lowers its peak, while in gncsim added mass only acts through an opening",
    "of finite length, and raises the peak there. A shock cord should be sized on an opening with a",
    "filling time or distance measured or taken from Knacke for the canopy type.",
    "",
    "## Variable mass and jet damping",
    "",
    "What the kernel models while the motor burns (`gncsim/dynamics/motion.py`, `gncsim/dynamics/mass.py`):",
    "",
    "* the propellant flow of eq. (1), ṁ = −T (m_wet − m_dry)/I_total, which RocketPy's solid motor",
    "  also uses (its exhaust velocity is the total impulse over the propellant mass);",
    "* the instantaneous mass m, CG station x_cg(m) of eq. (17) and inertia I(m) of eq. (18) in",
    "  eq. (3), v̇_B = F_B/m − ω × v_B, and eq. (5), I ω̇ = M_B − ω × (I ω). The state is the motion",
    "  of the instantaneous CG, the thrust acts along the body axis through it, and the moments of",
    "  eq. (15) are taken about it, so the terms of a reference point fixed in the structure",
    "  (RocketPy's centre of dry mass: −b m_p (ω² …) and the CG's travel within the body) do not arise.",
    "",
    "What it leaves out, and RocketPy 1.13's `standard` equations of motion include: the jet damping",
    "moment −ṁ ((x_e − x_cg)² + r_e²/4) ω (pitch, yaw) and −ṁ r_e²/2 ω (roll) of the exhaust leaving",
    "the nozzle at x_e, the term −İ ω of d(Iω)/dt (the inertia falls as the propellant burns, so it",
    "works against the jet damping), and the Coriolis force of the exhaust, −2 ṁ ω × (r_e − r_cg),",
    "in eq. (3). `python benchmarks/jet_damping.py` adds the two rotational terms as a body moment",
    "through the flight software's plant input (500 Hz, nozzle radius d/4) and flies each rocket",
    "with and without them:",
    "",
    "| case | terms | apogee [m] | burnout speed [m/s] | rms pitch/yaw rate in burn [°/s] |",
    "|---|---|---|---|---|",
    "| Calisto, no wind | kernel | 3303.14 | 279.612 | 0.533 |",
    "| Calisto, no wind | + jet damping | 3303.19 | 279.612 | 0.524 |",
    "| Calisto, no wind | + jet damping + İω | 3303.17 | 279.612 | 0.529 |",
    "| Calisto, 8 m/s wind | kernel | 3183.68 | 278.518 | 10.450 |",
    "| Calisto, 8 m/s wind | + jet damping | 3186.02 | 278.539 | 10.103 |",
    "| Calisto, 8 m/s wind | + jet damping + İω | 3185.00 | 278.530 | 10.263 |",
    "| NDRT 2020 (ERA5 wind) | kernel | 1309.65 | 170.523 | 3.480 |",
    "| NDRT 2020 (ERA5 wind) | + jet damping | 1309.98 | 170.534 | 3.409 |",
    "| NDRT 2020 (ERA5 wind) | + jet damping + İω | 1309.75 | 170.526 | 3.461 |",
    "| Bella Lui 2020 (ERA5 wind) | kernel | 460.55 | 85.146 | 3.398 |",
    "| Bella Lui 2020 (ERA5 wind) | + jet damping | 460.60 | 85.148 | 3.086 |",
    "| Bella Lui 2020 (ERA5 wind) | + jet damping + İω | 460.56 | 85.146 | 3.366 |",
    "",
    "Jet damping takes 3–9 % off the pitch and yaw rates while the motor burns (on Calisto it is",
    "about half of the aerodynamic damping at rail exit, 26 m/s, and a tenth at 100 m/s) and",
    "changes the apogee by at most 0.07 % (Calisto in an 8 m/s wind; 0.03 % with İω as well) and the",
    "burnout speed by at most 0.008 %: it is not the 0.2 % burnout-speed difference against RocketPy",
    "on a rocket with a large propellant fraction, which an independent point-mass integration puts",
    "on RocketPy's side. The kernel therefore keeps eq. (5) as it is; a team that needs the burning",
    "phase's attitude rates to a few per cent can add the terms as a body moment, as the benchmark does.",
    "",
    "## Gravity and the Earth's rotation",
    "",
    "`environment.gravity: {model: wgs84}` is Somigliana's normal gravity at the site latitude with",
    "the second-order free-air terms of NIMA TR8350.2 eq. (4-3), evaluated at the height above sea",
    "level; a number (or `{model: constant, value}`) keeps gravity constant, the default.",
    "`tests/environment/test_gravity.py` checks γ at the equator and the poles (TR8350.2), the formula",
    "against GRS 80's published γ(45°) = 9.806199203 m/s², the free-air gradient (−3.086·10⁻⁶ /s² at",
    "45°) and Calisto's pad value (9.79133 m/s² at 32.99° N, 1400 m). `environment.earth_rotation:",
    "true` adds −2 Ω×v − Ω×(Ω×r) in the launch-site ENU frame, integrates the attitude relative to the",
    "turning frame and starts the rocket with the Earth's rate; a body dropped 2000 m in vacuum at",
    "40° N lands (1/3) ω g cos φ t³ = 1.51 m east (within 0.1 %) and 1.6 mm south (the second-order",
    "terms, within 1 %). `gncsim validate` warns when the drag-free apogee bound (all of the ideal Δv",
    "straight up) passes 30 km without both options.",
    "",
    "| Calisto (3.3 km) | apogee | landing time | landing east |",
    "|---|---|---|---|",
    "| constant 9.79133 m/s² (default) | 3303.38 m | 298.17 s | −0.31 m |",
    "| `gravity: {model: wgs84}` | 3304.71 m | 298.30 s | −0.31 m |",
    "| and `earth_rotation: true` | 3304.69 m | 298.30 s | −10.08 m |",
    "",
    "At 30 km, g is 0.94 % below its sea-level value.",
    "",
]


def main(argv: list[str] | None = None) -> Path:
    """Rerun the cases and write the document.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (``--out PATH``).

    Returns
    -------
    Path
        The file written.
    """
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "validation.md", help="Markdown file to write.")
    args = parser.parse_args(argv)
    text = render(run_cases())
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text, encoding="utf-8")
    print(f"wrote {args.out}")
    return args.out


if __name__ == "__main__":
    main()
