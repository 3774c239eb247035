"""The examples of the second hostile-input sweep (issue 24), each refused with one message in the user's
names and units, or computed correctly."""

from __future__ import annotations

import copy
import math
import tomllib

import pytest
from conftest import SCENARIOS
from deorbit.errors import DeorbitError, ScenarioError
from test_bad_input_cli import run


def _toml(name: str) -> dict:
    return tomllib.loads((SCENARIOS / name).read_text())


def _refused(data: dict, words: str) -> str:
    from deorbit.scenario import scenario_from_dict

    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(data, source="s.toml")
    assert words in str(info.value), str(info.value)
    return str(info.value)


# ---- input files: bounded before they are read ------------------------------------------------------------


@pytest.mark.parametrize(
    "argv",
    [
        ["power", "/dev/zero", "-o", "{tmp}/o"],
        ["link", "/dev/zero"],
        ["run", "/dev/zero", "-o", "{tmp}/o"],
        ["campaign", "run", "/dev/zero", "-o", "{tmp}/o"],
        ["floquet", "/dev/zero"],
    ],
)
def test_an_endless_input_file_is_refused_at_its_size_limit(argv, tmp_path):
    rc, out, err = run([a.replace("{tmp}", str(tmp_path)) for a in argv])
    assert rc == 2 and out == "" and "larger than the 64 MiB allowed" in err and "/dev/zero" in err, err
    assert not (tmp_path / "o").exists()


def test_a_large_file_is_refused_from_its_size_alone(tmp_path):
    from deorbit._input import MAX_INPUT_BYTES, read_bounded_bytes

    big = tmp_path / "big.toml"
    with open(big, "wb") as f:  # sparse: nothing is written, the size is all there is
        f.truncate(MAX_INPUT_BYTES + 1)
    with pytest.raises(DeorbitError, match="larger than the 64 MiB allowed"):
        read_bounded_bytes(big, "scenario file")
    small = tmp_path / "ok.toml"
    small.write_bytes(b"x" * 1000)
    assert read_bounded_bytes(small, limit=1000) == b"x" * 1000
    with pytest.raises(DeorbitError, match="larger than the 999 bytes allowed"):
        read_bounded_bytes(small, limit=999)
    with pytest.raises(DeorbitError, match="it is a directory"):
        read_bounded_bytes(tmp_path)


def test_a_power_budget_file_is_read_beside_the_scenario(tmp_path, monkeypatch):
    from deorbit.analysis.power import load_power

    folder = tmp_path / "case"
    folder.mkdir()
    from deorbit import _native

    budget = _native.d3_budget_toml()
    assert "capacity_Wh = 20.0" in budget
    (folder / "my_budget.toml").write_text(budget.replace("capacity_Wh = 20.0", "capacity_Wh = 33.0"))
    text = (SCENARIOS / "d3/power_worst.toml").read_text()
    (folder / "power.toml").write_text('budget = "my_budget.toml"\n' + text)
    monkeypatch.chdir(tmp_path)  # (not the scenario's directory)
    scn = load_power("case/power.toml")
    from deorbit.analysis.power import load_budget

    assert load_budget(scn.budget).battery.capacity_Wh == 33.0
    (folder / "power.toml").write_text('budget = "missing.toml"\n' + text)
    with pytest.raises(ScenarioError, match="invalid budget: cannot read scenario file .*missing.toml"):
        load_power(folder / "power.toml")


# ---- link, thermal ------------------------------------------------------------------------------------------


def test_a_noiseless_receiver_and_a_budget_point_on_the_ground_are_refused(tmp_path):
    base = (SCENARIOS / "d3/link.toml").read_text()
    f = tmp_path / "l.toml"
    f.write_text(base + "\n")
    data = tomllib.loads(base)
    from deorbit.analysis.link import LinkScenario
    from pydantic import ValidationError

    noiseless = copy.deepcopy(data)
    noiseless.setdefault("noise", {}).update(antenna_temperature_K=0.0, receiver_noise_figure_dB=0.0)
    with pytest.raises(ValidationError, match="system noise temperature is 0 K"):
        LinkScenario.model_validate(noiseless)
    low = copy.deepcopy(data)
    low.setdefault("geometry", {})["altitude_km"] = 1e-300
    with pytest.raises(ValidationError, match="greater than or equal to 100"):
        LinkScenario.model_validate(low)


def test_the_thermal_and_link_functions_name_a_bad_argument():
    from deorbit.analysis.link import bit_error_rate
    from deorbit.analysis.thermal import thermal_table

    with pytest.raises(DeorbitError, match="altitude_km: must be finite"):
        thermal_table(math.nan)
    with pytest.raises(ValueError, match="eb_n0_dB: must be finite"):  # (a ValueError too)
        bit_error_rate(math.nan)


# ---- counts derived from a user's number ------------------------------------------------------------------


def test_a_tiny_guidance_record_step_is_refused_before_anything_is_allocated():
    data = _toml("p2/targeting.toml")
    data.setdefault("guidance", {})["record_step_s"] = 1e-9
    _refused(data, "guidance.record_step_s: must be >= 1 s")
    data["guidance"]["record_step_s"] = 1.0
    data["guidance"]["max_horizon_days"] = 365.0
    _refused(data, "samples a prediction; at most 2,000,000")


def test_a_tiny_deployer_step_is_refused_before_the_run():
    data = _toml("d3/deployer.toml")
    data.setdefault("control", {})["step_s"] = 1e-9
    _refused(data, "control.step_s")


def test_too_many_stability_altitudes_are_refused():
    from deorbit.analysis.d3_stability import stability_altitude

    with pytest.raises(DeorbitError, match="altitudes_km: must hold 1 to 100001 altitudes"):
        stability_altitude(altitudes_km=[400.0] * 100_002)


# ---- nonsense accepted before --------------------------------------------------------------------------------


def test_a_space_weather_file_with_constant_indices_is_refused():
    data = _toml("p1/electrospray.toml")
    data["environment"].update(space_weather="constant", space_weather_file="missing.txt")
    _refused(data, "environment.space_weather_file: is given but space_weather = 'constant'")


@pytest.mark.parametrize("v", [[0.0, 0.0, 0.0], [1000.0, 0.0, 0.0]])
def test_a_zero_or_radial_velocity_is_refused(v):
    data = _toml("orbit/leo_400km_14d.toml")
    data["orbit"] = {"r_gcrf_m": [6.8e6, 0.0, 0.0], "v_gcrf_m_s": v}
    _refused(data, "orbit.v_gcrf_m_s: the velocity is")


def test_a_campaign_override_is_checked_even_where_a_dispersion_replaces_it(tmp_path):
    from deorbit.campaign import CampaignError, load_campaign

    (tmp_path / "base.toml").write_text((SCENARIOS / "p2/targeting.toml").read_text())
    (tmp_path / "c.toml").write_text(
        'base = "base.toml"\nruns = 2\nseed = 1\n[overrides]\n"target.lat_deg" = 95.0\n'
        '[[dispersion]]\npath = "target.lat_deg"\ndistribution = "uniform"\nlow = 0.0\nhigh = 10.0\n'
        'apply = "replace"\n'
    )
    with pytest.raises(CampaignError, match=r"overrides \(target.lat_deg = 95.0\) of base .*target.lat_deg: must be <= 90 deg, got 95"):
        load_campaign(tmp_path / "c.toml")


def test_a_truncated_normal_out_of_reach_of_its_mean_is_refused():
    from deorbit.campaign.spec import TruncatedNormal
    from pydantic import ValidationError

    with pytest.raises(ValidationError, match="lies 100 std from the mean"):
        TruncatedNormal(
            path="x", distribution="truncated_normal", apply="replace", mean=0.0, std=1.0, low=100.0, high=200.0
        )
    TruncatedNormal(
        path="x", distribution="truncated_normal", apply="replace", mean=0.0, std=1.0, low=20.0, high=200.0
    )


def test_a_rate_in_deg_s_is_said_in_deg_s_and_a_huge_number_compactly():
    data = _toml("d3/mission.toml")
    data.setdefault("mission", {})["tumble_rate_deg_s"] = [40.0, 0.0, 0.0]
    text = _refused(data, "mission.tumble_rate_deg_s")
    assert "deg/s" in text and " 30 s" not in text, text
    from deorbit import _native
    from deorbit.sims.p2.config import core_config
    from deorbit.sims.p2.scenario import P2Scenario

    with pytest.raises(DeorbitError) as info:
        _native.MissionOrbit(core_config(P2Scenario()), 1e300, 3600.0)
    assert "1e300" in str(info.value) and "000000000" not in str(info.value), str(info.value)


# ---- valid inputs accepted -----------------------------------------------------------------------------------


@pytest.mark.parametrize("days", [1.0, 0.5])
def test_a_p2_lifetime_of_a_day_or_less_finds_its_start_altitude(days):
    from deorbit import _native
    from deorbit.sims.p2.config import core_config
    from deorbit.sims.p2.scenario import P2Scenario

    scn = P2Scenario.model_validate({"orbit": {"lifetime_days": days}})
    h_km = _native.p2_start_altitude_m(core_config(scn)) / 1000.0
    assert 180.0 < h_km < 300.0, h_km  # (≈ 257 km for one day)


@pytest.mark.parametrize("volts", [1e-300, 2.0])
def test_a_deployer_voltage_too_low_to_start_the_motor_is_refused_in_the_files_words(volts):
    data = _toml("d3/deployer.toml")
    data.setdefault("deployer", {})["supply_voltage_V"] = volts
    text = _refused(data, "deployer.supply_voltage_V: must be > 2 V")
    assert "load_torque" not in text and "000000000" not in text, text


def test_a_tiny_boom_speed_or_quantum_is_refused():
    for field in ("boom_speed_m_s", "quantum_m"):
        data = _toml("p2/targeting.toml")
        data.setdefault("device", {})[field] = 1e-300
        _refused(data, f"device.{field}: must be >= 0.0001")


@pytest.mark.parametrize("step", [1e-308, 5e-324, 1e-4])
def test_a_floquet_step_too_small_for_the_grid_is_refused_not_overflowed(step):
    """(found by the API harness: a 1e-308 deg/s step made the point count infinite before it was bounded)"""
    from deorbit.analysis.floquet import wx_grid_deg_s
    from deorbit.errors import InputError

    with pytest.raises(InputError, match="--wx-step-deg-s.*at most 2001"):
        wx_grid_deg_s(-1.0, 1.0, step)
    assert len(wx_grid_deg_s(-1.0, 1.0, 0.001)) == 2001
