"""Drawing dispersions and applying them to a scenario.

A draw δ (scaled by the dispersion's ``scale``) changes the nominal value x as ``additive``: x + δ,
``multiplicative``: x·(1 + δ), or ``replace``: δ. List fields take one shared draw, or one per element with
``per_axis = true``; ``random_quaternion`` replaces a 4-list with a quaternion uniform on SO(3).
"""

from __future__ import annotations

import copy
import math
from statistics import NormalDist
from typing import Any

import numpy as np

from .seeds import dispersion_rng
from .spec import Choice, Normal, PlannedDispersion, RandomQuaternion, TruncatedNormal, Uniform

NORMAL_EXTREME_SIGMAS = 5.0  # an unbounded normal is checked for physical sense at mean ± 5 std
_STD_NORMAL = NormalDist()


def sample(spec: Any, rng: np.random.Generator, count: int) -> list[Any]:
    """``count`` raw draws (before scale) of a scalar distribution."""
    if isinstance(spec, Uniform):
        return [float(v) for v in rng.uniform(spec.low, spec.high, count)]
    if isinstance(spec, Normal):
        return [float(v) for v in rng.normal(spec.mean, spec.std, count)]
    if isinstance(spec, TruncatedNormal):
        return [
            truncated_normal(spec.mean, spec.std, spec.low, spec.high, float(u)) for u in rng.random(count)
        ]
    if isinstance(spec, Choice):
        weights = None
        if spec.weights is not None:
            total = float(sum(spec.weights))
            weights = [w / total for w in spec.weights]
        picks = rng.choice(len(spec.values), size=count, p=weights)
        return [spec.values[int(i)] for i in picks]
    raise TypeError(f"not a scalar distribution: {type(spec).__name__}")


def truncated_normal(mean: float, std: float, low: float, high: float, u: float) -> float:
    """Inverse-CDF sample of N(mean, std²) truncated to [low, high], from u in [0, 1)."""
    a, b = (low - mean) / std, (high - mean) / std
    flip = a > 0.0  # work in the lower tail, where the CDF has full relative precision
    if flip:
        a, b = -b, -a
    lo, hi = _STD_NORMAL.cdf(a), _STD_NORMAL.cdf(b)
    p = lo + u * (hi - lo)
    z = _STD_NORMAL.inv_cdf(min(max(p, 1e-300), 1.0 - 1e-16)) if 0.0 < p < 1.0 else (a if p <= 0 else b)
    z = min(max(z, a), b)
    if flip:
        z = -z
    return min(max(mean + std * z, low), high)


def random_quaternion(rng: np.random.Generator) -> list[float]:
    """A unit quaternion uniform on SO(3) (Shoemake, Graphics Gems III, 1992)."""
    u1, u2, u3 = (float(v) for v in rng.random(3))
    r1, r2 = math.sqrt(1.0 - u1), math.sqrt(u1)
    t1, t2 = 2.0 * math.pi * u2, 2.0 * math.pi * u3
    return [r1 * math.sin(t1), r1 * math.cos(t1), r2 * math.sin(t2), r2 * math.cos(t2)]


def apply(spec: Any, nominal: Any, delta: Any) -> Any:
    """The dispersed value of one scalar field."""
    if spec.apply == "replace":
        return delta * spec.scale if _is_number(delta) else delta
    step = float(delta) * spec.scale
    if spec.apply == "additive":
        return float(nominal) + step
    return float(nominal) * (1.0 + step)


def extremes(spec: Any) -> list[Any] | None:
    """The raw draws at the ends of a distribution's support (None where there are none to check)."""
    if isinstance(spec, (Uniform, TruncatedNormal)):
        return [spec.low, spec.high]
    if isinstance(spec, Normal):
        k = NORMAL_EXTREME_SIGMAS
        return [spec.mean - k * spec.std, spec.mean + k * spec.std]
    if isinstance(spec, Choice) and spec.numeric:
        values = [float(v) for v in spec.values]
        return sorted({min(values), max(values)})
    return None


def range_words(spec: Any) -> str:
    """The fields that set where the applied :func:`extremes` lie, with their values (for messages): the
    distribution's range, the ``scale`` when it is not 1, and how the draw is applied."""
    if isinstance(spec, (Uniform, TruncatedNormal)):
        words = f"low = {spec.low:g}, high = {spec.high:g}"
    elif isinstance(spec, Normal):
        words = f"mean = {spec.mean:g}, std = {spec.std:g}, checked at ±{NORMAL_EXTREME_SIGMAS:g} std"
    elif isinstance(spec, Choice) and spec.numeric:
        words = "values from " + " to ".join(f"{v:g}" for v in extremes(spec) or [])
    else:
        return ""
    scale = getattr(spec, "scale", 1.0)
    if scale != 1.0:
        words += f", scale = {scale:g}"
    apply_as = getattr(spec, "apply", None)
    return words + (f", apply = {apply_as}" if apply_as else "")


def draw_values(item: PlannedDispersion, nominal: Any, seed: int) -> Any:
    """The dispersed value of ``item``'s field for the run with seed ``seed``."""
    rng = dispersion_rng(seed, item.index)
    if isinstance(item.spec, RandomQuaternion):
        return random_quaternion(rng)
    if item.length is None:
        return apply(item.spec, nominal, sample(item.spec, rng, 1)[0])
    draws = sample(item.spec, rng, item.length if item.spec.per_axis else 1)
    if not item.spec.per_axis:
        draws = draws * item.length
    return [apply(item.spec, x, d) for x, d in zip(nominal, draws)]


def disperse(
    base: dict[str, Any], plan: tuple[PlannedDispersion, ...], seed: int
) -> tuple[dict[str, Any], dict[str, Any]]:
    """The scenario of the run with seed ``seed`` and its dispersed inputs as flat columns."""
    scenario = copy.deepcopy(base)
    inputs: dict[str, Any] = {}
    for item in plan:
        value = draw_values(item, item.path.get(base), seed)
        item.path.set(scenario, value)
        inputs.update(input_columns(item, value))
    return scenario, inputs


def input_columns(item: PlannedDispersion, value: Any) -> dict[str, Any]:
    """Flat result columns of one dispersed field: ``input.<path>`` or ``input.<path>[i]``."""
    name = f"input.{item.path}"
    if item.length is None:
        return {name: value}
    return {f"{name}[{i}]": v for i, v in enumerate(value)}


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


__all__ = [
    "NORMAL_EXTREME_SIGMAS",
    "apply",
    "disperse",
    "draw_values",
    "extremes",
    "input_columns",
    "random_quaternion",
    "sample",
    "truncated_normal",
]
