"""The P2 scenario model and its translation to the core's configuration (no core run)."""

from __future__ import annotations

import math
from typing import Any

import pytest
from deorbit import _native
from deorbit.errors import InputError, ScenarioError
from deorbit.scenario import scenario_from_dict
from deorbit.sims.overrides import with_overrides as apply_overrides
from deorbit.sims.p2.config import core_config
from deorbit.sims.p2.job import summary_dict
from deorbit.sims.p2.scenario import P2Scenario, utc_after


def _flat(d: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flat(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def _scn(**sections: dict[str, Any]) -> P2Scenario:
    return scenario_from_dict({"kind": "p2", **sections}, source="test")  # type: ignore[return-value]


def test_defaults_produce_every_core_key_with_the_core_defaults():
    core = _flat(_native.p2_defaults())
    ours = _flat(core_config(P2Scenario()))
    assert set(ours) == set(core)
    for key, value in core.items():
        mine = ours[key]
        if isinstance(value, float):
            assert math.isclose(mine, value, rel_tol=1e-12, abs_tol=1e-15), key
        elif isinstance(value, (list, tuple)):
            assert list(mine) == pytest.approx(list(value), rel=1e-12), key
        elif key == "orbit.epoch":
            assert mine.startswith("2018-01-01T00:00:00")
        else:
            assert mine == value, key


def test_user_units_are_converted_to_si():
    scn = _scn(
        orbit={"altitude_km": 330.0, "inclination_deg": 60.0, "raan_deg": 90.0, "arg_latitude_deg": 180.0},
        target={"lat_deg": -30.0, "lon_deg": 200.0},
        guidance={"step_hours": 12.0, "stop_error_km": 10.0, "min_lifetime_days": 1.5, "min_band_hours": 3.0},
        truth={"periods_days": [2.0, 0.5], "amplitudes": [0.1, 0.2], "phases_deg": [90.0, 180.0]},
        tracking={"recompute_minutes": 5.0},
        refresh={"threshold_km": 50.0, "check_hours": 3.0},
        simulation={"final_altitude_km": 95.0},
    )
    c = core_config(scn)
    assert c["orbit"]["altitude_m"] == 330e3
    assert c["orbit"]["inclination_rad"] == pytest.approx(math.pi / 3)
    assert c["orbit"]["raan_rad"] == pytest.approx(math.pi / 2)
    assert c["orbit"]["arg_latitude_rad"] == pytest.approx(math.pi)
    assert c["target"] == pytest.approx({"lat_rad": -math.pi / 6, "lon_rad": math.radians(200.0)})
    assert c["guidance"]["step_s"] == 43200.0
    assert c["guidance"]["stop_error_m"] == 10e3
    assert c["guidance"]["min_lifetime_s"] == 1.5 * 86400.0
    assert c["guidance"]["min_band_s"] == 3 * 3600.0
    de = c["truth"]["density_error"]
    assert de["periods_s"] == [2 * 86400.0, 43200.0]
    assert de["phases_rad"] == pytest.approx([math.pi / 2, math.pi])
    assert c["tracking"]["recompute_interval_s"] == 300.0
    assert c["refresh"]["threshold_m"] == 50e3 and c["refresh"]["check_interval_s"] == 3 * 3600.0
    assert c["simulation"]["final_altitude_m"] == 95e3


def test_absent_altitude_is_computed_by_the_core_from_the_lifetime():
    c = core_config(_scn(orbit={"lifetime_days": 15.0}))
    assert c["orbit"]["altitude_m"] is None
    assert c["orbit"]["lifetime_s"] == 15 * 86400.0


def test_infinite_lifetime_change_means_no_cap():
    assert (
        core_config(_scn(guidance={"max_lifetime_change_days": math.inf}))["guidance"][
            "max_lifetime_change_s"
        ]
        is None
    )
    assert (
        core_config(_scn(guidance={"max_lifetime_change_days": 2.0}))["guidance"]["max_lifetime_change_s"]
        == 2 * 86400.0
    )


def test_epoch_offset_moves_the_start():
    scn = _scn(orbit={"epoch": "2015-01-01T00:00:00Z", "epoch_offset_days": 31.5})
    assert core_config(scn)["orbit"]["epoch"] == "2015-02-01T12:00:00.000Z"
    assert scn.epoch == "2015-02-01T12:00:00.000Z"
    assert utc_after("2018-01-01T00:00:00Z", 90061.5) == "2018-01-02T01:01:01.500Z"
    assert utc_after("2018-01-01T00:00:00Z", None) is None


@pytest.mark.parametrize(
    ("sections", "field", "words"),
    [
        ({"orbit": {"inclination_deg": 200.0}}, "orbit.inclination_deg", "180"),
        ({"orbit": {"altitude_km": 100.0}}, "orbit.altitude_km", "130"),
        ({"orbit": {"lifetime_days": -1.0}}, "orbit.lifetime_days", "0"),
        ({"target": {"lat_deg": 60.0}}, "target.lat_deg", "51.6"),
        ({"device": {"mass_kg": 0.0}}, "device.mass_kg", "0"),
        ({"guidance": {"stop_error_km": 0.0}}, "guidance.stop_error_km", "0"),
        ({"guidance": {"deorbit_altitude_km": 400.0}}, "guidance.deorbit_altitude_km", "300"),
        ({"guidance": {"max_lifetime_change_days": -1.0}}, "guidance.max_lifetime_change_days", "inf"),
        ({"guidance": {"method": "newton"}}, "guidance.method", "paper"),
        ({"guidance": {"tracking_density_margin": 0.6}}, "guidance.tracking_density_margin", "0.45"),
        ({"guidance": {"knowledge": "oracle"}}, "guidance.knowledge", "frozen_indices"),
        (
            {"truth": {"amplitudes": [0.5, 0.6], "periods_days": [1.0, 2.0]}},
            "truth.amplitudes",
            "less than 1",
        ),
        ({"truth": {"periods_days": [1.0]}}, "truth.periods_days", "one period per amplitude"),
        ({"truth": {"phases_deg": [1.0]}}, "truth.phases_deg", "one phase per period"),
        ({"simulation": {"final_altitude_km": 130.0}}, "simulation.final_altitude_km", "deorbit_altitude_km"),
        ({"orbit": {"altitude_km": 140.0}}, "guidance.terminal_altitude_km", "orbit.altitude_km"),
        ({"tracking": {"q_diag": [0.0, 0.0, 0.0, 0.0]}}, "tracking.q_diag", "not all zero"),
        ({"guidance": {"stepp_hours": 1.0}}, "guidance.stepp_hours", ""),
    ],
)
def test_errors_name_the_field_in_user_units(sections, field, words):
    with pytest.raises(ScenarioError) as err:
        _scn(**sections)
    message = str(err.value)
    assert field in message
    assert words in message


def test_target_overrides_are_validated_like_the_file():
    scn = _scn(orbit={"altitude_km": 330.0})
    moved = with_overrides(scn, target_lat_deg=-20.0, target_lon_deg=100.0)
    assert (moved.target.lat_deg, moved.target.lon_deg) == (-20.0, 100.0)
    assert scn.target.lat_deg == 30.0  # the original is unchanged
    with pytest.raises(ScenarioError, match="--target-lat-deg"):
        with_overrides(scn, target_lat_deg=70.0)
    with pytest.raises(ScenarioError, match="--target-lon-deg"):
        with_overrides(scn, target_lon_deg=400.0)


def with_overrides(scn, **values):
    return apply_overrides(scn, values)


def test_duration_override_is_the_lifetime():
    scn = with_overrides(_scn(orbit={"altitude_km": 330.0}), duration_days=12.0)
    assert scn.orbit.altitude_km is None and scn.orbit.lifetime_days == 12.0
    with pytest.raises(ScenarioError, match="--duration-days"):
        with_overrides(scn, duration_days=-3.0)


def _p2_core_error(section: str, key: str, value: Any) -> InputError:
    """The core's own error for one bad value of the P2 config (past the scenario model), in the file's
    words."""
    from deorbit.sims.fields import call_core
    from deorbit.sims.p2.config import FIELDS

    config = core_config(_scn(orbit={"altitude_km": 330.0}), closed_loop=False)
    config[section][key] = value
    with pytest.raises(InputError) as info:
        call_core(FIELDS, _native.p2_guidance, config, None)
    return info.value


@pytest.mark.parametrize(
    ("section", "key", "value", "expected"),
    [
        ("orbit", "altitude_m", 100e3, "invalid orbit.altitude_km: must be >= 130 and <= 2000 km; got 100"),
        ("device", "cd", 11.0, "invalid device.cd: must be >= 0 and <= 10; got 11"),
        # a limit shared by several fields names the field, not the limit
        ("simulation", "rtol", 1.0, "invalid simulation.rtol: must be >= 1e-14 and <= 0.001; got 1"),
        ("guidance", "rtol", 1.0, "invalid guidance.rtol: must be >= 1e-14 and <= 0.001; got 1"),
        ("refresh", "min_lifetime_s", -86400.0, "invalid refresh.min_lifetime_days: must be >= 0 and <= 365 days"),
        ("refresh", "saturation_s", 0.0, "invalid refresh.saturation_hours: must be > 0 and <= 720 h; got 0"),
        ("navigation", "lambda", 0.5, "invalid navigation.covariance_inflation: must be finite and >= 1"),
    ],
)
def test_core_errors_are_in_the_files_words(section, key, value, expected):
    exc = _p2_core_error(section, key, value)
    assert str(exc).startswith(expected), str(exc)
    assert exc.core_field == f"{section}.{key}"


def test_a_limit_error_carries_its_interval_as_data():
    from deorbit.errors import LimitError

    with pytest.raises(LimitError) as info:
        config = core_config(_scn(orbit={"altitude_km": 330.0}), closed_loop=False)
        config["orbit"]["altitude_m"] = 100e3
        _native.p2_guidance(config, None)
    e = info.value
    assert (e.field, e.value, e.lo, e.hi, e.lo_open) == ("orbit.altitude_m", 100e3, 130e3, 2000e3, False)
    assert (e.unit, e.quantity, e.limit) == ("m", "length", "p2.orbit.altitude_m")


def test_a_core_refusal_is_an_input_error_in_the_files_words():
    from deorbit.sims.p2.job import simulate

    scn = _scn(
        orbit={"lifetime_days": 0.001}
    )  # no start altitude above the terminal altitude re-enters so soon
    with pytest.raises(InputError, match="orbit.lifetime_days"):
        simulate(scn, closed_loop=False)


def test_summary_is_in_user_units():
    scn = _scn(orbit={"altitude_km": 330.0})
    core = {
        "start_altitude_m": 330e3,
        "deorbited": True,
        "target_lat_rad": math.radians(30.0),
        "target_lon_rad": math.radians(45.0),
        "guidance_error_m": 12e3,
        "guidance_converged": True,
        "guidance_reentry_s": 86400.0,
        "guidance_reentry_lat_rad": math.radians(29.9),
        "guidance_reentry_lon_rad": math.radians(45.1),
        "guidance_propagations": 7,
        "guidance_compute_s": 1.0,
        "reentry_s": 86460.0,
        "reentry_lat_rad": math.radians(29.8),
        "reentry_lon_rad": math.radians(45.2),
        "tracking_error_m_at_deorbit_altitude": 3500.0,
        "tracking_error_m_at_final_altitude": 9000.0,
        "position_error_m_at_final_altitude_same_time": 70e3,
        "final_altitude_miss_target_m": 2.5e6,
        "max_position_error_m": 20e3,
        "motor_on_fraction": 0.1,
        "motor_on_s": 7200.0,
        "end_s": 86500.0,
    }
    s = summary_dict(scn, core)
    assert s["target_lat_deg"] == pytest.approx(30.0) and s["guidance_error_km"] == 12.0
    assert s["guidance_reentry_utc"] == "2018-01-02T00:00:00.000Z"
    assert s["reentry_utc"] == "2018-01-02T00:01:00.000Z"
    assert s["tracking_error_km_at_120km"] == 3.5 and s["tracking_error_km_at_90km"] == 9.0
    assert s["position_error_km_at_90km_same_time"] == 70.0 and s["miss_target_km_at_90km"] == 2500.0
    assert s["deorbit_altitude_km"] == 120.0 and s["start_altitude_km"] == 330.0
    assert s["max_position_error_km"] == 20.0 and s["motor_on_h"] == 2.0
    assert s["cb_min_m2_kg"] < s["cb_max_m2_kg"]
