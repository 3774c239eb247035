"""The figure of `deorbit thermal -o DIR`: equilibrium temperatures of a deployed D3 boom (D3 paper §6.3).

Left: a sunlit boom's temperature against the sun's incidence on its face (0 deg: square on, the hot case
of the table) for each coating, the Earth below it; right: the same coatings in eclipse (Earth infrared
only), level and edge-on. Both come from :func:`deorbit.analysis.thermal.equilibrium_temperature_K` with
the table's inputs, so the figure and the table agree at 0 deg.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from deorbit.plots import pyplot, save_figure

THERMAL_FIGURE = "boom_temperatures.png"
INCIDENCE_STEP_DEG = 1.0


def boom_temperature_plot(table: dict[str, Any], path: Path, title: str = "") -> Path:
    """Sunlit temperature vs sun incidence (deg C) per coating, and the eclipse cases as bars."""
    from deorbit.analysis.thermal import COATINGS, ZERO_C_K, equilibrium_temperature_K

    plt = pyplot()
    kw = {
        "altitude_km": table["altitude_km"],
        "albedo": table["albedo"],
        "earth_ir_W_m2": table["earth_ir_W_m2"],
    }
    incidence = np.arange(0.0, 90.0 + INCIDENCE_STEP_DEG / 2, INCIDENCE_STEP_DEG)
    fig, axs = plt.subplots(1, 2, figsize=(10, 4.2), gridspec_kw={"width_ratios": [1.6, 1.0]})
    names = [r["coating"] for r in table["rows"]]
    coatings = {c.name: c for c in COATINGS}
    for k, row in enumerate(table["rows"]):
        c = coatings.get(row["coating"])
        if c is None:
            continue
        temps = [
            equilibrium_temperature_K(c.alpha, c.epsilon, sunlit=True, sun_incidence_deg=i, **kw) - ZERO_C_K
            for i in incidence
        ]
        label = f"{c.name} (α {c.alpha:.2f}, ε {c.epsilon:.2f})"
        axs[0].plot(incidence, temps, color=f"C{k}", lw=1.2, label=label)
        axs[0].plot([0.0], [row["hot_C"]], "o", color=f"C{k}", ms=4)
    axs[0].set_xlabel("sun incidence on the boom face (deg; 0 = square on)")
    axs[0].set_ylabel("equilibrium temperature (°C)")
    axs[0].set_title("sunlit, Earth below (dots: the table's hot case)", fontsize=9)
    axs[0].legend(fontsize=7, loc="lower left")
    x = np.arange(len(names))
    width = 0.38
    cold = [r["cold_C"] for r in table["rows"]]
    edge = [r["cold_edge_on_C"] for r in table["rows"]]
    axs[1].bar(x - width / 2, cold, width, color="C0", label="level (Earth below)")
    axs[1].bar(x + width / 2, edge, width, color="C9", label="edge-on (plane through nadir)")
    for xi, a, b in zip(x, cold, edge):  # each value inside its bar, just above the bar's end
        axs[1].text(xi - width / 2, a, f"{a:.0f}", ha="center", va="bottom", fontsize=7, color="w")
        axs[1].text(xi + width / 2, b, f"{b:.0f}", ha="center", va="bottom", fontsize=7, color="k")
    axs[1].set_xticks(x, [n.split(" (")[0] for n in names], fontsize=7, rotation=15, ha="right")
    axs[1].set_ylabel("equilibrium temperature (°C)")
    axs[1].set_title("in eclipse (Earth infrared only)", fontsize=9)
    axs[1].axhline(0.0, color="k", lw=0.6)
    low = min(min(cold), min(edge), 0.0)
    axs[1].set_ylim(1.1 * low, 0.45 * abs(low))  # room above zero for the legend
    axs[1].legend(fontsize=7, loc="upper center", ncol=1)
    head = (
        f"D3 boom equilibrium at {table['altitude_km']:g} km (albedo {table['albedo']:g}, Earth IR "
        f"{table['earth_ir_W_m2']:g} W/m², S {table['solar_flux_W_m2']:g} W/m², two-sided strip)"
    )
    fig.suptitle(f"{title}: {head}" if title else head, fontsize=9)
    return save_figure(fig, path)


def write_thermal_outputs(table: dict[str, Any], out_dir: Path) -> list[Path]:
    """summary.json (the table printed by ``--json``) and the figure."""
    from deorbit._io import write_json

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "summary.json", {"kind": "thermal", **table})
    return [out / "summary.json", boom_temperature_plot(table, out / THERMAL_FIGURE)]


__all__ = ["THERMAL_FIGURE", "boom_temperature_plot", "write_thermal_outputs"]
