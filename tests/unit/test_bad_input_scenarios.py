"""Property-based: whatever a scenario file holds, validation either accepts it or raises one
ScenarioError naming the field (never another exception), and overrides are checked like the file."""

from __future__ import annotations

import copy
import math
import tomllib
from typing import Any

import pytest
from conftest import SCENARIOS
from deorbit.errors import DeorbitError, ScenarioError
from deorbit.scenario import read_toml, scenario_from_dict
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

SHIPPED = {
    "orbit": tomllib.loads((SCENARIOS / "orbit/leo_400km_14d.toml").read_text()),
    "p1": tomllib.loads((SCENARIOS / "p1/electrospray.toml").read_text()),
}
FAST = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _numeric_paths(node: Any, prefix: tuple = ()) -> list[tuple]:
    """Paths of every number (and every item of a list of numbers) of a parsed scenario."""
    out = []
    if isinstance(node, dict):
        for k, v in node.items():
            out += _numeric_paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out += _numeric_paths(v, (*prefix, i))
    elif isinstance(node, (int, float)) and not isinstance(node, bool):
        out.append(prefix)
    return out


def _set(data: dict, path: tuple, value: Any) -> dict:
    data = copy.deepcopy(data)
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return data


def _field_name(path: tuple) -> str:
    return ".".join(str(p) for p in path if not isinstance(p, int))


PATHS = [(kind, path) for kind, data in SHIPPED.items() for path in _numeric_paths(data)]
NOT_A_NUMBER = st.one_of(
    st.just(True),
    st.just(False),
    st.sampled_from(["2.6", "", "nan", "1e3", "abc"]),
    st.just([1.0, 2.0]),
    st.just({"x": 1}),
)
NON_FINITE = st.sampled_from([math.nan, math.inf, -math.inf])


def _assert_one_clear_error(data: dict, field: str) -> str:
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(data, source="fuzz.toml")
    text = str(info.value)
    lines = text.splitlines()
    assert lines[0] == "fuzz.toml: 1 problem(s)", text
    assert lines[1].strip().startswith(field), (field, text)
    assert "Traceback" not in text and "pydantic" not in text, text
    return lines[1]


def test_the_shipped_bases_are_valid():
    for data in SHIPPED.values():
        scenario_from_dict(copy.deepcopy(data))


@FAST
@given(where=st.sampled_from(PATHS), value=NOT_A_NUMBER)
def test_a_number_field_refuses_bools_texts_and_containers(where, value):
    kind, path = where
    if isinstance(value, list) and isinstance(path[-1], int):
        value = "x"  # (a list inside a list of numbers)
    _assert_one_clear_error(_set(SHIPPED[kind], path, value), _field_name(path))


@FAST
@given(where=st.sampled_from(PATHS), value=NON_FINITE)
def test_a_number_field_refuses_nan_and_infinity_saying_finite(where, value):
    kind, path = where
    line = _assert_one_clear_error(_set(SHIPPED[kind], path, value), _field_name(path))
    assert "must be finite" in line


@FAST
@given(
    where=st.sampled_from(PATHS),
    value=st.one_of(
        st.floats(allow_nan=False, allow_infinity=False),
        st.integers(min_value=-(10**20), max_value=10**20),
    ),
)
def test_any_finite_number_is_accepted_or_refused_naming_the_field(where, value):
    kind, path = where
    data = _set(SHIPPED[kind], path, value)
    try:
        scenario_from_dict(data, source="fuzz.toml")
    except ScenarioError as exc:
        lines = str(exc).splitlines()
        assert len(lines) == 2, str(exc)  # exactly one problem, on one line
        name = lines[1].strip().split(":", 1)[0]
        # the field itself, or the model check that its value broke (start, stop, sample count)
        assert name.startswith(_field_name(path)) or name.split(".")[0] in {
            "orbit",
            "propagation",
            "simulation",
            "output",
            "attitude",
            "thruster",
            "spacecraft",
        }, str(exc)


@FAST
@given(
    r=st.lists(st.floats(-1e8, 1e8), min_size=3, max_size=3),
    v=st.lists(st.floats(-5e4, 5e4), min_size=3, max_size=3),
    kind=st.sampled_from(sorted(SHIPPED)),
)
def test_a_cartesian_start_is_above_ground_and_bound_or_refused(r, v, kind):
    data = copy.deepcopy(SHIPPED[kind])
    data["orbit"] = {"r_gcrf_m": r, "v_gcrf_m_s": v}
    radius = math.sqrt(sum(c * c for c in r))
    speed = math.sqrt(sum(c * c for c in v))
    try:
        scn = scenario_from_dict(data, source="fuzz.toml")
    except ScenarioError as exc:
        assert (
            "orbit.r_gcrf_m" in str(exc) or "orbit.v_gcrf_m_s" in str(exc) or "stop_altitude" in str(exc)
        ), str(exc)
        return
    from deorbit.scenario.base import MU_EARTH_M3_S2, R_EARTH_POLAR_KM

    assert radius > (R_EARTH_POLAR_KM + 80.0) * 1000.0
    assert speed * speed < 2.0 * MU_EARTH_M3_S2 / radius  # bound
    assert scn.orbit.start_altitude_km() >= 80.0


@pytest.mark.parametrize(
    "r,v,field,words",
    [
        ([6.4e6, 0.0, 0.0], [0.0, 7.5e3, 0.0], "orbit.r_gcrf_m", "above the ground"),
        ([0.0, 0.0, 6.4e6], [7.5e3, 0.0, 0.0], "orbit.r_gcrf_m", "above the ground"),  # 43 km over the pole
        ([1.0, 0.0, 0.0], [0.0, 7.5e3, 0.0], "orbit.r_gcrf_m", "below the ground"),
        ([7.0e6, 0.0, 0.0], [0.0, 2.0e4, 0.0], "orbit.v_gcrf_m_s", "escape speed"),
        ([7.0e6, 0.0, 0.0], [0.0, 1.0e6, 0.0], "orbit.v_gcrf_m_s", "escape speed"),
    ],
)
def test_cartesian_start_messages(r, v, field, words):
    data = copy.deepcopy(SHIPPED["p1"])
    data["orbit"] = {"r_gcrf_m": r, "v_gcrf_m_s": v}
    line = _assert_one_clear_error(data, field)
    assert words in line


@pytest.mark.parametrize("kind,section", [("orbit", "propagation"), ("p1", "simulation")])
def test_stop_altitude_must_be_below_the_start(kind, section):
    data = _set(SHIPPED[kind], (section, "stop_altitude_km"), 1500.0)
    line = _assert_one_clear_error(data, f"{section}.stop_altitude_km")
    assert "not below the start altitude" in line


@pytest.mark.parametrize("kind", sorted(SHIPPED))
def test_a_tiny_sample_interval_is_refused_before_running(kind):
    data = _set(SHIPPED[kind], ("output", "sample_interval_s"), 1e-6)
    line = _assert_one_clear_error(data, "output.sample_interval_s")
    assert "10,000,000 rows" in line and "at least" in line


@pytest.mark.parametrize(
    "path,value,words",
    [
        (("spacecraft", "mass_kg"), True, "must be a number, got true"),
        (("spacecraft", "mass_kg"), "2.6", "must be a number, got the text '2.6'"),
        (("spacecraft", "aero_torque"), 1, "must be true or false"),
        (("spacecraft", "aero_torque"), "yes", "must be true or false"),
        (("orbit", "inclination_deg"), 200.0, "must be <= 180 deg, got 200"),
        (("simulation", "duration_days"), 5000.0, "must be <= 3650 days, got 5000"),
        (("seed",), 1.5, "must be a whole number"),
        (("environment", "gravity"), "j9", "must be one of"),
    ],
)
def test_p1_messages_in_the_files_words(path, value, words):
    line = _assert_one_clear_error(_set(SHIPPED["p1"], path, value), _field_name(path))
    assert words in line, line


@FAST
@given(days=st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-(10**6), 10**6)))
def test_duration_override_is_checked_like_the_file(days):
    from deorbit.sims.overrides import with_duration

    for kind in ("orbit", "p1"):
        scn = scenario_from_dict(copy.deepcopy(SHIPPED[kind]))
        try:
            new = with_duration(scn, float(days))
        except DeorbitError as exc:
            text = str(exc)
            assert text.startswith(("--duration-days must be", "invalid --duration-days ")), text
            assert "\n" not in text
            if math.isfinite(days) and text.startswith("--duration-days must be"):
                assert float(text.rsplit("got ", 1)[1]) == days, text  # in days, as given
            continue
        section = new.simulation if kind == "p1" else new.propagation
        assert section.duration_days == float(days) and days > 0


def test_duration_override_message_is_in_days():
    from deorbit.sims.overrides import with_duration

    scn = scenario_from_dict(copy.deepcopy(SHIPPED["p1"]))
    with pytest.raises(DeorbitError, match=r"^--duration-days must be > 0 days, got -1$"):
        with_duration(scn, -1.0)
    with pytest.raises(DeorbitError, match=r"^--duration-days must be <= 3650 days, got 5000$"):
        with_duration(scn, 5000.0)
    with pytest.raises(DeorbitError, match=r"^--duration-days must be finite"):
        with_duration(scn, math.nan)


@FAST
@given(text=st.binary(max_size=200))
def test_any_file_content_gives_a_scenario_or_one_scenario_error(tmp_path_factory, text):
    f = tmp_path_factory.mktemp("fuzz") / "s.toml"
    f.write_bytes(text)
    try:
        data = read_toml(f)
        scenario_from_dict(data, source=str(f))
    except ScenarioError as exc:
        assert "Traceback" not in str(exc)
        assert str(f) in str(exc) or "kind" in str(exc)


@pytest.mark.parametrize(
    "content,words",
    [
        (b'kind = "orbit"\n\xff\xfe = 1\n', "not UTF-8 text"),
        (b"\x00\x01\x02", "not valid TOML"),
        (b"kind = [unclosed\n", "not valid TOML"),
        (b'kind = "p1"\n', "orbit: required field is missing"),
        (b"kind = 3\n", "invalid kind"),
    ],
)
def test_file_content_messages(tmp_path, content, words):
    f = tmp_path / "s.toml"
    f.write_bytes(content)
    with pytest.raises(ScenarioError, match=words):
        scenario_from_dict(read_toml(f), source=str(f))


def _p1_core_error(monkeypatch, section: str, key: str, value: Any):
    """The error of the core itself for one bad value of its P1 config (past the scenario model)."""
    from deorbit.errors import InputError
    from deorbit.scenario import load_scenario
    from deorbit.sims.p1 import job

    def bad_config(*args, **kwargs):
        config = core_config(*args, **kwargs)
        config[section][key] = value
        return config

    from deorbit.sims.p1.config import core_config

    monkeypatch.setattr(job, "core_config", bad_config)
    scn = load_scenario(SCENARIOS / "p1" / "electrospray.toml")
    with pytest.raises(InputError) as info:
        job.simulate(scn, duration_days=0.001)
    return info.value


@pytest.mark.parametrize(
    ("section", "key", "value", "expected"),
    [
        ("simulation", "duration_s", -86400.0, "invalid simulation.duration_days: must be > 0 and <= 3650 days; got -1"),
        (
            "sensors",
            "magnetometer_bias_T",
            [0.5, 0.0, 0.0],
            "invalid sensors.magnetometer_bias_nT: must be >= -100000 and <= 100000 nT; got 5e+08",
        ),
        ("attitude", "initial_error_rad", 4.0, "invalid attitude.initial_error_deg: must be >= 0 and <= 180 deg"),
        ("simulation", "substeps_measure", 0, "invalid simulation.substeps_measure: must be >= 1 and <= 1000"),
    ],
)
def test_the_core_errors_are_told_in_the_scenarios_words(monkeypatch, section, key, value, expected):
    exc = _p1_core_error(monkeypatch, section, key, value)
    assert str(exc).startswith(expected)
    assert exc.core_field == f"{section}.{key}" and exc.field == expected.split()[1][:-1]


