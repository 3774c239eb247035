"""The `deorbit` command line.

Errors a user can cause print one line (or a short list) on stderr and exit with status 2; no
traceback, no partial output file.
"""

from __future__ import annotations

# Start-up budget: this module and `deorbit/__init__.py` import only the standard library and the native
# core at the top; numpy, pydantic, plots and the simulation modules are imported inside the command that
# needs them (tests/unit/test_startup_imports.py guards this; benchmarks/startup.py measures it).
import argparse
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


def _add_run(sub) -> None:
    p = sub.add_parser("run", help="run a scenario file (orbit, p1)")
    p.add_argument("scenario", help="scenario TOML file")
    p.add_argument("-o", "--out", required=True, help="output directory")
    p.add_argument("--format", choices=["parquet", "csv"], help="time-series format (default: scenario's)")
    p.add_argument("--no-plots", action="store_true", help="skip the plots")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--duration-days", type=float, help="override the scenario's duration")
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
        duration_days=args.duration_days,
    )
    print(json.dumps(summary, indent=2, default=_json_default))
    return 0


def _json_default(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return str(x)


def _add_propagate(sub) -> None:
    from deorbit.schema import tags

    p = sub.add_parser("propagate", help="propagate an orbit without a scenario file")
    p.add_argument("--epoch", required=True, help="ISO UTC epoch, e.g. 2018-01-01T00:00:00Z")
    p.add_argument("--r-gcrf-m", nargs=3, type=float, metavar=("X", "Y", "Z"))
    p.add_argument("--v-gcrf-m-s", nargs=3, type=float, metavar=("VX", "VY", "VZ"))
    p.add_argument(
        "--elements", nargs=6, type=float, metavar=("A_KM", "E", "I_DEG", "RAAN_DEG", "ARGP_DEG", "TA_DEG")
    )
    p.add_argument("--duration-days", type=float, required=True)
    p.add_argument("--gravity", choices=tags("gravity"), default="j2")
    p.add_argument("--atmosphere", choices=tags("atmosphere"), default="none")
    p.add_argument("--f107", type=float)
    p.add_argument("--f107a", type=float)
    p.add_argument("--ap", type=float)
    p.add_argument("--cd", type=float, default=2.2)
    p.add_argument("--area-m2", type=float, default=0.0)
    p.add_argument("--mass-kg", type=float, default=1.0)
    p.add_argument("--stop-altitude-km", type=float)
    p.add_argument("--step-s", type=float, default=60.0, help="output sampling interval")
    p.add_argument("--rtol", type=float, default=1e-10)
    p.add_argument("--out", help="CSV file for the sampled trajectory")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=_cmd_propagate)


def _cmd_propagate(args) -> int:
    import numpy as np

    from deorbit import _native
    from deorbit._io import write_table
    from deorbit.errors import InputError
    from deorbit.orbit import propagate, state_columns

    if args.elements is not None:
        if args.r_gcrf_m is not None or args.v_gcrf_m_s is not None:
            raise InputError(
                "invalid --elements: give either --elements or --r-gcrf-m/--v-gcrf-m-s, not both"
            )
        a_km, e, i, raan, argp, ta = args.elements
        if not (0.0 <= e < 1.0):
            raise InputError(f"invalid --elements E: eccentricity must be in [0, 1), got {e}")
        if a_km * (1 - e) < 6378.137:
            raise InputError(
                f"invalid --elements A_KM: perigee radius {a_km * (1 - e):.1f} km is inside the Earth"
            )
        r, v = _native.elements_to_state(
            a_km * 1000.0, e, math.radians(i), math.radians(raan), math.radians(argp), math.radians(ta)
        )
    else:
        if args.r_gcrf_m is None or args.v_gcrf_m_s is None:
            raise InputError("invalid initial state: give --r-gcrf-m and --v-gcrf-m-s, or --elements")
        r, v = args.r_gcrf_m, args.v_gcrf_m_s
    if args.duration_days <= 0 or not math.isfinite(args.duration_days):
        raise InputError(f"invalid --duration-days: must be > 0, got {args.duration_days}")
    res = propagate(
        args.epoch,
        r,
        v,
        args.duration_days * 86400.0,
        gravity=args.gravity,
        atmosphere=args.atmosphere,
        f107=args.f107,
        f107a=args.f107a,
        ap=args.ap,
        cd=args.cd,
        area_m2=args.area_m2,
        mass_kg=args.mass_kg,
        stop_altitude_km=args.stop_altitude_km,
        output_step_s=args.step_s,
        rtol=args.rtol,
    )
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
        print(json.dumps(summary, indent=2))
    else:
        rt = summary["reentry_time_s"]
        print(
            f"final altitude {summary['final_altitude_km']:.3f} km after {summary['final_t_s'] / 86400:.4f} days"
            + ("" if rt is None else f"; re-entry at {rt / 86400:.4f} days")
        )
    return 0


def _add_env(sub) -> None:
    from deorbit.schema import tags

    p = sub.add_parser("env", help="query environment models")
    esub = p.add_subparsers(dest="env_cmd", required=True, parser_class=_Parser)
    f = esub.add_parser("field", help="geomagnetic field at a geodetic point")
    f.add_argument("--lat-deg", type=float, required=True)
    f.add_argument("--lon-deg", type=float, required=True)
    f.add_argument("--alt-km", type=float, required=True)
    f.add_argument("--date", required=True, help="ISO UTC date/time")
    f.add_argument("--model", default="igrf14", choices=tags("magnetic_field"))
    f.add_argument("--json", action="store_true")
    f.set_defaults(func=_cmd_field)
    d = esub.add_parser("density", help="total mass density")
    d.add_argument("--model", required=True, choices=tags("atmosphere", exclude=("none",)))
    d.add_argument("--alt-km", type=float, required=True)
    d.add_argument("--lat-deg", type=float, default=0.0)
    d.add_argument("--lon-deg", type=float, default=0.0)
    d.add_argument("--date", default="2018-01-01T00:00:00Z")
    d.add_argument("--f107", type=float)
    d.add_argument("--f107a", type=float)
    d.add_argument("--ap", type=float)
    d.add_argument("--json", action="store_true")
    d.set_defaults(func=_cmd_density)


def _cmd_field(args) -> int:
    from deorbit import _native

    n, e, d = _native.field_ned_nt(args.model, args.date, args.lat_deg, args.lon_deg, args.alt_km)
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


def _cmd_density(args) -> int:
    from deorbit import _native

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
    p.add_argument("--wx-min-deg-s", type=float, default=-10.0)
    p.add_argument("--wx-max-deg-s", type=float, default=10.0)
    p.add_argument("--wx-step-deg-s", type=float, default=0.1)
    p.add_argument(
        "--variant",
        choices=["as_printed", "first_principles", "both"],
        default="as_printed",
        help="A_r as printed in P1 (eq 11) or with first-principles signs (docs/models.md#p1-sign-variants)",
    )
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_cmd_floquet)


def _cmd_floquet(args) -> int:
    from pathlib import Path

    from deorbit.analysis.floquet import run_floquet, wx_grid_deg_s
    from deorbit.scenario import load_scenario

    scn = load_scenario(args.scenario, kinds=("p1",), purpose="floquet")
    grid = wx_grid_deg_s(args.wx_min_deg_s, args.wx_max_deg_s, args.wx_step_deg_s)
    variants = ("as_printed", "first_principles") if args.variant == "both" else (args.variant,)
    summary = run_floquet(scn, Path(args.out) if args.out else None, grid, variants)
    if args.json:
        print(json.dumps(summary))
    else:
        worst = max(summary["max_real_exponent_per_s"])
        print(
            f"{scn.name}: T = {summary['period_s']:.1f} s, |B| {summary['bx_range_uT'][0]:.2f}-"
            f"{summary['bx_range_uT'][1]:.2f} uT; max Re(lambda) over the grid {worst:.4e} 1/s -> "
            + ("stable" if summary["stable"] else "UNSTABLE")
        )
    return 0


def _add_backend_args(p) -> None:
    p.add_argument("--workers", type=int, help="local worker processes (default: all cores)")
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
    p.add_argument("--chunk-size", type=int, help="runs per persisted chunk")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def _backend_kwargs(args) -> dict:
    from deorbit.errors import InputError

    opts: dict = {}
    for item in args.cluster_opt:
        if "=" not in item:
            raise InputError(f"invalid --cluster-opt {item!r}: expected KEY=VALUE")
        k, v = item.split("=", 1)
        try:
            opts[k.strip()] = int(v) if v.strip().isdigit() else v.strip()
        except ValueError:
            opts[k.strip()] = v.strip()
    if args.workers is not None and args.workers < 1:
        raise InputError(f"invalid --workers: must be >= 1, got {args.workers}")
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
    _add_backend_args(s)
    s.set_defaults(func=_cmd_campaign_resume)
    m = csub.add_parser("summary", help="statistics and histograms of a campaign directory")
    m.add_argument("dir")
    m.add_argument("--deadline-days", type=float, default=20.0)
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

    return _report(resume_campaign(args.dir, **_backend_kwargs(args)))


def _cmd_campaign_summary(args) -> int:
    from pathlib import Path

    from deorbit.campaign import plot_histograms, summarize

    summary = summarize(args.dir, deadline_days=args.deadline_days)
    if not args.no_plots:
        summary["histograms_file"] = str(plot_histograms(args.dir, Path(args.dir) / "fig11_histograms.png"))
    print(json.dumps(summary, indent=None if args.json else 2, default=str))
    return 0


_EXTRA_COMMANDS: list = [_add_floquet, _add_campaign]


def main(argv: Sequence[str] | None = None) -> int:
    import warnings

    from deorbit.errors import DeorbitError

    def _show(message, category, filename, lineno, file=None, line=None):  # one clean line, no source echo
        print(f"deorbit: warning: {message}", file=sys.stderr)

    warnings.showwarning = _show
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except DeorbitError as exc:
        print(f"deorbit: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("deorbit: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
