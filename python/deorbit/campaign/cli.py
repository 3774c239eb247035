"""`deorbit campaign run|resume|summary`: Monte Carlo campaigns of any kind. Registered in
:data:`deorbit.cli.COMMANDS`."""

from __future__ import annotations

import json
import os

from deorbit.cli_helpers import Parser, add_backend_args, backend_kwargs, dumps


def add_campaign(p) -> None:
    csub = p.add_subparsers(dest="campaign_cmd", required=True, parser_class=Parser)
    r = csub.add_parser("run", help="run a campaign file")
    r.add_argument("campaign", help="campaign TOML file")
    r.add_argument("-o", "--out", required=True, help="output directory (results persist as they finish)")
    add_backend_args(r)
    _add_no_plots(r)
    r.set_defaults(func=_cmd_campaign_run)
    s = csub.add_parser("resume", help="finish an interrupted campaign")
    s.add_argument("dir", help="campaign output directory")
    s.add_argument(
        "--repair",
        action="store_true",
        help="move unusable chunk files (damaged, truncated, of another campaign) aside as *.damaged and "
        "rerun their runs",
    )
    add_backend_args(s)
    _add_no_plots(s)
    s.set_defaults(func=_cmd_campaign_resume)
    m = csub.add_parser("summary", help="statistics and histograms of a campaign directory")
    m.add_argument("dir", help="campaign output directory")
    m.add_argument(
        "--deadline-days", type=float, default=20.0, help="deorbit deadline, > 0 and <= 36525 (default: 20)"
    )
    m.add_argument("--json", action="store_true")
    m.add_argument("--no-plots", action="store_true")
    m.set_defaults(func=_cmd_campaign_summary)


def _add_no_plots(p) -> None:
    p.add_argument(
        "--no-plots",
        action="store_true",
        help="draw no figures when the campaign completes (`campaign summary` draws them later)",
    )


def _figures(directory: str) -> dict:
    """The campaign's figures, drawn into its directory: the histograms of its metrics and the figures of
    its kind (where the kind has some). Returns the files written, by key."""
    from pathlib import Path

    from deorbit.campaign import plot_histograms, read_manifest
    from deorbit.errors import InputError
    from deorbit.sims.registry import find_kind, load_hook

    if not os.access(directory, os.W_OK | os.X_OK):
        raise InputError(
            f"cannot write the histograms into {directory!r}: the directory is not writable "
            "(--no-plots skips them)"
        )
    out = {"histograms_file": str(plot_histograms(directory, Path(directory) / "fig11_histograms.png"))}
    kind_name = read_manifest(directory).get("kind")  # (not summarize: its statistics read every result)
    kind = find_kind(kind_name) if isinstance(kind_name, str) else None
    if kind is not None and kind.campaign_figures is not None:
        out.update(load_hook(kind.campaign_figures)(directory))
    return out


def _report(rep, directory: str, no_plots: bool) -> int:
    out = {k: v for k, v in vars(rep).items() if not k.startswith("_")}
    out["complete"] = rep.complete
    if rep.complete and not no_plots:
        # a finished campaign comes with its figures; the results are already stored, whatever happens here
        out.update(_figures(directory))
    print(json.dumps(out, indent=2, default=str))
    return 0


def _cmd_campaign_run(args) -> int:
    from deorbit.campaign import run_campaign

    return _report(run_campaign(args.campaign, args.out, **backend_kwargs(args)), args.out, args.no_plots)


def _cmd_campaign_resume(args) -> int:
    from deorbit.campaign import resume_campaign

    rep = resume_campaign(args.dir, repair=args.repair, **backend_kwargs(args))
    return _report(rep, args.dir, args.no_plots)


def _cmd_campaign_summary(args) -> int:
    from deorbit.campaign import CampaignError, summarize
    from deorbit.campaign.summary import check_deadline_days
    from deorbit.errors import InputError

    try:
        check_deadline_days(args.deadline_days, "--deadline-days")
    except CampaignError as exc:
        raise InputError(f"invalid --deadline-days: {str(exc).removeprefix('--deadline-days ')}") from None
    summary = summarize(args.dir, deadline_days=args.deadline_days)  # (checks the directory)
    if not args.no_plots:
        summary.update(_figures(args.dir))
    print(dumps(summary, indent=None if args.json else 2))
    return 0


__all__ = ["add_campaign"]
