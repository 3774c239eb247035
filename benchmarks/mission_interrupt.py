"""Ctrl-C of a mission: how long from SIGINT to the output on disk and to the process's exit. Prints figures
(nothing is asserted).

    python benchmarks/mission_interrupt.py [--at 1.5 3 5 8 12] [--repeat 1] [--trace]
                                           [--during-guidance N [--baseline]] [--scenario FILE]

Starts `deorbit mission SCENARIO -o DIR --quiet` (a fresh interpreter, as a user would), sends SIGINT after
each of the ``--at`` delays (seconds from the start, so some land in the start-up and some in the run), and
measures, from the signal: ``written`` (DIR/summary.json appears, i.e. the staged output moved into place,
polled every 2 ms) and ``exit`` (the process ends). Also prints the exit status and the summary's
``interrupted`` flag, and the median and the worst of each figure. ``--during-guidance N`` adds N trials with
the signal 0.2 s into the first guidance generation (``--baseline``: each beside one whose generation cannot
be stopped, as before the core asked its progress callback). With ``--trace``, the child runs with
``-X importtime`` and the modules it imported after the signal are listed (what the teardown costs).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
POLL_S = 0.002


# --during-guidance: the child sends itself SIGINT GUIDANCE_DELAY_S into its first guidance generation and
# writes the time it did (the mission deployed just above the targeting horizon, so that guidance comes early)
GUIDANCE_DELAY_S = 0.2
_GUIDANCE_CHILD = f"""
import os, signal, sys, threading, time
from deorbit import _native
real, fired = _native.MissionGuidance, []
def first_generation(*a, **k):
    def fire():
        time.sleep({GUIDANCE_DELAY_S})
        with open(sys.argv[3], "w") as f:
            f.write(repr(time.time()))
        os.kill(os.getpid(), signal.SIGINT)
    if not fired:
        fired.append(1)
        threading.Thread(target=fire, daemon=True).start()
    if sys.argv[4] == "no-cancel":  # as before the generation could be stopped: its progress not given
        k.pop("progress", None)
    return real(*a, **k)
_native.MissionGuidance = first_generation
from deorbit.cli import main
sys.exit(main(["mission", sys.argv[1], "-o", sys.argv[2], "--quiet"]))
"""


def guidance_trial(scenario: Path, out: Path, cancel: bool = True) -> dict:
    stamp = out.with_suffix(".sigint")
    mode = "cancel" if cancel else "no-cancel"
    argv = [sys.executable, "-c", _GUIDANCE_CHILD, str(scenario), str(out), str(stamp), mode]
    proc = subprocess.Popen(argv, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    written = None
    while proc.poll() is None:
        if written is None and (out / "summary.json").exists():
            written = time.time()
        time.sleep(POLL_S)
    exited = time.time()
    proc.stderr.read()
    if not stamp.exists():
        return {"during_guidance": mode, "rc": proc.returncode, "no_generation": True}
    signalled = float(stamp.read_text())
    summary = json.loads((out / "summary.json").read_text()) if (out / "summary.json").exists() else {}
    return {
        "during_guidance": mode,
        "rc": proc.returncode,
        "written_s": (written or exited) - signalled,
        "exit_s": exited - signalled,
        "interrupted": summary.get("interrupted"),
        "elapsed_days": summary.get("mission_elapsed_days"),
        "final_phase": summary.get("final_phase"),
    }


def early_guidance_scenario(scenario: str) -> Path:
    """The scenario deployed at 310 km (just above its targeting horizon), beside the original's files."""
    text = (ROOT / scenario).read_text(encoding="utf-8")
    text, n = re.subn(r"(?m)^deploy_altitude_km = [0-9.]+", "deploy_altitude_km = 310.0", text)
    assert n == 1, "the scenario has no deploy_altitude_km line"
    path = (ROOT / scenario).parent / f".bench-early-guidance-{os.getpid()}.toml"
    path.write_text(text, encoding="utf-8")
    return path


def trial(scenario: str, at_s: float, out: Path, trace: bool) -> dict:
    argv = [
        sys.executable,
        *(["-X", "importtime"] if trace else []),
        "-m",
        "deorbit.cli",
        "mission",
        scenario,
        "-o",
        str(out),
        "--quiet",
    ]
    started = time.perf_counter()
    proc = subprocess.Popen(argv, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    while time.perf_counter() - started < at_s and proc.poll() is None:
        time.sleep(POLL_S)
    if proc.poll() is not None:
        return {"at_s": at_s, "finished_before_signal": True}
    signalled = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    written = None
    while proc.poll() is None:
        if written is None and (out / "summary.json").exists():
            written = time.perf_counter() - signalled
        time.sleep(POLL_S)
    exited = time.perf_counter() - signalled
    if written is None and (out / "summary.json").exists():
        written = exited
    err = proc.stderr.read()
    summary = json.loads((out / "summary.json").read_text()) if (out / "summary.json").exists() else {}
    row = {
        "at_s": at_s,
        "rc": proc.returncode,
        "written_s": written,
        "exit_s": exited,
        "interrupted": summary.get("interrupted"),
        "elapsed_days": summary.get("mission_elapsed_days"),
    }
    if trace:
        row["late_imports"] = [
            line.split("|")[-1].strip()
            for line in err.splitlines()
            if line.startswith("import time:") and "|" in line
        ][-15:]
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--at", type=float, nargs="*", default=[1.5, 3.0, 5.0, 8.0, 12.0])
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--scenario", default="scenarios/d3/mission.toml")
    ap.add_argument("--trace", action="store_true")
    ap.add_argument(
        "--during-guidance",
        type=int,
        default=0,
        metavar="N",
        help="also N trials with SIGINT during the first guidance generation",
    )
    ap.add_argument(
        "--baseline",
        action="store_true",
        help="with --during-guidance, interleave trials whose generation cannot be stopped (as before)",
    )
    args = ap.parse_args()
    # the children get SIGINT's default action, as a command started from a terminal does (started in the
    # background of a non-interactive shell, this script inherits SIGINT ignored, and so would they: an
    # ignored SIGINT survives exec, a handled one is reset to the default)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.repeat):
            for k, at_s in enumerate(args.at):
                row = trial(args.scenario, at_s, Path(tmp) / f"run-{r}-{k}", args.trace)
                rows.append(row)
                print(json.dumps(row), flush=True)
        if args.during_guidance:
            early = early_guidance_scenario(args.scenario)
            try:
                for r in range(args.during_guidance):
                    for cancel in (True, False) if args.baseline else (True,):
                        row = guidance_trial(early, Path(tmp) / f"guidance-{r}-{cancel}", cancel)
                        rows.append(row)
                        print(json.dumps(row), flush=True)
            finally:
                early.unlink()
    done = [r for r in rows if not r.get("finished_before_signal") and not r.get("no_generation")]
    for key in ("written_s", "exit_s"):
        for label, picked in (
            ("in the run", [r for r in done if not r.get("during_guidance")]),
            ("during a generation", [r for r in done if r.get("during_guidance") == "cancel"]),
            (
                "during a generation, not stoppable (before)",
                [r for r in done if r.get("during_guidance") == "no-cancel"],
            ),
        ):
            values = [r[key] for r in picked if r.get(key) is not None]
            if not values:
                continue
            print(f"{label}: ", end="")
            print(
                f"{key}: n={len(values)} median {statistics.median(values):.3f} s, "
                f"min {min(values):.3f} s, max {max(values):.3f} s"
            )
    statuses, flags = sorted({r["rc"] for r in done}), sorted({str(r["interrupted"]) for r in done})
    print(
        f"exit statuses {statuses}, interrupted flags {flags}; "
        f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs"
    )


if __name__ == "__main__":
    main()
