"""One compliance assessment: a lifetime prediction (with a disposal option, or the sizing of one), the rules'
verdicts, and its files: summary.json, reentry.rdm, trajectory.oem, prediction.czml, the lifetime plots, the
footprint map, scenario.toml and report.html."""

from __future__ import annotations

import math
from dataclasses import dataclass
from datetime import datetime, timedelta
from pathlib import Path
from typing import Any

import numpy as np

from deorbit.compliance import rules as _rules
from deorbit.compliance.disposal import (
    device_cb_m2_kg,
    lowered_sma_m,
    lowered_state,
    measure_p1_deceleration,
)
from deorbit.compliance.scenario import ComplianceScenario
from deorbit.errors import InputError
from deorbit.orbit import R_EARTH_EQ_M
from deorbit.scenario.base import MU_EARTH_M3_S2
from deorbit.sims.units import DAY_S

DAY = timedelta(days=1)
AREA_MAX_M2 = 50.0
"""Largest deployed area the area solve tries (a 12U's D3 is 0.5 m²)."""
AREA_MIN_M2 = 1e-3
THRUST_TO_REENTRY_SHARE = 0.99
"""The thrust-time solve tries arcs up to this share of the arc that reaches the re-entry altitude."""
THRUST_FLOOR_KM = 10.0
"""The lowest perigee a thrust arc may leave, above the re-entry altitude, so that the decay after it does not
start at or below the altitude where it ends (the lowered orbit keeps its eccentricity: a perigee below the
semi-major axis's altitude; above the ellipsoid the altitude is never lower than r - R_eq)."""
CB_MAX_M2_KG = 1.0  # the lifetime scenario's upper bound of C_b
THRUST_MAX_DAYS = 3650.0
THRUST_MIN_DAYS = 0.01
SOLVE_ITERATIONS = 12
"""Bisections in log of the sized quantity: its bracket [min, max] narrowed to a factor (max/min)^(1/4096),
about 0.3 % for the area and 0.4 % for the thrust time."""
OEM_STEP_S = 60.0


@dataclass
class Assessment:
    summary: dict[str, Any]
    prediction: Any  # deorbit.lifetime.job.Prediction of the final (disposed) case
    start_utc: datetime
    r_start: list[float]
    v_start: list[float]
    space_weather_table: str
    track: Any  # WindowTrack | None


def _days(pred: Any, offset_days: float) -> np.ndarray:
    nominal = pred.nominal.lifetime_days if pred.nominal.reentered else None
    return _rules.reentry_days(pred.runs, nominal) + offset_days


EPOCH_BEFORE_YEARS = 100.0
"""How long before the prediction epoch an end of mission may lie (a mission that ended long ago)."""


def _within_horizon(what: str, t: datetime, at: datetime, max_years: float) -> None:
    """``t`` within [at - EPOCH_BEFORE_YEARS, at + max_years]: a deadline after the horizon cannot be judged."""
    from deorbit.lifetime.tle import iso

    years = (t - at) / timedelta(days=_rules.YEAR_DAYS)
    if not -EPOCH_BEFORE_YEARS <= years <= max_years:
        raise InputError(
            f"invalid {what} {iso(t)}: must be at most {EPOCH_BEFORE_YEARS:g} years before the prediction epoch "
            f"{iso(at)} and at most max_years (--max-years) = {max_years:g} years after it, got {years:+.4g} years"
        )


class _Case:
    """The prediction after the disposal as a function of its size (area or thrust time)."""

    def __init__(self, scn: ComplianceScenario, base_dir: str | None, backend: dict[str, Any]):
        from deorbit.lifetime.job import initial_state, predict_lifetime

        self.scn, self.base_dir, self.backend = scn, base_dir, backend
        life = scn.lifetime_part()
        self.at, self.r, self.v, _ = initial_state(life, base_dir)
        self.eom = _utc(scn.end_of_mission) if scn.end_of_mission else self.at
        _within_horizon("end of mission (--end-of-mission, end_of_mission)", self.eom, self.at, scn.max_years)
        self.natural = None
        self.runs_dir: Path | None = None
        if scn.disposal == "none":
            return
        self.base = predict_lifetime(life.model_copy(update={"runs": 1}), base_dir=base_dir, backend=backend)
        s = self.base.summary
        self.cb, self.sigma_rel = s["ballistic_coefficient_m2_kg"], s["ballistic_coefficient_sigma_m2_kg"] / s[
            "ballistic_coefficient_m2_kg"]
        self.t_d = _utc(scn.disposal_epoch) if scn.disposal_epoch else self.eom
        _within_horizon("disposal epoch (--disposal-epoch, disposal_epoch)", self.t_d, self.at, scn.max_years)
        if self.t_d < self.at:
            raise InputError(
                f"invalid disposal epoch {self.t_d.isoformat()}: before the prediction epoch {self.at.isoformat()}"
            )
        offset = (self.t_d - self.at) / DAY
        n = self.base.nominal
        if n.reentered and n.lifetime_days <= offset:
            raise InputError(
                f"the object re-enters ({n.reentry_utc.isoformat()}) before the disposal epoch "
                f"{self.t_d.isoformat()}: no disposal to assess (use --disposal none)"
            )
        if offset > 0:
            alt = float(np.interp(offset, np.asarray(n.t_days), np.asarray(n.mean_altitude_km)))
            self.r_d, self.v_d = lowered_state(self.r, self.v, R_EARTH_EQ_M + 1000.0 * alt)
        else:
            self.r_d, self.v_d = list(self.r), list(self.v)
        self.decel = None
        if scn.disposal == "thrust":
            from deorbit import _native

            a, _, inc, *_ = _native.state_to_elements(self.r_d, self.v_d)
            self.decel, self.p1 = measure_p1_deceleration(
                scn.thruster, (a - R_EARTH_EQ_M) / 1000.0, math.degrees(inc), scn.mass_kg)
        self.cache: dict[float, tuple[Any, np.ndarray, dict[str, Any]]] = {}

    def thrust_to_reentry_days(self) -> float:
        """The thrust arc that lowers the orbit until its perigee is THRUST_FLOOR_KM above the re-entry
        altitude (Gauss, closed form): below that the decay would start at, or under, the altitude where it
        ends (the propagators refuse it)."""
        from deorbit import _native

        a0, e = _native.state_to_elements(self.r_d, self.v_d)[:2]
        a_re = (R_EARTH_EQ_M + 1000.0 * (self.scn.reentry_altitude_km + THRUST_FLOOR_KM)) / (1.0 - min(e, 0.5))
        return math.sqrt(MU_EARTH_M3_S2) * (a_re**-0.5 - a0**-0.5) / self.decel / DAY_S

    def days_left_in_horizon(self) -> float:
        """Days from the start of the disposal to the end of the horizon (max_years after the prediction)."""
        return self.scn.max_years * _rules.YEAR_DAYS - (self.t_d - self.at) / DAY

    def area_max_m2(self) -> float:
        """The largest area the solve tries: AREA_MAX_M2, or the area whose C_b, dispersed by the runs (up to
        +3σ), stays within the scenario's limit of 1 m²/kg."""
        cd = self.scn.cd if self.scn.cd is not None else 2.2
        cb_limit = 0.999 * CB_MAX_M2_KG / (1.0 + 3.0 * self.sigma_rel)
        return min(AREA_MAX_M2, (cb_limit - self.cb) * self.scn.mass_kg / cd)

    def scenario(self, size: float) -> tuple[Any, datetime, dict[str, Any]]:
        """The lifetime scenario after a disposal of ``size`` (m² of area or days of thrust)."""
        from deorbit import _native
        from deorbit.lifetime.scenario import LifetimeScenario
        from deorbit.lifetime.tle import iso

        scn = self.scn
        if scn.disposal == "drag-device":
            area = size if (scn.device_area_m2 is not None or scn.solve_for == "area") else None
            cb = device_cb_m2_kg(self.cb, area, scn.mass_kg, scn.cd)
            if cb > CB_MAX_M2_KG:
                raise InputError(
                    f"invalid --device-area-m2 {area:g} (device_area_m2): with it C_d A / m is {cb:.4g} m²/kg, "
                    f"above the {CB_MAX_M2_KG:g} m²/kg allowed; give a smaller area or the object's real mass"
                )
            start, r, v = self.t_d, self.r_d, self.v_d
            info = {"kind": "drag-device", "start_utc": iso(start), "device_area_m2": area,
                    "device_model": "given area: C_b + C_d A / m" if area is not None else "P2 device C_b map, full",
                    "ballistic_coefficient_m2_kg": cb}
        else:
            cb = self.cb
            if size >= self.thrust_to_reentry_days():
                raise InputError(
                    f"invalid --thrust-days {size:g}: the thrust alone brings the perigee down to "
                    f"{THRUST_FLOOR_KM:g} km above the re-entry altitude after {self.thrust_to_reentry_days():.2f} "
                    "days; give a shorter arc"
                )
            a0 = _native.state_to_elements(self.r_d, self.v_d)[0]
            a1 = lowered_sma_m(a0, self.decel, size * DAY_S)
            start = self.t_d + timedelta(days=size)
            r, v = lowered_state(self.r_d, self.v_d, a1) if size > 0 else (self.r_d, self.v_d)
            info = {"kind": "thrust", "start_utc": iso(self.t_d), "thrust_time_days": size,
                    "thrust_end_utc": iso(start), "sma_before_km": a0 / 1000.0, "sma_after_km": a1 / 1000.0,
                    **{f"p1_{k}": val for k, val in self.p1.items()}}
        mode = scn.space_weather
        if start > self.at and mode == "as-of":  # keep the forecast made at the prediction epoch
            mode = "file:" + self.base.source.table_path(None)
        data = scn.lifetime_part().model_dump(exclude_none=True)
        for k in ("tle", "at", "mass_kg", "area_m2", "cd", "fit_span_days"):
            data.pop(k, None)
        data.update({
            "epoch": iso(start), "orbit": {"r_gcrf_m": list(r), "v_gcrf_m_s": list(v)},
            "ballistic_coefficient_m2_kg": cb,
            "ballistic_coefficient_sigma_m2_kg": min(self.sigma_rel * cb, CB_MAX_M2_KG),
            "space_weather": mode, "max_years": max(scn.max_years - (start - self.at) / DAY / 365.25, 0.01),
        })
        return LifetimeScenario.model_validate(data), start, info

    def evaluate(self, size: float, runs_dir: Path | None = None,
                 trial: bool = False) -> tuple[Any, np.ndarray, dict[str, Any]]:
        """The prediction after a disposal of ``size``; ``trial``: a solve's trial (a disposal that ends after
        the horizon is one that never re-enters within it), else the assessed case (such a disposal refused)."""
        if size in self.cache and runs_dir is None and (trial or self.cache[size][0] is not None):
            return self.cache[size]
        from deorbit.lifetime.job import predict_lifetime

        life, start, info = self.scenario(size)
        offset = (start - self.at) / DAY
        if offset >= self.scn.max_years * _rules.YEAR_DAYS:
            if not trial:
                raise InputError(
                    f"invalid disposal: it ends {offset:.4g} days after the prediction epoch, at or after the "
                    f"horizon (max_years, --max-years = {self.scn.max_years:g} years); give a longer horizon "
                    "or an earlier or shorter disposal"
                )
            out = (None, np.full(max(self.scn.runs, 1), np.inf), {**info, "epoch": start})
            self.cache[size] = out
            return out
        pred = predict_lifetime(life, base_dir=self.base_dir, runs_dir=runs_dir, backend=self.backend)
        out = (pred, _days(pred, (start - self.at) / DAY), {**info, "epoch": start})
        self.cache[size] = out
        return out


def _quantile(days: np.ndarray, p: float) -> float | None:
    """The p-quantile of the re-entry times (a run that does not re-enter counts as beyond every other)."""
    with np.errstate(invalid="ignore"):
        value = float(np.quantile(days, p, method="linear"))
    return value if math.isfinite(value) else None


def _utc(text: str) -> datetime:
    from deorbit.lifetime.tle import utc

    return utc(text)


def _solve(case: _Case) -> tuple[float, list[dict[str, Any]]]:
    """The smallest size meeting each rule at its required probability (bisection in log size over the
    same runs: the campaign seed fixes every dispersion, so the re-entry times fall as the size grows)."""
    lo, hi = (AREA_MIN_M2, case.area_max_m2()) if case.scn.solve_for == "area" else (
        THRUST_MIN_DAYS, min(THRUST_MAX_DAYS, THRUST_TO_REENTRY_SHARE * case.thrust_to_reentry_days(),
                             THRUST_TO_REENTRY_SHARE * case.days_left_in_horizon()))
    if not hi > lo:
        raise InputError(
            f"invalid solve_for (--solve-for {case.scn.solve_for}): no size from {lo:g} to {hi:.3g} to try (the "
            "thrust arc must end within the horizon, max_years (--max-years), and before the re-entry altitude)"
        )
    unit = "area_m2" if case.scn.solve_for == "area" else "thrust_time_days"
    solutions = []
    for k, rule in enumerate(_rules.RULES):

        def ok(size: float, rule_k: int = k) -> bool:
            return _rules.evaluate(case.at, case.eom, case.evaluate(size, trial=True)[1])[rule_k]["compliant"]

        if not ok(hi):
            solutions.append({"name": rule.name, unit: None, "reachable": False,
                              "note": f"not met even at {hi:g} ({unit})"})
            continue
        if ok(lo):
            solutions.append({"name": rule.name, unit: lo, "reachable": True, "note": f"met at the lower bound {lo:g}"})
            continue
        a, b = math.log(lo), math.log(hi)
        for _ in range(SOLVE_ITERATIONS):
            m = 0.5 * (a + b)
            if ok(math.exp(m)):
                b = m
            else:
                a = m
        size = math.exp(b)
        solutions.append({"name": rule.name, unit: size, "reachable": True,
                          "probability": _rules.evaluate(case.at, case.eom, case.evaluate(size, trial=True)[1])[k]["probability"]})
    reachable = [s[unit] for s in solutions if s[unit] is not None]
    return (max(reachable) if reachable else hi), solutions


def assess(scn: ComplianceScenario, *, base_dir: str | None = None, runs_dir: Path | None = None,
           backend: dict[str, Any] | None = None) -> Assessment:
    """The compliance of ``scn``: the (disposed) prediction, the verdict of every rule and, with
    ``solve_for``, the smallest disposal meeting each rule."""
    import time

    from deorbit.lifetime.job import predict_lifetime
    from deorbit.lifetime.tle import iso

    t0 = time.perf_counter()
    backend = backend or {}
    case = _Case(scn, base_dir, backend)
    solutions = None
    disposal: dict[str, Any] = {"kind": "none"}
    if scn.disposal == "none":
        pred = predict_lifetime(scn.lifetime_part(), base_dir=base_dir, runs_dir=runs_dir, backend=backend)
        days = _days(pred, 0.0)
        start, r0, v0 = case.at, case.r, case.v
    else:
        size = scn.thrust_time_days if scn.disposal == "thrust" else (scn.device_area_m2 or 0.0)
        if scn.solve_for != "none":
            size, solutions = _solve(case)
        pred, days, disposal = case.evaluate(size, runs_dir=runs_dir)
        start = disposal.pop("epoch")
        r0, v0 = case.scenario(size)[0].orbit.state()
        disposal["natural_ballistic_coefficient_m2_kg"] = case.cb
    verdicts = _rules.evaluate(case.at, case.eom, days)
    summary = dict(pred.summary)
    med, p05, p95 = (_quantile(days, p) for p in (0.5, 0.05, 0.95))
    if not pred.runs:
        p05 = p95 = None

    def when(d: float | None) -> str | None:
        return None if d is None else iso(case.at + timedelta(days=d))

    summary.update({
        "kind": "compliance", "name": scn.name, "at_utc": iso(case.at),
        "lifetime_days": med, "lifetime_days_p05": p05, "lifetime_days_p95": p95,
        "reentry_utc": when(med), "reentry_utc_p05": when(p05), "reentry_utc_p95": when(p95),
        "reentered": med is not None,
        "end_of_mission_utc": iso(case.eom), "disposal": disposal, "rules": verdicts,
        "compliant_all": all(v["compliant"] for v in verdicts),
    })
    if solutions is not None:
        summary["solve_for"] = scn.solve_for
        summary["solutions"] = solutions
    summary["compute_s"] = time.perf_counter() - t0
    track = None
    if p05 is not None and p95 is not None and pred.nominal.t_days.size > 1:
        from deorbit.exchange.groundtrack import window_track

        off = (start - case.at) / DAY
        track = window_track(start, r0, v0, pred.nominal.t_days, pred.nominal.mean_altitude_km,
                             p05 - off, med - off, p95 - off)
    table = pred.source.table_path(None)
    return Assessment(summary, pred, start, list(r0), list(v0), table, track)


def write_outputs(scn: ComplianceScenario, a: Assessment, out_dir: Path, plots: bool = True,
                  fmt: str = "parquet", label: str | None = None) -> dict[str, Any]:
    """Writes the assessment's files into ``out_dir`` and returns the summary (as written); ``label``: the
    output directory's name shown in the report (``out_dir`` may be a staged temporary one)."""
    from deorbit._io import write_json
    from deorbit.lifetime.job import write_outputs as write_lifetime
    from deorbit.lifetime.toml_text import toml_text

    out_dir = Path(out_dir)
    lifetime_summary = write_lifetime(a.prediction, out_dir, fmt, plots)
    summary = dict(a.summary)
    summary["files"] = list(lifetime_summary.get("files", []))
    summary["plots"] = list(lifetime_summary.get("plots", []))
    files, plot_files = exchange_outputs(summary, a, out_dir, oem_days=scn.oem_days,
                                         reentry_altitude_km=scn.reentry_altitude_km, plots=plots,
                                         fallback_name=scn.name)
    summary["files"] += files
    summary["plots"] += plot_files
    (out_dir / "scenario.toml").write_text(toml_text(scn.model_dump(exclude_none=True)), encoding="utf-8")
    summary["files"] += ["scenario.toml", "report.html"]
    write_json(out_dir / "summary.json", summary)
    from deorbit.report import write_report

    write_report(out_dir, out_dir / "report.html", label=label)
    return summary


def exchange_outputs(summary: dict[str, Any], a: Assessment, out_dir: Path, *, oem_days: float,
                     reentry_altitude_km: float, plots: bool = True,
                     fallback_name: str = "object") -> tuple[list[str], list[str]]:
    """The exchange files of a prediction (``reentry.rdm``, ``trajectory.oem``, ``prediction.czml``) and the
    footprint map, written into ``out_dir``; returns (files, plots) written. ``summary`` holds the lifetime
    keys (``deorbit lifetime`` or ``compliance``)."""
    from deorbit.exchange import prediction_czml, write_czml, write_oem, write_rdm

    files: list[str] = []
    plot_files: list[str] = []
    name = str(summary.get("object_name") or summary.get("object_id") or summary.get("name") or fallback_name)
    if summary.get("lifetime_days") is not None:
        write_rdm(out_dir / "reentry.rdm", summary, object_name=name)
        files.append("reentry.rdm")
    t, r, v = trajectory(a, oem_days, reentry_altitude_km)
    if t.size >= 2:
        write_oem(out_dir / "trajectory.oem", a.start_utc, t, r, v, object_name=name,
                  object_id=str(summary.get("object_id") or "UNKNOWN"),
                  comment=f"deorbit: predicted trajectory from {a.start_utc.isoformat()} (numerical, C_b "
                          f"{summary['ballistic_coefficient_m2_kg']:.5g} m2/kg)")
        write_czml(out_dir / "prediction.czml",
                   prediction_czml(name, a.start_utc, t, r, a.track, summary.get("reentry_utc")))
        files += ["trajectory.oem", "prediction.czml"]
    if plots and a.track is not None:
        from deorbit.compliance.footprint import footprint_plot

        footprint_plot(a.track, out_dir / "footprint.png", title=f"{name}: re-entry window footprint")
        plot_files.append("footprint.png")
    return files, plot_files


def lifetime_assessment(pred: Any, start_utc: datetime, r0: list[float], v0: list[float]) -> Assessment:
    """A lifetime prediction (no disposal, no rules) as an :class:`Assessment`, for :func:`exchange_outputs`:
    ``start_utc``, ``r0``, ``v0`` are its epoch and initial GCRF state (``deorbit.lifetime.job.initial_state``)."""
    s = pred.summary
    track = None
    p05, med, p95 = (s.get(k) for k in ("lifetime_days_p05", "lifetime_days", "lifetime_days_p95"))
    if None not in (p05, med, p95) and pred.nominal.t_days.size > 1:
        from deorbit.exchange.groundtrack import window_track

        track = window_track(start_utc, r0, v0, pred.nominal.t_days, pred.nominal.mean_altitude_km, p05, med, p95)
    return Assessment(dict(s), pred, start_utc, list(r0), list(v0), pred.source.table_path(None), track)


def write_lifetime_exchange(pred: Any, scn: Any, out_dir: Path, base_dir: str | None = None,
                            plots: bool = True) -> tuple[list[str], list[str]]:
    """The RDM, OEM, CZML and footprint of a ``deorbit lifetime`` prediction ``pred`` of the lifetime
    scenario ``scn`` (a one-day OEM/CZML trajectory, or to re-entry)."""
    from deorbit.lifetime.job import initial_state

    at, r0, v0, _ = initial_state(scn, base_dir)
    a = lifetime_assessment(pred, at, r0, v0)
    return exchange_outputs(dict(pred.summary), a, Path(out_dir), oem_days=1.0,
                            reentry_altitude_km=scn.reentry_altitude_km, plots=plots, fallback_name=scn.name)


def trajectory(a: Assessment, oem_days: float, reentry_altitude_km: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The predicted trajectory for the OEM and CZML: the core's numerical propagation from the start of the
    (disposed) prediction over ``oem_days`` (or to re-entry), with its C_b and the prediction's space
    weather (median forecast)."""
    from deorbit.lifetime.tle import iso
    from deorbit.orbit import propagate

    span_days = oem_days
    if a.summary.get("nominal_lifetime_days") is not None:
        span_days = min(span_days, float(a.summary["nominal_lifetime_days"]))
    res = propagate(
        iso(a.start_utc), a.r_start, a.v_start, span_days * DAY_S, atmosphere="nrlmsise00",
        space_weather_text=Path(a.space_weather_table).read_text(encoding="utf-8"), cd=1.0,
        area_m2=float(a.summary["ballistic_coefficient_m2_kg"]), mass_kg=1.0,
        stop_altitude_km=float(reentry_altitude_km), output_step_s=OEM_STEP_S,
    )
    return np.asarray(res["t_s"]), np.asarray(res["r_gcrf_m"]), np.asarray(res["v_gcrf_m_s"])


def run(scn: ComplianceScenario, out_dir: Path, base_dir: str | None = None, fmt: str | None = None,
        plots: bool | None = None, progress: bool = True,
        backend: dict[str, Any] | None = None) -> dict[str, Any]:
    """The `deorbit run` / `deorbit compliance` job (``--duration-days`` shortens ``max_years``: the kind's
    duration field)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    a = assess(scn, base_dir=base_dir, runs_dir=out_dir / "runs" if scn.runs > 1 else None,
               backend=backend if backend is not None else {"progress": progress})
    return write_outputs(scn, a, out_dir, scn.output.plots if plots is None else plots, fmt or scn.output.format)


__all__ = ["Assessment", "assess", "exchange_outputs", "lifetime_assessment", "run", "trajectory",
           "write_lifetime_exchange", "write_outputs"]
