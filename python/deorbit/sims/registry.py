"""The one registry of simulation kinds.

A scenario file's ``kind`` names a :class:`SimKind`: its pydantic scenario model, the ``deorbit run`` job, the
campaign runner and validators, and the optional campaign-summary and histogram hooks. The built-in kinds are
packages under ``deorbit.sims`` whose ``__init__`` defines ``KIND``; they are imported on the first lookup, so
importing this module costs nothing. Plug-ins (and tests) add kinds with :func:`register_kind`.

Hooks are given as callables or as dotted paths ``"package.module:function"``, imported when first used (the
campaign runner is always a dotted path: every worker process imports it by name).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pydantic import BaseModel

from deorbit.errors import InputError

Hook = str | Callable[..., Any]

BUILTIN_KINDS = (
    "deorbit.sims.orbit",
    "deorbit.sims.p1",
    "deorbit.sims.p2",
    "deorbit.sims.d3_faults",
    "deorbit.sims.d3_attitude",
    "deorbit.sims.mission",
    "deorbit.lifetime",
    "deorbit.compliance",
)
"""Packages whose ``KIND`` is registered on the first lookup, in this order."""


DURATION_UNITS = frozenset({"days", "s", "years"})


@dataclass(frozen=True)
class DurationField:
    """Where a kind's scenario keeps its duration.

    * ``path``: the dotted field path (``simulation.duration_days``, ``max_years``, ...);
    * ``unit``: the field's unit, ``"days"``, ``"s"`` or ``"years"`` (Julian);
    * ``clears``: fields set to None with it (p2: the start altitude, computed from the lifetime);
    * ``at_least_days``: the override is raised to this (the shortest horizon the kind can run);
    * ``shortens_only``: the override only shortens the scenario's own duration (a horizon, not a span).
    """

    path: str
    unit: str = "days"
    clears: tuple[str, ...] = ()
    at_least_days: float = 0.0
    shortens_only: bool = False


@dataclass(frozen=True)
class SimKind:
    """Everything deorbit knows about one simulation kind.

    * ``job``: ``job(scn, out_dir, base_dir, fmt, plots, progress) -> summary dict`` runs a validated
      scenario and writes its files into ``out_dir`` (call it through :meth:`run`).
    * ``duration``: where the scenario keeps its duration (:class:`DurationField`), for ``--duration-days``;
      ``overrides``: the other command-line overrides the kind takes (``target_lat_deg`` ... -> dotted field
      path); both applied by :func:`deorbit.sims.overrides.with_overrides`, the one override path.
    * ``campaign_runner``: ``"module:function"`` of ``runner(scenario: dict, seed: int) -> dict`` (flat
      metrics of one dispersed run, no files); ``None``: the kind has no campaigns.
    * ``campaign_validators``: ``validator(scenario: dict) -> list[str] | None`` run on every dispersed
      scenario before any run starts (returning problems or raising ``CampaignError``).
    * ``campaign_summary``: ``summary(ok_table, summary, deadline_days) -> dict`` of kind-specific statistics
      over the successful runs (a ``pyarrow.Table``), stored under the kind's name in ``summarize``.
    * ``campaign_figures``: ``figures(campaign_dir) -> {summary key: file}`` draws the kind's own figures of
      a campaign directory for `deorbit campaign summary` (besides the histograms).
    * ``histograms_first``: metrics drawn first (in this order) by ``plot_histograms``; ``metric_labels``:
      axis labels of metrics (default: the metric's name).
    """

    name: str
    scenario_model: type[BaseModel]
    job: Hook
    campaign_runner: str | None = None
    campaign_validators: tuple[Hook, ...] = ()
    campaign_summary: Hook | None = None
    campaign_figures: Hook | None = None
    histograms_first: tuple[str, ...] = ()
    metric_labels: Mapping[str, str] = field(default_factory=dict)
    duration: DurationField | None = None
    overrides: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.duration is not None and self.duration.unit not in DURATION_UNITS:
            raise InputError(f"kind {self.name!r}: duration unit must be one of {sorted(DURATION_UNITS)}")
        if not isinstance(self.name, str) or not self.name:
            raise InputError("a simulation kind needs a non-empty string name")
        if not (isinstance(self.scenario_model, type) and issubclass(self.scenario_model, BaseModel)):
            raise InputError(f"kind {self.name!r}: scenario_model must be a pydantic model class")

    def run(
        self,
        scn: BaseModel,
        out_dir: str | Path,
        base_dir: str | None = None,
        fmt: str | None = None,
        plots: bool | None = None,
        progress: bool = True,
        duration_days: float | None = None,
    ) -> dict[str, Any]:
        """Runs the job of this kind on a validated scenario (with ``duration_days`` as its duration,
        checked like the file); returns its summary."""
        if duration_days is not None:
            from deorbit.sims.overrides import with_duration

            scn = with_duration(scn, duration_days)
        return load_hook(self.job)(
            scn,
            Path(out_dir),
            base_dir=base_dir,
            fmt=fmt,
            plots=plots,
            progress=progress,
        )

    def summary_hook(self) -> Callable[..., Any] | None:
        """The campaign-summary hook, imported (``None`` if the kind has none)."""
        return None if self.campaign_summary is None else load_hook(self.campaign_summary)


_KINDS: dict[str, SimKind] = {}
_builtins_loaded = False


def _registry() -> dict[str, SimKind]:
    global _builtins_loaded
    if not _builtins_loaded:
        _builtins_loaded = True  # first: a kind package may look kinds up while it is imported
        try:
            builtins = {}
            for module_name in BUILTIN_KINDS:
                kind = importlib.import_module(module_name).KIND
                builtins.setdefault(kind.name, kind)
        except BaseException:
            _builtins_loaded = False
            raise
        # built-ins first, in their order (one may already be here, looked up alone by find_kind)
        others = {k: v for k, v in _KINDS.items() if k not in builtins}
        _KINDS.clear()
        _KINDS.update(builtins)
        _KINDS.update(others)
    return _KINDS


def _builtin_alone(name: str) -> SimKind | None:
    """The built-in kind called ``name`` imported alone (its package is ``deorbit.sims.<name>``), before
    the whole registry is loaded: a run of one kind does not import every kind's scenario model."""
    module_name = f"deorbit.sims.{name}"
    if _builtins_loaded or module_name not in BUILTIN_KINDS:
        return None
    kind = importlib.import_module(module_name).KIND
    if kind.name != name:
        return None
    return _KINDS.setdefault(name, kind)


def register_kind(kind: SimKind, replace: bool = False) -> SimKind | None:
    """Adds ``kind`` (``replace=True``: also over an existing one of that name); returns the one replaced."""
    if not isinstance(kind, SimKind):
        raise InputError(f"register_kind takes a SimKind, got {type(kind).__name__}")
    kinds = _registry()
    previous = kinds.get(kind.name)
    if previous is not None and not replace:
        raise InputError(f"simulation kind {kind.name!r} is already registered (pass replace=True)")
    kinds[kind.name] = kind
    return previous


def unregister_kind(name: str) -> SimKind | None:
    """Removes the kind called ``name``; returns it (``None`` if there was none)."""
    return _registry().pop(name, None)


def find_kind(name: str) -> SimKind | None:
    """The kind called ``name``, or ``None``."""
    if not _builtins_loaded and name in _KINDS:
        return _KINDS[name]
    return _builtin_alone(name) or _registry().get(name)


def get_kind(name: str) -> SimKind:
    """The kind called ``name``; raises :class:`InputError` naming the known kinds."""
    kind = find_kind(name)
    if kind is None:
        raise InputError(f"invalid kind: {name!r}; allowed: {', '.join(kind_names())}")
    return kind


def kind_names() -> list[str]:
    """The registered kinds' names, sorted."""
    return sorted(_registry())


def kinds() -> tuple[SimKind, ...]:
    """Every registered kind (built-ins first, then in registration order)."""
    return tuple(_registry().values())


def resolve(path: str, error: type[Exception] = InputError) -> Callable[..., Any]:
    """Imports ``package.module:attr`` (or ``package.module.attr``) and returns the callable attribute."""
    module_name, sep, attr = path.partition(":")
    if not sep:
        module_name, _, attr = path.rpartition(".")
    if not module_name or not attr:
        raise error(f"{path!r} is not a dotted path of the form 'package.module:function'")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise error(f"cannot import {module_name!r} for {path!r}: {exc}") from exc
    target: Any = module
    for part in attr.split("."):
        try:
            target = getattr(target, part)
        except AttributeError as exc:
            raise error(f"{module_name!r} has no attribute {attr!r} (from {path!r})") from exc
    if not callable(target):
        raise error(f"{path!r} is not callable")
    return target


def load_hook(hook: Hook) -> Callable[..., Any]:
    """A hook given as a callable, or imported from its dotted path."""
    return resolve(hook) if isinstance(hook, str) else hook


__all__ = [
    "BUILTIN_KINDS",
    "DurationField",
    "Hook",
    "SimKind",
    "find_kind",
    "get_kind",
    "kind_names",
    "kinds",
    "load_hook",
    "register_kind",
    "resolve",
    "unregister_kind",
]
