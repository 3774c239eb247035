"""The d3_faults simulation kind: the shipped run through the CLI, a small fault campaign end to end (a missed
detection fails its run), bad input refused naming the field (scenario, core, binding)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from conftest import ROOT, run_cli
from deorbit import _native
from deorbit.campaign import run_campaign, summarize
from deorbit.errors import InputError
from deorbit.scenario import ScenarioError, scenario_from_dict
from deorbit.sims import d3_faults
from deorbit.sims.d3_faults.campaign import MissedDetection, summarize_runs
from deorbit.sims.d3_faults.campaign import run as campaign_run

DEPLOYER = ROOT / "scenarios" / "d3" / "deployer.toml"


def test_shipped_run_writes_series_summary_and_plot(tmp_path: Path):
    out = tmp_path / "out"
    p = run_cli("run", str(DEPLOYER), "-o", str(out), "--quiet")
    assert p.returncode == 0, p.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["kind"] == "d3_faults" and s["fault_kind"] == "none" and s["passed"]
    assert s["moves_done"] == 2 and abs(s["final_command_error_m"]) <= 0.02
    assert {"deployer.parquet", "deployer.png"} <= {f.name for f in out.iterdir()}


def _campaign(tmp_path: Path, runs: int, extra: str = "") -> Path:
    shutil.copy(DEPLOYER, tmp_path / "deployer.toml")
    text = (ROOT / "scenarios" / "d3" / "faults.toml").read_text().replace("runs = 30", f"runs = {runs}")
    path = tmp_path / "faults.toml"
    path.write_text(text + extra)
    return path


def test_fault_campaign_end_to_end(tmp_path: Path):
    report_dir = tmp_path / "camp"
    run_campaign(_campaign(tmp_path, 6), report_dir, backend="serial", progress=False)
    summary = summarize(report_dir)
    assert summary["ok"] == 6 and summary["error"] == 0, summary["errors"]
    per_kind = summary["d3_faults"]["per_fault_kind"]
    assert sum(e["runs"] for e in per_kind.values()) == 6
    assert summary["d3_faults"]["all_detected"] is True
    for kind, entry in per_kind.items():
        if kind != "none":
            assert entry["detection_rate"] == 1.0
            assert 0.0 <= entry["latency_s"]["max"] <= d3_faults.job.LATENCY_LIMIT_S[kind]


def test_a_missed_detection_fails_the_run_and_counts_against_its_kind(tmp_path: Path):
    data = scenario_from_dict({"kind": "d3_faults"}).model_dump()
    data["fault"].update(kind="jam", onset_s=20.0)
    data["control"]["stall_current_A"] = 0.9  # above the stall current: a jam can no longer be seen
    with pytest.raises(MissedDetection, match="d3 fault 'jam'"):
        campaign_run(data, seed=5)
    # the summary attributes such a failure to its fault kind
    import pyarrow as pa

    ok = pa.table({"fault_kind": ["jam"], "detection_latency_s": [0.12]})
    errors = [{"run_index": 1, "seed": 5, "error": "MissedDetection: d3 fault 'jam' (onset 20.0 s): ..."}]
    out = summarize_runs(ok, {"error": 1, "errors": errors})
    assert out["per_fault_kind"]["jam"] == {
        "runs": 2, "failed": 1, "detected": 1, "detection_rate": 0.5,
        "latency_s": {"count": 1, "mean": 0.12, "min": 0.12, "max": 0.12, "p95": 0.12},
    }
    assert out["all_detected"] is False


@pytest.mark.parametrize(
    ("section", "values", "field"),
    [
        ("deployer", {"boom_length_max_m": 3.8}, "deployer.boom_length_max_m"),
        ("deployer", {"supply_voltage_V": -8.2}, "deployer.supply_voltage_V"),
        ("deployer", {"initial_length_m": 3.0, "boom_length_max_m": 2.0}, "deployer.initial_length_m"),
        ("profile", {"lengths_m": [4.0]}, "profile.lengths_m"),
        ("fault", {"kind": "screws"}, "fault.kind"),
        ("fault", {"onset_s": -1.0}, "fault.onset_s"),
        ("control", {"step_s": 0.0}, "control.step_s"),
    ],
)
def test_bad_scenario_input_names_the_field(section: str, values: dict, field: str):
    with pytest.raises(ScenarioError, match=field.replace(".", r"\.")):
        scenario_from_dict({"kind": "d3_faults", section: values})


def test_bad_core_input_names_the_field():
    with pytest.raises(InputError, match="deployer.boom_length_max_m"):
        _native.Deployer({**_native.deployer_defaults(), "boom_length_max_m": 3.71})
    with pytest.raises(InputError, match="deployer.supply_voltage_V"):
        _native.Deployer({**_native.deployer_defaults(), "supply_voltage_V": 0.0})
    dep = _native.Deployer()
    with pytest.raises(InputError, match="deployer.dt_s"):
        dep.step(-0.1, "deploy")
    with pytest.raises(InputError, match="deployer command"):
        dep.step(0.1, "sideways")
    with pytest.raises(InputError, match="deployer fault"):
        dep.inject_fault({"kind": "screws_backed_out"}, 1.0)


@pytest.mark.parametrize(
    ("field", "core_field", "key", "to_si"),
    [
        ("supply_voltage_V", "supply_voltage_V", "deployer.supply_voltage_V", 1.0),
        ("current_noise_mA", "current_noise_A", "deployer.current_noise_A", 1e-3),
        ("rolling_radius_tolerance_percent", "rolling_radius_tolerance", "deployer.rolling_radius_tolerance", 0.01),
    ],
)
def test_a_deployer_range_is_the_core_s_and_refused_naming_the_field_and_its_bound(field, core_field, key, to_si):
    """One range (limits.rs): just above its top the scenario refuses the field, and the core's deployer
    refuses the same value in SI naming its own field with the limit as data."""
    from deorbit.errors import LimitError
    from deorbit.scenario import read_toml
    from deorbit.schema import limits

    _lo, hi, _lo_open, _hi_open, _unit = limits()[key]
    data = read_toml(DEPLOYER)
    data.setdefault("deployer", {})[field] = hi * 1.01 / to_si
    with pytest.raises(ScenarioError, match=rf"deployer\.{field}: must be <= {hi / to_si:.6g}\b"):
        scenario_from_dict(data)
    cfg = _native.deployer_defaults()
    cfg[core_field] = hi * 1.01
    with pytest.raises(LimitError) as info:
        _native.Deployer(cfg)
    e = info.value
    assert (e.field, e.limit, e.hi) == (f"deployer.{core_field}", key, hi), vars(e)
