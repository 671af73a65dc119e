"""Parameter sweeps: a one- or two-parameter grid through the Monte Carlo engine.

``gncsim sweep FILE --param PATH=START:STOP:COUNT [--param ...]`` flies the
nominal rocket at every point of the grid (the file's dispersions are not
applied, and every point uses the nominal turbulence seed, so outcomes change
only with the swept parameters). Parameters are the short names of
:mod:`.parameters` or rocket-file paths, with the same checks as Monte Carlo
dispersions; the points run as batches through :func:`.runner.run_batches`.

``COUNT`` is a whole number from 1 to :data:`~.options.MAX_SWEEP_COUNT`
(10,000) and the grid holds at most :data:`~.options.MAX_SWEEP_POINTS`
(100,000) points; ``START`` and ``STOP`` are finite. Both are checked before
any file is read.
"""

from __future__ import annotations

import itertools
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import GncsimInputError
from ..textfile import NUMBER_PATTERN
from .distributions import Fixed
from .options import MAX_SWEEP_COUNT, MAX_SWEEP_POINTS
from .runner import run_batches
from .store import columns_to_table
from .study import Study, load_study, make_study

__all__ = ["SweepAxis", "SweepResult", "parse_sweep_param", "check_grid", "run_sweep"]

_NUM = NUMBER_PATTERN
_RE = re.compile(rf"^\s*([^=\s]+)\s*=\s*({_NUM})\s*:\s*({_NUM})\s*:\s*({_NUM})\s*$")


@dataclass(frozen=True)
class SweepAxis:
    """One swept parameter: ``count`` values evenly spaced from ``start`` to ``stop`` (both included).

    Attributes
    ----------
    name : str
        A short name or rocket-file path (``environment.rail.elevation_deg``).
    start, stop : float
        First and last value, in the parameter's unit.
    count : int
        Number of values."""

    name: str
    start: float
    stop: float
    count: int

    @property
    def values(self) -> np.ndarray:
        """The grid values."""
        return np.linspace(self.start, self.stop, self.count)


def parse_sweep_param(text: str) -> SweepAxis:
    """Parse ``'environment.rail.elevation_deg=80:90:6'``.

    Parameters
    ----------
    text : str
        ``NAME=START:STOP:COUNT``.

    Returns
    -------
    SweepAxis

    Raises
    ------
    GncsimInputError
        If the text is malformed or a number is not finite.

    Examples
    --------
    >>> parse_sweep_param("environment.rail.elevation_deg=80:90:6").count
    6"""
    m = _RE.match(text)
    if not m:
        raise GncsimInputError(f"malformed sweep parameter {text!r}: write PATH=START:STOP:COUNT, "
                               "e.g. environment.rail.elevation_deg=80:90:6", field="--param")
    name, a, b, c = m.groups()
    if not re.fullmatch(r"\+?[0-9]+", c) or not 1 <= int(c) <= MAX_SWEEP_COUNT:
        raise GncsimInputError(f"sweep parameter {text!r}: COUNT must be a whole number from 1 to "
                               f"{MAX_SWEEP_COUNT:,}", field="--param")
    count = int(c)
    if not (math.isfinite(float(a)) and math.isfinite(float(b))):
        raise GncsimInputError(f"sweep parameter {text!r}: START and STOP must be finite numbers", field="--param")
    if count > 1 and float(a) == float(b):
        raise GncsimInputError(f"sweep parameter {text!r}: START equals STOP with COUNT > 1", field="--param")
    return SweepAxis(name, float(a), float(b), count)


def check_grid(axes: list[SweepAxis]) -> None:
    """Refuse more than two axes, or a grid of more than :data:`~.options.MAX_SWEEP_POINTS` points."""
    if not 1 <= len(axes) <= 2:
        raise GncsimInputError(f"a sweep takes one or two --param, got {len(axes)}", field="--param")
    points = math.prod(a.count for a in axes)
    if points > MAX_SWEEP_POINTS:
        raise GncsimInputError(f"the grid has {points:,} points: a sweep takes at most {MAX_SWEEP_POINTS:,}",
                               field="--param")


@dataclass
class SweepResult:
    """A finished sweep.

    Attributes
    ----------
    study : Study
        The rocket with the swept parameters as its (fixed) parameters.
    axes : list of SweepAxis
        With canonical names.
    table : pyarrow.Table
        One row per grid point (``sample`` is the point's index, the first axis varying slowest).
    """

    study: Study
    axes: list
    table: object

    def column(self, name: str) -> np.ndarray:
        """A column as a numpy array."""
        return self.table.column(name).to_numpy(zero_copy_only=False)

    def grid(self, outcome: str) -> np.ndarray:
        """``outcome`` on the grid, shape ``(count_1[, count_2])``."""
        return self.column(outcome).reshape([a.count for a in self.axes])


def run_sweep(source: str | Path | Study, axes: list[SweepAxis], *, workers: int | None = None,
              dask: str | None = None, progress: bool = False) -> SweepResult:
    """Fly the grid of ``axes`` (one or two) for a rocket file or Monte Carlo file.

    Parameters
    ----------
    source : str, Path or Study
        The rocket file (or Monte Carlo file, or a ready study) whose parameters are swept.
    axes : list of SweepAxis
        One or two axes; a two-axis sweep flies every pair of values.
    workers : int, optional
        Local worker processes (default: the usable cores).
    dask : str, optional
        A Dask scheduler address or ``"local"``.
    progress : bool
        Show a progress bar on stderr.

    Returns
    -------
    SweepResult
        The grid's outcomes, one row per grid point.

    Raises
    ------
    GncsimInputError
        For a bad file, an unknown parameter, a grid value the parameter cannot take, or more than two axes.
    """
    check_grid(axes)
    base = source if isinstance(source, Study) else load_study(source)
    study = make_study(base.loaded, {a.name: Fixed(float(a.start)) for a in axes}, model=base.model,
                       source=base.source, prefix=("--param",))
    axes = [SweepAxis(p.name, a.start, a.stop, a.count) for p, a in zip(study.parameters, axes)]
    if len({a.name for a in axes}) < len(axes):
        raise GncsimInputError("the two sweep parameters are the same parameter", field="--param")
    for p, a in zip(study.parameters, axes):
        for v in a.values:
            problem = Fixed(float(v)).check(p.parameter.interval, p.name)
            if problem:
                raise GncsimInputError(problem, field=f"--param {a.name}")
    values = np.array(list(itertools.product(*[a.values for a in axes])), dtype=float)
    n = values.shape[0]
    seeds = np.full(n, int(study.model.environment.wind.seed), dtype=np.int64)
    parts = []
    from .runner import _progress

    with _progress(progress) as bar:
        job = bar.add_task("Sweep", total=n, rate="")
        for idx, cols in run_batches(study, np.arange(n), values, seeds, workers=workers, dask=dask):
            parts.append(cols)
            bar.update(job, advance=len(idx))
    merged = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    order = np.argsort(merged["sample"], kind="stable")
    table = columns_to_table({k: v[order] for k, v in merged.items()})
    return SweepResult(study, axes, table)
