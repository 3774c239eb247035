"""The mission job (`deorbit mission`, `deorbit run` of a mission scenario): the simulation with the flight
software in the loop -> summary.json, telemetry.parquet, events.jsonl, guidances.json, plots."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from deorbit._io import atomic_path, write_json, write_table
from deorbit.sims.mission.scenario import MissionScenario
from deorbit.sims.units import DAY_S

TEXT_COLUMNS = ("phase", "mode")
"""Columns that only Parquet holds (CSV gets their codes: phase_code, mode_code)."""


def write_events(path: Path, events: list[dict[str, Any]]) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text("".join(json.dumps(e, sort_keys=True) + "\n" for e in events), encoding="utf-8")


def run(
    scn: MissionScenario,
    out_dir: Path,
    base_dir: str | None = None,
    fmt: str | None = None,
    plots: bool | None = None,
    progress: bool = True,
    ground: Any = None,
) -> dict[str, Any]:
    """Runs the mission and writes its files into ``out_dir``; returns the summary (``mission.max_days``
    ends it at the latest; ``--duration-days`` sets it through the kind's duration field). ``ground`` (a :class:`deorbit.sims.mission.ground.GroundSession`) runs it against
    Yamcs. After Ctrl-C the files hold what was simulated until then (no plots) and the summary says
    ``interrupted: true``."""
    from deorbit.progress import progress_bar
    from deorbit.sims.mission.sim import MissionSimulation

    fmt = fmt or scn.output.format
    if fmt == "parquet":  # the table code is loaded before the run, so that after Ctrl-C the output is
        import pyarrow.parquet  # noqa: F401 (written at once)
    with progress_bar(f"mission {scn.name}", enabled=progress) as cb:
        sim = MissionSimulation(scn, base_dir=base_dir, progress=cb)
        if ground is not None:
            result = ground.run(sim)
        else:
            result = sim.run()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    cols = {k: np.asarray(v) for k, v in result.rows.items() if fmt == "parquet" or k not in TEXT_COLUMNS}
    table = write_table(out_dir / "telemetry", cols, fmt,
                        metadata={"scenario": scn.name, "epoch": scn.epoch,
                                  "phase_codes": json.dumps(result.summary["phase_codes"])})
    write_events(out_dir / "events.jsonl", result.events)
    write_json(out_dir / "guidances.json", {"guidances": result.guidances})
    summary = dict(result.summary, telemetry_file=table.name, events_file="events.jsonl")
    if (scn.output.plots if plots is None else plots) and not summary["interrupted"]:  # Ctrl-C: no slow plots
        from deorbit.sims.mission.plots import mission_plots

        names = sorted(summary["phase_codes"], key=summary["phase_codes"].get)
        mission_plots({k: np.asarray(v) for k, v in result.rows.items() if k not in TEXT_COLUMNS},
                      result.events, names, out_dir, title=scn.name)
    write_json(out_dir / "summary.json", summary)
    return summary


def format_summary(s: dict[str, Any]) -> str:
    """A few lines for the terminal."""
    r = s.get("reentry_120km") or {}
    lines = [
        (f"mission {s['name']}: {'re-entered' if s['reentered'] else 'did not re-enter'} after "
         f"{s['mission_elapsed_days']:.2f} days (wall {s['wall_time_s']:.0f} s); final phase {s['final_phase']}, "
         f"mode {s['final_mode']}"),
        (f"success score {s['success_score_percent']:.0f} %; resets {s['resets']}; faults "
         + (", ".join(f"{k} x{v}" for k, v in s["faults_detected"].items()) or "none")),
    ]
    if r:
        miss = r.get("miss_target_km")
        lines.append(f"120 km crossing at {r['lat_deg']:.2f} deg, {r['lon_deg']:.2f} deg ({r['utc']})"
                     + (f", {miss:.1f} km from the target" if miss is not None else ""))
    c = s["commands"]
    lines.append(f"telecommands: {c['sent']} sent, {c['executed']} executed, {sum(c['refused'].values())} refused, "
                 f"{c['failed']} failed, {c['lost_in_outage']} lost; min battery {100 * s['min_battery_soc']:.0f} %")
    g = s.get("ground_commands") or {}
    if g.get("received"):
        lines.append(f"ground telecommands (from Yamcs): {g['received']} received: "
                     + ", ".join(f"{k} x{v}" for k, v in g["outcomes"].items()))
    if s.get("interrupted"):
        lines.append(f"interrupted (Ctrl-C) after {s['mission_elapsed_days']:.2f} days: the files hold what was "
                     "simulated until then")
    return "\n".join(lines)


__all__ = ["DAY_S", "format_summary", "run", "write_events"]
