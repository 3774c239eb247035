"""A cheap deterministic simulation kind for the tests (scenario ``kind = "test_dummy"``), registered at
test time (the ``dummy_kind`` fixture of tests/conftest.py, or :func:`register` in a child process); it is not
part of the package.

Metrics are simple functions of the scenario's numbers and the seed. An optional table ``[dummy]`` in the
scenario controls test behaviour: ``sleep_s`` (seconds per run), ``fail_path`` + ``fail_above`` (raise when
the value at that dotted path exceeds the threshold), ``deorbit_days`` (nominal deorbit time), ``ignore_sigint`` (the worker ignores Ctrl-C, as a long native call does), ``mark_dir`` (a file per
worker appears there when its run starts).
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import math
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any, Literal

import numpy as np
from deorbit.campaign.paths import ParameterPath
from deorbit.sims import SimKind, find_kind, register_kind
from pydantic import BaseModel, ConfigDict

NAME = "test_dummy"
RUNNER = "support.dummy_kind:run"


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
    if options.get("ignore_sigint"):  # as a run inside the native core does: Ctrl-C waits for its end
        import signal

        signal.signal(signal.SIGINT, signal.SIG_IGN)
    if "mark_dir" in options:  # tells a test that a run has started (one file per worker process)
        import os

        Path(options["mark_dir"], str(os.getpid())).touch()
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


class DummyScenario(BaseModel):
    """Any table is accepted (the dummy reads what it finds)."""

    model_config = ConfigDict(extra="allow")
    kind: Literal["test_dummy"] = NAME


def job(
    scn: DummyScenario,
    out_dir: Path,
    base_dir: str | None = None,
    fmt: str | None = None,
    plots: bool | None = None,
    progress: bool = True,
    duration_days: float | None = None,
) -> dict[str, Any]:
    """The `deorbit run` job: the metrics of seed 0, written as summary.json."""
    summary = {"kind": NAME, **run(scn.model_dump(), 0)}
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "summary.json").write_text(json.dumps(summary), encoding="utf-8")
    return summary


KIND = SimKind(
    name=NAME,
    scenario_model=DummyScenario,
    job=job,
    campaign_runner=RUNNER,
    histograms_first=("deorbit_time_days",),
    metric_labels={"deorbit_time_days": "deorbit time [days]"},
)


@contextlib.contextmanager
def standing_in_for(name: str, keep_validators: bool = False) -> Iterator[SimKind]:
    """Within the block, campaigns of the registered kind ``name`` run the dummy runner (and, unless
    ``keep_validators``, skip the kind's input validators); the kind is restored afterwards."""
    original = find_kind(name)
    assert original is not None, f"kind {name!r} is not registered"
    validators = original.campaign_validators if keep_validators else ()
    stand_in = dataclasses.replace(original, campaign_runner=RUNNER, campaign_validators=validators)
    register_kind(stand_in, replace=True)
    try:
        yield stand_in
    finally:
        register_kind(original, replace=True)


def register() -> None:
    """Adds the dummy kind to this process's registry (idempotent)."""
    register_kind(KIND, replace=True)


__all__ = ["KIND", "NAME", "RUNNER", "job", "register", "run", "standing_in_for"]
