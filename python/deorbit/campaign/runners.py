"""Registries by scenario ``kind``: the simulation run for each sample, and optional input validators.

Runners are stored as dotted paths (``package.module:function``) so that a chunk of work names its runner by
text and every process or Dask worker imports it itself. A runner is
``runner(scenario: dict, seed: int) -> dict[str, float | int | bool | str | None]`` (flat metrics).
A validator is ``validator(scenario: dict) -> list[str] | None`` returning problems (or raising
:class:`CampaignError`); it runs in the main process on every run's dispersed scenario before any run starts.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any

from .errors import CampaignError

Metrics = dict[str, Any]
Runner = Callable[[dict[str, Any], int], Metrics]
Validator = Callable[[dict[str, Any]], Any]

_RUNNERS: dict[str, str] = {
    "p1": "deorbit.p1:run_for_campaign",
    "test_dummy": "deorbit.campaign._dummy:run",
}
_VALIDATORS: dict[str, list[str | Validator]] = {
    # every dispersed P1 scenario must pass the scenario schema (ranges, types) before any run starts
    "p1": ["deorbit.p1:validate_for_campaign"],
    "orbit": ["deorbit.p1:validate_for_campaign"],
}


def dotted_path_of(func: Callable[..., Any]) -> str:
    """``module:qualname`` of a module-level function, checked to resolve back to it."""
    path = f"{func.__module__}:{func.__qualname__}"
    if "<" in path or resolve(path) is not func:
        raise CampaignError(f"{func!r} is not a module-level function; register it by 'module:function'")
    return path


def resolve(path: str) -> Callable[..., Any]:
    """Import ``package.module:attr`` (or ``package.module.attr``) and return the attribute."""
    module_name, sep, attr = path.partition(":")
    if not sep:
        module_name, _, attr = path.rpartition(".")
    if not module_name or not attr:
        raise CampaignError(f"{path!r} is not a dotted path of the form 'package.module:function'")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise CampaignError(f"cannot import {module_name!r} for {path!r}: {exc}") from exc
    target: Any = module
    for part in attr.split("."):
        try:
            target = getattr(target, part)
        except AttributeError as exc:
            raise CampaignError(f"{module_name!r} has no attribute {attr!r} (from {path!r})") from exc
    if not callable(target):
        raise CampaignError(f"{path!r} is not callable")
    return target


def register_runner(kind: str, runner: str | Runner) -> None:
    """Map scenario ``kind`` to a runner, given as ``'module:function'`` or a module-level function."""
    if not isinstance(kind, str) or not kind:
        raise CampaignError("a runner kind must be a non-empty string")
    _RUNNERS[kind] = runner if isinstance(runner, str) else dotted_path_of(runner)


def runner_path(kind: str) -> str:
    """The dotted path registered for ``kind``."""
    try:
        return _RUNNERS[kind]
    except KeyError:
        known = ", ".join(sorted(_RUNNERS))
        raise CampaignError(
            f"no runner registered for scenario kind {kind!r} (known kinds: {known})"
        ) from None


def get_runner(kind: str) -> Runner:
    """The runner callable for ``kind`` (imported now)."""
    return resolve(runner_path(kind))


def register_validator(kind: str, validator: str | Validator) -> None:
    """Add an input validator for scenarios of ``kind`` (``'module:function'`` or a callable)."""
    if not isinstance(kind, str) or not kind:
        raise CampaignError("a validator kind must be a non-empty string")
    _VALIDATORS.setdefault(kind, []).append(validator)


def get_validators(kind: str) -> list[Validator]:
    """The validators registered for ``kind``, resolved to callables."""
    return [resolve(v) if isinstance(v, str) else v for v in _VALIDATORS.get(kind, [])]


def clear_validators(kind: str) -> None:
    """Remove every validator of ``kind``."""
    _VALIDATORS.pop(kind, None)


__all__ = [
    "clear_validators",
    "dotted_path_of",
    "get_runner",
    "get_validators",
    "register_runner",
    "register_validator",
    "resolve",
    "runner_path",
]
