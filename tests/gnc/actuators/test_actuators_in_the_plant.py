"""Every actuator type acting on the plant: signs, the TVC moment about the current CG, wheel momentum."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gncsim.build import build_plant
from gncsim.dynamics import layout as L
from gncsim.dynamics.mass import mass_properties
from gncsim.flight.simulation import simulate
from gncsim.flight.truth import PlantTruth, truth_sample
from gncsim.gnc import Block
from gncsim.gnc.actuators import FinServoActuator, ReactionControl, ReactionWheel, ThrustVectorControl
from gncsim.gnc.messages import ControlCommand
from gncsim.gnc.registry import ACTUATORS
from gncsim.gnc.software import FlightSoftware
from tests.flight.test_truth import Run, _vacuum

AXES = {"roll": 0, "pitch": 1, "yaw": 2}


def _command(axis, value, n=1):
    c = np.zeros((n, 3))
    c[:, AXES[axis]] = value
    return ControlCommand(0.0, c)


def _omega_dot(run, t, block, command):
    """Body angular acceleration with the block's output applied to the plant, and without."""
    truth = run.truth(t)
    block.reset(run.plant.n)
    inputs = {"command": command, "truth": truth}
    block.step(0.0, inputs)
    out = block.step(0.5, inputs)          # the servos have settled; thrusters and wheels are on
    deltas, fm = np.zeros_like(run.deltas), np.zeros_like(run.fm)
    msg = next(iter(out.values()))
    if hasattr(msg, "delta"):
        deltas = msg.delta
    else:
        fm = msg.values
    on = truth_sample(run.plant, t, run.states, run.phases, run.aux, deltas, fm).omega_dot_body[0]
    off = truth_sample(run.plant, t, run.states, run.phases, run.aux, np.zeros_like(deltas),
                       np.zeros_like(fm)).omega_dot_body[0]
    return on - off, msg


@pytest.fixture(scope="module")
def powered(calisto_model):
    return Run(build_plant(calisto_model)).to(2.0)   # 2 s: on the burn, about 250 m/s


def _fins(model):
    theta = model.rocket.geometry.fin_sets[0].angles
    return FinServoActuator("fins", 200.0, n_fins=len(theta), panels=range(len(theta)), theta=theta,
                            time_constant=0.01, max_deflection=math.radians(5.0))


def _wheel():
    return ReactionWheel("wheel", 200.0, inertia=1e-3, max_torque=0.5, max_speed=1e4)


def _rcs(xcg):
    # roll couples at the CG's station, 60 mm off the axis; pitch and yaw pairs 1.2 m ahead of the CG
    x, f = xcg, xcg - 1.2
    pos = [[x, 0.06, 0.0], [x, -0.06, 0.0], [x, 0.0, 0.06], [x, 0.0, -0.06],
           [f, 0.0, 0.06], [f, 0.0, -0.06], [f, 0.06, 0.0], [f, -0.06, 0.0]]
    d = [[0, 0, 1], [0, 0, -1], [0, -1, 0], [0, 1, 0], [0, 0, -1], [0, 0, 1], [0, 1, 0], [0, -1, 0]]
    return ReactionControl("rcs", 100.0, positions=pos, directions=d, thrust=5.0, min_on_time=0.02)


@pytest.mark.parametrize("axis", ["roll", "pitch", "yaw"])
@pytest.mark.parametrize("make", ["fins", "wheel", "rcs"])
def test_a_positive_command_gives_a_positive_angular_acceleration_on_its_axis(powered, calisto_model, axis, make):
    block = {"fins": lambda: _fins(calisto_model), "wheel": _wheel, "rcs": lambda: _rcs(powered.truth(2.0).xcg[0])}[make]()
    value = {"fins": math.radians(2.0), "wheel": 0.2, "rcs": 0.1}[make]
    if make == "wheel" and axis != "roll":
        block = ReactionWheel("wheel", 200.0, axis=np.eye(3)[AXES[axis]], inertia=1e-3, max_torque=0.5,
                              max_speed=1e4)
    wdot, _ = _omega_dot(powered, 2.0, block, _command(axis, value))
    k = AXES[axis]
    assert wdot[k] > 0.0
    others = [wdot[j] for j in range(3) if j != k]
    assert max(abs(o) for o in others) < 0.05 * wdot[k]


@pytest.mark.parametrize("axis", ["pitch", "yaw"])
def test_a_positive_tvc_command_gives_a_positive_pitch_or_yaw_acceleration(powered, axis):
    block = ThrustVectorControl("tvc", 200.0, nozzle_station=2.533, time_constant=0.01)
    wdot, _ = _omega_dot(powered, 2.0, block, _command(axis, math.radians(2.0)))
    k = AXES[axis]
    assert wdot[k] > 0.0 and abs(wdot[0]) < 1e-9 * wdot[k] and abs(wdot[3 - k]) < 1e-6 * wdot[k]


@pytest.mark.parametrize("theta_deg", [0.5, 2.0, 5.0])
@pytest.mark.parametrize("t", [0.5, 2.0, 3.5])
def test_tvc_moment_is_thrust_times_arm_to_the_current_cg_times_sin_theta(calisto_model, theta_deg, t):
    run = _vacuum(build_plant(calisto_model))
    run = Run(run).to(t)
    truth = run.truth(t)
    block = ThrustVectorControl("tvc", 200.0, nozzle_station=2.533, time_constant=0.001,
                                max_deflection=math.radians(10.0))
    block.reset(1)
    inputs = {"command": _command("pitch", math.radians(theta_deg)), "truth": truth}
    block.step(0.0, inputs)
    fm = block.step(1.0, inputs)["force_moment"].values[0]
    thrust = truth.thrust[0]
    assert thrust > 100.0
    arm = 2.533 - truth.xcg[0]
    # the arm is to the CG of this instant (eq. (17)), which moves forward as the propellant burns
    xcg_wet = run.plant.params[0, L.P_XCG_WET]
    assert arm > 0.5 and (t < 1.0 or truth.xcg[0] != pytest.approx(xcg_wet, abs=1e-3))
    theta = math.radians(theta_deg)
    assert fm[4] == pytest.approx(thrust * arm * math.sin(theta), rel=1e-12)
    assert fm[2] == pytest.approx(thrust * math.sin(theta), rel=1e-12)
    assert fm[0] == pytest.approx(thrust * (math.cos(theta) - 1.0), rel=1e-9)
    # the plant turns it into the angular acceleration I⁻¹ M
    prm = run.plant.params[0]
    inertia = np.empty((3, 3))
    mass_properties(truth.mass[0], prm, inertia)
    wdot = (truth_with(run, t, fm) - truth.omega_dot_body[0])
    np.testing.assert_allclose(wdot, np.linalg.solve(inertia, fm[3:]), rtol=1e-9, atol=1e-12)


def truth_with(run, t, fm):
    return truth_sample(run.plant, t, run.states, run.phases, run.aux, run.deltas, fm[None, :]).omega_dot_body[0]


def test_tvc_has_no_authority_after_burnout(calisto_model):
    run = Run(_vacuum(build_plant(calisto_model))).to(6.0)
    truth = run.truth(6.0)
    assert truth.phase[0] == L.COAST and truth.thrust[0] == 0.0
    block = ThrustVectorControl("tvc", 200.0, nozzle_station=2.533)
    block.reset(1)
    inputs = {"command": _command("pitch", 0.1), "truth": truth}
    block.step(0.0, inputs)
    assert np.all(block.step(1.0, inputs)["force_moment"].values == 0.0)


class _TorqueProgram(Block):
    """A controller that asks for a roll torque program after 5 s (coast) and records H = I p + J Ω."""

    kind = "controller"
    inputs = {"truth": PlantTruth}
    outputs = {"command": ControlCommand}

    def __init__(self, wheel, prm):
        super().__init__("program", 50.0)
        self.wheel, self.prm, self.h = wheel, prm, []

    def step(self, t, inputs):
        tr = inputs["truth"]
        w = self.wheel
        c = np.zeros((tr.state.shape[0], 3))
        if t >= 5.0:
            inertia = np.empty((3, 3))
            mass_properties(tr.mass[0], self.prm, inertia)
            spin = w.speed[0] + w.torque[0] * (t - w._t) / w.inertia
            self.h.append((t, inertia[0, 0] * tr.omega_body[0, 0] + w.inertia * spin, tr.omega_body[0, 0], spin))
            c[:, 0] = 0.05 * math.sin(2.0 * t) + 0.02
        return {"command": ControlCommand(t, c)}


def test_body_plus_wheel_angular_momentum_is_conserved_in_vacuum(calisto_model):
    plant = _vacuum(build_plant(calisto_model))
    plant.params[:, L.param_index("n_chutes")] = 0
    wheel = ReactionWheel("wheel", 100.0, inertia=2e-4, max_torque=0.05, max_speed=3000.0, time_constant=0.02)
    program = _TorqueProgram(wheel, plant.params[0])
    simulate(plant, FlightSoftware([program, wheel]), log=False, t_end=12.0)
    t, h, p, spin = np.array(program.h).T
    assert np.ptp(p) > 0.5 and np.ptp(spin) > 100.0          # the body and the wheel really spun
    np.testing.assert_allclose(h, h[0], atol=1e-9 * np.abs(wheel.inertia * spin).max())


def test_the_wheel_speed_limit_cuts_the_torque():
    wheel = ReactionWheel("wheel", 100.0, inertia=1e-3, max_torque=1.0, max_speed=50.0)
    wheel.reset(1)
    truth = type("T", (), {"omega_body": np.zeros((1, 3))})()
    for k in range(200):
        wheel.step(k / 100.0, {"command": _command("roll", -1.0), "truth": truth})
    assert wheel.speed[0] == pytest.approx(50.0, rel=1e-12) and wheel.torque[0] == 0.0


def test_rcs_minimum_on_time_valve_delay_and_propellant():
    rcs = ReactionControl("rcs", 1000.0, positions=[[1.0, 0.05, 0.0]], directions=[[0, 0, 1]], thrust=10.0,
                          min_on_time=0.02, valve_delay=0.005, isp=50.0)
    rcs.reset(1)
    truth = type("T", (), {"xcg": np.array([1.0])})()
    opened = []
    for k in range(60):
        t = k / 1000.0
        cmd = 1.0 if k == 3 else 0.0          # a one-sample pulse at 3 ms
        out = rcs.step(t, {"command": _command("roll", cmd), "truth": truth})["force_moment"].values[0]
        opened.append(out[3] > 0.0)
        if out[3] > 0.0:
            assert out[3] == pytest.approx(10.0 * 0.05) and out[2] == pytest.approx(10.0)
    on = np.flatnonzero(opened)
    assert on[0] == 8 and len(on) == 20                    # opens 5 ms late, stays 20 ms (minimum on-time)
    assert rcs.propellant_used[0] == pytest.approx(10.0 * 0.020 / (50.0 * 9.80665), rel=1e-12)


def test_fin_servo_mixer_for_three_four_and_n_panels():
    from gncsim.gnc.actuators import default_mixer
    for n in (3, 4, 5, 8):
        theta = 2 * np.pi * np.arange(n) / n + 0.3
        mix = default_mixer(theta)
        # summed panel moments ∝ (Σ δ, Σ δ cos θ, Σ δ sin θ): each command reaches its own axis only
        moment_map = np.vstack([np.ones(n), np.cos(theta), np.sin(theta)]) @ mix
        np.testing.assert_allclose(moment_map, np.diag([n, n / 2, n / 2]), atol=1e-12)


@pytest.mark.parametrize("kwargs,match", [
    ({"panels": [0, 4]}, "panel 4 does not exist"),
    ({"panels": [0, -1]}, "panel -1 does not exist"),
    ({"panels": [0, 0], "theta": [0, 0]}, "twice"),
    ({"panels": [0, 1], "mixer": [[1, 0, 0]]}, "shape"),
    ({"panels": [0, 1], "mixer": [[1, 0], [1, 0]]}, "shape"),
    ({"panels": [0, 1], "theta": [0.0]}, "theta"),
])
def test_bad_fin_servo_parameters_are_refused(kwargs, match):
    kwargs.setdefault("theta", [0.0, 1.0])
    with pytest.raises(ValueError, match=match):
        FinServoActuator("fins", 100.0, n_fins=4, **kwargs)


def test_a_command_of_the_wrong_shape_names_the_block(calisto_model):
    block = _fins(calisto_model)
    block.reset(2)
    with pytest.raises(RuntimeError, match="'fins'.*shape \\(2, 3\\)"):
        block.step(0.0, {"command": ControlCommand(0.0, np.zeros((2, 4)))})


def test_the_actuator_types_are_registered():
    for name, cls in [("fin_servos", FinServoActuator), ("tvc", ThrustVectorControl),
                      ("reaction_wheel", ReactionWheel), ("rcs", ReactionControl)]:
        assert ACTUATORS.get(name) is cls


def test_the_fin_state_reports_the_hinge_moment_of_each_panel_about_its_hinge_line(powered, calisto_model):
    theta = calisto_model.rocket.geometry.fin_sets[0].angles
    hinge = calisto_model.rocket.geometry.fin_sets[0].station          # the root leading edge
    fins = FinServoActuator("fins", 200.0, n_fins=4, panels=range(4), theta=theta, time_constant=0.001,
                            max_deflection=math.radians(5.0), hinge_station=hinge)
    fins.reset(1)
    t = 2.0
    inputs = {"command": _command("roll", math.radians(2.0)), "truth": powered.truth(t)}
    fins.step(0.0, inputs)
    delta = fins.step(0.5, inputs)["deflections"].delta               # settled at +2° on every panel
    deflected = truth_sample(powered.plant, t, powered.states, powered.phases, powered.aux, delta, powered.fm)
    state = fins.step(0.5 + 1e-3, {**inputs, "truth": deflected})["state"]
    assert state.hinge_moment.shape == (1, 4)
    expected = -deflected.fin_normal_force[0] * (deflected.fin_cp_station[0] - hinge)
    np.testing.assert_allclose(state.hinge_moment[0], expected, rtol=1e-12)
    # the CP is aft of the leading edge and a positive δ pushes the panel along +e_n: a restoring moment,
    # larger than the one the flow alone gives
    undeflected = powered.truth(t)
    alone = -undeflected.fin_normal_force[0] * (undeflected.fin_cp_station[0] - hinge)
    assert np.all(deflected.fin_cp_station[0] > hinge)
    assert np.all(state.hinge_moment[0] - alone < 0.0)
    np.testing.assert_allclose(state.actual[0], math.radians(2.0), rtol=1e-9)
    np.testing.assert_allclose(state.force_moment[0], deflected.fin_deflection_force_moment[0].sum(axis=0),
                               rtol=1e-12)
    assert state.force_moment[0, 3] > 0.0                   # +roll command: +roll moment


def test_without_a_hinge_station_the_hinge_moment_is_nan(powered, calisto_model):
    block = _fins(calisto_model)
    block.reset(1)
    state = block.step(0.0, {"command": _command("roll", 0.0), "truth": powered.truth(2.0)})["state"]
    assert np.all(np.isnan(state.hinge_moment))
    assert np.all(np.isfinite(state.force_moment))       # the deflections' loads need no hinge station


def test_without_the_plant_loads_the_fin_state_has_nan_loads(powered, calisto_model):
    block = _fins(calisto_model)
    block.reset(1)
    truth = truth_sample(powered.plant, 2.0, powered.states, powered.phases, powered.aux, powered.deltas,
                         powered.fm, fin_loads=False)
    state = block.step(0.0, {"command": _command("roll", 0.0), "truth": truth})["state"]
    assert np.all(np.isnan(state.hinge_moment)) and np.all(np.isnan(state.force_moment))
