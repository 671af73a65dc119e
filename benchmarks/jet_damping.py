"""How much the variable-mass terms the kernel leaves out would change a flight: jet damping, and İω.

The kernel integrates eq. (3) and eq. (5) with the instantaneous mass and inertia of eq. (1),
eq. (17) and eq. (18), and no other variable-mass term (docs/validation.md, *Variable mass*). This
script adds the two classical rotational terms it leaves out as a body moment through the flight
software's plant input (:class:`gncsim.gnc.messages.BodyForceMoment`, sampled at 500 Hz), and flies
each case with and without them:

* jet damping, −ṁ (x_e − x_cg)² ω about the pitch and yaw axes and −ṁ r_e²/2 ω about the roll
  axis, with ṁ the propellant flow of eq. (1), x_e the nozzle exit station and r_e its radius
  (taken as a quarter of the body diameter);
* the inertia-rate term −İ ω of d(Iω)/dt, with İ = (I_wet − I_dry)/(m_wet − m_dry) dm/dt of eq. (18):
  the inertia falls as the propellant leaves, so this term works against the jet damping.

Run: ``python benchmarks/jet_damping.py``.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CASES = (("Calisto, no wind", "calisto.yaml", None), ("Calisto, 8 m/s wind", "calisto.yaml", 8.0),
         ("NDRT 2020 (ERA5 wind)", "ndrt_2020.yaml", None), ("Bella Lui 2020 (ERA5 wind)", "bella_lui_2020.yaml", None))


def variable_mass_block(model, with_inertia_rate: bool = True):
    """A flight-software block that applies jet damping (and −İω) as a body moment."""
    from gncsim.flight.truth import PlantTruth
    from gncsim.gnc.blocks import Block
    from gncsim.gnc.messages import BodyForceMoment

    r = model.rocket
    mm = r.mass
    flow_per_thrust = (mm.wet_mass - mm.dry_mass) / r.motor.total_impulse  # eq. (1): ṁ = −T Δm/I
    d_inertia = (np.diag(mm.inertia(mm.wet_mass)) - np.diag(mm.inertia(mm.dry_mass))) / (mm.wet_mass - mm.dry_mass)
    r_exit = 0.25 * r.geometry.diameter

    class VariableMassTerms(Block):
        kind = "actuator"
        inputs = {"truth": PlantTruth}
        outputs = {"fm": BodyForceMoment}

        def step(self, t, inputs):
            truth = inputs["truth"]
            thrust = truth.thrust if truth.thrust is not None else np.zeros(len(truth.mass))
            mdot = np.where(np.isfinite(thrust), thrust, 0.0) * flow_per_thrust  # kg/s leaving
            arm = r.nozzle_station - truth.xcg
            w = np.nan_to_num(truth.omega_body)
            c = np.stack([mdot * 0.5 * r_exit**2, mdot * arm**2, mdot * arm**2], axis=1)
            if with_inertia_rate:  # −İω: the inertia falls as propellant leaves (İ < 0), so this term undamps
                c = c - mdot[:, None] * d_inertia[None, :]
            out = np.zeros((len(mdot), 6))
            out[:, 3:] = -np.nan_to_num(c) * w
            return {"fm": BodyForceMoment(t, out)}

    return VariableMassTerms("variable_mass_terms", 500.0)


def fly(model, software=None) -> dict:
    from gncsim.build import build_plant
    from gncsim.flight.simulation import simulate

    res = simulate(build_plant(model), software)
    s = res.summary()
    log = res.flight_log()
    t, alpha = log["time_s"], log["alpha_deg"]
    after = (t > s["rail_exit_time_s"] + 0.05) & (t < s["apogee_time_s"] - 1.0) & np.isfinite(alpha)
    burn = t <= s["burnout_time_s"]
    return {"apogee_m": s["apogee_m"], "burnout_speed_mps": float(np.interp(s["burnout_time_s"], t, log["speed_mps"])),
            "max_alpha_deg": float(np.max(alpha[after])) if np.any(after) else float("nan"),
            "rms_rate_burn_dps": float(np.degrees(np.sqrt(np.mean(log["q_radps"][burn & after] ** 2
                                                                  + log["r_radps"][burn & after] ** 2))))
            if np.any(burn & after) else float("nan"),
            "landing_east_m": s["landing_east_m"], "landing_north_m": s["landing_north_m"]}


def main() -> None:
    from gncsim.build import load_model
    from gncsim.gnc.software import FlightSoftware

    print("| case | terms | apogee [m] | burnout speed [m/s] | max α after rail exit [°] | rms pitch/yaw rate in burn [°/s] | landing (E, N) [m] |")
    print("|---|---|---|---|---|---|---|")
    for label, file, wind in CASES:
        model = load_model(ROOT / "rockets" / file)
        if wind is not None:
            env = model.environment
            model = dataclasses.replace(model, environment=dataclasses.replace(
                env, wind=dataclasses.replace(env.wind, speed=wind)))
        rows = [("kernel (none)", fly(model)),
                ("+ jet damping", fly(model, FlightSoftware([variable_mass_block(model, False)], record=False))),
                ("+ jet damping + İω", fly(model, FlightSoftware([variable_mass_block(model, True)], record=False)))]
        for name, r in rows:
            print(f"| {label} | {name} | {r['apogee_m']:.2f} | {r['burnout_speed_mps']:.3f} | {r['max_alpha_deg']:.3f} | "
                  f"{r['rms_rate_burn_dps']:.3f} | ({r['landing_east_m']:.1f}, {r['landing_north_m']:.1f}) |")


if __name__ == "__main__":
    main()
