"""`deorbit compliance`: the parser and handler (standard library and the shared CLI helpers only at the top;
registered in :data:`deorbit.cli.COMMANDS`)."""

from __future__ import annotations

from deorbit.cli_helpers import add_elements_arg, backend_kwargs, dumps, finite_float

FLAGS = {
    "end_of_mission": "--end-of-mission",
    "disposal": "--disposal",
    "disposal_epoch": "--disposal-epoch",
    "device_area_m2": "--device-area-m2",
    "thruster": "--thruster",
    "thrust_time_days": "--thrust-days",
    "solve_for": "--solve-for",
    "oem_days": "--oem-days",
    "mass_kg": "--mass-kg",
}


def add_compliance(p) -> None:
    from deorbit.lifetime.cli import add_common_args

    p.add_argument("--tle", help="TLE/3LE or CCSDS OMM (KVN/XML) history of one object")
    p.add_argument("--at", help="prediction epoch, UTC (default: the last element set's epoch)")
    p.add_argument("--epoch", help="epoch (UTC) of --elements, in place of --tle")
    add_elements_arg(p, help="osculating GCRF elements at --epoch (as `deorbit propagate`)")
    p.add_argument("--runs", type=int, default=100, help="runs for the probabilities (default 100)")
    p.add_argument("--end-of-mission", help="end of the mission, UTC (default: the prediction epoch)")
    p.add_argument("--disposal", choices=["none", "drag-device", "thrust"], default="none")
    p.add_argument("--disposal-epoch", help="start of the disposal, UTC (default: the end of the mission)")
    p.add_argument("--device-area-m2", type=finite_float,
                   help="deployed drag-device area (default: the P2 device's C_b map at full deployment)")
    p.add_argument("--thruster", default="electrospray", help="P1 catalogue engine (thrust disposal)")
    p.add_argument("--thrust-days", type=finite_float, help="thrust arc in days (thrust disposal)")
    p.add_argument("--solve-for", choices=["none", "area", "thrust-time"], default="none",
                   help="the smallest deployed area / thrust time that meets each rule")
    p.add_argument("--oem-days", type=finite_float, default=1.0, help="span of the OEM/CZML trajectory (days)")
    p.add_argument("--no-plots", action="store_true", help="skip the plots")
    add_common_args(p)
    p.set_defaults(func=cmd_compliance)


def scenario_from_args(args):
    from pydantic import ValidationError

    from deorbit.compliance.scenario import ComplianceScenario
    from deorbit.errors import InputError
    from deorbit.lifetime.cli import FLAGS as LIFETIME_FLAGS
    from deorbit.lifetime.cli import scenario_from_args as lifetime_from_args
    from deorbit.scenario import flag_errors, format_errors

    data = lifetime_from_args(args).model_dump(exclude_none=True)
    data.update({"kind": "compliance", "name": "compliance", "disposal": args.disposal, "thruster": args.thruster,
                 "solve_for": args.solve_for, "oem_days": args.oem_days})
    for name, flag in (("end_of_mission", "end_of_mission"), ("disposal_epoch", "disposal_epoch"),
                       ("device_area_m2", "device_area_m2"), ("thrust_time_days", "thrust_days")):
        if getattr(args, flag) is not None:
            data[name] = getattr(args, flag)
    try:
        return ComplianceScenario.model_validate(data)
    except ValidationError as exc:
        lines = flag_errors(exc, {**LIFETIME_FLAGS, **FLAGS})
        raise InputError("; ".join(lines) if lines else format_errors(exc, "deorbit compliance")) from None


def text(summary: dict) -> str:
    s = summary
    lines = [(f"{s.get('object_name') or s.get('object_id') or s['name']}: prediction at {s['at_utc']}, "
             f"end of mission {s['end_of_mission_utc']}, disposal {s['disposal']['kind']}")]
    if s["lifetime_days"] is None:
        lines.append(f"no re-entry within the horizon ({s['max_years']:g} years)")
    else:
        lines.append(f"re-entry {s['reentry_utc']} (median, {s['lifetime_days']:.1f} days)"
                     + (f", 5-95 %: {s['reentry_utc_p05']} .. {s['reentry_utc_p95']}" if s["reentry_utc_p05"] else ""))
    for r in s["rules"]:
        margin = "n/a" if r["margin_days"] is None else f"{r['margin_days']:+.0f} d"
        lines.append(f"  {r['name']:<22} {r['limit_years']:>4g} y  P = {r['probability']:.3f} "
                     f"(needs {r['required_probability']:g})  margin {margin:>9}  "
                     + ("COMPLIANT" if r["compliant"] else "NOT COMPLIANT"))
    for sol in s.get("solutions", []):
        key = "area_m2" if "area_m2" in sol else "thrust_time_days"
        value = "not reachable" if sol[key] is None else f"{sol[key]:.4g}"
        lines.append(f"  smallest {key} for {sol['name']}: {value}")
    return "\n".join(lines)


def _import_outputs(plots: bool) -> None:
    import importlib

    # not pyarrow: the runs' store imports it on the main thread meanwhile
    names = ["czml3", "czml3.types", "ccsds_ndm.ccsds_ndm"]
    names += ["deorbit.exchange", "deorbit.exchange.groundtrack", "deorbit.report"]
    if plots:
        import matplotlib

        matplotlib.use("Agg")  # as deorbit's plot modules select it
        names += ["matplotlib.pyplot", "matplotlib.dates", "deorbit.lifetime.plots", "deorbit.compliance.footprint"]
    for name in names:
        try:
            importlib.import_module(name)
        except Exception:  # noqa: BLE001 (the writer imports it again and reports any error there)
            return


def preload_outputs(plots: bool) -> None:
    """Imports the output writers' libraries (CCSDS, CZML, matplotlib: about a second) in a thread while
    the fit and the runs compute: the core's propagations release the GIL, so on a second core the imports
    cost no wall time. Nothing else is done there; the writers import the same modules when they run."""
    import threading

    threading.Thread(target=_import_outputs, args=(plots,), name="deorbit-preload", daemon=True).start()


def cmd_compliance(args) -> int:
    from deorbit.compliance.job import assess, write_outputs
    from deorbit.lifetime.cli import log_to_stderr, out_dir

    scn = scenario_from_args(args)
    out = out_dir(args)
    backend = backend_kwargs(args)
    log_to_stderr(not args.quiet)

    if out is not None:
        from deorbit._io import staged_output_dir

        preload_outputs(plots=not args.no_plots)
        with staged_output_dir(out) as stage:
            a = assess(scn, runs_dir=stage / "runs" if scn.runs > 1 else None, backend=backend)
            summary = write_outputs(scn, a, stage, plots=not args.no_plots, label=out)
    else:
        summary = assess(scn, backend=backend).summary
    print(dumps(summary) if args.json else text(summary))
    return 0
