"""`deorbit mission` and `deorbit run` of a mission scenario: the outputs and the summary keys; bad input named
at its field before anything runs."""

from __future__ import annotations

import json
from pathlib import Path

import pyarrow.parquet as pq
from conftest import ROOT, run_cli
from deorbit.scenario import load_scenario

SHORT = """
kind = "mission"
name = "cli"
[orbit]
lifetime_days = 2.0
[truth]
density_error = "none"
[mission]
deploy_altitude_km = 300.0
max_days = 0.05
[conops]
post_deploy_wait_min = 5.0
settle_min = 5.0
[[commands]]
command = "set_target"
latitude_deg = 30.0
longitude_deg = 45.0
phase = "WAIT"
[[faults]]
kind = "deployer_jam"
boom = 3
phase = "BOOM_DEPLOY"
after_s = 120.0
"""
REQUIRED = ("reentered", "final_mode", "success_score_percent", "resets", "faults_detected",
            "mission_elapsed_days", "wall_time_s", "phase_durations_days", "min_battery_soc", "load_shedding_s",
            "commands", "reentry_120km", "tracking_error_km_at_120km", "guidance_error_km")


def test_mission_command_writes_the_outputs(tmp_path: Path):
    scn = tmp_path / "short.toml"
    scn.write_text(SHORT)
    out = tmp_path / "out"
    p = run_cli("mission", str(scn), "-o", str(out), "--quiet")
    assert p.returncode == 0, p.stderr
    assert "mission cli:" in p.stdout
    summary = json.loads((out / "summary.json").read_text())
    for key in REQUIRED:
        assert key in summary, key
    assert summary["faults_detected"] == {"BOOM_JAM": 1}
    assert summary["commands"]["executed"] == 1
    names = {f.name for f in out.iterdir()}
    assert {"summary.json", "telemetry.parquet", "events.jsonl", "guidances.json", "timeline.png",
            "altitude_cb.png"} <= names
    table = pq.read_table(out / "telemetry.parquet")
    for col in ("t_s", "phase", "mode", "soc", "rate_deg_s", "boom3_m", "cb_actual_m2_kg", "altitude_km"):
        assert col in table.column_names
    phases = table.column("phase").to_pylist()
    assert phases[0] == "DEPLOYED" and "BOOM_DEPLOY" in phases
    events = [json.loads(line) for line in (out / "events.jsonl").read_text().splitlines()]
    transitions = [e for e in events if e["kind"] == "transition"]
    assert all(e["cause"] for e in transitions) and transitions[0]["to"] == "WAIT"
    assert any(e["kind"] == "injection" and e["source"] == "simulator" for e in events)


def test_deorbit_run_takes_a_mission_scenario_too(tmp_path: Path):
    scn = tmp_path / "short.toml"
    scn.write_text(SHORT.replace("max_days = 0.05", "max_days = 0.01"))
    out = tmp_path / "run"
    p = run_cli("run", str(scn), "-o", str(out), "--quiet", "--no-plots", "--format", "csv")
    assert p.returncode == 0, p.stderr
    assert (out / "telemetry.csv").exists() and (out / "summary.json").exists()
    header = (out / "telemetry.csv").read_text().splitlines()[0].split(",")
    assert "phase_code" in header and "phase" not in header


def test_bad_mission_input_names_the_field(tmp_path: Path):
    scn = tmp_path / "bad.toml"
    scn.write_text(SHORT.replace("boom = 3", "boom = 4"))
    p = run_cli("mission", str(scn), "-o", str(tmp_path / "out"), "--quiet")
    assert p.returncode == 2
    assert "faults[0].boom" in p.stderr or "faults.0.boom" in p.stderr
    assert not (tmp_path / "out").exists()


def test_the_shipped_mission_scenario_loads():
    scn = load_scenario(ROOT / "scenarios/d3/mission.toml", kinds=("mission",))
    kinds = {f.kind for f in scn.faults}
    assert kinds == {"deployer_jam", "seu_reset", "uplink_lost", "low_battery"}
    assert any(c.replay for c in scn.commands)


def test_ground_without_a_ground_station_is_refused_before_anything_runs(tmp_path: Path):
    scn = tmp_path / "short.toml"
    scn.write_text(SHORT)
    p = run_cli("mission", str(scn), "-o", str(tmp_path / "out"), "--quiet", "--ground",
                "--ground-url", "http://127.0.0.1:9/")
    assert p.returncode == 2
    assert "deorbit ground up" in p.stderr
    assert not (tmp_path / "out").exists()
