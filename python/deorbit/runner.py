"""Runs a scenario file of any kind (the `deorbit run` job), through the simulation-kind registry."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from deorbit.scenario import load_scenario
from deorbit.sims.overrides import DURATION_FLAG, with_duration, with_overrides
from deorbit.sims.registry import get_kind


def run_scenario_file(
    path: str | Path,
    out_dir: Path,
    fmt: str | None = None,
    plots: bool = True,
    progress: bool = True,
    duration_days: float | None = None,
    overrides: dict[str, float | None] | None = None,
) -> dict[str, Any]:
    """Loads ``path``, runs its kind's job into ``out_dir`` (a relative file named in the scenario is read
    beside the scenario file) and returns the run's summary.

    Everything is checked before the run: the scenario (with the ``duration_days`` and other command-line
    ``overrides`` applied at the fields its kind declares, validated as if they were in the file,
    :func:`deorbit.sims.overrides.with_overrides`) and the output directory; the outputs are written to a
    temporary sibling directory and moved into place when complete (:func:`deorbit._io.staged_output_dir`)."""
    from deorbit._io import staged_output_dir

    scn = load_scenario(path)
    kind = get_kind(scn.kind)
    values = dict(overrides or {})
    if duration_days is not None:
        values["duration_days"] = duration_days
    scn = with_overrides(scn, values, source=str(path))
    with staged_output_dir(out_dir) as stage:
        summary = kind.run(
            scn,
            stage,
            base_dir=str(Path(path).resolve().parent),
            fmt=fmt,
            plots=plots,
            progress=progress,
        )
        keep_scenario(stage, path, values)
        return summary


SCENARIO_COPY = "scenario.toml"


def keep_scenario(out_dir: Path, path: str | Path, overrides: dict[str, Any]) -> None:
    """Keeps the scenario a run came from in its result directory (``scenario.toml``: the file's text under a
    comment naming it and the command-line overrides; `deorbit report` shows it), unless the kind's job wrote
    its own."""
    target = Path(out_dir) / SCENARIO_COPY
    if not Path(out_dir).is_dir() or target.exists() or (Path(out_dir) / "inputs.toml").exists():
        return  # (a job that wrote nothing, e.g. a mission refused before it started, keeps nothing)
    given = {k: v for k, v in overrides.items() if v is not None}
    head = f"# scenario file: {Path(path).resolve()}\n"
    if given:
        head += "# command-line overrides: " + ", ".join(f"{k} = {v!r}" for k, v in sorted(given.items())) + "\n"
    text = Path(path).read_text(encoding="utf-8", errors="replace")
    target.write_text(head + text, encoding="utf-8")


__all__ = ["DURATION_FLAG", "SCENARIO_COPY", "keep_scenario", "run_scenario_file", "with_duration", "with_overrides"]
