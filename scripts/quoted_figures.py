"""Regenerates the figures that README.md, docs/VALIDATION.md, docs/mission.md and benchmarks/BENCHMARKS.md
quote from the cheap shipped runs, and checks that the docs quote them.

    python scripts/quoted_figures.py            # run every named run (≈ 5 min on a busy 2-core machine)
    python scripts/quoted_figures.py --only p2_targeting
    python scripts/quoted_figures.py --check    # no runs: the docs against the stored file
    python scripts/quoted_figures.py --requote  # no runs: the quotes re-rendered from the stored runs

Each named run is a `deorbit` command on a shipped scenario (:data:`RUNS`). Each quote (:data:`QUOTES`) is a
template filled from one run's summary and the text a document must contain (whitespace-insensitive). The
runs' summaries and the rendered quotes are stored with the commit and date in
``docs/validation/quoted_figures.json``; ``tests/unit/test_quoted_figures.py`` checks the docs against that
file and re-runs the cheapest part (the P2 guidance alone) against it. Wall times are stored as measured
and quoted as of that run; they depend on the machine's load. Figures of the expensive campaigns are not
made here: the docs give their commit and date beside them.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
STORE = ROOT / "docs/validation/quoted_figures.json"
HOURS_PER_DAY = 24.0

RUNS: dict[str, list[str]] = {
    "p2_targeting": ["run", "scenarios/p2/targeting.toml", "--no-plots", "--quiet"],
    "p1_electrospray": ["run", "scenarios/p1/electrospray.toml", "--no-plots", "--quiet"],
    "p1_electrospray_ideal": ["run", "scenarios/p1/electrospray_ideal.toml", "--no-plots", "--quiet"],
    "mission": ["mission", "scenarios/d3/mission.toml", "--no-plots", "--quiet"],
    "link": ["link", "scenarios/d3/link.toml"],
    "thermal": ["thermal"],
    "power_worst": ["power", "scenarios/d3/power_worst.toml"],
    "power_best": ["power", "scenarios/d3/power_best.toml"],
    "d3_detumble": ["run", "scenarios/d3/detumble.toml", "--no-plots", "--quiet"],
    "d3_passive": ["run", "scenarios/d3/passive.toml", "--no-plots", "--quiet"],
    "d3_deployer": ["run", "scenarios/d3/deployer.toml", "--no-plots", "--quiet"],
}
"""The named runs: a `deorbit` command line, its output directory appended."""

README, VALIDATION, MISSION, BENCH = (
    "README.md",
    "docs/VALIDATION.md",
    "docs/mission.md",
    "benchmarks/BENCHMARKS.md",
)
QUOTES: list[tuple[str, str, str]] = [
    # P2: scenarios/p2/targeting.toml
    (README, "p2_targeting", ("reaches a guidance {guidance_error_km:.1f} km from the target and tracks it to "
     "{tracking_error_km_at_120km:.2f} km at 120 km")),
    (VALIDATION, "p2_targeting", "max {max_position_error_km_to_120km:.2f} km over the {tracked_h:.0f} h tracked"),
    (VALIDATION, "p2_targeting", ("{tracking_error_km_at_120km:.2f} km at 120 km; the whole run's "
     "{max_position_error_km:.2f} km")),
    (VALIDATION, "p2_targeting", "grows to {position_error_km_at_90km_same_time:.2f} km between the two"),
    (VALIDATION, "p2_targeting", "The crossings themselves lie {tracking_error_km_at_90km:.1f} km apart"),
    (VALIDATION, "p2_targeting", "the spacecraft is {miss_target_km_at_90km:.0f} km downrange of it"),
    (VALIDATION, "p2_targeting", ("the default joint solve reaches {guidance_error_km:.1f} km in "
     "{guidance_propagations}")),
    (BENCH, "p2_targeting", "| 30° N, 45° E (shipped) |"),
    (BENCH, "p2_targeting", "| {guidance_propagations} | {guidance_error_km:.1f} km |"),
    # P1: scenarios/p1/electrospray.toml (physical thrust) and electrospray_ideal.toml
    (README, "p1_electrospray", "does *not* deorbit in 20 days (perigee {final_perigee_altitude_km:.0f} km)"),
    (VALIDATION, "p1_electrospray", "**not deorbited** in 20 days: perigee {final_perigee_altitude_km:.1f} km"),
    (README, "p1_electrospray_ideal", "with the idealised one it deorbits in {deorbit_time_days:.1f} days"),
    (VALIDATION, "p1_electrospray_ideal", "**{deorbit_time_days:.2f} days**"),
    # the mission: scenarios/d3/mission.toml
    (README, "mission", ("re-enters after {mission_elapsed_days:.1f} days, crossing 120 km "
     "{reentry_120km[miss_target_km]:.1f} km from the target with a tracking error of "
     "{tracking_error_km_at_120km:.2f} km there ({max_tracking_error_km:.1f} km at most; {guidances_generated} "
     "guidances, {guidances_kept} refreshes kept the profile); success score {success_score_percent:.0f} %")),
    (README, "p2_targeting", "{compute_s:.1f} s of simulation, {guidance_compute_s:.1f} s of it the guidance"),
    (README, "mission", "the 90 km point is {miss_target_km_at_90km:.0f} km downrange"),
    (README, "mission", "{wall_time_s:.0f} s of wall time"),
    (MISSION, "mission", "{wall_time_s:.0f} s of wall time"),
    (MISSION, "mission", ("MAX_DRAG_DECAY {phase_durations_days[MAX_DRAG_DECAY]:.2f} days, TRACKING "
     "{phase_durations_days[TRACKING]:.2f} days ({guidances_generated} generations, {guidances_kept} refreshes "
     "kept the profile flown)")),
    (MISSION, "mission", "boom 2 stopped at {boom_lengths_m[2]:.2f} m"),
    (MISSION, "mission", "the largest C_b {cb_max_m2_kg:.4f} m²/kg (full deployment {cb_full_deployment_m2_kg:.4f}"),
    (MISSION, "mission", "the charge fell to {min_battery_soc_pct:.0f} %: GPS and downlink shed for {shed_h:.1f} h"),
    (MISSION, "mission", "{commands[housekeeping_reports]} housekeeping reports"),
    (MISSION, "mission", ("{commands[sent]} sent, {commands[executed]} executed, {refused_total} refused, "
     "{commands[lost_in_outage]} lost")),
    # D3 analyses: deorbit link scenarios/d3/link.toml, deorbit thermal (400 km)
    (VALIDATION, "link", ("range {slant_range_km:.0f} km, path loss {path_loss_dB:.2f} dB (435 MHz), T_sys "
     "{system_noise_temperature_K:.0f} K")),
    (VALIDATION, "link", "Eb/N0 = SNR = **{eb_n0_dB:.1f} dB**, BER **{ber_txt}**"),
    (VALIDATION, "link", "margin {margin_txt} dB against BER 1e−5"),
    (VALIDATION, "link", ("sees {n_passes} passes above 5°, {contact_min:.0f} min in all, the longest "
     "{longest_min:.1f} min (peak {longest_peak_deg:.0f}°)")),
    (VALIDATION, "thermal", "hot case **{steel_hot:.0f} °C** (400 km)"),
    (VALIDATION, "thermal", ("hot **{black_hot:.0f} °C**, cold **{black_cold} °C** (face-on to the Earth in "
     "eclipse), **{black_edge} °C** edge-on (400 km)")),
    (VALIDATION, "thermal", "hot {anodised_hot:.0f} °C, cold {anodised_cold} °C"),
    # D3 power: deorbit power scenarios/d3/power_worst.toml / power_best.toml
    (VALIDATION, "power_worst", "**{period_s:.1f} s** (Kepler"),
    (VALIDATION, "power_worst", "**{panel_py_W:.3f} W, {panel_py_J:.0f} J**"),
    (VALIDATION, "power_worst", "**{orbit_average_power_W:.3f} W, {energy_txt} J**; conical shadow"),
    (VALIDATION, "power_worst", "**{eclipse_fraction:.3f}** (2a/2π)"),
    (VALIDATION, "power_worst", "margin **{margin_txt} W** against Table 1"),
    (VALIDATION, "power_worst", "longest gap **{gap_min:.1f} min** (worst, the eclipse)"),
    (VALIDATION, "power_best", "**{orbit_average_power_W:.3f} W** at the shipped epoch"),
    (VALIDATION, "power_best", "{gap_min:.1f} min (best)"),
    # D3 deployer and dart attitude: the shipped deployer, detumble and passive runs
    (VALIDATION, "d3_deployer", "the shipped run ends **{command_error_mm:.1f} mm** from its 2 m command"),
    (VALIDATION, "d3_deployer", "**{deploy_power_W_mean:.3f} W** deploying"),
    (VALIDATION, "d3_deployer", "**{stall_power_W_max:.2f} W** stalled"),
    (VALIDATION, "d3_deployer", "the shipped full deployment and retraction to 2 m: {motor_on_s:.0f} s"),
    (VALIDATION, "d3_detumble", "**below 1 RPM after {detumble_time_s:.0f} s**"),
    (VALIDATION, "d3_detumble", "**{final_rate_rpm:.3f} RPM** at 2 h"),
    (VALIDATION, "d3_detumble", "torquer energy **{torquer_energy_J:.0f} J** over 2 h"),
    (VALIDATION, "d3_passive", ("error **mean {velocity_error_deg_mean:.1f}°, max {velocity_error_deg_max:.1f}°** "
     "over 1.5–2 h")),
    (VALIDATION, "d3_passive", "**mean {nadir_error_deg_mean:.1f}°, max {nadir_error_deg_max:.1f}°** over 6–8 h"),
]  # fmt: skip
"""(document, run, template): the template filled from the run's summary (plus :func:`derived`)."""


def derived(run: str, s: dict[str, Any]) -> dict[str, Any]:
    """Values the docs quote that are arithmetic on the summary (hours, percent, sums)."""
    out = dict(s)
    if run == "p2_targeting" and s.get("reentry_days") is not None:
        out["tracked_h"] = s["reentry_days"] * HOURS_PER_DAY
    if run == "mission":
        out["min_battery_soc_pct"] = 100.0 * s["min_battery_soc"]
        out["refused_total"] = sum(s["commands"]["refused"].values())
        out["shed_h"] = s["load_shedding_s"] / 3600.0
    _analysis(run, s, out)
    return out


def _minus(x: float, spec: str) -> str:
    """A number as the docs print it: a typographic minus."""
    return format(x, spec).replace("-", "−")


def _sci(x: float) -> str:
    """1.4e−2 (one decimal, the exponent without padding), as the docs print a BER."""
    mantissa, exponent = f"{x:.1e}".split("e")
    return f"{mantissa}e{_minus(int(exponent), 'd')}"


def _analysis(run: str, s: dict[str, Any], out: dict[str, Any]) -> None:
    if run == "link":
        out["ber_txt"] = _sci(s["ber"])
        out["margin_txt"] = _minus(s["margin_dB"], ".1f")
        out["contact_min"] = s["contact_s"] / 60.0
        longest = max(s["passes"], key=lambda p: p["duration_s"])
        out["longest_min"] = longest["duration_s"] / 60.0
        out["longest_peak_deg"] = longest["max_elevation_deg"]
    if run.startswith("power"):
        out["panel_py_W"] = s["per_panel"]["+y"]["orbit_average_power_W"]
        out["panel_py_J"] = s["per_panel"]["+y"]["energy_per_orbit_J"]
        out["energy_txt"] = f"{s['energy_per_orbit_J']:,.0f}"
        out["margin_txt"] = _minus(s["margin_W"], ".3f")
        out["gap_min"] = s["longest_generation_gap_s"] / 60.0
    if run == "d3_deployer":
        out["command_error_mm"] = abs(s["final_command_error_m"]) * 1000.0
    if run == "thermal":
        for row in s["rows"]:
            key = row["coating"].split()[0 if not row["coating"].startswith("untreated") else 2]
            key = {"316": "steel"}.get(key, key)
            out[f"{key}_hot"] = row["hot_C"]
            out[f"{key}_cold"] = _minus(row["cold_C"], ".0f")
            out[f"{key}_edge"] = _minus(row["cold_edge_on_C"], ".0f")


def render(run: str, template: str, summary: dict[str, Any]) -> str:
    return template.format_map(derived(run, summary))


def normalise(text: str) -> str:
    return re.sub(r"\s+", " ", text)


def missing_quotes(store: dict[str, Any]) -> list[str]:
    """The stored quotes that their document does not contain."""
    docs: dict[str, str] = {}
    out = []
    for q in store["quotes"]:
        text = docs.setdefault(q["doc"], normalise((ROOT / q["doc"]).read_text(encoding="utf-8")))
        if normalise(q["text"]) not in text:
            out.append(f"{q['doc']}: missing {q['text']!r} (run {q['run']})")
    return out


def _git(*args: str) -> str:
    return subprocess.run(
        ["git", *args], cwd=ROOT, capture_output=True, text=True, check=False
    ).stdout.strip()


def run_one(name: str) -> dict[str, Any]:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out"
        cmd = [sys.executable, "-m", "deorbit.cli", *RUNS[name], "-o", str(out)]
        print(f"{name}: deorbit {' '.join(RUNS[name])} -o DIR", file=sys.stderr, flush=True)
        subprocess.run(cmd, cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
        return json.loads((out / "summary.json").read_text(encoding="utf-8"))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", action="append", choices=sorted(RUNS), help="re-run only these runs")
    ap.add_argument("--check", action="store_true", help="no runs: check the docs against the stored file")
    ap.add_argument(
        "--requote", action="store_true", help="no runs: re-render the quotes from the stored runs"
    )
    args = ap.parse_args(argv)
    store = json.loads(STORE.read_text(encoding="utf-8")) if STORE.exists() else {"runs": {}}
    if not (args.check or args.requote):
        dirty = bool(_git("status", "--porcelain", "--untracked-files=no"))
        for name in args.only or sorted(RUNS):
            store["runs"][name] = {
                "command": "deorbit " + " ".join(RUNS[name]) + " -o DIR",
                "commit": _git("rev-parse", "--short", "HEAD") + ("+changes" if dirty else ""),
                "date": dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M UTC"),
                "summary": run_one(name),
            }
    if not args.check:
        store["quotes"] = [
            {"doc": doc, "run": run, "text": render(run, template, store["runs"][run]["summary"])}
            for doc, run, template in QUOTES
            if run in store["runs"]
        ]
        STORE.write_text(json.dumps(store, indent=1, sort_keys=True) + "\n", encoding="utf-8")
        print(f"wrote {STORE.relative_to(ROOT)}", file=sys.stderr)
    bad = missing_quotes(store)
    for line in bad:
        print(line)
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
