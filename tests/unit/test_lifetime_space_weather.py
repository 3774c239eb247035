"""The --space-weather modes of the lifetime prediction (deorbit.lifetime.space_weather)."""

from __future__ import annotations

import math
import os
import re
from datetime import UTC, datetime
from pathlib import Path

import deorbit
import numpy as np
import pytest
from deorbit._native import elements_to_state
from deorbit.errors import DataError, InputError
from deorbit.lifetime import cssi, solar_cycle, space_weather
from deorbit.lifetime.space_weather import shipped_rows, shipped_table_text, space_weather_source

EPOCH = datetime(2023, 6, 1, 6, 0, tzinfo=UTC)
EPOCH_DAY = cssi.mjd_of_date(2023, 6, 1)
R_E_M = 6378137.0
REPO_TABLE = Path(__file__).resolve().parents[2] / "data" / "space_weather" / "SpaceWeather-All-v1.2.txt"


@pytest.fixture(scope="module")
def shipped():
    return shipped_rows()


@pytest.fixture(scope="module")
def as_of(tmp_path_factory):
    return space_weather_source("as-of", EPOCH, horizon_years=3.0, cache_dir=tmp_path_factory.mktemp("as_of"))


@pytest.fixture(scope="module")
def shipped_file(tmp_path_factory):
    p = tmp_path_factory.mktemp("shipped") / "SpaceWeather.txt"
    p.write_text(shipped_table_text())
    return str(p)


def test_the_shipped_text_is_the_data_file():
    assert shipped_table_text() == REPO_TABLE.read_text()


def _cut_table(tmp_path, last_mjd: int, name: str) -> str:
    """The shipped table with every row dated after `last_mjd` removed (predictions too)."""
    out = []
    section = None
    for line in shipped_table_text().splitlines():
        if line.startswith("BEGIN "):
            section = line[6:].strip()
        elif line.startswith("END "):
            section = None
        elif section is not None and line.strip() and not line.startswith("#"):
            y, m, d = (int(t) for t in line.split()[:3])
            if section != "OBSERVED" or cssi.mjd_of_date(y, m, d) > last_mjd:
                continue
        out.append(line)
    p = tmp_path / name
    p.write_text("\n".join(out) + "\n")
    return str(p)


def _drag_run(
    text: str, epoch: str = "2023-06-01T06:00:00Z", days: float = 2.0, interpolation: str = "cubic"
) -> np.ndarray:
    r, v = elements_to_state(R_E_M + 350e3, 0.001, math.radians(97.5), 0.3, 0.0, 0.0)
    res = deorbit.propagate(
        epoch,
        r,
        v,
        days * 86400.0,
        atmosphere="nrlmsise00",
        space_weather_text=text,
        interpolation=interpolation,
        ap_history=True,
        area_m2=0.05,
        mass_kg=2.0,
        output_step_s=3600.0,
    )
    return np.asarray(res["r_gcrf_m"])


def test_as_of_is_bit_identical_with_the_table_cut_at_the_epoch(as_of, tmp_path):
    kw = {"horizon_years": 3.0, "cache_dir": tmp_path / "cache"}
    full = as_of
    # cut after the epoch's day (its row holds hours after the epoch) and cut before it
    cut_day = space_weather_source(
        "as-of", EPOCH, observed_path=_cut_table(tmp_path, EPOCH_DAY, "a.txt"), **kw
    )
    cut_prev = space_weather_source(
        "as-of", EPOCH, observed_path=_cut_table(tmp_path, EPOCH_DAY - 1, "b.txt"), **kw
    )
    assert full.n_members == cut_day.n_members == cut_prev.n_members > 10
    for member in (None, 0, full.n_members - 1):
        assert full.table_text(member) == cut_day.table_text(member) == cut_prev.table_text(member)
    assert full.label == cut_prev.label
    a = _drag_run(full.table_text())
    with open(cut_prev.table_path()) as fh:
        b = _drag_run(fh.read())
    assert np.array_equal(a, b)
    # ...and the rule has teeth: the observed table after the epoch gives another prediction
    obs = space_weather_source("observed", EPOCH, **kw)
    assert not np.array_equal(a, _drag_run(obs.table_text()))


def test_as_of_tables_parse_in_the_core_and_hold_the_observed_indices(as_of, shipped):
    src = as_of
    rows = cssi.read_table(src.table_path(1))
    obs = rows.rows("OBSERVED")
    assert rows.mjd[obs[-1]] == EPOCH_DAY - 1
    assert rows.rows("DAILY_PREDICTED").size > 150 and rows.rows("MONTHLY_PREDICTED").size > 12
    ref = {int(m): shipped.values[i] for i, m in enumerate(shipped.mjd) if shipped.section[i] == 0}
    cols = list(range(14, 23)) + [30]  # 3-hourly ap, Ap, observed F10.7
    for i in obs:
        want = ref[int(rows.mjd[i])]
        assert np.array_equal(rows.values[i, cols], want[cols])
        if rows.mjd[i] < EPOCH_DAY - 41:  # centred means whose window ends before the epoch
            assert rows.values[i, 31] == want[31]
    # the core reads it: a run that starts 100 days before the epoch sees exactly the shipped indices
    # (as published, "step"; the cubic curves are the same up to rounding in the day count, which
    # starts at a table's first row)
    start, ship = "2023-02-20T00:00:00Z", shipped_table_text()
    mine = src.table_text(1)
    assert np.array_equal(_drag_run(mine, start, 1.0, "step"), _drag_run(ship, start, 1.0, "step"))
    assert np.abs(_drag_run(mine, start, 1.0) - _drag_run(ship, start, 1.0)).max() < 1e-3
    fc = rows.values[rows.section != 0]
    assert np.all(fc[:, 30] > 50.0) and np.all(fc[:, 30] < 400.0) and np.all(fc[:, 22] >= 0.0)
    # the recomputed centred mean of the last observed day is the mean of observed and forecast days
    last = obs[-1]
    window = rows.values[last - 40 : last + 41, 30]
    assert abs(rows.values[last, 31] - window.mean()) < 0.06


def test_centred_means_come_from_the_daily_values(shipped, tmp_path):
    """Near the table's end CelesTrak's centred column is not the mean of the observed days; the as-of
    table's is, for every observed row (with the forecast for the last 40)."""
    src = space_weather_source("as-of", "2026-03-01T00:00:00Z", horizon_years=1.0, cache_dir=tmp_path)
    rows = cssi.read_table(src.table_path())
    published = {
        int(m): v for m, v, sec in zip(shipped.mjd, shipped.values, shipped.section, strict=True) if sec == 0
    }
    differs = 0
    for i in rows.rows("OBSERVED")[:-40]:
        d = int(rows.mjd[i])
        mean = np.mean([published[d + k][30] for k in range(-40, 41)])
        assert abs(rows.values[i, 31] - mean) <= 0.05 + 1e-9
        differs += abs(rows.values[i, 31] - published[d][31]) > 0.05
    assert differs > 10  # the published column differs there: the test looks at rows where it matters


def test_forecast_band_holds_held_out_cycles(shipped):
    """As-of hindcasts of cycles 24 and 25 (two years ahead, from every 18th month): the 5–95 % band
    holds at least 70 % of the 13-month smoothed truths, and the median beats persistence."""
    obs = shipped.rows("OBSERVED")
    recs = solar_cycle.hindcast_records(
        int(shipped.mjd[obs[0]]),
        shipped.values[obs, 30],
        shipped.values[obs, 22],
        scheme="as-of",
        leads_months=(24,),
        step_months=18,
        first_month=2009 * 12,
    )
    s = solar_cycle.skill_summary(recs, 24)
    assert s["n"] >= 8
    assert s["coverage"] >= 0.7
    assert s["median_abs_err_sfu"] < s["persistence_abs_err_sfu"]
    assert 10.0 < s["half_width_sfu"] < 120.0  # a band, not the whole range of F10.7


def test_constant_observed_and_file_modes(tmp_path, shipped_file, shipped):
    const = space_weather_source(
        "constant", EPOCH, horizon_years=1.0, f107=150, f107a=140.5, ap=4.5, cache_dir=tmp_path
    )
    direct = deorbit.propagate(
        "2023-06-01T06:00:00Z",
        *elements_to_state(R_E_M + 350e3, 0.001, 1.7, 0.3, 0.0, 0.0),
        86400.0,
        atmosphere="nrlmsise00",
        f107=150,
        f107a=140.5,
        ap=4.5,
        area_m2=0.05,
        mass_kg=2.0,
        output_step_s=3600.0,
    )
    with open(const.table_path()) as fh:
        text = fh.read()
    via = deorbit.propagate(
        "2023-06-01T06:00:00Z",
        *elements_to_state(R_E_M + 350e3, 0.001, 1.7, 0.3, 0.0, 0.0),
        86400.0,
        atmosphere="nrlmsise00",
        space_weather_text=text,
        area_m2=0.05,
        mass_kg=2.0,
        output_step_s=3600.0,
    )
    assert np.array_equal(direct["r_gcrf_m"], via["r_gcrf_m"])
    assert const.n_members == 1 and const.table_path(0) == const.table_path()
    obs = space_weather_source("observed", EPOCH, horizon_years=100.0, cache_dir=tmp_path)
    assert "repeated after 2096-10-31" in obs.label
    rows = cssi.read_table(obs.table_path())
    assert rows.mjd.max() >= cssi.mjd_of_date(2123, 6, 1)
    user = space_weather_source(f"file:{shipped_file}", EPOCH, horizon_years=10.0, cache_dir=tmp_path)
    assert np.array_equal(cssi.read_table(user.table_path()).values, shipped.values)
    s = obs.series()
    assert s["date"][0] == np.datetime64("2021-06-01") and np.isnan(s["f107_median"][0])
    assert np.datetime64("2123-06-01") <= s["date"][-1] <= np.datetime64("2123-06-05")  # the horizon
    assert np.all(np.isfinite(s["f107_median"][s["date"] >= np.datetime64("2023-06-01")]))


def _constant(tmp_path, f107: float):
    return space_weather_source(
        "constant", EPOCH, horizon_years=1.0, f107=f107, f107a=100, ap=5, cache_dir=tmp_path
    )


def test_cache_names_are_content_hashes_and_old_files_go(tmp_path, monkeypatch):
    a, b, c = _constant(tmp_path, 100), _constant(tmp_path, 100), _constant(tmp_path, 101)
    assert a.table_path() == b.table_path() != c.table_path()
    assert len(list(tmp_path.glob("sw-*.txt"))) == 2 and not list(tmp_path.glob(".sw-*"))
    old = Path(a.table_path())
    os.utime(old, (old.stat().st_mtime - 8 * 86400,) * 2)  # unused for eight days
    stale, fresh = tmp_path / "index-stale.json", tmp_path / "index-fresh.json"  # (campaign indexes)
    for f in (stale, fresh):
        f.write_text("{}")
    os.utime(stale, (stale.stat().st_mtime - 8 * 86400,) * 2)
    _constant(tmp_path, 102).table_path()
    assert not old.exists() and Path(c.table_path()).exists()
    assert not stale.exists() and fresh.exists()
    monkeypatch.setattr(space_weather, "CACHE_MAX_BYTES", 1)  # only the newest table stays
    newest = _constant(tmp_path, 103).table_path()
    assert [str(p) for p in tmp_path.glob("sw-*.txt")] == [newest]
    blocked = tmp_path / "file"
    blocked.write_text("")
    with pytest.raises(DataError, match="space-weather cache directory"):
        _constant(blocked / "sub", 104).table_path()


@pytest.mark.parametrize(
    ("mode", "kw", "match"),
    [
        ("forecast", {}, "--space-weather 'forecast'"),
        ("constant", {"f107": 150, "f107a": 150}, "--ap is required"),
        ("constant", {"f107": float("nan"), "f107a": 150, "ap": 4}, "--f107 nan"),
        ("constant", {"f107": 150, "f107a": -1, "ap": 4}, "--f107a -1"),
        ("constant", {"f107": 150, "f107a": 150, "ap": 500}, "--ap 500"),
        ("as-of", {"f107": 150}, "--f107: only with --space-weather constant"),
        ("as-of", {"horizon_years": -1.0}, "horizon"),
        ("file", {}, "no PATH"),
    ],
)
def test_bad_modes_and_values_name_the_field(mode, kw, match, tmp_path):
    kw = {"horizon_years": 1.0, **kw}
    with pytest.raises(InputError, match=match):
        space_weather_source(mode, EPOCH, cache_dir=tmp_path, **kw)


def test_epochs_outside_the_table(tmp_path):
    with pytest.raises(InputError, match="invalid epoch 1950-01-01: before the observed"):
        space_weather_source("as-of", "1950-01-01T00:00:00Z", horizon_years=1.0, cache_dir=tmp_path)
    with pytest.raises(InputError, match="invalid epoch 2030-01-01: more than 366 days after"):
        space_weather_source("as-of", "2030-01-01T00:00:00Z", horizon_years=1.0, cache_dir=tmp_path)
    with pytest.raises(DataError, match="no complete solar cycle"):
        space_weather_source("as-of", "1970-01-01T00:00:00Z", horizon_years=1.0, cache_dir=tmp_path)
    with pytest.raises(InputError, match="outside the observed"):
        space_weather_source("observed", "1900-01-01T00:00:00Z", horizon_years=1.0, cache_dir=tmp_path)
    with pytest.raises(InputError, match="ISO 8601"):
        space_weather_source("observed", "June 2023", horizon_years=1.0, cache_dir=tmp_path)
    src = space_weather_source(
        "constant", EPOCH, horizon_years=1.0, f107=1, f107a=1, ap=1, cache_dir=tmp_path
    )
    with pytest.raises(InputError, match="member 1"):
        src.table_path(1)


ROW = "2026 03 13 2626 17 33 40 23 43 17 23 30 57 267  18  27   9  32   6   9  15  67  23 1.1 5  83 118.9 0 125.4 141.3 120.3 127.1 145.2"


@pytest.mark.parametrize(
    ("body", "match"),
    [
        (ROW[:60], "line 3: expected 33 columns, found 17"),
        (ROW.replace("120.3", "-20.3"), r"column 31 \(F10.7 observed\) must be finite and >= 0, got -20.3"),
        (ROW.replace("120.3", "nan"), r"column 31 \(F10.7 observed\) must be finite"),
        (ROW.replace(" 23 1.1", " xx 1.1"), r"column 23 \(Ap\) `xx` is not a number"),
        (ROW.replace("2026 03 13", "2026 13 13"), "bad date 2026-13-13"),
        (ROW + "\n" + ROW, "is not after the row before it"),
    ],
)
def test_malformed_files_name_file_line_and_column(body, match, tmp_path):
    p = tmp_path / "sw.txt"
    p.write_text(f"DATATYPE CssiSpaceWeather\nBEGIN OBSERVED\n{body}\nEND OBSERVED\n")
    with pytest.raises(DataError, match=match) as err:
        space_weather_source(f"file:{p}", EPOCH, horizon_years=1.0, cache_dir=tmp_path)
    assert str(p) in str(err.value)


def test_unreadable_large_empty_or_uncovering_files(tmp_path, monkeypatch, shipped_file):
    with pytest.raises(DataError, match="No such file"):
        space_weather_source(f"file:{tmp_path / 'none.txt'}", EPOCH, horizon_years=1.0)
    p = tmp_path / "bin.txt"
    p.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(DataError, match="UTF-8"):
        space_weather_source(f"file:{p}", EPOCH, horizon_years=1.0)
    p.write_text("hello\n")
    with pytest.raises(DataError, match="no OBSERVED or PREDICTED rows"):
        space_weather_source(f"file:{p}", EPOCH, horizon_years=1.0)
    monkeypatch.setattr(cssi, "MAX_TABLE_BYTES", 100)
    with pytest.raises(DataError, match="more than the 100 allowed"):
        space_weather_source(f"file:{shipped_file}", EPOCH, horizon_years=1.0)
    monkeypatch.undo()
    gap = ROW.replace("2026 03 13", "2026 05 13")
    p.write_text(f"BEGIN OBSERVED\n{ROW}\n{gap}\nEND OBSERVED\n")
    with pytest.raises(DataError, match="more than 31 days missing after 2026-03-13"):
        space_weather_source(f"file:{p}", "2026-03-20T00:00:00Z", horizon_years=1.0, cache_dir=tmp_path)
    p.write_text(f"BEGIN OBSERVED\n{ROW}\nEND OBSERVED\n")
    with pytest.raises(InputError, match="invalid epoch 2023-06-01: outside the file"):
        space_weather_source(f"file:{p}", EPOCH, horizon_years=1.0, cache_dir=tmp_path)


def test_plot_helper_draws_observed_median_and_band(as_of):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from deorbit.lifetime import plot_space_weather

    src = as_of
    fig, (a1, a2) = plt.subplots(2, 1)
    plot_space_weather(src, a1, a2)
    labels = [t.get_text() for t in a1.get_legend().get_texts()]
    assert labels == ["observed", "forecast 5–95 %", "forecast median"]
    s = src.series()
    later = ~np.isnan(s["f107_median"])
    assert np.all(s["f107_p05"][later] <= s["f107_median"][later] + 1e-9)
    assert np.all(s["f107_median"][later] <= s["f107_p95"][later] + 1e-9)
    assert np.all(np.isnan(s["f107_observed"][later]))
    plt.close(fig)


def test_bulk_parse_equals_the_row_by_row_parse(as_of):
    """The numpy parse of a good table gives exactly the row-by-row parse; a table it cannot take whole (here a
    fractional day) goes to the row-by-row parse, whose error names the line."""
    for text in (shipped_table_text(), as_of.table_text(None), as_of.table_text(1)):
        fast = cssi._parse_table_fast(text)
        assert fast is not None
        slow = cssi._parse_table_checked(text, "t")
        assert np.array_equal(fast.mjd, slow.mjd) and fast.mjd.dtype == slow.mjd.dtype
        assert np.array_equal(fast.values, slow.values)
        assert np.array_equal(fast.section, slow.section)
        assert fast.lines == slow.lines
    lines = as_of.table_text(None).splitlines()
    k = next(i for i, line in enumerate(lines) if line.startswith("BEGIN DAILY")) + 2
    lines[k] = lines[k][:8] + "1.5" + lines[k][10:]
    bad = "\n".join(lines) + "\n"
    assert cssi._parse_table_fast(bad) is None
    with pytest.raises(DataError, match=f"line {k + 1}"):
        cssi.parse_table(bad, "t")


def test_bulk_parse_of_unusual_rows_equals_the_row_by_row_parse(as_of):
    """Rows the C reader (np.loadtxt) takes whole or leaves to the row-by-row split: extra columns on one
    row or all, a signed integer column, tabs and other whitespace, a digit group separator; the same
    values as the checked parse, or the same error."""
    lines = as_of.table_text(None).splitlines()
    i = next(k for k, line in enumerate(lines) if line.startswith("BEGIN OBSERVED")) + 3

    def changed(f):
        out = list(lines)
        out[i] = f(out[i])
        return "\n".join(out) + "\n"

    texts = [
        changed(lambda s: s + " 7"),
        "\n".join(s + " 9" if s[:1].isdigit() else s for s in lines) + "\n",
        changed(lambda s: "+" + s),
        changed(lambda s: s.replace(" ", "\t", 3)),
        changed(lambda s: s[:20] + "\x1f" + s[21:]),
        changed(lambda s: s.rsplit(None, 1)[0] + " 1_0.5"),
        changed(lambda s: s.rsplit(None, 1)[0] + " -1.0"),
        changed(lambda s: s.split(None, 1)[0] + ".0 " + s.split(None, 1)[1]),
    ]
    for text in texts:
        try:
            slow = cssi._parse_table_checked(text, "t")
        except DataError as exc:
            with pytest.raises(DataError, match=re.escape(str(exc))):
                cssi.parse_table(text, "t")
            continue
        fast = cssi.parse_table(text, "t")
        assert np.array_equal(fast.mjd, slow.mjd) and np.array_equal(fast.values, slow.values)
        assert np.array_equal(fast.section, slow.section) and fast.lines == slow.lines


def test_bulk_row_formatting_equals_format_row():
    """The rows of a forecast table formatted at once are the text of format_row, row by row: halves at the
    0.1 sfu rounding, negative zero, NaN, ap beyond the Kp table, whole and half ap."""
    rng = np.random.default_rng(7)
    n = 400
    mjd = 40000 + np.sort(rng.choice(60000, n, replace=False))
    ap = np.concatenate([rng.uniform(0.0, 450.0, n - 6), [0.5, 1.5, 2.5, 399.5, 400.0, 407.0]])
    cols = [rng.uniform(60.0, 300.0, n) for _ in range(6)]
    cols[0][:5] = [70.25, 70.35, -0.0, -0.04, np.nan]
    cols[3][:4] = [0.05, 0.15, 99.95, 1e-9]
    got = cssi.format_rows(mjd, ap, tuple(cols[:3]), tuple(cols[3:]))
    want = [
        cssi.format_row(int(d), np.full(8, a), a, (c[0], c[1], c[2]), (c[3], c[4], c[5]))
        for d, a, *c in zip(mjd, ap, *cols, strict=True)
    ]
    assert got == want
    with pytest.raises(ValueError):
        cssi.format_rows(mjd, ap[:-1], tuple(cols[:3]), tuple(cols[3:]))


def test_a_written_index_gives_the_same_tables_and_is_not_used_when_stale(tmp_path):
    # a campaign's workers read the parent's as-of tables through the index instead of building the forecast
    kw = {"horizon_years": 3.0, "cache_dir": tmp_path}
    src = space_weather_source("as-of", EPOCH, **kw)
    assert space_weather_source("as-of", EPOCH, tables_only=True, **kw).__class__ is space_weather.SpaceWeatherSource
    src.write_index()
    idx = space_weather_source("as-of", EPOCH, tables_only=True, **kw)
    assert isinstance(idx, space_weather.IndexedTables) and idx.n_members == src.n_members
    assert [idx.table_path(m) for m in [None, *range(src.n_members)]] == [
        src.table_path(m) for m in [None, *range(src.n_members)]
    ]
    with pytest.raises(InputError, match="member"):
        idx.table_path(src.n_members)
    # another question (a longer horizon), or the parent's own build, does not take the index
    assert not isinstance(space_weather_source("as-of", EPOCH, horizon_years=4.0, cache_dir=tmp_path, tables_only=True),
                          space_weather.IndexedTables)
    assert isinstance(space_weather_source("as-of", EPOCH, **kw), space_weather.SpaceWeatherSource)
    # a table removed from the cache: the index is not used (the forecast is built again)
    Path(src.table_path(3)).unlink()
    again = space_weather_source("as-of", EPOCH, tables_only=True, **kw)
    assert isinstance(again, space_weather.SpaceWeatherSource)
    assert Path(again.table_path(3)).name == Path(src.table_path(3)).name
