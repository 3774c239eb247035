"""The Parquet columns that deorbit._io builds from buffers (numbers, booleans, text) are the arrays that
pyarrow's own conversion gives, and writing them does not import pandas (which costs start-up and exit time;
benchmarks/mission_interrupt.py)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pyarrow as pa
import pytest
from deorbit._io import _arrow_array, write_table
from hypothesis import given
from hypothesis import strategies as st

COLUMNS = {
    "t_s": np.arange(11.0),
    "count": np.arange(11, dtype=np.int64),
    "flag": np.arange(11) % 3 == 0,  # eleven: a partial last byte of bits
    "phase": np.asarray(["DEPLOYED", "WAIT", "", "Ünïcødé", "BOOM_DEPLOY"] * 2 + ["REENTRY"]),
}


@pytest.mark.parametrize("name", list(COLUMNS))
def test_columns_are_those_pyarrow_converts(name):
    ours = _arrow_array(COLUMNS[name])
    ours.validate(full=True)
    assert ours.equals(pa.array(COLUMNS[name]))


@given(st.lists(st.text(), max_size=40), st.lists(st.booleans(), max_size=40))
def test_any_text_and_booleans(texts, flags):
    for values in (np.asarray(texts, dtype=str), np.asarray(flags, dtype=bool)):
        ours = _arrow_array(values)
        ours.validate(full=True)
        assert ours.to_pylist() == values.tolist()


def test_a_table_with_text_is_written_without_pandas(tmp_path):
    code = (
        "import sys, numpy as np\nfrom deorbit._io import write_table\n"
        f"write_table({str(tmp_path / 'x')!r}, {{'t': np.arange(3.0), 'ok': np.ones(3, bool), "
        "'phase': np.asarray(['A', 'B', 'C'])}, metadata={'k': 'v'})\n"
        "print(sorted(m for m in ('pandas', 'matplotlib') if m in sys.modules))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"
    path = write_table(tmp_path / "y", COLUMNS, metadata={"k": "v"})
    import pyarrow.parquet as pq

    expected = pa.table(COLUMNS).replace_schema_metadata({"k": "v"})
    assert pq.read_table(path).equals(expected, check_metadata=True)
