"""The ballistic-coefficient fit (issue 20, item 2) on a synthetic history: a trajectory of our own propagator
with a known C_b, turned into SGP4 element sets (each set reproduces the trajectory's state at its epoch), is
fitted back; the known C_b must come out within 2σ of the fit (and within 2 %)."""

from __future__ import annotations

import math
from datetime import timedelta

import numpy as np
import pytest
from deorbit import _native
from deorbit.lifetime.fit import BSTAR_SIGMA_REL, fit_ballistic_coefficient
from deorbit.lifetime.tle import TrackingHistory, element_set, iso, utc
from deorbit.orbit import propagate

CB_TRUE = 0.02
EPOCH = utc("2023-03-01T00:00:00Z")
_EPOCH0 = utc("1949-12-31T00:00:00Z")


def _gcrf_to_teme(t, r, v):
    """The inverse of the TEME -> GCRF rotation at t (built from the rotation of the unit vectors)."""
    from deorbit.lifetime.teme import teme_to_gcrf

    cols = [np.asarray(teme_to_gcrf(t, e, np.zeros(3))[0], dtype=float) for e in np.eye(3)]
    rot = np.column_stack(cols)  # r_gcrf = rot @ r_teme
    return rot.T @ r, rot.T @ v


def _lam(el):
    a, e, i, raan, argp, ta = el
    ecc_anom = 2.0 * math.atan2(math.sqrt(1 - e) * math.sin(ta / 2), math.sqrt(1 + e) * math.cos(ta / 2))
    mean = ecc_anom - e * math.sin(ecc_anom)
    return np.array([a, e * math.cos(argp), e * math.sin(argp), i, raan, argp + mean])


def _sgp4_set(t, r_teme, v_teme, line):
    """An SGP4 element set (B* = 0) whose TEME state at t is (r_teme, v_teme): the mean elements found by a
    fixed-point iteration on the osculating elements (a, e cos ω, e sin ω, i, Ω, ω + M)."""
    from sgp4.api import WGS72, Satrec

    target = _lam(_native.state_to_elements(list(r_teme), list(v_teme)))
    x = target.copy()
    days = (t - _EPOCH0).total_seconds() / 86400.0
    for _ in range(40):
        a, h, k, inc, raan, lam = x
        e = math.hypot(h, k)
        argp = math.atan2(k, h)
        n = math.sqrt(3.986004418e14 / a**3) * 60.0  # rad/min
        sat = Satrec()
        sat.sgp4init(WGS72, "i", 99999, days, 0.0, 0.0, 0.0, e, argp, inc, lam - argp, n, raan)
        es = element_set(sat, "99999", line, "SYNTH")
        rs, vs = es.teme_state(t)
        got = _lam(_native.state_to_elements(list(rs), list(vs)))
        d = target - got
        d[3:] = (d[3:] + math.pi) % (2 * math.pi) - math.pi
        x = x + d
        if np.linalg.norm(rs - r_teme) < 0.01:
            break
    assert np.linalg.norm(rs - r_teme) < 1.0
    return es


@pytest.fixture(scope="module")
def synthetic():
    from deorbit.lifetime.space_weather import space_weather_source

    src = space_weather_source("constant", EPOCH, horizon_years=1.0, f107=150.0, f107a=150.0, ap=15.0)
    table = src.table_path(None)
    with open(table, encoding="utf-8") as f:
        text = f.read()
    r0, v0 = _native.elements_to_state(6378137.0 + 400e3, 0.001, math.radians(97.5), 0.3, 0.5, 0.0)
    res = propagate(
        iso(EPOCH),
        r0,
        v0,
        8 * 86400.0,
        gravity="j4",  # the physics of the fit's model (J2-J4)
        atmosphere="nrlmsise00",
        space_weather_text=text,
        cd=1.0,
        area_m2=CB_TRUE,
        mass_kg=1.0,
        output_step_s=60.0,
        rtol=1e-10,
        atol_m=1e-4,
    )
    t_s = np.asarray(res["t_s"])
    sets = []
    for k, when in enumerate(np.arange(0.25, 8.0, 0.5) * 86400.0):
        j = int(np.argmin(np.abs(t_s - when)))
        t = EPOCH + timedelta(seconds=float(t_s[j]))
        r, v = _gcrf_to_teme(t, np.asarray(res["r_gcrf_m"][j]), np.asarray(res["v_gcrf_m_s"][j]))
        sets.append(_sgp4_set(t, r, v, 2 * k + 1))
    return TrackingHistory("synthetic.tle", "99999", tuple(sets)), table


@pytest.mark.parametrize("propagator", ["numerical", "averaged"])
def test_fit_recovers_the_known_ballistic_coefficient(synthetic, propagator):
    # the history is a numerical trajectory: the averaged model must recover its C_b as well
    hist, table = synthetic
    at = hist.latest().epoch_utc
    fit = fit_ballistic_coefficient(hist, at, space_weather_file=table, propagator=propagator)
    assert fit.propagator == propagator and f"({propagator} model)" in fit.note
    assert fit.method == "decay fit" and fit.sets_used == len(hist)
    assert fit.sets_rejected == 0
    assert fit.sigma_m2_kg > 0
    assert abs(fit.ballistic_coefficient_m2_kg - CB_TRUE) <= 2.0 * fit.sigma_m2_kg
    assert abs(fit.ballistic_coefficient_m2_kg / CB_TRUE - 1.0) < 0.02
    assert fit.rms_km < 0.2


def test_prior_and_outlier(synthetic):
    hist, table = synthetic
    at = hist.latest().epoch_utc
    # a far-off prior moves a well-determined fit little
    fit = fit_ballistic_coefficient(hist, at, space_weather_file=table, prior_m2_kg=0.03)
    assert abs(fit.ballistic_coefficient_m2_kg / CB_TRUE - 1.0) < 0.05
    assert fit.prior_m2_kg == 0.03
    # a set shifted 3 km up is rejected as an outlier, with the reason
    bad = list(hist.sets)
    s = bad[8]
    r, v = s.teme_state(s.epoch_utc)
    bad[8] = _sgp4_set(s.epoch_utc, r * (1 + 3e3 / np.linalg.norm(r)), v, s.line)
    fit = fit_ballistic_coefficient(TrackingHistory("x", "99999", tuple(bad)), at, space_weather_file=table)
    assert [x.line for x in fit.rejected] == [s.line]
    assert "outlier" in fit.rejected[0].reason
    assert abs(fit.ballistic_coefficient_m2_kg / CB_TRUE - 1.0) < 0.03


def test_single_set_is_a_bstar_first_guess(synthetic):
    from sgp4.api import WGS72, Satrec

    hist, table = synthetic
    s = hist.sets[0]
    sat = Satrec()
    r = s.satrec
    sat.sgp4init(
        WGS72,
        "i",
        99999,
        (s.epoch_utc - _EPOCH0).total_seconds() / 86400.0,
        2e-4,
        0.0,
        0.0,
        r.ecco,
        r.argpo,
        r.inclo,
        r.mo,
        r.no_kozai,
        r.nodeo,
    )
    one = TrackingHistory("one.tle", "99999", (element_set(sat, "99999", 1, None),))
    fit = fit_ballistic_coefficient(one, s.epoch_utc, space_weather_file=table)
    assert fit.method == "B* first guess"
    assert "first guess" in fit.note and "wide" in fit.note
    assert fit.ballistic_coefficient_m2_kg == pytest.approx(2 * 2e-4 / 0.15696615)
    assert fit.sigma_m2_kg == pytest.approx(BSTAR_SIGMA_REL * fit.ballistic_coefficient_m2_kg)


def test_sets_before_a_manoeuvre_are_rejected(synthetic):
    hist, table = synthetic
    sets = list(hist.sets)
    for k in range(8, len(sets)):  # from set 8 on, the orbit is 1.5 km higher: a boost
        s = sets[k]
        r, v = s.teme_state(s.epoch_utc)
        sets[k] = _sgp4_set(s.epoch_utc, r * (1 + 1.5e3 / np.linalg.norm(r)), v, s.line)
    fit = fit_ballistic_coefficient(
        TrackingHistory("m", "99999", tuple(sets)), sets[-1].epoch_utc, space_weather_file=table
    )
    assert [x.line for x in fit.rejected] == [s.line for s in sets[:8]]
    assert all("before a manoeuvre" in x.reason for x in fit.rejected)
    assert fit.sets_used == len(sets) - 8
