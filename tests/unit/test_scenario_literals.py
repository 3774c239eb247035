"""Every allowed value of every enumerated (``Literal``) field of every shipped scenario kind runs.

The fields and their values are read from the kinds' pydantic models (recursively), so a value added to a
model is exercised without touching this file. Each case changes one field of the kind's first shipped
scenario and runs the kind's job for a short time (p1: 0.002 days, orbit: 0.01 days, p2: from 200 km,
mission: its first 0.02 days). The P2 sections a mission carries are the p2 kind's, exercised there (a short
mission never reaches its targeting).
"""

from __future__ import annotations

import importlib
import types
import typing
from pathlib import Path
from typing import Any, Literal

import pytest
from deorbit.scenario import read_toml, scenario_from_dict
from deorbit.sims.registry import BUILTIN_KINDS, SimKind
from pydantic import BaseModel

ROOT = Path(__file__).resolve().parents[2]
KINDS: list[SimKind] = [importlib.import_module(name).KIND for name in BUILTIN_KINDS]
DURATION_DAYS: dict[str, float | None] = {
    "p1": 0.002,
    "orbit": 0.01,
    "p2": None,
    "d3_faults": 0.002,
    "d3_attitude": 0.002,
    "mission": 0.02,
    "lifetime": 0.05,
    "compliance": 0.01,  # (max_years: no re-entry, the rules and files still made)
}
# p2 has no duration: its run lasts until re-entry, so it starts low (a few hours of lifetime)
SHORT_RUN: dict[str, dict[str, Any]] = {
    "p2": {
        "orbit.altitude_km": 200.0,
        "guidance.min_lifetime_days": 0.05,
        "guidance.step_hours": 1.0,
        "refresh.min_lifetime_days": 0.05,
    },
    "lifetime": {"runs": 1, "at": "2024-01-05T12:00:00Z"},  # one run, a short fit window
    "compliance": {"runs": 2},
}
# values that are valid only with companion fields (the model says so in a validator, not in the annotation)
COMPANIONS: dict[tuple[str, Any], dict[str, Any]] = {
    ("thruster.engine", "custom"): {"thruster.thrust_mN": 1.8, "thruster.isp_s": 1000.0},
    ("disposal", "none"): {"device_area_m2": None},
    ("disposal", "thrust"): {"device_area_m2": None, "thrust_time_days": 1.0},
    ("solve_for", "thrust-time"): {"device_area_m2": None, "disposal": "thrust"},
}


def literal_fields(model: type[BaseModel], prefix: str = "") -> list[tuple[str, tuple[Any, ...]]]:
    """(dotted path, allowed values) of every Literal field of ``model`` and of the models it contains."""
    found: list[tuple[str, tuple[Any, ...]]] = []
    for name, info in model.model_fields.items():
        path = f"{prefix}{name}"
        for part in _alternatives(info.annotation):
            if typing.get_origin(part) is Literal:
                found.append((path, typing.get_args(part)))
            elif isinstance(part, type) and issubclass(part, BaseModel):
                found.extend(literal_fields(part, f"{path}."))
    return found


def _alternatives(annotation: Any) -> tuple[Any, ...]:
    if typing.get_origin(annotation) in (typing.Union, types.UnionType):
        return typing.get_args(annotation)
    return (annotation,)


def _base_scenario(kind: SimKind) -> Path:
    for path in sorted((ROOT / "scenarios").rglob("*.toml")):
        if "montecarlo" not in path.name and read_toml(path).get("kind") == kind.name:
            return path
    raise AssertionError(f"no shipped scenario of kind {kind.name!r}")


def _set(data: dict[str, Any], path: str, value: Any) -> None:
    *tables, leaf = path.split(".")
    for key in tables:
        data = data.setdefault(key, {})
    data[leaf] = value


def _covered_elsewhere(kind: SimKind, path: str) -> bool:
    """A mission's P2 sections: their values run under the p2 kind."""
    if kind.name != "mission":
        return False
    from deorbit.sims.p2.scenario import P2Sections

    return path.split(".")[0] in P2Sections.model_fields


CASES = [
    pytest.param(kind, path, value, id=f"{kind.name}-{path}={value}")
    for kind in KINDS
    for path, values in literal_fields(kind.scenario_model)
    if not _covered_elsewhere(kind, path)
    for value in values
]


def test_the_walk_finds_the_enumerated_fields():
    # a guard on the introspection itself (not a list to keep in step): nested, optional and top-level
    # Literal fields are all found
    p1 = dict(literal_fields(next(k for k in KINDS if k.name == "p1").scenario_model))
    assert {"kind", "control.law", "environment.onboard_field", "output.format"} <= set(p1)
    assert "bdot" in p1["control.law"] and None not in p1["environment.onboard_field"]
    assert len(CASES) > 40


@pytest.mark.parametrize(("kind", "path", "value"), CASES)
def test_every_allowed_value_runs(kind: SimKind, path: str, value: Any, tmp_path: Path):
    source = _base_scenario(kind)
    data = read_toml(source)
    for short, short_value in SHORT_RUN.get(kind.name, {}).items():
        _set(data, short, short_value)
    _set(data, path, value)
    for companion, companion_value in COMPANIONS.get((path, value), {}).items():
        _set(data, companion, companion_value)
    scn = scenario_from_dict(data, source=f"{source.name} with {path} = {value!r}")
    summary = kind.run(
        scn,
        tmp_path,
        base_dir=str(source.parent),
        plots=False,
        progress=False,
        duration_days=DURATION_DAYS[kind.name],
    )
    assert summary["kind"] == kind.name
    written = [p.name for p in tmp_path.iterdir()]
    assert "summary.json" in written
    if hasattr(scn, "output"):  # (kinds without an output section write their own formats)
        assert any(name.endswith(f".{scn.output.format}") for name in written), written
