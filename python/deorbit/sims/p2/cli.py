"""`deorbit guidance`: the p2 kind's command, the re-entry targeting guidance alone (C_b profile, no closed
loop). Registered in :data:`deorbit.cli.COMMANDS`."""

from __future__ import annotations

from deorbit.cli_helpers import add_target_args, dumps, overrides


def add_guidance(p) -> None:
    p.add_argument("scenario", help="a p2 scenario TOML file")
    p.add_argument("-o", "--out", required=True, help="output directory")
    p.add_argument("--no-plots", action="store_true", help="skip the plots")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_target_args(p)
    p.set_defaults(func=_cmd_guidance)


def _cmd_guidance(args) -> int:
    from pathlib import Path

    from deorbit._io import staged_output_dir
    from deorbit.runner import keep_scenario
    from deorbit.scenario import load_scenario
    from deorbit.sims.overrides import with_overrides
    from deorbit.sims.p2.job import guidance

    scn = load_scenario(args.scenario, kinds=("p2",), purpose="guidance")
    values = overrides(args)
    scn = with_overrides(scn, values, source=args.scenario)  # checked before any output is written
    with staged_output_dir(args.out) as stage:
        summary = guidance(
            scn,
            stage,
            base_dir=str(Path(args.scenario).resolve().parent),
            plots=not args.no_plots,
            progress=not args.quiet,
        )
        keep_scenario(stage, args.scenario, values)  # shown by `deorbit report`
    print(dumps(summary))
    return 0


__all__ = ["add_guidance"]
