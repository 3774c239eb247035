"""The campaign side of the simulation-kind registry (:mod:`deorbit.sims.registry`): the runner of each
sample and the input validators of a scenario ``kind``.

Runners are dotted paths (``package.module:function``) so that a chunk of work names its runner by text and
every process or Dask worker imports it itself. A runner is
``runner(scenario: dict, seed: int) -> dict[str, float | int | bool | str | None]`` (flat metrics).
A validator is ``validator(scenario: dict) -> list[str] | None`` returning problems (or raising
:class:`CampaignError`); it runs in the main process on every run's dispersed scenario before any run starts.
A new kind is added with ``deorbit.sims.register_kind(SimKind(...))``; :func:`register_runner` and
:func:`register_validator` change a registered kind.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

from deorbit.sims import registry

from .errors import CampaignError

Metrics = dict[str, Any]
Runner = Callable[[dict[str, Any], int], Metrics]
Validator = Callable[[dict[str, Any]], Any]


def dotted_path_of(func: Callable[..., Any]) -> str:
    """``module:qualname`` of a module-level function, checked to resolve back to it."""
    path = f"{func.__module__}:{func.__qualname__}"
    if "<" in path or resolve(path) is not func:
        raise CampaignError(f"{func!r} is not a module-level function; register it by 'module:function'")
    return path


def resolve(path: str) -> Callable[..., Any]:
    """Import ``package.module:attr`` (or ``package.module.attr``) and return the attribute."""
    return registry.resolve(path, CampaignError)


def _registered(kind: str, what: str) -> registry.SimKind:
    if not isinstance(kind, str) or not kind:
        raise CampaignError(f"a {what} kind must be a non-empty string")
    found = registry.find_kind(kind)
    if found is None:
        raise CampaignError(
            f"scenario kind {kind!r} is not registered (known kinds: {', '.join(registry.kind_names())}); "
            "add it with deorbit.sims.register_kind(SimKind(...))"
        )
    return found


def register_runner(kind: str, runner: str | Runner) -> None:
    """Set the runner of the registered scenario ``kind`` (``'module:function'`` or a module-level function)."""
    found = _registered(kind, "runner")
    path = runner if isinstance(runner, str) else dotted_path_of(runner)
    registry.register_kind(dataclasses.replace(found, campaign_runner=path), replace=True)


def runner_path(kind: str) -> str:
    """The dotted path of the runner of ``kind``."""
    found = registry.find_kind(kind)
    if found is None or found.campaign_runner is None:
        known = ", ".join(k.name for k in sorted(registry.kinds(), key=lambda k: k.name) if k.campaign_runner)
        raise CampaignError(f"no runner registered for scenario kind {kind!r} (known kinds: {known})")
    return found.campaign_runner


def get_runner(kind: str) -> Runner:
    """The runner callable for ``kind`` (imported now)."""
    return resolve(runner_path(kind))


def register_validator(kind: str, validator: str | Validator) -> None:
    """Add an input validator to the registered scenario ``kind`` (``'module:function'`` or a callable)."""
    found = _registered(kind, "validator")
    validators = (*found.campaign_validators, validator)
    registry.register_kind(dataclasses.replace(found, campaign_validators=validators), replace=True)


def get_validators(kind: str) -> list[Validator]:
    """The validators of ``kind``, resolved to callables (none for an unregistered kind)."""
    found = registry.find_kind(kind)
    if found is None:
        return []
    return [resolve(v) if isinstance(v, str) else v for v in found.campaign_validators]


def clear_validators(kind: str) -> None:
    """Remove every validator of ``kind``."""
    found = registry.find_kind(kind)
    if found is not None:
        registry.register_kind(dataclasses.replace(found, campaign_validators=()), replace=True)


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
