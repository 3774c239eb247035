"""`deorbit czml DIR [-o FILE.czml]`: the CZML of a P2 result directory (flown track, guidance, target).
Standard library only at the top (parsers are built at every start)."""

from __future__ import annotations


def add_czml(p) -> None:
    p.add_argument("dir", help="a P2 result directory (summary.json of kind p2 and its timeseries)")
    p.add_argument("-o", "--out", help="the CZML file to write (default: DIR/p2.czml)")
    p.set_defaults(func=_cmd_czml)


def _cmd_czml(args) -> int:
    from pathlib import Path

    from deorbit._io import check_output_file
    from deorbit.errors import InputError
    from deorbit.exchange import p2_czml, write_czml

    d = Path(args.dir)
    if not (d / "summary.json").is_file():
        raise InputError(f"invalid DIR {str(d)!r}: no summary.json there")
    target = check_output_file(Path(args.out) if args.out else d / "p2.czml", "-o/--out")
    write_czml(target, p2_czml(d))
    print(target)
    return 0
