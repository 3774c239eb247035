"""The `deorbit` command line, assembled from the commands of the kinds and analyses.

Each command lives with what it runs (``deorbit.sims.<kind>.cli``, ``deorbit.analysis.cli``,
``deorbit.lifetime.cli``, ...) and is listed once in :data:`COMMANDS`; what the commands share is in
:mod:`deorbit.cli_helpers`. Errors a user can cause print one line (or a short list) on stderr and exit with
status 2; no traceback, no partial output file.
"""

from __future__ import annotations

# Start-up budget: this module and `deorbit/__init__.py` import only the standard library and the native
# core at the top; numpy, pydantic, plots and the simulation modules are imported inside the command that
# needs them, and a command's module only when that command is named (tests/unit/test_startup_imports.py
# guards this; benchmarks/startup.py measures it).
import argparse
import contextlib
import importlib
import json
import math
import os
import sys
from collections.abc import Sequence
from typing import NamedTuple

from deorbit.cli_helpers import (
    EXIT_INTERNAL,
    EXIT_INTERRUPTED,
    EXIT_USAGE,
    Parser,
    add_duration_arg,
    add_target_args,
    dumps,
    finite_float,
    json_safe,
    overrides,
)


class Command(NamedTuple):
    """One `deorbit` sub-command: its name, its one-line help (shown by `deorbit -h` without importing the
    command's module) and ``"module:function"`` of the function that adds its arguments and handler to the
    sub-parser it is given."""

    name: str
    help: str
    add: str


COMMANDS: tuple[Command, ...] = (
    Command("run", "run a scenario file of any simulation kind (its `kind` field)", "deorbit.cli:add_run"),
    Command("propagate", "propagate an orbit without a scenario file", "deorbit.sims.orbit.cli:add_propagate"),
    Command("env", "query environment models", "deorbit.cli:add_env"),
    Command(
        "floquet",
        "Floquet stability of the P1 field tracker (reduced periodic model)",
        "deorbit.analysis.cli:add_floquet",
    ),
    Command("campaign", "Monte Carlo campaigns (local processes or Dask)", "deorbit.campaign.cli:add_campaign"),
    Command(
        "guidance",
        "p2: the re-entry targeting guidance alone (C_b profile, no closed loop)",
        "deorbit.sims.p2.cli:add_guidance",
    ),
    Command(
        "power",
        "D3: solar generation per panel, eclipse and battery charge over a day",
        "deorbit.analysis.cli:add_power",
    ),
    Command(
        "link",
        "D3: UHF downlink budget and contact windows over a ground station",
        "deorbit.analysis.cli:add_link",
    ),
    Command(
        "thermal",
        "D3: equilibrium temperatures of the booms (hot and cold cases)",
        "deorbit.analysis.cli:add_thermal",
    ),
    Command(
        "score", "D3: mission success score (Fig 22 rules) of result directories", "deorbit.analysis.cli:add_score"
    ),
    Command(
        "ground",
        "the Yamcs ground station: start it, send telecommands, read telemetry",
        "deorbit.ground.cli:add_ground",
    ),
    Command(
        "mission",
        "the D3 mission, ISS deployment to re-entry, flight software in the loop",
        "deorbit.sims.mission.cli:add_mission",
    ),
    Command(
        "lifetime",
        "orbital lifetime and re-entry window from tracking data (TLE/OMM)",
        "deorbit.lifetime.cli:add_lifetime",
    ),
    Command(
        "hindcast",
        "predictions cut at horizons before a known re-entry, and their errors",
        "deorbit.lifetime.cli:add_hindcast",
    ),
    Command(
        "report",
        "one self-contained HTML report of a result or campaign directory",
        "deorbit.report.cli:add_report",
    ),
    Command(
        "compliance",
        "disposal rules (FCC 5 y, ESA 5 y at 0.9, IADC/ISO 25 y): verdicts, probabilities, margins; RDM, OEM, "
        "CZML and an HTML report",
        "deorbit.compliance.cli:add_compliance",
    ),
    Command(
        "czml",
        "CZML (Cesium) of a P2 result directory: flown track, guidance, target",
        "deorbit.exchange.cli:add_czml",
    ),
)
"""The `deorbit` sub-commands, in the order `deorbit -h` lists them."""


class _VersionAction(argparse.Action):
    """`--version`: prints `deorbit X.Y.Z` (argparse's own version action wraps it with textwrap)."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, help=None):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        from deorbit import __version__

        print(f"deorbit {__version__}")
        parser.exit()


def _command_word(argv: Sequence[str]) -> str | None:
    """The sub-command named in argv (the top-level parser has no option that takes a value)."""
    for i, arg in enumerate(argv):
        if arg == "--":
            return argv[i + 1] if i + 1 < len(argv) else None
        if not arg.startswith("-"):
            return arg
    return None


def _hook(path: str):
    module, _, name = path.partition(":")
    return getattr(importlib.import_module(module), name)


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The `deorbit` parser. Given the command line `argv`, only the sub-command it names is built in full
    (its module imported; the others are listed by name and help), which keeps start-up cheap; without
    it, all of them."""
    parser = Parser(prog="deorbit", description="CubeSat end-of-life GNC toolkit")
    parser.add_argument("--version", action=_VersionAction, help="show program's version number and exit")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    wanted = None if argv is None else _command_word(argv)
    for command in COMMANDS:
        if argv is None or command.name == wanted:
            _hook(command.add)(sub.add_parser(command.name, help=command.help))
        else:
            sub.add_parser(command.name, help=command.help, add_help=False)
    return parser


def add_run(p) -> None:
    p.add_argument("scenario", help="scenario TOML file")
    p.add_argument("-o", "--out", required=True, help="output directory")
    p.add_argument("--format", choices=["parquet", "csv"], help="time-series format (default: scenario's)")
    p.add_argument("--no-plots", action="store_true", help="skip the plots")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_duration_arg(p)
    add_target_args(p)
    p.set_defaults(func=_cmd_run)


def _cmd_run(args) -> int:
    from pathlib import Path

    from deorbit.runner import run_scenario_file

    summary = run_scenario_file(
        args.scenario,
        Path(args.out),
        fmt=args.format,
        plots=not args.no_plots,
        progress=not args.quiet,
        overrides=overrides(args),
    )
    print(dumps(summary))
    if summary.get("interrupted"):  # a mission stopped by Ctrl-C wrote what it had simulated
        print("deorbit: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    return 0


def add_env(p) -> None:
    from deorbit.schema import tags

    esub = p.add_subparsers(dest="env_cmd", required=True, parser_class=Parser)
    f = esub.add_parser("field", help="geomagnetic field at a geodetic point")
    f.add_argument("--lat-deg", type=finite_float, required=True)
    f.add_argument("--lon-deg", type=finite_float, required=True)
    f.add_argument("--alt-km", type=finite_float, required=True)
    f.add_argument("--date", required=True, help="ISO UTC date/time")
    f.add_argument("--model", default="igrf14", choices=tags("magnetic_field"))
    f.add_argument("--json", action="store_true")
    f.set_defaults(func=_cmd_field)
    d = esub.add_parser("density", help="total mass density")
    d.add_argument("--model", required=True, choices=tags("atmosphere", exclude=("none",)))
    d.add_argument("--alt-km", type=finite_float, required=True)
    d.add_argument("--lat-deg", type=finite_float, default=0.0)
    d.add_argument("--lon-deg", type=finite_float, default=0.0)
    d.add_argument("--date", default="2018-01-01T00:00:00Z")
    d.add_argument("--f107", type=finite_float)
    d.add_argument("--f107a", type=finite_float)
    d.add_argument("--ap", type=finite_float)
    d.add_argument("--json", action="store_true")
    d.set_defaults(func=_cmd_density)


def _cmd_field(args) -> int:
    from deorbit import _native

    _check_env_args(args)

    n, e, d = _native.field_ned_nT(args.model, args.date, args.lat_deg, args.lon_deg, args.alt_km)
    out = {
        "model": args.model,
        "north_nT": n,
        "east_nT": e,
        "down_nT": d,
        "total_nT": math.sqrt(n * n + e * e + d * d),
    }
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print(f"{args.model}: N {n:.1f} nT  E {e:.1f} nT  D {d:.1f} nT  |B| {out['total_nT']:.1f} nT")
    return 0


def _check_env_args(args) -> None:
    """The date and the indices of `env density` / `env field` checked whatever the model reads (a model
    that ignores them must not accept nonsense): the date as an ISO epoch, the indices in the core's
    ranges."""
    from deorbit import _native
    from deorbit.errors import InputError
    from deorbit.schema import limits

    try:
        _native.check_epoch(args.date)
    except InputError as exc:
        raise InputError(f"invalid --date: {str(exc).removeprefix('invalid epoch: ')}") from None
    for name in ("f107", "f107a", "ap"):
        value = getattr(args, name, None)
        if value is None:
            continue
        lo, hi, _lo_open, _hi_open, _unit = limits()[f"environment.{name}"]
        if not lo <= value <= hi:
            raise InputError(f"--{name} must be >= {lo:g} and <= {hi:g}, got {value:g}")


def _cmd_density(args) -> int:
    from deorbit import _native

    _check_env_args(args)

    rho = _native.density_kg_m3(
        args.model, args.alt_km, args.lat_deg, args.lon_deg, args.date, args.f107, args.f107a, args.ap
    )
    if args.json:
        print(json.dumps({"model": args.model, "alt_km": args.alt_km, "density_kg_m3": rho}, indent=2))
    else:
        print(f"{args.model}: {rho:.6e} kg/m^3 at {args.alt_km} km")
    return 0


def crash_log_dir() -> str:
    """Where the traceback of an unexpected error is written: ``$XDG_STATE_HOME/deorbit`` (default
    ``~/.local/state/deorbit``)."""
    state = os.environ.get("XDG_STATE_HOME") or os.path.join(os.path.expanduser("~"), ".local", "state")
    return os.path.join(state, "deorbit")


def _write_crash_log(argv: Sequence[str]) -> str | None:
    """Writes the current exception's traceback to a new log file; returns its path (None if none of
    the candidate folders is writable)."""
    import tempfile
    import time
    import traceback

    from deorbit import __version__

    text = (
        f"deorbit {__version__}, python {sys.version.split()[0]}, {time.strftime('%Y-%m-%dT%H:%M:%S%z')}\n"
        f"argv: {list(argv)!r}\n\n{traceback.format_exc()}"
    )
    name = f"crash-{time.strftime('%Y%m%d-%H%M%S')}-{os.getpid()}.log"
    for folder in (crash_log_dir(), os.path.join(tempfile.gettempdir(), "deorbit")):
        try:
            os.makedirs(folder, exist_ok=True)
            path = os.path.join(folder, name)
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
            return path
        except OSError:
            continue
    return None


def _os_error_text(exc: OSError) -> str:
    """An operating-system error in words that say what failed: a time-out or a refused connection is
    not a write."""
    where = f" {exc.filename}" if exc.filename else ""
    reason = exc.strerror or str(exc) or type(exc).__name__
    if isinstance(exc, TimeoutError):
        return f"timed out{where}: no answer in time ({reason})"
    if isinstance(exc, ConnectionError):
        return f"connection failed{where}: {reason}"
    return f"cannot write{where}: {reason}"


def _one_line(text: str, limit: int = 300) -> str:
    line = " ".join(str(text).split())
    return line if len(line) <= limit else line[: limit - 3] + "..."


def _run(argv: list[str]) -> int:
    from deorbit.errors import DeorbitError

    parser = build_parser(argv)
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except DeorbitError as exc:
        print(f"deorbit: error: {exc}", file=sys.stderr)
        return EXIT_USAGE


def main(argv: Sequence[str] | None = None) -> int:
    """The `deorbit` command: 0 on success, 2 for an error the user can fix (one message on stderr),
    130 after Ctrl-C, 1 for an unexpected error (one line on stderr; the traceback goes to a log file)."""
    import warnings

    def _show(message, category, filename, lineno, file=None, line=None):  # one clean line, no source echo
        print(f"deorbit: warning: {message}", file=sys.stderr)

    warnings.showwarning = _show
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        return _run(argv)
    except KeyboardInterrupt:
        print("deorbit: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # the reader of stdout went away (`deorbit ... | head`)
        with contextlib.suppress(OSError):
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        return EXIT_INTERNAL
    except OSError as exc:  # a file system refusal met while writing (disk full, permissions changed)
        print(f"deorbit: error: {_os_error_text(exc)}", file=sys.stderr)
        return EXIT_USAGE
    except MemoryError:
        print(
            "deorbit: error: out of memory (try a shorter run or a longer sample interval)", file=sys.stderr
        )
        return EXIT_INTERNAL
    except Exception as exc:  # noqa: BLE001 (the one top-level guard: no traceback reaches the user)
        log = _write_crash_log(argv)
        where = f"the traceback is in {log}" if log else "no log file could be written"
        print(
            f"deorbit: internal error: {type(exc).__name__}: {_one_line(exc)} ({where}; please report it)",
            file=sys.stderr,
        )
        return EXIT_INTERNAL


__all__ = [
    "COMMANDS",
    "EXIT_INTERNAL",
    "EXIT_INTERRUPTED",
    "EXIT_USAGE",
    "Command",
    "build_parser",
    "finite_float",
    "json_safe",
    "main",
]


if __name__ == "__main__":
    sys.exit(main())

