"""The simulation-kind registry: built-in kinds, plug-in kinds, and the dispatch that goes through it."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest
from deorbit.campaign import CampaignError, register_runner
from deorbit.campaign.runners import runner_path
from deorbit.errors import InputError, ScenarioError
from deorbit.runner import run_scenario_file
from deorbit.scenario import load_scenario, scenario_from_dict
from deorbit.sims import SimKind, find_kind, get_kind, kind_names, register_kind, unregister_kind
from deorbit.sims.orbit.scenario import OrbitScenario
from deorbit.sims.p1.scenario import P1Scenario

ROOT = Path(__file__).resolve().parents[2]


def test_builtin_kinds_are_found():
    assert {"orbit", "p1"} <= set(kind_names())
    assert get_kind("p1").scenario_model is P1Scenario and get_kind("orbit").scenario_model is OrbitScenario
    assert runner_path("p1") == "deorbit.sims.p1.campaign:run"
    assert runner_path("orbit") == "deorbit.sims.orbit.campaign:run"
    with pytest.raises(InputError, match="invalid kind: 'p7'; allowed: .*orbit, p1"):
        get_kind("p7")


def test_a_kind_is_registered_once(dummy_kind):
    with pytest.raises(InputError, match="already registered"):
        register_kind(dummy_kind)
    with pytest.raises(InputError, match="takes a SimKind"):
        register_kind("p1")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="pydantic model"):
        SimKind(name="x", scenario_model=dict, job="x:y")  # type: ignore[arg-type]


def test_plugin_kind_dispatch(dummy_kind, tmp_path):
    scn = scenario_from_dict({"kind": "test_dummy", "spacecraft": {"mass_kg": 3.5}})
    assert isinstance(scn, dummy_kind.scenario_model)
    f = tmp_path / "dummy.toml"
    f.write_text('kind = "test_dummy"\n[dummy]\ndeorbit_days = 10.0\n', encoding="utf-8")
    summary = run_scenario_file(f, tmp_path / "out", progress=False)
    assert summary["kind"] == "test_dummy" and summary["deorbited"] is True
    assert json.loads((tmp_path / "out" / "summary.json").read_text()) == summary
    with pytest.raises(ScenarioError, match="floquet needs a p1 scenario, got 'test_dummy'"):
        load_scenario(f, kinds=("p1",), purpose="floquet")


def test_kind_without_campaigns_and_unregistered_kinds(dummy_kind):
    quiet = dataclasses.replace(dummy_kind, name="test_no_campaign", campaign_runner=None)
    register_kind(quiet)
    try:
        with pytest.raises(CampaignError, match="no runner registered for scenario kind 'test_no_campaign'"):
            runner_path("test_no_campaign")
    finally:
        assert unregister_kind("test_no_campaign") is quiet
    assert find_kind("test_no_campaign") is None
    with pytest.raises(ScenarioError, match="invalid kind: 'test_no_campaign'"):
        scenario_from_dict({"kind": "test_no_campaign"})
    with pytest.raises(CampaignError, match="is not registered"):
        register_runner("test_no_campaign", "support.dummy_kind:run")


def test_compatibility_names():
    import deorbit.orbit
    import deorbit.p1
    import deorbit.plots
    import deorbit.scenario
    from deorbit.sims.orbit import job as orbit_job
    from deorbit.sims.orbit.plots import orbit_plots
    from deorbit.sims.p1 import campaign, job

    assert deorbit.p1.simulate is job.simulate and deorbit.p1.run_for_campaign is campaign.run
    assert deorbit.orbit.run_orbit_scenario is orbit_job.run and deorbit.plots.orbit_plots is orbit_plots
    assert deorbit.scenario.P1Scenario is P1Scenario and deorbit.scenario.OrbitScenario is OrbitScenario
    assert (
        scenario_from_dict(
            {
                "orbit": {"altitude_km": 400},
                "spacecraft": {"mass_kg": 1, "area_m2": 0.01},
                "propagation": {"duration_days": 1},
            }
        ).kind
        == "orbit"
    )  # the default kind


def _field(model, path: str):
    """The pydantic field at the dotted ``path`` of ``model`` (a section's model followed through its
    annotation), or None."""
    import typing

    info = None
    for part in path.split("."):
        if model is None or part not in getattr(model, "model_fields", {}):
            return None
        info = model.model_fields[part]
        candidates = [info.annotation, *typing.get_args(info.annotation)]
        model = next((c for c in candidates if isinstance(c, type) and hasattr(c, "model_fields")), None)
    return info


def test_every_builtin_kind_declares_real_override_fields_and_hooks():
    """Each built-in kind says where --duration-days goes (a numeric field of its scenario, in a known
    unit), its other overrides name real fields, and its hooks import."""
    from deorbit.sims import kinds
    from deorbit.sims.overrides import OVERRIDE_FLAGS
    from deorbit.sims.registry import DURATION_UNITS, load_hook

    builtin = [k for k in kinds() if not k.name.startswith("test_")]
    assert {k.name for k in builtin} >= {"orbit", "p1", "p2", "d3_attitude", "d3_faults", "mission", "lifetime"}
    for kind in builtin:
        assert kind.duration is not None, kind.name
        assert kind.duration.unit in DURATION_UNITS
        for path in (kind.duration.path, *kind.duration.clears, *kind.overrides.values()):
            assert _field(kind.scenario_model, path) is not None, (kind.name, path)
        assert set(kind.overrides) <= set(OVERRIDE_FLAGS) - {"duration_days"}, kind.name
        for hook in (kind.job, kind.campaign_summary, kind.campaign_figures):
            if hook is not None:
                assert callable(load_hook(hook)), (kind.name, hook)
    assert callable(load_hook(get_kind("p2").campaign_figures))


def test_a_duration_override_goes_to_the_declared_field_in_its_unit():
    from deorbit.sims.overrides import with_duration

    d3 = load_scenario(Path(__file__).resolve().parents[2] / "scenarios" / "d3" / "detumble.toml")
    assert with_duration(d3, 0.5).simulation.duration_s == 0.5 * 86_400.0
    with pytest.raises(InputError, match=r"^--duration-days must be <= 10 days, got 20$"):
        with_duration(d3, 20.0)
    unknown = SimKind(name="test_no_duration", scenario_model=P1Scenario, job="x:y")
    register_kind(unknown, replace=True)
    try:
        p1 = load_scenario(Path(__file__).resolve().parents[2] / "scenarios" / "p1" / "electrospray.toml")
        no_duration = p1.model_copy(update={"kind": "test_no_duration"})
        with pytest.raises(InputError, match=r"^invalid --duration-days: a test_no_duration scenario has no duration"):
            with_duration(no_duration, 1.0)
    finally:
        unregister_kind("test_no_duration")
