"""P1 scenarios choose their NRLMSISE-00 indices like orbit scenarios: constant (the P1 default)
or the CSSI table, with errors that name the field."""

import pytest
from deorbit.errors import ScenarioError
from deorbit.scenario import load_scenario, read_toml, scenario_from_dict
from deorbit.sims.p1.config import core_config
from deorbit.sims.p1.job import simulate

BASE = "scenarios/p1/electrospray.toml"


def _scenario(**env):
    data = read_toml(BASE)
    data.setdefault("environment", {}).update(env)
    data["orbit"]["altitude_km"] = 350.0
    return scenario_from_dict(data, source="test")


def test_p1_default_is_constant_indices():
    scn = load_scenario(BASE)
    assert scn.environment.space_weather == "constant"
    cfg = core_config(scn)
    sw = cfg["environment"]["space_weather"]
    assert sw["kind"] == "constant" and sw["f107"] == 150.0


def test_table_space_weather_runs_and_differs_from_constant():
    table = _scenario(atmosphere="nrlmsise00", space_weather="table", interpolation="cubic")
    const = _scenario(atmosphere="nrlmsise00", space_weather="constant", f107=250.0, f107a=250.0)
    a = simulate(table, duration_days=0.1)["summary"]
    b = simulate(const, duration_days=0.1)["summary"]
    assert a["final_altitude_m"] != b["final_altitude_m"]


def test_bad_interpolation_names_the_field():
    with pytest.raises(ScenarioError, match="environment.interpolation"):
        _scenario(space_weather="table", interpolation="linear")


def test_missing_space_weather_file_names_the_field(tmp_path):
    scn = _scenario(atmosphere="nrlmsise00", space_weather="table", space_weather_file="nope.txt")
    with pytest.raises(ScenarioError, match="environment.space_weather_file"):
        simulate(scn, duration_days=0.01, base_dir=str(tmp_path))
