"""The altitude below which the D3 dart is aerodynamically stable (Omar & Bevilacqua 2019 §2: "up to an
altitude of 700 km"; docs/models.md, "Aerodynamic stability altitude").

Our criterion: the peak aerodynamic restoring torque of the fully deployed dart (facet model, over angles of
attack up to 90 deg) exceeds the peak gravity-gradient torque of the same dart, (3 mu / 2 r^3)(J_max - J_min).
The density is the atmosphere model's, averaged over latitudes and local times at the epoch.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from deorbit import _native

PAPER_STABILITY_ALTITUDE_KM = 700.0
"""The paper's figure (§2)."""
DEFAULT_ALTITUDES_KM = tuple(float(h) for h in range(300, 1001, 25))
CHUNK_ALTITUDES = 200
"""Altitudes per core call (a few tenths of a second): Ctrl-C is seen between calls."""
CROSSOVER_RANGE_KM = (200.0, 1000.0)
"""Where the crossover altitude is searched (the core's defaults)."""


def stability_altitude(
    atmosphere: str = "us76",
    epoch: str = "2018-06-01T00:00:00Z",
    f107: float = 150.0,
    f107a: float = 150.0,
    ap: float = 4.0,
    lengths_m: Sequence[float] | None = None,
    altitudes_km: Sequence[float] = DEFAULT_ALTITUDES_KM,
) -> dict[str, Any]:
    """Peak torques over ``altitudes_km`` and the crossover altitude (km; None outside 200-1000 km).

    ``atmosphere``: ``us76`` (the standard atmosphere), ``exponential`` or ``nrlmsise00`` (with the constant
    indices ``f107``, ``f107a``, ``ap``). ``lengths_m``: the four boom lengths (default: fully deployed).

    The altitudes are computed in chunks of CHUNK_ALTITUDES, so Ctrl-C is seen between chunks (the core
    refuses more than its ``count.sweep_points`` altitudes)."""
    altitudes = list(altitudes_km)
    from deorbit.schema import limits

    most = int(limits()["count.sweep_points"][1])
    chunks = [altitudes[i : i + CHUNK_ALTITUDES] for i in range(0, len(altitudes), CHUNK_ALTITUDES)]
    if len(altitudes) > most or not altitudes:
        chunks = [altitudes]  # (refused by the core, with its message)
    parts = []
    for chunk in chunks:
        parts.append(
            _native.d3_stability(
                chunk,
                atmosphere=atmosphere,
                epoch=epoch,
                f107=f107,
                f107a=f107a,
                ap=ap,
                lengths_m=None if lengths_m is None else list(lengths_m),
                lo_km=CROSSOVER_RANGE_KM[0],
                hi_km=CROSSOVER_RANGE_KM[1],
            )
        )
    res = parts[0]
    for key in ("altitudes_km", "density_kg_m3", "aero_peak_N_m", "gravity_gradient_peak_N_m"):
        res[key] = np.concatenate([p[key] for p in parts])
    res["atmosphere"] = atmosphere
    return res


def stability_table(solar_f107: Sequence[float] = (70.0, 150.0, 250.0)) -> list[dict[str, Any]]:
    """The crossover with US76 and with NRLMSISE-00 at low, moderate and high solar activity."""
    rows = [{"atmosphere": "us76", "f107": None, **_crossover(stability_altitude("us76"))}]
    for f in solar_f107:
        res = stability_altitude("nrlmsise00", f107=f, f107a=f)
        rows.append({"atmosphere": "nrlmsise00", "f107": f, **_crossover(res)})
    return rows


def _crossover(res: dict[str, Any]) -> dict[str, Any]:
    h = res["crossover_altitude_km"]
    return {
        "crossover_altitude_km": h,
        "difference_from_paper_km": None if h is None else h - PAPER_STABILITY_ALTITUDE_KM,
    }


def plot_stability(res: dict[str, Any], path: Path) -> Path:
    """Both peak torques against altitude, with the crossover and the paper's 700 km."""
    from deorbit.plots import pyplot, save_figure

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 3.8))
    h = np.asarray(res["altitudes_km"])
    ax.semilogy(h, res["aero_peak_N_m"], label="peak aerodynamic restoring")
    ax.semilogy(h, res["gravity_gradient_peak_N_m"], label="peak gravity gradient")
    if res["crossover_altitude_km"] is not None:
        ax.axvline(res["crossover_altitude_km"], color="k", lw=0.8, label="crossover")
    ax.axvline(PAPER_STABILITY_ALTITUDE_KM, color="k", ls="--", lw=0.8, label="paper: 700 km")
    ax.set_xlabel("altitude (km)")
    ax.set_ylabel("torque (N m)")
    ax.legend(fontsize=8)
    ax.set_title(f"D3 dart, four booms out ({res['atmosphere']})")
    return save_figure(fig, Path(path))


__all__ = ["PAPER_STABILITY_ALTITUDE_KM", "plot_stability", "stability_altitude", "stability_table"]
