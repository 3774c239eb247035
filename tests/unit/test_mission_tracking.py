"""The mission's largest tracking error and its score are the core's (sim::mission): the truth orbit keeps the
largest distance from the guidance over the samples the mission takes while TRACKING, and the score's numbers
come from the core's MissionOutcome scoring; the Python layer only formats."""

from __future__ import annotations

import math

import pytest

pytest.importorskip("deorbit._native")

from deorbit import _native
from deorbit.analysis import score as sc
from deorbit.sims.mission.scenario import MissionScenario
from deorbit.sims.p2.config import core_config


def test_the_truth_orbit_keeps_the_largest_distance_from_the_guidance():
    cfg = core_config(MissionScenario().p2())
    orbit = _native.MissionOrbit(cfg, 300e3, 30 * 86_400.0)
    s = orbit.sample()
    guidance = _native.MissionGuidance(cfg, 0.0, s["r_gcrf_m"], s["v_gcrf_m_s"], 30.0, 45.0)
    assert orbit.max_tracking_error_m == 0.0  # no sample yet
    distances = []
    for _ in range(6):
        s = orbit.advance(1800.0, 2.0 * guidance.cb_at(s["t_s"]))  # off the plan: the distance grows
        pos = guidance.position_at(s["t_s"])
        assert pos is not None
        d = orbit.track_sample(guidance)
        assert d == pytest.approx(math.dist(s["r_gcrf_m"], pos), rel=1e-12, abs=1e-9)
        distances.append(d)
    assert distances[-1] > distances[0] > 0.0
    assert orbit.max_tracking_error_m == max(distances)


def test_the_score_s_numbers_are_the_core_s():
    o = sc.MissionOutcome(cb_max_m2_kg=0.1, cb_expected_m2_kg=0.1, deorbited_in_interval=True,
                          detumbled_below_1rpm=True, tracking_error_km=35.0, target_error_km_at_90km=500.0,
                          tracking_held_to_120km=True, tracking_held_to_90km=False)
    fields = {k: v for k, v in vars(o).items() if k != "notes"}
    core = _native.mission_score(fields)
    res = sc.score(o)
    assert res["total_pct"] == core["total_pct"] == 25 + 5 + 5 + 17 + 25
    items = {i["item"]: i["score_pct"] for ob in res["objectives"] for i in ob["items"]}
    assert items["tracking error below 210 km"] == core["rendezvous_pct"] == 17.0
    assert items["target error at 90 km"] == core["target_pct"] == 25.0  # 30 % less 5 % (no tracking to 90 km)
    assert sc.RDV_START_KM == _native.mission_score_constants()["RDV_START_KM"]
    # the core refuses a number naming its field (the Python layer checks only the flags' types)
    with pytest.raises(_native.InputError, match="target_error_km_at_90km"):
        sc.score(sc.MissionOutcome(target_error_km_at_90km=-5.0))
