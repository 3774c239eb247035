"""Atomic output files: no partial file on failure, usual permissions on success."""

import os

import numpy as np
import pytest
from deorbit._io import atomic_path, write_json, write_table


def test_failure_inside_leaves_nothing(tmp_path):
    target = tmp_path / "out" / "summary.json"
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("{half")
        raise RuntimeError("crash mid-write")
    assert not target.exists()
    assert list(target.parent.iterdir()) == []


def test_files_get_umask_permissions_and_nan_becomes_null(tmp_path):
    write_json(tmp_path / "s.json", {"x": float("nan"), "y": np.float64(2.5)})
    mask = os.umask(0)
    os.umask(mask)
    assert (tmp_path / "s.json").stat().st_mode & 0o777 == 0o666 & ~mask
    assert (tmp_path / "s.json").read_text().replace(" ", "").replace("\n", "") == '{"x":null,"y":2.5}'
    p = write_table(tmp_path / "t", {"a": np.arange(3.0)}, "csv")
    assert p.name == "t.csv" and p.read_text().splitlines()[0] == "a"
    with pytest.raises(ValueError, match="parquet"):
        write_table(tmp_path / "t", {"a": np.arange(3.0)}, "xlsx")
