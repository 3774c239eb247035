"""Property-based, table-driven: the public functions of the Python API refuse a non-finite or
out-of-range number with a DeorbitError naming the argument, and otherwise return finite numbers.

The functions are enumerated from their modules (API_MODULES: every public function defined there) and
from the native module's stubs (``_native.pyi``), so a new function is covered as soon as it is added: it
must get a valid call in CALLS (its numeric arguments are then fuzzed one at a time) or a line in
NO_NUMBERS saying why it has none."""

from __future__ import annotations

import importlib
import inspect
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from deorbit.errors import DeorbitError
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

FEW = settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
API_MODULES = (
    "deorbit.orbit",
    "deorbit.analysis.link",
    "deorbit.analysis.thermal",
    "deorbit.analysis.floquet",
    "deorbit.analysis.d3_stability",
    "deorbit.timeutil",
    "deorbit.lifetime.propagators",
    "deorbit.lifetime.space_weather",
    "deorbit.lifetime.fit",
    "deorbit.lifetime.hindcast",
    "deorbit.lifetime.tle",
    "deorbit.lifetime.job",
    "deorbit.compliance.rules",
    "deorbit.compliance.disposal",
    "deorbit.compliance.job",
    "deorbit.report.html",
)
R0 = [6_778_137.0, 0.0, 0.0]
V0 = [0.0, 7_668.0, 0.0]
BOOMS = [3.7, 3.7, 3.7, 3.7]

CALLS: dict[str, dict[str, Any]] = {  # "module:function" -> a valid call (keyword arguments)
    "deorbit.orbit:propagate": {"epoch": "2018-01-01T00:00:00Z", "r_gcrf_m": R0, "v_gcrf_m_s": V0,
                                "duration_s": 600.0, "output_step_s": 60.0},
    "deorbit.analysis.link:slant_range_km": {"altitude_km": 600.0, "elevation_deg": 5.0},
    "deorbit.analysis.link:free_space_path_loss_dB": {"range_km": 2000.0, "frequency_MHz": 435.0},
    "deorbit.analysis.link:to_dB": {"ratio": 2.0},
    "deorbit.analysis.link:system_noise_temperature_K": {"antenna_temperature_K": 165.0, "noise_figure_dB": 2.0},
    "deorbit.analysis.link:bit_error_rate": {"eb_n0_dB": 8.0, "gmsk_alpha": 0.68},
    "deorbit.analysis.link:required_eb_n0_dB": {"ber": 1e-5, "gmsk_alpha": 0.68},
    "deorbit.analysis.link:q_function": {"x": 1.0},
    "deorbit.analysis.link:station_itrf_m": {"lat_deg": 29.6, "lon_deg": -82.3, "altitude_m": 30.0},
    "deorbit.analysis.thermal:earth_view_factor": {"altitude_km": 400.0, "nadir_angle_deg": 30.0},
    "deorbit.analysis.thermal:equilibrium_temperature_K": {"alpha": 0.39, "epsilon": 0.11, "altitude_km": 400.0,
                                                           "sun_incidence_deg": 0.0, "nadir_angle_deg": 0.0,
                                                           "albedo": 0.3, "earth_ir_W_m2": 237.0,
                                                           "solar_flux_W_m2": 1361.0},
    "deorbit.analysis.thermal:thermal_table": {"altitude_km": 400.0, "albedo": 0.3, "earth_ir_W_m2": 237.0},
    "deorbit.analysis.floquet:wx_grid_deg_s": {"wx_min": -10.0, "wx_max": 10.0, "step": 1.0},
    "deorbit.analysis.d3_stability:stability_altitude": {"f107": 150.0, "f107a": 150.0, "ap": 4.0,
                                                         "lengths_m": BOOMS, "altitudes_km": [400.0, 700.0]},
    "_native:ground_distance_m": {"lat1_deg": 10.0, "lon1_deg": 20.0, "lat2_deg": -30.0, "lon2_deg": 100.0},
    "_native:cb_from_boom_lengths_m2_kg": {"lengths_m": [1.0, 2.0, 3.0, 3.7]},
    "_native:d3_aero_force_torque": {"lengths_m": BOOMS, "v_rel_body_m_s": [0.0, 0.0, 7600.0],
                                     "density_kg_m3": 1e-12},
    "_native:d3_dart_properties": {"lengths_m": [1.0, 2.0, 3.0, 3.7]},
    "_native:density_kg_m3": {"model": "nrlmsise00", "alt_km": 400.0, "lat_deg": 10.0, "lon_deg": 20.0,
                              "date": "2018-01-01T00:00:00Z", "f107": 150.0, "f107a": 150.0, "ap": 4.0},
    "_native:field_ned_nT": {"model": "igrf14", "date": "2018-01-01", "lat_deg": 10.0, "lon_deg": 20.0,
                             "alt_km": 400.0},
    "_native:elements_to_state": {"a_m": 6_778_137.0, "e": 0.001, "i_rad": 0.9, "raan_rad": 0.1,
                                  "argp_rad": 0.2, "ta_rad": 0.3},
    "_native:state_to_elements": {"r": R0, "v": V0},
    "_native:third_bodies_by_default": {"r_gcrf_m": R0, "v_gcrf_m_s": V0},
    "_native:true_from_mean_anomaly": {"e": 0.1, "m_rad": 1.0},
    "_native:d3_velocity_aligned_quaternion": {"r_gcrf_m": R0, "v_gcrf_m_s": V0, "offset_rad": 0.0},
    "deorbit.lifetime.propagators:predict_decay": {"epoch_utc": "2024-01-01T00:00:00Z", "r_gcrf_m": R0,
                                                  "v_gcrf_m_s": V0, "ballistic_coefficient_m2_kg": 0.02,
                                                  "density_scale": 1.0, "reentry_altitude_km": 120.0,
                                                  "max_years": 0.02},
    "deorbit.lifetime.space_weather:space_weather_source": {"mode": "constant", "at_utc": "2024-01-01T00:00:00Z",
                                                           "horizon_years": 0.1, "f107": 150.0, "f107a": 150.0,
                                                           "ap": 15.0},
    "deorbit.compliance.disposal:device_cb_m2_kg": {"fitted_cb": 0.02, "area_m2": 0.5, "mass_kg": 15.0, "cd": 2.2},
    "deorbit.compliance.disposal:lowered_sma_m": {"a0_m": 7.0e6, "deceleration_m_s2": 1e-6, "thrust_s": 86400.0},
    "deorbit.compliance.disposal:lowered_state": {"r_gcrf_m": R0, "v_gcrf_m_s": V0, "a_new_m": 6.7e6},
    "deorbit.compliance.disposal:p2_device_cb_m2_kg": {},
}
NO_NUMBERS = {  # "module:function" -> why its arguments are not fuzzed here
    "deorbit.orbit:state_columns": "arrays of a result (columns for files)",
    "deorbit.orbit:element_columns": "arrays of a result",
    "deorbit.orbit:trajectory_columns": "a result dict",
    "deorbit.analysis.link:budget": "a validated LinkScenario (tests/unit/test_props_scenarios.py)",
    "deorbit.analysis.link:earth_rotation_angle_rad": "arrays of dates",
    "deorbit.analysis.link:elevations_deg": "a scenario and result arrays",
    "deorbit.analysis.link:find_passes": "result arrays",
    "deorbit.analysis.link:contact_windows": "a validated LinkScenario",
    "deorbit.analysis.link:pass_series": "a validated LinkScenario",
    "deorbit.analysis.link:load_link": "a file (tests/unit/test_props_scenarios.py)",
    "deorbit.analysis.link:run_link": "a validated LinkScenario",
    "deorbit.analysis.thermal:format_table": "a table",
    "deorbit.analysis.floquet:closed_form_wx0": "the analysis's own intermediate values",
    "deorbit.analysis.floquet:orbit_plane": "a validated orbit",
    "deorbit.analysis.floquet:analyse": "a validated P1Scenario and a checked grid",
    "deorbit.analysis.floquet:run_floquet": "a validated P1Scenario and a checked grid",
    "deorbit.analysis.d3_stability:stability_table": "fixed solar activities",
    "deorbit.analysis.d3_stability:plot_stability": "a result",
    "deorbit.timeutil:parse_epoch": "text (tests/unit/test_scenario_epoch.py)",
    "deorbit.lifetime.space_weather:plot_space_weather": "a source and plot axes",
    "deorbit.lifetime.space_weather:shipped_table_text": "no argument",
    "deorbit.lifetime.fit:bstar_ballistic_coefficient": "an element set (its B* checked as it is read)",
    "deorbit.lifetime.fit:observed_mean_sma": "element sets",
    "deorbit.lifetime.fit:fit_ballistic_coefficient": "a tracking history (test_its_numbers_are_checked below)",
    "deorbit.lifetime.hindcast:hindcast": "a file and horizons (tests/unit/test_bad_input_lifetime.py)",
    "deorbit.lifetime.hindcast:hindcast_stats": "result rows",
    "deorbit.lifetime.hindcast:parse_horizons": "text (tests/unit/test_bad_input_lifetime.py)",
    "deorbit.lifetime.tle:element_set": "an sgp4 record", "deorbit.lifetime.tle:history_from_sets": "element sets",
    "deorbit.lifetime.tle:iso": "a datetime", "deorbit.lifetime.tle:jd_pair": "a datetime",
    "deorbit.lifetime.tle:parse_tle_text": "text (tests/unit/test_bad_input_lifetime.py)",
    "deorbit.lifetime.tle:read_text_bounded": "a file", "deorbit.lifetime.tle:read_tracking": "a file",
    "deorbit.lifetime.tle:tle_checksum": "a line of text", "deorbit.lifetime.tle:utc": "text or a datetime",
    "deorbit.lifetime.job:predict_lifetime": "a validated LifetimeScenario (tests/unit/test_props_scenarios.py)",
    "deorbit.lifetime.job:run": "a validated LifetimeScenario", "deorbit.lifetime.job:write_outputs": "a result",
    "deorbit.compliance.rules:evaluate": "days may be inf (not re-entered): test_its_numbers_are_checked below",
    "deorbit.compliance.rules:reentry_days": "result rows",
    "deorbit.compliance.disposal:measure_p1_deceleration": "its numbers make a P1 scenario, validated as one",
    "deorbit.compliance.job:assess": "a validated ComplianceScenario (tests/unit/test_props_scenarios.py)",
    "deorbit.compliance.job:run": "a validated ComplianceScenario",
    "deorbit.compliance.job:write_outputs": "a result", "deorbit.compliance.job:trajectory": "a result",
    "deorbit.compliance.job:exchange_outputs": "a result summary and assessment",
    "deorbit.compliance.job:lifetime_assessment": "a lifetime prediction (a result)",
    "deorbit.compliance.job:write_lifetime_exchange": "a lifetime prediction and its validated scenario",
    "deorbit.report.html:display_number": "shows any number, NaN included, as text",
    "deorbit.report.html:headline_rows": "a summary", "deorbit.report.html:build_report": "a directory",
    "deorbit.report.html:write_report": "a directory (tests/unit/test_bad_input_lifetime.py)",
}
NATIVE_FUZZED = {k.split(":")[1] for k in CALLS if k.startswith("_native:")}


def _public_functions() -> list[str]:
    out = []
    for name in API_MODULES:
        module = importlib.import_module(name)
        names = getattr(module, "__all__", None) or [n for n in vars(module) if not n.startswith("_")]
        for n in names:
            f = getattr(module, n, None)
            if inspect.isfunction(f) and f.__module__ == name:
                out.append(f"{name}:{n}")
    return out


def _native_functions() -> list[str]:
    """Functions of the native module's stubs that take a float argument."""
    import ast

    import deorbit

    tree = ast.parse((Path(deorbit.__file__).parent / "_native.pyi").read_text())
    out = []
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            args = [*node.args.args, *node.args.kwonlyargs]
            if any(a.annotation is not None and "float" in ast.unparse(a.annotation) for a in args):
                out.append(node.name)
    return out


def _resolve(key: str):
    module, name = key.split(":")
    if module == "_native":
        from deorbit import _native

        return getattr(_native, name)
    return getattr(importlib.import_module(module), name)


def _numeric_arguments() -> list[tuple[str, str, int | None]]:
    """(function, argument, item index or None) of every number (or list item) of every CALLS entry."""
    out = []
    for key, kwargs in CALLS.items():
        for arg, value in kwargs.items():
            if isinstance(value, float):
                out.append((key, arg, None))
            elif isinstance(value, list) and all(isinstance(v, float) for v in value):
                out += [(key, arg, i) for i in range(len(value))][:3]
    return out


ARGS = _numeric_arguments()


def test_every_public_function_is_called_or_explained():
    listed = set(CALLS) | set(NO_NUMBERS)
    missing = [k for k in _public_functions() if k not in listed]
    assert not missing, f"add a valid call to CALLS (or a reason to NO_NUMBERS) for {missing}"


NATIVE_ELSEWHERE = {  # native functions whose numbers come from a validated scenario or a result
    "propagate": "deorbit.orbit.propagate (fuzzed above)",
    "floquet_analysis": "deorbit.analysis.floquet (a validated scenario, a checked grid)",
    "d3_stability": "deorbit.analysis.d3_stability.stability_altitude",
    "mission_score": "deorbit.analysis.score.score (a MissionOutcome; tests/unit/test_score.py)",
    "illuminated_fraction": "arrays (the power analysis)",
    "sun_position_gcrf_m": "arrays",
    "elements_series": "arrays", "energy_sma_series": "arrays",
    "p1_simulate": "a validated P1 scenario's configuration",
    "p2_run": "a validated P2 scenario's configuration", "p2_guidance": "a validated P2 scenario's configuration",
    "predict_decay": "deorbit.lifetime.propagators.predict_decay (fuzzed above)",
    "teme_to_gcrf": "arrays of SGP4 states (deorbit.lifetime.teme)", "teme_to_itrf": "arrays of SGP4 states",
}


def test_every_native_function_with_a_number_is_called_or_explained():
    missing = [n for n in _native_functions() if n not in NATIVE_FUZZED and n not in NATIVE_ELSEWHERE]
    assert not missing, f"add a valid call for _native.{missing} to CALLS (or NATIVE_ELSEWHERE)"


def _with(key: str, arg: str, index: int | None, value: Any) -> dict[str, Any]:
    kwargs = {k: (list(v) if isinstance(v, list) else v) for k, v in CALLS[key].items()}
    if index is None:
        kwargs[arg] = value
    else:
        kwargs[arg][index] = value
    return kwargs


def _finite(x: Any) -> bool:
    if isinstance(x, dict):
        return all(_finite(v) for k, v in x.items() if k not in ("crossover_altitude_km",))
    if isinstance(x, (list, tuple)):
        return all(_finite(v) for v in x)
    if isinstance(x, np.ndarray):
        return x.dtype.kind not in "fc" or bool(np.all(np.isfinite(x)))
    if isinstance(x, float):
        return math.isfinite(x)
    return True


def test_the_valid_calls_are_valid():
    for key, kwargs in CALLS.items():
        assert _finite(_resolve(key)(**kwargs)), key


@pytest.mark.parametrize("key,arg,index", ARGS, ids=lambda x: str(x))
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_a_non_finite_argument_is_refused_naming_it(key, arg, index, value):
    if key == "deorbit.analysis.link:q_function":
        pytest.skip("q_function(inf) is 0 and q_function(-inf) is 1: the limits are its values")
    with pytest.raises(DeorbitError) as info:
        _resolve(key)(**_with(key, arg, index, value))
    assert _names(str(info.value), arg), (key, arg, str(info.value))


def _names(text: str, arg: str) -> bool:
    """The message names the argument (or, for the core's configurations, its field)."""
    words = {arg, arg.replace("_", "-"), "lengths_m", "boom_lengths_m"}
    return any(w and w in text for w in words) or ("epoch" in text and arg == "date")


@pytest.mark.parametrize("key,arg,index", ARGS, ids=lambda x: str(x))
@FEW
@given(value=st.one_of(st.floats(allow_nan=False, allow_infinity=False),
                       st.sampled_from([0.0, -0.0, 1e-300, -1e-300, 1e300, -1.0, 100.0, 5.0])))
def test_any_finite_argument_gives_a_finite_result_or_an_error_naming_it(key, arg, index, value):
    try:
        result = _resolve(key)(**_with(key, arg, index, value))
    except DeorbitError as exc:
        assert _names(str(exc), arg), (key, arg, value, str(exc))
        return
    assert _finite(result), (key, arg, value, result)


@pytest.mark.parametrize(
    "call,words",
    [
        (lambda n: n.ground_distance_m(math.nan, 0.0, 0.0, 0.0), "lat1_deg"),
        (lambda n: n.ground_distance_m(100.0, 0.0, 0.0, 0.0), "lat1_deg"),
        (lambda n: n.cb_from_boom_lengths_m2_kg([5.0] * 4), "lengths_m[0]"),
        (lambda n: n.cb_from_boom_lengths_m2_kg([1.0, 1.0]), "4 boom lengths"),
        (lambda n: n.d3_aero_force_torque(BOOMS, [0.0, 0.0, 7600.0], math.nan), "density_kg_m3"),
        (lambda n: n.check_epoch("2018-06-30T23:59:60.5Z"), "must be < 60"),
    ],
)
def test_the_examples_of_the_issue(call, words):
    from deorbit import _native

    with pytest.raises(DeorbitError, match=words.replace("[", r"\[").replace("]", r"\]")):
        call(_native)


def test_its_numbers_are_checked():
    """The lifetime fit and the rules' verdicts refuse non-finite numbers naming the argument (a rule's
    re-entry time may be inf: the run did not re-enter within the horizon)."""
    from datetime import UTC, datetime

    from deorbit.compliance.rules import evaluate
    from deorbit.lifetime.fit import fit_ballistic_coefficient
    from deorbit.lifetime.tle import read_tracking

    t = datetime(2024, 1, 1, tzinfo=UTC)
    assert [v["compliant"] for v in evaluate(t, t, [10.0, math.inf])] == [True, False, False]
    for days in ([math.nan], [-math.inf], [], "x"):
        with pytest.raises(DeorbitError, match="invalid days"):
            evaluate(t, t, days)
    pq = read_tracking(Path(__file__).resolve().parents[2] / "data/tle/delfi-pq_51074.tle")
    at = pq.latest().epoch_utc
    for kwargs, name in (({"prior_m2_kg": math.nan}, "prior_m2_kg"), ({"prior_m2_kg": 5.0}, "prior_m2_kg"),
                         ({"span_days": math.inf}, "span_days"), ({"reentry_altitude_km": -1.0}, "reentry_altitude_km")):
        with pytest.raises(DeorbitError, match=name):
            fit_ballistic_coefficient(pq, at, **kwargs)
