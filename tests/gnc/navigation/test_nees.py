"""EKF consistency: the normalised estimation error squared of 50 seeded Calisto flights, flown as one batch."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from gncsim.build import build_flight_software, build_model, build_plant
from gncsim.config.loader import parse_rocket_text
from gncsim.flight.simulation import simulate
from gncsim.flight.truth import PlantTruth
from gncsim.gnc.blocks import Block
from gncsim.gnc.messages import NavEstimate
from gncsim.gnc.navigation.attitude import attitude_error
from gncsim.gnc.sensors.base import dcm_bi_batch
from gncsim.gnc.software import FlightSoftware

ROCKET = Path(__file__).resolve().parents[3] / "rockets" / "calisto_sensors.yaml"
N_FLIGHTS = 50
DOF = 9  # position, velocity, attitude
EXTRA = {"accel_noise_mps_per_rt_h": 0.1, "initial_velocity_sigma_mps": 0.001}


class NeesProbe(Block):
    """Computes the NEES of (δp, δv, δθ) of every flight at every estimate, against the truth (a test probe)."""

    kind = "controller"
    inputs = {"estimate": NavEstimate, "truth": PlantTruth}
    outputs: dict = {}

    def reset(self, n):
        self.t, self.nees, self.ascending = [], [], []

    def step(self, t, inputs):
        est, truth = inputs["estimate"], inputs["truth"]
        c_ib = np.transpose(dcm_bi_batch(est.state[:, 6:10]), (0, 2, 1))
        e = np.concatenate([truth.position_enu - est.state[:, 0:3],
                            truth.velocity_enu - np.einsum("nij,nj->ni", c_ib, est.state[:, 3:6]),
                            attitude_error(truth.quaternion, est.state[:, 6:10])], axis=1)
        p = est.covariance[:, :DOF, :DOF]
        self.t.append(t)
        self.nees.append(np.einsum("ni,ni->n", e, np.linalg.solve(p, e[:, :, None])[:, :, 0]))
        self.ascending.append(truth.velocity_enu[:, 2] > 0.0)
        return {}


def _consistent_calisto():
    """Calisto with its sensors, the truth drawn from the filter's own assumptions (bias priors, no disturbance).

    The fins are not canted: Calisto's 0.5° cant spins it to 22 rad/s, and a 100 Hz point-sampled IMU
    (0.22 rad of roll between samples) then makes integration errors this filter does not model (the NEES in
    coast is about twice its bound; docs/navigation.md).

    The accelerometer bias and the magnetic disturbance are zero, as the filter's priors state them
    (a constant bias shared by every flight is not a random draw), and the pad is at rest (velocity prior
    1 mm/s); scale factors stay (the filter applies the calibration), as do the gyro bias (estimated on the
    pad), dropped fixes, latency and the barometer's lag. The accelerometer's process noise is tuned to
    0.1 m/s/√h (the IMU's VRW is 0.039) to cover what the filter leaves out (the lever arm from the nominal
    CG, the gyro-differenced ω̇, the barometer's lag in a changing climb).
    """
    import yaml

    data = yaml.safe_load(ROCKET.read_text())
    data["sensors"]["imu"]["accelerometer"]["bias_mps2"] = [0.0, 0.0, 0.0]
    data["fins"][0]["cant_deg"] = 0.0
    data["navigation"] = {"type": "ekf", "initial_accel_bias_sigma_mps2": 1e-4, "magnetic_disturbance_sigma_nT": 0.0, **EXTRA}
    text = yaml.safe_dump(data).replace("data/", str(ROCKET.parent / "data") + "/")
    return parse_rocket_text(text, ROCKET.parent / "nees.yaml")


def test_nees_lies_in_the_95_percent_bounds_for_most_of_the_ascent():
    """The mean NEES of 50 flights inside its 95 % χ² bounds for ≥ 90 % of the ascent (measured: 98 %).

    The filter's launch point is drawn from its own 1 m position prior about the truth's (East and North):
    with the truth exactly at the filter's start the prior is wider than the error and the NEES is low for
    the first ten seconds (86 % inside). Outside now: part of the first second on the rail (the 1 m vertical
    prior is wider than the barometer's exact pad zero).
    """
    loaded = _consistent_calisto()
    model = build_model(loaded)
    seeds = list(range(N_FLIGHTS))
    sw = build_flight_software(loaded, model, seeds=seeds)
    ekf = next(b for b in sw.blocks if b.name == "navigation")
    # the launch point as the flight computer knows it: the truth's pad plus a horizontal error drawn from the
    # filter's position prior (the height is the barometer's zero, exact by construction)
    rng = np.random.default_rng(1)
    ekf.initial_position = np.asarray(ekf.initial_position, dtype=float) + rng.normal(
        0.0, ekf.sigma_p0, (N_FLIGHTS, 3)) * np.array([1.0, 1.0, 0.0])
    probe = NeesProbe("nees", 100.0)
    sw = FlightSoftware(sw.blocks + [probe], record=False)
    plant = build_plant(model, N_FLIGHTS)
    simulate(plant, sw, t_end=30.0)
    nees = np.array(probe.nees)                      # (samples, flights)
    up = np.all(np.array(probe.ascending), axis=1)
    up[0] = True                                      # at rest on the pad
    mean = nees[up].mean(axis=1)
    lo, hi = stats.chi2.ppf([0.025, 0.975], DOF * N_FLIGHTS) / N_FLIGHTS
    inside = (mean > lo) & (mean < hi)
    assert np.sum(up) > 2000                          # the ascent, 100 Hz for > 20 s
    assert inside.mean() >= 0.90, (inside.mean(), np.percentile(mean, [5, 50, 95]))
