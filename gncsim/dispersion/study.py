"""A study: one rocket, its nominal model and its resolved uncertain parameters.

:func:`load_study` reads a rocket file with a ``dispersions:`` section, or a
Monte Carlo file that names a rocket file (:mod:`gncsim.config.dispersions`), resolves every
parameter name (:mod:`.parameters`) and checks every distribution against
the quantity (:mod:`.distributions`). Every problem is a
:class:`~gncsim.errors.GncsimInputError` naming the file, line and field.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path

from pydantic import ValidationError

from ..build import build_model
from ..config.dispersions import DispersionsConfig, DistributionConfig, MonteCarloFile
from ..config.loader import LoadedRocket, format_path, line_of, load_rocket_file, read_yaml_file
from ..errors import GncsimInputError
from ..flight.model import FlightModel
from ..registry import RegistryError
from .distributions import Distribution, Gaussian, Uniform
from .parameters import ResolvedParameter, resolve_parameter
from .sampling import SAMPLERS
from .software import check_per_flight

__all__ = ["UncertainParameter", "Study", "load_study", "make_study", "make_distribution"]


@dataclass(frozen=True)
class UncertainParameter:
    """A resolved parameter with its distribution."""

    parameter: ResolvedParameter
    distribution: Distribution

    @property
    def name(self) -> str:
        """Canonical name (the results-table column)."""
        return self.parameter.name


@dataclass
class Study:
    """A rocket with its uncertainty.

    Attributes
    ----------
    source : Path
        The file the study came from (rocket file or Monte Carlo file).
    loaded : LoadedRocket
        The validated rocket file.
    model : FlightModel
        Its nominal model.
    parameters : tuple of UncertainParameter
        The dispersed parameters, in design-column order.
    sampling : {'lhs', 'random'}
        Design of the samples.
    samples, seed : int or None
        Defaults from the file for ``--n`` and ``--seed``.
    """

    source: Path
    loaded: LoadedRocket
    model: FlightModel
    parameters: tuple[UncertainParameter, ...]
    sampling: str = "lhs"
    samples: int | None = None
    seed: int | None = None
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    def __getstate__(self):
        state = self.__dict__.copy()
        state["_cache"] = {}
        return state

    @property
    def names(self) -> list[str]:
        """Column names of the parameters."""
        return [p.name for p in self.parameters]

    def fingerprint(self) -> str:
        """A hash of the rocket and the uncertainty (a resumed run must match it)."""
        payload = {
            "rocket": self.loaded.config.model_dump(mode="json", exclude={"dispersions"}),
            "parameters": [[p.name, p.distribution.to_dict()] for p in self.parameters],
            "sampling": self.sampling,
        }
        return hashlib.sha256(json.dumps(payload, sort_keys=True, default=str).encode()).hexdigest()[:16]


def make_distribution(cfg: DistributionConfig, p: ResolvedParameter, where: dict) -> Distribution:
    """The :class:`Distribution` of ``cfg`` for parameter ``p``, checked against its valid values."""
    if cfg.uniform is not None:
        dist: Distribution = Uniform(float(cfg.uniform[0]), float(cfg.uniform[1]))
    else:
        mean = cfg.mean if cfg.mean is not None else p.nominal
        if mean is None:
            raise GncsimInputError(f"{p.name} has no value in the rocket file: give the gaussian's mean",
                                   **where)
        dist = Gaussian(float(mean), float(cfg.gaussian))
    problem = dist.check(p.interval, p.name)
    if problem:
        raise GncsimInputError(problem, **where)
    return dist


def make_study(loaded: LoadedRocket, parameters: dict, *, model: FlightModel | None = None, sampling: str = "lhs",
               source: Path | None = None, samples: int | None = None, seed: int | None = None,
               lines: dict | None = None, prefix: tuple = ("dispersions", "parameters")) -> Study:
    """A :class:`Study` from a loaded rocket and ``{name: DistributionConfig | dict | Distribution}``.

    Parameters
    ----------
    loaded : LoadedRocket
        The rocket file.
    parameters : dict
        Name → distribution (a :class:`DistributionConfig`, its dict form, or a ready
        :class:`Distribution`, which is checked too).
    model : FlightModel, optional
        The nominal model (built from ``loaded`` if omitted).
    sampling : str
        A sampler of :data:`gncsim.dispersion.sampling.SAMPLERS` (``lhs`` or ``random``).
    source : Path, optional
        File the uncertainty was written in (default: the rocket file), for error messages.
    samples, seed : int, optional
        Defaults for the run.
    lines : dict, optional
        Line numbers of ``source`` by key path.
    prefix : tuple
        Key path of the parameters mapping inside ``source``.

    Returns
    -------
    Study
        The rocket with its resolved, checked uncertain parameters.
    """
    model = model if model is not None else build_model(loaded)
    source = Path(source) if source is not None else loaded.path
    lines = lines if lines is not None else {}
    out: list[UncertainParameter] = []
    seen: dict[str, str] = {}
    places: dict[str, dict] = {}
    for name, spec in parameters.items():
        key = prefix + (name,)
        where = {"file": source, "line": line_of(lines, key), "field": format_path(key)}
        p = resolve_parameter(name, loaded, model, where=where)
        places[p.name] = where
        if p.name in seen:
            raise GncsimInputError(f"{name!r} is the same parameter as {seen[p.name]!r}; give it once", **where)
        seen[p.name] = name
        if isinstance(spec, Distribution):
            problem = spec.check(p.interval, p.name)
            if problem:
                raise GncsimInputError(problem, **where)
            dist = spec
        else:
            if isinstance(spec, dict):
                try:
                    spec = DistributionConfig.model_validate(spec)
                except ValidationError as exc:
                    raise GncsimInputError(_pyd_message(exc), **where) from None
            dist = make_distribution(spec, p, where)
        out.append(UncertainParameter(p, dist))
    if "wet_mass" in seen and "dry_mass" in seen:
        key = prefix + (seen["dry_mass"],)
        raise GncsimInputError("disperse wet_mass or dry_mass, not both: the other follows from the propellant mass, "
                               "which follows the impulse (paper section VII)", file=source,
                               line=line_of(lines, key), field=format_path(key))
    try:
        SAMPLERS.get(sampling)
    except RegistryError as exc:
        raise GncsimInputError(str(exc), file=source, field="dispersions.sampling") from None
    study = Study(source, loaded, model, tuple(out), sampling, samples, seed)
    check_per_flight(study, places)
    return study


def _pyd_message(exc: ValidationError) -> str:
    err = exc.errors()[0]
    if err["type"] == "extra_forbidden":
        return f"unknown key {err['loc'][-1]!r} (a distribution is {{uniform: [low, high]}} or {{gaussian: 3sigma, mean: m}})"
    msg = err["msg"]
    return msg.removeprefix("Value error, ")


def _validate(model_cls, data, path: Path, lines: dict, prefix: tuple):
    try:
        return model_cls.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = prefix + tuple(p for p in err["loc"] if not (isinstance(p, str) and p.startswith("function-")))
        raise GncsimInputError(_pyd_message(exc), file=path, line=line_of(lines, loc), field=format_path(loc)) from None


def _load_rocket_and_section(path: Path) -> tuple[LoadedRocket, dict | None, dict]:
    """The rocket file without its ``dispersions`` section, and that section's raw data and line numbers."""
    data, lines = read_yaml_file(path, "rocket file")
    section = data.get("dispersions") if isinstance(data, dict) else None
    loaded = load_rocket_file(path)
    return loaded, section, lines


def load_study(path: str | Path) -> Study:
    """Read a rocket file with ``dispersions:`` or a Monte Carlo file into a :class:`Study`.

    Parameters
    ----------
    path : str or Path
        A rocket file with a ``dispersions:`` section, or a Monte Carlo file naming a rocket file.

    Returns
    -------
    Study
        The rocket, its nominal model and the resolved uncertain parameters.

    Raises
    ------
    GncsimInputError
        For any problem in either file, naming the file, line and field.
    """
    path = Path(path)
    data, lines = read_yaml_file(path, "Monte Carlo file")
    if isinstance(data, dict) and "rocket" in data and "body" not in data:
        mc = _validate(MonteCarloFile, data, path, lines, ())
        rocket_path = Path(mc.rocket)
        if not rocket_path.is_absolute():
            rocket_path = path.parent / rocket_path
        if not rocket_path.is_file():
            raise GncsimInputError(f"rocket file not found: {rocket_path}", file=path, line=line_of(lines, ("rocket",)),
                                   field="rocket")
        loaded, _, _ = _load_rocket_and_section(rocket_path)
        disp = mc.dispersions
        return make_study(loaded, dict(disp.parameters), sampling=disp.sampling, source=path, samples=mc.samples,
                          seed=mc.seed, lines=lines)
    loaded, section, rlines = _load_rocket_and_section(path)
    if section is None:
        disp = DispersionsConfig()
    else:
        disp = _validate(DispersionsConfig, section, path, rlines, ("dispersions",))
    return make_study(loaded, dict(disp.parameters), sampling=disp.sampling, source=path, lines=rlines)
