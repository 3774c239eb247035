"""`deorbit mission`: the mission kind's command, the whole D3 mission with the flight software in the loop
(docs/mission.md). Registered in :data:`deorbit.cli.COMMANDS`.

Only the standard library (and the shared CLI helpers) at the top; the simulation (numpy, pydantic, the native
core) is imported by the command when it runs.
"""

from __future__ import annotations

import sys
from typing import Any

from deorbit.cli_helpers import EXIT_INTERRUPTED, add_duration_arg, dumps, overrides, port
from deorbit.ground.cli import url


def add_mission(p) -> None:
    p.add_argument("scenario", help="mission TOML file, e.g. scenarios/d3/mission.toml")
    p.add_argument("-o", "--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--ground", action="store_true",
                   help="run against a Yamcs started with `deorbit ground up` (telemetry over UDP, telecommands "
                        "from Yamcs; mission time slowed by the scenario's ground.time_scale)")
    p.add_argument("--ground-url", type=url, default=None, help="Yamcs address (default http://127.0.0.1:8090/)")
    p.add_argument("--tm-port", type=port, default=None, help="Yamcs telemetry UDP port (default: ground up's)")
    p.add_argument("--tc-port", type=port, default=None, help="the spacecraft's telecommand UDP port "
                   "(default: ground up's)")
    add_duration_arg(p, help="stop after this many days at the latest")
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
    from deorbit.sims.overrides import with_overrides

    scn = load_scenario(args.scenario, kinds=("mission",), purpose="mission")
    scn = with_overrides(scn, overrides(args), source=args.scenario)  # checked before anything is started
    ground: Any = None
    if args.ground:
        from deorbit.sims.mission.ground import GroundSession

        ground = GroundSession.from_args(scn, url=args.ground_url, tm_port=args.tm_port, tc_port=args.tc_port)
    with staged_output_dir(args.out) as stage:
        summary = run(scn, stage, base_dir=str(Path(args.scenario).resolve().parent), fmt=args.format,
                      plots=not args.no_plots, progress=not args.quiet,
                      ground=ground)
        from deorbit.runner import keep_scenario

        keep_scenario(stage, args.scenario, overrides(args))  # shown by `deorbit report`
    if args.json:
        print(dumps(summary))
    else:
        print(format_summary(summary) + f"\nwritten to {args.out}")
    if summary.get("interrupted"):
        print("deorbit: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    return 0


__all__ = ["add_mission"]
