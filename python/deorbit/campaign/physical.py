"""Physical validation of dispersed inputs, done before any run.

Known fields: ``spacecraft.mass_kg`` (> 0) and ``spacecraft.inertia_kg_m2`` = {xx, yy, zz, xy, xz, yz}
(kg·m², the elements of the symmetric inertia tensor J, J[0][1] = xy; missing products are 0), which must be
positive definite with principal moments obeying the triangle inequality (λi + λj ≥ λk).

:func:`check_campaign` refuses a campaign whose ranges are non-physical: (1) at every corner of the
dispersion ranges of each checked field group (exact for these conditions: the dispersed value is affine in
each draw and the conditions are concave, so their worst case over a box is at a corner), and (2) at every run's
actual draw, together with any validator registered for the scenario kind.
"""

from __future__ import annotations

import copy
import itertools
import math
from typing import Any

import numpy as np

from .dispersions import apply, disperse, extremes, range_words
from .errors import CampaignError
from .paths import ParameterPath, PathError
from .runners import get_validators
from .seeds import run_seed
from .spec import CampaignSpec, PlannedDispersion

MASS = ParameterPath(("spacecraft", "mass_kg"))
INERTIA = ParameterPath(("spacecraft", "inertia_kg_m2"))
GROUPS = (MASS, INERTIA)
MAX_CORNERS = 1 << 16
MAX_REPORTED = 5
_INERTIA_KEYS = ("xx", "yy", "zz", "xy", "xz", "yz")


def check_physical(kind: str, scenario: dict[str, Any]) -> list[str]:
    """Problems with the known physical fields of ``scenario`` (an empty list if none).

    ``kind`` is accepted for future kind-specific field locations; the known fields are the same for all kinds.
    """
    del kind
    return [message for _, message in _problems(scenario)]


def _problems(scenario: dict[str, Any]) -> list[tuple[ParameterPath, str]]:
    found: list[tuple[ParameterPath, str]] = []
    mass = _get(scenario, MASS)
    if mass is not None and (not _is_number(mass) or not math.isfinite(mass) or mass <= 0.0):
        found.append((MASS, f"{MASS} = {mass!r}: the mass must be a finite number > 0 kg"))
    inertia = _get(scenario, INERTIA)
    if inertia is not None:
        message = _inertia_problem(inertia)
        if message:
            found.append((INERTIA, f"{INERTIA} = {_fmt_inertia(inertia)}: {message}"))
    return found


def _inertia_problem(inertia: Any) -> str | None:
    if not isinstance(inertia, dict):
        return "must be a table with fields xx, yy, zz (and optionally xy, xz, yz)"
    missing = [k for k in ("xx", "yy", "zz") if k not in inertia]
    if missing:
        return f"missing field(s) {', '.join(missing)}"
    values = {k: inertia.get(k, 0.0) for k in _INERTIA_KEYS}
    if not all(_is_number(v) and math.isfinite(v) for v in values.values()):
        return "all elements must be finite numbers"
    j = np.array(
        [
            [values["xx"], values["xy"], values["xz"]],
            [values["xy"], values["yy"], values["yz"]],
            [values["xz"], values["yz"], values["zz"]],
        ],
        dtype=float,
    )
    moments = np.linalg.eigvalsh(j)
    if moments[0] <= 0.0:
        return f"the inertia tensor is not positive definite (principal moments {_fmt_list(moments)})"
    tolerance = 1e-12 * float(np.sum(moments))
    if moments[2] > moments[0] + moments[1] + tolerance:
        return (
            f"principal moments {_fmt_list(moments)} violate the triangle inequality "
            f"(largest exceeds the sum of the other two by {moments[2] - moments[0] - moments[1]:.3g} kg m2)"
        )
    return None


def check_campaign(spec: CampaignSpec, progress: bool = False) -> list[str]:
    """Refuse a non-physical campaign (:class:`CampaignError`); return warnings (corners with ``warn``).

    Every run's draw is checked (about 1-2 ms a run); with ``progress``, a bar shows it when it takes a while.
    """
    base_problems = check_physical(spec.kind, spec.base)
    if base_problems:
        raise CampaignError("the base scenario is non-physical: " + "; ".join(base_problems))
    warnings = _check_corners(spec)
    _check_draws(spec, progress)
    return warnings


def _involved(spec: CampaignSpec, group: ParameterPath) -> list[PlannedDispersion]:
    return [item for item in spec.plan if item.path.startswith(group)]


def _corner_values(item: PlannedDispersion, nominal: Any) -> list[Any] | None:
    ends = extremes(item.spec)
    if ends is None:
        return None
    if item.length is None:
        return [apply(item.spec, nominal, e) for e in ends]
    if not item.spec.per_axis:
        return [[apply(item.spec, x, e) for x in nominal] for e in ends]
    per_axis = [[apply(item.spec, x, e) for e in ends] for x in nominal]
    return [list(c) for c in itertools.product(*per_axis)]


def _check_corners(spec: CampaignSpec) -> list[str]:
    warnings: list[str] = []
    for group in GROUPS:
        items = _involved(spec, group)
        options = [(item, _corner_values(item, item.path.get(spec.base))) for item in items]
        options = [(item, values) for item, values in options if values is not None]
        if not options:
            continue
        count = math.prod(len(values) for _, values in options)
        names = ", ".join(item.describe() for item, _ in options)
        if count > MAX_CORNERS:
            warnings.append(
                f"{group}: {count} range corners of {names} are too many to check; "
                "only the actual draws were checked"
            )
            continue
        for corner in itertools.product(*(values for _, values in options)):
            scenario = copy.deepcopy(spec.base)
            for (item, _), value in zip(options, corner):
                item.path.set(scenario, value)
            problems = [m for g, m in _problems(scenario) if g == group]
            if problems:
                ranges = ", ".join(f"{item.describe()} ({range_words(item.spec)})" for item, _ in options)
                message = (
                    f"the dispersion ranges of {ranges} reach a non-physical {group} at a corner of "
                    f"their ranges: {problems[0]}"
                )
                if spec.file.checks.extremes == "error":
                    raise CampaignError(
                        message + ' (narrow the ranges, or set [checks] extremes = "warn" to accept '
                        "ranges whose corners are non-physical; every actual draw is still checked)"
                    )
                warnings.append(message)
                break
    return warnings


PROGRESS_DELAY_S = 2.0  # the input check shows a progress bar once it has taken this long


def _check_draws(spec: CampaignSpec, progress: bool = False) -> None:
    from tqdm.auto import tqdm

    validators = get_validators(spec.kind)
    failures: list[str] = []
    blamed: dict[int, PlannedDispersion] = {}
    total = 0
    bar = tqdm(
        range(spec.runs),
        unit="run",
        desc="checking inputs",
        delay=PROGRESS_DELAY_S,
        disable=not progress,
        leave=False,
    )
    for index in bar:
        seed = run_seed(spec.seed, index)
        scenario, _ = disperse(spec.base, spec.plan, seed)
        problems = _problems(scenario)
        messages = [m for _, m in problems]
        for group, _ in problems:
            blamed.update((item.index, item) for item in _involved(spec, group))
        for validator in validators:
            found = _run_validator(validator, scenario)
            messages.extend(found)
            for message in found:
                hits = [item for item in spec.plan if str(item.path) in message]
                blamed.update((item.index, item) for item in hits)
        if messages:
            total += 1
            if len(failures) < MAX_REPORTED:
                failures.append(f"  run {index} (seed {seed}): " + "; ".join(messages))
    if total:
        names = ", ".join(item.describe() for _, item in sorted(blamed.items())) or "not attributable"
        raise CampaignError(
            f"{total} of {spec.runs} runs draw non-physical inputs (dispersions involved: {names}); "
            "no run was started:\n" + "\n".join(failures)
        )


def _run_validator(validator: Any, scenario: dict[str, Any]) -> list[str]:
    try:
        result = validator(scenario)
    except CampaignError as exc:
        return [str(exc)]
    except (ValueError, TypeError, PathError) as exc:
        return [f"{type(exc).__name__}: {exc}"]
    if result is None:
        return []
    if isinstance(result, str):
        return [result]
    return [str(m) for m in result]


def _get(scenario: dict[str, Any], path: ParameterPath) -> Any:
    return path.find(scenario)


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _fmt_list(values: Any) -> str:
    return "[" + ", ".join(f"{float(v):.6g}" for v in values) + "]"


def _fmt_inertia(inertia: Any) -> str:
    if not isinstance(inertia, dict):
        return repr(inertia)
    return (
        "{"
        + ", ".join(
            f"{k}={inertia[k]:.6g}" if _is_number(inertia[k]) else f"{k}={inertia[k]!r}"
            for k in _INERTIA_KEYS
            if k in inertia
        )
        + "}"
    )


__all__ = ["check_campaign", "check_physical"]
