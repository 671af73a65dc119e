"""OpenRocket's own stored simulations inside an .ork file.

Each ``<simulation>`` holds its launch conditions and, when it was run, a
``<databranch>`` whose ``types`` attribute names the columns (``Time``,
``Altitude``, ``Mass``, ``CG location``, ``CP location``, ``Stability margin
calibers``, ``Mach number``, ``Drag coefficient``, ``Thrust``, ...) and whose
``<datapoint>`` elements are the rows, plus the flight events.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .reader import OrkDocument

__all__ = ["StoredSimulation", "read_simulations", "select_simulation"]


@dataclass
class StoredSimulation:
    """One stored OpenRocket simulation.

    Attributes
    ----------
    index : int
        1-based position in the file (``--simulation N``).
    name : str
        Its name.
    conditions : dict
        Launch conditions: numbers by tag (``launchrodlength``, ``windaverage``, ...) and
        ``atmosphere`` (the model name).
    columns : dict
        Column name → array (empty if the simulation was never run).
    events : list of (time, type)
        The flight events of the data branch.
    summary : dict
        The ``<flightdata>`` attributes as numbers (``maxaltitude``, ``timetoapogee``, ...).
    """

    index: int
    name: str
    conditions: dict
    columns: dict = field(default_factory=dict)
    events: list = field(default_factory=list)
    summary: dict = field(default_factory=dict)
    optimum_altitude: float | None = None
    time_to_optimum: float | None = None
    config_id: str = ""
    line: int = 0

    def has(self, *names: str) -> bool:
        """Whether every named column is present."""
        return all(n in self.columns for n in names)

    def column(self, name: str) -> np.ndarray:
        """A column by name."""
        return self.columns[name]

    def event_time(self, kind: str) -> float | None:
        """Time of the first event of ``kind`` ('apogee', 'burnout', 'launchrod', ...)."""
        for t, k in self.events:
            if k == kind:
                return t
        return None


def _float(doc: OrkDocument, el, text: str, what: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise doc.error(f"{what} is not a number: {text!r}", el) from None


def read_simulations(doc: OrkDocument) -> list[StoredSimulation]:
    """Every stored simulation of ``doc``, in file order."""
    out = []
    sims = doc.root.find("simulations")
    for k, sim in enumerate(sims.findall("simulation") if sims is not None else [], start=1):
        cond = {}
        c = sim.find("conditions")
        config_id = ""
        if c is not None:
            for el in c:
                text = (el.text or "").strip()
                if el.tag == "wind":
                    cond["wind.model"] = el.get("model", "average")
                    levels = []
                    for sub in el:
                        if sub.tag == "windlevel":
                            try:
                                levels.append(tuple(float(sub.get(k)) for k in ("altitude", "speed", "direction",
                                                                                  "standarddeviation")))
                            except (TypeError, ValueError):
                                raise doc.error("a <windlevel> has a missing or non-numeric attribute", sub) from None
                        else:
                            cond["wind." + sub.tag] = _float(doc, sub, (sub.text or "").strip(), f"<{sub.tag}>")
                    cond["wind.levels"] = sorted(levels)
                elif el.tag == "atmosphere":
                    cond["atmosphere"] = el.get("model", "isa")
                    for sub in el:
                        cond["atmosphere." + sub.tag] = _float(doc, sub, (sub.text or "").strip(), f"<{sub.tag}>")
                elif el.tag == "configid":
                    config_id = text
                elif text:
                    try:
                        v = float(text)
                    except ValueError:
                        cond[el.tag] = text
                        continue
                    if not math.isfinite(v):
                        raise doc.error(f"launch condition <{el.tag}> is not finite", el)
                    cond[el.tag] = v
        s = StoredSimulation(k, (sim.findtext("name") or f"Simulation {k}").strip(), cond, config_id=config_id,
                             line=sim.line)
        fd = sim.find("flightdata")
        if fd is not None:
            for key, val in fd.attrib.items():
                try:
                    s.summary[key] = float(val)
                except ValueError:
                    pass
            branch = fd.find("databranch")
            if branch is not None:
                names = [n.strip() for n in branch.get("types", "").split(",")]
                rows = []
                for dp in branch.findall("datapoint"):
                    parts = (dp.text or "").split(",")
                    if len(parts) != len(names):
                        raise doc.error(f"a stored data point has {len(parts)} values for {len(names)} columns", dp)
                    rows.append([_float(doc, dp, p.strip(), "a stored data value") for p in parts])
                data = np.array(rows, dtype=float).reshape(-1, len(names))
                s.columns = {n: data[:, i] for i, n in enumerate(names)}
                for ev in branch.findall("event"):
                    s.events.append((_float(doc, ev, ev.get("time", ""), "an event time"), ev.get("type", "")))
                for attr, slot in (("optimumAltitude", "optimum_altitude"), ("timeToOptimumAltitude", "time_to_optimum")):
                    if branch.get(attr) is not None:
                        setattr(s, slot, _float(doc, branch, branch.get(attr), attr))
        out.append(s)
    return out


def select_simulation(doc: OrkDocument, simulations: list[StoredSimulation], index: int | None
                      ) -> StoredSimulation | None:
    """The simulation ``index`` (1-based), or the first one; ``None`` if the file stores none."""
    if index is None:
        return simulations[0] if simulations else None
    if not 1 <= index <= len(simulations):
        raise doc.error(f"--simulation {index}: the file stores {len(simulations)} simulation(s)", doc.root,
                        field="simulation")
    return simulations[index - 1]
