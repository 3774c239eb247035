"""`deorbit guidance` and `deorbit run` of p2 scenarios end to end (the real core; about 30 s in all)."""

from __future__ import annotations

import csv
import datetime as dt
import json
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, run_cli

FAST = """
kind = "p2"
name = "fast"
[orbit]
epoch = "2018-01-01T00:00:00Z"
altitude_km = {altitude_km}   # given: no search for the start altitude
[target]
lat_deg = 30.0
lon_deg = 45.0
[guidance]
min_lifetime_days = {min_life}
[refresh]
min_lifetime_days = {min_life}
[output]
format = "csv"
"""

SUMMARY_KEYS = {
    "deorbited",
    "target_lat_deg",
    "target_lon_deg",
    "guidance_error_km",
    "guidance_reentry_lat_deg",
    "guidance_reentry_lon_deg",
    "guidance_reentry_utc",
    "reentry_lat_deg",
    "reentry_lon_deg",
    "reentry_utc",
    "tracking_error_km_at_120km",
    "tracking_error_km_at_90km",
    "deorbit_altitude_km",
    "motor_on_fraction",
    "guidance_propagations",
    "guidance_compute_s",
    "start_altitude_km",
}


def _utc(text: str) -> dt.datetime:
    return dt.datetime.fromisoformat(text)


def _scenario(tmp_path: Path, altitude_km: float, min_life: float = 2.0) -> Path:
    path = tmp_path / "fast.toml"
    path.write_text(FAST.format(altitude_km=altitude_km, min_life=min_life))
    return path


def test_guidance_writes_a_profile_that_reaches_the_target(tmp_path: Path):
    out = tmp_path / "g"
    p = run_cli(
        "guidance", str(_scenario(tmp_path, 330.0)), "-o", str(out), "--quiet", "--target-lat-deg", "20"
    )
    assert p.returncode == 0, p.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert SUMMARY_KEYS <= set(summary)
    assert summary == json.loads(p.stdout)
    assert summary["target_lat_deg"] == pytest.approx(20.0)  # the override
    assert summary["start_altitude_km"] == pytest.approx(330.0)
    assert summary["guidance_converged"] and summary["guidance_error_km"] <= 25.0
    assert summary["reentry_utc"] is None and not summary["deorbited"]  # guidance only: no closed loop
    reentry = _utc(summary["guidance_reentry_utc"])
    assert dt.timedelta(days=3) < reentry - _utc("2018-01-01T00:00:00Z") < dt.timedelta(days=30)

    with (out / "cb_profile.csv").open(newline="") as f:
        rows = list(csv.DictReader(f))
    assert rows and list(rows[0]) == ["start_utc", "end_utc", "cb_m2_kg"]
    starts = [_utc(r["start_utc"]) for r in rows]
    ends = [_utc(r["end_utc"]) for r in rows]
    assert starts[0] == _utc("2018-01-01T00:00:00Z")
    assert all(a < b for a, b in zip(starts, ends)) and all(b <= c for b, c in zip(ends, starts[1:]))
    cb = np.array([float(r["cb_m2_kg"]) for r in rows])
    assert np.all((cb >= summary["cb_min_m2_kg"] * (1 - 1e-9)) & (cb <= summary["cb_max_m2_kg"] * (1 + 1e-9)))

    guidance = json.loads((out / "guidance.json").read_text())
    assert guidance["converged"] and guidance["iterations"] and guidance["profile"]
    assert guidance["iterations"][-1]["error_km"] == pytest.approx(summary["guidance_error_km"], rel=0.5)
    pngs = {f.name for f in out.glob("*.png")}
    assert {"ground_track.png", "cb_profile.png", "guidance_convergence.png"} <= pngs
    assert not any(f.name.endswith(".tmp") for f in out.iterdir())
    kept = (out / "scenario.toml").read_text()  # the scenario it came from, with the override, for the report
    assert "target_lat_deg = 20.0" in kept and _scenario(tmp_path, 330.0).read_text() in kept


def test_guidance_refuses_other_kinds_and_bad_targets(tmp_path: Path):
    p = run_cli("guidance", str(ROOT / "scenarios/p1/electrospray.toml"), "-o", str(tmp_path / "x"))
    assert p.returncode == 2
    assert "guidance needs a p2 scenario" in p.stderr
    p = run_cli(
        "guidance", str(_scenario(tmp_path, 330.0)), "-o", str(tmp_path / "y"), "--target-lat-deg", "80"
    )
    assert p.returncode == 2 and "--target-lat-deg" in p.stderr
    p = run_cli(
        "run",
        str(ROOT / "scenarios/p1/electrospray.toml"),
        "-o",
        str(tmp_path / "z"),
        "--target-lon-deg",
        "1",
    )
    assert p.returncode == 2 and "p2 scenario" in p.stderr
    assert not any((tmp_path / d).exists() for d in ("x", "y", "z"))


def test_run_closes_the_loop_and_tracks_the_guidance(tmp_path: Path):
    out = tmp_path / "r"
    scenario = _scenario(tmp_path, 250.0, min_life=0.25)  # re-enters within a day: a short closed loop
    p = run_cli("run", str(scenario), "-o", str(out), "--quiet", "--target-lon-deg", "50")
    assert p.returncode == 0, p.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert SUMMARY_KEYS <= set(summary)
    assert summary["target_lon_deg"] == pytest.approx(50.0)
    assert summary["deorbited"] and summary["reentry_utc"] is not None
    assert summary["tracking_error_km_at_120km"] < summary["max_position_error_km"] + 1e-9
    assert 0.0 <= summary["motor_on_fraction"] <= 1.0
    data = np.genfromtxt(out / "timeseries.csv", delimiter=",", names=True)
    assert data.size > 10 and np.all(np.diff(data["t_s"]) > 0)
    assert data["altitude_km"][-1] < data["altitude_km"][0]
    assert (out / "fig09_tracking.png").exists()
    _check_the_final_crossing(summary, data)


WGS84_A_M = 6378137.0
WGS84_F = 1.0 / 298.257223563
MEAN_EARTH_RADIUS_M = 6371008.8
CONTROL_STEP_S = 60.0


def _ecef_m(lat_deg: float, lon_deg: float, alt_km: float) -> np.ndarray:
    """WGS-84 geodetic to Earth-fixed Cartesian (written here, independently of the core)."""
    lat, lon, h = np.radians(lat_deg), np.radians(lon_deg), alt_km * 1000.0
    e2 = WGS84_F * (2.0 - WGS84_F)
    n = WGS84_A_M / np.sqrt(1.0 - e2 * np.sin(lat) ** 2)
    return np.array(
        [
            (n + h) * np.cos(lat) * np.cos(lon),
            (n + h) * np.cos(lat) * np.sin(lon),
            (n * (1 - e2) + h) * np.sin(lat),
        ]
    )


def _haversine_m(lat1: float, lon1: float, lat2: float, lon2: float) -> float:
    a1, o1, a2, o2 = np.radians([lat1, lon1, lat2, lon2])
    h = np.sin((a2 - a1) / 2) ** 2 + np.cos(a1) * np.cos(a2) * np.sin((o2 - o1) / 2) ** 2
    return float(2.0 * MEAN_EARTH_RADIUS_M * np.arcsin(np.sqrt(h)))


def _check_the_final_crossing(summary: dict, data: np.ndarray) -> None:
    """The run ends at its 90 km crossing, inside the last control step (not at the step's end), and the
    90 km figures are those of that instant: the same-time error recomputed here from the last row's
    geodetic positions of spacecraft and guidance, the miss from its ground point."""
    t = data["t_s"]
    end_s = summary["end_days"] * 86400.0
    assert t[-1] == pytest.approx(end_s, abs=1e-3)
    assert 0.0 < t[-1] - t[-2] < CONTROL_STEP_S  # the crossing falls inside a step, not on its end
    assert data["altitude_km"][-1] == pytest.approx(summary["final_altitude_km"], abs=1e-3)
    last = data[-1]
    sc = _ecef_m(last["lat_deg"], last["lon_deg"], last["altitude_km"])
    guid = _ecef_m(last["guidance_lat_deg"], last["guidance_lon_deg"], last["guidance_altitude_km"])
    same_time_m = float(np.linalg.norm(sc - guid))
    assert summary["position_error_km_at_90km_same_time"] * 1000.0 == pytest.approx(same_time_m, abs=1.0)
    assert float(np.linalg.norm([last["dx_m"], last["dy_m"], last["dz_m"]])) == pytest.approx(
        same_time_m, abs=1.0
    )
    miss_m = _haversine_m(
        last["lat_deg"], last["lon_deg"], summary["target_lat_deg"], summary["target_lon_deg"]
    )
    assert summary["miss_target_km_at_90km"] * 1000.0 == pytest.approx(miss_m, abs=1.0)
    # the largest error while tracked: the samples up to the 120 km crossing, recomputed from the series
    tracked = data["t_s"] <= summary["reentry_days"] * 86400.0
    dr_km = np.sqrt(data["dx_m"] ** 2 + data["dy_m"] ** 2 + data["dz_m"] ** 2) / 1000.0
    assert summary["max_position_error_km_to_120km"] == pytest.approx(dr_km[tracked].max(), rel=1e-6)
    assert summary["max_position_error_km"] == pytest.approx(dr_km.max(), rel=1e-6)
