"""The analyses' commands: `deorbit floquet` (P1 paper eq 11), and the D3 paper's `power`, `link`, `thermal`
and `score` (§6.1, §6.2, §6.3, §8.2). Registered in :data:`deorbit.cli.COMMANDS`.

Only the standard library at the top: the analyses (numpy, pydantic) are imported by the command that runs.
"""

from __future__ import annotations

import contextlib

from deorbit.cli_helpers import dumps, finite_float, print_summary, with_outputs


def add_floquet(p) -> None:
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
    from deorbit._io import staged_output_dir
    from deorbit.analysis.floquet import run_floquet, wx_grid_deg_s
    from deorbit.scenario import load_scenario

    scn = load_scenario(args.scenario, kinds=("p1",), purpose="floquet")
    grid = wx_grid_deg_s(args.wx_min_deg_s, args.wx_max_deg_s, args.wx_step_deg_s)
    variants = ("as_printed", "first_principles") if args.variant == "both" else (args.variant,)
    with staged_output_dir(args.out, "-o/--out") if args.out else contextlib.nullcontext() as out_dir:
        summary = run_floquet(scn, out_dir, grid, variants, progress=not args.quiet)
    if args.json:
        print(dumps(summary, indent=None))
    else:
        worst = max(summary["max_real_exponent_per_s"])
        print(
            f"{scn.name}: T = {summary['period_s']:.1f} s, |B| {summary['bx_range_uT'][0]:.2f}-"
            f"{summary['bx_range_uT'][1]:.2f} uT; max Re(lambda) over the grid {worst:.4e} 1/s -> "
            + ("stable" if summary["stable"] else "UNSTABLE")
        )
    return 0


def add_power(p) -> None:
    p.add_argument("scenario", help="power TOML file, e.g. scenarios/d3/power_worst.toml")
    p.add_argument("-o", "--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=_cmd_power)


def _cmd_power(args) -> int:
    from deorbit._io import check_output_dir
    from deorbit.analysis.power import analyse, load_power
    from deorbit.analysis.power_report import format_summary, write_outputs

    scn = load_power(args.scenario)
    check_output_dir(args.out)
    summary = write_outputs(analyse(scn), args.out, scn.run.csv_step_s)
    print_summary(summary, args.json, format_summary(summary) + f"\nwritten to {args.out}")
    return 0


def add_link(p) -> None:
    p.add_argument("scenario", help="link TOML file, e.g. scenarios/d3/link.toml")
    p.add_argument("--rf-power-W", dest="rf_power_W", type=finite_float, help="override radio.rf_power_W (> 0)")
    p.add_argument("--elevation-deg", type=finite_float, help="override geometry.elevation_deg (0 to 90)")
    p.add_argument("--elevation-mask-deg", type=finite_float, help="override station.elevation_mask_deg (0 to 90)")
    p.add_argument("--no-passes", action="store_true", help="the budget only (no orbit propagation)")
    p.add_argument(
        "-o", "--out", metavar="DIR", help="also write summary.json and the link margin over the passes"
    )
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=_cmd_link)


def _cmd_link(args) -> int:
    from deorbit.analysis.link import load_link, run_link

    scn = load_link(
        args.scenario,
        {
            "radio.rf_power_W": args.rf_power_W,
            "geometry.elevation_deg": args.elevation_deg,
            "station.elevation_mask_deg": args.elevation_mask_deg,
        },
    )
    if args.no_passes:
        scn = scn.model_copy(update={"passes": scn.passes.model_copy(update={"enabled": False})})
    out = with_outputs(args.out, lambda: run_link(scn), lambda res, d: _link_files(scn, res, d))
    head = (
        f"{out['name']}: {out['rf_power_W']:g} W at {out['frequency_MHz']:g} MHz, {out['altitude_km']:g} km, "
        f"elevation {out['elevation_deg']:g} deg: range {out['slant_range_km']:.1f} km, path loss "
        f"{out['path_loss_dB']:.2f} dB, T_sys {out['system_noise_temperature_K']:.0f} K"
    )
    budget = (
        f"C/N0 {out['c_n0_dB_Hz']:.2f} dB-Hz, Eb/N0 {out['eb_n0_dB']:.2f} dB, SNR {out['snr_dB']:.2f} dB, "
        f"BER {out['ber']:.2e} ({out['modulation']}); margin {out['margin_dB']:+.2f} dB at BER "
        f"{out['target_ber']:g}"
    )
    lines = [head, budget]
    if "passes" in out:
        lines.append(
            f"{out['n_passes']} passes above {out['elevation_mask_deg']:g} deg in {out['duration_h']:g} h over "
            f"{out['station']}, {out['contact_s'] / 60.0:.1f} min of contact"
        )
        for ps in out["passes"]:
            lines.append(
                f"  AOS {ps['aos_utc']}  LOS {ps['los_utc']}  {ps['duration_s'] / 60.0:5.1f} min  "
                f"max elevation {ps['max_elevation_deg']:5.1f} deg"
            )
    print_summary(out, args.json, "\n".join(lines))
    return 0


def _link_files(scn, result, stage) -> None:
    from deorbit.analysis.link_plots import write_link_outputs

    write_link_outputs(scn, result, stage)


def _score_files(result, stage) -> None:
    from deorbit.analysis.score_plots import write_score_outputs

    write_score_outputs(result, stage)


def _thermal_files(table, stage) -> None:
    from deorbit.analysis.thermal_plots import write_thermal_outputs

    write_thermal_outputs(table, stage)


def add_thermal(p) -> None:
    p.add_argument("--altitude-km", type=finite_float, default=400.0, help="orbit altitude, > 0 (default: 400)")
    p.add_argument("--albedo", type=finite_float, default=0.30, help="Earth albedo factor, 0 to 1 (default: 0.3)")
    p.add_argument(
        "--earth-ir-W-m2",
        dest="earth_ir_W_m2",
        type=finite_float,
        default=237.0,
        help="Earth infrared exitance, 0 to 1000 W/m^2 (default: 237)",
    )
    p.add_argument(
        "-o", "--out", metavar="DIR", help="also write summary.json and the boom temperature figure"
    )
    p.add_argument("--json", action="store_true", help="print the table as JSON")
    p.set_defaults(func=_cmd_thermal)


def _cmd_thermal(args) -> int:
    from deorbit.analysis.thermal import MAX_ALTITUDE_KM, MAX_EARTH_IR_W_M2, format_table, thermal_table
    from deorbit.errors import InputError

    if not 0.0 < args.altitude_km <= MAX_ALTITUDE_KM:
        raise InputError(
            f"--altitude-km must be > 0 and <= {MAX_ALTITUDE_KM:g} km, got {args.altitude_km:g}"
        )
    if not 0.0 <= args.albedo <= 1.0:
        raise InputError(f"--albedo must be between 0 and 1, got {args.albedo:g}")
    if not 0.0 <= args.earth_ir_W_m2 <= MAX_EARTH_IR_W_M2:
        raise InputError(
            f"--earth-ir-W-m2 must be between 0 and {MAX_EARTH_IR_W_M2:g} W/m^2, got {args.earth_ir_W_m2:g}"
        )
    table = with_outputs(
        args.out, lambda: thermal_table(args.altitude_km, args.albedo, args.earth_ir_W_m2), _thermal_files
    )
    print_summary(table, args.json, format_table(table))
    return 0


def add_score(p) -> None:
    p.add_argument(
        "dirs",
        nargs="+",
        metavar="RESULTS_DIR",
        help="one mission: a p2 run directory, d3_attitude run directories and/or a directory with d3_results.json",
    )
    p.add_argument(
        "--rpm-as-printed",
        action="store_true",
        help="score '< 1 RPM' at the printed 3 %% (the attitude objective then sums to 18 %%, not 20 %%)",
    )
    p.add_argument("-o", "--out", metavar="DIR", help="also write summary.json and the score figure")
    p.add_argument("--json", action="store_true", help="print the score as JSON")
    p.set_defaults(func=_cmd_score)


def _cmd_score(args) -> int:
    from deorbit.analysis.score import (
        RPM_WEIGHT_AS_PRINTED_PCT,
        RPM_WEIGHT_PCT,
        format_score,
        outcome_from_dirs,
        score,
    )

    def compute():
        outcome = outcome_from_dirs(args.dirs)
        result = score(
            outcome, rpm_weight_pct=RPM_WEIGHT_AS_PRINTED_PCT if args.rpm_as_printed else RPM_WEIGHT_PCT
        )
        result["dirs"] = list(args.dirs)
        return result

    result = with_outputs(args.out, compute, _score_files)
    print_summary(result, args.json, format_score(result))
    return 0


__all__ = ["add_floquet", "add_link", "add_power", "add_score", "add_thermal"]
