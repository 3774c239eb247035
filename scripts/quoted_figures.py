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
import math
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

PY_RUNS: dict[str, str] = {
    "p1_floquet": "deorbit floquet scenarios/p1/electrospray.toml --variant both (in-process, no files)",
    "d3_stability": "deorbit.analysis.d3_stability.stability_table()",
    "r26_lifetime": "scripts/quoted_figures.py r26_lifetimes(): circular decay 700 -> 100 km, US76",
}
"""Named runs made in this process (cheap analyses with no `deorbit` sub-command writing a summary)."""

FILES: dict[str, tuple[str, str]] = {
    "p1_engines": ("docs/validation/p1_engines.json", "python scripts/p1_engine_table.py"),
    "p1_mc_physical": (
        "docs/validation/p1_montecarlo_physical_summary.json",
        "deorbit campaign run scenarios/p1/montecarlo.toml -o DIR; deorbit campaign summary DIR",
    ),
    "p1_mc_ideal": (
        "docs/validation/p1_montecarlo_ideal_summary.json",
        "deorbit campaign run scenarios/p1/montecarlo_ideal.toml -o DIR; deorbit campaign summary DIR",
    ),
}
"""Expensive runs whose output another script stores in the repository: (file, command). The quotes are
filled from the file itself; the store records the commit and date of the file's last change."""

ALL_RUNS = [*RUNS, *PY_RUNS, *FILES]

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
    # P1 engine table: python scripts/p1_engine_table.py (docs/validation/p1_engines.json)
    (VALIDATION, "p1_engines", ("100° → median {es_p[tracking_error_deg_median_after_1d]:.2f}° after day 1 (max "
     "{es_p[tracking_error_deg_max_after_1d]:.1f}°)")),
    (VALIDATION, "p1_engines", ("| median {es_a[tracking_error_deg_median_after_1d]:.2f}° (max "
     "{es_a[tracking_error_deg_max_after_1d]:.1f}°) |")),
    (VALIDATION, "p1_engines", "(drop {es_p[perigee_drop_km]:.0f} km)"),
    (VALIDATION, "p1_engines", "| {cat_p[perigee_drop_km]:.0f} km | {cat_a[perigee_drop_km]:.0f} km |"),
    (VALIDATION, "p1_engines", "electrospray 0.001 → {es_p[e_final]:.4f} | 0.001 → {es_a[e_final]:.4f}"),
    (VALIDATION, "p1_engines", "({cat_p[e_final]:.4f} / {cat_a[e_final]:.3f})"),
    (VALIDATION, "p1_engines", "µCAT physical 0.001 → {ucat_p[e_final]:.5f}"),
    (VALIDATION, "p1_engines", ("max |ω| after day 1: {es_p[max_rate_deg_s_after_1d]:.2f}°/s | "
     "{es_a[max_rate_deg_s_after_1d]:.2f}°/s")),
    (VALIDATION, "p1_engines", ("m_y peaks {es_p[dipole_max_A_m2_first_hour][1]:.2f}; after day 1 medians |m| = "
     "({es_p[dipole_median_A_m2_after_1d][0]:.4f}, {es_p[dipole_median_A_m2_after_1d][1]:.4f}, "
     "{es_p[dipole_median_A_m2_after_1d][2]:.4f}) A m²")),
    (VALIDATION, "p1_engines", ("duty {es_p[thruster_duty_fraction]:.3f} ({es_p[thruster_on_time_h]:.0f} h of "
     "{es_p[hours]:.0f} h) | {es_a[thruster_duty_fraction]:.3f}")),
    (VALIDATION, "p1_engines", "20 days: {per_mN_physical} km/mN (electrospray, µPPT, Hall, CAT, µCAT) | {per_mN_anti}"),
    (VALIDATION, "p1_engines", ("| electrospray ({es_mN:g} mN) | {es_p_pd} / {es_p_ad} | deorbit at "
     "{es_a[deorbit_time_days]:.2f} d | {es_p[propellant_used_kg]:.3f} kg |")),
    (VALIDATION, "p1_engines", ("| CAT ({cat_mN:g} mN) | {cat_p_pd} / {cat_p_ad} | {cat_a_pd} / {cat_a_ad} | "
     "{cat_p[propellant_used_kg]:.3f} kg |")),
    (VALIDATION, "p1_engines", ("| Hall ({hall_mN:g} mN) | {hall_p_pd} / {hall_p_ad} | {hall_a_pd} / {hall_a_ad} | "
     "{hall_p[propellant_used_kg]:.3f} kg |")),
    (VALIDATION, "p1_engines", ("| µCAT ({ucat_mN:g} mN) | {ucat_p_pd} / {ucat_p_ad} | {ucat_a_pd} / {ucat_a_ad} | "
     "{ucat_p[propellant_used_kg]:.3f} kg |")),
    (VALIDATION, "p1_engines", ("| µPPT ({uppt_mN:g} mN) | {uppt_p_pd} / {uppt_p_ad} | {uppt_a_pd} / {uppt_a_ad} | "
     "{uppt_p[propellant_used_kg]:.3f} kg |")),
    (VALIDATION, "p1_engines", ("the electrospray fires {es_p[thruster_on_time_h]:.0f} h in 20 days with physical "
     "thrust ({es_a[thruster_on_time_h]:.0f} h to deorbit with idealised thrust)")),
    (VALIDATION, "p1_engines", "Compute time of each 20-day run: {compute_min_s:.1f}–{compute_max_s:.1f} s"),
    # R2: the Floquet sweep of the shipped electrospray scenario
    (VALIDATION, "p1_floquet", "({bx_min_uT:.1f}–{bx_max_uT:.1f} µT; period {period_s:.1f} s"),
    (VALIDATION, "p1_floquet", "max Re λ ≤ {max_as_printed_txt} 1/s (as printed, at ±10°/s) and ≤ {max_fp_txt} 1/s"),
    (VALIDATION, "p1_floquet", "ωx = 0: max Re λ = {wx0_txt} 1/s"),
    # R11: the P1 Monte Carlo campaigns (docs/validation/p1_montecarlo_*_summary.json)
    (VALIDATION, "p1_mc_physical", "| runs deorbited within 20 days | all 1000 | **{deorbited_txt}** |"),
    (VALIDATION, "p1_mc_physical", "| {final_perigee_altitude_km} |"),
    (VALIDATION, "p1_mc_physical", "| {tracking_error_deg_median_after_1d} in every run (mean {track_mean:.2f}°) |"),
    (VALIDATION, "p1_mc_physical", "| {tracking_error_deg_max_after_1d} |"),
    (VALIDATION, "p1_mc_physical", "| {thruster_duty_fraction} |"),
    (VALIDATION, "p1_mc_physical", "| {propellant_used_kg} kg |"),
    (VALIDATION, "p1_mc_physical", "Runs took {run_min_s:.1f}–{run_max_s:.1f} s each"),
    (VALIDATION, "p1_mc_ideal", "| **{deorbited_txt}** |"),
    (VALIDATION, "p1_mc_ideal", "| {deorbit_time_days} |"),
    (VALIDATION, "p1_mc_ideal", "| {tracking_error_deg_median_after_1d} (mean {track_mean:.2f}°) |"),
    (VALIDATION, "p1_mc_ideal", "| {tracking_error_deg_max_after_1d} |"),
    (VALIDATION, "p1_mc_ideal", "| {thruster_duty_fraction} |"),
    (VALIDATION, "p1_mc_ideal", "| {propellant_used_kg} kg |"),
    (VALIDATION, "p1_mc_ideal", "every run deorbits, in {deorbit_range_short} days"),
    # D3 aerodynamic stability and the R26 lifetimes
    (VALIDATION, "d3_stability", ("**{us76_km:.0f} km** with US76 ({us76_diff} km); NRLMSISE-00 averaged over "
     "latitude and local time, 2018-06-01: **{f70_km:.0f} km** at F10.7 = 70, **{f150_km:.0f} km** at 150 "
     "({f150_diff} km), **{f250_km:.0f} km** at 250")),
    (VALIDATION, "r26_lifetime", ("**{with_face_yr:.1f} yr** with 0.5 m² + a {face_m2:.3f} m² 12U face "
     "({booms_only_yr:.1f} yr with 0.5 m² alone), **{face_only_yr:.0f} yr** without the booms")),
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
    _p1(run, s, out)
    _stability(run, s, out)
    return out


def _minus(x: float, spec: str) -> str:
    """A number as the docs print it: a typographic minus."""
    return format(x, spec).replace("-", "−")


def _sci(x: float, digits: int = 1) -> str:
    """1.4e−2 (``digits`` decimals, the exponent without padding), as the docs print a BER."""
    mantissa, exponent = f"{x:.{digits}e}".split("e")
    return f"{_minus(float(mantissa), f'.{digits}f')}e{_minus(int(exponent), 'd')}"


def _sci_bound(x: float, digits: int) -> str:
    """An upper bound of ``x`` printed like :func:`_sci`: the mantissa rounded up, so "≤ bound" holds."""
    exponent = math.floor(math.log10(abs(x)))
    mantissa = math.ceil(x / 10.0**exponent * 10**digits) / 10**digits
    return f"{_minus(mantissa, f'.{digits}f')}e{_minus(exponent, 'd')}"


def _km(x: float) -> str:
    """A drop in km as the engine table prints it: one decimal below 10 km, none above."""
    return f"{x:.1f}" if abs(x) < 10.0 else f"{x:.0f}"


ENGINE_KEYS = {"electrospray": "es", "uppt": "uppt", "hall": "hall", "cat": "cat", "ucat": "ucat"}
"""The engines of docs/validation/p1_engines.json in the order VALIDATION lists them in R12."""
P1_TABLE1_THRUST_MN = {"electrospray": 1.8, "uppt": 0.04, "hall": 0.1, "cat": 0.5, "ucat": 0.05}
"""P1 Table 1's thrusts, which VALIDATION divides the a-decay by (R12); the core's catalogue holds the same
values (spacecraft/thruster.rs) but does not expose them to Python."""


def _range(m: dict[str, Any], spec: str) -> str:
    return f"{m['min']:{spec}}–{m['max']:{spec}}"


def _p1(run: str, s: dict[str, Any], out: dict[str, Any]) -> None:
    if run == "p1_engines":
        per = {"physical": [], "anti_velocity": []}
        for engine, key in ENGINE_KEYS.items():
            for model, m in (("physical", "p"), ("anti_velocity", "a")):
                rec = s[f"{engine}/{model}"]
                out[f"{key}_{m}"] = {**rec, "hours": rec["end_time_days"] * HOURS_PER_DAY}
                out[f"{key}_{m}_pd"] = _km(rec["perigee_drop_km"])
                out[f"{key}_{m}_ad"] = _km(rec["a_drop_km"])
                rate = rec["a_drop_km"] / P1_TABLE1_THRUST_MN[engine]
                per[model].append(f"{rate:.0f}" + ("*" if rec["deorbited"] else ""))
            out[f"{key}_mN"] = P1_TABLE1_THRUST_MN[engine]
        out["per_mN_physical"] = ", ".join(per["physical"])
        out["per_mN_anti"] = ", ".join(per["anti_velocity"])
        times = [rec["compute_s"] for rec in s.values()]
        out["compute_min_s"], out["compute_max_s"] = min(times), max(times)
    if run.startswith("p1_mc_"):
        m = s["metrics"]
        prop = ".4f" if run == "p1_mc_physical" else ".3f"
        dead = m["deorbited"]
        out["deorbited_txt"] = f"{dead['true']} / {dead['count']}"
        p = m["final_perigee_altitude_km"]
        out["final_perigee_altitude_km"] = f"{_range(p, '.0f')} km (mean {p['mean']:.0f}, σ {p['std']:.0f})"
        t = m.get("deorbit_time_days", {})
        if t.get("count"):
            out["deorbit_time_days"] = f"{_range(t, '.2f')} days (mean {t['mean']:.2f}, σ {t['std']:.2f})"
            out["deorbit_range_short"] = _range(t, ".1f")
        out["tracking_error_deg_median_after_1d"] = (
            _range(m["tracking_error_deg_median_after_1d"], ".2f") + "°"
        )
        out["track_mean"] = m["tracking_error_deg_median_after_1d"]["mean"]
        out["tracking_error_deg_max_after_1d"] = _range(m["tracking_error_deg_max_after_1d"], ".1f") + "°"
        out["thruster_duty_fraction"] = _range(m["thruster_duty_fraction"], ".3f")
        out["propellant_used_kg"] = _range(m["propellant_used_kg"], prop)
        out["run_min_s"] = s["timing"]["per_run_s"]["min"]
        out["run_max_s"] = s["timing"]["per_run_s"]["max"]
    if run == "p1_floquet":
        out["bx_min_uT"], out["bx_max_uT"] = s["bx_range_uT"]
        out["max_as_printed_txt"] = _sci_bound(max(s["max_real_exponent_per_s"]), 2)
        out["max_fp_txt"] = _sci_bound(max(s["max_real_exponent_per_s_first_principles"]), 1)
        wx0 = s["wx_deg_s"].index(min(s["wx_deg_s"], key=abs))
        out["wx0_txt"] = _sci(s["max_real_exponent_per_s"][wx0], 4)


def _stability(run: str, s: dict[str, Any], out: dict[str, Any]) -> None:
    if run == "d3_stability":
        for row in s["rows"]:
            key = "us76" if row["atmosphere"] == "us76" else f"f{row['f107']:.0f}"
            out[f"{key}_km"] = row["crossover_altitude_km"]
            out[f"{key}_diff"] = _minus(row["difference_from_paper_km"], ".0f")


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


R26_MASS_KG, R26_CD, R26_BOOMS_M2 = 15.0, 2.2, 0.5
"""R26 (D3 paper §2): a 12U, 15 kg CubeSat with +0.5 m² of booms; C_d 2.2 is our assumption."""
R26_FACE_M2 = 0.2263**2
"""The 12U face, 226.3 mm square (CubeSat design specification)."""


def r26_lifetimes(step_km: float = 0.05) -> dict[str, Any]:
    """Circular-orbit decay time from 700 to 100 km, t = ∫ dh / (ρ(h) √(μ a) C_d A / m), US76 density."""
    import numpy as np
    from deorbit import _native
    from deorbit.scenario.base import MU_EARTH_M3_S2, R_EARTH_EQ_KM

    h_km = np.arange(100.0, 700.0 + step_km / 2, step_km)
    rho = np.array([_native.density_kg_m3("us76", float(h)) for h in h_km])
    a_m = (R_EARTH_EQ_KM + h_km) * 1e3
    per_area = 1.0 / (rho * np.sqrt(MU_EARTH_M3_S2 * a_m) * R26_CD / R26_MASS_KG)  # s per m, times 1/A
    seconds_per_m2 = float(np.trapezoid(per_area, h_km * 1e3))
    year_s = 365.25 * 86400.0
    return {
        "face_m2": R26_FACE_M2,
        "with_face_yr": seconds_per_m2 / (R26_BOOMS_M2 + R26_FACE_M2) / year_s,
        "booms_only_yr": seconds_per_m2 / R26_BOOMS_M2 / year_s,
        "face_only_yr": seconds_per_m2 / R26_FACE_M2 / year_s,
    }


def _floquet() -> dict[str, Any]:
    from deorbit.analysis.floquet import run_floquet, wx_grid_deg_s
    from deorbit.scenario import load_scenario

    scn = load_scenario(str(ROOT / "scenarios/p1/electrospray.toml"), kinds=("p1",), purpose="floquet")
    grid = wx_grid_deg_s(-10.0, 10.0, 0.1)
    return run_floquet(scn, None, grid, ("as_printed", "first_principles"), plots=False)


def run_python(name: str) -> dict[str, Any]:
    """The summary of one of :data:`PY_RUNS`, computed in this process."""
    print(f"{name}: {PY_RUNS[name]}", file=sys.stderr, flush=True)
    if name == "p1_floquet":
        return _floquet()
    if name == "d3_stability":
        from deorbit.analysis.d3_stability import stability_table

        return {"rows": stability_table()}
    return r26_lifetimes()


def summary_of(store: dict[str, Any], run: str) -> dict[str, Any]:
    """A run's summary: stored, or read from the file another script wrote (:data:`FILES`)."""
    if run in FILES:
        return json.loads((ROOT / FILES[run][0]).read_text(encoding="utf-8"))
    return store["runs"][run]["summary"]


def file_record(name: str) -> dict[str, Any]:
    path, command = FILES[name]
    commit, date = _git("log", "-1", "--format=%h %cd", "--date=format:%Y-%m-%d", "--", path).split()
    return {"command": command, "file": path, "commit": commit, "date": date}


def run_one(name: str) -> dict[str, Any]:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out"
        cmd = [sys.executable, "-m", "deorbit.cli", *RUNS[name], "-o", str(out)]
        print(f"{name}: deorbit {' '.join(RUNS[name])} -o DIR", file=sys.stderr, flush=True)
        subprocess.run(cmd, cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
        return json.loads((out / "summary.json").read_text(encoding="utf-8"))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "--only", action="append", choices=sorted(RUNS) + sorted(PY_RUNS), help="re-run only these runs"
    )
    ap.add_argument("--check", action="store_true", help="no runs: check the docs against the stored file")
    ap.add_argument(
        "--requote", action="store_true", help="no runs: re-render the quotes from the stored runs"
    )
    args = ap.parse_args(argv)
    store = json.loads(STORE.read_text(encoding="utf-8")) if STORE.exists() else {"runs": {}}
    if not (args.check or args.requote):
        dirty = bool(_git("status", "--porcelain", "--untracked-files=no"))
        for name in args.only or sorted(RUNS) + sorted(PY_RUNS):
            cli = name in RUNS
            store["runs"][name] = {
                "command": "deorbit " + " ".join(RUNS[name]) + " -o DIR" if cli else PY_RUNS[name],
                "commit": _git("rev-parse", "--short", "HEAD") + ("+changes" if dirty else ""),
                "date": dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M UTC"),
                "summary": run_one(name) if cli else run_python(name),
            }
    if not args.check:
        for name in FILES:
            store["runs"][name] = file_record(name)
        store["quotes"] = [
            {"doc": doc, "run": run, "text": render(run, template, summary_of(store, run))}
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
