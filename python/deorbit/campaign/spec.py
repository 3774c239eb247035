"""The campaign TOML file: pydantic models, loading and validation against the base scenario.

See ``docs/campaigns.md`` for the file format. Everything that can be checked without running a simulation
is checked here or in :mod:`deorbit.campaign.physical`, so a bad campaign is refused before any run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from .errors import CampaignError
from .paths import ParameterPath, PathError

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]

Apply = Literal["additive", "multiplicative", "replace"]
Scalar = bool | int | float | str

MAX_RUNS = 1_000_000
"""The most runs one campaign may have. Every run's dispersed inputs are checked before the first run (about
1-2 ms each), every run's result row is kept and the summary reads them all at once: past a million runs these
take hours and gigabytes; split a larger study into campaigns with different seeds."""
MAX_CHUNK_SIZE = 10_000
"""The most runs per chunk: a chunk is held in a worker's memory and is lost whole if its worker dies."""
MAX_SEED = (1 << 63) - 1  # a 64-bit signed TOML integer
_STRICT = ConfigDict(extra="forbid", frozen=True, strict=True)  # no bool/str -> number coercion


class _DispersionBase(BaseModel):
    model_config = _STRICT

    path: str = Field(description="dotted path of the dispersed field in the base scenario")
    apply: Apply | None = Field(None, description="how the draw δ changes the nominal value x")
    scale: float = Field(1.0, description="the draw is multiplied by scale before it is applied")
    per_axis: bool = Field(False, description="independent draws for each element of a list field")
    label: str | None = Field(None, description="free text, e.g. the paper's symbol")

    @field_validator("path")
    @classmethod
    def _parse_path(cls, value: str) -> str:
        ParameterPath.parse(value)
        return value.strip()

    @field_validator("scale")
    @classmethod
    def _finite_scale(cls, value: float) -> float:
        if not math.isfinite(value) or value == 0.0:
            raise ValueError("scale must be a finite non-zero number")
        return value

    @model_validator(mode="after")
    def _apply_given(self) -> _DispersionBase:
        if self.apply is None:
            raise ValueError("apply is required: one of 'additive', 'multiplicative', 'replace'")
        return self

    @property
    def parameter_path(self) -> ParameterPath:
        return ParameterPath.parse(self.path)


def _finite(name: str, value: float) -> None:
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value}")


class Uniform(_DispersionBase):
    """δ ~ U[low, high]."""

    distribution: Literal["uniform"]
    low: float
    high: float

    @model_validator(mode="after")
    def _range(self) -> Uniform:
        _finite("low", self.low)
        _finite("high", self.high)
        if not self.low < self.high:
            raise ValueError(f"uniform needs low < high, got low={self.low}, high={self.high}")
        return self


class Normal(_DispersionBase):
    """δ ~ N(mean, std²)."""

    distribution: Literal["normal"]
    mean: float
    std: float

    @model_validator(mode="after")
    def _params(self) -> Normal:
        _finite("mean", self.mean)
        _finite("std", self.std)
        if not self.std > 0.0:
            raise ValueError(f"normal needs std > 0, got {self.std}")
        return self


MAX_TRUNCATION_STD = 30.0
"""The farthest a truncated normal's interval may lie from its mean, in standard deviations (the normal's
tail probability, 5e-198 there, still has full precision; beyond about 37 std it underflows)."""


class TruncatedNormal(_DispersionBase):
    """δ ~ N(mean, std²) restricted to [low, high]."""

    distribution: Literal["truncated_normal"]
    mean: float
    std: float
    low: float
    high: float

    @model_validator(mode="after")
    def _params(self) -> TruncatedNormal:
        for name in ("mean", "std", "low", "high"):
            _finite(name, getattr(self, name))
        if not self.std > 0.0:
            raise ValueError(f"truncated_normal needs std > 0, got {self.std}")
        if not self.low < self.high:
            raise ValueError(f"truncated_normal needs low < high, got low={self.low}, high={self.high}")
        gap = max(self.low - self.mean, self.mean - self.high, 0.0) / self.std
        if gap > MAX_TRUNCATION_STD:
            raise ValueError(
                f"truncated_normal's [low, high] = [{self.low:g}, {self.high:g}] lies {gap:.3g} std from the "
                f"mean {self.mean:g}; at most {MAX_TRUNCATION_STD:g} std (farther, the normal's probability "
                "underflows and every draw would be the nearer bound): use a uniform over [low, high]"
            )
        return self


class Choice(_DispersionBase):
    """δ is one of ``values`` (equally likely, or with relative ``weights``)."""

    distribution: Literal["choice"]
    values: list[Scalar] = Field(min_length=1)
    weights: list[float] | None = None

    @model_validator(mode="after")
    def _params(self) -> Choice:
        if self.weights is not None:
            if len(self.weights) != len(self.values):
                raise ValueError(f"choice has {len(self.values)} values but {len(self.weights)} weights")
            if any(not math.isfinite(w) or w < 0.0 for w in self.weights) or sum(self.weights) <= 0.0:
                raise ValueError("choice weights must be finite, >= 0, and not all zero")
        numeric = all(_is_number(v) for v in self.values)
        if not numeric and self.apply != "replace":
            raise ValueError("choice among non-numeric values needs apply = 'replace'")
        if any(isinstance(v, float) and not math.isfinite(v) for v in self.values):
            raise ValueError("choice values must be finite")
        return self

    @property
    def numeric(self) -> bool:
        return all(_is_number(v) for v in self.values)


class RandomQuaternion(_DispersionBase):
    """A unit quaternion uniform on SO(3) (Shoemake's method) replaces a 4-element list field."""

    distribution: Literal["random_quaternion"]
    apply: Apply | None = "replace"

    @model_validator(mode="after")
    def _params(self) -> RandomQuaternion:
        if self.apply != "replace":
            raise ValueError("random_quaternion only supports apply = 'replace'")
        if self.per_axis:
            raise ValueError("random_quaternion draws the whole quaternion; per_axis does not apply")
        if self.scale != 1.0:
            raise ValueError("random_quaternion does not take a scale")
        return self


Dispersion = Annotated[
    Uniform | Normal | TruncatedNormal | Choice | RandomQuaternion, Field(discriminator="distribution")
]


class Checks(BaseModel):
    """Policies of the up-front physical checks."""

    model_config = _STRICT

    extremes: Literal["error", "warn"] = Field(
        "error",
        description="what a non-physical corner of the dispersion ranges does: refuse the campaign or warn "
        "(each run's actual draw is always checked, and refused if non-physical)",
    )


class CampaignFile(BaseModel):
    """The campaign TOML file as written."""

    model_config = _STRICT

    base: str = Field(description="base scenario TOML, relative to the campaign file")
    runs: int = Field(ge=1, description=f"number of Monte Carlo runs (1 to {MAX_RUNS:,})")
    seed: int = Field(ge=0, le=MAX_SEED, description="campaign seed; run i's seed derives from (seed, i)")
    description: str = ""
    chunk_size: int | None = Field(
        None, ge=1, description=f"runs per persisted chunk, 1 to {MAX_CHUNK_SIZE:,} (default: automatic)"
    )
    checks: Checks = Checks()
    overrides: dict[str, Any] = Field(
        default_factory=dict,
        description="fixed values set in the base scenario before dispersing, by dotted path; the parent "
        "table must exist (e.g. a nominal attitude.quaternion that a random_quaternion draw then replaces)",
    )
    dispersion: list[Dispersion] = Field(default_factory=list)

    @field_validator("runs")
    @classmethod
    def _bounded_runs(cls, value: int) -> int:
        return check_runs(value)

    @field_validator("chunk_size")
    @classmethod
    def _bounded_chunk(cls, value: int | None) -> int | None:
        if value is not None and value > MAX_CHUNK_SIZE:
            raise ValueError(
                f"at most {MAX_CHUNK_SIZE:,} runs per chunk (a chunk is held in memory and lost whole if its "
                f"worker dies), got {value:,}"
            )
        return value

    @field_validator("overrides")
    @classmethod
    def _finite_overrides(cls, value: dict[str, Any]) -> dict[str, Any]:
        for key, item in value.items():
            found = _non_finite(item)
            if found is not None:
                raise ValueError(f"{key!r}{found[0]} must be finite, got {found[1]}")
        return value


def check_runs(value: int) -> int:
    """``value`` if it is an allowed run count, else ``ValueError`` saying why."""
    if value > MAX_RUNS:
        raise ValueError(
            f"at most {MAX_RUNS:,} runs per campaign, got {value:,}: every run's inputs are checked before "
            "the first run and every result is kept; split a larger study into campaigns with different seeds"
        )
    return value


def _non_finite(value: Any, where: str = "") -> tuple[str, float] | None:
    """The position (``""``, ``"[2]"``, ``".x"``) and value of the first NaN or infinity in ``value``."""
    if isinstance(value, float) and not math.isfinite(value):
        return where, value
    items = enumerate(value) if isinstance(value, list) else value.items() if isinstance(value, dict) else ()
    for key, item in items:
        found = _non_finite(item, f"{where}[{key}]" if isinstance(key, int) else f"{where}.{key}")
        if found is not None:
            return found
    return None


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


@dataclass(frozen=True)
class PlannedDispersion:
    """One dispersion, validated against the base scenario: its position, parsed path and field shape."""

    index: int
    path: ParameterPath
    spec: Uniform | Normal | TruncatedNormal | Choice | RandomQuaternion
    length: int | None  # None: scalar field; n: list field of n numbers

    def describe(self) -> str:
        label = f" ({self.spec.label})" if self.spec.label else ""
        return f"dispersion[{self.index}] '{self.path}'{label}"


@dataclass(frozen=True)
class CampaignSpec:
    """A validated campaign: the file, the base scenario, and the dispersions resolved against it."""

    file: CampaignFile
    campaign_text: str
    base_text: str
    base: dict[str, Any]
    kind: str
    plan: tuple[PlannedDispersion, ...]
    campaign_path: str | None = None

    @property
    def runs(self) -> int:
        return self.file.runs

    @property
    def seed(self) -> int:
        return self.file.seed

    @classmethod
    def from_texts(cls, campaign_text: str, base_text: str, campaign_path: str | None = None) -> CampaignSpec:
        """Validate a campaign given the text of the campaign file and of its base scenario."""
        where = campaign_path or "<campaign>"
        raw = _parse_toml(campaign_text, f"campaign file {where}")
        file = _validate_file(raw, where)
        base = _parse_toml(base_text, f"base scenario {file.base!r}")
        kind = base.get("kind")
        if not isinstance(kind, str) or not kind:
            raise CampaignError(
                f"base scenario {file.base!r} needs a top-level string field 'kind' (e.g. kind = \"p1\") "
                "that selects the simulation run for each sample"
            )
        _apply_overrides(base, file.overrides, file.base)
        if file.overrides:
            _check_overridden(base, file.overrides, file.base)
        plan = tuple(_plan(i, d, base) for i, d in enumerate(file.dispersion))
        seen: dict[ParameterPath, PlannedDispersion] = {}
        for item in plan:
            for other_path, other in seen.items():
                if item.path.startswith(other_path) or other_path.startswith(item.path):
                    raise CampaignError(
                        f"{item.describe()} overlaps {other.describe()}: each field may be dispersed once"
                    )
            seen[item.path] = item
        return cls(file, campaign_text, base_text, base, kind, plan, campaign_path)


def _check_overridden(base: dict[str, Any], overrides: dict[str, Any], base_name: str) -> None:
    """The base scenario with the overrides applied, validated as a scenario file: an override is checked
    even where a dispersion then replaces it."""
    from deorbit.scenario import scenario_problems

    problems = scenario_problems(base, source=f"base scenario {base_name!r}")
    if problems:
        given = ", ".join(f"{k} = {v!r}" for k, v in overrides.items())
        lines = [line.strip() for line in problems[0].split("\n")[1:]] or [problems[0]]
        raise CampaignError(f"overrides ({given}) of base scenario {base_name!r}: {'; '.join(lines)}")


def _apply_overrides(base: dict[str, Any], overrides: dict[str, Any], base_name: str) -> None:
    for text, value in overrides.items():
        try:
            path = ParameterPath.parse(text)
        except ValueError as exc:
            raise CampaignError(f"overrides: {exc}") from None
        if path.keys[0] == "kind":
            raise CampaignError("overrides: 'kind' selects the simulation and cannot be overridden")
        try:
            if len(path.keys) > 1:
                parent = ParameterPath(path.keys[:-1]).get(base)
                if not isinstance(parent, dict):
                    raise PathError(f"{'.'.join(path.keys[:-1])!r} is not a table")
            path.set(base, value)
        except PathError as exc:
            raise CampaignError(
                f"overrides: {text!r} does not fit base scenario {base_name!r}: {exc}"
            ) from None


def load_campaign(path: str | Path) -> CampaignSpec:
    """Read and validate a campaign TOML file and its base scenario; raise :class:`CampaignError`."""
    from deorbit._input import read_bounded_text

    campaign_path = Path(path)
    campaign_text = read_bounded_text(campaign_path, "campaign file", error=CampaignError)
    raw = _parse_toml(campaign_text, f"campaign file {str(campaign_path)!r}")
    base_name = raw.get("base")
    if not isinstance(base_name, str) or not base_name:
        raise CampaignError(
            f"campaign file {str(campaign_path)!r}: 'base' must name the base scenario TOML "
            "(a path relative to the campaign file)"
        )
    base_path = campaign_path.parent / base_name
    try:
        base_text = read_bounded_text(base_path, "base scenario", error=CampaignError)
    except CampaignError as exc:
        raise CampaignError(f"campaign file {str(campaign_path)!r}: {exc}") from None
    return CampaignSpec.from_texts(campaign_text, base_text, str(campaign_path.resolve()))


def _parse_toml(text: str, what: str) -> dict[str, Any]:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CampaignError(f"{what} is not valid TOML: {exc}") from exc
    except RecursionError:
        raise CampaignError(f"{what} nests arrays or tables too deeply") from None


def _validate_file(raw: dict[str, Any], where: str) -> CampaignFile:
    try:
        return CampaignFile.model_validate(raw)
    except ValidationError as exc:
        lines = []
        for err in exc.errors():
            loc = list(err["loc"])
            label = ".".join(str(p) for p in loc) or "<file>"
            if len(loc) >= 2 and loc[0] == "dispersion" and isinstance(loc[1], int):
                entries = raw.get("dispersion") or []
                entry = entries[loc[1]] if loc[1] < len(entries) else {}
                path = entry.get("path", "?") if isinstance(entry, dict) else "?"
                rest = ".".join(str(p) for p in loc[3:]) if len(loc) > 3 else ""
                label = f"dispersion[{loc[1]}] (path {path!r})" + (f": {rest}" if rest else "")
            message = str(err["msg"]).removeprefix("Value error, ")
            lines.append(f"  {label}: {message}{_got(err)}")
        raise CampaignError(f"campaign file {where} is invalid:\n" + "\n".join(lines)) from exc


def _got(err: Any) -> str:
    """`` (got 1.5, a float)`` for a type or range error on a plain value; empty otherwise."""
    if err["type"] in ("missing", "extra_forbidden") or "input" not in err:
        return ""
    value = err["input"]
    if isinstance(value, (dict, list)) or str(err["msg"]).startswith("Value error"):
        return ""
    text = repr(value)
    if len(text) > 60:
        text = text[:57] + "..."
    return f" (got {text}, {_type_name(value)})"


def _type_name(value: Any) -> str:
    names = {bool: "a boolean", int: "an integer", float: "a float", str: "a string"}
    return names.get(type(value), f"a {type(value).__name__}")


def _plan(index: int, spec: Any, base: dict[str, Any]) -> PlannedDispersion:
    path = spec.parameter_path
    head = f"dispersion[{index}] '{path}'"
    if path.keys == ("kind",):
        raise CampaignError(f"{head}: the scenario kind cannot be dispersed")
    try:
        nominal = path.get(base)
    except PathError as exc:
        raise CampaignError(f"{head}: unknown field in the base scenario: {exc}") from exc
    if isinstance(spec, RandomQuaternion):
        if not (isinstance(nominal, list) and len(nominal) == 4 and all(_is_number(v) for v in nominal)):
            raise CampaignError(f"{head}: random_quaternion needs a 4-number list field, found {nominal!r}")
        return PlannedDispersion(index, path, spec, 4)
    if isinstance(nominal, list):
        if not nominal or not all(_is_number(v) for v in nominal):
            raise CampaignError(f"{head}: a list field must hold numbers, found {nominal!r}")
        if isinstance(spec, Choice) and not spec.numeric:
            raise CampaignError(f"{head}: a list field needs numeric choice values")
        return PlannedDispersion(index, path, spec, len(nominal))
    if isinstance(nominal, dict):
        raise CampaignError(
            f"{head}: is a table (fields {', '.join(sorted(nominal))}); disperse one of its fields"
        )
    if spec.per_axis:
        raise CampaignError(f"{head}: per_axis = true needs a list field, found a scalar {nominal!r}")
    numeric_draw = not isinstance(spec, Choice) or spec.numeric
    if numeric_draw and not _is_number(nominal) and spec.apply != "replace":
        raise CampaignError(f"{head}: {spec.apply} needs a numeric field, found {nominal!r}")
    if numeric_draw and isinstance(nominal, (str, bool)):
        raise CampaignError(f"{head}: a numeric draw cannot replace the {type(nominal).__name__} {nominal!r}")
    return PlannedDispersion(index, path, spec, None)


__all__ = [
    "MAX_CHUNK_SIZE",
    "MAX_RUNS",
    "CampaignFile",
    "CampaignSpec",
    "Checks",
    "Choice",
    "Dispersion",
    "Normal",
    "PlannedDispersion",
    "RandomQuaternion",
    "TruncatedNormal",
    "Uniform",
    "check_runs",
    "load_campaign",
]
