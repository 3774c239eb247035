"""Physical checks: non-physical mass or inertia ranges and draws are refused before any run."""

from __future__ import annotations

import warnings

import pytest
from deorbit.campaign import (
    CampaignError,
    CampaignWarning,
    check_campaign,
    check_physical,
    load_campaign,
    register_validator,
    run_campaign,
)
from deorbit.campaign.runners import clear_validators
from test_campaign_support import write_campaign

pytestmark = pytest.mark.usefixtures("dummy_kind")  # campaigns of kind "test_dummy"

GOOD = {"spacecraft": {"mass_kg": 3.5, "inertia_kg_m2": {"xx": 0.01, "yy": 0.0506, "zz": 0.0506}}}


def _scenario(mass=3.5, **inertia):
    j = {"xx": 0.01, "yy": 0.0506, "zz": 0.0506, "xy": 0.0, "xz": 0.0, "yz": 0.0}
    j.update(inertia)
    return {"spacecraft": {"mass_kg": mass, "inertia_kg_m2": j}}


def test_check_physical_cases():
    assert check_physical("p1", GOOD) == []
    assert check_physical("p1", {}) == []  # unknown kinds of scenario without these fields
    assert "mass must be a finite number > 0" in check_physical("p1", _scenario(mass=0.0))[0]
    assert "mass must be" in check_physical("p1", _scenario(mass=float("nan")))[0]
    assert "not positive definite" in check_physical("p1", _scenario(xx=-0.01))[0]
    assert "not positive definite" in check_physical("p1", _scenario(xy=0.03))[0]
    assert "triangle inequality" in check_physical("p1", _scenario(xx=0.01, yy=0.01, zz=0.05))[0]
    assert (
        "missing field(s) zz"
        in check_physical("p1", {"spacecraft": {"inertia_kg_m2": {"xx": 1, "yy": 1}}})[0]
    )
    # a thin rod is the limit: λ3 = λ1 + λ2 is allowed
    assert check_physical("p1", _scenario(xx=0.02, yy=0.03, zz=0.05)) == []


def _mass(low, high, apply="multiplicative", distribution="uniform"):
    return (
        f'[[dispersion]]\npath = "spacecraft.mass_kg"\ndistribution = "{distribution}"\n'
        f'low = {low}\nhigh = {high}\napply = "{apply}"\n'
    )


def test_mass_range_reaching_zero_is_refused_before_any_run(tmp_path):
    # the nominal mass is fine and most draws are too, but -100 % reaches zero mass at the range end
    campaign = write_campaign(tmp_path, _mass(-1.0, 0.1), runs=3)
    with pytest.raises(CampaignError) as info:
        run_campaign(campaign, tmp_path / "out", backend="serial", progress=False)
    message = str(info.value)
    assert "dispersion[0] 'spacecraft.mass_kg'" in message and "mass must be a finite number > 0" in message
    assert "low = -1" in message  # the field that sets the offending end
    assert not (tmp_path / "out").exists()


def test_range_end_that_overflows_names_its_field(tmp_path):
    # a multiplicative end of +1e308 overflows the nominal mass to inf: the message names that end
    campaign = write_campaign(tmp_path, _mass(0.0, 1e308), runs=3)
    with pytest.raises(CampaignError) as info:
        check_campaign(load_campaign(campaign))
    message = str(info.value)
    assert "high = 1e+308" in message and "inf" in message, message


def test_scaled_range_names_its_scale(tmp_path):
    # ±10 % scaled by 10 reaches −100 %: zero mass; the scale is what moved the end there
    campaign = write_campaign(tmp_path, _mass(-0.1, 0.1) + "scale = 10\n", runs=3)
    with pytest.raises(CampaignError) as info:
        check_campaign(load_campaign(campaign))
    message = str(info.value)
    assert "scale = 10" in message and "apply = multiplicative" in message, message


def test_normal_mass_checked_at_five_sigma(tmp_path):
    text = '[[dispersion]]\npath = "spacecraft.mass_kg"\ndistribution = "normal"\nmean = 0\nstd = 0.3\napply = "multiplicative"\n'
    with pytest.raises(CampaignError, match="corner of their ranges"):
        check_campaign(load_campaign(write_campaign(tmp_path, text)))
    text = text.replace("std = 0.3", "std = 0.1")
    assert check_campaign(load_campaign(write_campaign(tmp_path, text))) == []


def _inertia(field, low, high, apply="replace"):
    return (
        f'[[dispersion]]\npath = "spacecraft.inertia_kg_m2.{field}"\ndistribution = "uniform"\n'
        f'low = {low}\nhigh = {high}\napply = "{apply}"\n'
    )


def test_inertia_not_positive_definite_at_a_corner(tmp_path):
    text = _inertia("xy", -0.03, 0.0) + _inertia("xz", -0.001, 0.0)
    with pytest.raises(CampaignError) as info:
        run_campaign(
            write_campaign(tmp_path, text, runs=2), tmp_path / "out", backend="serial", progress=False
        )
    message = str(info.value)
    assert "not positive definite" in message
    assert "dispersion[0] 'spacecraft.inertia_kg_m2.xy'" in message
    assert "dispersion[1] 'spacecraft.inertia_kg_m2.xz'" in message
    assert not (tmp_path / "out").exists()


def test_triangle_inequality_corner_error_or_warning(tmp_path):
    text = _inertia("yy", -0.5, 0.0, "multiplicative") + _inertia("zz", 0.0, 0.5, "multiplicative")
    with pytest.raises(CampaignError, match="triangle inequality"):
        check_campaign(load_campaign(write_campaign(tmp_path, text, runs=2)))
    # with extremes = "warn" the corner is accepted, but actual draws are still checked: some of 200 draws
    # land in the non-physical region, so the campaign is still refused, naming the runs
    campaign = write_campaign(tmp_path, text, runs=200, extra='[checks]\nextremes = "warn"\n')
    with pytest.raises(CampaignError) as info:
        check_campaign(load_campaign(campaign))
    assert "runs draw non-physical inputs" in str(info.value) and "run " in str(info.value)
    assert "dispersion[0] 'spacecraft.inertia_kg_m2.yy'" in str(info.value)
    # a range whose corner is only just non-physical and whose draws are all fine: a warning
    text = _inertia("xx", 0.0, 0.5, "multiplicative") + _inertia("zz", -0.1, 0.2, "multiplicative")
    campaign = write_campaign(tmp_path, text, runs=20, extra='[checks]\nextremes = "warn"\n')
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        report = run_campaign(campaign, tmp_path / "out", backend="serial", progress=False)
    assert report.warnings and "triangle inequality" in report.warnings[0]
    assert any(issubclass(w.category, CampaignWarning) for w in caught)


def test_registered_validator_rejects_before_any_run(tmp_path):
    def no_high_orbits(scenario):
        if scenario["orbit"]["altitude_km"] > 905:
            return [f"orbit.altitude_km = {scenario['orbit']['altitude_km']:.1f} is above 905 km"]
        return None

    text = (
        '[[dispersion]]\npath = "orbit.altitude_km"\ndistribution = "uniform"\nlow = -10\nhigh = 10\n'
        'apply = "additive"\n'
    )
    register_validator("test_dummy", no_high_orbits)
    try:
        with pytest.raises(CampaignError) as info:
            run_campaign(
                write_campaign(tmp_path, text, runs=40), tmp_path / "out", backend="serial", progress=False
            )
    finally:
        clear_validators("test_dummy")
    assert "dispersion[0] 'orbit.altitude_km'" in str(info.value) and "above 905 km" in str(info.value)
    assert not (tmp_path / "out").exists()
