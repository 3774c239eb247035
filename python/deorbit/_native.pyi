"""Type stubs of the compiled core bindings (`crates/deorbit-py`)."""

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

__version__: str

class DeorbitError(Exception): ...
class InputError(DeorbitError): ...
class DataError(DeorbitError): ...
class IntegrationError(DeorbitError): ...

def check_epoch(text: str) -> tuple[str, float, float]: ...
def field_ned_nT(
    model: str, date: str, lat_deg: float, lon_deg: float, alt_km: float
) -> tuple[float, float, float]: ...
def density_kg_m3(
    model: str,
    alt_km: float,
    lat_deg: float = ...,
    lon_deg: float = ...,
    date: str = ...,
    f107: float | None = ...,
    f107a: float | None = ...,
    ap: float | None = ...,
) -> float: ...
def sun_position_gcrf_m(epoch: str, t_s: np.ndarray) -> np.ndarray: ...
def illuminated_fraction(r_gcrf_m: np.ndarray, sun_gcrf_m: np.ndarray, model: str = ...) -> np.ndarray: ...
def d3_budget_toml() -> str: ...
def elements_to_state(
    a_m: float, e: float, i_rad: float, raan_rad: float, argp_rad: float, ta_rad: float
) -> tuple[list[float], list[float]]: ...
def state_to_elements(
    r: Sequence[float], v: Sequence[float]
) -> tuple[float, float, float, float, float, float]: ...
def true_from_mean_anomaly(e: float, m_rad: float) -> float: ...
def elements_series(r: np.ndarray, v: np.ndarray) -> dict[str, np.ndarray]: ...
def energy_sma_series(epoch: str, t_s: np.ndarray, r: np.ndarray, v: np.ndarray) -> np.ndarray: ...
def propagate(
    epoch: str,
    r_gcrf_m: Sequence[float],
    v_gcrf_m_s: Sequence[float],
    duration_s: float,
    *,
    gravity: str = ...,
    atmosphere: str = ...,
    f107: float | None = ...,
    f107a: float | None = ...,
    ap: float | None = ...,
    space_weather_text: str | None = ...,
    interpolation: str = ...,
    ap_history: bool = ...,
    cd: float = ...,
    area_m2: float = ...,
    mass_kg: float = ...,
    stop_altitude_km: float | None = ...,
    output_step_s: float = ...,
    method: str = ...,
    rtol: float = ...,
    atol_m: float = ...,
    use_eop: bool = ...,
) -> dict[str, Any]: ...
def p1_simulate(config: dict[str, Any], progress: Callable[[float], Any] | None = ...) -> dict[str, Any]: ...
def p1_defaults() -> dict[str, Any]: ...
def vocabulary() -> dict[str, list[str]]: ...
def limits() -> dict[str, tuple[float, float, bool, str]]: ...
def floquet_analysis(
    *,
    j_xx_kg_m2: float,
    j_yy_kg_m2: float,
    j_zz_kg_m2: float,
    k1: float,
    k2: float,
    variant: str,
    a_m: float,
    inc_rad: float,
    raan_rad: float,
    epoch: str,
    field: str,
    wx_grid_rad_s: Sequence[float],
    n_samples: int = ...,
    rtol: float = ...,
) -> dict[str, Any]: ...

class DeployerTelemetry:
    """What one deployer step reports: measured current, encoder counts and direction; the truth beside."""

    time_s: float
    current_A: float
    counts: int
    direction: int
    length_m: float
    motor_speed_rad_s: float
    power_W: float
    stalled: bool

class Deployer:
    """One D3 boom deployer (DC motor, 262:1 gearbox, spool, encoder wheel), stepped in time."""

    def __init__(self, config: dict[str, Any] | None = ..., seed: int = ...) -> None: ...
    def inject_fault(self, fault: dict[str, Any], onset_s: float) -> None: ...
    def step(self, dt_s: float, command: str) -> DeployerTelemetry: ...
    def config(self) -> dict[str, Any]: ...
    @property
    def time_s(self) -> float: ...
    @property
    def length_m(self) -> float: ...
    @property
    def rolling_radius_m(self) -> float: ...

def deployer_defaults() -> dict[str, Any]: ...

def d3_attitude_simulate(config: dict[str, Any], progress: Any = ...) -> dict[str, Any]: ...
def d3_attitude_defaults() -> dict[str, Any]: ...
def d3_dart_properties(lengths_m: list[float], dart: dict[str, Any] | None = ...) -> dict[str, Any]: ...
def d3_aero_force_torque(
    lengths_m: list[float], v_rel_body_m_s: list[float], density_kg_m3: float, dart: dict[str, Any] | None = ...
) -> tuple[list[float], list[float]]: ...
def d3_stability(
    altitudes_km: list[float],
    atmosphere: str = ...,
    epoch: str = ...,
    f107: float = ...,
    f107a: float = ...,
    ap: float = ...,
    lengths_m: list[float] | None = ...,
    lo_km: float = ...,
    hi_km: float = ...,
    dart: dict[str, Any] | None = ...,
) -> dict[str, Any]: ...
def d3_velocity_aligned_quaternion(
    r_gcrf_m: list[float], v_gcrf_m_s: list[float], offset_rad: float = ...
) -> list[float]: ...
