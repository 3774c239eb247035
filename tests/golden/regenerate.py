"""Regenerates the golden CLI summaries (run after an intended change, review the diff, commit).

python tests/golden/regenerate.py
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]

CASES = {
    "p1_electrospray_0.1d": [
        "run",
        "scenarios/p1/electrospray.toml",
        "--duration-days",
        "0.1",
        "--no-plots",
        "--quiet",
    ],
    "orbit_leo_400km_1d": ["run", "scenarios/orbit/leo_400km_14d.toml", "--duration-days", "1", "--no-plots"],
    "propagate_elements_j4_us76": [
        "propagate",
        "--epoch",
        "2018-06-01T12:00:00Z",
        "--elements",
        "6678.137",
        "0.001",
        "97.5",
        "30",
        "40",
        "50",
        "--duration-days",
        "2",
        "--gravity",
        "j4",
        "--atmosphere",
        "us76",
        "--area-m2",
        "0.1",
        "--mass-kg",
        "4",
        "--json",
    ],
}

VOLATILE = {"compute_s", "trajectory_file", "timeseries_file"}


def produce(args: list[str]) -> dict:
    with tempfile.TemporaryDirectory() as d:
        if args[0] == "run":
            args = [*args, "-o", d]
        p = subprocess.run(
            [sys.executable, "-m", "deorbit.cli", *args], cwd=ROOT, capture_output=True, text=True, check=True
        )
    out = json.loads(p.stdout)
    return {k: v for k, v in out.items() if k not in VOLATILE}


if __name__ == "__main__":
    for name, args in CASES.items():
        (HERE / f"{name}.json").write_text(json.dumps(produce(args), indent=2, sort_keys=True) + "\n")
        print("wrote", name)
