"""Scenario files (TOML) as validated pydantic models.

``load_scenario(path)`` reads a TOML file, picks the model by its ``kind`` field and validates it;
problems raise :class:`deorbit.errors.ScenarioError` naming every bad field and what is allowed.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from deorbit.errors import ScenarioError
from deorbit.scenario.orbit import OrbitScenario

_KINDS: dict[str, type[BaseModel]] = {"orbit": OrbitScenario}


def register_kind(kind: str, model: type[BaseModel]) -> None:
    _KINDS[kind] = model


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
    _ensure_kinds()
    kind = data.get("kind", "orbit")
    if kind not in _KINDS:
        raise ScenarioError(f"{source}: invalid kind: {kind!r}; allowed: {', '.join(sorted(_KINDS))}")
    try:
        return _KINDS[kind].model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(_format_errors(exc, source)) from None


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


def load_scenario(path: str | Path) -> BaseModel:
    """Reads and validates a scenario file."""
    _ensure_kinds()
    return scenario_from_dict(read_toml(path), source=str(path))


def _ensure_kinds() -> None:
    import deorbit.scenario.p1  # noqa: F401  (registers kind "p1")


__all__ = ["OrbitScenario", "load_scenario", "read_toml", "register_kind", "scenario_from_dict"]
