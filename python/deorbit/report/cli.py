"""`deorbit report DIR [-o FILE.html]` (standard library only at the top: parsers are built at every start)."""

from __future__ import annotations


def add_report(p) -> None:
    p.add_argument("dir", help="a result directory (summary.json) or a campaign directory (manifest.json)")
    p.add_argument("-o", "--out", help="the HTML file to write (default: DIR/report.html)")
    p.add_argument("--scenario", help="the scenario file the run came from, shown in the report")
    p.set_defaults(func=_cmd_report)


def _cmd_report(args) -> int:
    from deorbit.report import write_report

    path = write_report(args.dir, args.out, args.scenario)
    print(path)
    return 0
