"""Boom equilibrium temperatures: the plate-to-sphere view factor, the balance's scaling laws, the cases."""

from __future__ import annotations

import math

import numpy as np
import pytest
from deorbit.analysis import thermal as th

SIGMA = th.STEFAN_BOLTZMANN_W_M2_K4


def _view_factor_by_quadrature(altitude_km: float, beta_deg: float, n: int = 400) -> float:
    """(1/pi) * integral of cos(angle to the plate normal) over the directions that meet the Earth."""
    h = (th.R_EARTH_KM + altitude_km) / th.R_EARTH_KM
    half = math.asin(1.0 / h)
    # directions about the nadir: polar angle t in [0, half], azimuth p; midpoint rule
    t = (np.arange(n) + 0.5) * half / n
    p = (np.arange(2 * n) + 0.5) * math.pi / n
    tt, pp = np.meshgrid(t, p, indexing="ij")
    b = math.radians(beta_deg)
    # the plate normal in the nadir frame: tilted by beta in the x-z plane
    cos_to_normal = np.cos(tt) * math.cos(b) + np.sin(tt) * np.cos(pp) * math.sin(b)
    integrand = np.clip(cos_to_normal, 0.0, None) * np.sin(tt)
    return float(integrand.sum() * (half / n) * (math.pi / n) / math.pi)


@pytest.mark.parametrize("altitude_km", [400.0, 600.0])
@pytest.mark.parametrize("beta_deg", [0.0, 30.0, 60.0, 75.0, 90.0, 105.0, 120.0])
def test_view_factor_matches_quadrature(altitude_km, beta_deg):
    exact = th.earth_view_factor(altitude_km, beta_deg)
    assert exact == pytest.approx(_view_factor_by_quadrature(altitude_km, beta_deg), abs=2e-4)


def test_view_factor_closed_forms_and_limits():
    h = (th.R_EARTH_KM + 400.0) / th.R_EARTH_KM
    assert th.earth_view_factor(400.0, 0.0) == pytest.approx(1.0 / h**2)
    root = math.sqrt(h * h - 1.0)
    edge = (math.atan(1.0 / root) - root / h**2) / math.pi
    assert th.earth_view_factor(400.0, 90.0) == pytest.approx(edge, rel=1e-12)
    half = math.degrees(math.asin(1.0 / h))
    for b in (90.0 - half, 90.0 + half):  # continuous where the Earth's limb crosses the plate's plane
        assert th.earth_view_factor(400.0, b - 1e-7) == pytest.approx(
            th.earth_view_factor(400.0, b + 1e-7), abs=1e-6
        )
    assert th.earth_view_factor(400.0, 90.0 + half + 0.1) == 0.0
    assert th.earth_view_factor(400.0, 180.0) == 0.0
    with pytest.raises(ValueError):
        th.earth_view_factor(0.0, 0.0)


def test_sun_only_temperature_scales_as_alpha_over_eps_to_the_quarter():
    kw = {"albedo": 0.0, "earth_ir_W_m2": 0.0}
    t1 = th.equilibrium_temperature_K(0.4, 0.4, **kw)
    t2 = th.equilibrium_temperature_K(0.8, 0.4, **kw)
    assert t2 / t1 == pytest.approx(2.0**0.25, rel=1e-12)
    assert t1 == pytest.approx((th.SOLAR_FLUX_W_M2 / (2.0 * SIGMA)) ** 0.25, rel=1e-12)


def test_only_the_ratio_matters_and_eclipse_ignores_the_coating():
    hot = [th.equilibrium_temperature_K(a, a / 1.3) for a in (0.13, 0.39, 0.9)]
    assert max(hot) - min(hot) < 1e-9
    cold = {th.equilibrium_temperature_K(c.alpha, c.epsilon, sunlit=False) for c in th.COATINGS}
    assert max(cold) - min(cold) < 1e-9
    f = th.earth_view_factor(400.0, 0.0)
    assert min(cold) == pytest.approx((th.EARTH_IR_W_M2 * f / (2.0 * SIGMA)) ** 0.25, rel=1e-12)


def test_cases_order_and_the_paper_statement():
    untreated = th.COATINGS[0]
    assert (untreated.alpha, untreated.epsilon) == (0.39, 0.11)
    for c in th.COATINGS:
        hot = th.equilibrium_temperature_K(c.alpha, c.epsilon)
        cold = th.equilibrium_temperature_K(c.alpha, c.epsilon, sunlit=False)
        edge = th.equilibrium_temperature_K(c.alpha, c.epsilon, sunlit=False, nadir_angle_deg=90.0)
        one_face = th.equilibrium_temperature_K(c.alpha, c.epsilon, faces=1)
        assert one_face > hot > cold > edge
    # untreated booms exceed 180 C in the sun (D3 paper §6.3), treated ones stay below 100 C
    table = th.thermal_table()
    hot_c = {r["coating"]: r["hot_C"] for r in table["rows"]}
    assert hot_c[untreated.name] > 180.0
    assert all(v < 100.0 for k, v in hot_c.items() if k != untreated.name)
    # a sun at 60 deg incidence halves the direct term: cooler
    assert th.equilibrium_temperature_K(0.9, 0.9, sun_incidence_deg=60.0) < th.equilibrium_temperature_K(
        0.9, 0.9
    )


def test_table_text_and_bad_arguments():
    text = th.format_table(th.thermal_table(600.0))
    assert "600 km" in text and len(text.splitlines()) == 2 + len(th.COATINGS)
    with pytest.raises(ValueError):
        th.equilibrium_temperature_K(0.0, 0.5)
    with pytest.raises(ValueError):
        th.equilibrium_temperature_K(0.5, 0.5, faces=3)
