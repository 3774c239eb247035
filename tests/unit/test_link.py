"""The D3 downlink budget: closed forms, the BER curves, the budget's bookkeeping, passes over a station."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from conftest import ROOT
from deorbit.analysis import link as lk
from deorbit.errors import DeorbitError, ScenarioError

SHIPPED = ROOT / "scenarios" / "d3" / "link.toml"
R_KM = lk.R_EARTH_EQ_KM


@pytest.mark.parametrize("altitude_km", [400.0, 600.0, 2000.0])
def test_slant_range_at_zenith_is_the_altitude(altitude_km):
    assert lk.slant_range_km(altitude_km, 90.0) == pytest.approx(altitude_km, rel=1e-12)


def test_slant_range_at_the_horizon_is_the_tangent_length():
    h = 600.0
    assert lk.slant_range_km(h, 0.0) == pytest.approx(math.sqrt((R_KM + h) ** 2 - R_KM**2), rel=1e-12)


def test_slant_range_closes_the_triangle():
    # law of cosines back: |station + d u| = R + h, u at the elevation above the local horizontal
    h, el = 600.0, 5.0
    d = lk.slant_range_km(h, el)
    e = math.radians(el)
    x, y = d * math.cos(e), R_KM + d * math.sin(e)
    assert math.hypot(x, y) == pytest.approx(R_KM + h, rel=1e-12)
    ranges = [lk.slant_range_km(h, x) for x in range(0, 91, 5)]
    assert all(a > b for a, b in itertools.pairwise(ranges))


def test_free_space_path_loss_reference_values():
    assert lk.free_space_path_loss_dB(1.0, 1000.0) == pytest.approx(92.45, abs=0.01)
    base = lk.free_space_path_loss_dB(2329.0, 435.0)
    assert lk.free_space_path_loss_dB(2 * 2329.0, 435.0) - base == pytest.approx(20 * math.log10(2), abs=1e-9)
    assert lk.free_space_path_loss_dB(2329.0, 870.0) - base == pytest.approx(20 * math.log10(2), abs=1e-9)


def test_noise_temperature_of_a_noise_figure():
    assert lk.system_noise_temperature_K(165.0, 0.0) == pytest.approx(165.0)
    assert lk.system_noise_temperature_K(0.0, 10 * math.log10(2)) == pytest.approx(290.0)


def test_ber_curves():
    grid = np.linspace(-2.0, 16.0, 50)
    for mod in ("gmsk", "bpsk", "dpsk", "noncoherent_fsk"):
        ber = [lk.bit_error_rate(x, mod) for x in grid]
        assert all(a > b for a, b in itertools.pairwise(ber)), mod
        assert 0.0 < ber[-1] < ber[0] <= 0.5
    # textbook anchor: coherent BPSK reaches 1e-5 at 9.59 dB; MSK (GMSK with alpha = 1) is the same curve
    assert lk.bit_error_rate(9.59, "bpsk") == pytest.approx(1.0e-5, rel=0.02)
    assert lk.bit_error_rate(7.0, "gmsk", gmsk_alpha=1.0) == pytest.approx(lk.bit_error_rate(7.0, "bpsk"))
    # the degradation factor costs 10 log10(1/alpha) dB
    shift = 10 * math.log10(1 / 0.68)
    assert lk.bit_error_rate(8.0 + shift, "gmsk", 0.68) == pytest.approx(
        lk.bit_error_rate(8.0, "bpsk"), rel=1e-9
    )
    assert lk.bit_error_rate(10.0, "dpsk") == pytest.approx(0.5 * math.exp(-10.0))
    with pytest.raises(ValueError, match="modulation"):
        lk.bit_error_rate(5.0, "qam")


@pytest.mark.parametrize("mod", ["gmsk", "bpsk", "noncoherent_fsk"])
def test_required_eb_n0_inverts_the_ber(mod):
    for ber in (1e-3, 1e-6, 1e-12):
        x = lk.required_eb_n0_dB(ber, mod)
        assert lk.bit_error_rate(x, mod) == pytest.approx(ber, rel=1e-6)


def test_budget_adds_up():
    b = lk.budget(lk.LinkScenario())
    k_t = 10 * math.log10(lk.BOLTZMANN_J_K * b["system_noise_temperature_K"])
    assert b["eirp_dBW"] == pytest.approx(0.0 - 1.0)
    assert b["other_losses_dB"] == pytest.approx(3.0 + 1.0 + 0.5)
    assert b["c_n0_dB_Hz"] == pytest.approx(
        b["eirp_dBW"] - b["path_loss_dB"] - b["other_losses_dB"] + 0.0 - k_t
    )
    assert b["eb_n0_dB"] == pytest.approx(b["c_n0_dB_Hz"] - 10 * math.log10(9600.0))
    assert b["snr_dB"] == pytest.approx(b["eb_n0_dB"])  # noise bandwidth = bit rate by default
    assert b["margin_dB"] == pytest.approx(b["eb_n0_dB"] - b["required_eb_n0_dB"])
    wide = lk.LinkScenario(radio=lk.LinkRadio(noise_bandwidth_Hz=19200.0))
    assert lk.budget(wide)["snr_dB"] == pytest.approx(b["snr_dB"] - 10 * math.log10(2), abs=1e-9)


def test_doubling_the_power_adds_3_dB_in_free_space():
    one = lk.budget(lk.LinkScenario(radio=lk.LinkRadio(rf_power_W=1.0)))
    two = lk.budget(lk.LinkScenario(radio=lk.LinkRadio(rf_power_W=2.0)))
    assert two["snr_dB"] - one["snr_dB"] == pytest.approx(10 * math.log10(2), abs=1e-12)
    assert two["ber"] < one["ber"]


def test_paper_figures_follow_from_a_lossless_290_K_link_on_the_bpsk_curve():
    """What the paper's STK run must have assumed (docs/VALIDATION.md, R35): with a 290 K system, no
    polarisation/line/atmospheric loss and the coherent BPSK/MSK curve, 1 W gives 10.6 dB and a BER
    near 1e-6, 2 W a BER near 2e-12; with the degraded GMSK curve the 1 W BER would be far worse."""
    stk = lk.LinkScenario(
        losses=lk.LinkLosses(polarisation_dB=0.0, line_dB=0.0, atmospheric_dB=0.0),
        noise=lk.LinkNoise(antenna_temperature_K=290.0, receiver_noise_figure_dB=0.0),
    )
    rows = {}
    for power in (1.0, 2.0):
        scn = stk.model_copy(update={"radio": lk.LinkRadio(rf_power_W=power, modulation="bpsk")})
        rows[power] = lk.budget(scn)
    assert rows[1.0]["eb_n0_dB"] == pytest.approx(10.8, abs=0.5)
    assert 1e-7 < rows[1.0]["ber"] < 1e-5
    assert 5e-13 < rows[2.0]["ber"] < 2e-11
    # the paper's 2 W BER is the BPSK curve 3 dB above its own 1 W SNR (not at its printed 12 dB)
    assert lk.bit_error_rate(10.8 + 10 * math.log10(2), "bpsk") == pytest.approx(2.2e-12, rel=0.15)
    assert lk.bit_error_rate(12.0, "bpsk") > 1e-9
    assert lk.bit_error_rate(10.8, "gmsk", 0.68) > 1e-5


def test_elevation_of_a_spacecraft_over_the_station_is_90_deg():
    scn = lk.LinkScenario()
    st = scn.station
    site, up = lk.station_itrf_m(st.lat_deg, st.lon_deg, st.altitude_m)
    mjd0 = 58119.0
    theta = lk.earth_rotation_angle_rad(mjd0)
    r_itrf = np.asarray(site) + 600e3 * np.asarray(up)
    c, s = math.cos(theta), math.sin(theta)
    r_gcrf = np.array([[c * r_itrf[0] - s * r_itrf[1], s * r_itrf[0] + c * r_itrf[1], r_itrf[2]]])
    el, rng = lk.elevations_deg(scn, mjd0, np.array([0.0]), r_gcrf)
    assert el[0] == pytest.approx(90.0, abs=1e-9)
    assert rng[0] == pytest.approx(600.0, rel=1e-9)


def test_find_passes_interpolates_the_mask_crossings():
    t = np.arange(0.0, 200.0, 10.0)
    el = 30.0 - np.abs(t - 100.0) * 0.5  # a tent: 30 deg at t = 100 s, 5 deg at t = 50 s and 150 s
    el = np.where(el < -5.0, -5.0, el)
    (p,) = lk.find_passes(t, el, np.full_like(t, 1000.0), 5.0)
    assert p["aos_s"] == pytest.approx(50.0)
    assert p["los_s"] == pytest.approx(150.0)
    assert p["max_elevation_deg"] == pytest.approx(30.0)
    assert lk.find_passes(t, el, np.full_like(t, 1000.0), 31.0) == []


def test_contact_windows_of_the_shipped_scenario():
    scn = lk.load_link(SHIPPED)
    out = lk.contact_windows(scn)
    passes = out["passes"]
    assert 3 <= out["n_passes"] <= 8  # a 51.6 deg orbit over a 29.6 deg N station
    for p in passes:
        assert scn.station.elevation_mask_deg <= p["max_elevation_deg"] <= 90.0
        assert 0.0 < p["duration_s"] < 16 * 60  # the longest 600 km pass above 5 deg lasts about 13 min
        # the closest range is the spherical slant range at the peak elevation (ellipsoid, J2: tens of km)
        assert p["min_range_km"] == pytest.approx(lk.slant_range_km(600.0, p["max_elevation_deg"]), abs=40.0)
    starts = [p["aos_s"] for p in passes]
    assert starts == sorted(starts)
    assert all(a["los_s"] < b["aos_s"] for a, b in itertools.pairwise(passes))
    low = lk.contact_windows(
        scn.model_copy(update={"station": scn.station.model_copy(update={"elevation_mask_deg": 0.0})})
    )
    assert low["contact_s"] > out["contact_s"]


def test_bad_link_files_name_the_field(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('kind = "link"\n[radio]\nrf_powr_W = 2.0\n')
    with pytest.raises(ScenarioError, match=r"radio\.rf_powr_W: unknown field"):
        lk.load_link(bad)
    bad.write_text("[losses]\nline_dB = -1.0\n")
    with pytest.raises(ScenarioError, match=r"losses\.line_dB: must be >= 0"):
        lk.load_link(bad)
    bad.write_text('[passes]\nepoch = "2018-13-01"\n')
    with pytest.raises(DeorbitError, match="epoch"):
        lk.load_link(bad)
    with pytest.raises(ScenarioError, match=r"--rf-power-W must be > 0"):
        lk.load_link(SHIPPED, {"radio.rf_power_W": -1.0})
    with pytest.raises(ScenarioError, match=r"--elevation-mask-deg must be <= 90"):
        lk.load_link(SHIPPED, {"station.elevation_mask_deg": 95.0})
    assert (
        lk.load_link(SHIPPED, {"radio.rf_power_W": 2.0, "geometry.elevation_deg": None}).radio.rf_power_W
        == 2.0
    )
