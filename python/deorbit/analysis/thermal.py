"""Radiative equilibrium temperature of a deployed D3 boom (D3 paper §6.3).

A boom is a thin flat strip (4 cm x 3.7 m, 0.08 mm of steel): no conduction to the bus, no heat capacity at
equilibrium, the same coating on both faces, and an infrared absorptivity equal to the emissivity. Per unit
area of one face the balance is

    n eps sigma T^4 = alpha S cos(i) [sunlit] + alpha S a F_E [sunlit] + eps q_IR F_E

where n is the number of faces that exchange heat (2 for a bare strip), S the solar flux, i the sun's
incidence on the sunlit face, a the Earth's albedo factor (reflected sunlight taken at the sub-solar point,
so the albedo uses the same view factor as the Earth's infrared), q_IR the Earth's infrared exitance and F_E
the sum of the Earth view factors of the exchanging faces. Since the infrared terms carry eps on both sides,
T depends on the coating only through alpha/eps; with the Earth terms off, T scales as (alpha/eps)^(1/4).

The view factor of a flat plate to a sphere (whose normal makes angle beta with the nadir, at H = r/R_E) is
cos(beta)/H^2 while the whole Earth is in front of the plate and the classical partial-visibility expression
otherwise (docs/VALIDATION.md, "D3 analyses").
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

from deorbit._input import check_number

STEFAN_BOLTZMANN_W_M2_K4 = 5.670374419e-8
SOLAR_FLUX_W_M2 = 1361.0
"""Total solar irradiance at 1 au."""
EARTH_ALBEDO = 0.30
"""Bond albedo, the usual orbit-average design value."""
EARTH_IR_W_M2 = 237.0
"""Earth's outgoing long-wave exitance, orbit-average design value (at the top of the atmosphere)."""
R_EARTH_KM = 6378.137
ZERO_C_K = 273.15
DEFAULT_ALTITUDE_KM = 400.0
"""The ISS-deployment orbit that the paper's power analysis also uses."""
MAX_ALTITUDE_KM = 40_000.0
MAX_EARTH_IR_W_M2 = 1000.0
MAX_SOLAR_FLUX_W_M2 = 1.0e5
MIN_EMISSIVITY = 0.01
"""Polished gold, among the lowest emissivities of a real surface, is 0.02."""


@dataclass(frozen=True)
class Coating:
    name: str
    alpha: float
    epsilon: float
    note: str


COATINGS = (
    Coating("untreated 316 steel", 0.39, 0.11, "the paper's values"),
    Coating("black oxide (Insta-Blak SS-370)", 0.90, 0.90, "alpha/eps = 1 as the paper; 0.9 assumed"),
    Coating("anodised aluminium", 0.68, 0.85, "alpha/eps = 0.8 as the paper; the values assumed"),
)


def earth_view_factor(
    altitude_km: float, nadir_angle_deg: float, earth_radius_km: float = R_EARTH_KM
) -> float:
    """View factor from one face of a flat plate at ``altitude_km`` to the Earth (a sphere), the face's
    normal ``nadir_angle_deg`` from the nadir."""
    check_number("altitude_km", altitude_km, 0.0, MAX_ALTITUDE_KM, lo_open=True, unit="km")
    check_number("nadir_angle_deg", nadir_angle_deg, -360.0, 360.0, unit="deg")
    check_number("earth_radius_km", earth_radius_km, 0.0, 1.0e6, lo_open=True, unit="km")
    h = (earth_radius_km + altitude_km) / earth_radius_km
    beta = math.radians(nadir_angle_deg)
    half_angle = math.asin(1.0 / h)  # of the Earth's disc seen from the plate
    if beta <= math.pi / 2.0 - half_angle:
        return max(0.0, math.cos(beta) / h**2)
    if beta >= math.pi / 2.0 + half_angle:
        return 0.0
    root = math.sqrt(h * h - 1.0)
    cos_b, sin_b = math.cos(beta), math.sin(beta)
    arc = math.acos(max(-1.0, min(1.0, -root * cos_b / sin_b)))
    tail = math.sqrt(max(0.0, 1.0 - h * h * cos_b * cos_b))
    value = (
        0.5
        - math.asin(min(1.0, root / (h * sin_b))) / math.pi
        + (cos_b * arc - root * tail) / (math.pi * h**2)
    )
    return max(0.0, value)


def equilibrium_temperature_K(
    alpha: float,
    epsilon: float,
    *,
    altitude_km: float = DEFAULT_ALTITUDE_KM,
    sunlit: bool = True,
    sun_incidence_deg: float = 0.0,
    nadir_angle_deg: float = 0.0,
    faces: int = 2,
    albedo: float = EARTH_ALBEDO,
    earth_ir_W_m2: float = EARTH_IR_W_M2,
    solar_flux_W_m2: float = SOLAR_FLUX_W_M2,
) -> float:
    """Equilibrium temperature of a flat strip. Its "lower" face's normal is ``nadir_angle_deg`` from the
    nadir, the "upper" face points the other way and takes the sun at ``sun_incidence_deg``. ``faces = 2``:
    both faces absorb and radiate; ``faces = 1``: only the upper face does (the other insulated)."""
    check_number("alpha", alpha, 0.0, 1.0, lo_open=True)
    check_number("epsilon", epsilon, MIN_EMISSIVITY, 1.0)
    check_number("sun_incidence_deg", sun_incidence_deg, -360.0, 360.0, unit="deg")
    _check_environment(albedo, earth_ir_W_m2, solar_flux_W_m2)
    if faces not in (1, 2):
        raise ValueError(f"faces must be 1 or 2, got {faces}")
    f_lower = earth_view_factor(altitude_km, nadir_angle_deg)
    f_upper = earth_view_factor(altitude_km, 180.0 - nadir_angle_deg)
    f_earth = f_upper + (f_lower if faces == 2 else 0.0)
    absorbed = epsilon * earth_ir_W_m2 * f_earth
    if sunlit:
        absorbed += (
            alpha * solar_flux_W_m2 * (max(0.0, math.cos(math.radians(sun_incidence_deg))) + albedo * f_earth)
        )
    return (absorbed / (faces * epsilon * STEFAN_BOLTZMANN_W_M2_K4)) ** 0.25


def _check_environment(albedo: float, earth_ir_W_m2: float, solar_flux_W_m2: float) -> None:
    check_number("albedo", albedo, 0.0, 1.0)
    check_number("earth_ir_W_m2", earth_ir_W_m2, 0.0, MAX_EARTH_IR_W_M2, unit="W/m^2")
    check_number("solar_flux_W_m2", solar_flux_W_m2, 0.0, MAX_SOLAR_FLUX_W_M2, unit="W/m^2")


CASES = {
    "hot": {"sunlit": True, "nadir_angle_deg": 0.0},
    "cold": {"sunlit": False, "nadir_angle_deg": 0.0},
    "cold_edge_on": {"sunlit": False, "nadir_angle_deg": 90.0},
}
"""hot: over the sub-solar point, the strip level (sun square on its upper face, the Earth under the lower);
cold: in eclipse, same attitude (Earth infrared only); cold_edge_on: in eclipse, the strip's plane holding the
nadir (both faces see the Earth obliquely)."""


@dataclass(frozen=True)
class ThermalRow:
    coating: str
    alpha: float
    epsilon: float
    hot_C: float
    cold_C: float
    cold_edge_on_C: float


def thermal_table(
    altitude_km: float = DEFAULT_ALTITUDE_KM,
    albedo: float = EARTH_ALBEDO,
    earth_ir_W_m2: float = EARTH_IR_W_M2,
    coatings: tuple[Coating, ...] = COATINGS,
) -> dict[str, Any]:
    """The hot and cold equilibrium temperatures (deg C) of each coating, with the inputs."""
    check_number("altitude_km", altitude_km, 0.0, MAX_ALTITUDE_KM, lo_open=True, unit="km")
    _check_environment(albedo, earth_ir_W_m2, SOLAR_FLUX_W_M2)
    rows = []
    for c in coatings:
        t = {
            name: equilibrium_temperature_K(
                c.alpha,
                c.epsilon,
                altitude_km=altitude_km,
                albedo=albedo,
                earth_ir_W_m2=earth_ir_W_m2,
                **case,
            )
            - ZERO_C_K
            for name, case in CASES.items()
        }
        rows.append(ThermalRow(c.name, c.alpha, c.epsilon, t["hot"], t["cold"], t["cold_edge_on"]))
    return {
        "altitude_km": altitude_km,
        "albedo": albedo,
        "earth_ir_W_m2": earth_ir_W_m2,
        "solar_flux_W_m2": SOLAR_FLUX_W_M2,
        "earth_view_factor_nadir": earth_view_factor(altitude_km, 0.0),
        "earth_view_factor_edge_on": earth_view_factor(altitude_km, 90.0),
        "rows": [asdict(r) for r in rows],
    }


def format_table(table: dict[str, Any]) -> str:
    """The table as text (a few lines)."""
    lines = [
        (
            f"boom equilibrium at {table['altitude_km']:g} km (S {table['solar_flux_W_m2']:g} W/m^2, albedo "
            f"{table['albedo']:g}, Earth IR {table['earth_ir_W_m2']:g} W/m^2; two-sided strip)"
        ),
        f"{'coating':34s} {'alpha':>5s} {'eps':>5s} {'hot C':>7s} {'cold C':>7s} {'edge-on C':>9s}",
    ]
    for r in table["rows"]:
        lines.append(
            f"{r['coating']:34s} {r['alpha']:5.2f} {r['epsilon']:5.2f} {r['hot_C']:7.1f} {r['cold_C']:7.1f} "
            f"{r['cold_edge_on_C']:9.1f}"
        )
    return "\n".join(lines)
