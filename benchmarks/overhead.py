"""The work around a P1 run's computation: prints figures (nothing is asserted).

    python benchmarks/overhead.py [-n 5] [--scenario scenarios/p1/electrospray.toml] [--format parquet]
                                  [--baseline OLD/python] [--no-bytecode-cache]

Runs, in fresh interpreters, what `deorbit run SCENARIO -o OUT --no-plots --quiet` runs (the CLI's
`main`), with each stage of the job timed by a wrapper: the interpreter and the imports up to the CLI, the
scenario load and validation, the core configuration, the core computation (`_native.p1_simulate`), the
output columns, the table write, and the rest (summary, staging, the imports made on the way). The
overhead is the whole process minus the core computation; the goal is ≤ 0.3 s for the 20-day
electrospray run. Wall and CPU time (the child's process time, all its threads) are both printed: CPU time is the figure
to read on a loaded machine. Also lists which heavy packages the run imported.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
GOAL_S = 0.3

_CHILD = r"""
import json, sys, time
def clocks():
    return time.perf_counter(), time.process_time()
marks = {"start": clocks()}
import deorbit.cli as cli
marks["import_cli"] = clocks()
stages = {}
def timed(module, name, stage):
    inner = getattr(module, name)
    def wrapper(*a, **k):
        w0, c0 = clocks()
        try:
            return inner(*a, **k)
        finally:
            w1, c1 = clocks()
            w, c = stages.get(stage, (0.0, 0.0))
            stages[stage] = (w + w1 - w0, c + c1 - c0)
    setattr(module, name, wrapper)
import deorbit.runner as runner, deorbit.sims.p1.job as job, deorbit._native as native
import deorbit.sims.p1.config as config
marks["import_job"] = clocks()
timed(runner, "load_scenario", "load + validate")
timed(job, "core_config", "core config")
timed(native, "p1_simulate", "core computation")
timed(job, "series_columns", "output columns")
timed(job, "write_table", "table write")
rc = cli.main(sys.argv[1:])
marks["end"] = clocks()
heavy = ("numpy", "pydantic", "pyarrow", "pandas", "matplotlib", "tqdm")
imported = sorted(h for h in heavy if h in sys.modules)
print(json.dumps({"rc": rc, "marks": marks, "stages": stages, "imported": imported}))
"""


def _children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def one_run(scenario: Path, fmt: str, env: dict[str, str]) -> dict:
    with tempfile.TemporaryDirectory(prefix="deorbit-overhead-") as tmp:
        argv = ["run", str(scenario), "-o", str(Path(tmp) / "out"), "--no-plots", "--quiet"]
        argv += ["--format", fmt]
        t0, c0 = time.perf_counter(), _children_cpu_s()
        done = subprocess.run(
            [sys.executable, "-c", _CHILD, *argv], capture_output=True, text=True, check=True, env=env
        )
        wall, cpu = time.perf_counter() - t0, _children_cpu_s() - c0
        size = sum(p.stat().st_size for p in (Path(tmp) / "out").iterdir())
    out = json.loads(done.stdout.strip().splitlines()[-1])
    if out["rc"] not in (0, None):
        raise SystemExit(f"deorbit run failed: {done.stderr[-2000:]}")
    out["process_wall_s"] = wall
    out["process_cpu_s"] = cpu
    out["bytes"] = size
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("-n", type=int, default=5, help="runs (medians are printed)")
    ap.add_argument("--scenario", type=Path, default=ROOT / "scenarios" / "p1" / "electrospray.toml")
    ap.add_argument("--format", default="parquet", choices=("parquet", "csv"))
    ap.add_argument(
        "--no-bytecode-cache",
        action="store_true",
        help="let the children recompile every module (as with PYTHONDONTWRITEBYTECODE=1) instead of "
        "caching bytecode in a temporary folder, as an installed package does",
    )
    ap.add_argument(
        "--baseline",
        type=Path,
        help="also run with DIR first on PYTHONPATH (an older checkout's python/ folder with the native "
        "module copied in), interleaved with this one",
    )
    args = ap.parse_args()
    labels = ["this checkout"] + ([f"baseline {args.baseline}"] if args.baseline else [])
    with tempfile.TemporaryDirectory(prefix="deorbit-pycache-") as cache:
        envs = []
        for label in labels:
            env = dict(os.environ)
            if label != labels[0]:
                env["PYTHONPATH"] = os.pathsep.join([str(args.baseline), env.get("PYTHONPATH", "")])
            if not args.no_bytecode_cache:
                env.pop("PYTHONDONTWRITEBYTECODE", None)
                env["PYTHONPYCACHEPREFIX"] = str(Path(cache) / str(len(envs)))
                one_run(args.scenario, args.format, env)  # fills the cache; not counted
            envs.append(env)
        runs: list[list[dict]] = [[] for _ in labels]
        for _ in range(args.n):  # interleaved: background load hits both alike
            for k, env in enumerate(envs):
                runs[k].append(one_run(args.scenario, args.format, env))
    cache_note = "no bytecode cache" if args.no_bytecode_cache else "bytecode cached"
    print(f"scenario {args.scenario.name}, format {args.format}, {args.n} fresh processes each, {cache_note}")
    for label, these in zip(labels, runs):
        report(label, these)


def report(label: str, runs: list[dict]) -> None:
    def med(values):
        return statistics.median(values)

    rows: list[tuple[str, float, float]] = []
    m = [r["marks"] for r in runs]
    rows.append(
        (
            "imports up to deorbit.cli (in-process)",
            *[med([x["import_cli"][k] - x["start"][k] for x in m]) for k in (0, 1)],
        )
    )
    rows.append(
        (
            "imports of the runner and the P1 job",
            *[med([x["import_job"][k] - x["import_cli"][k] for x in m]) for k in (0, 1)],
        )
    )
    for stage in ("load + validate", "core config", "core computation", "output columns", "table write"):
        rows.append((stage, *[med([r["stages"].get(stage, (0.0, 0.0))[k] for r in runs]) for k in (0, 1)]))
    main_s = [
        [x["end"][k] - x["import_job"][k] - sum(v[k] for v in r["stages"].values()) for r, x in zip(runs, m)]
        for k in (0, 1)
    ]
    rows.append(("rest of the job (summary, staging, lazy imports)", med(main_s[0]), med(main_s[1])))
    core = [[r["stages"]["core computation"][k] for r in runs] for k in (0, 1)]
    in_process = [[x["end"][k] - x["start"][k] for x in m] for k in (0, 1)]
    overhead_in = [med([a - b for a, b in zip(in_process[k], core[k])]) for k in (0, 1)]
    whole = med([r["process_wall_s"] for r in runs])
    whole_cpu = med([r["process_cpu_s"] - r["stages"]["core computation"][1] for r in runs])
    print(f"\n{label} (medians)")
    print(f"{'stage':52s} {'wall s':>8s} {'CPU s':>8s}")
    for name, w, c in rows:
        print(f"{name:52s} {w:8.3f} {c:8.3f}")
    print(f"{'in-process total minus core computation':52s} {overhead_in[0]:8.3f} {overhead_in[1]:8.3f}")
    print(
        f"whole process (wall, interpreter start included): {whole:.3f} s; core {med(core[0]):.3f} s; "
        f"overhead {whole - med(core[0]):.3f} s"
    )
    print(f"whole process CPU minus core CPU: {whole_cpu:.3f} s (goal ≤ {GOAL_S} s)")
    print(f"output bytes: {runs[0]['bytes']}; heavy packages imported: {', '.join(runs[0]['imported'])}")


if __name__ == "__main__":
    main()
