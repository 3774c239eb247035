"""Ctrl-C of the long commands (issue 24): how long from SIGINT to the process's exit, with what exit status,
and whether anything was left behind. Prints figures (nothing is asserted).

    python benchmarks/interrupt.py [--case lifetime compliance mission] [--repeat 3]
                                   [--into-runs 0.5 2] [--at 3 8]

Each trial starts the command in a fresh interpreter (as a user would) with ``-o DIR`` in an empty folder and
sends SIGINT:

* ``lifetime``: `deorbit lifetime --runs 200` (a 400 km orbit from elements, space weather as-of, 2 workers),
  the signal ``--into-runs`` seconds after the runs' campaign has started (its manifest appears in the staged
  output), i.e. mid-campaign;
* ``compliance``: `deorbit compliance` of the 12U at 700 km with a 0.5 m² drag device, 200 runs, the signal
  ``--into-runs`` seconds into the runs of the disposed case;
* ``mission``: `deorbit mission scenarios/d3/mission.toml`, the signal ``--at`` seconds after the start
  (benchmarks/mission_interrupt.py has the mission's own figures: output written vs exit);
* ``fit`` (not in the default set): `deorbit lifetime --tle data/tle/delfi-pq_51074.tle --at 2023-06-01
  --runs 200`, the signal ``--at`` seconds after the start: in the reading of the history and the C_b fit.

Measured from the signal: ``exit_s`` (the process has ended); and after it, the exit status (130, or -2
where the signal came before Python's handler was installed) and ``left``: the entries of the folder other
than the output (a staged ``.DIR.tmp-*`` left behind would show here) and whether ``DIR`` itself exists (it
must not after an interrupted lifetime or compliance run: nothing half-written; an interrupted mission writes
its result so far, marked ``interrupted``, by design).
"""

from __future__ import annotations

import argparse
import glob
import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
POLL_S = 0.005
START_TIMEOUT_S = 300.0

ELEMENTS = ["--epoch", "2024-01-01T00:00:00Z", "--elements"]
CASES = {
    "lifetime": [
        "lifetime", *ELEMENTS, "6778", "0.0005", "51.6", "0", "0", "0",
        "--mass-kg", "3", "--area-m2", "0.03", "--cd", "2.2", "--runs", "200", "--workers", "2",
        "--no-plots", "--quiet",
    ],
    "compliance": [
        "compliance", *ELEMENTS, "7078", "0", "98.2", "0", "0", "0",
        "--mass-kg", "15", "--area-m2", "0.06", "--cd", "2.2", "--runs", "200", "--workers", "2",
        "--disposal", "drag-device", "--device-area-m2", "0.5", "--no-plots", "--quiet",
    ],
    "mission": ["mission", "scenarios/d3/mission.toml", "--no-plots", "--quiet"],
    "fit": [
        "lifetime", "--tle", "data/tle/delfi-pq_51074.tle", "--at", "2023-06-01T00:00:00Z", "--runs", "200",
        "--workers", "2", "--no-plots", "--quiet",
    ],
}
TIMED = ("mission", "fit")
"""The cases signalled ``--at`` seconds after the start (the others: ``--into-runs`` after their runs start)."""


def _runs_started(folder: Path) -> bool:
    """The runs' campaign has written its manifest in the staged output directory."""
    return bool(glob.glob(str(folder / ".*" / "runs" / "manifest.json")))


def trial(case: str, folder: Path, delay_s: float) -> dict:
    out = folder / "out"
    argv = [sys.executable, "-m", "deorbit.cli", *CASES[case], "-o", str(out)]
    started = time.perf_counter()
    proc = subprocess.Popen(argv, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if case in TIMED:
        while time.perf_counter() - started < delay_s and proc.poll() is None:
            time.sleep(POLL_S)
    else:
        while not _runs_started(folder) and proc.poll() is None:
            if time.perf_counter() - started > START_TIMEOUT_S:
                break
            time.sleep(POLL_S)
        runs_at = time.perf_counter()
        while time.perf_counter() - runs_at < delay_s and proc.poll() is None:
            time.sleep(POLL_S)
    if proc.poll() is not None:
        return {"case": case, "delay_s": delay_s, "finished_before_signal": True, "rc": proc.returncode}
    signalled = time.perf_counter()
    since_start = signalled - started
    proc.send_signal(signal.SIGINT)
    proc.wait()
    exited = time.perf_counter() - signalled
    err = proc.stderr.read()
    left = sorted(p.name for p in folder.iterdir() if p.name != "out")
    return {
        "case": case,
        "delay_s": delay_s,
        "signal_at_s": round(since_start, 2),
        "rc": proc.returncode,
        "exit_s": round(exited, 3),
        "out_exists": out.exists(),
        "left": left,
        "stderr_tail": err.strip().splitlines()[-1:] if err.strip() else [],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", nargs="*", default=["lifetime", "compliance", "mission"], choices=list(CASES))
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--into-runs", type=float, nargs="*", default=[0.5, 2.0],
                    help="lifetime/compliance: seconds after the runs have started")
    ap.add_argument("--at", type=float, nargs="*", default=[3.0, 8.0],
                    help="mission, fit: seconds after the start")
    args = ap.parse_args()
    # the children get SIGINT's default action, as a command started from a terminal does (see
    # benchmarks/mission_interrupt.py: a background shell would start them with SIGINT ignored)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    rows = []
    for r in range(args.repeat):
        for case in args.case:
            for delay in args.at if case in TIMED else args.into_runs:
                with tempfile.TemporaryDirectory() as tmp:
                    row = trial(case, Path(tmp), delay)
                row["repeat"] = r
                rows.append(row)
                print(json.dumps(row), flush=True)
    for case in args.case:
        done = [r for r in rows if r["case"] == case and not r.get("finished_before_signal")]
        values = [r["exit_s"] for r in done]
        if not values:
            continue
        over = sum(v > 1.0 for v in values)
        print(
            f"{case}: exit_s n={len(values)} median {statistics.median(values):.3f} s, min {min(values):.3f} s, "
            f"max {max(values):.3f} s, over 1 s: {over}; exit statuses {sorted({r['rc'] for r in done})}; "
            f"output left: {sum(r['out_exists'] for r in done)}, other entries left: "
            f"{sum(bool(r['left']) for r in done)}"
        )
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs")


if __name__ == "__main__":
    main()
