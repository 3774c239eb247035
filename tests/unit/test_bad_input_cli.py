"""Property-based: any number or text given to a numeric command-line option ends in exit status 0 or 2;
with 2, one error line that names the option, nothing on stdout and no traceback; with 0, valid JSON
(no NaN) on stdout."""

from __future__ import annotations

import contextlib
import io
import json
import math

import pytest
from conftest import SCENARIOS
from deorbit.cli import main
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
NASTY = st.sampled_from(["nan", "NaN", "inf", "-inf", "1e999", "", "abc", "0x10", "--", "1,5", "true"])


def run(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main(argv)
        except SystemExit as exc:  # argparse's own errors
            rc = exc.code
    return rc, out.getvalue(), err.getvalue()


def strict_json(text: str):
    def refuse(name):
        raise AssertionError(f"{name} in JSON output")

    return json.loads(text, parse_constant=refuse)


def assert_clear(rc: int, out: str, err: str, option: str) -> None:
    assert rc in (0, 2), (rc, err)
    assert "Traceback" not in err
    if rc == 2:
        errors = [line for line in err.splitlines() if "error" in line]
        assert len(errors) == 1, err
        assert option in errors[0] or option.lstrip("-").replace("-", "_") in errors[0], err
        assert out == ""


PROPAGATE = ["propagate", "--epoch", "2018-01-01T00:00:00Z", "--json"]
ELEMENTS = ["--elements", "6778", "0.001", "51.6", "0", "0", "0"]
OPTIONS = {  # option -> a valid value (the others keep theirs while one is fuzzed)
    "--cd": "2.2",
    "--area-m2": "0.01",
    "--mass-kg": "3",
    "--stop-altitude-km": "100",
    "--step-s": "60",
    "--rtol": "1e-10",
}


def text_of(x: float) -> str:
    return repr(x)


@SETTINGS
@given(
    option=st.sampled_from(sorted(OPTIONS)),
    value=st.one_of(NASTY, st.floats(allow_nan=False, allow_infinity=False).map(text_of)),
)
def test_propagate_numeric_options(option, value):
    opts = dict(OPTIONS, **{option: value})
    argv = [*PROPAGATE, *ELEMENTS, "--duration-days", "0.001", "--atmosphere", "us76"]
    for k, v in opts.items():
        argv.append(f"{k}={v}")
    rc, out, err = run(argv)
    assert_clear(rc, out, err, option)
    if rc == 0:
        summary = strict_json(out)
        assert all(math.isfinite(x) for x in summary["final_r_gcrf_m"])


@SETTINGS
@given(
    value=st.one_of(
        NASTY,
        st.floats(max_value=0.0, allow_nan=False, allow_infinity=False).map(text_of),
        st.floats(min_value=36525.0001, allow_nan=False, allow_infinity=False).map(text_of),
    )
)
def test_propagate_duration_is_checked(value):
    rc, out, err = run([*PROPAGATE, *ELEMENTS, f"--duration-days={value}"])
    assert rc == 2
    assert_clear(rc, out, err, "--duration-days")


@SETTINGS
@given(
    a_km=st.floats(-1e7, 1e7),
    e=st.floats(-2.0, 2.0),
    angles=st.lists(st.floats(-1e4, 1e4), min_size=4, max_size=4),
)
def test_propagate_elements(a_km, e, angles):
    argv = [*PROPAGATE, "--elements", repr(a_km), repr(e), *map(repr, angles), "--duration-days", "0.001"]
    rc, out, err = run(argv)
    assert_clear(rc, out, err, "--elements")
    if rc == 0:
        strict_json(out)


@SETTINGS
@given(
    r=st.lists(st.floats(-1e9, 1e9), min_size=3, max_size=3),
    v=st.lists(st.floats(-1e6, 1e6), min_size=3, max_size=3),
)
def test_propagate_cartesian_state(r, v):
    argv = [
        *PROPAGATE,
        "--r-gcrf-m",
        *map(repr, r),
        "--v-gcrf-m-s",
        *map(repr, v),
        "--duration-days",
        "0.001",
    ]
    rc, out, err = run(argv)
    assert rc in (0, 2)
    assert "Traceback" not in err
    if rc == 2:
        assert "--r-gcrf-m" in err or "--v-gcrf-m-s" in err, err
    else:
        summary = strict_json(out)
        assert summary["final_altitude_km"] is not None


@SETTINGS
@given(
    option=st.sampled_from(["--lat-deg", "--lon-deg", "--alt-km"]),
    value=st.one_of(NASTY, st.floats(-1e6, 1e6).map(text_of)),
    command=st.sampled_from(["field", "density"]),
)
def test_env_numeric_options(option, value, command):
    argv = ["env", command, "--lat-deg", "10", "--lon-deg", "20", "--alt-km", "400", "--json"]
    argv += ["--date", "2018-01-01"] if command == "field" else ["--model", "us76"]
    argv.append(f"{option}={value}")
    rc, out, err = run(argv)
    assert_clear(rc, out, err, option)
    if rc == 0:
        strict_json(out)


@SETTINGS
@given(
    option=st.sampled_from(["--wx-min-deg-s", "--wx-max-deg-s", "--wx-step-deg-s"]),
    value=st.one_of(NASTY, st.floats(-1e9, -1e-9).map(text_of)),
)
def test_floquet_numeric_options(option, value):
    argv = ["floquet", str(SCENARIOS / "p1/electrospray.toml"), f"{option}={value}", "--json"]
    argv += ["--wx-step-deg-s=20"] if option != "--wx-step-deg-s" else []
    rc, out, err = run(argv)
    assert_clear(rc, out, err, option)
    if rc == 0:
        strict_json(out)


@SETTINGS
@given(
    value=st.one_of(NASTY, st.floats(max_value=0.0).map(text_of), st.floats(min_value=3650.001).map(text_of))
)
def test_run_duration_override(tmp_path_factory, value):
    out = tmp_path_factory.mktemp("o") / "out"
    rc, stdout, err = run(
        ["run", str(SCENARIOS / "p1/electrospray.toml"), "-o", str(out), f"--duration-days={value}"]
    )
    assert rc == 2
    assert_clear(rc, stdout, err, "--duration-days")
    assert not out.exists()
    try:
        days = float(value)
    except ValueError:
        return
    if math.isfinite(days):  # the value given, in days (not converted to seconds)
        assert float(err.rsplit("got ", 1)[1].split()[0]) == days, err


@pytest.mark.parametrize(
    "value,words", [("-1", "must be > 0 days, got -1"), ("5000", "must be <= 3650 days")]
)
def test_run_duration_override_words(tmp_path, value, words):
    rc, _, err = run(
        ["run", str(SCENARIOS / "p1/electrospray.toml"), "-o", str(tmp_path / "o"), "--duration-days", value]
    )
    assert rc == 2 and f"--duration-days {words}" in err


def test_json_on_stdout_has_no_nan():
    from deorbit.cli_helpers import dumps

    text = dumps({"a": math.nan, "b": [1.0, math.inf, (2.0, -math.inf)], "c": {"d": 3}})
    assert strict_json(text) == {"a": None, "b": [1.0, None, [2.0, None]], "c": {"d": 3}}
