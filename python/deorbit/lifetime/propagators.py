"""Orbital lifetime by the orbit-averaged (ISO 27852 method 2) or the numerical (method 1) propagator.

:func:`predict_decay` runs the core's lifetime engine (``deorbit_core::lifetime``):

* ``method="numerical"``: the numerical propagator of ``deorbit propagate`` (Cowell; here J2–J4 about the true pole,
  NRLMSISE-00 drag in the co-rotating atmosphere, DOP853 at rtol 1e-10) from the state down to the re-entry
  altitude;
* ``method="averaged"``: mean elements ``[a, e cos ω, e sin ω, i, Ω]`` with the J2 secular and J3 long-period rates and the drag
  rates averaged over each revolution by quadrature of NRLMSISE-00 around the orbit, integrated with adaptive
  steps of days (Bogacki–Shampine 3(2), tolerance 3e-7, steps at most a quarter of the apsidal or Sun-relative nodal period), started from the mean of one numerical revolution and handed over to the
  numerical propagator for the last revolutions: when the mean apogee falls to 40 km above the re-entry
  altitude, the mean perigee to 10 km above it, or the mean semi-major axis falls more than 6 km per revolution;
* ``method="auto"`` (the rule): the averaged propagator; where it predicts a lifetime below 30 days, the
  numerical one is run instead and reported (it then costs under a few seconds, and nothing is gained by
  averaging); also for an orbit more eccentric than 0.05 at the start (beyond the averaged propagator's validated
  range) whose averaged decay spans fewer than 1500 revolutions.

Beyond LEO (the start's apogee above 2000 km) both include the Moon's and the Sun's gravity (``third_bodies``
in the result).

Both read the space-weather indices from one CSSI-format table (``space_weather_file``, default the shipped
CelesTrak table): the numerical propagator as published (daily values), the averaged one through the table's
continuous-time interpolation. docs/models.md#orbit-averaged-propagator.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime, timedelta
from pathlib import Path
from typing import Any

import numpy as np

from deorbit import _native
from deorbit.errors import InputError
from deorbit.lifetime.teme import _epoch_text
from deorbit.schema import limits
from deorbit.sims.units import DAY_S

__all__ = ["METHODS", "DecayResult", "predict_decay"]

YEAR_S = 365.25 * DAY_S
#: The methods ``predict_decay`` accepts (the core's vocabulary of its ``method`` field).
METHODS = ("auto", "averaged", "numerical")


@dataclass(frozen=True)
class DecayResult:
    """One lifetime prediction. Altitudes are radii minus the equatorial radius (6378.137 km)."""

    reentered: bool  # False: still above the re-entry altitude at the end of the horizon (not an error)
    reentry_utc: datetime | None
    lifetime_days: float | None
    method: str  # the method actually used
    t_days: np.ndarray  # days since the epoch (from the first revolution: one row per mean of a revolution or step)
    mean_altitude_km: np.ndarray  # mean semi-major axis minus the equatorial radius
    perigee_km: np.ndarray
    apogee_km: np.ndarray
    compute_s: float
    #: The span predicted: max_years, or less where the space-weather table ends first.
    horizon_days: float = math.nan
    horizon_limited_by_table: bool = False
    #: Days from the epoch at which the averaged propagator handed over to the numerical one.
    handover_days: float | None = None
    averaged_steps: int = 0
    density_evaluations: int = 0
    numerical_steps: int = 0
    #: The Moon's and the Sun's gravity was included (by default where the start's apogee is above 2000 km).
    third_bodies: bool = False
    extra: dict[str, Any] = field(default_factory=dict)


def _check(key: str, name: str, value: float, si_per_unit: float, unit: str) -> float:
    """`value` (user units) against the core limit `key` (SI), naming `name` in the error."""
    lo, hi, lo_open, hi_open, _ = limits()[key]
    lo_u, hi_u = lo / si_per_unit, hi / si_per_unit
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(f"invalid {name}: expected a number, got {value!r}") from None
    ok = math.isfinite(x) and (x < hi_u if hi_open else x <= hi_u) and (x > lo_u if lo_open else x >= lo_u)
    if not ok:
        sign, hi_sign = (">" if lo_open else ">="), ("<" if hi_open else "<=")
        raise InputError(f"invalid {name}: must be {sign} {lo_u:g} and {hi_sign} {hi_u:g}{unit}; got {value}")
    return x


def _as_datetime(epoch_text: str) -> datetime:
    text = epoch_text.strip().replace("Z", "+00:00").replace("z", "+00:00")
    dt = datetime.fromisoformat(text)
    return dt.replace(tzinfo=UTC) if dt.tzinfo is None else dt.astimezone(UTC)


def predict_decay(
    epoch_utc: str | datetime,
    r_gcrf_m: Sequence[float] | np.ndarray,
    v_gcrf_m_s: Sequence[float] | np.ndarray,
    *,
    ballistic_coefficient_m2_kg: float,
    density_scale: float = 1.0,
    space_weather_file: str | Path | None = None,
    method: str = "auto",
    reentry_altitude_km: float = 120.0,
    max_years: float = 100.0,
    record_step_days: float | None = None,
    handover_margin_km: float | None = None,
    progress: Callable[[float], Any] | None = None,
) -> DecayResult:
    """Predicts the decay of the orbit (r, v in GCRF at `epoch_utc`) to `reentry_altitude_km`.

    `ballistic_coefficient_m2_kg` is C_d·A/m (the drag model's C_d·A/(2m) is half of it); `density_scale`
    multiplies the NRLMSISE-00 density; `space_weather_file` is a CSSI-format table (its predicted blocks
    included; default: the shipped one). `method`: ``"auto"`` (the averaged propagator, or the numerical one
    where the averaged lifetime is below 30 days or, for e > 0.05, under 1500 revolutions), ``"averaged"`` or
    ``"numerical"``. A lifetime beyond
    `max_years` (or beyond the end of the table) is ``reentered=False``. `record_step_days` spaces the returned
    series (None: one row per averaged step or numerical revolution). `handover_margin_km` (default 40): the
    averaged propagator hands over to the numerical one when the mean apogee is this far above the re-entry
    altitude. `progress(fraction)` is called now and then (return value ignored); Ctrl-C cancels.

    Bad input raises :class:`deorbit.errors.InputError` naming the argument.
    """
    epoch = _epoch_text(epoch_utc)
    if method not in METHODS:
        raise InputError(f"invalid method: unknown {method!r}; allowed: {', '.join(METHODS)}")
    r = np.asarray(r_gcrf_m, dtype=float)
    v = np.asarray(v_gcrf_m_s, dtype=float)
    for name, arr in (("r_gcrf_m", r), ("v_gcrf_m_s", v)):
        if arr.shape != (3,) or not np.all(np.isfinite(arr)):
            raise InputError(f"invalid {name}: expected 3 finite components, got {arr.tolist()!r}")
    from deorbit.sims.units import MAX_SEMI_MAJOR_AXIS_KM, MU_EARTH_M3_S2

    with np.errstate(over="ignore", invalid="ignore"):  # (a huge speed is an unbound orbit: inf energy)
        energy = 0.5 * float(v @ v) - MU_EARTH_M3_S2 / max(float(np.linalg.norm(r)), 1.0)
    if not energy < -MU_EARTH_M3_S2 / (2e3 * MAX_SEMI_MAJOR_AXIS_KM):  # (an averaged step is a revolution)
        what = "unbound" if energy >= 0 else f"a = {-MU_EARTH_M3_S2 / (2e3 * energy):.4g} km"
        raise InputError(
            f"invalid r_gcrf_m/v_gcrf_m_s: the orbit ({what}) must be bound with a semi-major axis of at most "
            f"{MAX_SEMI_MAJOR_AXIS_KM:g} km"
        )
    cb = _check("lifetime.ballistic_coefficient_m2_kg", "ballistic_coefficient_m2_kg",
                ballistic_coefficient_m2_kg, 1.0, " m2/kg")
    scale = _check("lifetime.density_scale", "density_scale", density_scale, 1.0, "")
    h_km = _check("lifetime.reentry_altitude_m", "reentry_altitude_km", reentry_altitude_km, 1e3, " km")
    years = _check("lifetime.max_duration_s", "max_years", max_years, YEAR_S, " years")
    if years * YEAR_S < DAY_S:  # (the core needs a day of space weather after the epoch)
        raise InputError(f"invalid max_years: must be at least one day ({DAY_S / YEAR_S:.6g} years); got {max_years}")
    step_s = None
    if record_step_days is not None:
        step_s = DAY_S * _check("lifetime.record_step_s", "record_step_days", record_step_days, DAY_S, " days")
    margin_m = None
    if handover_margin_km is not None:
        margin_m = 1e3 * _check("lifetime.handover_margin_m", "handover_margin_km", handover_margin_km, 1e3,
                                " km")
    text = None
    if space_weather_file is not None:
        from deorbit._input import read_bounded_bytes

        # (size bounded before it is read; bytes that are not ASCII replaced, as before)
        raw = read_bounded_bytes(space_weather_file, "space_weather_file", error=InputError)
        text = raw.decode("ascii", errors="replace")
    t0 = time.perf_counter()
    try:
        out = _native.predict_decay(
            epoch, r.tolist(), v.tolist(),
            ballistic_coefficient_m2_kg=cb, density_scale=scale, space_weather_text=text, method=method,
            reentry_altitude_m=h_km * 1e3, max_duration_s=years * YEAR_S, record_step_s=step_s,
            handover_margin_m=margin_m, progress=progress,
        )
    except InputError as exc:  # the core's "orbit" is this function's start state: named as its argument
        field = getattr(exc, "field", None)
        if field == "simulation.stop_altitude_m":  # a start at or below the re-entry altitude
            raise InputError(
                f"invalid r_gcrf_m: the start must lie above the re-entry altitude "
                f"(reentry_altitude_km = {h_km:g}): {getattr(exc, 'reason', None) or exc}"
            ) from None
        if field != "orbit":
            raise
        raise InputError(f"invalid r_gcrf_m: {getattr(exc, 'reason', None) or exc}") from None
    compute_s = time.perf_counter() - t0
    t_reentry = out["reentry_time_s"]
    reentry_utc = None
    lifetime_days = None
    if out["reentered"] and t_reentry is not None:
        lifetime_days = t_reentry / DAY_S
        # UTC datetimes ignore leap seconds: at most a second or two over a lifetime
        reentry_utc = _as_datetime(epoch) + timedelta(seconds=t_reentry)
    handover = out["handover_time_s"]
    return DecayResult(
        reentered=bool(out["reentered"]),
        reentry_utc=reentry_utc,
        lifetime_days=lifetime_days,
        method=out["method"],
        t_days=np.asarray(out["t_s"]) / DAY_S,
        mean_altitude_km=np.asarray(out["mean_altitude_km"]),
        perigee_km=np.asarray(out["perigee_km"]),
        apogee_km=np.asarray(out["apogee_km"]),
        compute_s=compute_s,
        horizon_days=out["horizon_s"] / DAY_S,
        horizon_limited_by_table=bool(out["horizon_limited_by_table"]),
        handover_days=None if handover is None else handover / DAY_S,
        averaged_steps=int(out["averaged_steps"]),
        density_evaluations=int(out["averaged_density_evals"]),
        numerical_steps=int(out["numerical_steps"]),
        third_bodies=bool(out["third_bodies"]),
    )
