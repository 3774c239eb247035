"""deorbit benchmarks: prints figures and writes benchmarks/BENCHMARKS.md (and results.json).

    python benchmarks/run_benchmarks.py [--quick] [--skip-campaign]

Measures (release build, this machine): environment model cost per call (Rust example
`bench_models`), the 14-day orbit propagation of issue 2 with its tolerance check, the 20-day P1
electrospray run of issue 3 with its step-halving check, the Floquet sweep, and campaign throughput
(issue 4). Peer figures (Orekit, Basilisk) come from `benchmarks/peers/results.json` when present
(measured on this machine by `benchmarks/peers/*.py`), else the figures quoted in the issues.
Timings are the minimum of several repeats (these machines are noisy).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cases  # benchmarks/cases.py: the reference propagations
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DAY_S = 86400.0
HOUR_S = 3600.0
sys.path.insert(0, str(ROOT / "tests"))


def best_of(n, fn):
    best, out = math.inf, None
    for _ in range(n):
        t0 = time.process_time()
        out = fn()
        best = min(best, time.process_time() - t0)
    return best, out


def model_costs() -> dict:
    p = subprocess.run(
        ["cargo", "run", "--release", "-q", "-p", "deorbit-core", "--example", "bench_models"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(p.stdout.strip().splitlines()[-1])


def propagation_14d(reps: int) -> dict:
    import deorbit

    case = cases.REFERENCE_14D
    r, v = cases.initial_state(case)
    # the case without its tolerance: this scan is what chose it
    kw = {k: val for k, val in case["kw"].items() if k not in ("rtol", "atol_m")}

    def final(rtol):
        res = deorbit.propagate(cases.EPOCH, r, v, case["span_s"], rtol=rtol, atol_m=rtol * 1e6, **kw)
        return np.array(res["final_state"][:3]), res

    rows = []
    for rtol in (1e-8, 5e-9, 2e-9, 1e-9, 5e-10, 2e-10, 1e-10, 5e-11, 2e-11, 1e-11):  # 1-2-5 steps
        a, res = final(rtol)
        b, _ = final(rtol / 10)
        shift = float(np.linalg.norm(a - b))
        rows.append(
            {
                "rtol": rtol,
                "final_shift_vs_tenfold_tighter_m": shift,
                "steps": res["n_steps"],
                "evals": res["n_evals"],
            }
        )
    # the loosest rtol from which every tighter one in the scan also moves < 1 m (guards against a
    # shift that is small by accident)
    chosen = None
    for row in reversed(rows):
        if row["final_shift_vs_tenfold_tighter_m"] >= 1.0:
            break
        chosen = row["rtol"]
    if chosen is None:
        raise RuntimeError("no scanned rtol converges to < 1 m; extend the scan")
    cpu, (_, res) = best_of(reps, lambda: final(chosen))
    return {
        "rtol": chosen,
        "cpu_s": cpu,
        "steps": res["n_steps"],
        "evals": res["n_evals"],
        "final_altitude_km": float(res["altitude_m"][-1]) / 1000.0,
        "tolerance_scan": rows,
    }


def p1_20d(reps: int, days: float) -> dict:
    from deorbit.scenario import load_scenario
    from deorbit.sims.p1 import job as p1

    scn = load_scenario(ROOT / "scenarios/p1/electrospray.toml")

    def run(sub_t=1, sub_m=1):
        s = scn.model_copy(
            update={
                "simulation": scn.simulation.model_copy(
                    update={"substeps_torquer": sub_t, "substeps_measure": sub_m, "duration_days": days}
                )
            }
        )
        return p1.simulate(s)["summary"]

    cpu, base = best_of(reps, run)
    half = run(2, 2)
    rel = abs(half["final_perigee_altitude_m"] - base["final_perigee_altitude_m"]) / (
        base["initial_perigee_altitude_m"] - base["final_perigee_altitude_m"]
    )
    return {
        "days": days,
        "cpu_s": cpu,
        "steps": base["steps"],
        "final_perigee_km": base["final_perigee_altitude_m"] / 1e3,
        "final_perigee_km_half_step": half["final_perigee_altitude_m"] / 1e3,
        "halving_change_of_perigee_drop": rel,
        "deorbited": base["deorbited"],
    }


def floquet_sweep(reps: int) -> dict:
    from deorbit.analysis.floquet import analyse, wx_grid_deg_s
    from deorbit.scenario import load_scenario

    scn = load_scenario(ROOT / "scenarios/p1/electrospray.toml")
    grid = wx_grid_deg_s(-10, 10, 0.1)
    cpu, res = best_of(reps, lambda: analyse(scn, grid, ("as_printed",)))
    return {"points": len(grid), "cpu_s": cpu, "stable": bool(res["variants"]["as_printed"]["stable"])}


def campaign(runs: int) -> dict:
    text = (ROOT / "scenarios/p1/montecarlo.toml").read_text()
    text = text.replace("runs = 1000", f"runs = {runs}").replace(
        'base = "electrospray.toml"', f'base = "{ROOT / "scenarios/p1/electrospray.toml"}"'
    )
    with tempfile.TemporaryDirectory() as d:
        f = Path(d) / "c.toml"
        f.write_text(text)
        t0 = time.perf_counter()
        subprocess.run(
            [
                sys.executable,
                "-m",
                "deorbit.cli",
                "campaign",
                "run",
                str(f),
                "-o",
                str(Path(d) / "o"),
                "--quiet",
            ],
            check=True,
            capture_output=True,
        )
        wall = time.perf_counter() - t0
    return {
        "runs": runs,
        "workers": os.cpu_count(),
        "wall_s": wall,
        "runs_per_hour": runs / wall * HOUR_S,
        "projected_1000_runs_min": 1000 / (runs / wall) / 60,
    }


def peers(peer_python: str | None, orekit_data: str | None) -> dict:
    """Runs the peer scripts in this same invocation when a peer interpreter is given (see
    benchmarks/peers/README.md for its set-up); else reads the committed measurement."""
    out: dict = {}
    here = ROOT / "benchmarks/peers"
    if peer_python:
        with tempfile.TemporaryDirectory() as d:
            cmd = [
                peer_python,
                str(here / "orekit_case_a.py"),
                "--mode",
                "java",
                "--orbit-type",
                "CARTESIAN",
                "--tol",
                "1e-4",
                "--repeats",
                "3",
                "--json",
                f"{d}/o.json",
            ]
            if orekit_data:
                cmd += ["--data", orekit_data]
            subprocess.run(cmd, check=True, capture_output=True, cwd=d)
            o = json.loads(Path(f"{d}/o.json").read_text())
            out["orekit_14d_cpu_s"] = o["steady_summary"]["cpu_s"]["min"]
            out["orekit_first_run_cpu_s"] = o["first"]["cpu_s"]
            out["orekit_final_geodetic_alt_km"] = o["final_geodetic_alt_km"]
            subprocess.run(
                [peer_python, str(here / "basilisk_case_a.py"), "--days", "14", "--step-s", "10"]
                + ["--repeats", "3", "--json", f"{d}/ba.json"],
                check=True,
                capture_output=True,
                cwd=d,
            )
            ba = json.loads(Path(f"{d}/ba.json").read_text())
            best = min(ba["runs"], key=lambda r: r["exec_cpu_s"])
            out["basilisk_14d_cpu_s"] = best["exec_cpu_s"]
            out["basilisk_14d_cpu_s_in_python_earth_rotation"] = best["exec_cpu_s_in_python_earthrot"]
            out["basilisk_final_geodetic_alt_km"] = ba["final_geodetic_alt_km"]
            subprocess.run(
                [
                    peer_python,
                    str(here / "basilisk_case_b.py"),
                    "--days",
                    "0.5",
                    "--repeats",
                    "3",
                    "--variant",
                    "full",
                    "--field",
                    "dipole",
                    "--json",
                    f"{d}/b.json",
                ],
                check=True,
                capture_output=True,
                cwd=d,
            )
            b = json.loads(Path(f"{d}/b.json").read_text())
            out["basilisk_p1_cpu_s_per_day"] = b["cpu_s_per_sim_day"]["min"]
            out["source"] = "measured in this run"
        return out
    f = here / "peers_results.json"
    if f.exists():
        d = json.loads(f.read_text())
        o = d["orekit"]["java_constant_msis_inputs (headline)"]["pooled"]
        out["orekit_14d_cpu_s"] = o["steady_process_cpu_s"]["min"]
        out["orekit_first_run_cpu_s"] = o["first_run_process_cpu_s"]["min"]
        out["basilisk_p1_cpu_s_per_day"] = d["basilisk"]["full_dipole"]["cpu_s_per_sim_day"]["min"]
        out["source"] = f"benchmarks/peers/peers_results.json ({d.get('generated', '')})"
    return out


def write_md(res: dict) -> str:
    m = res["models"]
    pr = res["propagation_14d"]
    p1 = res["p1_20d"]
    peer = res.get("peers", {})
    orekit = peer.get("orekit_14d_cpu_s")
    bsk = peer.get("basilisk_p1_cpu_s_per_day")
    lines = [
        "# Benchmarks",
        "",
        f"Measured {res['date']} on {res['machine']} by `python benchmarks/run_benchmarks.py` (release build, CPU time,",
        "best of several repeats; the machine is shared and noisy). Ratios are peer ÷ ours.",
        "",
        "## Environment models (issue 2), per call",
        "",
        "| model | ours | target |",
        "|---|---|---|",
        f"| IGRF-14, degree 13 | {m['igrf14_degree13_ns'] / 1000:.2f} µs | ≤ 1 µs |",
        f"| NRLMSISE-00 (gtd7d, 400–500 km) | {m['nrlmsise00_ns'] / 1000:.2f} µs | ≤ 2.5 µs |",
        f"| US76 | {m['us76_ns']:.0f} ns | ≤ 100 ns |",
        f"| J2–J4 gravity | {m['j2_j4_ns']:.0f} ns | ≤ 50 ns |",
        f"| GCRF→ITRF (cached precession–nutation) | {m['itrf_gcrf_cached_ns']:.0f} ns | — |",
        "",
        "## 14-day propagation (issue 2)",
        "",
        "400 km circular, 51.6°, Cd 2.2, A 0.05 m², m 2.6 kg, J2 + NRLMSISE-00 (F10.7 = F10.7a = 150, Ap = 4), DOP853.",
        f"Tolerance: the loosest rtol (1-2-5 scan) from which every tighter one moves the final position < 1 m when tightened tenfold: **rtol = {pr['rtol']:g}**.",
        "",
        "| rtol | final-position shift vs rtol/10 (m) | steps | evaluations |",
        "|---|---|---|---|",
    ]
    for row in pr["tolerance_scan"]:
        lines.append(
            f"| {row['rtol']:g} | {row['final_shift_vs_tenfold_tighter_m']:.3g} | {row['steps']} | {row['evals']} |"
        )
    orekit_txt = (
        f"{orekit:.2f} s steady, {peer['orekit_first_run_cpu_s']:.1f} s first run (JIT), measured here"
        if orekit
        else "≈ 4 s (quoted in issue 2)"
    )
    orekit_val = orekit or 4.0
    bsk_a = peer.get("basilisk_14d_cpu_s")
    bsk_a_txt = (
        f"{bsk_a:.2f} s measured here, {peer['basilisk_14d_cpu_s_in_python_earth_rotation']:.1f} s of it in"
        " the script's Python Earth-rotation module"
        if bsk_a
        else "≈ 2 s (quoted in issue 2)"
    )
    bsk_a_val = bsk_a or 2.0
    lines += [
        "",
        "| | CPU time | ratio peer/ours |",
        "|---|---|---|",
        f"| deorbit | **{pr['cpu_s']:.3f} s** (target ≤ 0.2 s) | 1 |",
        f"| Orekit DormandPrince853 | {orekit_txt} | {orekit_val / pr['cpu_s']:.0f}× |",
        f"| Basilisk RK4, 10 s steps | {bsk_a_txt} | {bsk_a_val / pr['cpu_s']:.0f}× |",
        "",
    ]
    alts = [("deorbit", pr.get("final_altitude_km"))]
    alts += [("Orekit", peer.get("orekit_final_geodetic_alt_km"))]
    alts += [("Basilisk", peer.get("basilisk_final_geodetic_alt_km"))]
    alts = [f"{name} {alt:.3f} km" for name, alt in alts if alt is not None]
    if len(alts) > 1:
        lines += ["Final geodetic altitude after 14 days: " + ", ".join(alts) + "."]
        if peer.get("basilisk_final_geodetic_alt_km") is not None:
            lines += [
                "Basilisk evaluates NRLMSISE-00 at the spherical altitude |r| − R_eq, up to 21 km below the",
                "geodetic one, so its air is denser and its orbit decays faster (`benchmarks/peers/README.md`).",
            ]
        lines += [""]
    lines += [
        "## P1 20-day electrospray run (issue 3)",
        "",
        "Full attitude dynamics, 4 s / 1 s duty cycle, RK4 steps of 4 s and 1 s (one per phase), IGRF-12, US76, J2.",
        "",
        f"* compute: **{p1['cpu_s']:.2f} s** for {p1['days']:g} days ({p1['steps']} steps); target ≤ 2 s",
        (
            f"* step halving (2 + 2 substeps): day-{p1['days']:g} perigee {p1['final_perigee_km']:.3f} km → "
            f"{p1['final_perigee_km_half_step']:.4f} km, i.e. {100 * p1['halving_change_of_perigee_drop']:.1e} % of the "
            "perigee drop (target < 0.5 %)"
        ),
    ]
    bsk_txt = f"{bsk:.2f} CPU-s/day measured here" if bsk else "1.6–6.4 CPU-s/day (quoted in issue 3)"
    lo, hi = (bsk, bsk) if bsk else (1.6, 6.4)
    per_day = p1["cpu_s"] / p1["days"]
    lines += [
        f"* per simulated day: {per_day:.3f} CPU-s; Basilisk (1 s RK4): {bsk_txt} → ratio "
        + (f"{lo / per_day:.0f}×" if lo == hi else f"{lo / per_day:.0f}–{hi / per_day:.0f}×"),
        "",
        "## Floquet sweep (issue 4)",
        "",
        f"{res['floquet']['points']} spin rates, reduced 4-state model, IGRF-12 frozen orbit: {res['floquet']['cpu_s']:.2f} s",
        "",
    ]
    if "campaign" in res:
        c = res["campaign"]
        lines += [
            "## Campaign throughput (issue 4)",
            "",
            f"{c['runs']}-run subset of the P1 Table 2 campaign on {c['workers']} local workers: {c['wall_s']:.0f} s wall,",
            (
                f"**{c['runs_per_hour']:.0f} runs/hour**, i.e. the 1000-run campaign in ≈ {c['projected_1000_runs_min']:.0f} min "
                "(target ≤ 30 min; the paper used an HPC cluster)."
            ),
            "",
        ]
    if peer:
        lines += [
            "## Peer measurements",
            "",
            (
                f"Source: {peer.get('source', '?')}. Set-up, exact cases and what differs from ours: "
                "`benchmarks/peers/README.md`."
            ),
            "",
            "```",
            json.dumps(peer, indent=2),
            "```",
            "",
        ]
    return "\n".join(lines)


def keep_other_sections(old: str, new: str) -> str:
    """The `## ` sections of the old file that this script does not write (written by other benchmark
    scripts, e.g. startup.py and same_run.py), appended unchanged."""
    ours = {line for line in new.splitlines() if line.startswith("## ")}
    kept: list[str] = []
    keep = False
    for line in old.splitlines():
        if line.startswith("## "):
            keep = line not in ours
        if keep:
            kept.append(line)
    return ("\n\n" + "\n".join(kept).rstrip() + "\n") if kept else "\n"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="fewer repeats, 2-day P1 run, 10-run campaign")
    ap.add_argument("--skip-campaign", action="store_true")
    ap.add_argument(
        "--peer-python", help="interpreter with orekit-jpype and bsk (benchmarks/peers/README.md)"
    )
    ap.add_argument("--orekit-data", help="orekit-data folder for the Orekit peer")
    a = ap.parse_args()
    reps = 1 if a.quick else 3
    res = {"date": time.strftime("%Y-%m-%d"), "machine": f"{platform.machine()} {os.cpu_count()} cores"}
    res["models"] = model_costs()
    print("models", res["models"], flush=True)
    res["propagation_14d"] = propagation_14d(reps)
    print("propagation", res["propagation_14d"], flush=True)
    res["p1_20d"] = p1_20d(reps, 2.0 if a.quick else 20.0)
    print("p1", res["p1_20d"], flush=True)
    res["floquet"] = floquet_sweep(reps)
    print("floquet", res["floquet"], flush=True)
    if not a.skip_campaign:
        res["campaign"] = campaign(10 if a.quick else 50)
        print("campaign", res["campaign"], flush=True)
    res["peers"] = peers(a.peer_python, a.orekit_data)
    print("peers", res["peers"], flush=True)
    (ROOT / "benchmarks/results.json").write_text(json.dumps(res, indent=2) + "\n")
    md = ROOT / "benchmarks/BENCHMARKS.md"
    md.write_text(write_md(res) + keep_other_sections(md.read_text() if md.exists() else "", write_md(res)))
    print("wrote benchmarks/BENCHMARKS.md")


if __name__ == "__main__":
    main()
