"""CLI summaries at fixed inputs/seeds against committed golden files (tests/golden/regenerate.py)."""

import json
import math
import sys
from pathlib import Path

import pytest

GOLDEN = Path(__file__).resolve().parents[1] / "golden"
sys.path.insert(0, str(GOLDEN))
from regenerate import CASES, produce


def close(a, b, path="") -> None:
    if isinstance(a, dict):
        assert set(a) == set(b), f"{path}: keys {sorted(set(a) ^ set(b))}"
        for k in a:
            close(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            close(x, y, f"{path}[{i}]")
    elif isinstance(a, float) and isinstance(b, (int, float)):
        # numbers may move in the last digits across platforms/compilers, not more
        assert math.isclose(a, b, rel_tol=1e-7, abs_tol=1e-6), f"{path}: {a} vs golden {b}"
    else:
        assert a == b, f"{path}: {a!r} vs golden {b!r}"


@pytest.mark.parametrize("name", sorted(CASES))
def test_cli_summary_matches_golden(name):
    golden = json.loads((GOLDEN / f"{name}.json").read_text())
    close(produce(CASES[name]), golden)
