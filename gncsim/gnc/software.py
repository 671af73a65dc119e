"""The flight-software loop: blocks wired by their message types and run at their own rates.

:class:`FlightSoftware` takes a set of :class:`~gncsim.gnc.blocks.Block`\\ s and
wires them when it is built: every input port is connected to the one block
that produces its message type (or to the block named in ``sources`` when
several do; the plant produces :class:`~gncsim.flight.truth.PlantTruth`). A
port nobody produces, an ambiguous port or a cycle is refused with a message
that names the block and the port, so a controller that needs an estimate
gets one, or the loop is not built. The blocks then run in dependency order
(sensors → navigation → controller → actuators, paper Fig. 1).

:meth:`FlightSoftware.wiring` prints the graph with its rates.

Under the parachute the 3-DOF descent (eq. (16)) has no attitude. Once every
flight of the batch is in it, each block runs at its descent rate
(:func:`descent_rate`): sensors and navigation at 10 Hz on their own grids
(GPS and barometer give navigation a position to landing; the IMU's
accelerometer still reads the canopy's drag, its gyro only its errors), the
magnetometer, which needs the attitude, stops, and so do controllers and
actuators.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..flight.truth import PlantTruth
from .blocks import Block, Schedule
from .messages import PLANT_INPUTS, BodyForceMoment, ExpelledMass, FinDeflections, Message

__all__ = ["FlightSoftware", "WiringError", "Connection", "descent_rate", "DESCENT_RATE_HZ"]

_KIND_ORDER = {"sensor": 0, "navigation": 1, "controller": 2, "actuator": 3}
PLANT = "plant"
_TRUTH = (PLANT, "truth")


class WiringError(ValueError):
    """The blocks cannot be wired: an input nobody produces, an ambiguous input, a cycle or a duplicate name.

    Attributes
    ----------
    args : tuple
        The message, which names the block and the port.
    """


@dataclass(frozen=True)
class Connection:
    """One wire of the loop: ``producer.output`` → ``consumer.input``.

    Attributes
    ----------
    producer, output : str
        The producing block (``"plant"`` for the truth) and its output port.
    consumer, input : str
        The consuming block and its input port.
    message : type
        The message type carried.
    """

    producer: str
    output: str
    consumer: str
    input: str
    message: type


@dataclass
class FlightSoftware:
    """The discrete-time loop of sensors, navigation, controllers and actuators.

    Parameters
    ----------
    blocks : list of Block
        The blocks, in any order (they are sorted by their dependencies).
    record : bool
        Keep every message each block produced in :attr:`records`.

    Attributes
    ----------
    connections : list of Connection
        The wiring, made when the loop is built.
    order : list of Block
        Execution order at a sample instant.
    records : dict
        ``{block name: [(t, {port: message}), ...]}`` when ``record`` is set; ``records["plant"]`` holds
        ``(t, {"truth": PlantTruth})`` at every instant some block ran.

    Raises
    ------
    WiringError
        If an input has no producer, or several and no ``sources`` entry picks one, if the blocks form a
        cycle, or if two blocks share a name.

    Examples
    --------
    >>> from gncsim.gnc.blocks import FixedDeflection, IdealFinActuator
    >>> sw = FlightSoftware([FixedDeflection(deflections=[0.01] * 4), IdealFinActuator(n_fins=4)])
    >>> print(sw.wiring())
    controller (controller) @ 50 Hz: -> command: ControlCommand -> actuator
    actuator (actuator) @ 100 Hz: command <- controller.command; -> deflections: FinDeflections -> plant
    """

    blocks: list = field(default_factory=list)
    record: bool = True
    records: dict = field(default_factory=dict)

    def __post_init__(self):
        self._released: dict[int, dict] = {}
        self.blocks = list(self.blocks)
        self.connections: list[Connection] = []
        self.order: list[Block] = []
        self._wire()

    # ------------------------------------------------------------------ wiring
    def _wire(self) -> None:
        names = [b.name for b in self.blocks]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise WiringError(f"two flight-software blocks are named {sorted(dup)[0]!r}: names must be unique")
        if PLANT in names:
            raise WiringError(f"{PLANT!r} is the plant's name; choose another block name")
        for b in self.blocks:
            for attr in ("inputs", "outputs", "step", "rate_hz", "name"):
                if not hasattr(b, attr):
                    raise WiringError(f"block {getattr(b, 'name', b)!r} lacks {attr!r} (see gncsim.gnc.blocks.Block)")
            Schedule(b.rate_hz)
        producers: dict[type, list[tuple[str, str]]] = {PlantTruth: [(PLANT, "truth")]}
        for b in self.blocks:
            for port, mtype in b.outputs.items():
                producers.setdefault(mtype, []).append((b.name, port))
        deps: dict[str, set[str]] = {b.name: set() for b in self.blocks}
        for b in self.blocks:
            for port, mtype in b.inputs.items():
                cands = [(p, o) for p, o in self._producers_of(producers, mtype) if p != b.name]
                wanted = getattr(b, "sources", {}).get(port)
                if wanted is not None:
                    cands = [(p, o) for p, o in cands if p == wanted]
                    if not cands:
                        raise WiringError(f"{_kind(b)} {b.name!r}: input {port!r} names {wanted!r} as its source, "
                                          f"which produces no {mtype.__name__}")
                if not cands:
                    raise WiringError(f"{_kind(b)} {b.name!r} needs a {mtype.__name__} on its input {port!r}, "
                                      f"and no block produces one{_hint(mtype)}")
                if len(cands) > 1:
                    raise WiringError(f"{_kind(b)} {b.name!r}: several blocks produce the {mtype.__name__} its input "
                                      f"{port!r} needs ({', '.join(p for p, _ in cands)}); name one in its sources")
                p, o = cands[0]
                self.connections.append(Connection(p, o, b.name, port, mtype))
                if p != PLANT:
                    deps[b.name].add(p)
        self.order = self._sorted(deps)

    @staticmethod
    def _producers_of(producers, mtype):
        out = []
        for t, lst in producers.items():
            if isinstance(t, type) and issubclass(t, mtype):
                out += lst
        return out

    def _sorted(self, deps: dict[str, set[str]]) -> list[Block]:
        by_name = {b.name: b for b in self.blocks}
        rank = {b.name: (_KIND_ORDER.get(getattr(b, "kind", ""), 4), k) for k, b in enumerate(self.blocks)}
        done: list[str] = []
        pending = dict(deps)
        while pending:
            ready = sorted((n for n, d in pending.items() if d <= set(done)), key=rank.__getitem__)
            if not ready:
                raise WiringError("the flight-software blocks form a cycle: " + ", ".join(sorted(pending)))
            done.append(ready[0])
            del pending[ready[0]]
        return [by_name[n] for n in done]

    # ------------------------------------------------------------------ description
    @property
    def is_passive(self) -> bool:
        """True when no block exists (the plant can fly in one compiled call)."""
        return not self.blocks

    @property
    def acts_on_plant(self) -> bool:
        """Whether some block produces a plant input (fin deflections or a body force and moment)."""
        return any(issubclass(m, PLANT_INPUTS) for b in self.blocks for m in b.outputs.values())

    @property
    def expels_mass(self) -> bool:
        """Whether some block outputs :class:`~gncsim.gnc.messages.ExpelledMass` (gas thrown overboard)."""
        return any(issubclass(m, ExpelledMass) for b in self.blocks for m in b.outputs.values())

    def wiring(self) -> str:
        """The graph, one line per block in execution order: its rate, inputs with their sources, outputs."""
        lines = []
        for b in self.order:
            ins = [f"{c.input} <- {c.producer}.{c.output}" for c in self.connections if c.consumer == b.name]
            outs = []
            for port, mtype in b.outputs.items():
                users = [c.consumer for c in self.connections if c.producer == b.name and c.output == port]
                if issubclass(mtype, PLANT_INPUTS):
                    users.append(PLANT)
                outs.append(f"{port}: {mtype.__name__}" + "".join(f" -> {u}" for u in users))
            text = f"{b.name} ({getattr(b, 'kind', 'block')}) @ {b.rate_hz:g} Hz:"
            if ins:
                text += " " + ", ".join(ins) + ";"
            text += " -> " + ", ".join(outs) if outs else ""
            lines.append(text)
        return "\n".join(lines)

    # ------------------------------------------------------------------ running
    def start(self, n: int) -> "_LoopState":
        """Reset every block for a batch of ``n`` flights; the state the loop carries between samples."""
        for b in self.blocks:
            b.reset(n)
        self.records = {}
        self._released = {}
        schedules = {b.name: Schedule(b.rate_hz) for b in self.blocks}
        plan = []
        for b in self.order:
            wires = tuple((c.input, (c.producer, c.output)) for c in self.connections if c.consumer == b.name)
            plan.append(_Planned(b, schedules[b.name], wires))
        # the output ports whose messages act on the plant, by kind (what plant_inputs and expelled_mass sum)
        kinds = {mtype: frozenset((b.name, port) for b in self.blocks for port, m in b.outputs.items()
                                  if issubclass(m, mtype)) for mtype in PLANT_INPUTS}
        return _LoopState(schedules, {}, plan, list(schedules.values()),
                          kinds[FinDeflections] | kinds[BodyForceMoment], kinds[ExpelledMass])

    def next_time(self, state: "_LoopState") -> float:
        """The next sample instant of any block (kept by :meth:`step`, which has just read every schedule)."""
        nxt = state.next
        return min([s.next_time for s in state.timeline], default=np.inf) if nxt is None else nxt

    def runs_under_parachute(self) -> bool:
        """Whether a navigation block runs in the descent (its rate there, :func:`descent_rate`, is not 0).

        Sensors alone under the parachute feed nothing that is kept when no records are: the loop
        (:func:`gncsim.flight.simulation.simulate`) then ends a flight's flight software at its parachute.
        """
        return any(getattr(b, "kind", "") not in ("sensor", "controller", "actuator") and descent_rate(b) != 0.0
                   for b in self.blocks)

    def metrics(self, k: int) -> dict[str, float]:
        """Contract C1: every block's ``metrics(k)`` of flight ``k``, as ``{'<block name>.<key>': value}``.

        For a flight the loop has already let go (:meth:`release`), the values it had then.
        """
        frozen = self._released.get(k)
        if frozen is not None:
            return dict(frozen)
        out: dict[str, float] = {}
        for b in self.blocks:
            metrics = getattr(b, "metrics", None)
            if callable(metrics):
                for key, v in metrics(k).items():
                    out[f"{b.name}.{key}"] = float(v)
        return out

    def release(self, indices) -> None:
        """Flights ``indices`` leave the loop (flown to the end alone): keep their metrics as they are now.

        The blocks go on running for the whole batch, but what they do for these flights from now on is
        not theirs; so a flight's metrics do not depend on the other flights of its batch.
        """
        for k in indices:
            k = int(k)
            if k not in self._released:
                self._released[k] = self.metrics(k)

    def enter_descent(self, state: "_LoopState") -> None:
        """Every flight of the batch is under its parachute: every block runs at its descent rate from now on."""
        for item in state.plan:
            item.schedule.thin(descent_rate(item.block))
        state.next = None

    def step(self, state: "_LoopState", t: float, truth) -> bool:
        """Run every block due at ``t`` in order; returns whether any block ran.

        ``truth`` is the plant's :class:`~gncsim.flight.truth.PlantTruth` at ``t``
        (a callable returning it is accepted, so that it is computed only when
        a block is due). With :attr:`record` set, ``records["plant"]`` gets the
        truth of every instant some block ran.
        """
        due_before = t + 1e-9
        latest = state.latest
        record = self.record
        ran = False
        nxt = np.inf  # the next instant of any block, for next_time
        state.next = None  # (until this step is done)
        for item in state.plan:
            schedule = item.schedule
            due = schedule.next_time
            if due > due_before:
                if due < nxt:
                    nxt = due
                continue
            if not ran:
                ran = True
                if callable(truth):
                    truth = truth()
                latest[_TRUTH] = truth
                if record:
                    self.records.setdefault(PLANT, []).append((t, {"truth": truth}))
            if item.single_wire is None:
                out = item.step(t, {port: latest[key] for port, key in item.wires})
            else:
                port, key = item.single_wire
                out = item.step(t, {port: latest[key]})
            if item.check:  # (checked: the ports it returns are the ones it declares)
                item.validate(out)
                keys = item.keys
                for port, msg in out.items():
                    latest[keys[port]] = msg
            else:
                for port, key in item.outputs:
                    latest[key] = out[port]
            schedule.advance(t)
            if schedule.next_time < nxt:
                nxt = schedule.next_time
            if record:
                self.records.setdefault(item.name, []).append((t, dict(out)))
        state.next = nxt
        return ran

    def plant_inputs(self, state: "_LoopState", n: int, n_fins: int) -> tuple[np.ndarray, np.ndarray]:
        """Fin deflections ``(N, n_fins)`` and body force/moment ``(N, 6)``: the sums of the latest messages."""
        delta = np.zeros((n, max(n_fins, 1)))
        fm = np.zeros((n, 6))
        ports = state.force_ports
        for key, msg in state.latest.items():
            if key not in ports:
                continue
            producer = key[0]
            if isinstance(msg, FinDeflections):
                d = np.asarray(msg.delta, dtype=float)
                if d.shape != (n, n_fins):
                    raise RuntimeError(f"block {producer!r} produced fin deflections of shape {d.shape}; the plant "
                                       f"has {n} flight(s) and {n_fins} fin panel(s)")
                delta[:, :n_fins] += d
            elif isinstance(msg, BodyForceMoment):
                v = np.asarray(msg.values, dtype=float)
                if v.shape != (n, 6):
                    raise RuntimeError(f"block {producer!r} produced a force/moment of shape {v.shape}, "
                                       f"not ({n}, 6)")
                fm += v
        return delta, fm

    def expelled_mass(self, state: "_LoopState", n: int) -> np.ndarray:
        """Mass ``(N,)`` the actuators have expelled since the start (RCS gas), kg: the sum of the latest messages."""
        total = np.zeros(n)
        ports = state.mass_ports
        for key, msg in state.latest.items():
            if key in ports and isinstance(msg, ExpelledMass):
                total += np.asarray(msg.mass, dtype=float)
        return total


def _built_in(block) -> bool:
    """Whether ``block`` and its ``step`` are gncsim's own (a team's block, or a wrapped step, is not)."""
    step_module = getattr(block.step, "__module__", None) or ""
    return type(block).__module__.startswith("gncsim.") and step_module.startswith("gncsim.")


class _Planned:
    """One block of the loop's plan: its schedule, its input wires and how its outputs are checked and stored.

    A block's outputs are checked against what it declares (every port, each of its message type) at every
    call for a block from outside gncsim, and at its first call for gncsim's own blocks (they return the same
    ports and types at every call).
    """

    __slots__ = ("block", "name", "schedule", "wires", "single_wire", "declared", "keys", "outputs", "step", "check",
                 "_always")

    def __init__(self, block, schedule: Schedule, wires: tuple):
        self.block, self.name, self.schedule, self.wires = block, block.name, schedule, wires
        self.single_wire = wires[0] if len(wires) == 1 else None
        self.declared = dict(block.outputs)
        self.keys = {port: (block.name, port) for port in self.declared}
        self.outputs = tuple(self.keys.items())  # (port, key in the latest messages), in declared order
        self.step = block.step
        self._always = not _built_in(block)
        self.check = True

    def validate(self, out) -> None:
        """Raise RuntimeError, naming the block, if ``out`` misses a declared port or holds a wrong message."""
        b, declared = self.block, self.declared
        if not isinstance(out, dict):
            raise RuntimeError(f"{_kind(b)} {b.name!r} returned {type(out).__name__}, not a dict of its outputs "
                               f"{sorted(declared)}")
        if out.keys() != declared.keys():
            missing = set(declared) - set(out)
            if missing:
                raise RuntimeError(f"{_kind(b)} {b.name!r} did not produce its output(s) {sorted(missing)}")
        for port, msg in out.items():
            want = declared.get(port)
            if want is None or not isinstance(msg, want):
                raise RuntimeError(f"{_kind(b)} {b.name!r} returned {type(msg).__name__} on {port!r}; "
                                   f"it declares {getattr(want, '__name__', 'no such port')}")
        self.check = self._always


@dataclass
class _LoopState:
    schedules: dict[str, Schedule]
    latest: dict[tuple[str, str], Message]
    plan: list = field(default_factory=list)  # _Planned, in execution order
    timeline: list = field(default_factory=list)  # the schedules, for the next instant
    force_ports: frozenset = frozenset()  # (block, port) declaring fin deflections or a body force/moment
    mass_ports: frozenset = frozenset()  # (block, port) declaring expelled mass
    next: float | None = None  # the next instant of any block, as the last step left the schedules (None: unknown)


#: Rate under the parachute of a sensor or navigation block that does not set its own, Hz (on its own grid).
DESCENT_RATE_HZ = 10.0


def descent_rate(block) -> float:
    """A block's rate under the parachute, Hz (:attr:`gncsim.gnc.blocks.Block.descent_rate_hz`).

    A block that sets it gets it (0: it stops; its own rate or more, e.g. ``math.inf``: its own rate).
    Otherwise (None) a sensor or a navigation block runs at :data:`DESCENT_RATE_HZ` (every m-th sample of
    its own grid, so sensors and filter still sample together), and a controller or an actuator stops
    (nothing acts under a parachute).
    """
    rate = getattr(block, "descent_rate_hz", None)
    if rate is not None:
        return float(rate)
    if getattr(block, "kind", "") in ("controller", "actuator"):
        return 0.0
    return DESCENT_RATE_HZ


def _kind(block) -> str:
    return getattr(block, "kind", "block")


def _hint(mtype: type) -> str:
    from .messages import NavEstimate

    if mtype is NavEstimate:
        return " (add a navigation block, e.g. TruthNavigation, or navigation: {type: truth})"
    return ""
