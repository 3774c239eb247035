"""The ballistic coefficient fitted to the decay of the mean semi-major axis (energy-dissipation method).

The observable of a set is its **orbit-averaged osculating semi-major axis** ā: the mean of the osculating
semi-major axis (the core's two-body elements of SGP4's TEME state; a rotation to GCRF leaves it unchanged)
over one SGP4 period centred on the set's epoch, at :data:`SAMPLES_PER_REV` equally spaced instants. The
model's ā is the same mean at the same instants of our propagation of the first set's SGP4 state, with the
propagator of the prediction (:data:`PROPAGATORS`): the numerical one (Cowell, J2–J4 gravity, NRLMSISE-00 in the
co-rotating atmosphere, the space-weather table of the prediction), or the orbit-averaged one, whose state
*is* that one-revolution mean (it starts from the mean of a numerical first revolution), sampled at steps of
at most :data:`AVERAGED_STEP_DAYS`. Both sides are therefore the same quantity (not SGP4's Kozai/Brouwer mean
motion turned into a semi-major axis, which differs from it by kilometres); see docs/models.md. Fitting with
the propagator that predicts keeps its small bias against the other (averaged against numerical ≈ 0.2-0.5 %
in C_b on the shipped histories) out of the prediction.

The fitted parameters are the ballistic coefficient C_b = C_d A / m and an offset of ā (the first set's own
error). The fit is a Gauss-Newton least squares with a finite-difference sensitivity; the user's C_d A / m,
when given, is a prior with :data:`PRIOR_SIGMA_REL`. Sets are rejected, with the reason, when SGP4 cannot
evaluate them, when they lie before a manoeuvre (ā rising beyond the noise and staying up), or when their
residual exceeds :data:`OUTLIER_SIGMAS` robust standard deviations. The 1σ is the covariance scaled by the
residuals' variance, widened for their lag-1 autocorrelation. With a single set, C_b comes from SGP4's B*
with :data:`BSTAR_SIGMA_REL`, and the result says so.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field, replace
from datetime import datetime, timedelta
from typing import Any

import numpy as np

from deorbit import _native
from deorbit.errors import InputError
from deorbit.lifetime.tle import SGP4_ERRORS, ElementSet, TrackingHistory, iso
from deorbit.orbit import R_EARTH_EQ_M
from deorbit.sims.units import DAY_S

LOG = logging.getLogger("deorbit.lifetime")

SAMPLES_PER_REV = 32
"""Instants per revolution of the orbit average (equal on the observed and the model side)."""
MODEL_STEP_S = 30.0
"""Sampling of the model's trajectory; the averaging instants are interpolated linearly in it (≈ 5 m in ā)."""
MODEL_RTOL = 1e-9
"""Tolerance of the model's numerical propagation (relative; 0.1 mm absolute in position). At 1e-9 instead of
1e-10 the fitted C_b of the Delfi-n3Xt benchmark moves by 4e-6 m²/kg, 0.2 % of its 1σ (benchmarks/BENCHMARKS.md)."""
RHO0_BSTAR_KG_M2_ER = 0.15696615
"""SGP4's reference density parameter: B* = C_b ρ0 / 2 with ρ0 in kg/m²/ER (Hoots & Roehrich 1980)."""
BSTAR_SIGMA_REL = 0.5
"""1σ of a C_b taken from B* alone: B* absorbs SGP4's own density model, so it is a first guess only."""
PRIOR_SIGMA_REL = 0.3
"""1σ of the user's C_d A / m used as the prior (the mean area of a tumbling body and C_d are uncertain)."""
OUTLIER_SIGMAS = 5.0
"""Residuals beyond this many robust standard deviations (1.4826 MAD) reject their set."""
OUTLIER_FLOOR_KM = 0.05
"""No set is rejected as an outlier for a residual below this (a fit better than the TLEs' own noise)."""
GUESS_RANGE_M2_KG = (1e-4, 0.5)
"""The root search for C_b starts from B* (or the prior) clipped to this range: B* of decaying objects can be
orders of magnitude off (it absorbs SGP4's own density error); the search then brackets the root."""
FEW_SETS = 6
"""Below this many sets the residuals' variance is no estimate of the noise: the 1σ is computed with
:data:`OUTLIER_FLOOR_KM` per set at least (two sets fit C_b and the offset exactly, with no residual)."""
MANOEUVRE_SIGMAS = 6.0
"""A rise of ā, from the median of the sets before to the median of those after, beyond this many noise
standard deviations (and :data:`MANOEUVRE_FLOOR_KM`) marks a manoeuvre; drag alone only lowers ā."""
MANOEUVRE_FLOOR_KM = 0.3
MAX_FIT_SETS = 400
"""At most this many sets enter a fit: a denser window (many sets a day in the last days, or a long archive
with a short span) is thinned to sets evenly spread in time, the latest always kept; more sets of the same
decay add little but cost a propagation lookup and an SGP4 average each."""
MIN_SPAN_DAYS = 2.0
MAX_SPAN_DAYS = 60.0
GRAVITY = "j4"  # as the prediction's numerical propagator (predict_decay): J2-J4 about the true pole
PROPAGATORS = ("numerical", "averaged")
"""The fit's model: the prediction's numerical or orbit-averaged propagator (predict_decay's methods)."""
AVERAGED_STEP_DAYS = 1.0
"""Longest step of the averaged model in a fit: the fit window's daily indices are then resolved (not sampled by
the stages of steps of weeks), and the records lie close enough for linear interpolation to the sets' instants
(on the Delfi-n3Xt benchmark C_b moves by 0.1 % (0.06σ) from steps of 0.25 day; the fit takes 0.1 s instead of
the numerical model's 3 s)."""
MAX_ITERATIONS = 6
MAX_REJECTION_PASSES = 3
CB_TOLERANCE_REL = 1e-3
SENS_STEP_REL = (0.005, 0.05)
"""Range of the relative C_b step of the finite-difference sensitivity taken from the root search's points."""
ROOT_TOLERANCE = 2e-3


@dataclass(frozen=True)
class Rejected:
    line: int
    epoch_utc: str
    reason: str


@dataclass(frozen=True)
class FitResult:
    """The fitted ballistic coefficient, its 1σ, and what the fit used and rejected."""

    ballistic_coefficient_m2_kg: float
    sigma_m2_kg: float
    method: str  # "decay fit" | "B* first guess"
    note: str
    span_days: float
    sets_used: int
    rejected: tuple[Rejected, ...]
    rms_km: float | None
    prior_m2_kg: float | None
    # series for the plots (days relative to the prediction epoch; mean altitude = ā - R_eq)
    t_days: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))
    observed_km: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))
    model_km: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))
    used: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0, dtype=bool))
    propagator: str | None = None
    """The model's propagator (:data:`PROPAGATORS`); None where no propagation was fitted (a single set)."""

    @property
    def sets_rejected(self) -> int:
        return len(self.rejected)

    def summary(self) -> dict[str, Any]:
        return {
            "method": self.method,
            "note": self.note,
            "ballistic_coefficient_m2_kg": self.ballistic_coefficient_m2_kg,
            "ballistic_coefficient_sigma_m2_kg": self.sigma_m2_kg,
            "prior_m2_kg": self.prior_m2_kg,
            "span_days": self.span_days,
            "sets_used": self.sets_used,
            "sets_rejected": self.sets_rejected,
            "rms_km": self.rms_km,
            "propagator": self.propagator,
            "rejected": [vars(r) for r in self.rejected],
        }


def bstar_ballistic_coefficient(es: ElementSet) -> float:
    """C_b = 2 B* / ρ0 (m²/kg) of an element set; B* ≤ 0 gives no usable value (``nan``)."""
    b = es.bstar_per_er
    return 2.0 * b / RHO0_BSTAR_KG_M2_ER if b > 0 else math.nan


def _offsets(period_s: float) -> np.ndarray:
    return (np.arange(SAMPLES_PER_REV) + 0.5) / SAMPLES_PER_REV * period_s - 0.5 * period_s


def observed_mean_sma(sets: list[ElementSet]) -> tuple[np.ndarray, np.ndarray]:
    """ā (m) of each set from SGP4 over its own period, and the SGP4 error code met (0: none)."""
    from deorbit.lifetime.tle import jd_pair

    abar = np.full(len(sets), np.nan)
    codes = np.zeros(len(sets), dtype=int)
    for k, es in enumerate(sets):
        period = 2.0 * math.pi / (float(es.satrec.no_kozai) / 60.0)  # type: ignore[attr-defined]
        jd, fr = jd_pair(es.epoch_utc)
        frs = fr + _offsets(period) / DAY_S
        err, r_km, v_km_s = es.satrec.sgp4_array(np.full(frs.size, jd), frs)  # type: ignore[attr-defined]
        bad = np.asarray(err) != 0
        if bad.any():
            codes[k] = int(np.asarray(err)[bad][0])
            continue
        el = _native.elements_series(np.asarray(r_km) * 1e3, np.asarray(v_km_s) * 1e3)
        abar[k] = float(np.mean(el["a_m"]))
    return abar, codes


@dataclass
class _Problem:
    """One fit: the sets in the window, their observed ā, the model's start state and the propagation."""

    sets: list[ElementSet]
    abar_obs_m: np.ndarray
    start: ElementSet
    space_weather_file: str | None
    end_utc: datetime

    propagator: str = "numerical"
    _text: str | None = field(default=None, repr=False)

    def _space_weather_text(self) -> str | None:
        if self.space_weather_file and self._text is None:
            from deorbit._input import read_bounded_text

            # (size bounded first; read once for all the fit's propagations)
            self._text = read_bounded_text(self.space_weather_file, "space_weather_file")
        return self._text

    def model(self, cb: float) -> np.ndarray:
        """The model's ā (m) at every set, propagated from the start set with C_b = ``cb``."""
        from deorbit.lifetime.teme import teme_to_gcrf

        es = self.start
        period = 2.0 * math.pi / (float(es.satrec.no_kozai) / 60.0)  # type: ignore[attr-defined]
        t0 = es.epoch_utc - timedelta(seconds=period)
        r_teme, v_teme = es.teme_state(t0)
        r, v = teme_to_gcrf(t0, r_teme, v_teme)
        duration = (self.end_utc - t0).total_seconds() + period
        if self.propagator == "averaged":
            t, a, t_last = self._averaged(t0, r, v, duration, cb)
        else:
            t, a, t_last = self._numerical(t0, r, v, duration, cb)
        out = np.full(len(self.sets), np.nan)
        for k, s in enumerate(self.sets):
            p = 2.0 * math.pi / (float(s.satrec.no_kozai) / 60.0)  # type: ignore[attr-defined]
            tk = (s.epoch_utc - t0).total_seconds() + _offsets(p)
            if tk[-1] <= t_last:
                out[k] = float(np.mean(np.interp(tk, t, a)))
        return out

    def _numerical(
        self, t0: datetime, r: np.ndarray, v: np.ndarray, duration: float, cb: float
    ) -> tuple[np.ndarray, np.ndarray, float]:
        """The numerical model: osculating a at :data:`MODEL_STEP_S`, averaged by the caller."""
        from deorbit.orbit import propagate

        res = propagate(
            iso(t0),
            list(r),
            list(v),
            duration,
            gravity=GRAVITY,
            atmosphere="nrlmsise00",
            space_weather_text=self._space_weather_text(),
            cd=1.0,
            area_m2=cb,
            mass_kg=1.0,
            output_step_s=MODEL_STEP_S,
            rtol=MODEL_RTOL,
            atol_m=1e-4,
            # the Moon and the Sun beyond LEO, as the prediction's propagators (the same rule)
            third_bodies=bool(_native.third_bodies_by_default([float(x) for x in r], [float(x) for x in v])),
        )
        t = np.asarray(res["t_s"])
        a = _native.elements_series(np.asarray(res["r_gcrf_m"]), np.asarray(res["v_gcrf_m_s"]))["a_m"]
        return t, a, float(t[-1])

    def _averaged(
        self, t0: datetime, r: np.ndarray, v: np.ndarray, duration: float, cb: float
    ) -> tuple[np.ndarray, np.ndarray, float]:
        """The averaged model: its mean a at steps of at most :data:`AVERAGED_STEP_DAYS` (the numerical end of
        a decay within the window by revolutions); averaging it again over a revolution changes nothing but
        the interpolation's curvature, a few metres."""
        res = _native.predict_decay(
            iso(t0),
            [float(x) for x in r],
            [float(x) for x in v],
            ballistic_coefficient_m2_kg=cb,
            space_weather_text=self._space_weather_text(),
            method="averaged",
            max_duration_s=max(duration, DAY_S),
            averaged_max_step_s=AVERAGED_STEP_DAYS * DAY_S,
        )
        t = np.asarray(res["t_s"])
        a = np.asarray(res["mean_altitude_km"]) * 1e3 + R_EARTH_EQ_M
        t_last = float(res["reentry_time_s"]) if res["reentered"] else float(t[-1])
        return t, a, t_last


def _robust_sigma(x: np.ndarray) -> float:
    return 1.4826 * float(np.median(np.abs(x - np.median(x)))) if x.size else 0.0


def _lag1(x: np.ndarray) -> float:
    if x.size < 4:
        return 0.0
    x = x - x.mean()
    den = float(np.dot(x, x))
    return 0.0 if den == 0 else float(np.dot(x[:-1], x[1:]) / den)


def _screen(t: np.ndarray, abar: np.ndarray) -> np.ndarray:
    """Sets kept by a robust screen: a cubic in time fitted to ā, the worst set dropped while its residual
    exceeds :data:`OUTLIER_SIGMAS` robust standard deviations (and the floor), a fifth of the sets at most."""
    keep = np.ones(abar.size, dtype=bool)
    if abar.size < 8:
        return keep
    x = (t - t.mean()) / max(float(np.ptp(t)), 1e-9)
    for _ in range(abar.size // 5):
        coef = np.polyfit(x[keep], abar[keep], 3)
        resid = abar - np.polyval(coef, x)
        limit = max(OUTLIER_SIGMAS * _robust_sigma(resid[keep]), OUTLIER_FLOOR_KM * 1e3)
        worst = int(np.argmax(np.where(keep, np.abs(resid), -1.0)))
        if abs(resid[worst]) <= limit:
            break
        keep[worst] = False
    return keep


def _auto_span_days(t_days: np.ndarray, abar_m: np.ndarray, reentry_altitude_km: float) -> float:
    """The fit span: a third of the remaining lifetime the recent decay rate suggests, within the bounds.

    The estimate is the linear extrapolation of the last 30 days' rate, which is 4-8 times too long above
    250 km (the rate grows as the orbit sinks), so in effect the window is 55-60 days down to the last few
    weeks. A window of a third of an exponential-atmosphere estimate was tried and is worse on the real decays
    (docs/VALIDATION.md): the longer window averages the density's day-to-day error out of C_b."""
    recent = t_days >= t_days[-1] - 30.0
    if recent.sum() < 3 or np.ptp(t_days[recent]) <= 0:
        return MAX_SPAN_DAYS
    rate = np.polyfit(t_days[recent], abar_m[recent], 1)[0]  # m/day (negative when decaying)
    height = abar_m[-1] - R_EARTH_EQ_M - reentry_altitude_km * 1e3
    if rate >= 0 or height <= 0:
        return MAX_SPAN_DAYS
    return float(np.clip(height / -rate / 3.0, MIN_SPAN_DAYS, MAX_SPAN_DAYS))


def _manoeuvre_cut(abar: np.ndarray) -> tuple[int, float]:
    """Index of the first set after the last manoeuvre in the window (0: none) and ā's rise there (m)."""
    if abar.size < 6:
        return 0, 0.0
    noise = _robust_sigma(np.diff(abar, 2)) / math.sqrt(6.0)  # second differences: the decay drops out
    threshold = max(MANOEUVRE_SIGMAS * noise, MANOEUVRE_FLOOR_KM * 1e3)
    cut, jump = 0, 0.0
    for k in range(3, abar.size - 2):
        rise = float(np.median(abar[k : k + 3]) - np.median(abar[k - 3 : k]))
        if rise > threshold:
            cut, jump = k, rise
    if cut:  # the medians see the step from a neighbour too: it is where ā itself rises most
        near = np.arange(max(1, cut - 2), min(abar.size, cut + 2))
        cut = int(near[np.argmax(abar[near] - abar[near - 1])])
    return cut, jump


def fit_ballistic_coefficient(
    history: TrackingHistory,
    at_utc: datetime,
    *,
    space_weather_file: str | None = None,
    prior_m2_kg: float | None = None,
    span_days: float | None = None,
    reentry_altitude_km: float = 120.0,
    propagator: str = "numerical",
) -> FitResult:
    """Fits C_b to the sets of ``history`` at or before ``at_utc`` (see the module's description);
    ``propagator`` is the model's, one of :data:`PROPAGATORS`."""
    from deorbit._input import check_number

    if propagator not in PROPAGATORS:
        raise InputError(f"invalid propagator: unknown {propagator!r}; allowed: {', '.join(PROPAGATORS)}")

    if prior_m2_kg is not None:
        prior_m2_kg = check_number("prior_m2_kg", prior_m2_kg, 1e-7, 1.0, unit="m²/kg")  # (MIN_CB_M2_KG)
    if span_days is not None:
        span_days = check_number("span_days", span_days, MIN_SPAN_DAYS / 4, 3650.0, unit="days")
    reentry_altitude_km = check_number("reentry_altitude_km", reentry_altitude_km, 60.0, 200.0, unit="km")
    hist = history.up_to(at_utc)
    sets = list(hist.sets)
    rejected: list[Rejected] = []
    if span_days is not None and not (MIN_SPAN_DAYS / 4 <= span_days <= 3650.0):
        raise InputError(f"invalid fit span {span_days:g} days: allowed {MIN_SPAN_DAYS / 4:g} to 3650 days")
    # the observable of every set in the widest window considered
    widest = span_days if span_days is not None else MAX_SPAN_DAYS
    sets = [s for s in sets if (at_utc - s.epoch_utc).total_seconds() <= widest * DAY_S] or sets[-1:]
    sets, thinned = _thin(sets)
    abar, codes = observed_mean_sma(sets)
    for s, c in zip(sets, codes, strict=True):
        if c:
            rejected.append(
                _reject(s, f"SGP4 cannot evaluate it over its revolution (error {c}: {SGP4_ERRORS.get(c)})")
            )
    keep = codes == 0
    sets = [s for s, k in zip(sets, keep, strict=True) if k]
    abar = abar[keep]
    if not sets:
        raise InputError(f"{hist.path}: no element set before {iso(at_utc)} can be evaluated by SGP4")
    t_days = np.array([(s.epoch_utc - at_utc).total_seconds() / DAY_S for s in sets])
    if len(sets) == 1:
        return _first_guess(sets[0], prior_m2_kg, abar, t_days, rejected)
    span = span_days if span_days is not None else _auto_span_days(t_days, abar, reentry_altitude_km)
    inside = t_days >= -span
    if inside.sum() < 2:  # at least the last two sets
        inside[-2:] = True
    sets = [s for s, k in zip(sets, inside, strict=True) if k]
    abar, t_days = abar[inside], t_days[inside]
    cut, rise = _manoeuvre_cut(abar)
    if cut:
        rise /= 1e3
        for s in sets[:cut]:
            rejected.append(
                _reject(s, f"before a manoeuvre near {iso(sets[cut].epoch_utc)} (ā rose {rise:.2f} km)")
            )
        sets, abar, t_days = sets[cut:], abar[cut:], t_days[cut:]
    if len(sets) == 1:
        return _first_guess(sets[0], prior_m2_kg, abar, t_days, rejected)
    out = _least_squares(sets, abar, t_days, at_utc, space_weather_file, prior_m2_kg, rejected, propagator)
    if thinned:
        out = replace(out, note=out.note + f" (thinned from {thinned + len(sets)} sets in the window)")
    return out


def _thin(sets: list[ElementSet]) -> tuple[list[ElementSet], int]:
    """At most :data:`MAX_FIT_SETS` sets, the nearest to evenly spaced instants (the last kept); and how many
    were left out."""
    if len(sets) <= MAX_FIT_SETS:
        return sets, 0
    t = np.array([(s.epoch_utc - sets[0].epoch_utc).total_seconds() for s in sets])
    targets = np.linspace(t[0], t[-1], MAX_FIT_SETS)
    idx = np.clip(np.searchsorted(t, targets), 0, len(sets) - 1)
    keep = sorted(set(idx.tolist()) | {len(sets) - 1})
    LOG.info("%d sets in the fit window: %d kept, evenly spread in time", len(sets), len(keep))
    return [sets[k] for k in keep], len(sets) - len(keep)


def _reject(s: ElementSet, reason: str) -> Rejected:
    LOG.info("element set at line %d (%s) rejected: %s", s.line, iso(s.epoch_utc), reason)
    return Rejected(s.line, iso(s.epoch_utc), reason)


def _first_guess(
    s: ElementSet, prior: float | None, abar: np.ndarray, t_days: np.ndarray, rejected: list[Rejected]
) -> FitResult:
    cb = bstar_ballistic_coefficient(s)
    if prior is not None:
        note = "a single usable element set: C_b is the user's C_d A / m, with its prior uncertainty"
        value, sigma, method = prior, PRIOR_SIGMA_REL * prior, "prior only"
    elif math.isfinite(cb):
        note = (
            f"a single usable element set: C_b is a first guess from B* = {s.bstar_per_er:.4e} 1/ER "
            f"with a wide {BSTAR_SIGMA_REL:.0%} (1σ) uncertainty"
        )
        value, sigma, method = cb, BSTAR_SIGMA_REL * cb, "B* first guess"
    else:
        raise InputError(
            f"element set at line {s.line}: a single set with B* = {s.bstar_per_er:g} gives no ballistic "
            "coefficient; give --mass-kg, --area-m2 and --cd"
        )
    LOG.warning(note)
    alt = (abar - R_EARTH_EQ_M) / 1e3
    return FitResult(
        value,
        sigma,
        method,
        note,
        0.0,
        1,
        tuple(rejected),
        None,
        prior,
        t_days,
        alt,
        alt.copy(),
        np.ones(1, dtype=bool),
    )


def _least_squares(
    sets: list[ElementSet],
    abar: np.ndarray,
    t_days: np.ndarray,
    at_utc: datetime,
    space_weather_file: str | None,
    prior: float | None,
    rejected: list[Rejected],
    propagator: str = "numerical",
) -> FitResult:
    guess = prior if prior is not None else bstar_ballistic_coefficient(sets[-1])
    if not math.isfinite(guess) or guess <= 0:
        guess = 0.01
    guess = min(max(guess, GUESS_RANGE_M2_KG[0]), GUESS_RANGE_M2_KG[1])  # a wild B* only starts the search
    used = _screen(t_days, abar)
    for k in np.flatnonzero(~used):
        rejected.append(_reject(sets[k], "outlier: off the smooth decay of the other sets (cubic screen)"))
    cb = guess
    for _ in range(MAX_REJECTION_PASSES + 1):  # model fits, rejecting the worst outlier after each
        start = sets[int(np.argmax(used))]
        prob = _Problem(sets, abar, start, space_weather_file, at_utc, propagator)
        cb, offset, sens, model = _solve(prob, used, cb, prior)
        resid = abar - model - offset
        limit = max(OUTLIER_SIGMAS * _robust_sigma(resid[used]), OUTLIER_FLOOR_KM * 1e3)
        worst = int(np.argmax(np.where(used & np.isfinite(resid), np.abs(resid), -1.0)))
        if abs(resid[worst]) <= limit or used.sum() <= 3:
            break
        rejected.append(
            _reject(sets[worst], f"outlier: residual {resid[worst] / 1e3:+.3f} km, over {limit / 1e3:.3f} km")
        )
        used[worst] = False
    n = int(used.sum())
    r = resid[used]
    rms = float(np.sqrt(np.mean(r * r)))
    jac = np.column_stack([np.ones(n), sens[used]])
    s2 = float(np.dot(r, r)) / max(n - 2, 1)
    if n < FEW_SETS:  # two or three residuals say nothing of the noise: the TLEs' own noise is the floor
        s2 = max(s2, (OUTLIER_FLOOR_KM * 1e3) ** 2)
    info = jac.T @ jac / max(s2, 1e-6)
    if prior is not None:
        info[1, 1] += 1.0 / (PRIOR_SIGMA_REL * prior) ** 2
    cov = np.linalg.pinv(info)
    rho = min(max(_lag1(r), 0.0), 0.95)
    sigma_cb = math.sqrt(max(cov[1, 1], 0.0) * (1.0 + rho) / (1.0 - rho))
    span = float(t_days[used][-1] - t_days[used][0])
    note = f"fit of the mean semi-major-axis decay over {span:.1f} days, {n} sets ({propagator} model)"
    if n < FEW_SETS:
        note += f" (few sets: the 1σ assumes {OUTLIER_FLOOR_KM * 1e3:.0f} m of noise in each set's ā)"
    return FitResult(
        cb,
        sigma_cb,
        "decay fit",
        note,
        span,
        n,
        tuple(rejected),
        rms / 1e3,
        prior,
        t_days,
        (abar - R_EARTH_EQ_M) / 1e3,
        (model + offset - R_EARTH_EQ_M) / 1e3,
        used,
        propagator,
    )


def _solve(
    prob: _Problem, used: np.ndarray, cb: float, prior: float | None
) -> tuple[float, float, np.ndarray, np.ndarray]:
    """C_b and the offset: first C_b whose decay from the first to the last used set equals the observed one
    (a root in log C_b, bracketed, by the Illinois method: the decay is monotonic in C_b but far from linear
    near re-entry), then one Gauss-Newton step of the full least squares (with the prior) from there, kept if
    it lowers the cost. Returns C_b, the offset, the sensitivity dā/dC_b (m per m²/kg) and the model's ā."""
    obs = prob.abar_obs_m
    idx = np.flatnonzero(used)
    i0, i1 = idx[0], idx[-1]
    d_obs = obs[i0] - obs[i1]
    cache: dict[float, np.ndarray] = {}

    def model(c: float) -> np.ndarray:
        if c not in cache:
            cache[c] = prob.model(c)
        return cache[c]

    def g(x: float) -> float:  # relative excess of the model's decay over the observed one, at C_b = e^x
        m = model(math.exp(x))
        return 1.0 if not np.isfinite(m[i1]) else float((m[i0] - m[i1]) / d_obs - 1.0)

    if d_obs > 0:
        xa, ga = math.log(cb), g(math.log(cb))
        xb, gb = xa, ga
        for _ in range(8):  # bracket the root
            if abs(ga) < ROOT_TOLERANCE or ga * gb < 0:
                break
            factor = (
                float(np.clip(1.0 / (1.0 + gb), 1.3, 10.0))
                if gb < 0
                else float(np.clip(1.0 / (1.0 + gb), 0.1, 0.77))
            )
            xb, gb = xb + math.log(factor), g(xb + math.log(factor))
            if ga * gb > 0:
                xa, ga = xb, gb
        side = 0
        for _ in range(MAX_ITERATIONS * 2):
            if abs(ga) < ROOT_TOLERANCE or abs(gb) < ROOT_TOLERANCE or ga * gb > 0 or abs(xb - xa) < 1e-4:
                break
            xc = xb - gb * (xb - xa) / (gb - ga)
            gc = g(xc)
            if gc * gb < 0:
                xa, ga = xb, gb
                side = 0
            else:  # Illinois: halve the retained end's value when it is kept twice
                ga *= 0.5 if side == 1 else 1.0
                side = 1
            xb, gb = xc, gc
        cb = math.exp(xb if abs(gb) <= abs(ga) else xa)
    m0 = model(cb)
    # the sensitivity by a finite difference: with the root search's nearest other C_b where it lies
    # 0.5-5 % away (the secant's own pair, no extra propagation), else with C_b 2 % up (down if that
    # re-enters)
    near = [c for c in cache if SENS_STEP_REL[0] <= abs(c / cb - 1.0) <= SENS_STEP_REL[1]]
    near = [c for c in near if np.isfinite(cache[c][i1])]
    if near:
        other = min(near, key=lambda c: abs(c / cb - 1.0))
    else:
        other = cb * (1.02 if np.isfinite(model(cb * 1.02)[i1]) else 0.98)
    sens = (model(other) - m0) / (other - cb)
    ok = used & np.isfinite(m0) & np.isfinite(sens)

    def cost(m: np.ndarray) -> float:  # the residuals' sum of squares about their mean (the offset)
        r = (obs - m)[ok]
        return float(np.sum((r - np.mean(r)) ** 2))

    jac = np.column_stack([np.ones(int(ok.sum())), sens[ok]])
    rhs = (obs - m0)[ok]
    a, b = jac.T @ jac, jac.T @ rhs
    if prior is not None:  # weights 1/s² for the sets, 1/σ_p² for the prior
        x = np.linalg.lstsq(jac, rhs, rcond=None)[0]
        s2 = max(float(np.mean((rhs - jac @ x) ** 2)), 1e-2)
        a, b = a / s2, b / s2
        a[1, 1] += 1.0 / (PRIOR_SIGMA_REL * prior) ** 2
        b[1] += (prior - cb) / (PRIOR_SIGMA_REL * prior) ** 2
    step = float(np.linalg.solve(a + 1e-12 * np.eye(2), b)[1])
    new = float(np.clip(cb + step, 0.5 * cb, 2.0 * cb))
    if abs(new - cb) > CB_TOLERANCE_REL * cb:
        m1 = model(new)
        if np.isfinite(m1[ok]).all() and (prior is not None or cost(m1) < cost(m0)):
            cb, m0 = new, m1
    offset = float(np.mean((obs - m0)[ok]))
    return cb, offset, sens, m0


__all__ = [
    "BSTAR_SIGMA_REL",
    "PRIOR_SIGMA_REL",
    "PROPAGATORS",
    "FitResult",
    "Rejected",
    "bstar_ballistic_coefficient",
    "fit_ballistic_coefficient",
    "observed_mean_sma",
]
