"""The `deorbit mission` command: the whole D3 mission with the flight software in the loop (docs/mission.md).

Only the standard library at the top: the parser is built at every start of `deorbit`; the simulation (numpy,
pydantic, the native core) is imported by the command when it runs.
"""

from __future__ import annotations

import sys
from typing import Any


def _finite(text: str) -> float:
    from deorbit.cli import finite_float

    return finite_float(text)


def _port(text: str) -> int:
    from deorbit.ground.cli import _port as port

    return port(text)


def _url(text: str) -> str:
    from deorbit.ground.cli import url

    return url(text)


def add_mission(sub) -> None:
    p = sub.add_parser("mission", help="the D3 mission, ISS deployment to re-entry, flight software in the loop")
    p.add_argument("scenario", help="mission TOML file, e.g. scenarios/d3/mission.toml")
    p.add_argument("-o", "--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--ground", action="store_true",
                   help="run against a Yamcs started with `deorbit ground up` (telemetry over UDP, telecommands "
                        "from Yamcs; mission time slowed by the scenario's ground.time_scale)")
    p.add_argument("--ground-url", type=_url, default=None, help="Yamcs address (default http://127.0.0.1:8090/)")
    p.add_argument("--tm-port", type=_port, default=None, help="Yamcs telemetry UDP port (default: ground up's)")
    p.add_argument("--tc-port", type=_port, default=None, help="the spacecraft's telecommand UDP port "
                   "(default: ground up's)")
    p.add_argument("--duration-days", type=_finite, default=None, help="stop after this many days at the latest")
    p.add_argument("--format", choices=("parquet", "csv"), default=None, help="telemetry file format")
    p.add_argument("--no-plots", action="store_true", help="skip the plots")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print the whole summary as JSON")
    p.set_defaults(func=_cmd_mission)


def _cmd_mission(args) -> int:
    from pathlib import Path

    from deorbit._io import staged_output_dir
    from deorbit.scenario import load_scenario
    from deorbit.sims.mission.job import format_summary, run

    scn = load_scenario(args.scenario, kinds=("mission",), purpose="mission")
    if args.duration_days is not None:  # checked (and applied) before anything is started or written
        from deorbit.sims.overrides import with_duration

        scn = with_duration(scn, args.duration_days, source=args.scenario)
    ground: Any = None
    if args.ground:
        from deorbit.sims.mission.ground import GroundSession

        ground = GroundSession.from_args(scn, url=args.ground_url, tm_port=args.tm_port, tc_port=args.tc_port)
    with staged_output_dir(args.out) as stage:
        summary = run(scn, stage, base_dir=str(Path(args.scenario).resolve().parent), fmt=args.format,
                      plots=not args.no_plots, progress=not args.quiet,
                      ground=ground)
    if args.json:
        from deorbit.cli import _dumps

        print(_dumps(summary))
    else:
        print(format_summary(summary) + f"\nwritten to {args.out}")
    if summary.get("interrupted"):
        from deorbit.cli import EXIT_INTERRUPTED

        print("deorbit: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    return 0
