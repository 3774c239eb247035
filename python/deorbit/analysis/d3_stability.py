"""The altitude below which the D3 dart is aerodynamically stable (Omar & Bevilacqua 2019 §2: "up to an
altitude of 700 km"; docs/models.md, "Aerodynamic stability altitude").

Our criterion: the peak aerodynamic restoring torque of the fully deployed dart (facet model, over angles of
attack up to 90 deg) exceeds the peak gravity-gradient torque of the same dart, (3 mu / 2 r^3)(J_max - J_min).
The density is the atmosphere model's, averaged over latitudes and local times at the epoch.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from deorbit import _native
from deorbit.errors import InputError
from deorbit.sims.fields import Field, FieldMap, call_core

PAPER_STABILITY_ALTITUDE_KM = 700.0
"""The paper's figure (§2)."""
KM = 1000.0
_DEFAULTS = _native.d3_stability_defaults()
"""The core's defaults of the sweep (SI): every default below is read from it."""
DEFAULT_ALTITUDES_KM = tuple(h / KM for h in _DEFAULTS["altitudes_m"])
CHUNK_ALTITUDES = 200
"""Altitudes per core call (a few tenths of a second): Ctrl-C is seen between calls."""
FIELDS = FieldMap({"altitudes_m": Field("altitudes_km", KM, "km")})
"""The sweep's arguments (km) <-> the core's `StabilitySweep` fields (m); the crossover band is the core's
default (not an argument here)."""


def stability_altitude(
    atmosphere: str = _DEFAULTS["atmosphere"],
    epoch: str = _DEFAULTS["epoch"],
    f107: float = _DEFAULTS["f107"],
    f107a: float = _DEFAULTS["f107a"],
    ap: float = _DEFAULTS["ap"],
    lengths_m: Sequence[float] | None = None,
    altitudes_km: Sequence[float] = DEFAULT_ALTITUDES_KM,
) -> dict[str, Any]:
    """Peak torques over ``altitudes_km`` and the crossover altitude (km; None outside the core's crossover
    band, 200-1000 km).

    ``atmosphere``: ``us76`` (the standard atmosphere), ``exponential`` or ``nrlmsise00`` (with the constant
    indices ``f107``, ``f107a``, ``ap``). ``lengths_m``: the four boom lengths (default: fully deployed).
    The defaults and the ranges are the core's (`StabilitySweep`).

    The altitudes are computed in chunks of CHUNK_ALTITUDES, so Ctrl-C is seen between chunks (the core
    refuses more than its ``count.sweep_points`` altitudes)."""
    altitudes = list(altitudes_km)
    from deorbit.schema import limits

    most = int(limits()["count.sweep_points"][1])
    chunks = [altitudes[i : i + CHUNK_ALTITUDES] for i in range(0, len(altitudes), CHUNK_ALTITUDES)]
    if len(altitudes) > most or not altitudes:
        chunks = [altitudes]  # (refused by the core, with its message)
    sweep: dict[str, Any] = {"atmosphere": atmosphere, "epoch": epoch, "f107": f107, "f107a": f107a, "ap": ap}
    if lengths_m is not None:
        sweep["lengths_m"] = list(lengths_m)
    parts = []
    for k, chunk in enumerate(chunks):
        try:
            part = call_core(
                FIELDS, _native.d3_stability, {**sweep, "altitudes_m": FIELDS.each_si("altitudes_m", chunk)}
            )
        except InputError as exc:
            raise _in_chunk(exc, k * CHUNK_ALTITUDES) from None
        parts.append(part)
    res: dict[str, Any] = {
        "crossover_altitude_km": None
        if parts[0]["crossover_altitude_m"] is None
        else parts[0]["crossover_altitude_m"] / KM,
        "peak_alpha_deg": math.degrees(parts[0]["peak_alpha_rad"]),
        "peak_restoring_torque_per_q_m3": parts[0]["peak_restoring_torque_per_q_m3"],
        "altitudes_km": np.asarray(altitudes, dtype=float),
    }
    for key in ("density_kg_m3", "aero_peak_N_m", "gravity_gradient_peak_N_m"):
        res[key] = np.concatenate([p[key] for p in parts])
    res["atmosphere"] = atmosphere
    return res


def _in_chunk(exc: InputError, offset: int) -> InputError:
    """``exc`` of a chunk's altitude ``altitudes_km[i]`` told at its index in the whole list."""
    field = getattr(exc, "field", "")
    if offset and field.startswith("altitudes_km["):
        i = int(field[len("altitudes_km[") : -1])
        text = str(exc).replace(field, f"altitudes_km[{i + offset}]", 1)
        new = type(exc)(text)
        for name, value in vars(exc).items():
            setattr(new, name, value)
        new.field = f"altitudes_km[{i + offset}]"
        return new
    return exc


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
