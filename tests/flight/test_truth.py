"""The truth the flight software sees, against closed forms: at rest, in vacuum, on the burn, under canopy."""

from __future__ import annotations

import numpy as np
import pytest

from gncsim.build import build_plant
from gncsim.dynamics import kernel as K
from gncsim.dynamics import layout as L
from gncsim.environment.atmosphere import isa
from gncsim.flight.truth import PlantTruth, truth_sample

FIELDS_3 = ("position_enu", "velocity_enu", "velocity_body", "omega_body", "omega_dot_body", "accel_inertial",
            "specific_force_body", "wind_enu")
FIELDS_1 = ("mass", "xcg", "xcg_rate", "altitude_agl", "pressure", "temperature", "density", "speed_of_sound",
            "airspeed", "mach", "dynamic_pressure", "alpha")


class Run:
    """A batch flown by hand to chosen instants, so truth can be taken between calls."""

    def __init__(self, plant):
        self.plant = plant
        self.states, self.phases, self.aux, self.events = plant.initial_state()
        n = plant.n
        self.deltas = np.zeros((n, max(plant.n_fins, 1)))
        self.fm = np.zeros((n, 6))
        self.log = np.zeros((n, 0, L.N_LOG))
        self.log_n = np.zeros(n, dtype=np.int64)

    def to(self, t):
        K.advance(t, self.states, self.phases, self.aux, self.events, self.plant.params, self.plant.tables,
                  self.deltas, self.fm, self.log, self.log_n, 0.0)
        return self

    def truth(self, t) -> PlantTruth:
        return truth_sample(self.plant, t, self.states, self.phases, self.aux, self.deltas, self.fm)


def _vacuum(plant):
    tab = plant.env.values.copy()
    tab[:, 2] = 0.0
    plant.env = plant.env._replace(values=tab)
    return plant


def _dcm(q):
    c = np.empty((3, 3))
    K.dcm_bi(q, c)
    return c


@pytest.fixture(scope="module")
def pad(calisto_model):
    run = Run(build_plant(calisto_model, 3))
    return run, run.truth(0.0)


def test_fields_have_the_batch_as_leading_axis_and_truth_sample_fields(pad):
    run, tr = pad
    n = run.plant.n
    assert tr.state.shape == (n, 14) and tr.quaternion.shape == (n, 4) and tr.phase.shape == (n,)
    for name in FIELDS_3:
        assert getattr(tr, name).shape == (n, 3), name
    for name in FIELDS_1:
        assert getattr(tr, name).shape == (n,), name
    # the truth does not alias the plant's arrays
    tr.state[0, 0] = 123.0
    assert run.states[0, 0] == 0.0


def test_at_rest_on_the_pad_the_accelerometer_reads_g_upward(pad, calisto_model):
    run, tr = pad
    g = calisto_model.environment.gravity
    for i in range(run.plant.n):
        c = _dcm(tr.quaternion[i])
        np.testing.assert_allclose(tr.specific_force_body[i], c @ np.array([0.0, 0.0, g]), rtol=0, atol=1e-12)
        np.testing.assert_allclose(c.T @ tr.specific_force_body[i], [0.0, 0.0, g], atol=1e-12)
    assert np.all(tr.accel_inertial == 0.0) and np.all(tr.omega_dot_body == 0.0)
    assert np.all(tr.altitude_agl == 0.0) and np.all(tr.xcg_rate == 0.0)
    np.testing.assert_allclose(tr.mass, calisto_model.rocket.mass.wet_mass)
    np.testing.assert_allclose(tr.xcg, calisto_model.rocket.mass.wet_cg, rtol=1e-14)


def test_atmosphere_equals_the_table_and_isa(pad, calisto_model):
    """Pressure, temperature, density and speed of sound are the table at the CG (ISA for Calisto)."""
    run, tr = pad
    env = run.plant.env
    z = tr.position_enu[:, 2]
    zgrid = env.grid[0] + env.grid[1] * np.arange(env.values.shape[0])
    for k, name in enumerate(("pressure", "temperature", "density", "speed_of_sound")):
        np.testing.assert_allclose(getattr(tr, name), np.interp(z, zgrid, env.values[:, k]), rtol=1e-14)
    ref = isa(z)
    np.testing.assert_allclose(tr.pressure, ref.pressure, rtol=1e-9)
    np.testing.assert_allclose(tr.density, ref.density, rtol=1e-9)
    np.testing.assert_allclose(tr.temperature, ref.temperature, rtol=1e-9)


def test_ballistic_vacuum_specific_force_is_zero_and_acceleration_is_gravity(calisto_model):
    plant = _vacuum(build_plant(calisto_model))
    plant.params[:, L.param_index("n_chutes")] = 0
    run = Run(plant).to(10.0)  # burnout at 3.9 s: coasting
    tr = run.truth(10.0)
    assert tr.phase[0] == L.COAST
    g = calisto_model.environment.gravity
    np.testing.assert_allclose(tr.specific_force_body[0], 0.0, atol=1e-12)
    np.testing.assert_allclose(tr.accel_inertial[0], [0.0, 0.0, -g], atol=1e-12)
    assert tr.density[0] == 0.0 and tr.dynamic_pressure[0] == 0.0
    # kinematics: ENU velocity is C_BI^T v_B; Mach = airspeed / a
    c = _dcm(tr.quaternion[0])
    np.testing.assert_allclose(tr.velocity_enu[0], c.T @ tr.velocity_body[0], rtol=1e-14)
    assert tr.mach[0] == pytest.approx(tr.airspeed[0] / tr.speed_of_sound[0], rel=1e-14)


def test_powered_vacuum_specific_force_is_thrust_over_mass_along_the_axis(calisto_model):
    plant = _vacuum(build_plant(calisto_model))
    run = Run(plant).to(2.0)
    tr = run.truth(2.0)
    assert tr.phase[0] == L.POWERED
    thrust = K.thrust_at(2.0, plant.params[0], plant.motor)
    np.testing.assert_allclose(tr.specific_force_body[0], [thrust / tr.mass[0], 0.0, 0.0], rtol=1e-13, atol=1e-12)


def test_cg_rate_equals_the_finite_difference_of_the_cg_during_the_burn(calisto_model):
    run = Run(build_plant(calisto_model))
    h = 0.005
    xcg = []
    for t in (1.5 - h, 1.5, 1.5 + h):
        run.to(t)
        tr = run.truth(t)
        xcg.append(tr.xcg[0])
        if t == 1.5:
            rate = tr.xcg_rate[0]
    fd = (xcg[2] - xcg[0]) / (2 * h)
    assert rate != 0.0
    assert rate == pytest.approx(fd, rel=2e-3)
    # sign: the CG moves forward (toward the nose) as propellant at the aft end burns
    m = calisto_model.rocket.mass
    assert np.sign(rate) == np.sign(m.dry_cg - m.wet_cg)


def test_under_the_main_canopy_the_accelerometer_reads_about_g_and_alpha_is_undefined(calisto_model, calisto_result):
    t = calisto_result.event("landing_time") - 5.0
    run = Run(build_plant(calisto_model)).to(t)
    tr = run.truth(t)
    assert tr.phase[0] == L.DESCENT
    g = calisto_model.environment.gravity
    # near terminal velocity, drag balances weight
    np.testing.assert_allclose(tr.specific_force_body[0], [0.0, 0.0, g], atol=0.02 * g)
    assert np.isnan(tr.alpha[0])
    assert tr.airspeed[0] == pytest.approx(np.linalg.norm(tr.velocity_enu[0] - tr.wind_enu[0]), rel=1e-12)
    assert tr.dynamic_pressure[0] == pytest.approx(0.5 * tr.density[0] * tr.airspeed[0] ** 2, rel=1e-12)


def test_batch_truth_equals_the_derivatives_of_each_flight(calisto_model):
    plant = build_plant(calisto_model, 4, seeds=[1, 2, 3, 4])
    plant.params[:, L.param_index("wind_u0")] = [0.0, 3.0, 6.0, 9.0]
    plant.draw_turbulence([1, 2, 3, 4])
    run = Run(plant).to(6.0)
    tr = run.truth(6.0)
    dx, diag = np.empty(14), np.empty(K.N_DIAG)
    for i in range(plant.n):
        K.derivatives(6.0, run.states[i], int(run.phases[i]), run.aux[i], plant.params[i],
                      plant.flight_tables(i), run.deltas[i], run.fm[i], dx, diag)
        np.testing.assert_array_equal(tr.accel_inertial[i], diag[[K.D_AX, K.D_AY, K.D_AZ]])
        np.testing.assert_array_equal(tr.omega_dot_body[i], dx[10:13])
        np.testing.assert_array_equal(tr.wind_enu[i], diag[[K.D_WX, K.D_WY, K.D_WZ]])
        assert tr.mach[i] == diag[K.D_MACH] and tr.alpha[i] == diag[K.D_ALPHA]
    assert len(set(np.round(tr.airspeed, 6))) == plant.n  # the winds really differ


@pytest.mark.parametrize("t", [1.0, 2.0, 6.0])
def test_the_panel_normal_forces_are_the_fins_roll_moment(calisto_model, t):
    """I_xx ṗ = Σ r_cp,i N_i: the body carries no roll moment and Calisto's I_yy = I_zz (no gyroscopic roll)."""
    from gncsim.dynamics.mass import mass_properties

    plant = build_plant(calisto_model)
    run = Run(plant).to(t)
    run.deltas[:] = np.radians([1.0, -0.2, 2.0, 0.3])
    truth = run.truth(t)
    assert truth.phase[0] in (L.POWERED, L.COAST)
    inertia = np.empty((3, 3))
    mass_properties(truth.mass[0], plant.params[0], inertia)
    assert inertia[1, 1] == inertia[2, 2] and inertia[0, 1] == inertia[0, 2] == 0.0
    aero = plant.tables.aero
    g = plant.tables.aero_index[0]
    rcp = aero.fin_rcp[g][plant.tables.fins.fin_set]
    normal = truth.fin_normal_force[0]
    assert np.all(np.abs(normal) > 0.0)
    k_cm = plant.params[0, L.param_index("k_cm")]
    assert inertia[0, 0] * truth.omega_dot_body[0, 0] == pytest.approx(k_cm * np.sum(rcp * normal), rel=1e-9)
    xcp = np.interp(truth.mach[0], aero.mach, aero.fin_xcp[g][0])
    np.testing.assert_allclose(truth.fin_cp_station[0], xcp, rtol=1e-12)


def test_a_positive_deflection_gives_a_positive_panel_force_and_moves_no_other_panel(calisto_model):
    plant = build_plant(calisto_model)
    run = Run(plant).to(2.0)
    base = run.truth(2.0).fin_normal_force[0].copy()
    run.deltas[:] = np.radians([0.0, 1.0, 0.0, 0.0])
    moved = run.truth(2.0).fin_normal_force[0]
    assert moved[1] - base[1] > 0.0
    np.testing.assert_allclose(np.delete(moved - base, 1), 0.0, atol=1e-9 * abs(moved[1] - base[1]))


def test_no_panel_loads_on_the_pad_or_under_the_parachute(calisto_model):
    plant = build_plant(calisto_model)
    run = Run(plant)
    assert np.all(run.truth(0.0).fin_normal_force == 0.0)
    run.to(40.0)
    truth = run.truth(40.0)
    assert truth.phase[0] == L.DESCENT and np.all(truth.fin_normal_force == 0.0)


@pytest.mark.parametrize("t", [1.0, 2.0, 6.0])
def test_the_panels_deflection_loads_are_what_the_deflections_change_in_the_dynamics(calisto_model, t):
    """I Δω̇ = Σ ΔM_i and m Δf = Σ ΔF_i between the deflected and the undeflected fins in the same state."""
    from gncsim.dynamics.mass import mass_properties

    plant = build_plant(calisto_model)
    run = Run(plant).to(t)
    undeflected = run.truth(t)
    run.deltas[:] = np.radians([1.0, -0.2, 2.0, 0.3])
    deflected = run.truth(t)
    inertia = np.empty((3, 3))
    mass_properties(deflected.mass[0], plant.params[0], inertia)
    total = deflected.fin_deflection_force_moment[0].sum(axis=0)
    assert np.all(undeflected.fin_deflection_force_moment == 0.0)
    dw = deflected.omega_dot_body[0] - undeflected.omega_dot_body[0]
    np.testing.assert_allclose(inertia @ dw, total[3:], rtol=1e-9, atol=1e-9 * np.abs(total[3:]).max())
    df = (deflected.specific_force_body[0] - undeflected.specific_force_body[0]) * deflected.mass[0]
    np.testing.assert_allclose(df, total[:3], rtol=1e-9, atol=1e-9 * np.abs(total[:3]).max())
    assert total[3] > 0.0                                   # Σ δ > 0: a positive roll moment


def test_the_sampled_state_is_the_plants_state_at_the_instant_and_then_its_own(calisto_model):
    """``state`` is taken from the truth block when first read: the plant's state at t, bit for bit, and a copy."""
    from gncsim.flight.truth import TRUTH_COLUMNS, truth_block

    run = Run(build_plant(calisto_model, 2)).to(1.3)  # powered flight: every state element moves
    tr = run.truth(1.3)
    expected = run.states.copy()
    run.to(1.5)  # the plant moves on; the truth of 1.3 s does not
    np.testing.assert_array_equal(tr.state, expected)
    assert tr.state.flags.writeable and not np.shares_memory(tr.state, run.states)
    block = truth_block(tr)
    assert block is not None and not block.flags.writeable
    for name, col in TRUTH_COLUMNS.items():
        value = getattr(tr, name)
        width = 1 if value.ndim == 1 else value.shape[1]
        np.testing.assert_array_equal(value, block[:, col] if width == 1 else block[:, col:col + width], err_msg=name)


def test_a_truth_made_from_its_fields_has_no_block():
    from gncsim.flight.truth import truth_block

    n = 2
    fields = {name: np.zeros((n, 3)) for name in FIELDS_3} | {name: np.zeros(n) for name in FIELDS_1}
    tr = PlantTruth(t=0.0, state=np.zeros((n, 14)), phase=np.zeros(n, dtype=np.int64), quaternion=np.zeros((n, 4)),
                    **fields)
    assert truth_block(tr) is None
