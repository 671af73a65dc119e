"""The flight loop's fast path through the instants at which only the fin servos run.

A fin-tab rocket's servos run faster than anything else in its flight software (400 Hz against an
IMU, a filter and a controller at 100 to 200 Hz): most sample instants of such a flight are instants
at which only the servos integrate towards the command they hold and hand the plant new deflections
(section IV.C: the actuator's dynamics, sampled at its own rate). Flown one instant at a time from
Python, each of them costs the flight loop's dispatch, the servo block's call and the plant inputs'
sum, several times the plant's own step. :class:`ServoStretch` flies a run of such instants in one
compiled call: the plant's step to each instant (:func:`gncsim.flight.truth.advance_and_sample`), the
servo's closed-form step there (the first-order model of :mod:`gncsim.gnc.actuators.servo`, its
accounting and output shaft) and the new deflections, until another block is due, a flight goes under
its parachute or lands, or a servo step needs what only the Python path computes.

The results are those of the Python path, bit for bit (``tests/flight/test_servo_stretch.py``): the same
compiled functions make the same operations in the same order. The one thing compiled code does not
make alike is the exponential of the servo's decay, which the Python path takes from NumPy; the stretch
takes NumPy's values too, from a table of exp(−h/τ) by step length h (the servo instants are multiples
of one period apart, so h takes a handful of values, each learnt the first time it is met). A step whose
exponent is not in the table (a new step length, or a servo that stops slewing within the step) ends
the run there, so that the Python path takes that instant.

A truth navigation (:class:`~gncsim.gnc.blocks.TruthNavigation`, whose estimate is a copy of the truth's
state: it keeps nothing between samples) may sample within the runs too: its instants there, with or
without the servos, are taken in the run, and its latest estimate is the one the Python path would leave.

The fast path is taken only where it is exactly the Python path: without records (no per-panel loads, no
messages kept), with one fin servo block (first order, no deadband, gncsim's own
:class:`~gncsim.gnc.actuators.fins.FinServoActuator`) as the only producer of fin deflections, and no
actuator expelling mass.
"""

from __future__ import annotations

import numpy as np

from ..dynamics import layout as L
from ..dynamics.jit import njit
from ..gnc.actuators.fins import FinServoActuator
from ..gnc.actuators.servo import _account, _first_order_end, _first_order_exponent
from ..gnc.blocks import TruthNavigation
from ..gnc.messages import FinDeflections, FinServoState, NavEstimate
from .truth import STATE_COLUMNS, advance_and_sample, entry_point

__all__ = ["ServoStretch"]

#: Tolerance of a block's sample instant, s (:meth:`gncsim.gnc.blocks.Schedule.is_due`).
DUE_TOLERANCE = 1e-9
#: Most distinct servo step lengths a flight keeps NumPy's decays for (the steps are multiples of one
#: period apart, so their lengths take a handful of values).
TABLE_SIZE = 32
#: Index of each result of the compiled run in its ``result`` array (R_MISSING: the step length whose
#: decay was not in the table, NaN if none was missing).
R_T, R_RUNNING, R_COUNT, R_T_SERVO, R_STEPS, R_MISSING, R_NAV_COUNT, R_NAV_T, R_NAV_STEPS = range(9)


@njit(cache=True)
def fly_servo_stretch(t_next, t_stop, t_other, count, stride, period, t_servo, nav, nav_count, nav_stride,
                      nav_period, state_columns, nav_state, n_under, n_known, h_known, exponent_known, decay_known,
                      states, phases, aux, events, params, tables, deltas, actuator_fm, log, log_n,
                      log_interval, block, command, position, rate, output, saturated, effort, saturation_time,
                      peak_deflection, peak_rate, rate_limit, tau, lim, kind, half_play, backlash, panels, result):
    """Fly the plant to ``t_next`` and on through every following instant at which only the fin servos are due.

    At each instant: the plant's step there and its truth block (``block``), then, if only the servos (and,
    with ``nav``, a truth navigation, whose schedule is ``nav_count``, ``nav_stride``, ``nav_period``) are
    due, the servos' step with the held ``command`` (:mod:`gncsim.gnc.actuators.servo`) and the new
    deflections in ``deltas`` (zero for a flight under its parachute), and the navigation's estimate, the
    truth block's ``state_columns``, into ``nav_state``; then the next instant, min(servo, navigation,
    ``t_other``, ``t_stop``). Stops after the plant's step to an instant where another block is due (``t_other``), the
    flight ends or ``t_stop`` is reached, the number of flights under their parachute is no longer
    ``n_under``, or the servo step's decay is not among ``decay_known`` (NumPy's exponentials of
    ``exponent_known``, one column per step length of ``h_known``, the first ``n_known`` of them filled).
    ``result`` gets the time reached, the flights still running, the servo's next sample count, its last
    sample time, the number of servo steps taken, the step length that was not in the table (NaN), and
    the navigation's next sample count, last sample time and number of samples taken. Returns the servos' position, rate and output shaft after the last step (new arrays).
    """
    n, k = position.shape
    position, rate, output = position.copy(), rate.copy(), output.copy()
    steps = 0
    running = 0
    t = t_next
    missing = np.nan
    nav_t = np.nan
    nav_steps = 0
    while True:
        running = advance_and_sample(t_next, states, phases, aux, events, params, tables, deltas, actuator_fm, log,
                                     log_n, log_interval, block)
        t = t_next
        if running == 0 or t >= t_stop - 1e-12:
            break
        under = 0
        for i in range(n):
            if phases[i] >= L.DESCENT:
                under += 1
        servo_due = count * period <= t + DUE_TOLERANCE
        nav_due = nav and nav_count * nav_period <= t + DUE_TOLERANCE
        if under != n_under or t_other <= t + DUE_TOLERANCE or not (servo_due or nav_due):
            break
        if servo_due:
            h = t - t_servo
            col = -1
            for c in range(n_known):
                if h_known[c] == h:
                    col = c
                    break
            if col < 0:
                missing = h
                break
            exponent = _first_order_exponent(h, command, position, rate_limit, tau, kind)
            decay = np.empty((n, k))
            known = True
            for i in range(n):
                for j in range(k):
                    e = exponent[i, j]
                    if e == exponent_known[i, col]:
                        decay[i, j] = decay_known[i, col]
                    elif e == 0.0:
                        decay[i, j] = 1.0  # (NumPy's exp of ±0)
                    else:
                        known = False
            if not known:
                break
            # the servo step of FinServoActuator.step / ServoBank.advance, in its order
            _account(h, output, saturated, effort, saturation_time)
            new_position, new_rate, new_output = np.empty((n, k)), np.empty((n, k)), np.empty((n, k))
            _first_order_end(h, command, position, rate_limit, tau, lim, kind, decay, new_position, new_rate, output,
                             new_output, half_play, backlash, peak_deflection, peak_rate)
            position, rate, output = new_position, new_rate, new_output
            t_servo = t
            count += stride
            steps += 1
            # the plant inputs of FlightSoftware.plant_inputs: the sum over one producer, zero under the parachute
            for i in range(n):
                for c in range(deltas.shape[1]):
                    deltas[i, c] = 0.0
                if phases[i] < L.DESCENT:
                    for j in range(k):
                        deltas[i, panels[j]] = 0.0 + output[i, j]
        if nav_due:  # (the estimate is a copy of the truth's state there, TruthNavigation.step)
            for i in range(n):
                for c in range(state_columns.shape[0]):
                    nav_state[i, c] = block[i, state_columns[c]]
            nav_t = t
            nav_count += nav_stride
            nav_steps += 1
        t_next = min(min(min(count * period, nav_count * nav_period if nav else np.inf), t_other), t_stop)
    result[R_T] = t
    result[R_RUNNING] = running
    result[R_COUNT] = count
    result[R_T_SERVO] = t_servo
    result[R_STEPS] = steps
    result[R_MISSING] = missing
    result[R_NAV_COUNT] = nav_count
    result[R_NAV_T] = nav_t
    result[R_NAV_STEPS] = nav_steps
    return position, rate, output


class ServoStretch:
    """The fast path of one flight loop through its servo-only instants (see the module docstring).

    Make one with :meth:`for_loop`, which gives None where the fast path would not be the Python path.
    """

    def __init__(self, software, loop, item, block, nav_item=None):
        self.software, self.loop, self.item, self.block, self.nav_item = software, loop, item, block, nav_item
        self.servo = block.servo
        self.schedule = item.schedule
        self.nav_schedule = nav_item.schedule if nav_item is not None else None
        self.others = [s for s in loop.timeline if s is not item.schedule and s is not self.nav_schedule]
        self.nav_key = (nav_item.name, "estimate") if nav_item is not None else None
        self.deflections_key = (block.name, "deflections")
        self.state_key = (block.name, "state")
        self._panels = np.ascontiguousarray(block.panels, dtype=np.int64)
        self._result = np.zeros(9)
        self._compiled = None
        n = self.servo.output.shape[0]
        # NumPy's decays exp(−h/τ) of each flight for the step lengths h met so far, one column each
        self._n_known = 0
        self._h = np.full(TABLE_SIZE, np.nan)
        self._exponent = np.zeros((n, TABLE_SIZE))
        self._decay = np.zeros((n, TABLE_SIZE))

    def _learn(self, h: float) -> None:
        """Add the step length ``h`` to the table: the exponent −h/τ as the servo makes it, and NumPy's exp of it."""
        c = self._n_known
        with np.errstate(divide="ignore", invalid="ignore"):  # (an ideal servo, τ = 0, takes no decay)
            exponent = -h / self.servo._tau
            self._exponent[:, c] = exponent[:, 0]
            self._decay[:, c] = np.exp(exponent)[:, 0]
        self._h[c] = h
        self._n_known = c + 1

    @classmethod
    def for_loop(cls, software, loop, fin_loads: bool) -> "ServoStretch | None":
        """The fast path of ``loop`` (from ``software.start``), or None where it does not apply."""
        if software.record or fin_loads or software.expels_mass:
            return None
        items = [it for it in loop.plan if type(it.block) is FinServoActuator]
        if len(items) != 1:
            return None
        item = items[0]
        block = item.block
        servo = block.servo
        outputs = {b.name: b.outputs for b in software.blocks}
        deflection_ports = {key for key in loop.force_ports if issubclass(outputs[key[0]][key[1]], FinDeflections)}
        if deflection_ports != {(block.name, "deflections")}:
            return None
        if servo.order != 1 or servo.deadband != 0.0 or servo.output.shape[1] >= 8:
            return None
        if getattr(item.step, "__func__", None) is not FinServoActuator.step:  # (not a wrapped or replaced step)
            return None
        # a truth navigation (stateless: its estimate is the truth's state) may sample within the runs
        navs = [it for it in loop.plan if type(it.block) is TruthNavigation
                and getattr(it.step, "__func__", None) is TruthNavigation.step]
        return cls(software, loop, item, block, navs[0] if len(navs) == 1 else None)

    def ready(self, t_next: float) -> bool:
        """Whether the instant ``t_next`` is one at which only the servos are due (the fast path's use)."""
        if self.item.check:  # (the block's outputs are checked at its first call, in the Python path)
            return False
        if self.nav_item is not None and self.nav_item.check:
            return False
        due = self.schedule.next_time <= t_next + DUE_TOLERANCE
        if self.nav_schedule is not None:
            due = due or self.nav_schedule.next_time <= t_next + DUE_TOLERANCE
        return due and self._t_other() > t_next + DUE_TOLERANCE

    def _t_other(self) -> float:
        return min([s.next_time for s in self.others], default=np.inf)

    def run(self, t_next, t_stop, states, phases, aux, events, params, tables, deltas, actuator_fm, logbuf, log_n,
            log_interval, block):
        """Fly from ``t_next`` through the servo-only instants after it; returns ``(t, running)`` where it stopped.

        The plant is at the returned time with its truth in ``block``, as after the Python path's plant step
        there; the servos, their schedule and their latest messages are as the Python path leaves them.
        """
        sched, servo, fins, nav = self.schedule, self.servo, self.block, self.nav_schedule
        n_under = int(np.count_nonzero(phases >= L.DESCENT))
        nav_state = np.empty((states.shape[0], STATE_COLUMNS.size))  # (new for each run: a message keeps it)
        nav_args = (True, int(nav.count), int(nav.stride), float(nav.period)) if nav is not None else (False, 0, 1, 1.0)
        args = (float(t_next), float(t_stop), float(self._t_other()), int(sched.count), int(sched.stride),
                float(sched.period), float(fins._t), *nav_args, STATE_COLUMNS, nav_state, n_under, self._n_known,
                self._h, self._exponent, self._decay,
                states, phases, aux, events, params, tables, deltas, actuator_fm, logbuf, log_n, float(log_interval),
                block, servo.command, servo.position, servo.rate, servo.output, servo.saturated, servo.effort,
                servo.saturation_time, servo.peak_deflection, servo.peak_rate, servo._rate, servo._tau, servo._lim,
                servo._kind, 0.5 * servo.backlash, servo.backlash > 0.0, self._panels, self._result)
        if self._compiled is None:
            self._compiled = entry_point(fly_servo_stretch, *args)
        position, rate, output = self._compiled(*args)
        r = self._result
        if r[R_MISSING] == r[R_MISSING] and self._n_known < TABLE_SIZE:
            self._learn(float(r[R_MISSING]))  # (that instant goes to the Python loop; the next runs know it)
        steps = int(r[R_STEPS])
        if steps:
            t_servo = float(r[R_T_SERVO])
            servo.position, servo.rate, servo.output = position, rate, output
            fins._t = t_servo
            sched.last_time = t_servo
            sched.count = int(r[R_COUNT])
            if sched.next_time != np.inf:
                sched.next_time = sched.count * sched.period
            if fins._every_panel:
                delta = output
            else:
                delta = np.zeros((output.shape[0], fins.n_fins))
                delta[:, fins.panels] = output
            latest = self.loop.latest
            latest[self.deflections_key] = FinDeflections(t_servo, delta)
            latest[self.state_key] = FinServoState(t_servo, commanded=servo.command, actual=output, rate=servo.rate,
                                                   saturated=servo.saturated, hinge_moment=fins._no_hinge,
                                                   force_moment=fins._no_loads)
        if int(r[R_NAV_STEPS]):
            nav_t = float(r[R_NAV_T])
            nav.last_time = nav_t
            nav.count = int(r[R_NAV_COUNT])
            if nav.next_time != np.inf:
                nav.next_time = nav.count * nav.period
            self.loop.latest[self.nav_key] = NavEstimate(nav_t, nav_state)
        self.loop.next = None
        return float(r[R_T]), int(r[R_RUNNING])
