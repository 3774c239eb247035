"""Property-based, table-driven: every option of every `deorbit` command, enumerated from the parser
itself, so a new option (or command) is covered without a new test. A value given to an option that takes
a number, a choice or a text ends in exit status 0 or 2; with 2, one error line naming the option, nothing
on stdout and no traceback.

Each command runs from a cheap valid base command line (BASES); where the command would then start a long
computation, the computation is replaced by a stub (STUBS): what is tested is that every option is checked
before any work starts. A command with no base must be listed in EXCLUDED with the test that covers it."""

from __future__ import annotations

import argparse
import itertools
from pathlib import Path
from types import SimpleNamespace

import pytest
from conftest import SCENARIOS
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_bad_input_cli import NASTY, assert_clear, run


def _result_dir() -> str:
    """A small result directory (summary.json only) for `report` and `czml` to read."""
    import json
    import tempfile

    d = Path(tempfile.mkdtemp(prefix="deorbit-props-result-"))
    (d / "summary.json").write_text(json.dumps({"kind": "lifetime", "name": "props", "lifetime_days": 3.5}))
    return str(d)


RESULT = _result_dir()
LIFETIME_ARGS = ["--epoch", "2024-01-01T00:00:00Z", "--elements", "6778", "0.001", "51.6", "0", "0", "0",
                 "--mass-kg", "3", "--area-m2", "0.03", "--cd", "2.2", "--runs", "1", "--max-years", "1",
                 "--space-weather", "constant", "--f107", "150", "--f107a", "150", "--ap", "15", "--json",
                 "--quiet"]
FEW = settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                       HealthCheck.function_scoped_fixture])
OUT = "{out}"  # replaced by a fresh directory per example
P2 = str(SCENARIOS / "p2/targeting.toml")

BASES: dict[tuple[str, ...], list[str]] = {
    ("run",): ["run", str(SCENARIOS / "d3/deployer.toml"), "-o", OUT, "--no-plots", "--quiet"],
    ("propagate",): ["propagate", "--epoch", "2018-01-01T00:00:00Z", "--elements", "6778", "0.001", "51.6",
                     "0", "0", "0", "--duration-days", "0.001", "--json"],
    ("env", "field"): ["env", "field", "--lat-deg", "10", "--lon-deg", "20", "--alt-km", "400",
                       "--date", "2018-01-01", "--json"],
    ("env", "density"): ["env", "density", "--model", "us76", "--alt-km", "400", "--json"],
    ("floquet",): ["floquet", str(SCENARIOS / "p1/electrospray.toml"), "--wx-step-deg-s", "20", "--json",
                   "--quiet"],
    ("campaign", "run"): ["campaign", "run", str(SCENARIOS / "p1/montecarlo.toml"), "-o", OUT, "--quiet", "--no-plots"],
    ("campaign", "resume"): ["campaign", "resume", OUT, "--quiet", "--no-plots"],
    ("campaign", "summary"): ["campaign", "summary", OUT, "--json", "--no-plots"],
    ("guidance",): ["guidance", P2, "-o", OUT, "--no-plots", "--quiet"],
    ("power",): ["power", str(SCENARIOS / "d3/power_worst.toml"), "-o", OUT, "--json"],
    ("link",): ["link", str(SCENARIOS / "d3/link.toml"), "--no-passes", "--json"],
    ("thermal",): ["thermal", "--json"],
    ("mission",): ["mission", str(SCENARIOS / "d3/mission.toml"), "-o", OUT, "--no-plots", "--quiet", "--json"],
    ("lifetime",): ["lifetime", *LIFETIME_ARGS],
    ("hindcast",): ["hindcast", "--tle", str(SCENARIOS.parent / "data/tle/delfi-pq_51074.tle"), "--reentry-utc",
                    "2024-01-07T00:00:00Z", "--horizons-days", "3,1", "--runs", "1", "--max-years", "1",
                    "--space-weather", "constant", "--f107", "150", "--f107a", "150", "--ap", "15", "--json",
                    "--quiet"],
    ("compliance",): ["compliance", *LIFETIME_ARGS, "--no-plots"],
    ("report",): ["report", RESULT, "-o", OUT],
    ("czml",): ["czml", RESULT, "-o", OUT],
}
FLAG_BASES = {  # (command, option) -> a base of its own (the option needs another kind)
    (("run",), "--target-lat-deg"): ["run", P2, "-o", OUT, "--no-plots", "--quiet"],
    (("run",), "--target-lon-deg"): ["run", P2, "-o", OUT, "--no-plots", "--quiet"],
}
EXCLUDED = {  # command -> where its options are covered instead
    ("score",): "tests/unit/test_score.py (its inputs are result directories)",
    ("ground",): "tests/unit/test_ground_cli.py (the Yamcs ground station)",
    ("lifetime",): "tests/unit/test_lifetime_cli.py (its inputs are tracking-data files)",
    ("hindcast",): "tests/unit/test_lifetime_cli.py (its inputs are tracking-data files)",
    ("compliance",): "tests/unit/test_compliance_cli.py (its inputs are tracking-data files)",
    ("report",): "tests/unit/test_report.py (its input is a result directory)",
    ("czml",): "tests/unit/test_exchange.py (its input is a P2 result directory)",
}
BASE_REFUSAL = {  # command -> what its base ends with once every option has passed
    ("campaign", "resume"): "is not a campaign directory",
    ("campaign", "summary"): "is not a campaign directory",
    ("czml",): "a P2 result directory (kind 'p2')",
}
NOT_VALUES = {  # options that take no value, or a path/address whose handling is tested elsewhere
    "--help", "--json", "--quiet", "--no-plots", "--no-passes", "--serial", "--repair", "--ground",
    "--rpm-as-printed", "--watchdog", "--out", "--data-dir", "--url", "--ground-url", "--scheduler",
    "--cluster-opt", "--version",
}


def _fake_report(*args, **kwargs):
    return SimpleNamespace(runs=0, complete=True)


def _fake_simulate(scn):
    r, v = scn.orbit.state()
    return {"t_s": [0.0], "r_gcrf_m": [r], "v_gcrf_m_s": [v], "altitude_m": [1.0], "final_state": [*r, *v, 0.0],
            "reentry_time_s": None, "final_t_s": 0.0, "n_steps": 0, "n_evals": 0}, None


STUBS = {  # command -> (module, attribute, stand-in) for the work that follows the checks
    ("run",): [("deorbit.sims.registry", "SimKind.run", lambda self, *a, **k: {"stub": True}),
               ("deorbit.sims.p2.job", "run", lambda *a, **k: {"stub": True})],
    ("propagate",): [("deorbit.sims.orbit.job", "simulate", _fake_simulate)],
    ("campaign", "run"): [("deorbit.campaign", "run_campaign", _fake_report)],
    ("campaign", "resume"): [("deorbit.campaign", "resume_campaign", _fake_report)],
    ("campaign", "summary"): [("deorbit.campaign", "summarize", lambda *a, **k: {"stub": True})],
    ("guidance",): [("deorbit.sims.p2.job", "guidance", lambda *a, **k: {"stub": True})],
    ("power",): [("deorbit.analysis.power", "analyse", lambda scn: {}),
                 ("deorbit.analysis.power_report", "write_outputs", lambda *a, **k: {"stub": True}),
                 ("deorbit.analysis.power_report", "format_summary", lambda s: "stub")],
    ("mission",): [("deorbit.sims.mission.job", "run", lambda *a, **k: {"stub": True})],
    ("lifetime",): [("deorbit.lifetime.job", "predict_lifetime", lambda *a, **k: SimpleNamespace(summary={}))],
    ("hindcast",): [("deorbit.lifetime.hindcast", "hindcast", lambda *a, **k: {"rows": [], "stub": True})],
    ("compliance",): [("deorbit.compliance.job", "assess", lambda *a, **k: SimpleNamespace(summary={}))],
}


def _commands(parser: argparse.ArgumentParser, prefix: tuple = (), inherited: tuple = ()):
    """(command words, [actions]) of every leaf command, with the options of the commands above it."""
    own = tuple(a for a in parser._actions if a.option_strings)
    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not subs:
        yield prefix, [*inherited, *own]
        return
    for s in subs:
        for name, child in s.choices.items():
            yield from _commands(child, (*prefix, name), (*inherited, *(a for a in own if prefix)))


def _parser():
    from deorbit.cli import build_parser

    return build_parser(None)


COMMANDS = dict(_commands(_parser()))


def _excluded(command: tuple) -> bool:
    return any(command[: len(k)] == k for k in EXCLUDED)


def _value_options() -> list[tuple[tuple, str, str]]:
    """(command, option, what) of every option that takes a value: "number", "choice" or "text"."""
    out = []
    for command, actions in sorted(COMMANDS.items()):
        if _excluded(command):
            continue
        for a in actions:
            name = max(a.option_strings, key=len)
            if name in NOT_VALUES or a.nargs == 0:
                continue
            if a.choices:
                what = "choice"
            elif a.type is None or a.type is str:
                what = "text"
            else:
                what = "number"
            out.append((command, name, what))
    return out


OPTIONS = _value_options()


def test_every_command_has_a_base_or_is_covered_elsewhere():
    missing = [c for c in COMMANDS if c not in BASES and not _excluded(c)]
    assert not missing, f"give these commands a base command line in BASES (or EXCLUDED): {missing}"
    assert len(OPTIONS) > 40, OPTIONS


def test_every_option_is_known():
    """A new option that takes no value or a path must be listed in NOT_VALUES; every other option is
    fuzzed below (this test fails if the enumeration finds none of a command's value options)."""
    for command, actions in COMMANDS.items():
        if _excluded(command):
            continue
        for a in actions:
            name = max(a.option_strings, key=len)
            assert a.nargs == 0 or name in NOT_VALUES or any(o[:2] == (command, name) for o in OPTIONS), name


def _install_stubs(monkeypatch, command: tuple) -> None:
    import importlib

    for module, attr, fake in STUBS.get(command, ()):
        mod = importlib.import_module(module)
        owner, _, leaf = attr.rpartition(".")
        monkeypatch.setattr(getattr(mod, owner) if owner else mod, leaf, fake)


def _argv(command: tuple, option: str, values: list[str], out: Path) -> list[str]:
    base = FLAG_BASES.get((command, option), BASES[command])
    argv = [str(out) if a == OUT else a for a in base]
    for i, a in enumerate(argv):  # the base's own value of the option is replaced
        if a == option:
            nargs = next(x.nargs for x in COMMANDS[command] if option in x.option_strings)
            n = nargs if isinstance(nargs, int) else 1
            del argv[i : i + 1 + n]
            break
    if len(values) == 1:
        return [*argv, f"{option}={values[0]}"]
    return [*argv, option, *values]


def _nargs(command: tuple, option: str) -> int:
    nargs = next(x.nargs for x in COMMANDS[command] if option in x.option_strings)
    return nargs if isinstance(nargs, int) else 1


NUMBER_TEXT = st.one_of(
    NASTY,
    st.floats(allow_nan=False, allow_infinity=False).map(repr),
    st.integers(min_value=-(10**30), max_value=10**30).map(str),
    st.sampled_from(["0", "-0", "1e-300", "1e300", "-1", "0.5", "1", "2", "100", "65536"]),
)
ANY_TEXT = st.one_of(NASTY, st.text(max_size=30).filter(lambda t: not t.startswith("-")))
_counter = itertools.count()


@pytest.mark.parametrize("command,option,what", OPTIONS, ids=lambda x: " ".join(x) if isinstance(x, tuple) else x)
@FEW
@given(data=st.data())
def test_an_option_value_is_used_or_refused_naming_the_option(
    command, option, what, data, monkeypatch, tmp_path_factory
):
    _install_stubs(monkeypatch, command)
    n = _nargs(command, option)
    if what == "number":
        values = data.draw(st.lists(NUMBER_TEXT, min_size=n, max_size=n))
    else:
        values = data.draw(st.lists(ANY_TEXT, min_size=n, max_size=n))
    out = tmp_path_factory.mktemp("o") / f"out{next(_counter)}"
    if command[0] == "campaign" and command[1] != "run":
        out = SCENARIOS  # (a directory that is not a campaign: refused after the options are checked)
    rc, stdout, err = run(_argv(command, option, values, out))
    if rc == 2 and BASE_REFUSAL.get(command, "\0") in err:
        return  # the option passed its checks; the base's own directory was then refused
    assert_clear(rc, stdout, err, option)


@pytest.mark.parametrize(
    "argv,words",
    [
        (["env", "density", "--model", "us76", "--alt-km", "400", "--date", "garbage"], "--date"),
        (["env", "density", "--model", "us76", "--alt-km", "400", "--f107", "-5"], "--f107"),
        (["run", str(SCENARIOS / "d3/deployer.toml"), "-o", "{out}", "--duration-days", "2"],
         "--duration-days must be <= 1 days, got 2"),
        (["propagate", "--epoch", "2018-01-01T00:00:00Z", "--elements", "6778", "0.001", "51.6", "0", "0", "0",
          "--duration-days", "0.001", "--out", "{out}.parquet"], "--out"),
        (["floquet", str(SCENARIOS / "p1/electrospray.toml"), "--wx-step-deg-s", "0.0001"], "--wx-step-deg-s"),
    ],
)
def test_nonsense_is_refused(argv, words, tmp_path):
    rc, _, err = run([a.replace("{out}", str(tmp_path / "o")) for a in argv])
    assert rc == 2 and words in err and "Traceback" not in err, err
    assert not (tmp_path / "o").exists()


def test_a_timeout_is_not_called_a_write_failure():
    from deorbit.cli import _os_error_text

    assert _os_error_text(TimeoutError("timed out")).startswith("timed out")
    assert _os_error_text(OSError(28, "No space left on device", "x")).startswith("cannot write x")
