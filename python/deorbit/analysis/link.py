"""UHF downlink budget of the D3 CubeSat and its contact windows over a ground station (D3 paper §6.2).

The budget is the textbook chain, in decibels (docs/VALIDATION.md, "D3 analyses", states every assumption):

    slant range   d = sqrt((R + h)^2 - (R cos el)^2) - R sin el        (spherical Earth, R = 6378.137 km)
    path loss     L_fs = 20 log10(4 pi d f / c)
    EIRP          P_tx[dBW] + G_sc[dBi]
    C/N0          EIRP - L_fs - L_pol - L_line - L_atm + G_gs - 10 log10(k T_sys)
    Eb/N0         C/N0 - 10 log10(R_b);   SNR = C/N0 - 10 log10(B_noise)
    T_sys         T_antenna + T0 (10^(NF/10) - 1),  T0 = 290 K

and the bit error rate of the chosen modulation (coherent GMSK: BER = Q(sqrt(2 alpha Eb/N0)), the
degradation factor alpha about 0.68 for BT = 0.3). Contact windows come from a J2 propagation of a circular
orbit by the core; the station's elevation uses an Earth-fixed frame reached from GCRF by the Earth rotation
angle alone (precession-nutation and polar motion neglected: about 0.1 deg of pole offset in 2018, a few
seconds of AOS/LOS).
"""

from __future__ import annotations

import datetime as _dt
import math
from pathlib import Path
from typing import Any, Literal

from pydantic import Field, ValidationError, model_validator

from deorbit._input import ArgumentError, check_number
from deorbit.scenario.base import R_EARTH_EQ_KM, WGS84_F, EpochStr, Strict, field_error
from deorbit.sims.units import DAY_S, HOUR_S

SPEED_OF_LIGHT_M_S = 299_792_458.0
BOLTZMANN_J_K = 1.380649e-23
REFERENCE_TEMPERATURE_K = 290.0
"""The IEEE reference temperature of a noise figure."""
M_PER_KM = 1000.0
HZ_PER_MHZ = 1.0e6
MAX_BER = 0.5
JD_MJD_OFFSET = 2_400_000.5
JD_J2000 = 2_451_545.0
ERA_AT_J2000_TURNS = 0.7790572732640
ERA_TURNS_PER_UT1_DAY = 1.00273781191135448
MIN_BUDGET_ALTITUDE_KM = 100.0
"""The lowest budget point: the Karman line (no orbit is flown lower)."""
MAX_EB_N0_DB = 300.0
"""Eb/N0 above which 10^(x/10) is held (it would overflow; the BER is 0 long before)."""
MODULATIONS = ("gmsk", "bpsk", "dpsk", "noncoherent_fsk")


class LinkRadio(Strict):
    rf_power_W: float = Field(1.0, gt=0.0, le=100.0, description="transmitter RF output")
    frequency_MHz: float = Field(435.0, ge=30.0, le=30_000.0, description="UTRX downlink (UHF amateur band)")
    data_rate_bit_s: float = Field(9600.0, gt=0.0, le=1.0e9)
    noise_bandwidth_Hz: float | None = Field(
        None, gt=0.0, le=1.0e10, description="bandwidth of the quoted SNR; absent: the data rate"
    )
    modulation: Literal["gmsk", "bpsk", "dpsk", "noncoherent_fsk"] = "gmsk"
    gmsk_alpha: float = Field(0.68, gt=0.0, le=1.0, description="GMSK degradation factor (BT = 0.3)")
    target_ber: float = Field(1.0e-5, gt=0.0, lt=MAX_BER, description="BER the margin is quoted against")


class LinkAntennas(Strict):
    spacecraft_gain_dBi: float = Field(-1.0, ge=-40.0, le=40.0, description="turnstile, worst direction")
    ground_gain_dBi: float = Field(0.0, ge=-40.0, le=60.0, description="isotropic, as the paper's run")


class LinkLosses(Strict):
    polarisation_dB: float = Field(3.0, ge=0.0, le=50.0, description="circular to linear mismatch")
    line_dB: float = Field(1.0, ge=0.0, le=50.0, description="cables and connectors, both ends")
    atmospheric_dB: float = Field(0.5, ge=0.0, le=50.0, description="gases and ionosphere at low elevation")


class LinkNoise(Strict):
    antenna_temperature_K: float = Field(
        165.0, ge=0.0, le=10_000.0, description="half the pattern on 290 K ground, half on ~40 K sky"
    )
    receiver_noise_figure_dB: float = Field(2.0, ge=0.0, le=30.0)

    @model_validator(mode="after")
    def _some_noise(self) -> LinkNoise:
        if self.antenna_temperature_K <= 0.0 and self.receiver_noise_figure_dB <= 0.0:
            raise field_error(
                "antenna_temperature_K",
                "the system noise temperature is 0 K with receiver_noise_figure_dB = 0 (a noiseless "
                "receiver); give an antenna temperature > 0 K or a noise figure > 0 dB",
            )
        return self


class LinkGeometry(Strict):
    altitude_km: float = Field(
        600.0, ge=MIN_BUDGET_ALTITUDE_KM, le=40_000.0, description="circular orbit of the budget point"
    )
    elevation_deg: float = Field(5.0, ge=0.0, le=90.0, description="elevation of the budget point")


class LinkStation(Strict):
    name: str = "University of Florida, Gainesville"
    lat_deg: float = Field(29.6436, ge=-90.0, le=90.0, description="geodetic")
    lon_deg: float = Field(-82.3549, ge=-360.0, le=360.0)
    altitude_m: float = Field(30.0, ge=-500.0, le=9000.0)
    elevation_mask_deg: float = Field(5.0, ge=0.0, le=90.0)


class LinkPasses(Strict):
    epoch: EpochStr = "2018-01-01T00:00:00Z"
    altitude_km: float = Field(600.0, ge=150.0, le=40_000.0, description="circular orbit flown")
    inclination_deg: float = Field(51.6, ge=0.0, le=180.0, description="ISS deployment")
    raan_deg: float = Field(0.0, ge=-360.0, le=360.0)
    arg_latitude_deg: float = Field(0.0, ge=-360.0, le=360.0)
    duration_h: float = Field(24.0, gt=0.0, le=240.0)
    step_s: float = Field(20.0, ge=1.0, le=600.0, description="output sampling of the propagation")
    enabled: bool = True


class LinkScenario(Strict):
    kind: Literal["link"] = "link"
    name: str = "link"
    radio: LinkRadio = LinkRadio()
    antennas: LinkAntennas = LinkAntennas()
    losses: LinkLosses = LinkLosses()
    noise: LinkNoise = LinkNoise()
    geometry: LinkGeometry = LinkGeometry()
    station: LinkStation = LinkStation()
    passes: LinkPasses = LinkPasses()


# ---------------------------------------------------------------------------------------------- closed forms


def slant_range_km(altitude_km: float, elevation_deg: float, earth_radius_km: float = R_EARTH_EQ_KM) -> float:
    """Distance from a station on a spherical Earth to a spacecraft at ``altitude_km`` seen at
    ``elevation_deg`` (law of cosines in the triangle Earth centre - station - spacecraft)."""
    check_number("altitude_km", altitude_km, 0.0, 1.0e6, lo_open=True, unit="km")
    check_number("elevation_deg", elevation_deg, 0.0, 90.0, unit="deg")
    check_number("earth_radius_km", earth_radius_km, 0.0, 1.0e6, lo_open=True, unit="km")
    el = math.radians(elevation_deg)
    r_orbit = earth_radius_km + altitude_km
    return math.sqrt(r_orbit**2 - (earth_radius_km * math.cos(el)) ** 2) - earth_radius_km * math.sin(el)


def free_space_path_loss_dB(range_km: float, frequency_MHz: float) -> float:
    """20 log10(4 pi d f / c)."""
    check_number("range_km", range_km, 0.0, 1.0e12, lo_open=True, unit="km")
    check_number("frequency_MHz", frequency_MHz, 0.0, 1.0e9, lo_open=True, unit="MHz")
    d_m = range_km * M_PER_KM
    f_hz = frequency_MHz * HZ_PER_MHZ
    return 20.0 * math.log10(4.0 * math.pi * d_m * f_hz / SPEED_OF_LIGHT_M_S)


def to_dB(ratio: float) -> float:
    check_number("ratio", ratio, 0.0, lo_open=True)
    return 10.0 * math.log10(ratio)


def system_noise_temperature_K(antenna_temperature_K: float, noise_figure_dB: float) -> float:
    """Antenna temperature plus the receiver's noise temperature T0 (F - 1)."""
    check_number("antenna_temperature_K", antenna_temperature_K, 0.0, 1.0e9, unit="K")
    check_number("noise_figure_dB", noise_figure_dB, 0.0, 300.0, unit="dB")
    return antenna_temperature_K + REFERENCE_TEMPERATURE_K * (10.0 ** (noise_figure_dB / 10.0) - 1.0)


def q_function(x: float) -> float:
    """Tail probability of the standard normal distribution."""
    return 0.5 * math.erfc(x / math.sqrt(2.0))


def bit_error_rate(eb_n0_dB: float, modulation: str = "gmsk", gmsk_alpha: float = 0.68) -> float:
    """Bit error rate on an additive white Gaussian noise channel.

    gmsk: Q(sqrt(2 alpha Eb/N0)) (coherent detection; alpha = 0.68 for BT = 0.3, alpha = 1 is MSK);
    bpsk: Q(sqrt(2 Eb/N0)); dpsk: exp(-Eb/N0)/2; noncoherent_fsk: exp(-Eb/(2 N0))/2."""
    check_number("eb_n0_dB", eb_n0_dB, unit="dB")
    check_number("gmsk_alpha", gmsk_alpha, 0.0, 1.0, lo_open=True)
    if modulation not in MODULATIONS:
        raise ArgumentError(f"invalid modulation: must be one of {', '.join(MODULATIONS)}, got {modulation!r}")
    g = 10.0 ** (min(eb_n0_dB, MAX_EB_N0_DB) / 10.0)  # (the BER is 0 long before the power overflows)
    if modulation == "gmsk":
        return q_function(math.sqrt(2.0 * gmsk_alpha * g))
    if modulation == "bpsk":
        return q_function(math.sqrt(2.0 * g))
    if modulation == "dpsk":
        return 0.5 * math.exp(-g)
    if modulation == "noncoherent_fsk":
        return 0.5 * math.exp(-0.5 * g)
    raise AssertionError(modulation)  # (checked above)


def required_eb_n0_dB(ber: float, modulation: str = "gmsk", gmsk_alpha: float = 0.68) -> float:
    """The Eb/N0 at which :func:`bit_error_rate` equals ``ber`` (bisection; the BER falls monotonically)."""
    check_number("ber", ber, 0.0, MAX_BER, lo_open=True, hi_open=True)
    lo, hi = -20.0, 40.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if bit_error_rate(mid, modulation, gmsk_alpha) > ber:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def budget(scn: LinkScenario, range_km: float | None = None) -> dict[str, Any]:
    """Every term of the budget at the scenario's geometry point (or at ``range_km``)."""
    r, a, loss, n = scn.radio, scn.antennas, scn.losses, scn.noise
    if range_km is None:
        range_km = slant_range_km(scn.geometry.altitude_km, scn.geometry.elevation_deg)
    path_loss = free_space_path_loss_dB(range_km, r.frequency_MHz)
    eirp = to_dB(r.rf_power_W) + a.spacecraft_gain_dBi
    other = loss.polarisation_dB + loss.line_dB + loss.atmospheric_dB
    received = eirp - path_loss - other + a.ground_gain_dBi
    t_sys = system_noise_temperature_K(n.antenna_temperature_K, n.receiver_noise_figure_dB)
    n0 = to_dB(BOLTZMANN_J_K * t_sys)
    c_n0 = received - n0
    eb_n0 = c_n0 - to_dB(r.data_rate_bit_s)
    bandwidth = r.noise_bandwidth_Hz if r.noise_bandwidth_Hz is not None else r.data_rate_bit_s
    need = required_eb_n0_dB(r.target_ber, r.modulation, r.gmsk_alpha)
    return {
        "rf_power_W": r.rf_power_W,
        "frequency_MHz": r.frequency_MHz,
        "altitude_km": scn.geometry.altitude_km,
        "elevation_deg": scn.geometry.elevation_deg,
        "slant_range_km": range_km,
        "path_loss_dB": path_loss,
        "eirp_dBW": eirp,
        "other_losses_dB": other,
        "received_power_dBW": received,
        "system_noise_temperature_K": t_sys,
        "c_n0_dB_Hz": c_n0,
        "eb_n0_dB": eb_n0,
        "noise_bandwidth_Hz": bandwidth,
        "snr_dB": c_n0 - to_dB(bandwidth),
        "modulation": r.modulation,
        "ber": bit_error_rate(eb_n0, r.modulation, r.gmsk_alpha),
        "target_ber": r.target_ber,
        "required_eb_n0_dB": need,
        "margin_dB": eb_n0 - need,
    }


# ------------------------------------------------------------------------------------------ contact windows


def station_itrf_m(lat_deg: float, lon_deg: float, altitude_m: float) -> tuple[list[float], list[float]]:
    """The station's Earth-fixed position on the WGS-84 ellipsoid and its local vertical (unit vector)."""
    check_number("lat_deg", lat_deg, -90.0, 90.0, unit="deg")
    check_number("lon_deg", lon_deg, -360.0, 360.0, unit="deg")
    check_number("altitude_m", altitude_m, -1.0e4, 1.0e8, unit="m")
    lat, lon = math.radians(lat_deg), math.radians(lon_deg)
    a_m = R_EARTH_EQ_KM * M_PER_KM
    e2 = WGS84_F * (2.0 - WGS84_F)
    n_m = a_m / math.sqrt(1.0 - e2 * math.sin(lat) ** 2)
    r = [
        (n_m + altitude_m) * math.cos(lat) * math.cos(lon),
        (n_m + altitude_m) * math.cos(lat) * math.sin(lon),
        (n_m * (1.0 - e2) + altitude_m) * math.sin(lat),
    ]
    up = [math.cos(lat) * math.cos(lon), math.cos(lat) * math.sin(lon), math.sin(lat)]
    return r, up


def earth_rotation_angle_rad(mjd_ut1):
    """The IAU 2000 Earth rotation angle of a modified Julian date (a float or an array; UT1 taken equal to
    UTC here: < 1 s, < 0.004 deg)."""
    days = mjd_ut1 + JD_MJD_OFFSET - JD_J2000
    turns = ERA_AT_J2000_TURNS + ERA_TURNS_PER_UT1_DAY * days
    return 2.0 * math.pi * (turns % 1.0)


def elevations_deg(scn: LinkScenario, mjd0_utc: float, t_s, r_gcrf_m):
    """Elevation (deg) and range (km) of each sample seen from the station."""
    import numpy as np

    st = scn.station
    site, up = station_itrf_m(st.lat_deg, st.lon_deg, st.altitude_m)
    theta = earth_rotation_angle_rad(mjd0_utc + np.asarray(t_s) / DAY_S)
    r = np.asarray(r_gcrf_m)
    c, s = np.cos(theta), np.sin(theta)
    r_itrf = np.column_stack([c * r[:, 0] + s * r[:, 1], -s * r[:, 0] + c * r[:, 1], r[:, 2]])
    rho = r_itrf - np.asarray(site)
    dist = np.linalg.norm(rho, axis=1)
    u = np.asarray(up)
    vertical = rho @ u
    horizontal = np.linalg.norm(rho - vertical[:, None] * u, axis=1)
    el = np.degrees(np.arctan2(vertical, horizontal))
    return el, dist / M_PER_KM


def _crossing(t0: float, t1: float, e0: float, e1: float, mask: float) -> float:
    return float(t0 + (mask - e0) * (t1 - t0) / (e1 - e0))


def _peak(t, el, i: int) -> tuple[float, float]:
    """Time and value of the elevation maximum near sample ``i`` (parabola through three samples)."""
    if i == 0 or i == len(el) - 1:
        return float(t[i]), float(el[i])
    y0, y1, y2 = float(el[i - 1]), float(el[i]), float(el[i + 1])
    den = y0 - 2.0 * y1 + y2
    if den >= 0.0:
        return float(t[i]), y1
    x = 0.5 * (y0 - y2) / den
    h = float(t[i + 1] - t[i])
    return float(t[i]) + x * h, y1 - 0.25 * (y0 - y2) * x


def find_passes(t_s, el_deg, range_km, mask_deg: float) -> list[dict[str, float]]:
    """Passes above ``mask_deg``: AOS and LOS (linear interpolation at the mask; a pass cut by the start or
    the end of the series begins or ends there), maximum elevation, duration, closest range."""
    above = el_deg >= mask_deg
    out: list[dict[str, float]] = []
    n = len(el_deg)
    i = 0
    while i < n:
        if not above[i]:
            i += 1
            continue
        j = i
        while j + 1 < n and above[j + 1]:
            j += 1
        aos = float(t_s[i]) if i == 0 else _crossing(t_s[i - 1], t_s[i], el_deg[i - 1], el_deg[i], mask_deg)
        los = (
            float(t_s[j]) if j == n - 1 else _crossing(t_s[j], t_s[j + 1], el_deg[j], el_deg[j + 1], mask_deg)
        )
        k = i + int(el_deg[i : j + 1].argmax())
        t_max, el_max = _peak(t_s, el_deg, k)
        out.append(
            {
                "aos_s": aos,
                "los_s": los,
                "duration_s": los - aos,
                "max_elevation_deg": el_max,
                "max_elevation_s": t_max,
                "min_range_km": float(range_km[i : j + 1].min()),
            }
        )
        i = j + 1
    return out


def _utc(mjd0_utc: float, seconds: float) -> str:
    t = _dt.datetime(1858, 11, 17, tzinfo=_dt.UTC) + _dt.timedelta(days=mjd0_utc, seconds=seconds)
    return t.strftime("%Y-%m-%dT%H:%M:%SZ")


def pass_series(scn: LinkScenario) -> tuple[float, dict[str, Any]]:
    """The scenario's circular orbit propagated (J2, no drag): the epoch's MJD (UTC) and the time (s from the
    epoch), elevation (deg) and range (km) of every sample, with the passes above the station's mask."""
    import numpy as np

    from deorbit import _native

    p = scn.passes
    _, mjd0, _ = _native.check_epoch(p.epoch)
    a_m = (R_EARTH_EQ_KM + p.altitude_km) * M_PER_KM
    r0, v0 = _native.elements_to_state(
        a_m,
        0.0,
        math.radians(p.inclination_deg),
        math.radians(p.raan_deg),
        0.0,
        math.radians(p.arg_latitude_deg),
    )
    res = _native.propagate(
        {"epoch": p.epoch, "r_gcrf_m": r0, "v_gcrf_m_s": v0, "duration_s": p.duration_h * HOUR_S,
         "gravity": "j2", "atmosphere": "none", "output_step_s": p.step_s}
    )
    t = np.asarray(res["t_s"], dtype=float)
    el, rng = elevations_deg(scn, mjd0, t, res["r_gcrf_m"])
    passes = find_passes(t, el, rng, scn.station.elevation_mask_deg)
    return mjd0, {"t_s": t, "elevation_deg": el, "range_km": rng, "passes": passes}


def contact_windows(scn: LinkScenario) -> dict[str, Any]:
    """Propagates the scenario's circular orbit (J2, no drag) and lists its passes over the station, each
    with the budget's SNR and BER at its closest range."""
    p = scn.passes
    mjd0, series = pass_series(scn)
    passes = series["passes"]
    for ps in passes:
        at_best = budget(scn, range_km=ps["min_range_km"])
        ps.update(
            aos_utc=_utc(mjd0, ps["aos_s"]),
            los_utc=_utc(mjd0, ps["los_s"]),
            snr_dB_at_min_range=at_best["snr_dB"],
            ber_at_min_range=at_best["ber"],
        )
    return {
        "station": scn.station.name,
        "elevation_mask_deg": scn.station.elevation_mask_deg,
        "duration_h": p.duration_h,
        "n_passes": len(passes),
        "contact_s": sum(ps["duration_s"] for ps in passes),
        "passes": passes,
    }


# ------------------------------------------------------------------------------------------------ loading

_FLAGS = {
    "radio.rf_power_W": "--rf-power-W",
    "geometry.elevation_deg": "--elevation-deg",
    "station.elevation_mask_deg": "--elevation-mask-deg",
}


def load_link(path: str | Path, overrides: dict[str, float | None] | None = None) -> LinkScenario:
    """Reads and validates a link file; ``overrides`` ({dotted field: value}, None = keep) are checked
    like the file (the message names the command-line flag). Problems raise ScenarioError."""
    from deorbit.errors import ScenarioError
    from deorbit.scenario import flag_errors, format_errors, read_toml

    data = read_toml(path)
    try:
        scn = LinkScenario.model_validate(data)
    except ValidationError as exc:
        text = format_errors(exc, str(path))
        lines = text.splitlines()
        if len(lines) == 2:  # one problem: one line
            text = f"{path}: {lines[1].strip()}"
        raise ScenarioError(text) from None
    given = {k: v for k, v in (overrides or {}).items() if v is not None}
    if not given:
        return scn
    dumped = scn.model_dump(mode="python")
    for key, value in given.items():
        section, field = key.split(".")
        dumped[section][field] = value
    try:
        return LinkScenario.model_validate(dumped)
    except ValidationError as exc:
        lines = flag_errors(exc, _FLAGS) or format_errors(exc, str(path)).splitlines()[1:]
        raise ScenarioError("; ".join(line.strip() for line in lines)) from None


def run_link(scn: LinkScenario) -> dict[str, Any]:
    """The budget at the geometry point and, unless disabled, the day's contact windows."""
    out = {"name": scn.name, **budget(scn)}
    if scn.passes.enabled:
        out.update(contact_windows(scn))
    return out
