"""The start-up budget of the `deorbit` command, guarded by what gets imported (never by a timing).

`deorbit --version` and the one-shot environment queries must not pay for numpy, pydantic, matplotlib or
pyarrow; each check runs in a fresh interpreter so that nothing this test session imported leaks in.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

HEAVY = ("numpy", "pydantic", "matplotlib", "pyarrow")

# Runs the snippet, then prints which heavy top-level packages ended up in sys.modules.
_PROBE = """
import contextlib, io, json, sys
{snippet}
heavy = {heavy!r}
print(json.dumps(sorted(h for h in heavy if any(m == h or m.startswith(h + ".") for m in sys.modules))))
"""

_RUN_CLI = """
from deorbit.cli import main
with contextlib.redirect_stdout(io.StringIO()):
    try:
        rc = main({argv!r})
    except SystemExit as exc:  # --version exits through argparse
        rc = exc.code
assert rc in (0, None), rc
"""


def heavy_imported(snippet: str) -> list[str]:
    code = _PROBE.format(snippet=snippet, heavy=HEAVY)
    out = subprocess.run(
        [sys.executable, "-c", code], check=False, capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_import_cli_is_light():
    assert heavy_imported("import deorbit.cli") == []


@pytest.mark.parametrize(
    "argv",
    [
        ["--version"],
        ["env", "field", "--lat-deg", "45", "--lon-deg", "10", "--alt-km", "400", "--date", "2018-01-01"],
    ],
    ids=["version", "env-field"],
)
def test_quick_commands_are_light(argv):
    assert heavy_imported(_RUN_CLI.format(argv=argv)) == []


_COMMAND_MODULES = """
import contextlib, io, json, sys
from deorbit.cli import COMMANDS, main
with contextlib.redirect_stdout(io.StringIO()):
    try:
        main({argv!r})
    except SystemExit:
        pass
modules = sorted({{c.add.partition(":")[0] for c in COMMANDS}} - {{"deorbit.cli"}})
print(json.dumps([m for m in modules if m in sys.modules]))
"""


@pytest.mark.parametrize(
    ("argv", "expected"),
    [(["--help"], []), (["--version"], []), (["guidance", "--help"], ["deorbit.sims.p2.cli"])],
    ids=["help", "version", "guidance-help"],
)
def test_only_the_named_command_module_is_imported(argv, expected):
    """`deorbit --help` lists every command from the table without importing any command's module; a
    command imports its own module alone."""
    out = subprocess.run(
        [sys.executable, "-c", _COMMAND_MODULES.format(argv=argv)],
        check=False,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout.strip().splitlines()[-1]) == expected


def test_public_api_still_loads_on_use():
    # The lazy names resolve to the real objects, and using them does pull the heavy stack in,
    # which also shows that the probe above can see numpy and pydantic when they are imported.
    snippet = (
        "import deorbit\n"
        "from deorbit import DeorbitError, InputError, ScenarioError, __version__, load_scenario, propagate\n"
        "from deorbit.orbit import propagate as p\n"
        "from deorbit.scenario import load_scenario as ls\n"
        "assert propagate is p and load_scenario is ls and deorbit.propagate is p\n"
        "assert issubclass(ScenarioError, InputError) and issubclass(InputError, DeorbitError)\n"
        "assert set(deorbit.__all__) <= set(dir(deorbit))\n"
        "assert all(getattr(deorbit, name) is not None for name in deorbit.__all__)\n"
        "assert isinstance(__version__, str) and __version__\n"
    )
    assert {"numpy", "pydantic"} <= set(heavy_imported(snippet))


def test_unknown_attribute_is_an_attribute_error():
    import deorbit

    with pytest.raises(AttributeError, match="no_such_name"):
        deorbit.no_such_name  # noqa: B018


_P1_RUN = """
import contextlib, io, pathlib, sys, tempfile
from deorbit.cli import main
out = pathlib.Path(tempfile.mkdtemp()) / "out"
with contextlib.redirect_stdout(io.StringIO()):
    rc = main(["run", {scenario!r}, "-o", str(out), "--no-plots", "--quiet", "--duration-days", "0.01"])
assert rc in (0, None), rc
assert (out / "timeseries.parquet").exists()
from deorbit.cli import COMMANDS
from deorbit.sims.registry import BUILTIN_KINDS
kinds = sorted(m for m in sys.modules if m in BUILTIN_KINDS)
commands = sorted({{c.add.partition(":")[0] for c in COMMANDS}} - {{"deorbit.cli"}})
assert not [m for m in commands if m in sys.modules], [m for m in commands if m in sys.modules]
print(json.dumps(kinds))
"""


def test_a_p1_run_without_plots_imports_no_numpy_no_pyarrow_and_no_other_kind():
    """The work around a run's computation (benchmarks/overhead.py): no matplotlib without plots, no
    numpy and no pyarrow (the series stay in the native `Columns`, the output columns are derived there
    and the native writer writes the Parquet table), no pandas, only the run's own simulation kind and
    no other command's module."""
    from pathlib import Path

    scenario = str(Path(__file__).resolve().parents[2] / "scenarios" / "p1" / "electrospray.toml")
    code = _PROBE.format(snippet=_P1_RUN.format(scenario=scenario), heavy=(*HEAVY, "pandas"))
    out = subprocess.run(
        [sys.executable, "-c", code], check=False, capture_output=True, text=True, timeout=300
    )
    assert out.returncode == 0, out.stderr
    kinds, heavy = (json.loads(line) for line in out.stdout.strip().splitlines()[-2:])
    assert heavy == ["pydantic"]
    assert kinds == ["deorbit.sims.p1"]


def test_a_p1_run_with_plots_or_csv_still_loads_numpy():
    """The probe sees numpy where the run does need it (plots, CSV): the light path above is not an
    accident of the probe."""
    from pathlib import Path

    scenario = str(Path(__file__).resolve().parents[2] / "scenarios" / "p1" / "electrospray.toml")
    snippet = _P1_RUN.format(scenario=scenario).replace('"--no-plots", ', '"--format", "csv", ')
    snippet = snippet.replace("timeseries.parquet", "timeseries.csv")
    code = _PROBE.format(snippet=snippet, heavy=HEAVY)
    out = subprocess.run(
        [sys.executable, "-c", code], check=False, capture_output=True, text=True, timeout=300
    )
    assert out.returncode == 0, out.stderr
    heavy = json.loads(out.stdout.strip().splitlines()[-1])
    assert {"numpy", "matplotlib"} <= set(heavy) and "pyarrow" not in heavy
