"""The one map per kind between the scenario and the core's configuration (`deorbit.sims.fields`): every
entry names a real scenario field and a real core field, its factor is its unit's, and a core error is
told through it without reading the core's sentence."""

from __future__ import annotations

import math
from typing import Any

import pytest
from conftest import SCENARIOS
from deorbit.errors import InputError
from deorbit.scenario import load_scenario
from deorbit.sims.fields import Field, FieldMap
from deorbit.sims.units import DAY_S, HOUR_S
from pydantic import BaseModel

UNIT_TO_SI = {"days": DAY_S, "h": HOUR_S, "min": 60.0, "s": 1.0, "km": 1000.0, "deg": math.pi / 180.0}
UNIT_TO_SI |= {"nT": 1e-9, "mN": 1e-3, "": 1.0, "deg/s": math.pi / 180.0, "RPM": 2.0 * math.pi / 60.0}
UNIT_PER_SI = {"cm/s": 100.0}  # converted by a division, the exact operation
ALIASES = {"p2.orbit.lifetime_s"}  # core messages naming a limit key instead of a config path


def kinds() -> list[tuple[str, FieldMap, Any, dict]]:
    from deorbit.sims.d3_attitude.job import FIELDS as D3
    from deorbit.sims.d3_attitude.job import core_config as d3_config
    from deorbit.sims.p1.config import FIELDS as P1
    from deorbit.sims.p1.config import core_config as p1_config
    from deorbit.sims.p2.config import FIELDS as P2
    from deorbit.sims.p2.config import core_config as p2_config

    p1 = load_scenario(SCENARIOS / "p1" / "electrospray.toml")
    p2 = load_scenario(SCENARIOS / "p2" / "targeting.toml")
    d3 = load_scenario(SCENARIOS / "d3" / "detumble.toml")
    return [("p1", P1, p1, p1_config(p1)), ("p2", P2, p2, p2_config(p2)), ("d3_attitude", D3, d3, d3_config(d3))]


def has_path(node: Any, path: str) -> bool:
    for part in path.split("."):
        if isinstance(node, BaseModel):
            if part not in type(node).model_fields:
                return False
            node = getattr(node, part)
        elif isinstance(node, dict):
            if part not in node:
                return False
            node = node[part]
        else:
            return False
    return True


@pytest.mark.parametrize("kind", [0, 1, 2], ids=["p1", "p2", "d3_attitude"])
def test_every_entry_names_real_fields_with_its_units_factor(kind):
    name, fields, scn, config = kinds()[kind]
    for core, f in fields._fields.items():
        if core.endswith("."):
            continue
        assert core in ALIASES or has_path(config, core), f"{name}: no core field {core}"
        assert has_path(scn, f.path), f"{name}: no scenario field {f.path} (for {core})"
        if f.unit in UNIT_PER_SI:
            assert (f.per_si, f.to_si) == (UNIT_PER_SI[f.unit], 1.0), f"{name}: {core}: divisor of {f.unit!r}"
        else:
            assert (f.per_si, f.to_si) == (None, UNIT_TO_SI[f.unit]), f"{name}: {core}: factor of {f.unit!r}"


def value_at(node: Any, path: str) -> Any:
    for part in path.split("."):
        node = getattr(node, part) if isinstance(node, BaseModel) else node[part]
    return node


@pytest.mark.parametrize("kind", [0, 1, 2], ids=["p1", "p2", "d3_attitude"])
def test_the_core_config_is_built_through_the_map(kind):
    """Every mapped number of the core's configuration is the scenario's value converted by its entry, to the
    bit (a kind converting beside its map would show here as soon as the two differ)."""
    name, fields, scn, config = kinds()[kind]
    checked = 0
    for core, f in fields._fields.items():
        if core.endswith(".") or core in ALIASES or not has_path(config, core):
            continue
        got, given = value_at(config, core), value_at(scn, f.path)
        if given is None or isinstance(given, bool) or isinstance(got, bool):
            continue
        if isinstance(given, (int, float)):
            assert got == f.si(given), f"{name}: {core} = {got!r}, the map gives {f.si(given)!r}"
        elif isinstance(given, (list, tuple)) and all(isinstance(v, (int, float)) for v in given):
            assert list(got) == [f.si(v) for v in given], f"{name}: {core}"
        else:
            continue
        checked += 1
    assert checked >= 3, f"{name}: only {checked} mapped numbers checked"


def test_a_divisor_is_exact_where_the_factor_is_not():
    f = Field("booms.speed_cm_s", unit="cm/s", per_si=100.0)
    assert f.si(3.1) == 0.031 != 3.1 * 0.01  # 0.031000000000000003
    assert f.from_si == 100.0 and not f.is_si
    told = FieldMap({"booms.speed_m_s": f}).field_of("booms.speed_m_s[2]")
    assert (told.path, told.per_si, told.unit) == ("booms.speed_cm_s[2]", 100.0, "cm/s")


def test_a_core_error_is_told_from_its_data():
    fields = FieldMap({"orbit.altitude_m": Field("orbit.altitude_km", 1000.0, "km")})
    exc = InputError("the core's sentence, never read")
    exc.field, exc.reason = "orbit.altitude_m", "ignored for a bound"
    exc.value, exc.lo, exc.hi, exc.lo_open, exc.unit = 1.0e5, 1.3e5, 2.0e6, False, "m"
    told = fields.user_error(exc)
    assert str(told) == "invalid orbit.altitude_km: must be >= 130 and <= 2000 km; got 100"
    assert type(told) is InputError and told.field == "orbit.altitude_km" and told.value == 1.0e5
    plain = InputError("x")
    plain.field, plain.reason = "device.cd", "must be finite"
    assert str(fields.user_error(plain)) == "invalid device.cd: must be finite"
    python_error = InputError("raised by Python, no field")
    assert fields.user_error(python_error) is python_error


def test_a_d3_core_error_is_told_in_the_scenario_s_names_and_units():
    """A value only the core refuses (the scenario model is bypassed): the error names the scenario's field
    and its bound in the scenario's unit."""
    from deorbit.errors import LimitError
    from deorbit.sims.d3_attitude import job

    scn = load_scenario(SCENARIOS / "d3" / "detumble.toml")
    bad = scn.model_copy(update={"booms": scn.booms.model_copy(update={"speed_cm_s": 500.0})})
    with pytest.raises(LimitError) as info:
        job.simulate(bad)
    e = info.value
    assert e.field == "booms.speed_cm_s" and e.core_field == "booms.speed_m_s", vars(e)
    assert str(e) == "invalid booms.speed_cm_s: must be >= 0.0001 and <= 100 cm/s; got 500", str(e)
    bad = scn.model_copy(update={"attitude": scn.attitude.model_copy(update={"rate_deg_s": [200.0, 0.0, 0.0]})})
    with pytest.raises(LimitError, match=r"invalid attitude\.rate_deg_s\[0\]: must be >= -180 and <= 180 deg/s"):
        job.simulate(bad)


def test_the_quaternion_norm_is_the_core_s_open_interval():
    """The norm of a D3 attitude quaternion: the scenario model and the core read one limit (0.5 < |q| < 2,
    open at both ends); the core's refusal is data (field, bound, which ends are open)."""
    from deorbit.errors import LimitError, ScenarioError
    from deorbit.scenario import read_toml, scenario_from_dict
    from deorbit.schema import limits
    from deorbit.sims.d3_attitude import job
    from deorbit.sims.d3_attitude.scenario import D3AttitudeSpec

    assert limits()["d3.attitude.quaternion_norm"] == (0.5, 2.0, True, True, "")
    for q in ([2.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.5], [3.0, 0.0, 0.0, 0.0]):
        with pytest.raises(ValueError, match=r"quaternion: its norm must be > 0\.5 and < 2 \(it is normalised\)"):
            D3AttitudeSpec(quaternion=q)
    assert D3AttitudeSpec(quaternion=[0.0, 0.0, 0.0, 1.9]).quaternion == [0.0, 0.0, 0.0, 1.9]
    scn = load_scenario(SCENARIOS / "d3" / "detumble.toml")
    q2 = scn.attitude.model_copy(update={"quaternion": [0.0, 0.0, 0.0, 2.0]})
    bad = scn.model_copy(update={"attitude": q2})
    with pytest.raises(LimitError) as info:
        job.simulate(bad)  # the scenario model is bypassed: the core refuses
    e = info.value
    assert (e.field, e.value, e.lo, e.hi, e.lo_open, e.hi_open) == ("attitude.quaternion", 2.0, 0.5, 2.0, True, True)
    assert e.limit == "d3.attitude.quaternion_norm"
    assert str(e) == "invalid attitude.quaternion: its norm must be > 0.5 and < 2; got 2", str(e)
    data = read_toml(SCENARIOS / "d3" / "detumble.toml")
    data.setdefault("attitude", {})["quaternion"] = [0.0, 0.0, 0.0, 2.0]
    with pytest.raises(ScenarioError, match=r"attitude\.quaternion: its norm must be > 0\.5 and < 2"):
        scenario_from_dict(data)


def test_sections_and_indices_are_mapped():
    fields = FieldMap({"drag_device.": Field("device."), "truth.periods_s": Field("truth.periods_days", DAY_S)})
    assert fields.field_of("drag_device.cd").path == "device.cd"
    assert fields.field_of("truth.periods_s[2]").path == "truth.periods_days[2]"
    assert fields.field_of("simulation.rtol").path == "simulation.rtol"
