"""The flight-software loop: blocks wired by message type, run at their own rates, really acting on the plant."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from gncsim.build import build_plant
from gncsim.flight.simulation import simulate
from gncsim.flight.truth import PlantTruth
from gncsim.gnc.blocks import Block, FixedDeflection, IdealFinActuator, TruthNavigation
from gncsim.gnc.messages import BodyForceMoment, ControlCommand, FinDeflections, ImuSample, NavEstimate
from gncsim.gnc.software import FlightSoftware, WiringError


class RateGyro(Block):
    """A perfect gyro: the body rates of every flight."""

    kind = "sensor"
    inputs = {"truth": PlantTruth}
    outputs = {"imu": ImuSample}

    def step(self, t, inputs):
        s = inputs["truth"].state
        return {"imu": ImuSample(t, s[:, 10:13].copy(), np.zeros((s.shape[0], 3)))}


class RollDamper(Block):
    """A proportional roll-rate controller on the estimate: δ = −k p on every fin."""

    kind = "controller"
    inputs = {"estimate": NavEstimate}
    outputs = {"command": ControlCommand}

    def __init__(self, name, rate_hz, *, gain, n_fins, sources=None):
        super().__init__(name, rate_hz, sources)
        self.gain, self.n_fins = gain, n_fins

    def step(self, t, inputs):
        p = inputs["estimate"].state[:, 10]
        return {"command": ControlCommand(t, np.tile(-self.gain * p[:, None], (1, self.n_fins)))}


class GyroRollDamper(RollDamper):
    """The same damper fed straight from a gyro (no navigation)."""

    inputs = {"imu": ImuSample}

    def step(self, t, inputs):
        p = inputs["imu"].angular_rate[:, 0]
        return {"command": ControlCommand(t, np.tile(-self.gain * p[:, None], (1, self.n_fins)))}


@pytest.fixture(scope="module")
def no_cant(calisto_model):
    g = calisto_model.rocket.geometry
    fins = tuple(replace(f, cant=0.0) for f in g.fin_sets)
    rocket = replace(calisto_model.rocket, geometry=replace(g, fin_sets=fins))
    return replace(calisto_model, rocket=rocket)


def _roll_rate_at(result, t):
    log = result.flight_log()
    return float(np.interp(t, log["time_s"], log["p_radps"]))


# ---------------------------------------------------------------- wiring
def test_wiring_connects_by_message_type_and_orders_by_dependency():
    sw = FlightSoftware([IdealFinActuator(n_fins=4), RollDamper("damper", 50.0, gain=0.1, n_fins=4),
                         TruthNavigation(rate_hz=100.0), RateGyro("gyro", 200.0)])
    assert [b.name for b in sw.order] == ["gyro", "navigation", "damper", "actuator"]
    wires = {(c.producer, c.output, c.consumer, c.input) for c in sw.connections}
    assert wires == {("plant", "truth", "gyro", "truth"), ("plant", "truth", "navigation", "truth"),
                     ("navigation", "estimate", "damper", "estimate"), ("damper", "command", "actuator", "command")}
    text = sw.wiring()
    assert "gyro (sensor) @ 200 Hz: truth <- plant.truth; -> imu: ImuSample" in text
    assert "damper (controller) @ 50 Hz: estimate <- navigation.estimate; -> command: ControlCommand -> actuator" in text
    assert text.splitlines()[-1].endswith("-> deflections: FinDeflections -> plant")


def test_a_controller_that_needs_an_estimate_without_navigation_is_refused():
    with pytest.raises(WiringError, match=r"controller 'damper' needs a NavEstimate on its input 'estimate'.*navigation"):
        FlightSoftware([RollDamper("damper", 50.0, gain=0.1, n_fins=4), IdealFinActuator(n_fins=4)])


def test_ambiguous_inputs_need_a_named_source():
    gyros = [RateGyro("imu_a", 100.0), RateGyro("imu_b", 100.0)]
    with pytest.raises(WiringError, match=r"several blocks produce the ImuSample .*\(imu_a, imu_b\)"):
        FlightSoftware(gyros + [GyroRollDamper("damper", 50.0, gain=0.1, n_fins=4)])
    sw = FlightSoftware(gyros + [GyroRollDamper("damper", 50.0, gain=0.1, n_fins=4, sources={"imu": "imu_b"})])
    assert any(c.producer == "imu_b" and c.consumer == "damper" for c in sw.connections)
    with pytest.raises(WiringError, match="names 'nope' as its source"):
        FlightSoftware(gyros + [GyroRollDamper("damper", 50.0, gain=0.1, n_fins=4, sources={"imu": "nope"})])


def test_duplicate_names_cycles_and_bad_rates_are_refused():
    with pytest.raises(WiringError, match="two flight-software blocks are named 'gyro'"):
        FlightSoftware([RateGyro("gyro", 100.0), RateGyro("gyro", 50.0)])

    class Echo(Block):
        kind = "controller"
        inputs = {"command": ControlCommand}
        outputs = {"command": ControlCommand}

    class Loop(Echo):
        pass

    with pytest.raises(WiringError, match="cycle"):
        FlightSoftware([Echo("a", 10.0), Loop("b", 10.0)])
    for rate in (0.0, -5.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="finite and positive"):
            RateGyro("gyro", rate)


# ---------------------------------------------------------------- running
def test_blocks_sample_at_their_own_rates(no_cant):
    sw = FlightSoftware([RateGyro("gyro", 100.0), TruthNavigation(rate_hz=40.0)])
    simulate(build_plant(no_cant), sw, t_end=2.0)
    t_gyro = np.array([t for t, _ in sw.records["gyro"]])
    t_nav = np.array([t for t, _ in sw.records["navigation"]])
    np.testing.assert_allclose(np.diff(t_gyro), 0.01, atol=1e-12)
    np.testing.assert_allclose(np.diff(t_nav), 0.025, atol=1e-12)
    assert t_gyro[0] == 0.0 and t_gyro[-1] == pytest.approx(1.99)
    # the gyro's message is the plant's true body rate at its own instant
    t, out = sw.records["gyro"][-1]
    assert out["imu"].t == t and out["imu"].angular_rate.shape == (1, 3)


def test_a_passive_loop_flies_in_one_compiled_call_and_matches_the_sensing_one(no_cant):
    base = simulate(build_plant(no_cant), t_end=5.0)
    sensed = simulate(build_plant(no_cant), FlightSoftware([RateGyro("gyro", 100.0)]), t_end=5.0)
    # sensors only: the plant sees no input and flies the same trajectory, up to the integration error of
    # RK4 steps cut at the sample instants (dt = 0.01 s)
    np.testing.assert_allclose(sensed.states[:, 0:3], base.states[:, 0:3], atol=0.05)
    np.testing.assert_allclose(sensed.states[:, 3:6], base.states[:, 3:6], atol=0.01)


def test_fixed_deflection_spins_the_rocket_positive(no_cant):
    n = build_plant(no_cant).n_fins
    base = simulate(build_plant(no_cant), t_end=6.0)
    sw = FlightSoftware([FixedDeflection(deflections=np.full(n, np.radians(1.0))), IdealFinActuator(n_fins=n)])
    spun = simulate(build_plant(no_cant), sw, t_end=6.0)
    assert abs(_roll_rate_at(base, 5.0)) < 1e-6  # no cant, no deflection: no roll
    assert _roll_rate_at(spun, 5.0) > 1.0  # +δ gives +p (documented sign convention)


def test_roll_damper_closes_the_loop(calisto_model):
    """The canted Calisto spins up; a roll-rate damper on the fins holds the rate far lower."""
    n = build_plant(calisto_model).n_fins
    open_loop = simulate(build_plant(calisto_model), t_end=6.0)
    sw = FlightSoftware([RateGyro("gyro", 100.0), TruthNavigation(rate_hz=100.0),
                         RollDamper("damper", 50.0, gain=0.05, n_fins=n),
                         IdealFinActuator(n_fins=n, max_deflection=np.radians(5.0))])
    closed = simulate(build_plant(calisto_model), sw, t_end=6.0)
    p_open, p_closed = _roll_rate_at(open_loop, 5.0), _roll_rate_at(closed, 5.0)
    assert p_open > 1.0
    assert abs(p_closed) < 0.3 * p_open
    # commands were held between samples and recorded at the controller's rate
    t_cmd = np.array([t for t, _ in sw.records["damper"]])
    np.testing.assert_allclose(np.diff(t_cmd), 0.02, atol=1e-12)


def test_the_plant_sums_the_inputs_of_several_actuators():
    class Const(Block):
        kind = "actuator"
        outputs = {"fins": FinDeflections, "fm": BodyForceMoment}

        def __init__(self, name, rate_hz, *, delta, fm):
            super().__init__(name, rate_hz)
            self.delta, self.fm = np.asarray(delta, float), np.asarray(fm, float)

        def step(self, t, inputs):
            return {"fins": FinDeflections(t, np.tile(self.delta, (2, 1))),
                    "fm": BodyForceMoment(t, np.tile(self.fm, (2, 1)))}

    sw = FlightSoftware([Const("a", 10.0, delta=[0.1, 0.0], fm=[1, 0, 0, 0, 0, 2]),
                         Const("b", 20.0, delta=[0.0, 0.2], fm=[0, 3, 0, 0, 0, 0])])
    state = sw.start(2)
    assert sw.step(state, 0.0, truth=None)
    delta, fm = sw.plant_inputs(state, 2, 2)
    np.testing.assert_array_equal(delta, [[0.1, 0.2], [0.1, 0.2]])
    np.testing.assert_array_equal(fm, [[1, 3, 0, 0, 0, 2]] * 2)
    with pytest.raises(RuntimeError, match=r"fin deflections of shape \(2, 2\).*3 fin panel"):
        sw.plant_inputs(state, 2, 3)


def test_a_block_returning_the_wrong_message_is_named():
    class Liar(Block):
        kind = "controller"
        outputs = {"command": ControlCommand}

        def step(self, t, inputs):
            return {"command": FinDeflections(t, np.zeros((1, 4)))}

    sw = FlightSoftware([Liar("liar", 10.0)])
    with pytest.raises(RuntimeError, match="controller 'liar' returned FinDeflections on 'command'"):
        sw.step(sw.start(1), 0.0, truth=None)


def test_actuator_rejects_wrong_channel_count():
    act = IdealFinActuator(n_fins=4)
    with pytest.raises(ValueError, match="expects 4"):
        act.step(0.0, {"command": ControlCommand(0.0, np.zeros((1, 3)))})


class _Flaky(Block):
    """A team's block: right on its first calls, then wrong in the way ``how`` says."""

    kind = "controller"
    outputs = {"command": ControlCommand}

    def __init__(self, name, rate_hz, how, good_calls=3):
        super().__init__(name, rate_hz)
        self.how, self.good_calls, self.calls = how, good_calls, 0

    def step(self, t, inputs):
        self.calls += 1
        good = {"command": ControlCommand(t, np.zeros((1, 4)))}
        if self.calls <= self.good_calls:
            return good
        return {"type": {"command": FinDeflections(t, np.zeros((1, 4)))}, "missing": {},
                "extra": {**good, "spare": ControlCommand(t, np.zeros((1, 4)))}, "not a dict": [good]}[self.how]


@pytest.mark.parametrize("how, message", [
    ("type", "controller 'flaky' returned FinDeflections on 'command'; it declares ControlCommand"),
    ("missing", r"controller 'flaky' did not produce its output\(s\) \['command'\]"),
    ("extra", "controller 'flaky' returned ControlCommand on 'spare'; it declares no such port"),
    ("not a dict", r"controller 'flaky' returned list, not a dict of its outputs \['command'\]"),
])
def test_a_teams_block_is_checked_at_every_call_not_only_the_first(how, message):
    sw = FlightSoftware([_Flaky("flaky", 10.0, how)])
    state = sw.start(1)
    for k in range(3):
        assert sw.step(state, k / 10.0, truth=None)
    with pytest.raises(RuntimeError, match=message):
        sw.step(state, 0.3, truth=None)


def test_gncsim_blocks_are_checked_at_their_first_call_and_a_wrapped_step_at_every_call():
    from gncsim.gnc.software import _built_in

    nav = TruthNavigation()
    assert _built_in(nav) and _built_in(FixedDeflection(deflections=[0.0] * 4))
    assert not _built_in(_Flaky("flaky", 10.0, "type"))

    class Subclass(TruthNavigation):  # a team's subclass of a gncsim block, its step unchanged
        pass

    assert not _built_in(Subclass())
    step = nav.step
    nav.step = lambda t, inputs: step(t, inputs)  # a probe around a gncsim block's step
    assert not _built_in(nav)
    # a gncsim block that is wrong at its first call is named too
    act = IdealFinActuator(n_fins=4)
    act.outputs = {"deflections": ControlCommand}  # (a declaration its step does not keep)
    act.step = IdealFinActuator.step.__get__(act)
    sw = FlightSoftware([FixedDeflection(deflections=[0.0] * 4), act])
    with pytest.raises(RuntimeError, match="actuator 'actuator' returned FinDeflections on 'deflections'"):
        sw.step(sw.start(1), 0.0, truth=None)


@pytest.mark.parametrize("rates", [(10.0, 30.0), (50.0, 20.0, 7.0), (100.0,)])
def test_the_next_instant_is_the_earliest_schedule_after_every_step_and_the_descent(rates):
    from gncsim.gnc.software import descent_rate

    blocks = [RateGyro(f"gyro{i}", r) for i, r in enumerate(rates)]
    sw = FlightSoftware(blocks)
    state = sw.start(1)
    truth = PlantTruth.__new__(PlantTruth)  # the gyros read the state only when they run
    object.__setattr__(truth, "state", np.zeros((1, 14)))
    grid = sorted({round(k / r, 12) for r in rates for k in range(int(2 * r) + 1)})
    t = sw.next_time(state)
    assert t == 0.0
    for want in grid[1:12]:
        assert sw.step(state, t, truth)
        t = sw.next_time(state)
        assert t == min(s.next_time for s in state.timeline)
        assert t == pytest.approx(want, abs=1e-12)
    sw.enter_descent(state)  # sensors thin to their descent rate: the instant is recomputed
    assert sw.next_time(state) == min(s.next_time for s in state.timeline)
    assert all(descent_rate(b) == 10.0 for b in blocks)
