"""Scenario files (TOML) as validated pydantic models.

``load_scenario(path)`` reads a TOML file, picks the model of its ``kind`` from the simulation-kind registry
(:mod:`deorbit.sims`) and validates it; problems raise :class:`deorbit.errors.ScenarioError` naming every bad
field and what is allowed. The pydantic pieces shared by every kind are in :mod:`deorbit.scenario.base`; each
kind's model is in ``deorbit.sims.<kind>.scenario``.
"""

from __future__ import annotations

import re
import tomllib
from collections.abc import Collection
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import BaseModel, ValidationError

from deorbit.errors import ScenarioError
from deorbit.scenario.base import FIELD_ERROR

if TYPE_CHECKING:
    from deorbit.sims.orbit.scenario import OrbitScenario
    from deorbit.sims.p1.scenario import P1Scenario

DEFAULT_KIND = "orbit"
"""The kind of a scenario file without a ``kind`` field."""


_UNITS = (  # field-name suffix -> unit, longest first
    ("_deg_s", "deg/s"),
    ("_rad_s", "rad/s"),
    ("_bit_s", "bit/s"),
    ("_per_sqrt_s", "1/sqrt(s)"),
    ("_W_m2", "W/m^2"),
    ("_m2_kg", "m^2/kg"),
    ("_N_m", "N m"),
    ("_MHz", "MHz"),
    ("_Hz", "Hz"),
    ("_dBi", "dBi"),
    ("_dB", "dB"),
    ("_Wh", "Wh"),
    ("_mW", "mW"),
    ("_mA", "mA"),
    ("_uT", "uT"),
    ("_percent", "%"),
    ("_minutes", "min"),
    ("_hours", "h"),
    ("_W", "W"),
    ("_V", "V"),
    ("_K", "K"),
    ("_A", "A"),
    ("_m_s", "m/s"),
    ("_A_m2", "A m^2"),
    ("_kg_m2", "kg m^2"),
    ("_m2", "m^2"),
    ("_days", "days"),
    ("_deg", "deg"),
    ("_rad", "rad"),
    ("_km", "km"),
    ("_kg", "kg"),
    ("_nT", "nT"),
    ("_mN", "mN"),
    ("_h", "h"),
    ("_s", "s"),
    ("_m", "m"),
)
_BOUNDS = {
    "greater_than": ("gt", ">"),
    "greater_than_equal": ("ge", ">="),
    "less_than": ("lt", "<"),
    "less_than_equal": ("le", "<="),
}


def unit_of(name: str) -> str:
    """The unit a field's name carries (``altitude_km`` -> ``km``), or ``""``."""
    for suffix, unit in _UNITS:
        if name.endswith(suffix):
            return unit
    return ""


def _number(x: Any) -> str:
    if isinstance(x, float) and x.is_integer() and abs(x) < 1e16:
        return str(int(x))
    return str(x)


def _got(value: Any) -> str:
    if isinstance(value, bool):
        return f", got {str(value).lower()}"
    if isinstance(value, (int, float)):
        return f", got {_number(value)}"
    if isinstance(value, str) and len(value) <= 40:
        return f", got {value!r}"
    return ""


def error_message(err: dict[str, Any], field: str) -> str:
    """One pydantic error in the user's words: the bound and the unit of ``field``."""
    kind, ctx = err["type"], err.get("ctx") or {}
    value = err.get("input")
    unit = unit_of(field)
    if kind == "extra_forbidden":
        return "unknown field (check the spelling; see the shipped scenarios for the allowed fields)"
    if kind == "missing":
        return "required field is missing"
    if kind in _BOUNDS:
        key, op = _BOUNDS[kind]
        return f"must be {op} {_number(ctx.get(key))}{' ' + unit if unit else ''}{_got(value)}"
    if kind == "finite_number":
        return f"must be finite{_got(value)}"
    if kind in ("float_type", "int_type", "float_parsing", "int_parsing"):
        what = "a whole number" if kind.startswith("int") else "a number"
        return f"must be {what}{_got(value)}"
    if kind == "int_from_float":
        return f"must be a whole number{_got(value)}"
    if kind == "literal_error":
        return f"must be one of {ctx.get('expected')}{_got(value)}"
    if kind in ("too_short", "too_long"):
        n = ctx.get("min_length") if kind == "too_short" else ctx.get("max_length")
        return f"must have {n} items, got {ctx.get('actual_length')}"
    msg = err["msg"]
    return msg.removeprefix("Value error, ")


def format_errors(exc: ValidationError, source: str) -> str:
    """A validation error as ``"<source>: N problem(s)"`` and one indented line per bad field."""
    lines = [f"{source}: {exc.error_count()} problem(s)"]
    for err in exc.errors():
        loc = [str(p) for p in err["loc"]]
        if err["type"] == FIELD_ERROR:  # a model check naming one of its fields
            loc.append(str(err["ctx"]["field"]))
            msg = str(err["ctx"]["message"])
        else:
            field = next((p for p in reversed(loc) if not p.isdigit()), "")
            msg = error_message(err, field)
        lines.append(f"  {'.'.join(loc) or '(top level)'}: {msg}")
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
        raise ScenarioError(format_errors(exc, source)) from None


def flag_errors(exc: ValidationError, flags: dict[str, str]) -> list[str] | None:
    """The errors as ``"<flag> <message>"`` when every one is at a field set by a command-line flag."""
    out = []
    for err in exc.errors():
        loc = [str(p) for p in err["loc"]]
        if err["type"] == FIELD_ERROR:
            loc.append(str(err["ctx"]["field"]))
            msg = str(err["ctx"]["message"])
        else:
            field = next((p for p in reversed(loc) if not p.isdigit()), "")
            msg = error_message(err, field)
        path = ".".join(loc)
        flag = flags.get(path) or next((f for k, f in flags.items() if path.startswith(k + ".")), None)
        if flag is None:
            return None
        if err["type"] == FIELD_ERROR:  # a sentence of its own, naming fields: name the flags instead
            for key in sorted((k for k in flags if "." in k), key=len, reverse=True):
                for name in {key, key.rsplit(".", 1)[-1]}:
                    msg = re.sub(rf"(?<![\w.-]){re.escape(name)}(?![\w])", flags[key], msg)
            out.append(f"invalid {flag}: {msg}")
        else:
            out.append(f"{flag} {msg}")
    return out


def with_updates(
    scn: BaseModel,
    updates: dict[str, Any],
    flags: dict[str, str] | None = None,
    source: str = "scenario",
) -> BaseModel:
    """The scenario with the values at the dotted paths of ``updates`` replaced, validated like a file
    (so an override from the command line cannot pass a limit the file could not). ``flags`` maps a
    dotted path to the command-line flag that set it, for the message."""
    data = scn.model_dump(mode="python")
    for path, value in updates.items():
        node = data
        *parents, leaf = path.split(".")
        for key in parents:
            node = node[key]
        node[leaf] = value
    try:
        return type(scn).model_validate(data)
    except ValidationError as exc:
        lines = flag_errors(exc, flags or {})
        if lines is not None:
            raise ScenarioError("; ".join(lines)) from None
        given = ", ".join(f"{(flags or {}).get(k, k)} {_number(v)}" for k, v in updates.items())
        problems = format_errors(exc, source).splitlines()[1:]
        if len(problems) == 1:  # the new value broke a check of another field: one line naming both
            raise ScenarioError(f"invalid {given}: {problems[0].strip()}") from None
        raise ScenarioError(format_errors(exc, f"{source} with {given}")) from None


def scenario_problems(data: dict[str, Any], source: str = "scenario") -> list[str]:
    """What is wrong with a scenario dict (an empty list if it validates)."""
    try:
        scenario_from_dict(data, source=source)
    except ScenarioError as exc:
        return [str(exc)]
    return []


def read_text(path: str | Path, what: str = "file") -> str:
    """The UTF-8 text of a user's file, its size bounded first (:mod:`deorbit._input`); a missing,
    unreadable, oversized or binary file raises :class:`ScenarioError` naming it."""
    from deorbit._input import read_bounded_text

    return read_bounded_text(path, what, error=ScenarioError)


def read_toml(path: str | Path) -> dict[str, Any]:
    p = Path(path)
    text = read_text(p, "scenario file")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{p}: not valid TOML: {exc}") from None
    except RecursionError:
        raise ScenarioError(f"{p}: not valid TOML: arrays or tables nested too deeply") from None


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
    "flag_errors",
    "format_errors",
    "load_scenario",
    "read_text",
    "read_toml",
    "scenario_from_dict",
    "scenario_problems",
    "with_updates",
]
