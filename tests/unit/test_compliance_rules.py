"""The disposal rules' verdicts, probabilities and margins (synthetic re-entry times), the inverse sizing's
bisection, and the thrust disposal's pieces (Gauss's closed form, the P1-measured deceleration)."""

from __future__ import annotations

import math
from datetime import UTC, datetime, timedelta

import numpy as np
import pytest
from deorbit.compliance import job as cjob
from deorbit.compliance.disposal import lowered_sma_m, measure_p1_deceleration, p2_device_cb_m2_kg
from deorbit.compliance.rules import RULES, YEAR_DAYS, evaluate
from deorbit.scenario.base import MU_EARTH_M3_S2
from hypothesis import given, settings
from hypothesis import strategies as st

AT = datetime(2024, 1, 1, tzinfo=UTC)


def test_rules_table():
    names = [r.name for r in RULES]
    assert names == ["FCC 47 CFR 25.283(e)", "ESA ESSB-ST-U-007", "IADC / ISO 24113"]
    assert [(r.limit_years, r.required_probability) for r in RULES] == [(5.0, 0.5), (5.0, 0.9), (25.0, 0.9)]


def test_probability_is_the_share_of_runs_and_the_margin_the_required_quantile():
    # 100 runs re-entering at 1..100 % of 10 years
    days = np.linspace(0.1, 10.0, 100) * YEAR_DAYS
    fcc, esa, iadc = evaluate(AT, AT, days)
    assert fcc["probability"] == pytest.approx(0.5) and fcc["compliant"]
    assert esa["probability"] == pytest.approx(0.5) and not esa["compliant"]
    assert esa["margin_days"] == pytest.approx(5 * YEAR_DAYS - days[89])  # the 90th run of 100
    assert iadc["probability"] == 1.0 and iadc["margin_days"] == pytest.approx(25 * YEAR_DAYS - days[89])
    # the end of the mission moves every deadline
    later = evaluate(AT, AT + timedelta(days=2 * YEAR_DAYS), days)
    assert later[1]["probability"] == pytest.approx(0.7)
    # the deadline spelled as the summary's other epochs (UTC, 'Z'), the end of the mission plus the limit
    from deorbit.lifetime.tle import utc

    assert fcc["deadline_utc"].endswith("Z") and utc(fcc["deadline_utc"]) == AT + timedelta(days=5 * YEAR_DAYS)


def test_runs_that_do_not_reenter_miss_every_deadline():
    days = np.array([100.0] * 8 + [np.inf] * 2)
    fcc, esa, _ = evaluate(AT, AT, days)
    assert fcc["compliant"] and fcc["probability"] == 0.8
    assert not esa["compliant"] and esa["margin_days"] is None  # the 90 % quantile is beyond the horizon


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(1.0, 40 * YEAR_DAYS), min_size=1, max_size=50), st.floats(-1000.0, 3000.0))
def test_compliant_exactly_when_the_margin_is_not_negative(values, eom_days):
    out = evaluate(AT, AT + timedelta(days=eom_days), np.array(values))
    for rule in out:
        assert rule["compliant"] == (rule["margin_days"] >= 0.0)
        assert 0.0 <= rule["probability"] <= 1.0


class _FakeCase:
    """A disposal whose re-entry times fall as 1/size (the runs spread by a fixed factor): the bisection's
    answers are known in closed form."""

    def __init__(self, solve_for: str):
        self.at = self.eom = AT
        self.spread = np.linspace(0.8, 1.2, 11)
        self.calls = 0

        class S:
            pass

        self.scn = S()
        self.scn.solve_for = solve_for

    def area_max_m2(self):
        return 50.0

    def evaluate(self, size, trial=False):
        self.calls += 1
        return None, 10.0 * YEAR_DAYS / size * self.spread, {}


def test_solve_finds_the_smallest_size_per_rule():
    case = _FakeCase("area")
    size, sol = cjob._solve(case)
    # FCC: median 10/size years <= 5 -> size 2; ESA: the 90 % run (spread 1.16 at index 9 of 11, inverted
    # cdf: ceil(0.9*11) = 10th) 10*1.16/size <= 5 -> 2.32; IADC 25 y: 0.464
    q90 = case.spread[9]
    expect = [2.0, 2.0 * q90, 0.4 * q90]
    for s, e in zip(sol, expect, strict=True):
        assert s["reachable"] and s["area_m2"] == pytest.approx(e, rel=0.005)
    assert size == pytest.approx(max(expect), rel=0.005)


def test_lowered_sma_closed_form_matches_gauss_integrated():
    a0, at_ms2, t = 7.078e6, 1e-4, 30 * 86400.0
    a, dt = a0, 10.0
    for _ in range(int(t / dt)):  # da/dt = -2 a_t sqrt(a^3/mu), Euler at 10 s
        a -= 2.0 * at_ms2 * math.sqrt(a**3 / MU_EARTH_M3_S2) * dt
    assert lowered_sma_m(a0, at_ms2, t) == pytest.approx(a, abs=50.0)


def test_p1_measured_deceleration_scales_with_mass():
    light, info = measure_p1_deceleration("electrospray", 700.0, 97.5, 3.5)
    heavy, _ = measure_p1_deceleration("electrospray", 700.0, 97.5, 7.0)
    assert info["engine"] == "electrospray" and 0.2 < info["duty_fraction"] < 0.8
    assert light / heavy == pytest.approx(2.0, rel=0.1)
    assert 1e-5 < light < 1.8e-3 / 3.5  # below full thrust all the time (1.8 mN on 3.5 kg)


def test_p2_device_full_deployment_cb():
    """The full-deployment C_b is the map's largest value (the booms at their full length), the value the
    mission simulation expects at full deployment."""
    from deorbit import _native
    from deorbit.sims.mission.services import BoomMap
    from deorbit.sims.p2.scenario import P2Device

    device = P2Device().model_dump()
    cb = p2_device_cb_m2_kg()
    lengths = np.linspace(0.0, device["boom_length_max_m"], 9)
    values = [_native.cb_from_boom_lengths_m2_kg([x] * 4, device) for x in lengths]
    assert cb == max(values) == values[-1] and cb > 10 * values[0]
    m = BoomMap.of(device)
    assert cb == pytest.approx(m.c0 + m.c1 * m.length_max_m, rel=1e-12)


def test_longest_thrust_arc_leaves_the_perigee_above_the_reentry_altitude():
    """The thrust-time solve tries arcs up to 99 % of the one that reaches the floor: that orbit's perigee
    (eccentricity kept) must stay THRUST_FLOOR_KM above the re-entry altitude (it used to aim the semi-major
    axis at the re-entry altitude, so that the perigee of an eccentric orbit started below it and the
    propagator refused the run)."""
    from deorbit import _native
    from deorbit.compliance.scenario import ComplianceScenario
    from deorbit.orbit import R_EARTH_EQ_M

    scn = ComplianceScenario.model_validate({
        "kind": "compliance", "name": "t", "epoch": "2023-06-01T00:00:00Z", "mass_kg": 4.0, "area_m2": 0.03,
        "cd": 2.2, "space_weather": "constant", "f107": 150.0, "f107a": 150.0, "ap": 15.0, "runs": 1,
        "max_years": 5.0, "disposal": "thrust", "thrust_time_days": 1.0,
        "orbit": {"altitude_km": 400.0, "eccentricity": 0.01, "inclination_deg": 97.5, "raan_deg": 0.0,
                  "argp_deg": 0.0, "true_anomaly_deg": 0.0},
    })
    case = cjob._Case(scn, None, {"progress": False})
    t_max = case.thrust_to_reentry_days()
    a0, e = _native.state_to_elements(case.r_d, case.v_d)[:2]
    a1 = lowered_sma_m(a0, case.decel, t_max * 86_400.0)
    assert (a1 * (1 - e) - R_EARTH_EQ_M) / 1000.0 == pytest.approx(scn.reentry_altitude_km + cjob.THRUST_FLOOR_KM,
                                                                   abs=1e-3)
    life, _start, _info = case.scenario(cjob.THRUST_TO_REENTRY_SHARE * t_max)
    r, v = life.orbit.state()
    a, e1 = _native.state_to_elements(list(r), list(v))[:2]
    assert a * (1 - e1) - R_EARTH_EQ_M > 1000.0 * scn.reentry_altitude_km
