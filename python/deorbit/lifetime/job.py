"""One lifetime prediction: tracking data -> fitted C_b -> space weather -> decay -> runs -> summary and files.

:func:`predict_lifetime` does the work and returns a :class:`Prediction`; :func:`run` is the ``deorbit run`` /
``deorbit lifetime`` job that also writes ``summary.json``, ``fit.csv``, ``decay.csv``, the runs' campaign
directory (``runs/``) and the four plots.
"""

from __future__ import annotations

import logging
import math
import tempfile
import time
from dataclasses import dataclass
from datetime import datetime, timedelta
from pathlib import Path
from typing import Any

import numpy as np

from deorbit.lifetime.scenario import LifetimeScenario
from deorbit.lifetime.tle import TrackingDataError, TrackingHistory, iso, read_tracking, utc
from deorbit.sims.units import DAY_S, YEAR_DAYS

LOG = logging.getLogger("deorbit.lifetime")
DENSITY_SIGMA_REL = 0.15
"""1σ of the density-model error sampled by the runs (a factor on NRLMSISE-00's density, cut at ±3σ): the
error of empirical thermosphere models is of order 10-20 % (1σ) (Vallado & Finkleman 2014, §5); the fitted C_b
absorbs the mean error of the fit window, so this stands for its change over the prediction. Chosen a priori,
not adjusted to the hindcasts."""
SUMMARY_KEYS = (
    "at_utc",
    "reentry_utc",
    "reentry_utc_p05",
    "reentry_utc_p95",
    "lifetime_days",
    "lifetime_days_p05",
    "lifetime_days_p95",
    "ballistic_coefficient_m2_kg",
    "ballistic_coefficient_sigma_m2_kg",
    "fit_span_days",
    "fit_sets_used",
    "fit_sets_rejected",
    "fit_rms_km",
    "space_weather",
    "method",
    "runs",
    "compute_s",
)
"""The keys `deorbit lifetime --json` and summary.json always hold (issue 20, item 6)."""


@dataclass
class Prediction:
    summary: dict[str, Any]
    fit: Any  # FitResult | None
    nominal: Any  # DecayResult
    band: tuple[Any, Any] | None  # DecayResults of the runs at the 5 % and 95 % re-entry quantiles
    runs: list[dict[str, Any]]
    source: Any  # SpaceWeatherSource
    history: TrackingHistory | None


def _resolve(path: str, base_dir: str | None) -> str:
    p = Path(path)
    return str(p if p.is_absolute() or base_dir is None else Path(base_dir) / p)


def space_weather_for(scn: LifetimeScenario, at: datetime, base_dir: str | None) -> Any:
    from deorbit.lifetime.space_weather import space_weather_source

    mode = scn.space_weather
    path = None
    if mode.startswith("file:"):
        path = _resolve(mode[5:], base_dir)
        mode = "file:" + path
    return space_weather_source(
        mode, at, horizon_years=scn.max_years + 1.0, f107=scn.f107, f107a=scn.f107a, ap=scn.ap, path=path
    )


def initial_state(
    scn: LifetimeScenario, base_dir: str | None
) -> tuple[datetime, list, list, TrackingHistory | None]:
    """The prediction epoch and GCRF state (SGP4 of the last set at or before it, or the given orbit)."""
    if scn.orbit is not None:
        r, v = scn.orbit.state()
        return utc(scn.epoch), list(r), list(v), None  # type: ignore[arg-type]
    from deorbit.lifetime.teme import teme_to_gcrf

    what = "--tle" if base_dir is None else "tle"  # (a scenario file's field, or the command line's flag)
    hist = _read_tracking_once(_resolve(scn.tle, base_dir), what)  # type: ignore[arg-type]
    at = utc(scn.at) if scn.at is not None else hist.latest().epoch_utc
    hist = hist.up_to(at)
    es = hist.latest()
    try:
        r_teme, v_teme = es.teme_state(at)
    except TrackingDataError as exc:
        days = (at - es.epoch_utc).total_seconds() / DAY_S
        raise TrackingDataError(
            f"{hist.path}: --at {iso(at)} is {days:.2f} days after the last element set before it; {exc}"
        ) from None
    r, v = teme_to_gcrf(at, r_teme, v_teme)
    return at, [float(x) for x in r], [float(x) for x in v], hist


_HISTORIES: dict[tuple[str, int, int], TrackingHistory] = {}


def _read_tracking_once(path: str, what: str = "--tle") -> TrackingHistory:
    """:func:`read_tracking` of ``path``, parsed once per process while the file is unchanged (same size and
    modification time): a compliance assessment reads the history for its epoch and again for the fit."""
    import os

    try:
        st = os.stat(path)
    except OSError:
        return read_tracking(path, what)  # its error names the file
    key = (os.path.abspath(path), st.st_size, st.st_mtime_ns, what)
    if key not in _HISTORIES:
        if len(_HISTORIES) >= 4:
            _HISTORIES.pop(next(iter(_HISTORIES)))
        _HISTORIES[key] = read_tracking(path, what)
    return _HISTORIES[key]


def decay(
    scn: LifetimeScenario, at: datetime, r: list, v: list, cb: float, table: str, density: float = 1.0
) -> Any:
    from deorbit.lifetime.propagators import predict_decay

    return predict_decay(
        at,
        r,
        v,
        ballistic_coefficient_m2_kg=cb,
        density_scale=density,
        space_weather_file=table,
        method=scn.method,
        reentry_altitude_km=scn.reentry_altitude_km,
        max_years=scn.max_years,
    )


def predict_lifetime(
    scn: LifetimeScenario,
    *,
    base_dir: str | None = None,
    runs_dir: str | Path | None = None,
    backend: dict[str, Any] | None = None,
) -> Prediction:
    """Fits, forecasts and propagates; ``scn.runs`` > 1 runs the dispersed runs through the campaign engine
    into ``runs_dir`` (a temporary directory if None) on ``backend`` (keyword arguments of
    :func:`deorbit.campaign.run_campaign`: backend, workers, scheduler, cluster, progress, ...; default local)."""
    from deorbit.lifetime.fit import PRIOR_SIGMA_REL, fit_ballistic_coefficient

    t_start = time.perf_counter()
    at, r, v, hist = initial_state(scn, base_dir)
    source = space_weather_for(scn, at, base_dir)
    index_writer = None
    if scn.runs > 1 and getattr(source, "index_key", None) is not None:
        # every member's table and their index for the campaign's workers, written while the fit and the
        # nominal decay compute (the core releases the GIL)
        import threading

        def write_index() -> None:
            try:
                source.write_index()
            except Exception as exc:  # noqa: BLE001 (an optimisation only: the workers then build the tables)
                LOG.debug("space-weather index not written: %s", exc)

        index_writer = threading.Thread(target=write_index, name="deorbit-sw-index", daemon=True)
        index_writer.start()
    prior = scn.prior_m2_kg()
    fit = None

    def fit_with(propagator: str) -> Any:
        LOG.info("fitting C_b to the %d sets at or before %s (%s model)", len(hist), iso(at), propagator)
        return fit_ballistic_coefficient(
            hist,
            at,
            space_weather_file=source.table_path(None),
            prior_m2_kg=prior,
            span_days=scn.fit_span_days,
            reentry_altitude_km=scn.reentry_altitude_km,
            propagator=propagator,
        )

    # the fit's model is the prediction's propagator (under auto the averaged one first, as auto runs it)
    if hist is not None:
        fit = fit_with("numerical" if scn.method == "numerical" else "averaged")
        cb, sigma = fit.ballistic_coefficient_m2_kg, fit.sigma_m2_kg
    else:
        cb = prior  # type: ignore[assignment]
        sigma = scn.ballistic_coefficient_sigma_m2_kg
        if sigma is None:
            sigma = PRIOR_SIGMA_REL * cb
    LOG.info("C_b %.4g ± %.2g m²/kg; propagating the nominal decay", cb, sigma)
    nominal = decay(scn, at, r, v, cb, source.table_path(scn.space_weather_member), scn.density_scale)
    if hist is not None and scn.method == "auto" and nominal.method == "numerical":
        # auto chose the numerical propagator (a lifetime under 30 days, or an eccentric orbit's short decay):
        # fitted and predicted with it
        fit = fit_with("numerical")
        cb, sigma = fit.ballistic_coefficient_m2_kg, fit.sigma_m2_kg
        nominal = decay(scn, at, r, v, cb, source.table_path(scn.space_weather_member), scn.density_scale)
    rows: list[dict[str, Any]] = []
    band = None
    if index_writer is not None:
        index_writer.join()
    if scn.runs > 1:
        LOG.info("%d runs (C_b, density error, forecast members) through the campaign engine", scn.runs)
        rows = _campaign(scn, at, r, v, cb, sigma, source, runs_dir, backend or {})
        band = _band(scn, at, r, v, source, rows)
    summary = _summary(scn, at, fit, cb, sigma, nominal, rows, source, hist)
    summary["compute_s"] = time.perf_counter() - t_start
    return Prediction(summary, fit, nominal, band, rows, source, hist)


def _base_scenario(
    scn: LifetimeScenario, at: datetime, r: list, v: list, cb: float, source: Any
) -> dict[str, Any]:
    base: dict[str, Any] = {
        "kind": "lifetime",
        "name": f"{scn.name} runs",
        "epoch": iso(at),
        "orbit": {"r_gcrf_m": r, "v_gcrf_m_s": v},
        "ballistic_coefficient_m2_kg": cb,
        "space_weather": scn.space_weather
        if not scn.space_weather.startswith("file:")
        else source_mode(source),
        "method": scn.method,
        "runs": 1,
        "max_years": scn.max_years,
        "reentry_altitude_km": scn.reentry_altitude_km,
        "density_scale": 1.0,
    }
    for name in ("f107", "f107a", "ap"):
        if getattr(scn, name) is not None:
            base[name] = getattr(scn, name)
    if source.n_members > 1:
        base["space_weather_member"] = 0
    return base


def source_mode(source: Any) -> str:
    return "file:" + source.table_path(None)


def _campaign(
    scn: LifetimeScenario,
    at: datetime,
    r: list,
    v: list,
    cb: float,
    sigma: float,
    source: Any,
    runs_dir: str | Path | None,
    backend: dict[str, Any],
) -> list[dict[str, Any]]:
    from deorbit.campaign import load_results, run_campaign
    from deorbit.lifetime.toml_text import toml_text

    base = _base_scenario(scn, at, r, v, cb, source)
    disp: list[dict[str, Any]] = []
    if sigma > 0:
        low = -min(3.0 * sigma, 0.9 * cb)
        disp.append(
            {
                "label": "C_b",
                "path": "ballistic_coefficient_m2_kg",
                "distribution": "truncated_normal",
                "mean": 0.0,
                "std": sigma,
                "low": low,
                "high": 3.0 * sigma,
                "apply": "additive",
            }
        )
    disp.append(
        {
            "label": "density error",
            "path": "density_scale",
            "distribution": "truncated_normal",
            "mean": 0.0,
            "std": DENSITY_SIGMA_REL,
            "low": -3 * DENSITY_SIGMA_REL,
            "high": 3 * DENSITY_SIGMA_REL,
            "apply": "multiplicative",
        }
    )
    if source.n_members > 1:
        disp.append(
            {
                "label": "forecast member",
                "path": "space_weather_member",
                "distribution": "choice",
                "values": list(range(source.n_members)),
                "apply": "replace",
            }
        )
    campaign = {
        "base": "base.toml",
        "runs": scn.runs,
        "seed": scn.seed,
        "description": f"lifetime runs of {scn.name} at {iso(at)}",
        "dispersion": disp,
    }
    with tempfile.TemporaryDirectory(prefix="deorbit-lifetime-") as tmp:
        spec_dir = Path(tmp)
        (spec_dir / "base.toml").write_text(toml_text(base), encoding="utf-8")
        (spec_dir / "campaign.toml").write_text(toml_text(campaign), encoding="utf-8")
        out = Path(runs_dir) if runs_dir is not None else spec_dir / "runs"
        run_campaign(spec_dir / "campaign.toml", out, **{"backend": "local", **backend})
        table = load_results(out)
    return table.to_pylist()


def _quantile_utc(at: datetime, days: np.ndarray, q: float) -> float | None:
    """The q-quantile of the lifetimes, a run that did not re-enter counting as beyond every other."""
    if days.size == 0:
        return None
    with np.errstate(invalid="ignore"):  # between two runs that did not re-enter: inf − inf, no quantile
        value = float(np.quantile(np.where(np.isfinite(days), days, np.inf), q, method="linear"))
    return value if math.isfinite(value) else None


def _band(
    scn: LifetimeScenario, at: datetime, r: list, v: list, source: Any, rows: list[dict[str, Any]]
) -> tuple[Any, Any] | None:
    """The decay curves of the runs nearest the 5 % and 95 % re-entry quantiles, run again."""
    ok = [row for row in rows if row.get("status") == "ok"]
    if len(ok) < 2:
        return None
    days = np.array([row["lifetime_days"] if row.get("lifetime_days") is not None else np.inf for row in ok])
    picks = []
    for q in (0.05, 0.95):
        target = np.quantile(days, q, method="nearest")
        k = int(
            np.argmin(
                np.abs(np.where(np.isfinite(days), days, 1e12) - (target if np.isfinite(target) else 1e12))
            )
        )
        row = ok[k]
        picks.append(
            decay(
                scn,
                at,
                r,
                v,
                row["ballistic_coefficient_m2_kg"],
                source.table_path(row.get("space_weather_member")),
                row["density_scale"],
            )
        )
    return picks[0], picks[1]


def _summary(
    scn: LifetimeScenario,
    at: datetime,
    fit: Any,
    cb: float,
    sigma: float,
    nominal: Any,
    rows: list[dict[str, Any]],
    source: Any,
    hist: TrackingHistory | None,
) -> dict[str, Any]:
    ok = [row for row in rows if row.get("status") == "ok"]
    if ok:
        days = np.array([row["lifetime_days"] if row["lifetime_days"] is not None else np.inf for row in ok])
        med, p05, p95 = (_quantile_utc(at, days, q) for q in (0.5, 0.05, 0.95))
        share = float(np.isfinite(days).mean())
    else:
        med = nominal.lifetime_days if nominal.reentered else None
        p05 = p95 = None
        share = 1.0 if nominal.reentered else 0.0

    def when(d: float | None) -> str | None:
        return None if d is None else iso(at + timedelta(days=d))

    horizon = f"beyond {scn.max_years:g} years (the horizon, --max-years)"
    if getattr(nominal, "horizon_limited_by_table", False):
        horizon = f"beyond {nominal.horizon_days / YEAR_DAYS:.3g} years (the end of the space-weather table)"
    out: dict[str, Any] = {
        "kind": "lifetime",
        "name": scn.name,
        "object_id": hist.object_id if hist else None,
        "object_name": hist.name if hist else None,
        "international_designator": hist.latest().international_designator if hist else None,
        "tracking_file": hist.path if hist else None,
        "at_utc": iso(at),
        "reentry_utc": when(med),
        "reentry_utc_p05": when(p05),
        "reentry_utc_p95": when(p95),
        "lifetime_days": med,
        "lifetime_days_p05": p05,
        "lifetime_days_p95": p95,
        "reentered": med is not None,
        "lifetime": f"{med:.2f} days" if med is not None else horizon,
        "share_of_runs_reentered": share if ok else None,
        "nominal_reentry_utc": iso(nominal.reentry_utc) if nominal.reentered else None,
        "nominal_lifetime_days": nominal.lifetime_days if nominal.reentered else None,
        "ballistic_coefficient_m2_kg": cb,
        "ballistic_coefficient_sigma_m2_kg": sigma,
        "fit_method": fit.method if fit else "given",
        "fit_propagator": fit.propagator if fit else None,
        "fit_note": fit.note if fit else "C_b from the given C_d A / m (no tracking data), with its prior 1σ",
        "fit_span_days": fit.span_days if fit else None,
        "fit_sets_used": fit.sets_used if fit else 0,
        "fit_sets_rejected": fit.sets_rejected if fit else 0,
        "fit_rejected": [vars(x) for x in fit.rejected] if fit else [],
        "fit_rms_km": fit.rms_km if fit else None,
        "prior_ballistic_coefficient_m2_kg": scn.prior_m2_kg(),
        "space_weather": source.label,
        "space_weather_mode": scn.space_weather,
        "method": nominal.method,
        "third_bodies": nominal.third_bodies,
        "runs": scn.runs,
        "runs_ok": len(ok) if rows else None,
        "seed": scn.seed,
        "density_sigma_rel": DENSITY_SIGMA_REL if rows else None,
        "max_years": scn.max_years,
        "reentry_altitude_km": scn.reentry_altitude_km,
        "window": "5-95 % of the runs" if ok else "none: one run (give --runs N for the window)",
        "compute_s": None,
    }
    missing = [k for k in SUMMARY_KEYS if k not in out]
    if missing:  # a guard on this function itself
        raise AssertionError(f"summary lacks {missing}")
    return out


def write_outputs(
    pred: Prediction,
    out_dir: Path,
    fmt: str = "parquet",
    plots: bool = True,
    scn: LifetimeScenario | None = None,
    base_dir: str | None = None,
) -> dict[str, Any]:
    """The tables, plots and summary of a prediction; with its scenario ``scn``, also the exchange files
    (``reentry.rdm``, ``trajectory.oem``, ``prediction.czml``) and the footprint map of the re-entry window."""
    from deorbit._io import write_json, write_table

    out_dir.mkdir(parents=True, exist_ok=True)
    files = []
    if pred.fit is not None and pred.fit.t_days.size:
        f = pred.fit
        cols = {
            "t_days": f.t_days,
            "mean_altitude_observed_km": f.observed_km,
            "mean_altitude_fitted_km": f.model_km,
            "residual_km": f.observed_km - f.model_km,
            "used": f.used.astype(np.int8),
        }
        files.append(write_table(out_dir / "fit", cols, fmt).name)
    n = pred.nominal
    cols = {
        "t_days": np.asarray(n.t_days),
        "mean_altitude_km": np.asarray(n.mean_altitude_km),
        "perigee_km": np.asarray(n.perigee_km),
        "apogee_km": np.asarray(n.apogee_km),
    }
    files.append(write_table(out_dir / "decay", cols, fmt).name)
    summary = dict(pred.summary)
    summary["files"] = files
    if plots:
        from deorbit.lifetime.plots import lifetime_plots

        summary["plots"] = lifetime_plots(pred, out_dir)
    if scn is not None:
        from deorbit.compliance.job import write_lifetime_exchange

        more_files, more_plots = write_lifetime_exchange(pred, scn, out_dir, base_dir, plots)
        summary["files"] = files + list(more_files)
        if plots:
            summary["plots"] = list(summary["plots"]) + list(more_plots)
    write_json(out_dir / "summary.json", summary)
    return summary


def run(
    scn: LifetimeScenario,
    out_dir: Path,
    base_dir: str | None = None,
    fmt: str | None = None,
    plots: bool | None = None,
    progress: bool = True,
) -> dict[str, Any]:
    """The `deorbit run` job of a lifetime scenario (``--duration-days`` shortens ``max_years``, to one day
    at least: the kind's duration field)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    pred = predict_lifetime(
        scn,
        base_dir=base_dir,
        runs_dir=out_dir / "runs" if scn.runs > 1 else None,
        backend={"progress": progress},
    )
    return write_outputs(
        pred, out_dir, fmt or scn.output.format, scn.output.plots if plots is None else plots, scn, base_dir
    )


__all__ = ["DENSITY_SIGMA_REL", "SUMMARY_KEYS", "Prediction", "predict_lifetime", "run", "write_outputs"]
