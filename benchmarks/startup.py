"""Start-up time of the `deorbit` command: prints figures (nothing is asserted).

    python benchmarks/startup.py [-n 21] [--detail] [--top 12]

Runs, in interleaved rounds so that background load hits each command alike, fresh subprocesses of

* `python -c pass` (the floor: interpreter and site start-up on this machine),
* `deorbit --version`,
* `deorbit --help` (every command listed from the command table, none of their modules imported),
* `deorbit env field --lat-deg 45 --lon-deg 10 --alt-km 400 --date 2018-01-01 --json`,

and prints the median and minimum wall time of each, each command's median minus the floor's, and the
median CPU time (user + system) of the child, which background load disturbs less than wall time.
"Cold-ish": every run is a new interpreter, but the OS file cache is warm (one discarded warm-up round).
Whether Python may cache bytecode is inherited from the environment (PYTHONDONTWRITEBYTECODE, printed:
with it set every run recompiles the package's own modules); `--bytecode-cache DIR` lets the children
cache it under DIR instead (PYTHONPYCACHEPREFIX), as an installed package would.

`--baseline DIR` also runs the deorbit commands with DIR first on PYTHONPATH (e.g. an older checkout's
`python/` folder with the native module copied in), interleaved with the others, for a fair before/after.
`--detail` also times, inside one fresh interpreter, `import deorbit`, `import deorbit.cli`, building the
parser for the field command and the first and second IGRF queries; `--top K` lists the K slowest imports
(self time) of the field command from `python -X importtime`.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

FIELD_ARGS = ["env", "field", "--lat-deg", "45", "--lon-deg", "10", "--alt-km", "400"]
FIELD_ARGS += ["--date", "2018-01-01", "--json"]
BUDGET_S = 0.15  # the start-up target for each deorbit command on the development machine
MS_PER_S = 1000.0

_DETAIL = """
import time
t0 = time.perf_counter()
import deorbit
t1 = time.perf_counter()
import deorbit.cli as cli
t2 = time.perf_counter()
cli.build_parser({argv!r})
t3 = time.perf_counter()
from deorbit import _native
_native.field_ned_nT("igrf14", "2018-01-01", 45.0, 10.0, 400.0)
t4 = time.perf_counter()
_native.field_ned_nT("igrf14", "2018-01-01", 45.0, 10.0, 400.0)
t5 = time.perf_counter()
print(t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4)
"""


def deorbit_command() -> list[str]:
    """The installed console script beside this interpreter, else the same entry point through -c."""
    script = Path(sys.executable).with_name("deorbit")
    if script.is_file():
        return [sys.executable, str(script)]
    return [sys.executable, "-c", "import sys; from deorbit.cli import main; sys.exit(main())"]


def children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def timed_run(cmd: list[str], env: dict[str, str]) -> tuple[float, float]:
    """(wall, CPU) seconds of one subprocess."""
    cpu0, t0 = children_cpu_s(), time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, env=env)
    return time.perf_counter() - t0, children_cpu_s() - cpu0


def measure(commands: dict[str, tuple[list[str], dict[str, str]]], n: int) -> dict[str, list[tuple]]:
    for cmd, env in commands.values():  # warm-up round (file cache, bytecode cache), discarded
        timed_run(cmd, env)
    times: dict[str, list[tuple]] = {name: [] for name in commands}
    for _ in range(n):
        for name, (cmd, env) in commands.items():
            times[name].append(timed_run(cmd, env))
    return times


def detail(n: int, env: dict[str, str]) -> None:
    rows = []
    code = _DETAIL.format(argv=FIELD_ARGS)
    for _ in range(n):
        out = subprocess.run(
            [sys.executable, "-c", code], check=True, capture_output=True, text=True, env=env
        )
        rows.append([float(x) for x in out.stdout.split()])
    labels = [
        "import deorbit",
        "import deorbit.cli",
        "build_parser(field)",
        "first IGRF call",
        "second IGRF call",
    ]
    print(f"\nin-process pieces (median of {n} fresh interpreters):")
    for i, label in enumerate(labels):
        print(f"  {label:<20} {statistics.median(r[i] for r in rows) * MS_PER_S:7.2f} ms")


def top_imports(k: int, env: dict[str, str]) -> None:
    cmd = [sys.executable, "-X", "importtime", *deorbit_command()[1:], *FIELD_ARGS]
    err = subprocess.run(cmd, check=True, capture_output=True, text=True, env=env).stderr
    rows = []
    for line in err.splitlines():
        parts = line.removeprefix("import time:").split("|")
        if len(parts) == 3 and parts[0].strip().isdigit():
            rows.append((int(parts[0]), int(parts[1]), parts[2].rstrip()))
    print("\nslowest imports of the field command (self / cumulative, us; one run, -X importtime):")
    for self_us, cum_us, name in sorted(rows, reverse=True)[:k]:
        print(f"  {self_us:8d} {cum_us:9d}  {name.strip()}")
    heavy = sorted(
        {n.strip().split(".")[0] for _, _, n in rows} & {"numpy", "pydantic", "matplotlib", "pyarrow"}
    )
    print(f"  heavy packages imported: {', '.join(heavy) if heavy else 'none'}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-n", type=int, default=21, help="runs per command (default 21)")
    ap.add_argument("--detail", action="store_true", help="also time the in-process pieces")
    ap.add_argument("--top", type=int, default=0, metavar="K", help="also list the K slowest imports")
    ap.add_argument("--baseline", metavar="DIR", help="also run the deorbit commands with DIR first on PYTHONPATH")
    ap.add_argument("--bytecode-cache", metavar="DIR", help="let the children cache bytecode under DIR")
    args = ap.parse_args()

    env = dict(os.environ)
    if args.bytecode_cache:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        env["PYTHONPYCACHEPREFIX"] = str(Path(args.bytecode_cache).resolve())
    deorbit = deorbit_command()
    commands = {
        "python -c pass": ([sys.executable, "-c", "pass"], env),
        "deorbit --version": ([*deorbit, "--version"], env),
        "deorbit --help": ([*deorbit, "--help"], env),
        "deorbit env field ... --json": ([*deorbit, *FIELD_ARGS], env),
    }
    if args.baseline:
        base_env = {
            **env,
            "PYTHONPATH": os.pathsep.join(filter(None, [args.baseline, env.get("PYTHONPATH")])),
        }
        commands["baseline: deorbit --version"] = ([*deorbit, "--version"], base_env)
        commands["baseline: deorbit --help"] = ([*deorbit, "--help"], base_env)
        commands["baseline: deorbit env field"] = ([*deorbit, *FIELD_ARGS], base_env)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"python {sys.version.split()[0]}, {os.cpu_count()} CPUs, load average {load:.2f}")
    print(
        f"PYTHONDONTWRITEBYTECODE={env.get('PYTHONDONTWRITEBYTECODE', '')!r}, "
        f"PYTHONPYCACHEPREFIX={env.get('PYTHONPYCACHEPREFIX', '')!r}; runs per command: {args.n}"
    )
    times = measure(commands, args.n)
    floor_s = statistics.median(wall for wall, _ in times["python -c pass"])
    print(f"\n{'command':<30} {'median':>9} {'min':>9} {'median-floor':>13} {'CPU median':>11}")
    for name, ts in times.items():
        walls = [wall for wall, _ in ts]
        med = statistics.median(walls)
        cpu = statistics.median(c for _, c in ts)
        print(
            f"{name:<30} {med * MS_PER_S:6.1f} ms {min(walls) * MS_PER_S:6.1f} ms"
            f" {(med - floor_s) * MS_PER_S:10.1f} ms {cpu * MS_PER_S:8.1f} ms"
        )
    print(f"(budget: {BUDGET_S * MS_PER_S:.0f} ms wall for each deorbit command)")
    if args.detail:
        detail(args.n, env)
    if args.top:
        top_imports(args.top, env)


if __name__ == "__main__":
    main()
