"""`deorbit propagate`: the orbit kind's command, an orbit propagated from the command line alone (no scenario
file), validated like an orbit scenario. Registered in :data:`deorbit.cli.COMMANDS`."""

from __future__ import annotations

from deorbit.cli_helpers import ELEMENT_FLAGS, add_elements_arg, dumps, elements_orbit, finite_float


def add_propagate(p) -> None:
    from deorbit.schema import tags

    p.add_argument("--epoch", required=True, help="ISO UTC epoch, e.g. 2018-01-01T00:00:00Z")
    p.add_argument("--r-gcrf-m", nargs=3, type=finite_float, metavar=("X", "Y", "Z"))
    p.add_argument("--v-gcrf-m-s", nargs=3, type=finite_float, metavar=("VX", "VY", "VZ"))
    add_elements_arg(p)
    p.add_argument("--duration-days", type=finite_float, required=True)
    p.add_argument("--gravity", choices=tags("gravity"), default="j2")
    p.add_argument("--atmosphere", choices=tags("atmosphere"), default="none")
    p.add_argument("--f107", type=finite_float)
    p.add_argument("--f107a", type=finite_float)
    p.add_argument("--ap", type=finite_float)
    p.add_argument("--cd", type=finite_float, default=2.2)
    p.add_argument("--area-m2", type=finite_float, default=0.0)
    p.add_argument("--mass-kg", type=finite_float, default=1.0)
    p.add_argument("--stop-altitude-km", type=finite_float)
    p.add_argument("--step-s", type=finite_float, default=60.0, help="output sampling interval")
    p.add_argument("--rtol", type=finite_float, default=1e-10)
    p.add_argument("--out", help="CSV file for the sampled trajectory")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=_cmd_propagate)


PROPAGATE_FLAGS = {
    "epoch": "--epoch",
    **ELEMENT_FLAGS,
    "orbit.r_gcrf_m": "--r-gcrf-m",
    "orbit.v_gcrf_m_s": "--v-gcrf-m-s",
    "orbit": "--elements",
    "spacecraft.mass_kg": "--mass-kg",
    "spacecraft.cd": "--cd",
    "spacecraft.area_m2": "--area-m2",
    "environment.f107": "--f107",
    "environment.f107a": "--f107a",
    "environment.ap": "--ap",
    "propagation.duration_days": "--duration-days",
    "propagation.stop_altitude_km": "--stop-altitude-km",
    "propagation.rtol": "--rtol",
    "output.sample_interval_s": "--step-s",
}
"""Where each field of the orbit scenario that `propagate` builds comes from on its command line."""


def propagate_scenario(args):
    """The `propagate` arguments as an orbit scenario, validated like a scenario file (the messages name
    the flags)."""
    from pydantic import ValidationError

    from deorbit.errors import InputError
    from deorbit.scenario import flag_errors, format_errors
    from deorbit.sims.orbit.scenario import OrbitScenario

    if args.elements is not None:
        if args.r_gcrf_m is not None or args.v_gcrf_m_s is not None:
            raise InputError(
                "invalid --elements: give either --elements or --r-gcrf-m/--v-gcrf-m-s, not both"
            )
        orbit = elements_orbit(args.elements)
    else:
        if args.r_gcrf_m is None or args.v_gcrf_m_s is None:
            raise InputError("invalid initial state: give --r-gcrf-m and --v-gcrf-m-s, or --elements")
        orbit = {"r_gcrf_m": list(args.r_gcrf_m), "v_gcrf_m_s": list(args.v_gcrf_m_s)}
    indices = {k: getattr(args, k) for k in ("f107", "f107a", "ap")}
    given = [k for k, v in indices.items() if v is not None]
    if given and len(given) < 3:
        raise InputError(
            f"invalid --{given[0]}: give all of --f107, --f107a and --ap (constant indices), or none of "
            "them (the shipped table)"
        )
    environment = {"gravity": args.gravity, "atmosphere": args.atmosphere}
    if given:
        environment.update(space_weather="constant", **indices)
    data = {
        "kind": "orbit",
        "epoch": args.epoch,
        "orbit": orbit,
        "spacecraft": {"mass_kg": args.mass_kg, "cd": args.cd, "area_m2": args.area_m2},
        "environment": environment,
        "propagation": {
            "duration_days": args.duration_days,
            "stop_altitude_km": args.stop_altitude_km,
            "rtol": args.rtol,
        },
        "output": {"sample_interval_s": args.step_s},
    }
    try:
        return OrbitScenario.model_validate(data)
    except ValidationError as exc:
        lines = flag_errors(exc, PROPAGATE_FLAGS)
        raise InputError("; ".join(lines) if lines else format_errors(exc, "propagate")) from None


def _cmd_propagate(args) -> int:
    import numpy as np

    from deorbit._io import check_output_file, write_table
    from deorbit.orbit import state_columns
    from deorbit.sims.orbit.job import simulate
    from deorbit.sims.units import DAY_S

    scn = propagate_scenario(args)
    if args.out:
        from pathlib import Path

        from deorbit.errors import InputError

        suffix = Path(args.out).suffix
        if suffix and suffix.lower() != ".csv":
            raise InputError(
                f"invalid --out {args.out!r}: propagate writes CSV; name a .csv file (or none: "
                f"--out traj writes traj.csv), not {suffix}"
            )
        check_output_file(_with_suffix(args.out, ".csv"), "--out")
    res, _ = simulate(scn)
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
        print(dumps(summary))
    else:
        rt = summary["reentry_time_s"]
        print(
            f"final altitude {summary['final_altitude_km']:.3f} km after {summary['final_t_s'] / DAY_S:.4f} days"
            + ("" if rt is None else f"; re-entry at {rt / DAY_S:.4f} days")
        )
    return 0


def _with_suffix(path: str, suffix: str):
    """``path`` with ``suffix`` as `write_table` names its file (``--out traj`` writes ``traj.csv``)."""
    from pathlib import Path

    return Path(path).with_suffix(suffix)


__all__ = ["PROPAGATE_FLAGS", "add_propagate", "propagate_scenario"]
