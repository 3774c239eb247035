"""The footprint map of the re-entry window: the track and its three points for a window of a few
revolutions; the band of latitudes (not a painted-over mesh of lines, not points that pretend to a place)
for a window of many; the legend off the map."""

from __future__ import annotations

import datetime as dt
import math

import numpy as np
import pytest
from deorbit.compliance import footprint
from deorbit.exchange.groundtrack import window_track
from deorbit.scenario.base import MU_EARTH_M3_S2

EPOCH = dt.datetime(2024, 1, 1, tzinfo=dt.UTC)
A_M = 6_578_137.0  # 200 km


def _track(start, median, end):
    from deorbit import _native

    r, v = _native.elements_to_state(A_M, 0.001, math.radians(51.6), 0.1, 0.0, 0.0)
    days = np.linspace(0.0, 3000.0, 3001)
    return window_track(EPOCH, r, v, days, np.full_like(days, 200.0), start, median, end)


@pytest.fixture
def drawn(monkeypatch):
    import deorbit.plots

    figs = []

    def keep(fig, path):
        figs.append(fig)
        return path

    monkeypatch.setattr(deorbit.plots, "save_figure", keep)
    return figs


def test_period_of_a_finely_sampled_track_is_the_orbits():
    track = _track(10.0, 10.05, 10.2)
    assert footprint.track_period_s(track) == pytest.approx(2 * math.pi * math.sqrt(A_M**3 / MU_EARTH_M3_S2),
                                                            rel=0.03)


def test_a_short_window_draws_the_track_and_its_three_points(drawn, tmp_path):
    footprint.footprint_plot(_track(10.0, 10.05, 10.2), tmp_path / "f.png")
    ax = drawn[0].axes[0]
    labels = [line.get_label() for line in ax.get_lines()]
    assert {"ground track over the 5-95 % window", "5 % epoch", "95 % epoch", "median re-entry"} <= set(labels)
    legend = ax.get_legend()
    assert legend.get_bbox_to_anchor().y0 < ax.get_window_extent().y0  # below the map, not over it


def test_a_window_of_many_revolutions_draws_the_band_and_says_the_point_is_nominal(drawn, tmp_path):
    track = _track(100.0, 1000.0, 2900.0)
    footprint.footprint_plot(track, tmp_path / "f.png")
    ax = drawn[0].axes[0]
    labels = [line.get_label() for line in ax.get_lines()]
    assert "ground track over the 5-95 % window" not in labels and "5 % epoch" not in labels
    assert any("nominal" in lab for lab in labels)
    band = [p for p in ax.patches if "possible re-entry latitudes" in p.get_label()]
    assert len(band) == 1
    ys = band[0].get_path().transformed(band[0].get_patch_transform()).vertices[:, 1]
    assert max(ys) == pytest.approx(51.6, abs=0.1) and min(ys) == pytest.approx(-51.6, abs=0.1)
    assert "revolutions" in ax.get_title() and "unknown" in ax.get_title()
