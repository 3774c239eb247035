"""The `deorbit` command line.

Errors a user can cause print one line (or a short list) on stderr and exit with status 2; no
traceback, no partial output file.
"""

from __future__ import annotations

# Start-up budget: this module and `deorbit/__init__.py` import only the standard library and the native
# core at the top; numpy, pydantic, plots and the simulation modules are imported inside the command that
# needs them (tests/unit/test_startup_imports.py guards this; benchmarks/startup.py measures it).
import argparse
import contextlib
import json
import math
import os
import sys
from collections.abc import Sequence

EXIT_USAGE = 2
DEFAULT_TERMINAL_COLUMNS = 80
_terminal_columns_cache: list[int] = []


def _terminal_columns() -> int:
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


class _Formatter(argparse.HelpFormatter):
    """argparse's formatter with the width found once (argparse asks for it at every add_argument)."""

    def __init__(self, prog: str, indent_increment: int = 2, max_help_position: int = 24, width=None):
        if width is None:
            width = _terminal_columns() - 2  # (the margin argparse leaves)
        super().__init__(prog, indent_increment, max_help_position, width)


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _Formatter)
        super().__init__(*args, **kwargs)

    def _get_values(self, action, arg_strings):
        # `--opt=--`: argparse (3.11) drops the "--" and hands the option an empty list
        if action.nargs is None and action.option_strings and arg_strings == ["--"]:
            self.error(f"argument {'/'.join(action.option_strings)}: expected one argument")
        return super()._get_values(action, arg_strings)

    def error(self, message: str) -> None:  # argparse's own errors: exit 2 with usage
        self.print_usage(sys.stderr)
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


class _VersionAction(argparse.Action):
    """`--version`: prints `deorbit X.Y.Z` (argparse's own version action wraps it with textwrap)."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, help=None):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        from deorbit import __version__

        print(f"deorbit {__version__}")
        parser.exit()


class _Ignored:
    """Accepts and drops every parser-building call made for a command that is only listed."""

    def __getattr__(self, name: str):
        return self._ignore

    def _ignore(self, *args, **kwargs):
        return self


class _OnlyCommand:
    """Stands in for the sub-command action while the parser is built: the command named on the command
    line gets its arguments; the others get only their name and help (enough for `deorbit -h` and for
    the "invalid choice" message), because argparse never parses their arguments."""

    def __init__(self, sub, wanted: str | None):
        self._sub, self._wanted = sub, wanted

    def add_parser(self, name: str, **kwargs):
        if self._wanted is not None and self._wanted in (name, *kwargs.get("aliases", ())):
            return self._sub.add_parser(name, **kwargs)
        listed = {k: kwargs[k] for k in ("help", "aliases") if k in kwargs}
        self._sub.add_parser(name, add_help=False, **listed)
        return _Ignored()

    def __getattr__(self, name: str):  # anything else: the real sub-command action
        return getattr(self._sub, name)


def _command_word(argv: Sequence[str]) -> str | None:
    """The sub-command named in argv (the top-level parser has no option that takes a value)."""
    for i, arg in enumerate(argv):
        if arg == "--":
            return argv[i + 1] if i + 1 < len(argv) else None
        if not arg.startswith("-"):
            return arg
    return None


def finite_float(text: str) -> float:
    """argparse type of every numeric option: a finite number (``nan``, ``inf`` are refused)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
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


def _dumps(x, indent: int | None = 2) -> str:
    return json.dumps(json_safe(x), indent=indent, default=_json_default, allow_nan=False)


def _add_run(sub) -> None:
    p = sub.add_parser("run", help="run a scenario file of any simulation kind (its `kind` field)")
    p.add_argument("scenario", help="scenario TOML file")
    p.add_argument("-o", "--out", required=True, help="output directory")
    p.add_argument("--format", choices=["parquet", "csv"], help="time-series format (default: scenario's)")
    p.add_argument("--no-plots", action="store_true", help="skip the plots")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--duration-days", type=finite_float, help="override the scenario's duration")
    _add_target_args(p)
    p.set_defaults(func=_cmd_run)


def _add_target_args(p) -> None:
    p.add_argument("--target-lat-deg", type=finite_float, help="p2: override the target's geodetic latitude")
    p.add_argument("--target-lon-deg", type=finite_float, help="p2: override the target's longitude")


def _target_overrides(args) -> dict:
    return {"target_lat_deg": args.target_lat_deg, "target_lon_deg": args.target_lon_deg}


def _load_p2(path: str, purpose: str, args):
    """The p2 scenario at ``path`` with the command line's target overrides, validated like the file."""
    from deorbit.scenario import load_scenario
    from deorbit.sims.overrides import with_overrides

    scn = load_scenario(path, kinds=("p2",), purpose=purpose)
    return with_overrides(scn, _target_overrides(args), source=path)


def _cmd_run(args) -> int:
    from pathlib import Path

    from deorbit.runner import run_scenario_file

    summary = run_scenario_file(
        args.scenario,
        Path(args.out),
        fmt=args.format,
        plots=not args.no_plots,
        progress=not args.quiet,
        duration_days=args.duration_days,
        overrides=_target_overrides(args),
    )
    print(_dumps(summary))
    if summary.get("interrupted"):  # a mission stopped by Ctrl-C wrote what it had simulated
        print("deorbit: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    return 0


def _add_guidance(sub) -> None:
    p = sub.add_parser(
        "guidance", help="p2: the re-entry targeting guidance alone (C_b profile, no closed loop)"
    )
    p.add_argument("scenario", help="a p2 scenario TOML file")
    p.add_argument("-o", "--out", required=True, help="output directory")
    p.add_argument("--no-plots", action="store_true", help="skip the plots")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    _add_target_args(p)
    p.set_defaults(func=_cmd_guidance)


def _cmd_guidance(args) -> int:
    from pathlib import Path

    from deorbit._io import staged_output_dir
    from deorbit.sims.p2.job import guidance

    scn = _load_p2(args.scenario, "guidance", args)
    with staged_output_dir(args.out) as stage:
        summary = guidance(
            scn,
            stage,
            base_dir=str(Path(args.scenario).resolve().parent),
            plots=not args.no_plots,
            progress=not args.quiet,
        )
    print(_dumps(summary))
    return 0


def _json_default(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    try:  # numpy scalars
        return json_safe(x.item())
    except (AttributeError, ValueError, TypeError):
        return str(x)


def _add_propagate(sub) -> None:
    from deorbit.schema import tags

    p = sub.add_parser("propagate", help="propagate an orbit without a scenario file")
    p.add_argument("--epoch", required=True, help="ISO UTC epoch, e.g. 2018-01-01T00:00:00Z")
    p.add_argument("--r-gcrf-m", nargs=3, type=finite_float, metavar=("X", "Y", "Z"))
    p.add_argument("--v-gcrf-m-s", nargs=3, type=finite_float, metavar=("VX", "VY", "VZ"))
    p.add_argument(
        "--elements",
        nargs=6,
        type=finite_float,
        metavar=("A_KM", "E", "I_DEG", "RAAN_DEG", "ARGP_DEG", "TA_DEG"),
    )
    p.add_argument("--duration-days", type=finite_float, required=True)
    p.add_argument("--gravity", choices=tags("gravity"), default="j2")
    p.add_argument("--atmosphere", choices=tags("atmosphere"), default="none")
    p.add_argument("--f107", type=finite_float)
    p.add_argument("--f107a", type=finite_float)
    p.add_argument("--ap", type=finite_float)
    p.add_argument("--cd", type=finite_float, default=2.2)
    p.add_argument("--area-m2", type=finite_float, default=0.0)
    p.add_argument("--mass-kg", type=finite_float, default=1.0)
    p.add_argument("--stop-altitude-km", type=finite_float)
    p.add_argument("--step-s", type=finite_float, default=60.0, help="output sampling interval")
    p.add_argument("--rtol", type=finite_float, default=1e-10)
    p.add_argument("--out", help="CSV file for the sampled trajectory")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=_cmd_propagate)


_PROPAGATE_FLAGS = {
    "epoch": "--epoch",
    "orbit.semi_major_axis_km": "--elements A_KM",
    "orbit.eccentricity": "--elements E",
    "orbit.inclination_deg": "--elements I_DEG",
    "orbit.raan_deg": "--elements RAAN_DEG",
    "orbit.argp_deg": "--elements ARGP_DEG",
    "orbit.true_anomaly_deg": "--elements TA_DEG",
    "orbit.r_gcrf_m": "--r-gcrf-m",
    "orbit.v_gcrf_m_s": "--v-gcrf-m-s",
    "orbit": "--elements",
    "spacecraft.mass_kg": "--mass-kg",
    "spacecraft.cd": "--cd",
    "spacecraft.area_m2": "--area-m2",
    "environment.f107": "--f107",
    "environment.f107a": "--f107a",
    "environment.ap": "--ap",
    "propagation.duration_days": "--duration-days",
    "propagation.stop_altitude_km": "--stop-altitude-km",
    "propagation.rtol": "--rtol",
    "output.sample_interval_s": "--step-s",
}
"""Where each field of the orbit scenario that `propagate` builds comes from on its command line."""


def _propagate_scenario(args):
    """The `propagate` arguments as an orbit scenario, validated like a scenario file (the messages name
    the flags)."""
    from pydantic import ValidationError

    from deorbit.errors import InputError
    from deorbit.scenario import flag_errors, format_errors
    from deorbit.sims.orbit.scenario import OrbitScenario

    if args.elements is not None:
        if args.r_gcrf_m is not None or args.v_gcrf_m_s is not None:
            raise InputError(
                "invalid --elements: give either --elements or --r-gcrf-m/--v-gcrf-m-s, not both"
            )
        a_km, e, i, raan, argp, ta = args.elements
        orbit = {
            "semi_major_axis_km": a_km,
            "eccentricity": e,
            "inclination_deg": i,
            "raan_deg": raan,
            "argp_deg": argp,
            "true_anomaly_deg": ta,
        }
    else:
        if args.r_gcrf_m is None or args.v_gcrf_m_s is None:
            raise InputError("invalid initial state: give --r-gcrf-m and --v-gcrf-m-s, or --elements")
        orbit = {"r_gcrf_m": list(args.r_gcrf_m), "v_gcrf_m_s": list(args.v_gcrf_m_s)}
    indices = {k: getattr(args, k) for k in ("f107", "f107a", "ap")}
    given = [k for k, v in indices.items() if v is not None]
    if given and len(given) < 3:
        raise InputError(
            f"invalid --{given[0]}: give all of --f107, --f107a and --ap (constant indices), or none of "
            "them (the shipped table)"
        )
    environment = {"gravity": args.gravity, "atmosphere": args.atmosphere}
    if given:
        environment.update(space_weather="constant", **indices)
    data = {
        "kind": "orbit",
        "epoch": args.epoch,
        "orbit": orbit,
        "spacecraft": {"mass_kg": args.mass_kg, "cd": args.cd, "area_m2": args.area_m2},
        "environment": environment,
        "propagation": {
            "duration_days": args.duration_days,
            "stop_altitude_km": args.stop_altitude_km,
            "rtol": args.rtol,
        },
        "output": {"sample_interval_s": args.step_s},
    }
    try:
        return OrbitScenario.model_validate(data)
    except ValidationError as exc:
        lines = flag_errors(exc, _PROPAGATE_FLAGS)
        raise InputError("; ".join(lines) if lines else format_errors(exc, "propagate")) from None


def _cmd_propagate(args) -> int:
    import numpy as np

    from deorbit._io import check_output_file, write_table
    from deorbit.orbit import state_columns
    from deorbit.sims.orbit.job import simulate
    from deorbit.sims.units import DAY_S

    scn = _propagate_scenario(args)
    if args.out:
        from pathlib import Path

        from deorbit.errors import InputError

        suffix = Path(args.out).suffix
        if suffix and suffix.lower() != ".csv":
            raise InputError(
                f"invalid --out {args.out!r}: propagate writes CSV; name a .csv file (or none: "
                f"--out traj writes traj.csv), not {suffix}"
            )
        check_output_file(_with_suffix(args.out, ".csv"), "--out")
    res, _ = simulate(scn)
    if args.out:
        cols = {
            "t_s": res["t_s"],
            **state_columns(res["r_gcrf_m"], res["v_gcrf_m_s"]),
            "altitude_km": np.asarray(res["altitude_m"]) / 1000.0,
        }
        write_table(args.out, cols, "csv")
    fin = res["final_state"]
    summary = {
        "epoch": args.epoch,
        "reentry_time_s": res["reentry_time_s"],
        "final_t_s": res["final_t_s"],
        "final_r_gcrf_m": fin[0:3],
        "final_v_gcrf_m_s": fin[3:6],
        "final_altitude_km": float(res["altitude_m"][-1]) / 1000.0,
        "drag_work_j_kg": fin[6],
        "samples": len(res["t_s"]),
        "n_steps": res["n_steps"],
        "n_evals": res["n_evals"],
    }
    if args.json:
        print(_dumps(summary))
    else:
        rt = summary["reentry_time_s"]
        print(
            f"final altitude {summary['final_altitude_km']:.3f} km after {summary['final_t_s'] / DAY_S:.4f} days"
            + ("" if rt is None else f"; re-entry at {rt / DAY_S:.4f} days")
        )
    return 0


def _with_suffix(path: str, suffix: str):
    """``path`` with ``suffix`` as `write_table` names its file (``--out traj`` writes ``traj.csv``)."""
    from pathlib import Path

    return Path(path).with_suffix(suffix)


def _add_env(sub) -> None:
    from deorbit.schema import tags

    p = sub.add_parser("env", help="query environment models")
    esub = p.add_subparsers(dest="env_cmd", required=True, parser_class=_Parser)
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
        lo, hi, _open, _unit = limits()[f"environment.{name}"]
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


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The `deorbit` parser. Given the command line `argv`, only the sub-command it names is built in full
    (the others are listed by name and help), which keeps start-up cheap; without it, all of them."""
    parser = _Parser(prog="deorbit", description="CubeSat end-of-life GNC toolkit")
    parser.add_argument("--version", action=_VersionAction, help="show program's version number and exit")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    target = sub if argv is None else _OnlyCommand(sub, _command_word(argv))
    _add_run(target)
    _add_propagate(target)
    _add_env(target)
    for extra in _EXTRA_COMMANDS:
        extra(target)
    return parser


def _add_floquet(sub) -> None:
    p = sub.add_parser("floquet", help="Floquet stability of the P1 field tracker (reduced periodic model)")
    p.add_argument("scenario", help="a p1 scenario TOML file")
    p.add_argument("-o", "--out", help="output directory (CSV, JSON, plot)")
    p.add_argument("--wx-min-deg-s", type=finite_float, default=-10.0)
    p.add_argument("--wx-max-deg-s", type=finite_float, default=10.0)
    p.add_argument("--wx-step-deg-s", type=finite_float, default=0.1)
    p.add_argument(
        "--variant",
        choices=["as_printed", "first_principles", "both"],
        default="as_printed",
        help="A_r as printed in P1 (eq 11) or with first-principles signs (docs/models.md#p1-sign-variants)",
    )
    p.add_argument("--json", action="store_true")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_floquet)


def _cmd_floquet(args) -> int:
    import contextlib

    from deorbit._io import staged_output_dir
    from deorbit.analysis.floquet import run_floquet, wx_grid_deg_s
    from deorbit.scenario import load_scenario

    scn = load_scenario(args.scenario, kinds=("p1",), purpose="floquet")
    grid = wx_grid_deg_s(args.wx_min_deg_s, args.wx_max_deg_s, args.wx_step_deg_s)
    variants = ("as_printed", "first_principles") if args.variant == "both" else (args.variant,)
    with staged_output_dir(args.out, "-o/--out") if args.out else contextlib.nullcontext() as out_dir:
        summary = run_floquet(scn, out_dir, grid, variants, progress=not args.quiet)
    if args.json:
        print(_dumps(summary, indent=None))
    else:
        worst = max(summary["max_real_exponent_per_s"])
        print(
            f"{scn.name}: T = {summary['period_s']:.1f} s, |B| {summary['bx_range_uT'][0]:.2f}-"
            f"{summary['bx_range_uT'][1]:.2f} uT; max Re(lambda) over the grid {worst:.4e} 1/s -> "
            + ("stable" if summary["stable"] else "UNSTABLE")
        )
    return 0


def _add_backend_args(p) -> None:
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


def _backend_kwargs(args) -> dict:
    """The backend options of `campaign run` / `resume`, checked (option named, allowed range) before any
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


def _add_campaign(sub) -> None:
    p = sub.add_parser("campaign", help="Monte Carlo campaigns (local processes or Dask)")
    csub = p.add_subparsers(dest="campaign_cmd", required=True, parser_class=_Parser)
    r = csub.add_parser("run", help="run a campaign file")
    r.add_argument("campaign", help="campaign TOML file")
    r.add_argument("-o", "--out", required=True, help="output directory (results persist as they finish)")
    _add_backend_args(r)
    r.set_defaults(func=_cmd_campaign_run)
    s = csub.add_parser("resume", help="finish an interrupted campaign")
    s.add_argument("dir", help="campaign output directory")
    s.add_argument(
        "--repair",
        action="store_true",
        help="move unusable chunk files (damaged, truncated, of another campaign) aside as *.damaged and "
        "rerun their runs",
    )
    _add_backend_args(s)
    s.set_defaults(func=_cmd_campaign_resume)
    m = csub.add_parser("summary", help="statistics and histograms of a campaign directory")
    m.add_argument("dir", help="campaign output directory")
    m.add_argument(
        "--deadline-days", type=float, default=20.0, help="deorbit deadline, > 0 and <= 36525 (default: 20)"
    )
    m.add_argument("--json", action="store_true")
    m.add_argument("--no-plots", action="store_true")
    m.set_defaults(func=_cmd_campaign_summary)


def _report(rep) -> int:
    out = {k: v for k, v in vars(rep).items() if not k.startswith("_")}
    out["complete"] = rep.complete
    print(json.dumps(out, indent=2, default=str))
    return 0


def _cmd_campaign_run(args) -> int:
    from deorbit.campaign import run_campaign

    return _report(run_campaign(args.campaign, args.out, **_backend_kwargs(args)))


def _cmd_campaign_resume(args) -> int:
    from deorbit.campaign import resume_campaign

    return _report(resume_campaign(args.dir, repair=args.repair, **_backend_kwargs(args)))


def _cmd_campaign_summary(args) -> int:
    from pathlib import Path

    from deorbit.campaign import CampaignError, plot_histograms, summarize
    from deorbit.campaign.summary import check_deadline_days
    from deorbit.errors import InputError

    try:
        check_deadline_days(args.deadline_days, "--deadline-days")
    except CampaignError as exc:
        raise InputError(f"invalid --deadline-days: {str(exc).removeprefix('--deadline-days ')}") from None
    summary = summarize(args.dir, deadline_days=args.deadline_days)  # (checks the directory)
    if not args.no_plots:
        if not os.access(args.dir, os.W_OK | os.X_OK):
            raise InputError(
                f"cannot write the histograms into {args.dir!r}: the directory is not writable "
                "(--no-plots skips them)"
            )
        summary["histograms_file"] = str(plot_histograms(args.dir, Path(args.dir) / "fig11_histograms.png"))
        if summary.get("kind") == "p2":
            from deorbit.sims.p2.campaign import plot_fig08

            summary["fig08_file"] = str(plot_fig08(args.dir))
    print(_dumps(summary, indent=None if args.json else 2))
    return 0


def _add_power(sub) -> None:
    from deorbit.analysis.cli_d3 import add_power

    add_power(sub)


def _add_link(sub) -> None:
    from deorbit.analysis.cli_d3 import add_link

    add_link(sub)


def _add_thermal(sub) -> None:
    from deorbit.analysis.cli_d3 import add_thermal

    add_thermal(sub)


def _add_score(sub) -> None:
    from deorbit.analysis.cli_d3 import add_score

    add_score(sub)


def _add_ground(sub) -> None:
    from deorbit.ground.cli import add_ground

    add_ground(sub)


def _add_mission(sub) -> None:
    from deorbit.analysis.cli_mission import add_mission

    add_mission(sub)


_EXTRA_COMMANDS: list = [
    _add_floquet,
    _add_campaign,
    _add_guidance,
    _add_power,
    _add_link,
    _add_thermal,
    _add_score,
    _add_ground,
    _add_mission,
    lambda sub: __import__("deorbit.lifetime.cli", fromlist=["add_parsers"]).add_parsers(sub),
    lambda sub: __import__("deorbit.report.cli", fromlist=["add_report"]).add_report(sub),
    lambda sub: __import__("deorbit.compliance.cli", fromlist=["add_compliance"]).add_compliance(sub),
    lambda sub: __import__("deorbit.exchange.cli", fromlist=["add_czml"]).add_czml(sub),
]


EXIT_INTERNAL = 1
EXIT_INTERRUPTED = 130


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


if __name__ == "__main__":
    sys.exit(main())
