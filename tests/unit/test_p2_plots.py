"""The shipped coastlines, the antimeridian handling of the lon/lat map helpers, and the P2 plots written
from small synthetic runs (full, guidance-only, and with missing or NaN values)."""

import numpy as np
import pytest
from deorbit import mapdata
from deorbit.sims.p2 import plots as p2

HOUR_S = 3600.0


def _nearest_vertex_deg(lon: float, lat: float) -> float:
    pts = np.vstack(mapdata.coastlines())
    return float(np.min(np.hypot(pts[:, 0] - lon, pts[:, 1] - lat)))


def test_coastlines_load_as_many_lon_lat_polylines():
    lines = mapdata.coastlines()
    assert len(lines) > 100
    assert sum(len(x) for x in lines) > 3000
    for line in lines:
        assert line.ndim == 2 and line.shape[1] == 2 and len(line) >= 2
        assert np.all((line[:, 0] >= -180.0) & (line[:, 0] <= 180.0))
        assert np.all((line[:, 1] >= -90.0) & (line[:, 1] <= 90.0))
        assert np.max(np.abs(np.diff(line[:, 0]))) < 180.0  # no polyline runs across the seam
    assert mapdata.coastlines()[0] is lines[0]  # cached
    with pytest.raises(ValueError):
        lines[0][0, 0] = 0.0  # read-only


def test_outline_passes_known_capes_and_leaves_out_land_borders():
    assert _nearest_vertex_deg(18.5, -34.4) < 0.5  # Cape of Good Hope
    assert _nearest_vertex_deg(142.53, -10.69) < 0.5  # Cape York
    assert _nearest_vertex_deg(-9.5, 38.8) < 0.5  # Cabo da Roca
    assert _nearest_vertex_deg(14.6, 51.5) > 1.5  # the German-Polish border, inland
    assert _nearest_vertex_deg(-100.0, 49.0) > 2.0  # the US-Canada border on the prairies
    south = min(float(x[:, 1].min()) for x in mapdata.coastlines())
    assert -90.0 < south < -84.0  # Antarctica's coast, not the data's cut along the pole


def test_parse_polylines_splits_at_blank_lines_and_skips_comments():
    text = "# head\n1 2\n3 4\n\n\n5 6\n7 8\n9 10\n"
    lines = mapdata.parse_polylines(text)
    assert [x.shape for x in lines] == [(2, 2), (3, 2)]
    np.testing.assert_array_equal(lines[1][-1], [9.0, 10.0])


def test_window_shifts_across_the_antimeridian():
    assert mapdata.window_shifts(-175.0, -170.0, (170.0, 200.0)) == [360.0]
    assert mapdata.window_shifts(171.0, 175.0, (170.0, 200.0)) == [0.0]
    assert mapdata.window_shifts(0.0, 10.0, (170.0, 200.0)) == []
    assert mapdata.window_shifts(171.0, 175.0, (-200.0, -160.0)) == [-360.0]
    assert mapdata.window_shifts(-180.0, 180.0, (170.0, 200.0)) == [0.0, 360.0]


def test_coastlines_in_a_window_across_the_antimeridian_are_shifted_into_it():
    lon_range, lat_range = (170.0, 200.0), (-80.0, 75.0)
    lines = mapdata.coastlines_in_window(lon_range, lat_range)
    assert lines
    for line in lines:
        assert line[:, 0].max() >= lon_range[0] and line[:, 0].min() <= lon_range[1]
    assert any(line[:, 0].max() > 185.0 for line in lines)  # Chukotka / Alaska, shifted by +360
    # a synthetic polyline just west of -180 appears at +360 only
    west = np.array([[-179.0, 0.0], [-178.0, 1.0]])
    (moved,) = mapdata.coastlines_in_window(lon_range, lat_range, lines=[west])
    np.testing.assert_allclose(moved[:, 0], [181.0, 182.0])


def test_draw_coastlines_sets_the_window_and_draws_only_overlapping_lines():
    plt = pytest.importorskip("matplotlib.pyplot")
    fig, ax = plt.subplots()
    n = mapdata.draw_coastlines(ax, (170.0, 200.0), (-60.0, 75.0), color="k", lw=0.5)
    assert n > 0
    assert ax.get_xlim() == (170.0, 200.0)
    (coll,) = ax.collections
    segs = coll.get_segments()
    assert len(segs) == n
    assert all(s[:, 0].max() >= 170.0 and s[:, 0].min() <= 200.0 for s in segs)
    plt.close(fig)


def test_lon_near_and_break_at_jumps():
    np.testing.assert_allclose(
        mapdata.lon_near([-179.0, 179.0, 1.0, -1.0], 180.0), [181.0, 179.0, 1.0, 359.0]
    )
    lon, lat = mapdata.break_at_jumps(np.array([170.0, 179.0, -179.0, -170.0]), np.arange(4.0))
    assert np.isnan(lon[2]) and np.isnan(lat[2]) and lon.size == 5


def test_great_circle_and_scale_helpers():
    one_deg = np.pi * p2.MEAN_EARTH_RADIUS_KM / 180.0
    assert p2.great_circle_km((0.0, 0.0), (0.0, 1.0)) == pytest.approx(one_deg, rel=1e-9)
    assert p2.great_circle_km((0.0, 179.5), (0.0, -179.5)) == pytest.approx(one_deg, rel=1e-9)
    assert p2.great_circle_km((60.0, 10.0), (60.0, 10.0)) == 0.0
    assert [p2.nice_length(x) for x in (0.7, 3.0, 7.5, 140.0)] == [0.5, 2.0, 5.0, 100.0]


def test_zoom_window_across_the_antimeridian_contains_both_points():
    points = [(-20.0, 179.5), (-20.3, -179.7)]
    (lo, hi), (lat_lo, lat_hi) = p2.zoom_window(points, 179.5)
    assert lo < 179.5 and hi > 180.3  # -179.7 is drawn at 180.3
    assert hi - lo < 40.0
    assert lat_lo < -20.3 and lat_hi > -20.0


def _run(n: int = 400, lon_end: float = 150.0) -> tuple[dict, dict, dict]:
    """A 30 h run on a 51.6 deg orbit whose ground track ends at ``lon_end``."""
    t = np.linspace(0.0, 30.0 * HOUR_S, n)
    u = 2 * np.pi * (t - t[-1]) / 5400.0
    lat = 51.6 * np.sin(u)
    lon = (lon_end + np.degrees(u) * 0.6 - (t - t[-1]) / 240.0 + 180.0) % 360.0 - 180.0
    cb = np.where(t < 15 * HOUR_S, 0.02, 0.04)
    cols = {
        "t_s": t,
        "altitude_km": np.linspace(400.0, 110.0, n),
        "dx_m": 100 * np.sin(u),
        "dy_m": 800 * np.cos(u / 7),
        "dz_m": np.full(n, 5.0),
        "est_dx_m": 100 * np.sin(u) + 3.0,
        "est_dy_m": 800 * np.cos(u / 7) - 3.0,
        "cb_guidance_m2_kg": cb,
        "cb_command_m2_kg": cb + 1e-3 * np.sin(u),
        "cb_actual_m2_kg": cb,
        "boom_length_m": 10 * cb,
        "motor_on": (np.arange(n) % 17 == 0).astype(float),
        "lat_deg": lat,
        "lon_deg": lon,
        "guidance_lat_deg": lat + 0.01,
        "guidance_lon_deg": lon + 0.01,
        "density_error": 0.1 * np.sin(u / 3),
    }
    guidance = {
        "iterations": [
            {"iteration": 0, "epoch_offset_h": 0.0, "error_km": 900.0, "kind": "initial"},
            {"iteration": 1, "epoch_offset_h": 0.0, "error_km": 80.0, "kind": "inner"},
            {"iteration": 2, "epoch_offset_h": 12.0, "error_km": 150.0, "kind": "step"},
            {"iteration": 3, "epoch_offset_h": 12.0, "error_km": 11.0, "kind": "final"},
        ],
        "cb_profile": [
            {"start_s": 0.0, "end_s": 15 * HOUR_S, "cb_m2_kg": 0.02},
            {"start_s": 15 * HOUR_S, "end_s": 30 * HOUR_S, "cb_m2_kg": 0.04},
        ],
    }
    summary = {
        "target_lat_deg": float(lat[-1]) + 0.1,
        "target_lon_deg": float(lon[-1]) + 0.2,
        "guidance_reentry_lat_deg": float(lat[-1]) + 0.05,
        "guidance_reentry_lon_deg": float(lon[-1]) + 0.1,
        "reentry_lat_deg": float(lat[-1]),
        "reentry_lon_deg": float(lon[-1]),
        "guidance_error_km": 11.0,
        "tracking_error_km_at_120km": 1.2,
        "cb_min_m2_kg": 0.01,
        "cb_max_m2_kg": 0.05,
    }
    return cols, guidance, summary


NAMES = ["fig09_tracking.png", "ground_track.png", "cb_profile.png", "guidance_convergence.png"]


def _written(paths, tmp_path, names):
    assert [p.name for p in paths] == names
    for p in paths:
        assert p.parent == tmp_path and p.stat().st_size > 1000
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_p2_plots_across_the_antimeridian_with_gaps(tmp_path):
    cols, guidance, summary = _run(lon_end=179.7)
    cols["lat_deg"][-60:-50] = np.nan
    summary.update(target_lon_deg=-179.6, guidance_reentry_lon_deg=-179.9)
    _written(p2.p2_plots(cols, guidance, summary, tmp_path, title="unit"), tmp_path, NAMES)


def test_guidance_only_run_with_missing_values(tmp_path):
    _, guidance, summary = _run()
    summary.update(reentry_lat_deg=None, reentry_lon_deg=float("nan"), cb_min_m2_kg=None)
    guidance["iterations"][1]["error_km"] = None
    guidance["iterations"][2]["error_km"] = 0.0
    _written(p2.p2_plots(None, guidance, summary, tmp_path), tmp_path, NAMES[1:])


def test_one_sample_run_without_optional_columns_points_or_guidance(tmp_path):
    one = {k: v[:1] for k, v in _run()[0].items() if k not in ("est_dx_m", "density_error", "boom_length_m")}
    _written(p2.p2_plots(one, None, None, tmp_path), tmp_path, NAMES)


def test_columns_without_samples_count_as_a_guidance_only_run(tmp_path, monkeypatch):
    calls = []
    for name in ("tracking_plot", "ground_track_plot", "cb_profile_plot", "convergence_plot"):
        monkeypatch.setattr(p2, name, lambda *args, _n=name: calls.append((_n, args)) or args[-2])
    paths = p2.p2_plots({"t_s": np.array([])}, {}, {}, tmp_path)
    assert [p.name for p in paths] == NAMES[1:]
    assert [n for n, _ in calls] == ["ground_track_plot", "cb_profile_plot", "convergence_plot"]
    assert calls[0][1][0] is None and calls[1][1][0] is None  # no columns passed on


def test_fig08_histograms_drop_missing_values(tmp_path):
    rng = np.random.default_rng(3)
    values, dropped = p2.finite_values([1.0, None, float("nan"), 3.0, float("inf")])
    np.testing.assert_array_equal(values, [1.0, 3.0])
    assert dropped == 3
    out = p2.fig08_histograms(
        list(rng.gamma(3.0, 4.0, 200)) + [None, float("nan")], rng.gamma(2.0, 0.8, 200), tmp_path / "f8.png"
    )
    assert out == tmp_path / "f8.png" and out.stat().st_size > 1000
    assert p2.fig08_histograms([None, float("nan")], [2.0], tmp_path / "edge.png", title="edge").exists()


def test_the_tracking_scale_ignores_the_fall_after_control_ends():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from deorbit.sims.p2 import plots_tracking as pt

    h = np.linspace(0.0, 10.0, 101)
    err = np.where(h <= 9.0, 0.2 * np.sin(h), 0.0)
    err[-1] = 5.0  # the spike of the uncontrolled fall
    fig, ax = plt.subplots()
    note = pt._tracking_limits(ax, h, [err], 9.0)
    lo, hi = ax.get_ylim()
    assert hi < 1.0 and lo > -1.0 and "5.00 km" in note
    assert pt._tracking_limits(ax, h, [err], float("nan")) == ""  # no crossing: every sample counts
    assert ax.get_ylim()[1] > 5.0
    plt.close(fig)


def test_the_zoom_window_keeps_points_km_apart_apart_and_the_track_passes_its_samples():
    pts = [(30.0, 45.0), (29.89, 44.88), (29.93, 44.92)]  # ≈ 17, 11, 6 km apart
    _, (y0, y1) = p2.zoom_window(pts, 45.0)
    assert (y1 - y0) * p2.KM_PER_DEG < 80.0  # a window of tens of km, not a thousand
    t = np.arange(0.0, 600.0, 60.0)
    lat, lon = 10.0 + 0.2 * t / 60.0, 20.0 + 0.3 * t / 60.0
    dlat, dlon = p2.densify_track(t, lat, lon)
    assert dlat.size > 5 * t.size
    for la, lo in zip(lat, lon):  # every sample is on the drawn line
        assert np.min(np.hypot(dlat - la, dlon - lo)) < 1e-9
    assert (
        p2._lon_label(180.0) == "180" and p2._lon_label(-180.0) == "-180" and p2._lon_label(200.0) == "-160"
    )
