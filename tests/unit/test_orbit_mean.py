"""The one-orbit moving average used by the P1 perigee/apogee plot."""

import numpy as np
from deorbit.sims.p1.plots import _period_s, orbit_mean


def test_removes_a_once_per_orbit_oscillation_with_a_changing_period():
    t = np.arange(0.0, 60_000.0, 10.0)
    period = 6000.0 - 0.01 * t  # the orbit shrinks
    phase = 2 * np.pi * np.cumsum(np.full_like(t, 10.0) / period)
    x = 500.0 - 1e-3 * t + 7.0 * np.sin(phase)
    m = orbit_mean(t, x, period)
    inner = (t > 4000) & (t < t[-1] - 4000)
    trend = 500.0 - 1e-3 * t
    assert np.max(np.abs(m[inner] - trend[inner])) < 0.1  # the ±7 band is gone
    assert np.max(np.abs(x[inner] - trend[inner])) > 6.0


def test_unknown_period_returns_the_samples():
    t = np.arange(5.0)
    x = np.array([1.0, 4.0, 2.0, 8.0, 5.0])
    np.testing.assert_array_equal(orbit_mean(t, x, np.full(5, np.nan)), x)


def test_period_of_a_leo_orbit():
    assert abs(_period_s(np.array([6778.137]))[0] - 5553.6) < 0.5
    assert np.isnan(_period_s(np.array([-1.0]))[0])
