"""What the `deorbit` sub-commands share, in one place: the parser class, the exit statuses, the argparse
types, the JSON dump of a summary, the Monte Carlo backend options and the scenario overrides
(``--duration-days``, ``--target-lat-deg``/``--target-lon-deg``).

Each kind and analysis owns its sub-command (its ``cli`` module: the arguments and the handler), and
:mod:`deorbit.cli` assembles them from its command table. The command modules import this module, never
:mod:`deorbit.cli` or each other, so there is no import cycle.

Standard library only at the top: the parser is built at every start of `deorbit`.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Callable
from typing import Any

EXIT_USAGE = 2
"""An error the user can fix (one message on stderr)."""
EXIT_INTERNAL = 1
"""An unexpected error (the traceback goes to a log file)."""
EXIT_INTERRUPTED = 130
"""Stopped by Ctrl-C."""
DEFAULT_TERMINAL_COLUMNS = 80
_terminal_columns_cache: list[int] = []


def terminal_columns() -> int:
    """Terminal width as `shutil.get_terminal_size` finds it, without importing shutil (bz2, lzma, ...)."""
    if not _terminal_columns_cache:
        columns = 0
        try:
            columns = int(os.environ.get("COLUMNS", "0"))
        except ValueError:
            pass
        if columns <= 0:
            try:
                columns = os.get_terminal_size(sys.__stdout__.fileno()).columns
            except (AttributeError, ValueError, OSError):
                columns = DEFAULT_TERMINAL_COLUMNS
        _terminal_columns_cache.append(columns if columns > 0 else DEFAULT_TERMINAL_COLUMNS)
    return _terminal_columns_cache[0]


class Formatter(argparse.HelpFormatter):
    """argparse's formatter with the width found once (argparse asks for it at every add_argument)."""

    def __init__(self, prog: str, indent_increment: int = 2, max_help_position: int = 24, width=None):
        if width is None:
            width = terminal_columns() - 2  # (the margin argparse leaves)
        super().__init__(prog, indent_increment, max_help_position, width)


class Parser(argparse.ArgumentParser):
    """The parser of `deorbit` and of every sub-command: argparse's own errors exit 2 with the usage."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", Formatter)
        super().__init__(*args, **kwargs)

    def _get_values(self, action, arg_strings):
        # `--opt=--`: argparse (3.11) drops the "--" and hands the option an empty list
        if action.nargs is None and action.option_strings and arg_strings == ["--"]:
            self.error(f"argument {'/'.join(action.option_strings)}: expected one argument")
        return super()._get_values(action, arg_strings)

    def error(self, message: str) -> None:  # argparse's own errors: exit 2 with usage
        self.print_usage(sys.stderr)
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def finite_float(text: str) -> float:
    """argparse type of every numeric option: a finite number (``nan``, ``inf`` are refused)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return value


def port(text: str) -> int:
    """argparse type of a UDP/TCP port number."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer, got {text!r}") from None
    if not 1 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"must be a port number in [1, 65535], got {value}")
    return value


def json_safe(x):
    """``x`` with every non-finite float as None (JSON has no NaN or infinity), tuples as lists."""
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, dict):
        return {k: json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [json_safe(v) for v in x]
    return x


def json_default(x):
    """``json.dumps`` fallback: numpy scalars as numbers, anything else as its text."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    try:  # numpy scalars
        return json_safe(x.item())
    except (AttributeError, ValueError, TypeError):
        return str(x)


def dumps(x, indent: int | None = 2) -> str:
    """A summary as strict JSON (non-finite numbers as null)."""
    return json.dumps(json_safe(x), indent=indent, default=json_default, allow_nan=False)


def print_summary(summary: dict[str, Any], as_json: bool, text: str) -> None:
    """The summary as JSON (``--json``) or as its text."""
    print(dumps(summary) if as_json else text)


def with_outputs(out_dir: str | None, compute: Callable[[], Any], write: Callable[[Any, Any], None]):
    """``compute()``; with ``-o DIR`` its files written by ``write(result, stage)`` into DIR as a whole (the
    directory checked before computing)."""
    if not out_dir:
        return compute()
    from deorbit._io import staged_output_dir

    with staged_output_dir(out_dir, "-o/--out") as stage:
        result = compute()
        write(result, stage)
    return result


def add_backend_args(p) -> None:
    """The Monte Carlo backend options (`campaign run`/`resume`, `lifetime`, `hindcast`, `compliance`)."""
    p.add_argument(
        "--workers", type=int, help="local worker processes, 1 to 4 per CPU core (default: all cores)"
    )
    p.add_argument("--serial", action="store_true", help="run in this process (debugging)")
    p.add_argument("--scheduler", help="address of an existing Dask scheduler, e.g. tcp://10.0.0.5:8786")
    p.add_argument("--cluster", choices=["slurm", "pbs"], help="start a Dask cluster through dask-jobqueue")
    p.add_argument(
        "--cluster-opt",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="dask-jobqueue option (cores, memory, walltime, queue, account, jobs, ...); repeatable",
    )
    p.add_argument("--chunk-size", type=int, help="runs per persisted chunk, 1 to 10000 (default: automatic)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def backend_kwargs(args) -> dict:
    """The backend options of :func:`add_backend_args`, checked (option named, allowed range) before any
    file is read or written."""
    from deorbit.campaign import CampaignError
    from deorbit.campaign.backends import check_workers
    from deorbit.campaign.engine import check_chunk_size
    from deorbit.errors import InputError

    opts: dict = {}
    for item in args.cluster_opt:
        if "=" not in item or not item.split("=", 1)[0].strip():
            raise InputError(f"invalid --cluster-opt {item!r}: expected KEY=VALUE")
        k, v = item.split("=", 1)
        opts[k.strip()] = int(v) if v.strip().isdecimal() else v.strip()
    for check, name, value in (
        (check_workers, "--workers", args.workers),
        (check_chunk_size, "--chunk-size", args.chunk_size),
    ):
        try:
            check(value, name)
        except CampaignError as exc:
            raise InputError(f"invalid {name}: {str(exc).removeprefix(name + ' ')}") from None
    if args.scheduler is not None and not args.scheduler.strip():
        raise InputError("invalid --scheduler: give an address such as tcp://10.0.0.5:8786")
    backend = "serial" if args.serial else ("dask" if (args.scheduler or args.cluster) else "local")
    return {
        "backend": backend,
        "workers": args.workers,
        "scheduler": args.scheduler,
        "cluster": args.cluster,
        "cluster_options": opts or None,
        "progress": not args.quiet,
        "chunk_size": args.chunk_size,
    }


def add_duration_arg(p, help: str = "override the scenario's duration") -> None:
    """``--duration-days``: the scenario's duration, in days whatever field and unit its kind keeps it in
    (:func:`deorbit.sims.overrides.with_overrides`)."""
    p.add_argument("--duration-days", type=finite_float, help=help)


def add_target_args(p) -> None:
    """``--target-lat-deg``/``--target-lon-deg``: the scenario's re-entry target, for the kinds that have
    one (:func:`deorbit.sims.overrides.with_overrides`)."""
    p.add_argument(
        "--target-lat-deg", type=finite_float, help="override the target's geodetic latitude (a kind with a target)"
    )
    p.add_argument("--target-lon-deg", type=finite_float, help="override the target's longitude (a kind with a target)")


ELEMENT_FIELDS = ("semi_major_axis_km", "eccentricity", "inclination_deg", "raan_deg", "argp_deg", "true_anomaly_deg")
"""The scenario's orbit fields that ``--elements`` gives, in its order."""
ELEMENT_METAVARS = ("A_KM", "E", "I_DEG", "RAAN_DEG", "ARGP_DEG", "TA_DEG")
ELEMENT_FLAGS = {f"orbit.{field}": f"--elements {meta}" for field, meta in zip(ELEMENT_FIELDS, ELEMENT_METAVARS)}
"""The scenario fields that ``--elements`` sets, by the part of the flag an error names (the ``orbit`` table
as a whole, "--elements", each command places among its own flags: the first prefix that matches wins)."""


def add_elements_arg(p, help: str | None = None) -> None:
    """``--elements A_KM E I_DEG RAAN_DEG ARGP_DEG TA_DEG``: osculating GCRF elements (`propagate`,
    `lifetime`, `compliance`); :func:`elements_orbit` makes them the scenario's orbit."""
    p.add_argument("--elements", nargs=6, type=finite_float, metavar=ELEMENT_METAVARS, help=help)


def elements_orbit(values) -> dict[str, float]:
    """The scenario's ``orbit`` table of the six ``--elements`` values."""
    return dict(zip(ELEMENT_FIELDS, values, strict=True))


def overrides(args) -> dict[str, float]:
    """The scenario overrides given on the command line (:data:`deorbit.sims.overrides.OVERRIDE_FLAGS`
    names), without those not given."""
    names = ("duration_days", "target_lat_deg", "target_lon_deg")
    return {n: getattr(args, n) for n in names if getattr(args, n, None) is not None}


__all__ = [
    "ELEMENT_FIELDS",
    "ELEMENT_FLAGS",
    "ELEMENT_METAVARS",
    "EXIT_INTERNAL",
    "EXIT_INTERRUPTED",
    "EXIT_USAGE",
    "Formatter",
    "Parser",
    "add_backend_args",
    "add_duration_arg",
    "add_elements_arg",
    "add_target_args",
    "backend_kwargs",
    "dumps",
    "elements_orbit",
    "finite_float",
    "json_default",
    "json_safe",
    "overrides",
    "port",
    "print_summary",
    "terminal_columns",
    "with_outputs",
]
