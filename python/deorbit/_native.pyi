"""Type stubs of the compiled core bindings (`crates/deorbit-py`)."""

from collections.abc import Callable, Sequence
from typing import Any, TypeAlias

import numpy as np

__version__: str

class DeorbitError(Exception): ...
class InputError(DeorbitError): ...
class DataError(DeorbitError): ...
class IntegrationError(DeorbitError): ...

class LimitError(InputError):
    """A value outside its interval, as data (an `InputError` of the core also has `field`, `reason`)."""

    field: str
    reason: str
    value: float
    lo: float
    hi: float
    lo_open: bool
    unit: str
    quantity: str
    limit: str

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
def shipped_space_weather_text() -> str: ...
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
def teme_to_gcrf(
    epoch: str, r_teme_m: Sequence[float], v_teme_m_s: Sequence[float], *, use_eop: bool = ...
) -> tuple[tuple[float, float, float], tuple[float, float, float]]: ...
def teme_to_itrf(
    epoch: str, r_teme_m: Sequence[float], v_teme_m_s: Sequence[float], *, use_eop: bool = ...
) -> tuple[tuple[float, float, float], tuple[float, float, float]]: ...
def predict_decay(
    epoch: str,
    r_gcrf_m: Sequence[float],
    v_gcrf_m_s: Sequence[float],
    *,
    ballistic_coefficient_m2_kg: float,
    density_scale: float = ...,
    space_weather_text: str | None = ...,
    method: str = ...,
    reentry_altitude_m: float = ...,
    max_duration_s: float = ...,
    record_step_s: float | None = ...,
    handover_margin_m: float | None = ...,
    averaged_rtol: float | None = ...,
    averaged_max_step_s: float | None = ...,
    averaged_nodes: int | None = ...,
    progress: Callable[[float], Any] | None = ...,
) -> dict[str, Any]: ...
def p1_simulate(config: dict[str, Any], progress: Callable[[float], Any] | None = ...) -> dict[str, Any]: ...
def p1_defaults() -> dict[str, Any]: ...

# --- P2 (crates/deorbit-py/src/p2.rs) -------------------------------------------------------------------

def p2_run(config: dict[str, Any], progress: Callable[[float], Any] | None = ...) -> dict[str, Any]: ...
def p2_guidance(config: dict[str, Any], progress: Callable[[float], Any] | None = ...) -> dict[str, Any]: ...
def p2_defaults() -> dict[str, Any]: ...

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
    progress: Callable[[float], Any] | None = ...,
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

# --- mission (crates/deorbit-py/src/mission.rs) ---------------------------------------------------------

_V3: TypeAlias = tuple[float, float, float]

class MissionOrbit:
    """The truth orbit of a mission (the P2 closed loop's plant), advanced by chunks."""

    def __init__(self, config: dict[str, Any], altitude_m: float, span_s: float) -> None: ...
    def advance(self, dt_s: float, cb_m2_kg: float) -> dict[str, Any]: ...
    def sample(self) -> dict[str, Any]: ...
    def gps(self) -> tuple[_V3, _V3]: ...
    def crossing(self) -> tuple[float, float, float, _V3] | None: ...
    def mean_sma_m(self, t_s: float, r: _V3, v: _V3, cb_m2_kg: float) -> float: ...
    def reentry_metrics(self, guidance: MissionGuidance | None = ..., target_lat_deg: float | None = ...,
                        target_lon_deg: float | None = ...) -> dict[str, Any]: ...
    @property
    def t_s(self) -> float: ...

class MissionGuidance:
    """One onboard guidance (generated, replayed on the control grid)."""

    def __init__(self, config: dict[str, Any], t_s: float, r: _V3, v: _V3, target_lat_deg: float,
                 target_lon_deg: float, progress: Callable[[float], Any] | None = ...) -> None: ...
    def info(self) -> dict[str, Any]: ...
    def position_at(self, t_s: float) -> _V3 | None: ...
    def cb_at(self, t_s: float) -> float: ...

class MissionTracker:
    """The EKF + LQR tracker along a guidance."""

    def __init__(self, config: dict[str, Any], carry: MissionTracker | None = ...) -> None: ...
    def command(self, guidance: MissionGuidance, t_s: float, r: _V3, v: _V3,
                cb_actual_m2_kg: float) -> dict[str, Any]: ...

class DartAttitude:
    """The D3 dart's attitude plant, advanced with a held dipole and booms."""

    def __init__(self, config: dict[str, Any], span_s: float) -> None: ...
    def advance(self, dt_s: float, dipole_A_m2: _V3,
                boom_lengths_m: list[float]) -> tuple[float, _V3, _V3, list[float]]: ...
    def sample(self) -> tuple[float, _V3, _V3, list[float]]: ...

class BDotLaw:
    """The core's B-dot law."""

    gain: float
    def __init__(self, gain: float, period_s: float, max_dipole_A_m2: float) -> None: ...
    def dipole(self, field_body_T: _V3) -> _V3: ...
    def reset(self) -> None: ...

def cb_from_boom_lengths_m2_kg(lengths_m: list[float], device: dict[str, Any] | None = ...) -> float: ...
def p2_start_altitude_m(config: dict[str, Any]) -> float: ...
def ground_distance_m(lat1_deg: float, lon1_deg: float, lat2_deg: float, lon2_deg: float) -> float: ...
