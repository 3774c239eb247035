"""A cheap deterministic runner for tests (scenario ``kind = "test_dummy"``).

Metrics are simple functions of the scenario's numbers and the seed. An optional table ``[dummy]`` in the
scenario controls test behaviour: ``sleep_s`` (seconds per run), ``fail_path`` + ``fail_above`` (raise when
the value at that dotted path exceeds the threshold), ``deorbit_days`` (nominal deorbit time).
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from .paths import ParameterPath


def _numbers(node: Any) -> list[float]:
    if isinstance(node, bool):
        return []
    if isinstance(node, (int, float)):
        return [float(node)]
    if isinstance(node, dict):
        return [x for key in sorted(node) if key != "dummy" for x in _numbers(node[key])]
    if isinstance(node, list):
        return [x for item in node for x in _numbers(item)]
    return []


def run(scenario: dict[str, Any], seed: int) -> dict[str, Any]:
    """Flat metrics of a fake simulation."""
    options = scenario.get("dummy", {})
    sleep_s = float(options.get("sleep_s", 0.0))
    if sleep_s > 0.0:
        time.sleep(sleep_s)
    if "fail_path" in options:
        value = ParameterPath.parse(options["fail_path"]).get(scenario)
        if value > options.get("fail_above", math.inf):
            raise RuntimeError(f"{options['fail_path']} = {value} exceeds {options['fail_above']}")
    numbers = _numbers(scenario)
    noise = float(np.random.default_rng(seed).uniform())
    days = float(options.get("deorbit_days", 15.0)) * (1.0 + 0.2 * (noise - 0.5))
    mass = ParameterPath.parse("spacecraft.mass_kg")
    try:
        days *= float(mass.get(scenario)) / 3.5
    except LookupError:
        pass
    deorbited = days < 25.0
    return {
        "deorbited": deorbited,
        "deorbit_time_days": days if deorbited else None,
        "value_sum": math.fsum(numbers),
        "noise": noise,
        "n_numbers": len(numbers),
        "label": "fast" if days < 15.0 else "slow",
    }


__all__ = ["run"]
