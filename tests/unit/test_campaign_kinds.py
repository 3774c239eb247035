"""Campaigns of the real simulation kinds (no stand-in runner): the shipped orbit lifetime campaign and a
short P1 campaign, run through the engine."""

from __future__ import annotations

import math
from pathlib import Path

from deorbit.campaign import load_results, read_manifest, run_campaign, summarize
from deorbit.sims.units import DAY_S
from test_campaign_support import rows_without_timing

ROOT = Path(__file__).resolve().parents[2]
ORBIT_CAMPAIGN = ROOT / "scenarios" / "orbit" / "lifetime_montecarlo.toml"
P1_BASE = ROOT / "scenarios" / "p1" / "electrospray.toml"
STOP_ALTITUDE_KM = 100.0  # reentry_250km_history.toml
DUTY_CYCLE_S = 5.0  # electrospray.toml: torquer_on_s + measure_s


def _orbit_campaign(folder: Path, runs: int, overrides: str = "") -> Path:
    """The shipped lifetime campaign with fewer runs (and optional overrides), its base named absolutely."""
    text = ORBIT_CAMPAIGN.read_text(encoding="utf-8")
    assert "runs = 20\n" in text and 'base = "reentry_250km_history.toml"' in text
    text = text.replace("runs = 20\n", f"runs = {runs}\n").replace(
        'base = "reentry_250km_history.toml"',
        f'base = "{ORBIT_CAMPAIGN.parent / "reentry_250km_history.toml"}"',
    )
    if overrides:
        text = text.replace("\n[[dispersion]]", f"\n[overrides]\n{overrides}\n\n[[dispersion]]", 1)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "lifetime.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_shipped_orbit_lifetime_campaign_runs(tmp_path):
    report = run_campaign(
        _orbit_campaign(tmp_path, runs=3), tmp_path / "out", backend="serial", progress=False
    )
    assert report.complete and report.ok == 3
    assert read_manifest(tmp_path / "out")["runner"] == "deorbit.sims.orbit.campaign:run"
    rows = load_results(tmp_path / "out").to_pylist()
    for row in rows:
        # 250 km with C_b ~ 0.2 m^2/kg re-enters in about a day, well inside the 30-day duration
        assert row["status"] == "ok" and row["reentered"] is True
        assert 0.2 < row["lifetime_days"] < 5.0
        assert row["lifetime_days"] == row["reentry_time_days"] == row["end_time_days"]
        assert abs(row["final_altitude_km"] - STOP_ALTITUDE_KM) < 1.0
        assert row["final_perigee_altitude_km"] < STOP_ALTITUDE_KM
        assert row["compute_s"] > 0.0
    lifetime = summarize(tmp_path / "out")["orbit"]
    assert lifetime["reentered"] == 3 and lifetime["not_reentered"] == 0
    assert lifetime["max_lifetime_days"] == max(r["lifetime_days"] for r in rows)


def test_orbit_run_that_does_not_reenter_has_no_lifetime(tmp_path):
    campaign = _orbit_campaign(tmp_path, runs=2, overrides='"propagation.duration_days" = 0.1')
    run_campaign(campaign, tmp_path / "out", backend="serial", progress=False)
    for row in load_results(tmp_path / "out").to_pylist():
        assert row["status"] == "ok" and row["reentered"] is False
        assert row["lifetime_days"] is None and row["reentry_time_days"] is None
        assert math.isclose(row["end_time_days"], 0.1, rel_tol=1e-9)
        assert 150.0 < row["final_altitude_km"] < 260.0
    lifetime = summarize(tmp_path / "out")["orbit"]
    assert (
        lifetime["reentered"] == 0
        and lifetime["not_reentered"] == 2
        and lifetime["max_lifetime_days"] is None
    )


P1_CAMPAIGN = f"""
base = "{P1_BASE}"
runs = 3
seed = 424242

[overrides]
"simulation.duration_days" = 0.005
"attitude.quaternion" = [0.0, 0.0, 0.0, 1.0]

[[dispersion]]
path = "spacecraft.mass_kg"
distribution = "uniform"
low = -0.1
high = 0.1
apply = "multiplicative"

[[dispersion]]
path = "attitude.quaternion"
distribution = "random_quaternion"

[[dispersion]]
path = "attitude.rate_rad_s"
distribution = "uniform"
low = -0.017
high = 0.017
per_axis = true
apply = "replace"
"""


def _without_compute_time(rows: list[dict]) -> list[dict]:
    return [{k: v for k, v in row.items() if k != "compute_s"} for row in rows]


def test_real_p1_runner_short_campaign_is_sane_and_reproducible(tmp_path):
    campaign = tmp_path / "p1.toml"
    campaign.write_text(P1_CAMPAIGN, encoding="utf-8")
    run_campaign(campaign, tmp_path / "serial", backend="serial", progress=False)
    assert read_manifest(tmp_path / "serial")["runner"] == "deorbit.sims.p1.campaign:run"
    rows = load_results(tmp_path / "serial").to_pylist()
    assert [r["status"] for r in rows] == ["ok"] * 3, [r["error"] for r in rows]
    for row in rows:
        assert row["deorbited"] is False and row["deorbit_time_days"] is None  # 7 minutes from 900 km
        # the simulation runs whole duty cycles (4 s torquers + 1 s magnetometer): it ends within one past 0.005 d
        assert 0.005 <= row["end_time_days"] <= 0.005 + DUTY_CYCLE_S / DAY_S
        # 900 km, e = 1e-3: perigee a(1 - e) - R_E = 892.9 km. In 7 minutes the thrust (1.8 mN on 3.5 kg:
        # 0.2 m/s) lowers it by well under 1 km; the osculating value moves by the J2 short-period band
        assert 885.0 < row["initial_perigee_altitude_km"] < 900.0
        assert abs(row["perigee_drop_km"]) < 15.0
        assert 0.0 <= row["thruster_duty_fraction"] <= 1.0 and row["propellant_used_kg"] >= 0.0
        assert row["cycles"] > 10 and row["integration_steps"] > row["cycles"]
        assert row["engine"] == "electrospray" and row["compute_s"] > 0.0
    # the runs differ (each has its own draw and seed) ...
    assert len({r["tracking_error_deg_max_after_1d"] for r in rows} | {r["seed"] for r in rows}) > 3
    assert len({r["input.spacecraft.mass_kg"] for r in rows}) == 3
    # ... and the same campaign seed gives the same runs, on another backend too
    run_campaign(campaign, tmp_path / "local", backend="local", workers=2, progress=False)
    again = load_results(tmp_path / "local")
    assert _without_compute_time(rows_without_timing(again)) == _without_compute_time(
        rows_without_timing(load_results(tmp_path / "serial"))
    )
