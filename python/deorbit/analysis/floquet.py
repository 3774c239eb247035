"""P1 Floquet stability analysis (P1 §III.B, eqs 8–21; docs/models.md#p1-floquet-analysis): the reduced
4-state periodic closed loop, built from a scenario's spacecraft, gains and orbit, swept over the spin
rate ωx."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from deorbit import _native
from deorbit._io import write_json, write_table
from deorbit.errors import InputError
from deorbit.schema import limits

VARIANTS = ("as_printed", "first_principles")


MAX_WX_DEG_S = 360.0
"""The fastest spin of the sweep (one turn a second; P1 sweeps ±10 deg/s): the cost of a grid point grows
with |ωx|."""


def wx_grid_deg_s(wx_min: float, wx_max: float, step: float) -> np.ndarray:
    if not (math.isfinite(wx_min) and math.isfinite(wx_max) and wx_max >= wx_min):
        raise InputError(f"invalid --wx-min-deg-s/--wx-max-deg-s: need min <= max, got {wx_min}, {wx_max}")
    for flag, wx in (("--wx-min-deg-s", wx_min), ("--wx-max-deg-s", wx_max)):
        if abs(wx) > MAX_WX_DEG_S:
            raise InputError(
                f"invalid {flag}: |{wx:g}| deg/s is beyond the {MAX_WX_DEG_S:g} deg/s the sweep allows "
                "(one turn a second)"
            )
    if not (math.isfinite(step) and step > 0):
        raise InputError(f"invalid --wx-step-deg-s: must be > 0, got {step}")
    span = (wx_max - wx_min) / step  # (inf for a step of 1e-308: compared before it is rounded)
    most = int(limits()["count.floquet_points"][1])
    n = round(span) + 1 if span < most else most + 1
    if n > most:
        raise InputError(
            f"invalid --wx-step-deg-s: {step:g} deg/s from {wx_min:g} to {wx_max:g} deg/s is "
            f"{n if span < most else f'more than {most}'} grid points; at most {most} (a step of at least "
            f"{(wx_max - wx_min) / (most - 1):.3g} deg/s)"
        )
    return wx_min + step * np.arange(n)


def closed_form_wx0(
    mean_b_t: float, max_b_t: float, j_yy: float, j_zz: float, k1: float, k2: float
) -> float | None:
    """Exact max Re λ at ωx = 0 when both axes are underdamped for all t:
    each axis s² + (b k2/J)s + b k1/J = 0; Liouville gives |μ|² = exp(−k2⟨b⟩T/J) for the complex pair."""
    vals = []
    for j in (j_yy, j_zz):
        if max_b_t * k2 * k2 / (j * j) >= 4.0 * k1 / j:
            return None
        vals.append(-k2 * mean_b_t / (2.0 * j))
    return max(vals)


def orbit_plane(orbit: Any) -> tuple[float, float, float]:
    """Semi-major axis (m), inclination and RAAN (rad) of a scenario's orbit, given as elements or as a
    Cartesian state (its osculating elements; the reduced model's orbit is circular)."""
    if orbit.r_gcrf_m is not None:
        a_m, _e, inc_rad, raan_rad, _argp, _ta = orbit.elements_si()
        return a_m, inc_rad, raan_rad
    return orbit.a_km() * 1000.0, math.radians(orbit.inclination_deg), math.radians(orbit.raan_deg)


def analyse(
    scn: Any,
    wx_deg_s: np.ndarray,
    variants: tuple[str, ...] = ("as_printed",),
    n_samples: int = 512,
    progress: bool = False,
) -> dict[str, Any]:
    """Runs the sweep for each variant (with a progress bar on stderr if ``progress``). `scn` is a
    P1Scenario."""
    from deorbit.progress import progress_bar

    j = scn.spacecraft.inertia_kg_m2
    a_m, inc_rad, raan_rad = orbit_plane(scn.orbit)
    common = {
        "j_xx_kg_m2": j.xx,
        "j_yy_kg_m2": j.yy,
        "j_zz_kg_m2": j.zz,
        "k1": scn.control.k1,
        "k2": scn.control.k2,
        "a_m": a_m,
        "inc_rad": inc_rad,
        "raan_rad": raan_rad,
        "epoch": scn.epoch,
        "field": scn.environment.magnetic_field,
        "wx_grid_rad_s": [math.radians(w) for w in wx_deg_s],
        "n_samples": n_samples,
    }
    out: dict[str, Any] = {"wx_deg_s": np.asarray(wx_deg_s), "variants": {}}
    for v in variants:
        try:
            with progress_bar(f"floquet {v}", progress) as cb:
                res = _native.floquet_analysis(variant=v, progress=cb, **common)
        except InputError as exc:
            if "wx_rad_s" not in str(exc):
                raise
            raise InputError(
                "invalid --wx-min-deg-s/--wx-max-deg-s: the spin rates are too fast for the reduced model's "
                f"time step with this scenario's inertia and gains (the core says: {exc})"
            ) from None
        out["variants"][v] = res
        out["period_s"] = res["period_s"]
        out["bx_samples_T"] = np.asarray(res["bx_samples_T"])
    b = out["bx_samples_T"]
    out["bx_min_T"], out["bx_max_T"], out["bx_mean_T"] = float(b.min()), float(b.max()), float(b.mean())
    out["closed_form_wx0_per_s"] = closed_form_wx0(
        float(b.mean()), float(b.max()), j.yy, j.zz, scn.control.k1, scn.control.k2
    )
    out["products_of_inertia_ignored"] = any(abs(x) > 0 for x in (j.xy, j.xz, j.yz))
    return out


def run_floquet(
    scn: Any,
    out_dir: Path | None,
    wx_deg_s: np.ndarray,
    variants: tuple[str, ...],
    plots: bool = True,
    progress: bool = False,
) -> dict[str, Any]:
    res = analyse(scn, wx_deg_s, variants, progress=progress)
    primary = res["variants"][variants[0]]
    summary: dict[str, Any] = {
        "scenario": scn.name,
        "variant": variants[0],
        "period_s": res["period_s"],
        "bx_range_uT": [res["bx_min_T"] * 1e6, res["bx_max_T"] * 1e6],
        "wx_deg_s": [float(w) for w in res["wx_deg_s"]],
        "max_real_exponent_per_s": [float(x) for x in primary["max_real_exponent_per_s"]],
        "stable": bool(primary["stable"]),
        "closed_form_wx0_per_s": res["closed_form_wx0_per_s"],
        "products_of_inertia_ignored": res["products_of_inertia_ignored"],
    }
    for v in variants[1:]:
        summary[f"max_real_exponent_per_s_{v}"] = [
            float(x) for x in res["variants"][v]["max_real_exponent_per_s"]
        ]
        summary[f"stable_{v}"] = bool(res["variants"][v]["stable"])
    if out_dir is not None:
        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        cols = {"wx_deg_s": res["wx_deg_s"]}
        for v in variants:
            cols[f"max_real_exponent_per_s_{v}"] = np.asarray(res["variants"][v]["max_real_exponent_per_s"])
        write_table(out_dir / "floquet", cols, "csv")
        write_json(out_dir / "floquet.json", summary)
        if plots:
            from deorbit.plots import pyplot, save_figure

            plt = pyplot()
            fig, (ax, ax_log) = plt.subplots(2, 1, figsize=(7, 5.6), sharex=True)
            for v in variants:
                lam = np.asarray(res["variants"][v]["max_real_exponent_per_s"], dtype=float)
                ax.plot(res["wx_deg_s"], lam, label=v.replace("_", " "))
                # near ±10 deg/s the as-printed exponent is ≈ −5e-5: on a linear axis it sits on the zero line
                ax_log.semilogy(res["wx_deg_s"], np.where(lam < 0.0, -lam, np.nan))
            ax.axhline(0.0, color="k", lw=0.6)
            ax.set_ylabel("max Re(λ) (1/s)")
            ax.legend()
            ax_log.set_xlabel("ω_x (deg/s)")
            ax_log.set_ylabel("−max Re(λ) (1/s, log)\n(stability margin)")
            ax.set_title(f"{scn.name}: Floquet exponents of the reduced closed loop (P1 Fig 4)")
            save_figure(fig, out_dir / "fig04_floquet.png")
    return summary
