"""predict_decay (deorbit.lifetime.propagators): the averaged against the numerical propagator on a short
lifetime (days, so the numerical reference is cheap; tolerance 2 % of the lifetime, the 1 % goal is checked
over 300-800 km by scripts/lifetime_methods_table.py), the result's shape, and errors naming the argument."""

from __future__ import annotations

from datetime import UTC, timedelta

import numpy as np
import pytest
from deorbit import _native
from deorbit.errors import InputError
from deorbit.lifetime.propagators import DecayResult, predict_decay

EPOCH = "2019-03-01T00:00:00Z"
R_EQ_KM = 6378.137


def _state(alt_km: float, e: float = 0.0) -> tuple[list[float], list[float]]:
    r, v = _native.elements_to_state((R_EQ_KM + alt_km) * 1e3, e, np.radians(51.6), 0.4, 1.0, 0.2)
    return list(r), list(v)


@pytest.fixture(scope="module")
def short_case() -> dict[str, DecayResult]:
    r, v = _state(280.0)
    return {
        m: predict_decay(EPOCH, r, v, ballistic_coefficient_m2_kg=0.05, method=m, max_years=1.0)
        for m in ("averaged", "numerical", "auto")
    }


def test_averaged_agrees_with_numerical_on_a_short_lifetime(short_case: dict[str, DecayResult]) -> None:
    avg, num = short_case["averaged"], short_case["numerical"]
    assert avg.method == "averaged" and num.method == "numerical"
    assert avg.reentered and num.reentered
    assert avg.lifetime_days is not None and num.lifetime_days is not None
    assert 2.0 < num.lifetime_days < 60.0
    assert abs(avg.lifetime_days / num.lifetime_days - 1.0) < 0.02
    # the rule of method="auto": a lifetime under 30 days goes to the numerical propagator
    assert short_case["auto"].method == "numerical"
    assert short_case["auto"].lifetime_days == pytest.approx(num.lifetime_days, rel=1e-12)


def test_result_series_are_consistent(short_case: dict[str, DecayResult]) -> None:
    for res in short_case.values():
        n = len(res.t_days)
        assert n >= 3 and all(len(x) == n for x in (res.mean_altitude_km, res.perigee_km, res.apogee_km))
        assert np.all(np.diff(res.t_days) > 0) and 0.0 <= res.t_days[0] < 0.07  # within the first revolution
        assert res.t_days[-1] == pytest.approx(res.lifetime_days, abs=1e-9)
        assert np.all(res.perigee_km <= res.mean_altitude_km + 1e-9)
        assert np.all(res.apogee_km >= res.mean_altitude_km - 1e-9)
        # energy (mean semi-major axis) never rises under drag
        assert np.all(np.diff(res.mean_altitude_km) <= 1e-6)
        assert res.reentry_utc is not None and res.reentry_utc.tzinfo == UTC
        start = res.reentry_utc - timedelta(days=res.lifetime_days)
        assert start.isoformat().startswith("2019-03-01T00:00:00")
        assert res.compute_s > 0.0


def test_a_lifetime_past_max_years_is_not_an_error() -> None:
    r, v = _state(650.0)
    res = predict_decay(EPOCH, r, v, ballistic_coefficient_m2_kg=0.01, max_years=0.1, record_step_days=5.0)
    assert not res.reentered and res.reentry_utc is None and res.lifetime_days is None
    assert res.method == "averaged"
    assert np.allclose(np.diff(res.t_days)[:-1], 5.0)
    assert res.t_days[-1] == pytest.approx(0.1 * 365.25, abs=1e-6)
    assert np.all(np.isfinite(res.mean_altitude_km))


def test_the_moon_and_the_sun_are_included_beyond_leo_and_only_there() -> None:
    # an eccentric LEO orbit (about 600 x 1500 km), under the 2000 km apogee of the rule, and a transfer orbit
    leo_r, leo_v = _native.elements_to_state((R_EQ_KM + 1050.0) * 1e3, 0.0597, np.radians(51.6), 0.4, 1.0, 0.0)
    gto_r, gto_v = _native.elements_to_state(24_396.1e3, 0.72828, np.radians(28.5), 0.4, 1.0, 0.0)
    leo = predict_decay(EPOCH, list(leo_r), list(leo_v), ballistic_coefficient_m2_kg=0.01, max_years=0.02)
    gto = predict_decay(EPOCH, list(gto_r), list(gto_v), ballistic_coefficient_m2_kg=0.01, max_years=0.02)
    assert leo.apogee_km[0] < 2000.0 < gto.apogee_km[0]
    assert not leo.third_bodies and gto.third_bodies
    # the fit's numerical model takes the same rule, through the one-shot propagation's option (off by default)
    assert not _native.third_bodies_by_default(list(leo_r), list(leo_v))
    assert _native.third_bodies_by_default(list(gto_r), list(gto_v))
    from deorbit.orbit import propagate

    off = propagate(EPOCH, list(gto_r), list(gto_v), 86_400.0, gravity="j4")
    on = propagate(EPOCH, list(gto_r), list(gto_v), 86_400.0, gravity="j4", third_bodies=True)
    same = propagate(EPOCH, list(gto_r), list(gto_v), 86_400.0, gravity="j4", third_bodies=False)
    moved = np.linalg.norm(np.asarray(on["r_gcrf_m"])[-1] - np.asarray(off["r_gcrf_m"])[-1])
    assert moved > 100.0  # the Moon and the Sun move a GTO by kilometres in a day
    assert np.array_equal(np.asarray(same["r_gcrf_m"]), np.asarray(off["r_gcrf_m"]))


def test_auto_predicts_a_short_eccentric_decay_numerically() -> None:
    # a 180 x 35 786 km transfer orbit that the Moon and the Sun bring down in about 390 days (900 revolutions):
    # beyond e = 0.05 and under 1500 revolutions, auto runs the numerical propagator
    r, v = _native.elements_to_state(24_361.137e3, 0.73080, np.radians(28.5), np.radians(57.3), np.radians(143.2), 0.0)
    kw = {"ballistic_coefficient_m2_kg": 0.011, "max_years": 3.0}
    auto = predict_decay("2021-06-01T00:00:00Z", list(r), list(v), method="auto", **kw)
    avg = predict_decay("2021-06-01T00:00:00Z", list(r), list(v), method="averaged", **kw)
    assert auto.method == "numerical" and avg.method == "averaged" and auto.third_bodies
    assert auto.reentered and avg.reentered
    assert 300.0 < auto.lifetime_days < 500.0
    assert auto.lifetime_days != avg.lifetime_days


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"ballistic_coefficient_m2_kg": 0.0}, "ballistic_coefficient_m2_kg"),
        ({"ballistic_coefficient_m2_kg": float("nan")}, "ballistic_coefficient_m2_kg"),
        ({"density_scale": -1.0}, "density_scale"),
        ({"method": "fast"}, "method"),
        ({"reentry_altitude_km": 20.0}, "reentry_altitude_km"),
        ({"max_years": 0.0}, "max_years"),
        ({"record_step_days": 0.0}, "record_step_days"),
        ({"space_weather_file": "/nonexistent/sw.txt"}, "space_weather_file"),
    ],
)
def test_bad_inputs_name_the_argument(kwargs: dict, name: str) -> None:
    r, v = _state(500.0)
    args = {"ballistic_coefficient_m2_kg": 0.02, **kwargs}
    with pytest.raises(InputError, match=name):
        predict_decay(EPOCH, r, v, **args)


def test_bad_states_and_epochs_are_refused() -> None:
    r, v = _state(500.0)
    with pytest.raises(InputError, match="r_gcrf_m"):
        predict_decay(EPOCH, r[:2], v, ballistic_coefficient_m2_kg=0.02)
    with pytest.raises(InputError, match="v_gcrf_m_s"):
        predict_decay(EPOCH, r, [2 * x for x in v], ballistic_coefficient_m2_kg=0.02)
    with pytest.raises(InputError, match="epoch"):
        predict_decay("1940-01-01T00:00:00Z", r, v, ballistic_coefficient_m2_kg=0.02)


def test_a_start_below_the_ground_is_refused_naming_the_position():
    """(found by the API harness: the core's message named its own "orbit", not the argument)"""
    from deorbit.errors import InputError

    with pytest.raises(InputError, match=r"invalid r_gcrf_m: .*below the Earth's surface"):
        predict_decay("2024-01-01T00:00:00Z", [6.0e6, 0.0, 0.0], [0.0, 7600.0, 0.0], ballistic_coefficient_m2_kg=0.01)


@pytest.mark.parametrize("radius_m", [6378137.0, 6378137.0 + 100e3])
def test_a_start_at_or_under_the_reentry_altitude_is_refused_naming_the_position(radius_m):
    """(found by the API harness: a start on the ground, or above it but under the re-entry altitude, was
    refused in the core's own words, `simulation.stop_altitude_m`)"""
    from deorbit.errors import InputError

    with pytest.raises(InputError, match=r"invalid r_gcrf_m: the start must lie above the re-entry altitude"):
        predict_decay("2024-01-01T00:00:00Z", [radius_m, 0.0, 0.0], [0.0, 7800.0, 0.0],
                      ballistic_coefficient_m2_kg=0.01)
