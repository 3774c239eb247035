"""Files and text of `deorbit power`: summary.json, the CSV time series, the Fig 18 analogue (D3 paper
§6.1) and the printed summary of :func:`deorbit.analysis.power.analyse`."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from deorbit.analysis.power import FACES
from deorbit.sims.units import HOUR_S


def plot_fig18(series: dict[str, Any], summary: dict[str, Any], path: Path) -> Path:
    """The Fig 18 analogue: generation per panel and in total, and the state of charge, over the run."""
    from deorbit.plots import pyplot, save_figure

    plt = pyplot()
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8.0, 6.0), sharex=True)
    hours = series["t_s"] / HOUR_S
    for face in FACES:
        if summary["per_panel"][face]["max_power_W"] > 0.0:
            ax1.plot(hours, series[f"P_{face}_W"], lw=0.8, label=f"{face} panel")
    ax1.plot(hours, series["P_total_W"], color="k", lw=1.0, label="total")
    ax1.plot(hours, series["load_W"], color="0.45", lw=1.0, ls="--", label="load")
    ax1.set_ylabel("power (W)")
    ax1.set_title(
        f"{summary['name']}: orbit average {summary['orbit_average_power_W']:.2f} W, "
        f"eclipse fraction {summary['eclipse_fraction']:.2f} ({summary['eclipse_model']}), "
        f"beta {round(summary['beta_deg'], 1) + 0.0:.1f} deg",  # never "-0.0"
        fontsize=9,
    )
    ax1.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))  # outside the data
    ax2.plot(hours, 100.0 * series["soc"], color="tab:green")
    ax2.axhline(50.0, color="tab:red", lw=0.6, ls=":", label="50 %")
    ax2.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax2.set_ylabel("state of charge (%)")
    ax2.set_xlabel("time (h)")
    return save_figure(fig, path)


def write_outputs(result: dict[str, Any], out_dir: str | Path, csv_step_s: float) -> dict[str, Any]:
    """summary.json, power_timeseries.csv (every ``csv_step_s``) and fig18_power.png in ``out_dir``."""
    import numpy as np

    from deorbit._io import staged_output_dir, write_json, write_table

    summary, series = dict(result["summary"]), result["series"]
    t = series["t_s"]
    every = max(1, round(csv_step_s / float(t[1] - t[0]))) if len(t) > 1 else 1
    picked = {k: np.asarray(v, dtype=float)[::every] for k, v in series.items()}
    with staged_output_dir(out_dir) as stage:
        csv = write_table(stage / "power_timeseries.csv", picked, fmt="csv")
        png = plot_fig18(series, summary, stage / "fig18_power.png")
        summary["files"] = {"timeseries": csv.name, "plot": png.name}
        write_json(stage / "summary.json", summary)
    return summary


def format_summary(s: dict[str, Any]) -> str:
    head = (
        f"{s['name']}: {s['altitude_km']:g} km, i = {s['inclination_deg']:g} deg, beta {s['beta_deg']:.1f} deg, "
        f"{s['attitude']} attitude, {s['eclipse_model']} shadow, {s['propagation']} orbit"
    )
    average = (
        f"orbit average {s['orbit_average_power_W']:.3f} W, {s['energy_per_orbit_J']:.0f} J per orbit; "
        f"Table 1 load {s['table1_average_load_W']:.3f} W, margin {s['margin_W']:+.3f} W"
    )
    lines = [
        head,
        f"period {s['period_s']:.1f} s, eclipse fraction {s['eclipse_fraction']:.3f}",
        average,
        "  panel  average W  energy J",
    ]
    for face, p in s["per_panel"].items():
        lines.append(f"  {face:>5}  {p['orbit_average_power_W']:9.3f}  {p['energy_per_orbit_J']:8.0f}")
    lines.append(
        f"battery {s['battery_capacity_Wh']:g} Wh over {s['duration_h']:.1f} h: state of charge "
        f"{100 * s['initial_soc']:.0f} % -> {100 * s['final_soc']:.1f} % (min {100 * s['min_soc']:.1f} %), "
        f"{s['shed_events']} shedding events; longest time without generation "
        f"{s['longest_generation_gap_s'] / 60.0:.1f} min"
    )
    return "\n".join(lines)
