"""`deorbit lifetime` and `deorbit hindcast`: the parsers and handlers (`add_lifetime`, `add_hindcast`).

Only the standard library (and the shared CLI helpers) at the top: registered in :data:`deorbit.cli.COMMANDS`."""

from __future__ import annotations

from deorbit.cli_helpers import (
    ELEMENT_FLAGS,
    add_backend_args,
    add_elements_arg,
    backend_kwargs,
    dumps,
    elements_orbit,
    finite_float,
)

FLAGS = {
    "tle": "--tle",
    "at": "--at",
    "epoch": "--epoch",
    "orbit": "--elements",
    **ELEMENT_FLAGS,
    "mass_kg": "--mass-kg",
    "area_m2": "--area-m2",
    "cd": "--cd",
    "space_weather": "--space-weather",
    "f107": "--f107",
    "f107a": "--f107a",
    "ap": "--ap",
    "method": "--method",
    "runs": "--runs",
    "seed": "--seed",
    "max_years": "--max-years",
    "reentry_altitude_km": "--reentry-altitude-km",
    "fit_span_days": "--fit-span-days",
}
"""Where each field of the lifetime scenario comes from on the command line."""


def add_common_args(p) -> None:
    """The options `lifetime`, `hindcast` and `compliance` share (spacecraft, space weather, method, horizon,
    outputs and the runs' backend)."""
    p.add_argument("--mass-kg", type=finite_float, help="mass (with --area-m2, --cd: the prior C_d A / m)")
    p.add_argument("--area-m2", type=finite_float, help="mean drag area")
    p.add_argument("--cd", type=finite_float, help="drag coefficient")
    p.add_argument(
        "--space-weather",
        default="as-of",
        metavar="MODE",
        help="as-of (default: nothing after the epoch), observed, file:PATH (CSSI table), constant",
    )
    p.add_argument("--f107", type=finite_float, help="constant F10.7 (with --space-weather constant)")
    p.add_argument("--f107a", type=finite_float, help="constant 81-day F10.7 mean")
    p.add_argument("--ap", type=finite_float, help="constant Ap")
    p.add_argument("--method", choices=["auto", "averaged", "numerical"], default="auto")
    p.add_argument("--seed", type=int, default=0, help="campaign seed of the runs")
    p.add_argument("--max-years", type=finite_float, default=100.0, help="horizon (default 100 years)")
    p.add_argument("--reentry-altitude-km", type=finite_float, default=120.0)
    p.add_argument("--fit-span-days", type=finite_float, help="fit window (default: from the decay rate)")
    p.add_argument("-o", "--out", help="output directory")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    add_backend_args(p)  # the runs' backend, as `deorbit campaign run` (--workers, --serial, Dask, --quiet)


def add_lifetime(p) -> None:
    """`deorbit lifetime` (registered in :data:`deorbit.cli.COMMANDS`)."""
    p.add_argument("--tle", help="TLE/3LE or CCSDS OMM (KVN/XML) history of one object")
    p.add_argument("--at", help="prediction epoch, UTC (default: the last element set's epoch)")
    p.add_argument("--epoch", help="epoch (UTC) of --elements, in place of --tle")
    add_elements_arg(p, help="osculating GCRF elements at --epoch (as `deorbit propagate`)")
    p.add_argument("--runs", type=int, default=100, help="runs for the re-entry window (default 100)")
    p.add_argument("--no-plots", action="store_true", help="skip the plots")
    add_common_args(p)
    p.set_defaults(func=cmd_lifetime)


def add_hindcast(h) -> None:
    """`deorbit hindcast` (registered in :data:`deorbit.cli.COMMANDS`)."""
    h.add_argument("--tle", required=True, help="TLE/3LE or OMM history up to the re-entry")
    h.add_argument("--reentry-utc", required=True, help="the observed re-entry epoch (UTC)")
    h.add_argument(
        "--horizons-days", default="720,365,180,90,30,10,3", help="days before re-entry, comma-separated"
    )
    h.add_argument("--runs", type=int, default=50, help="runs per prediction (default 50)")
    add_common_args(h)
    h.set_defaults(func=cmd_hindcast)


def scenario_from_args(args, hindcast: bool = False):
    """The command line as a lifetime scenario, validated like a scenario file (messages name the flags)."""
    from pydantic import ValidationError

    from deorbit.errors import InputError
    from deorbit.lifetime.scenario import LifetimeScenario
    from deorbit.scenario import flag_errors, format_errors

    data = {
        "name": "lifetime",
        "space_weather": args.space_weather,
        "method": args.method,
        "runs": args.runs,
        "seed": args.seed,
        "max_years": args.max_years,
        "reentry_altitude_km": args.reentry_altitude_km,
    }
    for name in ("mass_kg", "area_m2", "cd", "f107", "f107a", "ap", "fit_span_days"):
        if getattr(args, name) is not None:
            data[name] = getattr(args, name)
    if hindcast:
        data["tle"] = args.tle
    else:
        if args.tle is not None and (args.elements is not None or args.epoch is not None):
            raise InputError("invalid --tle: give --tle, or --epoch with --elements, not both")
        if args.tle is not None:
            data["tle"] = args.tle
            if args.at is not None:
                data["at"] = args.at
        elif args.elements is not None or args.epoch is not None:
            if args.elements is None or args.epoch is None:
                raise InputError("invalid --elements: give --epoch and --elements together (or --tle)")
            if args.at is not None:
                raise InputError("invalid --at: with --elements the prediction epoch is --epoch")
            data["epoch"] = args.epoch
            data["orbit"] = elements_orbit(args.elements)
        else:
            raise InputError("invalid input: give --tle FILE, or --epoch UTC with --elements")
    try:
        return LifetimeScenario.model_validate(data)
    except ValidationError as exc:
        lines = flag_errors(exc, FLAGS)
        raise InputError("; ".join(lines) if lines else format_errors(exc, "deorbit lifetime")) from None


def _text(summary: dict) -> str:
    s = summary
    head = f"{s.get('object_name') or s.get('object_id') or s['name']}: prediction at {s['at_utc']}"
    if s["lifetime_days"] is None:
        life = f"lifetime {s['lifetime']}"
    else:
        life = f"re-entry {s['reentry_utc']} ({s['lifetime_days']:.2f} days)"
        if s["reentry_utc_p05"]:
            p95 = s["reentry_utc_p95"] or f"beyond {s['max_years']:g} years"
            life += f", 5-95 %: {s['reentry_utc_p05']} .. {p95}"
    fit = (
        f"C_b {s['ballistic_coefficient_m2_kg']:.4g} ± {s['ballistic_coefficient_sigma_m2_kg']:.2g} m²/kg "
        f"({s['fit_note']})"
    )
    return "\n".join(
        [
            head,
            life,
            fit,
            (
                f"space weather: {s['space_weather']}; method {s['method']}; "
                f"{s['runs']} runs; {s['compute_s']:.1f} s"
            ),
        ]
    )


def out_dir(args) -> str | None:
    """The -o/--out directory, None when not given; an empty one is refused (not taken as "no output")."""
    if args.out is not None and not str(args.out).strip():
        from deorbit.errors import InputError

        raise InputError("invalid -o/--out: empty; give the output directory")
    return args.out


def log_to_stderr(progress: bool) -> None:
    """The lifetime steps and every rejected element set (with its reason) on stderr, unless --quiet."""
    import logging

    log = logging.getLogger("deorbit.lifetime")
    if progress and not log.handlers:
        handler = logging.StreamHandler()
        handler.setFormatter(logging.Formatter("deorbit: %(message)s"))
        log.addHandler(handler)
        log.setLevel(logging.INFO)
        log.propagate = False


def cmd_lifetime(args) -> int:
    scn = scenario_from_args(args)
    out = out_dir(args)
    backend = backend_kwargs(args)
    log_to_stderr(not args.quiet)
    if out is not None:
        from deorbit._io import staged_output_dir
        from deorbit.lifetime.job import predict_lifetime, write_outputs

        with staged_output_dir(out) as stage:
            pred = predict_lifetime(scn, runs_dir=stage / "runs" if scn.runs > 1 else None, backend=backend)
            summary = write_outputs(pred, stage, plots=not args.no_plots, scn=scn)
    else:
        from deorbit.lifetime.job import predict_lifetime

        summary = predict_lifetime(scn, backend=backend).summary
    print(dumps(summary) if args.json else _text(summary))
    return 0


def cmd_hindcast(args) -> int:
    from deorbit.errors import InputError
    from deorbit.lifetime.hindcast import hindcast, parse_horizons
    from deorbit.lifetime.scenario import utc_text
    from deorbit.lifetime.tle import utc

    horizons = parse_horizons(args.horizons_days)
    log_to_stderr(not args.quiet)
    try:
        truth = utc(utc_text(args.reentry_utc))
    except ValueError as exc:
        raise InputError(f"invalid --reentry-utc: {exc}") from None
    scn = scenario_from_args(args, hindcast=True)  # checks every option once, before any work
    opts = scn.model_dump(
        exclude={"kind", "name", "description", "tle", "at", "epoch", "orbit"}, exclude_none=True
    )
    backend = backend_kwargs(args)
    out = out_dir(args)
    if out is not None:
        from deorbit._io import staged_output_dir, write_json

        with staged_output_dir(out) as stage:
            result = hindcast(args.tle, truth, horizons, options=opts, out_dir=stage, backend=backend)
            write_json(stage / "hindcast.json", result)
            _write_csv(stage / "hindcast.csv", result["rows"])
    else:
        result = hindcast(args.tle, truth, horizons, options=opts, backend=backend)
    if args.json:
        print(dumps(result))
    else:
        print(table_text(result))
    return 0


def _write_csv(path, rows) -> None:
    import csv

    from deorbit.lifetime.hindcast import HINDCAST_COLUMNS

    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=list(HINDCAST_COLUMNS))
        w.writeheader()
        for row in rows:
            w.writerow({k: row.get(k) for k in HINDCAST_COLUMNS})


def table_text(result: dict) -> str:
    """The hindcast as a Markdown table, with its statistics."""
    lines = [
        "| horizon [d] | cut (UTC) | predicted re-entry | error [d] | error [%] | 5–95 % [d] | holds | half-width [%] |",
        "|---:|---|---|---:|---:|---|:---:|---:|",
    ]

    def f(x, fmt):
        return "–" if x is None else format(x, fmt)

    for r in result["rows"]:
        if r["status"] != "ok":
            lines.append(
                f"| {r['horizon_days']:g} | {r['at_utc'][:16]} | no element set before the cut | | | | | |"
            )
            continue
        window = f"{f(r['p05_days'], '.2f')} – {f(r['p95_days'], '.2f')}"
        held = "–" if r["window_holds_truth"] is None else ("yes" if r["window_holds_truth"] else "no")
        lines.append(
            f"| {r['horizon_days']:g} | {r['at_utc'][:16]} | {(r['predicted_reentry_utc'] or 'beyond horizon')[:16]} | "
            f"{f(r['error_days'], '+.2f')} | {f(r['error_pct'], '+.1f')} | {window} | {held} | "
            f"{f(r['half_width_pct'], '.1f')} |"
        )
    st = result["stats"]
    lines.append("")
    lines.append(
        f"{st['predictions']} predictions: median |error| {f(st['median_abs_error_pct'], '.1f')} % of the remaining "
        f"lifetime; window holds the truth in {f(None if st['share_window_holds_truth'] is None else 100 * st['share_window_holds_truth'], '.0f')} %; "
        f"median half-width {f(st['median_half_width_pct'], '.1f')} %"
    )
    return "\n".join(lines)


__all__ = [
    "FLAGS",
    "add_common_args",
    "add_hindcast",
    "add_lifetime",
    "cmd_hindcast",
    "cmd_lifetime",
    "log_to_stderr",
    "scenario_from_args",
    "table_text",
]
