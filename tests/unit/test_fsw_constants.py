"""The constants the flight software keeps for itself (it imports nothing of the simulator or the core, like
software on the spacecraft's computer) are checked equal to, or inside, the core's and the mission model's."""

from __future__ import annotations

import pytest
from deorbit import _native
from deorbit.fsw import commands, conops_tables, geodesy, hardware
from deorbit.fsw.conops_tables import Phase
from deorbit.sims.mission import scenario as mission_scenario
from deorbit.sims.mission import sim as mission_sim


def test_boom_constants_are_the_cores():
    defaults = _native.deployer_defaults()
    _, hi, _, _, unit = _native.limits()["drag_device.boom_length_max_m"]
    assert commands.BOOM_LENGTH_MAX_M == defaults["boom_length_max_m"] == hi and unit == "m"
    assert hardware.BOOM_COUNT == mission_scenario.BOOM_COUNT == mission_sim.BOOM_COUNT
    assert commands.ALL_BOOMS_MASK == 2**hardware.BOOM_COUNT - 1


def test_the_links_ranges_hold_what_the_core_accepts():
    """A sanity bound of the link must not refuse what the device can do, nor pass what the core refuses."""
    limits = _native.limits()
    reach = (_native.cb_from_boom_lengths_m2_kg([0.0] * hardware.BOOM_COUNT),
             _native.cb_from_boom_lengths_m2_kg([commands.BOOM_LENGTH_MAX_M] * hardware.BOOM_COUNT))
    assert commands.CB_MIN_M2_KG < reach[0] < reach[1] < commands.CB_MAX_M2_KG
    f107_lo, f107_hi, _, _, _ = limits["environment.f107"]
    assert f107_lo <= commands.F107_MIN_SFU < commands.F107_MAX_SFU <= f107_hi
    ap_lo, ap_hi, _, _, _ = limits["environment.ap"]
    assert ap_lo <= commands.AP_MIN < commands.AP_MAX <= ap_hi
    assert commands.BDOT_GAIN_MAX <= limits["control.bdot_gain"][1]


def test_the_earth_of_the_flight_software_is_the_wgs84_of_the_core():
    """The flight software's WGS-84 (geodetic altitude of a GPS fix) against the core's truth altitude of the
    same position (the core rotates to the Earth-fixed frame; the flight software neglects the pole's
    precession since J2000: a few tens of metres at most, see deorbit.fsw.geodesy)."""
    assert conops_tables.EARTH_EQUATORIAL_RADIUS_M == geodesy.WGS84_A_M == mission_sim.R_EQ_M
    from deorbit.sims.mission.scenario import MissionScenario
    from deorbit.sims.p2.config import core_config

    cfg = core_config(MissionScenario(orbit={"lifetime_days": 2.0, "inclination_deg": 97.0}).p2())
    orbit = _native.MissionOrbit(cfg, 400e3, 2 * 86_400.0)
    worst = 0.0
    for _ in range(12):  # half an orbit, pole to pole
        sample = orbit.advance(480.0, 0.01)
        _, altitude_m = geodesy.geodetic_latitude_altitude(sample["r_gcrf_m"])
        worst = max(worst, abs(altitude_m - sample["altitude_m"]))
    assert worst < 100.0, f"{worst:.1f} m"


def test_the_phases_of_the_scenario_are_the_flight_softwares():
    assert mission_scenario.PHASES == tuple(p.name for p in Phase)
    assert set(mission_sim.PHASE_CODES) == set(mission_scenario.PHASES)


def _bounds(model, field: str) -> tuple[float, float]:
    meta = model.model_fields[field].metadata
    lo = next(getattr(m, "ge", None) for m in meta if getattr(m, "ge", None) is not None)
    hi = next(getattr(m, "le", None) for m in meta if getattr(m, "le", None) is not None)
    return lo, hi


@pytest.mark.parametrize(("field", "link"), [
    ("latitude_deg", (-commands.LATITUDE_MAX_DEG, commands.LATITUDE_MAX_DEG)),
    ("longitude_deg", (-commands.LONGITUDE_MAX_DEG, commands.LONGITUDE_MAX_DEG)),
    ("f107_sfu", (commands.F107_MIN_SFU, commands.F107_MAX_SFU)),
    ("ap", (commands.AP_MIN, commands.AP_MAX)),
])
def test_a_scenario_command_is_inside_the_links_range(field, link):
    """A scenario's command is checked by the scenario model with the link's own ranges (never one the link
    would refuse on the ground)."""
    lo, hi = _bounds(mission_scenario.CommandSpec, field)
    assert link[0] <= lo <= hi <= link[1]
