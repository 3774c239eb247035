"""D3 mission success score: the paper's three worked examples, the formulas' clamps and floors, inputs."""

from __future__ import annotations

import json

import pytest
from deorbit.analysis import score as sc
from deorbit.errors import InputError

CB_FULL = 0.215
DEPLOYED = {"cb_max_m2_kg": CB_FULL, "cb_expected_m2_kg": CB_FULL, "deorbited_in_interval": True}
STABLE = {"detumbled_below_1rpm": True, "velocity_alignment_error_deg": 8.0, "nadir_error_deg": 12.0}


def _total(**kw) -> float:
    return sc.score(sc.MissionOutcome(**kw))["total_pct"]


def test_paper_example_deployment_only_is_30():
    assert _total(**DEPLOYED) == 30.0


def test_paper_example_stabilised_tracking_110_km_wrong_reentry_is_60():
    kw = {**DEPLOYED, **STABLE, "tracking_error_km": 110.0, "target_error_km_at_90km": 4000.0}
    assert _total(**kw, tracking_held_to_120km=True, tracking_held_to_90km=True) == 60.0
    # the target item never goes below zero, whatever the tracking penalties
    assert _total(**kw, tracking_held_to_120km=False, tracking_held_to_90km=False) == 60.0


def test_paper_example_everything_but_tracking_lost_at_110_km_is_95():
    kw = {**DEPLOYED, **STABLE, "tracking_error_km": 4.0, "target_error_km_at_90km": 900.0}
    result = sc.score(sc.MissionOutcome(**kw, tracking_held_to_120km=True, tracking_held_to_90km=False))
    assert result["total_pct"] == 95.0
    assert result["objectives"][3]["score_pct"] == 25.0
    assert _total(**kw, tracking_held_to_120km=True, tracking_held_to_90km=True) == 100.0


def test_weights_sum_to_100_and_the_printed_attitude_weights_to_98():
    full = {**DEPLOYED, **STABLE, "tracking_error_km": 0.0, "target_error_km_at_90km": 0.0}
    held = {"tracking_held_to_120km": True, "tracking_held_to_90km": True}
    result = sc.score(sc.MissionOutcome(**full, **held))
    assert [o["weight_pct"] for o in result["objectives"]] == [30.0, 20.0, 20.0, 30.0]
    printed = sc.score(sc.MissionOutcome(**full, **held), rpm_weight_pct=sc.RPM_WEIGHT_AS_PRINTED_PCT)
    assert printed["objectives"][1]["weight_pct"] == 18.0 and printed["total_pct"] == 98.0


@pytest.mark.parametrize(
    ("error_km", "pct"),
    [
        (0.0, 20),
        (10.0, 20),
        (19.9, 19),
        (20.0, 19),
        (110.0, 10),
        (115.0, 9),
        (200.0, 1),
        (200.1, 0),
        (210.0, 0),
    ]
    + [(500.0, 0)],
)
def test_rendezvous_steps_and_clamps(error_km, pct):
    assert sc.rendezvous_pct(error_km) == pct


@pytest.mark.parametrize(
    ("error_km", "held120", "held90", "pct"),
    [
        (0.0, True, True, 30),
        (1300.0, True, True, 30),
        (1320.0, True, True, 29),
        (1319.9, True, True, 29),
        (1880.0, True, True, 1),
        (1881.0, True, True, 0),
        (5000.0, True, True, 0),
        (0.0, True, False, 25),
        (0.0, False, False, 20),
        (1800.0, False, False, 0),  # 5 - 10 floored at 0
        (1780.0, True, False, 1),
    ],
)
def test_target_steps_penalties_and_floor(error_km, held120, held90, pct):
    assert sc.target_pct(error_km, held120, held90) == pct


def test_alignment_limits_and_cb_tolerance():
    base = {**DEPLOYED, "detumbled_below_1rpm": True, "nadir_error_deg": 15.0}
    assert (
        sc.score(sc.MissionOutcome(**base, velocity_alignment_error_deg=15.0))["objectives"][1]["score_pct"]
        == 20
    )
    assert (
        sc.score(sc.MissionOutcome(**base, velocity_alignment_error_deg=15.1))["objectives"][1]["score_pct"]
        == 7
    )
    short = {**DEPLOYED, "cb_max_m2_kg": CB_FULL * 0.9}
    assert sc.score(sc.MissionOutcome(**short))["objectives"][0]["score_pct"] == 5.0
    assert (
        sc.score(sc.MissionOutcome(**short), cb_tolerance_fraction=0.11)["objectives"][0]["score_pct"] == 30.0
    )


def test_missing_items_score_zero_with_a_note():
    result = sc.score(sc.MissionOutcome())
    assert result["total_pct"] == 0.0
    notes = [i["note"] for o in result["objectives"] for i in o["items"]]
    assert all("not reported" in n for n in notes)


def test_bad_outcomes_are_refused():
    with pytest.raises(InputError, match="tracking_error_km"):
        sc.score(sc.MissionOutcome(tracking_error_km=-1.0))
    with pytest.raises(InputError, match="nadir_error_deg"):
        sc.score(sc.MissionOutcome(nadir_error_deg=float("nan")))
    with pytest.raises(InputError, match="tracking_held_to_90km"):
        sc.score(sc.MissionOutcome(tracking_held_to_120km=False, tracking_held_to_90km=True))


P2 = {
    "kind": "p2",
    "deorbited": True,
    "reentry_days": 14.2,
    "max_position_error_km": 3.0,
    "tracking_error_km_at_120km": 0.1,
    "tracking_error_km_at_90km": 8.0,
    "miss_target_km_at_90km": 12.0,
    "cb_max_m2_kg": CB_FULL,
}
D3 = {
    "cb_max_achieved_m2_kg": CB_FULL * 0.99,
    "final_rate_rpm": 0.4,
    "velocity_alignment_error_deg": 9.0,
    "nadir_error_deg": 11.0,
}


def test_outcome_from_results():
    full = sc.outcome_from_results(P2, D3)
    assert full.detumbled_below_1rpm is True and full.tracking_held_to_90km is True
    assert sc.score(full)["total_pct"] == 100.0
    only_p2 = sc.score(sc.outcome_from_results(P2, None))
    assert only_p2["total_pct"] == 5.0 + 20.0 + 30.0  # no measured C_b, no attitude
    assert any("d3_results.json" in n for n in only_p2["notes"])
    lost = sc.outcome_from_results(P2, {**D3, "tracking_lost_altitude_km": 110.0})
    assert (lost.tracking_held_to_120km, lost.tracking_held_to_90km) == (True, False)
    assert sc.score(lost)["total_pct"] == 95.0
    late = sc.outcome_from_results(P2, {**D3, "deorbit_interval_days": [1.0, 10.0]})
    assert late.deorbited_in_interval is False
    assert sc.outcome_from_results(P2, {**D3, "final_rate_rpm": 1.5}).detumbled_below_1rpm is False
    no90 = sc.outcome_from_results({**P2, "tracking_error_km_at_90km": None}, D3)
    assert no90.tracking_held_to_90km is False
    with pytest.raises(InputError, match="unknown key"):
        sc.outcome_from_results(P2, {**D3, "detumbeld": True})
    with pytest.raises(InputError, match="final_rate_rpm"):
        sc.outcome_from_results(P2, {**D3, "final_rate_rpm": "slow"})


def test_outcome_from_dirs(tmp_path):
    run, att = tmp_path / "run", tmp_path / "att"
    run.mkdir()
    att.mkdir()
    (run / "summary.json").write_text(json.dumps(P2))
    (att / "d3_results.json").write_text(json.dumps(D3))
    assert sc.score(sc.outcome_from_dirs([run, att]))["total_pct"] == 100.0
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(InputError, match="neither summary.json nor d3_results.json"):
        sc.outcome_from_dirs([empty])
    with pytest.raises(InputError, match="not a directory"):
        sc.outcome_from_dirs([tmp_path / "missing"])
    with pytest.raises(InputError, match="score one mission at a time"):
        sc.outcome_from_dirs([run, run])
    (empty / "summary.json").write_text(json.dumps({"kind": "orbit"}))
    with pytest.raises(InputError, match="not a p2, mission or d3_attitude run summary"):
        sc.outcome_from_dirs([empty])


def _attitude_run(folder, **values):
    folder.mkdir()
    summary = {"kind": "d3_attitude", "velocity_alignment_error_deg": None, "nadir_error_deg": None, **values}
    (folder / "summary.json").write_text(json.dumps(summary))
    return folder


def test_d3_attitude_runs_give_the_attitude_items(tmp_path):
    """A detumble run (started tumbling) gives the rate items; a passive run (started slow) only its
    alignment errors, not a detumble it never did."""
    detumble = _attitude_run(tmp_path / "detumble", initial_rate_rpm=2.9, detumbled=True, final_rate_rpm=0.05)
    passive = _attitude_run(
        tmp_path / "passive",
        initial_rate_rpm=0.03,
        detumbled=True,
        final_rate_rpm=0.01,
        velocity_alignment_error_deg=5.4,
        nadir_error_deg=16.0,
    )
    o = sc.outcome_from_dirs([detumble, passive])
    assert o.detumbled_below_1rpm is True
    assert (o.velocity_alignment_error_deg, o.nadir_error_deg) == (5.4, 16.0)
    attitude = next(obj for obj in sc.score(o)["objectives"] if "attitude" in obj["objective"])
    assert attitude["score_pct"] == 18.0  # 5 (rate) + 13 (velocity); nadir 16 deg misses its 15 deg
    alone = sc.outcome_from_dirs([passive])
    assert alone.detumbled_below_1rpm is None and alone.velocity_alignment_error_deg == 5.4
    twice = _attitude_run(tmp_path / "again", initial_rate_rpm=3.0, detumbled=False, final_rate_rpm=1.2)
    with pytest.raises(InputError, match="given twice"):
        sc.outcome_from_dirs([detumble, twice])


def _dir_with(tmp_path, name, text, file="summary.json"):
    folder = tmp_path / name
    folder.mkdir()
    (folder / file).write_text(text)
    return folder


@pytest.mark.parametrize(
    ("p2_change", "field"),
    [
        ({"reentry_days": "5"}, "reentry_days"),
        ({"reentry_days": -1.0}, "reentry_days"),
        ({"deorbited": "no"}, "deorbited"),
        ({"deorbited": 0.5}, "deorbited"),
        ({"deorbited": 1}, "deorbited"),
        ({"miss_target_km_at_90km": float("nan")}, "miss_target_km_at_90km"),
        ({"max_position_error_km": float("inf")}, "max_position_error_km"),
    ],
)
def test_nonsense_in_a_p2_summary_is_refused_naming_the_field(p2_change, field):
    with pytest.raises(InputError, match=f"invalid {field}"):
        sc.outcome_from_results({**P2, **p2_change}, D3)


@pytest.mark.parametrize(
    ("d3_change", "field"),
    [
        ({"deorbit_interval_days": [10.0, 1.0]}, "deorbit_interval_days"),
        ({"deorbit_interval_days": [float("nan"), 10.0]}, "deorbit_interval_days"),
        ({"deorbit_interval_days": [1.0, True]}, "deorbit_interval_days"),
        ({"deorbit_interval_days": [-1.0, 10.0]}, "deorbit_interval_days"),
        ({"final_rate_rpm": -0.5}, "final_rate_rpm"),
        ({"final_rate_rpm": float("nan")}, "final_rate_rpm"),
        ({"detumbled": 1}, "detumbled"),
        ({"cb_max_achieved_m2_kg": -0.1}, "cb_max_achieved_m2_kg"),
    ],
)
def test_nonsense_in_d3_results_is_refused_naming_the_field(d3_change, field):
    with pytest.raises(InputError, match=f"invalid {field}"):
        sc.outcome_from_results(P2, {**D3, **d3_change})


def test_results_files_are_bounded_and_never_trusted(tmp_path):
    deep = _dir_with(tmp_path, "deep", "[" * 100_000 + "]" * 100_000, file="d3_results.json")
    with pytest.raises(InputError, match="nested deeper"):
        sc.outcome_from_dirs([deep])
    deep_obj = _dir_with(
        tmp_path, "deepobj", '{"a": ' * 100_000 + "1" + "}" * 100_000, file="d3_results.json"
    )
    with pytest.raises(InputError, match="nested deeper"):
        sc.outcome_from_dirs([deep_obj])
    nan = _dir_with(tmp_path, "nan", '{"kind": "p2", "deorbited": true, "reentry_days": NaN}')
    with pytest.raises(InputError, match="NaN"):
        sc.outcome_from_dirs([nan])
    with pytest.raises(InputError, match="must be true, false or None"):
        sc.score(sc.MissionOutcome(detumbled_below_1rpm=0.5))  # type: ignore[arg-type]


def test_a_detumble_run_that_deploys_the_booms_scores_the_cb_item(tmp_path):
    """Fully out (3.7 of 3.7 m, from stowed): 25 %; a passive run that starts deployed gives no C_b."""
    deployed = _attitude_run(
        tmp_path / "detumble",
        initial_rate_rpm=2.9,
        detumbled=True,
        final_rate_rpm=0.05,
        boom_length_max_m=3.7,
        initial_mean_boom_length_m=0.0,
        max_mean_boom_length_m=3.7,
    )
    passive = _attitude_run(
        tmp_path / "passive",
        initial_rate_rpm=0.03,
        boom_length_max_m=3.7,
        initial_mean_boom_length_m=3.7,
        max_mean_boom_length_m=3.7,
        velocity_alignment_error_deg=5.0,
    )
    o = sc.outcome_from_dirs([deployed, passive])
    assert o.cb_max_m2_kg == pytest.approx(o.cb_expected_m2_kg, rel=1e-12) and o.cb_expected_m2_kg > 0.2
    assert sc.score(o)["objectives"][0]["items"][0]["score_pct"] == sc.CB_WEIGHT_PCT
    half = _attitude_run(
        tmp_path / "half",
        initial_rate_rpm=2.9,
        boom_length_max_m=3.7,
        initial_mean_boom_length_m=0.0,
        max_mean_boom_length_m=1.85,
    )
    assert sc.score(sc.outcome_from_dirs([half]))["objectives"][0]["items"][0]["score_pct"] == 0.0
    assert sc.outcome_from_dirs([passive]).cb_max_m2_kg is None


def test_a_mission_directory_is_scored_and_completed_by_attitude_runs(tmp_path):
    outcome = {
        **DEPLOYED,
        "detumbled_below_1rpm": True,
        "velocity_alignment_error_deg": None,
        "nadir_error_deg": None,
        "tracking_error_km": 3.0,
        "target_error_km_at_90km": 12.0,
        "tracking_held_to_120km": True,
        "tracking_held_to_90km": True,
    }
    mission = _dir_with(tmp_path, "mission", json.dumps({"kind": "mission", "score_outcome": outcome}))
    alone = sc.score(sc.outcome_from_dirs([mission]))
    assert alone["total_pct"] == 30.0 + 5.0 + 20.0 + 30.0  # the alignment items are not simulated there
    passive = _attitude_run(
        tmp_path / "passive", initial_rate_rpm=0.03, velocity_alignment_error_deg=5.0, nadir_error_deg=10.0
    )
    assert sc.score(sc.outcome_from_dirs([mission, passive]))["total_pct"] == 100.0
    detumble = _attitude_run(tmp_path / "detumble", initial_rate_rpm=2.9, detumbled=True)
    with pytest.raises(InputError, match="detumbled_below_1rpm given twice"):
        sc.outcome_from_dirs([mission, detumble])
    old = _dir_with(tmp_path, "old", json.dumps({"kind": "mission"}))
    with pytest.raises(InputError, match="run the mission again"):
        sc.outcome_from_dirs([old])
    bad = _dir_with(
        tmp_path, "bad", json.dumps({"kind": "mission", "score_outcome": {**outcome, "cb_max_m2_kg": "x"}})
    )
    with pytest.raises(InputError, match="invalid cb_max_m2_kg"):
        sc.outcome_from_dirs([bad])
    p2 = _dir_with(tmp_path, "p2", json.dumps(P2))
    with pytest.raises(InputError, match="score one mission at a time"):
        sc.outcome_from_dirs([mission, p2])


def test_score_writes_its_summary_and_figure(tmp_path):
    from deorbit.cli import main

    run = _dir_with(tmp_path, "run", json.dumps(P2))
    out = tmp_path / "score"
    assert main(["score", str(run), "-o", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert (
        summary["kind"] == "score"
        and summary["total_pct"] == sc.score(sc.outcome_from_dirs([run]))["total_pct"]
    )
    assert (out / "score.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["score", str(tmp_path / "nowhere"), "-o", str(tmp_path / "never")]) == 2
    assert not (tmp_path / "never").exists()
