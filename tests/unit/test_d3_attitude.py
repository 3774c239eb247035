"""The D3 dart attitude kind: the dart's mass properties and aerodynamic torque through the binding, the
detumble and passive scenarios (shortened), bad input refused by name, and the aerodynamic stability altitude."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, run_cli
from deorbit import _native
from deorbit.analysis.d3_stability import PAPER_STABILITY_ALTITUDE_KM, stability_altitude, stability_table
from deorbit.errors import InputError
from deorbit.scenario import load_scenario, read_toml, scenario_from_dict
from deorbit.sims.d3_attitude.job import RAD_S_PER_RPM, simulate, summary_dict

DETUMBLE = ROOT / "scenarios" / "d3" / "detumble.toml"
PASSIVE = ROOT / "scenarios" / "d3" / "passive.toml"
FULL = [3.7, 3.7, 3.7, 3.7]


def test_inertia_follows_the_boom_lengths():
    stowed = _native.d3_dart_properties([0.0] * 4)
    full = _native.d3_dart_properties(FULL)
    assert stowed["mass_kg"] == pytest.approx(full["mass_kg"]) == pytest.approx(2.612)
    j = np.array(full["inertia_kg_m2"])
    assert j[0, 0] == pytest.approx(j[1, 1], rel=1e-12) and abs(j[0, 1]) < 1e-12
    assert j[2, 2] > j[0, 0] > 20 * np.array(stowed["inertia_kg_m2"])[0, 0]
    pair = _native.d3_dart_properties([1.0, 3.7, 1.0, 3.7])
    p = pair["principal_moments_kg_m2"]
    assert p[1] > 4 * p[0]
    assert abs(pair["min_inertia_axis"][1]) > 0.999  # along the deployed +y/-y pair


def test_weathervane_torque_sign_through_the_binding():
    for deg in (5.0, 30.0, 80.0):
        a = math.radians(deg)
        v = [7600.0 * math.sin(a), 0.0, 7600.0 * math.cos(a)]
        force, torque = _native.d3_aero_force_torque(FULL, v, 1e-12)
        assert torque[1] > 0.0  # turns +z toward the velocity
        assert force[2] < 0.0
    _, torque = _native.d3_aero_force_torque(FULL, [0.0, 0.0, 7600.0], 1e-12)
    assert np.linalg.norm(torque) < 1e-15
    with pytest.raises(InputError, match=r"dart.boom_lengths_m\[2\]"):
        _native.d3_dart_properties([3.7, 3.7, 3.8, 3.7])


def _short(path: Path, **tables) -> dict:
    data = read_toml(path)
    for name, values in tables.items():
        data.setdefault(name, {}).update(values)
    return data


def test_detumble_reaches_one_rpm_and_deploys():
    scn = scenario_from_dict(_short(DETUMBLE, simulation={"duration_s": 4000.0}, output={"sample_interval_s": 20.0}))
    res = simulate(scn)
    s = summary_dict(scn, res)
    assert s["initial_rate_rpm"] == pytest.approx(math.sqrt(3) * 10.0 / 6.0, rel=1e-9)
    assert s["detumbled"] and s["final_rate_rpm"] < 1.0
    assert 0.0 < s["detumble_time_s"] < 4000.0
    assert s["torquer_energy_J"] > 0.0
    # the torquers never draw more than their three full-dipole powers
    assert s["torquer_energy_J"] <= s["torquer_on_time_s"] * 3 * scn.control.full_dipole_power_W + 1e-9
    assert s["deploy_command_s"] == s["detumble_time_s"]
    lengths = np.asarray(res["series"]["boom_lengths_m"])
    assert lengths[0].max() == 0.0 and lengths[-1].min() > 0.0
    rate = np.linalg.norm(np.asarray(res["series"]["omega_body_rad_s"]), axis=1) / RAD_S_PER_RPM
    t = np.asarray(res["series"]["t_s"])
    assert rate[t >= s["detumble_time_s"]].max() < 1.0


def test_passive_scenario_aligns_with_the_velocity_then_the_vertical():
    scn = load_scenario(PASSIVE)
    s = summary_dict(scn, simulate(scn))
    assert s["velocity_error_deg_max"] < 15.0, s
    assert s["nadir_error_deg_max"] < 15.0, s
    assert s["velocity_aligned_within_criterion"] and s["nadir_aligned_within_criterion"]
    assert s["final_boom_lengths_m"] == [1.0, 3.7, 1.0, 3.7]
    # the mission score's keys
    assert s["velocity_alignment_error_deg"] == s["velocity_error_deg_max"]
    assert s["nadir_error_deg"] == s["nadir_error_deg_max"]


def test_without_the_booms_there_is_no_velocity_alignment():
    data = _short(
        PASSIVE,
        booms={"initial_lengths_m": [0.0] * 4, "schedule": []},
        simulation={"duration_s": 7200.0},
        metrics={"nadir_window_s": None},
    )
    s = summary_dict(scn := scenario_from_dict(data), simulate(scn))
    assert s["velocity_error_deg_max"] > 30.0, s


@pytest.mark.parametrize(
    ("table", "values", "field"),
    [
        ("booms", {"initial_lengths_m": [0.0, 3.8, 0.0, 0.0]}, "initial_lengths_m"),
        ("booms", {"deploy_lengths_m": [3.7, 3.7, 3.7, -0.1]}, "deploy_lengths_m"),
        ("control", {"max_dipole_A_m2": -0.2}, "max_dipole_A_m2"),
        ("dart", {"boom_length_max_m": 4.0}, "boom_length_max_m"),
        ("attitude", {"rate_deg_s": [10.0, 10.0]}, "rate_deg_s"),
        ("simulation", {"substeps": 0}, "substeps"),
        ("metrics", {"velocity_window_s": [100.0, 50.0]}, "velocity_window_s"),
    ],
)
def test_bad_input_is_refused_naming_the_field(table: str, values: dict, field: str, tmp_path: Path):
    data = _short(DETUMBLE, **{table: values})
    with pytest.raises(Exception, match=field):
        scenario_from_dict(data)


def test_cli_run_writes_summary_and_plots(tmp_path: Path):
    out = tmp_path / "out"
    p = run_cli("run", str(DETUMBLE), "-o", str(out), "--duration-days", "0.01", "--quiet")
    assert p.returncode == 0, p.stderr
    summary = json.loads((out / "summary.json").read_text())
    for key in ("detumbled", "detumble_time_s", "final_rate_rpm", "torquer_energy_J"):
        assert key in summary
    names = {f.name for f in out.iterdir()}
    assert {"rates.png", "pointing_errors.png", "boom_lengths.png", "summary.json"} <= names


def test_aerodynamic_stability_altitude_is_near_the_papers_700_km():
    us76 = stability_altitude("us76")
    h = us76["crossover_altitude_km"]
    assert 600.0 < h < 700.0, h
    # below the crossover the aerodynamic torque dominates, above it gravity gradient
    alt = np.asarray(us76["altitudes_km"])
    aero = np.asarray(us76["aero_peak_N_m"])
    gg = np.asarray(us76["gravity_gradient_peak_N_m"])
    assert np.all((aero > gg)[alt < h - 10]) and np.all((aero < gg)[alt > h + 10])
    rows = stability_table()
    msis = [r["crossover_altitude_km"] for r in rows if r["atmosphere"] == "nrlmsise00"]
    assert msis == sorted(msis)  # higher solar activity, denser air, stable higher up
    assert abs(rows[0]["difference_from_paper_km"]) < 100.0
    assert PAPER_STABILITY_ALTITUDE_KM == 700.0


def test_the_stability_sweep_takes_its_defaults_and_ranges_from_the_core():
    import inspect

    from deorbit.analysis import d3_stability
    from deorbit.schema import limits

    core = _native.d3_stability_defaults()
    # the binding has no default of its own: an empty sweep is the core's defaults
    empty = _native.d3_stability({})
    full = _native.d3_stability(core)
    assert empty["crossover_altitude_m"] == full["crossover_altitude_m"]
    assert np.array_equal(empty["altitudes_m"], np.asarray(core["altitudes_m"]))
    # nor has the Python wrapper: its signature's defaults are the core's
    sig = inspect.signature(stability_altitude).parameters
    for name in ("atmosphere", "epoch", "f107", "f107a", "ap"):
        assert sig[name].default == core[name], name
    assert [h * 1000.0 for h in d3_stability.DEFAULT_ALTITUDES_KM] == core["altitudes_m"]
    # an altitude out of the core's range is refused naming the argument, its index and the bound in km
    _lo, hi, _lo_open, _hi_open, unit = limits()["d3.stability.altitude_m"]
    assert unit == "m"
    with pytest.raises(InputError) as info:
        stability_altitude(altitudes_km=[400.0, hi / 1000.0 + 1.0])
    assert "altitudes_km[1]" in str(info.value) and f"<= {hi / 1000.0:g} km" in str(info.value), info.value
    assert info.value.limit == "d3.stability.altitude_m"
    # in a later chunk, at its index in the whole list
    many = [400.0] * (d3_stability.CHUNK_ALTITUDES + 5)
    many[-2] = -1.0
    with pytest.raises(InputError) as info:
        stability_altitude(altitudes_km=many)
    assert info.value.field == f"altitudes_km[{len(many) - 2}]", info.value
    with pytest.raises(InputError, match="lengths_m\\[2\\]"):
        stability_altitude(lengths_m=[3.7, 3.7, 9.0, 3.7])


D3_RANGES = [  # (scenario table, scenario field, core path, limit key, SI per scenario unit)
    ("control", "period_s", "control.period_s", "d3.control.period_s", 1.0),
    ("control", "max_dipole_A_m2", "control.max_dipole_A_m2", "d3.control.max_dipole_A_m2", 1.0),
    ("control", "detumble_rate_rpm", "control.detumble_rate_rad_s", "d3.control.detumble_rate_rad_s", RAD_S_PER_RPM),
    ("control", "full_dipole_power_W", "control.full_dipole_power_W", "d3.control.full_dipole_power_W", 1.0),
    ("simulation", "duration_s", "simulation.duration_s", "d3.simulation.duration_s", 1.0),
    ("booms", "speed_cm_s", "booms.speed_m_s", "d3.booms.speed_m_s", 0.01),
    ("dart", "boom_width_m", "dart.boom_width_m", "dart.boom_width_m", 1.0),
    ("dart", "boom_angle_deg", "dart.boom_angle_rad", "dart.boom_angle_rad", math.pi / 180.0),
    ("dart", "bus_mass_kg", "dart.bus_mass_kg", "dart.bus_mass_kg", 1.0),
    ("dart", "cd", "dart.cd", "dart.cd", 1.0),
]


@pytest.mark.parametrize(("table", "field", "core_path", "key", "to_si"), D3_RANGES)
def test_a_d3_range_is_the_core_s_and_refused_naming_the_field_and_its_bound(table, field, core_path, key, to_si):
    """One range (limits.rs): just above its top the scenario refuses the field, and the core refuses the
    same value in SI naming its own field with the limit as data."""
    from deorbit.errors import LimitError
    from deorbit.schema import limits
    from deorbit.sims.d3_attitude.job import core_config

    _lo, hi, _lo_open, _hi_open, _unit = limits()[key]
    over = hi * 1.01 / to_si
    with pytest.raises(Exception, match=rf"{table}\.{field}: must be <= {hi / to_si:.6g}\b"):
        scenario_from_dict(_short(DETUMBLE, **{table: {field: over}}))
    cfg = core_config(scenario_from_dict(_short(DETUMBLE, simulation={"duration_s": 10.0})))
    section, name = core_path.split(".")
    cfg[section][name] = hi * 1.01
    with pytest.raises(LimitError) as info:
        _native.d3_attitude_simulate(cfg)
    e = info.value
    assert (e.field, e.limit, e.hi) == (core_path, key, hi), vars(e)
