"""The compiled signal pass against the definitions of gncsim/gnc/controllers/signals.py, written out in numpy."""

from __future__ import annotations

import numpy as np
import pytest

from gncsim.gnc.controllers.signals import SIGNALS, SignalMeter, dcm_bi_batch, signal_table


def _dcm(q):
    """C_BI of eq. (6), term by term, of unit-normalised quaternions (N, 4)."""
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    q0, q1, q2, q3 = q.T
    return np.stack([np.stack([q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3, 2 * (q1 * q2 + q0 * q3), 2 * (q1 * q3 - q0 * q2)], -1),
                     np.stack([2 * (q1 * q2 - q0 * q3), q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3, 2 * (q2 * q3 + q0 * q1)], -1),
                     np.stack([2 * (q1 * q3 + q0 * q2), 2 * (q2 * q3 - q0 * q1), q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3], -1)],
                    axis=1)


def _estimates(n, seed):
    rng = np.random.default_rng(seed)
    state = np.zeros((n, 14))
    state[:, 3:6] = rng.normal(0.0, 50.0, (n, 3))
    state[:, 6:10] = rng.normal(size=(n, 4)) * rng.uniform(0.5, 2.0, (n, 1))    # not unit: normalised on use
    state[:, 10:13] = rng.normal(0.0, 1.0, (n, 3))
    return state, rng.normal(size=(n, 4))


@pytest.mark.parametrize("n", [1, 7, 200])
def test_signals_and_vertical_velocity_follow_their_definitions(n):
    state, reference = _estimates(n, seed=n)
    meter = SignalMeter(reference)
    values = meter.update(state)
    c = _dcm(state[:, 6:10])
    np.testing.assert_array_equal(dcm_bi_batch(state[:, 6:10]), c)
    rel = c @ np.transpose(_dcm(reference), (0, 2, 1))                 # C_BI(q) C_BI(q_ref)ᵀ
    up = c[:, :, 2]                                                    # C_BI (0, 0, 1)
    expected = {"roll_rate": state[:, 10], "pitch_rate": state[:, 11], "yaw_rate": state[:, 12],
                "roll_angle": np.arctan2(rel[:, 1, 2], rel[:, 1, 1]),
                "pitch_angle": np.arctan2(up[:, 2], up[:, 0]), "yaw_angle": np.arctan2(-up[:, 1], up[:, 0])}
    for j, name in enumerate(SIGNALS):
        np.testing.assert_array_equal(values[:, j], expected[name], err_msg=name)
        np.testing.assert_array_equal(meter.as_dict()[name], expected[name], err_msg=name)
    v_enu = np.einsum("nji,nj->ni", c, state[:, 3:6])                  # C_BIᵀ v_B
    np.testing.assert_allclose(meter.vertical_velocity, v_enu[:, 2], rtol=1e-14, atol=1e-12)


def test_each_flight_of_a_batch_measures_as_if_alone():
    state, reference = _estimates(50, seed=3)
    batch = SignalMeter(reference).update(state)
    for i in range(50):
        np.testing.assert_array_equal(SignalMeter(reference[i:i + 1]).update(state[i:i + 1])[0], batch[i])


def test_only_the_signals_asked_for_are_computed_and_the_rest_are_zero():
    state, reference = _estimates(5, seed=9)
    full = SignalMeter(reference).update(state)
    rates = SignalMeter(reference, ("roll_rate",)).update(state)
    np.testing.assert_array_equal(rates[:, :3], full[:, :3])
    assert not rates[:, 3:].any()
    tilt = SignalMeter(reference, ("yaw_angle",)).update(state)
    np.testing.assert_array_equal(tilt[:, 4:], full[:, 4:])
    assert not tilt[:, 3].any()


def test_a_plain_mapping_of_signals_gives_its_table():
    signals = {"roll_rate": np.array([1.0, 2.0]), "yaw_angle": np.array([-0.5, 0.25])}
    table = signal_table(signals, 2)
    assert table.shape == (2, len(SIGNALS))
    np.testing.assert_array_equal(table[:, SIGNALS.index("roll_rate")], [1.0, 2.0])
    np.testing.assert_array_equal(table[:, SIGNALS.index("yaw_angle")], [-0.5, 0.25])
    assert not np.delete(table, [SIGNALS.index("roll_rate"), SIGNALS.index("yaw_angle")], axis=1).any()
