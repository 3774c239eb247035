"""The native Parquet writer (`_native.write_parquet`, crates/deorbit-io) and the columns computed from the
core's buffers (`_native.Columns`, P1's table and the element and state columns of the orbit and P2 tables):
pyarrow reads back what the pyarrow writer wrote before, column for column (names, types, values to the bit,
schema metadata), the columns are numpy's to the bit, and bad tables are refused by name."""

from __future__ import annotations

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from deorbit import _native
from deorbit._io import write_table, write_table_pyarrow
from deorbit.orbit import element_columns, state_columns, trajectory_columns
from deorbit.scenario import load_scenario
from deorbit.sims.p1.job import series_columns, simulate

METADATA = {"scenario": "electrospray", "epoch": "2018-01-01T00:00:00Z", "frame": "GCRF; body rates in body axes"}


def numpy_element_columns(r, v) -> dict[str, np.ndarray]:
    """The element columns as numpy computed them before the native derivation (the oracle)."""
    el = _native.elements_series(np.asarray(r), np.asarray(v))
    return {
        "semi_major_axis_km": el["a_m"] / 1000.0,
        "eccentricity": el["e"],
        "inclination_deg": np.degrees(el["i_rad"]),
        "raan_deg": np.degrees(el["raan_rad"]),
        "argp_deg": np.degrees(el["argp_rad"]),
        "perigee_altitude_km": el["perigee_alt_m"] / 1000.0,
        "apogee_altitude_km": el["apogee_alt_m"] / 1000.0,
    }


def numpy_state_columns(r, v) -> dict[str, np.ndarray]:
    """The state columns as numpy sliced them before the native derivation (the oracle)."""
    r, v = np.asarray(r), np.asarray(v)
    names = ("x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s")
    return dict(zip(names, (r[:, 0], r[:, 1], r[:, 2], v[:, 0], v[:, 1], v[:, 2]), strict=True))


def assert_same_columns(ours: dict, oracle: dict) -> None:
    assert list(ours) == list(oracle)
    for name, want in oracle.items():
        assert ours[name].dtype == want.dtype, name
        assert ours[name].tobytes() == np.ascontiguousarray(want).tobytes(), name


def old_p1_columns(series, epoch: str) -> dict[str, np.ndarray]:
    """The P1 output columns as numpy computed them before the native columns, with the element and state
    columns the other kinds had from numpy: the oracle."""
    r = np.asarray(series["r_gcrf_m"])
    v = np.asarray(series["v_gcrf_m_s"])
    q = np.asarray(series["quaternion"])
    w = np.asarray(series["omega_body_rad_s"])
    m = np.asarray(series["dipole_A_m2"])
    b = np.asarray(series["b_body_T"]) * 1e9
    cols: dict[str, np.ndarray] = {"t_s": np.asarray(series["t_s"])}
    cols.update({f"q{k + 1}": q[:, k] for k in range(4)})
    cols.update({f"w{a}_rad_s": w[:, k] for k, a in enumerate("xyz")})
    cols.update({f"m{a}_A_m2": m[:, k] for k, a in enumerate("xyz")})
    cols.update({f"b{a}_body_nT": b[:, k] for k, a in enumerate("xyz")})
    cols["thruster_on"] = np.asarray(series["thruster_on"], dtype=np.int8)
    cols["b_lvlh_x_nT"] = np.asarray(series["b_lvlh_x_T"]) * 1e9
    cols["tracking_error_deg"] = np.asarray(series["tracking_error_deg"])
    cols["altitude_km"] = np.asarray(series["altitude_m"]) / 1000.0
    cols.update(numpy_element_columns(r, v))
    cols["energy_semi_major_axis_km"] = _native.energy_sma_series(epoch, cols["t_s"], r, v) / 1000.0
    cols["mass_kg"] = np.asarray(series["mass_kg"])
    cols.update(numpy_state_columns(r, v))
    return cols


def assert_same_table(a: pa.Table, b: pa.Table) -> None:
    """Same schema (names, types, nullability, metadata) and the same values bit for bit."""
    assert a.schema.equals(b.schema, check_metadata=True), (a.schema, b.schema)
    for name in a.column_names:
        x, y = a[name].to_numpy(), b[name].to_numpy()
        assert x.dtype == y.dtype, name
        if x.dtype.kind in "fiub":
            assert x.tobytes() == y.tobytes(), name
        else:
            assert x.tolist() == y.tolist(), name


@pytest.fixture(scope="module")
def p1_run():
    scn = load_scenario("scenarios/p1/electrospray.toml")
    return scn, simulate(scn, duration_days=0.02)


def test_p1_series_cross_as_columns_and_read_as_numpy(p1_run):
    _, res = p1_run
    series = res["series"]
    assert isinstance(series, _native.Columns)
    n = series.nrows
    assert n > 10 and len(series["t_s"]) == n
    assert series["r_gcrf_m"].shape == (n, 3) and series["quaternion"].shape == (n, 4)
    assert series["thruster_on"].dtype == np.bool_ and series.dtype("thruster_on") == "bool"
    assert "t_s" in series and "nope" not in series and next(iter(series)) == "t_s"
    assert dict(series.items()).keys() == set(series.keys())
    with pytest.raises(KeyError, match="nope"):
        series["nope"]
    a = series["t_s"]
    a[0] = 99.0  # a copy: the buffer is not changed
    assert series["t_s"][0] == 0.0


def test_p1_table_written_natively_is_the_pyarrow_table_of_the_numpy_columns(p1_run, tmp_path):
    scn, res = p1_run
    native = series_columns(res["series"], scn.epoch)
    old = old_p1_columns(res["series"], scn.epoch)
    assert list(native) == list(old)
    for name in old:  # the columns themselves, before any writer
        assert native[name].dtype == old[name].dtype, name
        assert native[name].tobytes() == np.ascontiguousarray(old[name]).tobytes(), name
    ours = write_table(tmp_path / "native", native, metadata=METADATA)
    theirs = write_table_pyarrow(tmp_path / "pyarrow", old, metadata=METADATA)
    assert_same_table(pq.read_table(ours), pq.read_table(theirs))
    assert pq.read_table(ours).schema.metadata == {k.encode(): v.encode() for k, v in METADATA.items()}
    assert pq.ParquetFile(ours).metadata.row_group(0).column(0).compression == "SNAPPY"


@pytest.fixture(scope="module")
def orbit_run():
    from deorbit.scenario import read_toml, scenario_from_dict
    from deorbit.sims.orbit.job import simulate as orbit_simulate

    data = read_toml("scenarios/orbit/leo_400km_14d.toml")
    data["propagation"]["duration_days"] = 0.2
    scn = scenario_from_dict(data)
    res, _wall = orbit_simulate(scn)
    assert len(res["t_s"]) > 100
    return res


def test_the_orbit_table_s_element_and_state_columns_are_the_native_derivation_of_p1(orbit_run):
    """The orbit kind's table takes its element and state columns from the layout P1's table uses
    (`deorbit._layout`), derived natively: the same floats as numpy's, to the bit."""
    from deorbit._layout import ELEMENT_LAYOUT, STATE_LAYOUT
    from deorbit.sims.p1.job import OUTPUT_LAYOUT

    r, v = orbit_run["r_gcrf_m"], orbit_run["v_gcrf_m_s"]
    assert_same_columns(element_columns(r, v), numpy_element_columns(r, v))
    assert_same_columns(state_columns(r, v), numpy_state_columns(r, v))
    cols = trajectory_columns(orbit_run)
    assert list(cols) == ["t_s", *numpy_state_columns(r, v), "altitude_km", "drag_work_j_kg",
                          *numpy_element_columns(r, v)]
    assert all(c in OUTPUT_LAYOUT for c in (*ELEMENT_LAYOUT, *STATE_LAYOUT))  # one definition for both


def test_the_p2_table_s_state_columns_are_the_native_derivation(orbit_run):
    """P2's table (`sims.p2.job.series_columns`) over a real state series: its state columns are numpy's to
    the bit, the other columns untouched."""
    from deorbit.sims.p2.job import series_columns as p2_columns

    r, v = np.asarray(orbit_run["r_gcrf_m"]), np.asarray(orbit_run["v_gcrf_m_s"])
    n = len(r)
    series = {"t_s": orbit_run["t_s"], "altitude_m": orbit_run["altitude_m"], "guidance_altitude_m": np.zeros(n),
              "dr_m": r * 1e-3, "dv_m_s": v * 1e-3, "est": np.zeros((n, 4)), "motor_on": np.zeros(n, bool),
              "saturated": np.ones(n, bool), "r_gcrf_m": r, "v_gcrf_m_s": v}
    for name in ("lat_deg", "lon_deg", "guidance_lat_deg", "guidance_lon_deg", "density_error", "density_error_est",
                 "cb_guidance_m2_kg", "cb_command_m2_kg", "cb_actual_m2_kg", "boom_length_m"):
        series[name] = np.linspace(0.0, 1.0, n)
    cols = p2_columns(series)
    state = numpy_state_columns(r, v)
    assert_same_columns({k: cols[k] for k in state}, state)
    assert list(cols)[-6:] == list(state)
    assert cols["dx_m"].tobytes() == np.ascontiguousarray(r[:, 0] * 1e-3).tobytes()


def test_an_empty_state_series_gives_empty_columns():
    empty = np.zeros((0, 3))
    assert all(len(c) == 0 for c in state_columns(empty, empty).values())
    assert list(state_columns(empty, empty)) == list(numpy_state_columns(empty, empty))


def test_a_mapping_of_arrays_gives_the_same_p1_columns(p1_run):
    scn, res = p1_run
    from_mapping = series_columns(dict(res["series"].items()), scn.epoch)
    from_columns = series_columns(res["series"], scn.epoch)
    assert all(from_mapping[n].tobytes() == from_columns[n].tobytes() for n in from_columns)


COLUMNS = {
    "t_s": np.array([0.0, -0.0, 1.5, np.nan, np.inf, -1e300, 5e-324]),
    "count": np.arange(7, dtype=np.int64) - 3,
    "small": np.arange(7, dtype=np.int32) * 1000,
    "flag8": np.array([0, 1, 1, 0, 1, -128, 127], dtype=np.int8),
    "flag": np.arange(7) % 3 == 0,
    "phase": np.asarray(["DEPLOYED", "", "Ünïcødé", "WAIT", "a" * 300, "B", "REENTRY"]),
    "strided": np.arange(21.0).reshape(7, 3)[:, 1],  # a column of a series of rows, as the kinds slice them
    "reversed": np.arange(7, dtype=np.int64)[::-1],
}


def test_every_native_type_reads_back_as_pyarrow_wrote_it(tmp_path):
    ours = write_table(tmp_path / "native", COLUMNS, metadata={"k": "v", "n": 3})
    theirs = write_table_pyarrow(tmp_path / "pyarrow", COLUMNS, metadata={"k": "v", "n": 3})
    assert_same_table(pq.read_table(ours), pq.read_table(theirs))
    assert pq.read_table(ours).schema.metadata == {b"k": b"v", b"n": b"3"}
    assert pq.ParquetFile(ours).metadata.created_by.startswith("parquet-rs")


@pytest.mark.parametrize("cols", [{"t_s": np.zeros(0), "phase": np.asarray([], dtype=str)}, {}], ids=["rows", "columns"])
def test_an_empty_table_and_a_table_without_metadata(tmp_path, cols):
    assert_same_table(
        pq.read_table(write_table(tmp_path / "a", cols)), pq.read_table(write_table_pyarrow(tmp_path / "b", cols))
    )


def test_other_types_go_through_pyarrow(tmp_path):
    cols = {"u": np.arange(4, dtype=np.uint8), "f": np.arange(4, dtype=np.float32)}
    path = write_table(tmp_path / "x", cols)
    table = pq.read_table(path)
    assert table.schema.types == [pa.uint8(), pa.float32()]
    assert pq.ParquetFile(path).metadata.created_by.startswith("parquet-cpp")


def test_bad_tables_are_refused_naming_the_column(tmp_path):
    cols = _native.Columns()
    cols.insert("a", np.arange(3.0))
    with pytest.raises(ValueError, match='column "b" holds 2 values'):
        cols.insert("b", np.arange(2.0))
    with pytest.raises(ValueError, match='column "a" is already'):
        cols.insert("a", np.arange(3.0))
    with pytest.raises(TypeError, match='column "c".*uint16'):
        cols.insert("c", np.arange(3, dtype=np.uint16))
    with pytest.raises(TypeError, match='column "d"'):
        cols.insert("d", "abc")
    cols.insert("r", np.arange(9.0).reshape(3, 3))
    with pytest.raises(ValueError, match='column "r" is an \\(n, 3\\) float series'):
        _native.write_parquet(tmp_path / "x.parquet", cols)
    with pytest.raises(ValueError, match='output column "z": cannot take component 3 .* an \\(n, 3\\) float series'):
        cols.derive([("z", "r", 3, 1.0, 1.0, None)])
    with pytest.raises(ValueError, match="dtype must be 'int8'"):
        cols.derive([("z", "a", None, 1.0, 1.0, "int16")])
    with pytest.raises(KeyError, match="nope"):
        cols.derive([("z", "nope", None, 1.0, 1.0, None)])
    picked = cols.derive([("r1", "r", 1, 2.0, 4.0, None), ("a", "a", None, 1.0, 1.0, None)])
    assert picked["r1"].tolist() == [0.5, 2.0, 3.5] and picked.keys() == ["r1", "a"]
    with pytest.raises(OSError, match="cannot write"):
        _native.write_parquet(tmp_path / "no" / "such" / "dir.parquet", picked)
