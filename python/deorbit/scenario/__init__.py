"""Scenario files (TOML) as validated pydantic models.

``load_scenario(path)`` reads a TOML file, picks the model of its ``kind`` from the simulation-kind registry
(:mod:`deorbit.sims`) and validates it; problems raise :class:`deorbit.errors.ScenarioError` naming every bad
field and what is allowed. The pydantic pieces shared by every kind are in :mod:`deorbit.scenario.base`; each
kind's model is in ``deorbit.sims.<kind>.scenario``.
"""

from __future__ import annotations

import tomllib
from collections.abc import Collection
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import BaseModel, ValidationError

from deorbit.errors import ScenarioError

if TYPE_CHECKING:
    from deorbit.sims.orbit.scenario import OrbitScenario
    from deorbit.sims.p1.scenario import P1Scenario

DEFAULT_KIND = "orbit"
"""The kind of a scenario file without a ``kind`` field."""


def _format_errors(exc: ValidationError, source: str) -> str:
    lines = [f"{source}: {exc.error_count()} problem(s)"]
    for err in exc.errors():
        loc = ".".join(str(p) for p in err["loc"]) or "(top level)"
        msg = err["msg"]
        if err["type"] == "extra_forbidden":
            msg = "unknown field (check the spelling; see the shipped scenarios for the allowed fields)"
        elif err["type"] == "missing":
            msg = "required field is missing"
        lines.append(f"  {loc}: {msg}")
    return "\n".join(lines)


def scenario_from_dict(data: dict[str, Any], source: str = "scenario") -> BaseModel:
    """Validates a scenario given as a dict (a parsed TOML file) with the model of its ``kind``."""
    from deorbit.sims.registry import find_kind, kind_names

    kind_name = data.get("kind", DEFAULT_KIND)
    kind = find_kind(kind_name) if isinstance(kind_name, str) else None
    if kind is None:
        raise ScenarioError(f"{source}: invalid kind: {kind_name!r}; allowed: {', '.join(kind_names())}")
    try:
        return kind.scenario_model.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(_format_errors(exc, source)) from None


def scenario_problems(data: dict[str, Any], source: str = "scenario") -> list[str]:
    """What is wrong with a scenario dict (an empty list if it validates)."""
    try:
        scenario_from_dict(data, source=source)
    except ScenarioError as exc:
        return [str(exc)]
    return []


def read_toml(path: str | Path) -> dict[str, Any]:
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as exc:
        raise ScenarioError(f"cannot read scenario file {p}: {exc.strerror}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{p}: not valid TOML: {exc}") from None


def load_scenario(
    path: str | Path, kinds: Collection[str] | None = None, purpose: str | None = None
) -> BaseModel:
    """Reads and validates a scenario file. With ``kinds``, a scenario of another kind is refused
    (``purpose`` names what needs those kinds, e.g. ``"floquet"``)."""
    scn = scenario_from_dict(read_toml(path), source=str(path))
    if kinds is not None and scn.kind not in kinds:
        needs = " or ".join(sorted(kinds))
        raise ScenarioError(
            f"{path}: invalid kind: {purpose or 'this'} needs a {needs} scenario, got {scn.kind!r}"
        )
    return scn


_MODELS = {"OrbitScenario": "deorbit.sims.orbit.scenario", "P1Scenario": "deorbit.sims.p1.scenario"}


def __getattr__(name: str) -> Any:  # each kind's model lives in its package; these names still work
    module = _MODELS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(module), name)


__all__ = [
    "DEFAULT_KIND",
    "OrbitScenario",
    "P1Scenario",
    "load_scenario",
    "read_toml",
    "scenario_from_dict",
    "scenario_problems",
]
