"""Start-up time of the `deorbit` command: prints figures (nothing is asserted).

    python benchmarks/startup.py [-n 21] [--detail] [--top 12]

Runs, in interleaved rounds so that background load hits each command alike, fresh subprocesses of

* `python -c pass` (the floor: interpreter and site start-up on this machine),
* `deorbit --version`,
* `deorbit env field --lat-deg 45 --lon-deg 10 --alt-km 400 --date 2018-01-01 --json`,

and prints the median and minimum wall time of each, and each command's median minus the floor's.
"Cold-ish": every run is a new interpreter, but the OS file cache is warm (one discarded warm-up round).
Whether Python may cache bytecode is inherited from the environment (PYTHONDONTWRITEBYTECODE), and
printed, because with it set every run recompiles the package's own modules.

`--detail` also times, inside one fresh interpreter, `import deorbit`, `import deorbit.cli`, building the
parser and the first and second IGRF queries; `--top K` lists the K slowest imports (self time) of the
field command from `python -X importtime`.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

FIELD_ARGS = ["env", "field", "--lat-deg", "45", "--lon-deg", "10", "--alt-km", "400"]
FIELD_ARGS += ["--date", "2018-01-01", "--json"]
BUDGET_S = 0.15  # the start-up target for both commands on the development machine
MS_PER_S = 1000.0

_DETAIL = """
import time
t0 = time.perf_counter()
import deorbit
t1 = time.perf_counter()
import deorbit.cli as cli
t2 = time.perf_counter()
cli.build_parser()
t3 = time.perf_counter()
from deorbit import _native
_native.field_ned_nt("igrf14", "2018-01-01", 45.0, 10.0, 400.0)
t4 = time.perf_counter()
_native.field_ned_nt("igrf14", "2018-01-01", 45.0, 10.0, 400.0)
t5 = time.perf_counter()
print(t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4)
"""


def deorbit_command() -> list[str]:
    """The installed console script beside this interpreter, else the same entry point through -c."""
    script = Path(sys.executable).with_name("deorbit")
    if script.is_file():
        return [sys.executable, str(script)]
    return [sys.executable, "-c", "import sys; from deorbit.cli import main; sys.exit(main())"]


def wall_s(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def measure(commands: dict[str, list[str]], n: int) -> dict[str, list[float]]:
    for cmd in commands.values():  # warm-up round (file cache), discarded
        wall_s(cmd)
    times: dict[str, list[float]] = {name: [] for name in commands}
    for _ in range(n):
        for name, cmd in commands.items():
            times[name].append(wall_s(cmd))
    return times


def detail(n: int) -> None:
    rows = []
    for _ in range(n):
        out = subprocess.run([sys.executable, "-c", _DETAIL], check=True, capture_output=True, text=True)
        rows.append([float(x) for x in out.stdout.split()])
    labels = ["import deorbit", "import deorbit.cli", "build_parser()", "first IGRF call", "second IGRF call"]
    print(f"\nin-process pieces (median of {n} fresh interpreters):")
    for i, label in enumerate(labels):
        print(f"  {label:<20} {statistics.median(r[i] for r in rows) * MS_PER_S:7.2f} ms")


def top_imports(k: int) -> None:
    cmd = [sys.executable, "-X", "importtime", *deorbit_command()[1:], *FIELD_ARGS]
    err = subprocess.run(cmd, check=True, capture_output=True, text=True).stderr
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
    args = ap.parse_args()

    deorbit = deorbit_command()
    commands = {
        "python -c pass": [sys.executable, "-c", "pass"],
        "deorbit --version": [*deorbit, "--version"],
        "deorbit env field ... --json": [*deorbit, *FIELD_ARGS],
    }
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"python {sys.version.split()[0]}, {os.cpu_count()} CPUs, load average {load:.2f}")
    print(
        f"PYTHONDONTWRITEBYTECODE={os.environ.get('PYTHONDONTWRITEBYTECODE', '')!r}; runs per command: {args.n}"
    )
    times = measure(commands, args.n)
    floor_s = statistics.median(times["python -c pass"])
    print(f"\n{'command':<30} {'median':>9} {'min':>9} {'median-floor':>13}")
    for name, ts in times.items():
        med = statistics.median(ts)
        print(
            f"{name:<30} {med * MS_PER_S:7.1f} ms {min(ts) * MS_PER_S:6.1f} ms"
            f" {(med - floor_s) * MS_PER_S:10.1f} ms"
        )
    print(f"(budget: {BUDGET_S * MS_PER_S:.0f} ms wall for each deorbit command)")
    if args.detail:
        detail(args.n)
    if args.top:
        top_imports(args.top)


if __name__ == "__main__":
    main()
