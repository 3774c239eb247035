"""`deorbit compliance` end to end on a short-lived orbit (days, so that the runs are quick): the rules in
--json and summary.json, the files (RDM, OEM, CZML, plots with the footprint map, report), the drag-device
disposal, the scenario kind, and bad input."""

from __future__ import annotations

import json

import pytest
from conftest import run_cli

ORBIT = ["--epoch", "2023-06-01T00:00:00Z", "--elements", "6628.137", "0.001", "97.5", "10", "0", "0"]
BODY = ["--mass-kg", "4", "--area-m2", "0.03", "--cd", "2.2", "--space-weather", "observed"]
RULE_KEYS = {"name", "limit_years", "probability", "required_probability", "compliant", "margin_days"}


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    out = tmp_path_factory.mktemp("c") / "out"
    p = run_cli("compliance", *ORBIT, *BODY, "--runs", "4", "--workers", "1", "--seed", "3",
                "--end-of-mission", "2023-05-01T00:00:00Z", "-o", str(out), "--json", "--quiet")
    assert p.returncode == 0, p.stderr
    return out, json.loads(p.stdout)


def test_rules_and_lifetime_figures(result):
    out, printed = result
    summary = json.loads((out / "summary.json").read_text())
    assert printed["rules"] == summary["rules"]
    assert [r["name"] for r in summary["rules"]] == ["FCC 47 CFR 25.283(e)", "ESA ESSB-ST-U-007", "IADC / ISO 24113"]
    for rule in summary["rules"]:
        assert RULE_KEYS <= set(rule) and rule["compliant"] and rule["probability"] == 1.0
    for key in ("at_utc", "reentry_utc", "reentry_utc_p05", "reentry_utc_p95", "lifetime_days",
                "ballistic_coefficient_m2_kg", "runs", "space_weather", "method"):
        assert key in summary
    assert 1.0 < summary["lifetime_days"] < 30.0 and summary["runs"] == 4
    # the margin: the deadline (end of the mission, a month before the epoch, + 5 years) minus the re-entry
    # at the required quantile of the runs (0.5 of 4 runs: the second)
    from deorbit.campaign import load_results

    days = sorted(r["lifetime_days"] for r in load_results(out / "runs").to_pylist())
    fcc, esa, _ = summary["rules"]
    assert fcc["margin_days"] == pytest.approx(5 * 365.25 - 31.0 - days[1], abs=1e-6)
    assert esa["margin_days"] == pytest.approx(5 * 365.25 - 31.0 - days[3], abs=1e-6)


def test_files_of_a_compliance_run(result):
    out, summary = result
    for name in ("reentry.rdm", "trajectory.oem", "prediction.czml", "report.html", "scenario.toml",
                 "footprint.png", "decay.png"):
        assert (out / name).is_file(), name
    rdm = (out / "reentry.rdm").read_text()
    assert f"ORBIT_LIFETIME       = {summary['lifetime_days']!r} [d]" in rdm
    html = (out / "report.html").read_text()
    assert "FCC 47 CFR 25.283(e)" in html and html.count('src="data:image/png;base64,') >= 3
    czml = {p["id"]: p for p in json.loads((out / "prediction.czml").read_text())}
    assert {"trajectory", "reentry_window", "reentry_median"} <= set(czml)
    from deorbit.scenario import load_scenario

    scn = load_scenario(out / "scenario.toml")
    assert scn.kind == "compliance" and scn.runs == 4


def test_drag_device_disposal_shortens_the_lifetime(result, tmp_path):
    _, natural = result
    p = run_cli("compliance", *ORBIT, *BODY, "--runs", "1", "--disposal", "drag-device", "--json", "--quiet")
    assert p.returncode == 0, p.stderr
    s = json.loads(p.stdout)
    assert s["disposal"]["kind"] == "drag-device" and s["disposal"]["device_model"].startswith("P2 device")
    assert s["ballistic_coefficient_m2_kg"] > 10 * natural["ballistic_coefficient_m2_kg"]
    assert s["lifetime_days"] < 0.5 * natural["lifetime_days"]


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--solve-for", "area"], "solve_for"),
        (["--disposal", "thrust"], "--thrust-days"),
        (["--disposal", "drag-device", "--device-area-m2", "-1"], "--device-area-m2"),
        (["--end-of-mission", "yesterday"], "--end-of-mission must be an ISO 8601 UTC time"),
        (["--disposal", "thrust", "--thrust-days", "1", "--thruster", "warp"], "--thruster allowed: electrospray"),
    ],
)
def test_bad_input_names_the_option(extra, message, tmp_path):
    p = run_cli("compliance", *ORBIT, *BODY, "--runs", "1", *extra, "-o", str(tmp_path / "o"), "--quiet")
    assert p.returncode == 2 and message in p.stderr and "Traceback" not in p.stderr, p.stderr
    assert not (tmp_path / "o").exists()


def test_a_lifetime_prediction_gets_the_rdm_oem_czml_and_footprint(tmp_path):
    """The exchange files of a plain `deorbit lifetime` prediction (no disposal, no rules), written by the
    same code as compliance's: the RDM's lifetime and window are the summary's, the OEM/CZML trajectory
    starts at the prediction epoch from the initial state, the footprint's track spans the 5-95 % window."""
    from deorbit import cli as _cli
    from deorbit.compliance.job import write_lifetime_exchange
    from deorbit.lifetime.cli import scenario_from_args
    from deorbit.lifetime.job import initial_state, predict_lifetime

    args = _cli.build_parser(["lifetime"]).parse_args(
        ["lifetime", *ORBIT, *BODY, "--runs", "4", "--seed", "3"])
    scn = scenario_from_args(args)
    pred = predict_lifetime(scn, runs_dir=tmp_path / "runs", backend={"progress": False, "workers": 1})
    files, plots = write_lifetime_exchange(pred, scn, tmp_path)
    assert files == ["reentry.rdm", "trajectory.oem", "prediction.czml"] and plots == ["footprint.png"]
    s = pred.summary
    rdm = (tmp_path / "reentry.rdm").read_text()
    assert f"ORBIT_LIFETIME       = {s['lifetime_days']!r} [d]" in rdm
    assert f"ORBIT_LIFETIME_WINDOW_END = {s['lifetime_days_p95']!r} [d]" in rdm
    assert f"ORBIT_LIFETIME_WINDOW_START = {s['lifetime_days_p05']!r} [d]" in rdm
    czml = {p["id"]: p for p in json.loads((tmp_path / "prediction.czml").read_text())}
    at, r0, _v0, _ = initial_state(scn, None)
    pos = czml["trajectory"]["position"]
    assert pos["epoch"].startswith(at.strftime("%Y-%m-%dT%H:%M:%S"))
    first = pos["cartesian"][:4]
    assert first[0] == 0.0 and first[1:] == pytest.approx(r0, abs=1e-3)
    line = czml["reentry_window"]["polyline"]["positions"]["cartographicDegrees"]
    assert len(line) >= 3 * 10
    assert (tmp_path / "footprint.png").stat().st_size > 10_000
