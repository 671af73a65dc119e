"""Servo dynamics against the analytic first- and second-order step responses; limits that hold exactly."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gncsim.gnc.actuators.servo import ServoBank

STEP = 0.05  # rad


def _fly(bank, command, times):
    bank.reset(1, 1)
    bank.set_command(np.full((1, 1), command))
    out, last = [], 0.0
    for t in times:
        out.append(bank.advance(t - last)[0, 0])
        last = t
    return np.array(out)


@pytest.mark.parametrize("tau", [0.005, 0.02, 0.1])
@pytest.mark.parametrize("rate_hz", [50.0, 333.0, 1000.0])
def test_first_order_step_equals_the_exponential_at_any_sample_rate(tau, rate_hz):
    times = np.arange(1, 200) / rate_hz
    got = _fly(ServoBank(order=1, time_constant=tau), STEP, times)
    np.testing.assert_allclose(got, STEP * (1.0 - np.exp(-times / tau)), atol=1e-9 * STEP)


def test_first_order_with_a_rate_limit_slews_then_decays_as_the_closed_form():
    tau, rate, step = 0.05, 0.2, 0.1          # the linear region is |e| <= R tau = 0.01 rad
    t1 = (step - rate * tau) / rate           # end of the slew, 0.45 s
    times = np.sort(np.concatenate([np.random.default_rng(3).uniform(0.0, 1.2, 300), [t1]]))
    got = _fly(ServoBank(order=1, time_constant=tau, rate_limit=rate, max_deflection=1.0), step, times)
    want = np.where(times <= t1, rate * times, step - rate * tau * np.exp(-(times - t1) / tau))
    np.testing.assert_allclose(got, want, atol=1e-12)


@pytest.mark.parametrize("zeta", [0.3, 0.7, 0.95])
@pytest.mark.parametrize("rate_hz", [50.0, 400.0])
def test_second_order_step_equals_the_underdamped_response(zeta, rate_hz):
    wn = 40.0
    times = np.arange(1, 100) / rate_hz
    got = _fly(ServoBank(order=2, natural_frequency=wn, damping=zeta), STEP, times)
    wd = wn * math.sqrt(1.0 - zeta * zeta)
    want = STEP * (1.0 - np.exp(-zeta * wn * times) * (np.cos(wd * times) + zeta / math.sqrt(1 - zeta ** 2)
                                                         * np.sin(wd * times)))
    np.testing.assert_allclose(got, want, atol=1e-6 * STEP)


def test_critically_damped_second_order_step():
    wn = 25.0
    times = np.linspace(0.001, 0.5, 137)
    got = _fly(ServoBank(order=2, natural_frequency=wn, damping=1.0), STEP, times)
    np.testing.assert_allclose(got, STEP * (1.0 - (1.0 + wn * times) * np.exp(-wn * times)), atol=1e-6 * STEP)


@pytest.mark.parametrize("order", [1, 2])
def test_rate_and_deflection_limits_hold_exactly_under_random_commands(order):
    lim, rate, h = math.radians(8.0), math.radians(120.0), 0.004
    bank = ServoBank(order=order, time_constant=0.01, natural_frequency=80.0, damping=0.3, rate_limit=rate,
                     max_deflection=lim)
    rng = np.random.default_rng(7)
    bank.reset(50, 4)
    prev = bank.advance(0.0).copy()
    peak_rate = peak = 0.0
    for _ in range(400):
        bank.set_command(rng.uniform(-3 * lim, 3 * lim, (50, 4)))
        x = bank.advance(h).copy()
        assert np.all(np.abs(x) <= lim)
        step_rate = np.abs(x - prev) / h
        assert np.all(step_rate <= rate * (1 + 1e-12))
        peak_rate = max(peak_rate, step_rate.max())
        peak = max(peak, np.abs(x).max())
        prev = x
    assert peak > 0.97 * lim and peak_rate > 0.99 * rate   # the limits were reached


def test_a_command_beyond_the_limit_settles_on_the_limit():
    got = _fly(ServoBank(order=1, time_constant=0.01, max_deflection=0.1), 0.5, [1.0])
    assert got[0] == pytest.approx(0.1, abs=1e-12)


def test_resolution_quantises_the_command():
    got = _fly(ServoBank(order=1, time_constant=0.01, resolution=0.01), 0.034, [2.0])
    assert got[0] == pytest.approx(0.03, abs=1e-12)


def test_deadband_ignores_small_errors_and_follows_large_ones():
    bank = ServoBank(order=1, time_constant=0.01, deadband=0.02)
    bank.reset(1, 2)
    bank.set_command(np.array([[0.015, 0.05]]))
    x = bank.advance(1.0)
    assert x[0, 0] == 0.0 and x[0, 1] == pytest.approx(0.05, abs=1e-12)


def test_backlash_leaves_the_output_half_the_play_behind_after_a_reversal():
    play = 0.01
    bank = ServoBank(order=1, time_constant=0.01, backlash=play)
    bank.reset(1, 1)
    bank.set_command(np.array([[0.05]]))
    assert bank.advance(1.0)[0, 0] == pytest.approx(0.05 - play / 2, abs=1e-12)
    bank.set_command(np.array([[0.046]]))           # reversal smaller than the play: the output does not move
    assert bank.advance(1.0)[0, 0] == pytest.approx(0.05 - play / 2, abs=1e-12)
    bank.set_command(np.array([[0.0]]))
    assert bank.advance(1.0)[0, 0] == pytest.approx(play / 2, abs=1e-12)


@pytest.mark.parametrize("key,value", [("time_constant", -0.01), ("rate_limit", -1.0), ("max_deflection", 0.0),
                                       ("max_deflection", -0.1), ("deadband", -0.001), ("backlash", float("nan")),
                                       ("natural_frequency", 0.0), ("damping", -0.5), ("resolution", -1.0)])
def test_negative_or_missing_servo_parameters_are_refused(key, value):
    with pytest.raises(ValueError, match=key):
        ServoBank(**{key: value})


def test_metrics_count_the_held_output_the_saturation_time_and_the_peaks():
    bank = ServoBank(order=1, time_constant=1e-4, max_deflection=0.1)
    bank.reset(1, 2)
    bank.set_command(np.array([[0.5, 0.0]]))          # channel 0 beyond its limit for the whole second
    for _ in range(100):
        bank.advance(0.01)
    m = bank.metrics(0)
    assert m["saturation_time_s"] == pytest.approx(1.0, abs=1e-12)
    assert m["peak_deflection_deg"] == pytest.approx(math.degrees(0.1), rel=1e-12)
    # the plant holds each sample's output until the next: 99 intervals at 0.1 rad after the first at 0
    assert m["effort_deg_s"] == pytest.approx(math.degrees(0.01 * 0.1 * 99), rel=1e-9)
    slew = ServoBank(order=1, time_constant=0.01, rate_limit=5.0, max_deflection=0.2)
    slew.reset(1, 1)
    slew.set_command(np.array([[0.2]]))
    slew.advance(0.005)
    assert slew.metrics(0)["peak_rate_dps"] == pytest.approx(math.degrees(5.0), rel=1e-12)
