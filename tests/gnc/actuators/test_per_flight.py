"""Contract C3 for the servos and the PID gains: a batch with one value per flight flies each flight as if alone."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gncsim.gnc.actuators.servo import DISPERSIBLE, ServoBank
from gncsim.gnc.controllers.pid import PIDController

# first order: an ideal servo with and without a rate limit, free exponential decays, rate-limited slews
FIRST_ORDER = {"time_constant": [0.0, 0.0, 0.01, 0.05, 0.02],
               "rate_limit": [math.inf, 2.0, math.inf, 3.0, 0.5],
               "max_deflection": [0.05, 0.2, 0.1, 0.15, 0.3]}
SECOND_ORDER = {"natural_frequency": [40.0, 60.0, 60.0, 90.0], "damping": [0.5, 0.7, 0.7, 1.2],
                "rate_limit": [math.inf, 4.0, 1.0, 8.0], "max_deflection": [0.1, 0.2, 0.05, 0.3]}


def _drive(bank, n, k, seed=3):
    """A random command sequence at irregular instants; everything the bank reports after each interval."""
    rng = np.random.default_rng(seed)
    bank.reset(n, k)
    commands = rng.uniform(-0.4, 0.4, (60, 1, k))
    intervals = rng.uniform(0.0005, 0.02, 60)
    out = []
    for c, h in zip(commands, intervals):
        bank.set_command(np.repeat(c, n, axis=0))
        out.append((bank.advance(h).copy(), bank.rate.copy(), bank.command.copy(), bank.saturated.copy()))
    out.append((bank.peak_deflection, bank.peak_rate, bank.saturation_time, bank.effort))
    return out


@pytest.mark.parametrize("order, fields", [(1, FIRST_ORDER), (2, SECOND_ORDER)])
def test_a_batch_of_per_flight_servos_equals_each_servo_alone_bit_for_bit(order, fields):
    n, k = len(next(iter(fields.values()))), 4
    batch = _drive(ServoBank(order=order, **{key: np.array(v) for key, v in fields.items()}), n, k)
    for i in range(n):
        alone = _drive(ServoBank(order=order, **{key: v[i] for key, v in fields.items()}), 1, k)
        for got, want in zip(batch, alone):
            for a, b in zip(got, want):
                np.testing.assert_array_equal(a[i:i + 1], b)


@pytest.mark.parametrize("order, fields", [(1, FIRST_ORDER), (2, SECOND_ORDER)])
def test_each_flight_keeps_to_its_own_deflection_and_rate_limits(order, fields):
    """A step beyond every limit, held for 2 s: each servo ends on its own limit (never beyond), never faster than its own rate."""
    n = len(fields["max_deflection"])
    bank = ServoBank(order=order, **{key: np.array(v) for key, v in fields.items()})
    bank.reset(n, 2)
    bank.set_command(np.full((n, 2), 0.5))
    for _ in range(200):
        bank.advance(0.01)
    limit, rate = np.array(fields["max_deflection"]), np.array(fields["rate_limit"])
    assert np.all(bank.peak_deflection <= limit)
    np.testing.assert_allclose(bank.output, np.repeat(limit[:, None], 2, axis=1), rtol=1e-12)
    assert np.all(bank.peak_rate <= rate * (1.0 + 1e-12))
    limited = np.isfinite(rate) & (limit / rate > 0.05)   # slews for several samples: reaches its rate limit
    np.testing.assert_allclose(bank.peak_rate[limited], rate[limited], rtol=1e-12)


@pytest.mark.parametrize("key", DISPERSIBLE)
def test_per_flight_servo_fields_of_the_wrong_length_are_refused(key):
    bank = ServoBank(order=2, **{key: np.array([0.5, 0.6, 0.7])})
    with pytest.raises(ValueError, match=f"servo {key} has 3 values for a batch of 2 flights"):
        bank.reset(2, 1)
    with pytest.raises(ValueError, match=f"servo {key} must be zero or positive"):
        ServoBank(**{key: np.array([0.5, -0.1])})
    with pytest.raises(ValueError, match=f"servo {key} must be a number or one per flight"):
        ServoBank(**{key: np.ones((2, 2))})


def _pid(kp, ki, kd, n, seed=5):
    """The commands of a rate and an angle loop over random signals, the window always open."""
    ctrl = PIDController("c", 100.0, loops=[{"axis": "roll", "signal": "roll_rate", "kp": kp, "ki": ki, "kd": kd,
                                             "output_limit": 0.2, "derivative_filter": 0.02},
                                            {"axis": "pitch", "signal": "pitch_angle", "kp": kp, "ki": ki, "kd": kd,
                                             "output_limit": 0.1}])
    ctrl.reset_law(n)
    rng = np.random.default_rng(seed)
    active = np.ones(n, dtype=bool)
    out = []
    for _ in range(80):
        signals = {name: np.repeat(rng.normal(0.0, 1.0, 1), n) for name in ("roll_rate", "pitch_angle", "pitch_rate")}
        out.append(ctrl.law(0.0, signals, active))
    return np.array(out), ctrl.integral.copy()


def test_a_batch_of_per_flight_pid_gains_equals_each_flight_alone_bit_for_bit():
    kp, ki, kd = np.array([0.03, 0.1, 0.5]), np.array([0.3, 0.0, 2.0]), np.array([0.0, 0.01, 0.05])
    commands, integral = _pid(kp, ki, kd, 3)
    for i in range(3):
        alone, alone_integral = _pid(float(kp[i]), float(ki[i]), float(kd[i]), 1)
        np.testing.assert_array_equal(commands[:, i:i + 1], alone)
        np.testing.assert_array_equal(integral[i:i + 1], alone_integral)
    assert len({commands[:, i].tobytes() for i in range(3)}) == 3  # the gains did reach the flights


@pytest.mark.parametrize("key", ["kp", "ki", "kd"])
def test_per_flight_pid_gains_of_the_wrong_length_are_refused(key):
    ctrl = PIDController("c", 100.0, loops=[{"axis": "roll", "signal": "roll_rate", key: np.array([0.1, 0.2])}])
    with pytest.raises(ValueError, match=f"PID {key} of the roll loop has 2 values for a batch of 3 flights"):
        ctrl.reset_law(3)
    with pytest.raises(ValueError, match=f"{key} must be finite"):
        PIDController("c", 100.0, loops=[{"axis": "roll", "signal": "roll_rate", key: np.array([0.1, math.nan])}])
