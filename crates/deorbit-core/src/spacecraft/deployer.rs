//! One D3 boom deployer (Omar & Bevilacqua 2019, §2 and Table 3): a brushed DC motor with a 262:1
//! spur gearbox winds the tape-spring boom off its spool; the moving boom turns a silicone wheel on
//! a 12 count-per-revolution quadrature encoder (docs/models.md#d3-deployer).
//!
//! # Motor constants (how each is derived)
//!
//! The paper gives three figures of the prototype at the full battery voltage V = 8.2 V: about
//! P_dep = 1 W while deploying and P_stall = 4.1 W stalled. A DC motor with the winding
//! inductance neglected (its L/R is microseconds) draws I = (V − k ω)/R.
//!
//! * **Winding resistance** from the stall (ω = 0): P_stall = V²/R, so R = V²/P_stall = 16.4 Ω
//!   (stall current V/R = 0.50 A).
//! * **Load torque** from the deploy: steady running means k I_dep = τ_load, with
//!   I_dep = P_dep/V = 0.122 A, so τ_load = k P_dep / V (gearbox, spool and tape friction, reflected
//!   to the motor shaft, one lumped Coulomb torque; the deploy current is then the same at every
//!   boom length, as the paper's single figure says).
//! * **Motor constant** k (torque constant = back-EMF constant in SI): the power figures fix the
//!   back-EMF while deploying, V − I_dep R = V (1 − P_dep/P_stall) = 6.2 V, but not the speed.
//!   The paper gives no boom speed; we take 1 cm/s (the speed the drag-device model assumes) at
//!   half deployment, so k = V (1 − P_dep/P_stall) r_spool(L_max/2) / (N v) = 0.0247 V s/rad.
//!   The power figures at 8.2 V do not depend on this choice; a larger k only slows the boom.
//! * **Rotor inertia** 1e-7 kg m² (our assumption, the order of a 15 mm coreless rotor): it only
//!   sets the mechanical time constant J R / k² ≈ 3 ms of the start and stop transients.
//!
//! # Boom, wheel, encoder
//!
//! * The spool radius shrinks as tape leaves it: r(L) = sqrt(r_hub² + t (L_max − L)/π) for a tape
//!   of thickness t (0.0762 mm) on an 8 mm hub (our assumption), so a constant motor speed gives a
//!   boom speed that varies by ±20 % over the stroke: the motor run time is a rough length
//!   measure, which is why the prototype measures the boom itself.
//! * Hard stops at 0 and L_max (≤ 3.7 m): driving into one stalls the motor.
//! * The encoder wheel (6.35 mm radius, our assumption) rolls on the boom: one count is
//!   2π r_w / 12 = 3.3 mm of boom. Its rolling radius under the spring roller differs from the
//!   nominal one by a fixed fraction drawn once per deployer, uniform in ±0.4 % (our assumption for
//!   the compressed silicone). A controller that stops on the count then lands within
//!   0.4 % · 3.7 m + one count = 1.8 cm of the command at any length: the paper's ≈ 2 cm.
//! * Quadrature decoding: each edge of either channel is a count, signed by the phase of the two
//!   channels (the reported direction). With one channel dead only the other channel's edges remain
//!   (half the counts) and the phase reads constant, so every count carries the same direction.
//!
//! # Faults (the software-visible rows of Table 3)
//!
//! * [`DeployerFault::Jam`]: the boom stops; a driven motor stalls and draws the stall current.
//! * [`DeployerFault::EncoderContactLost`]: the wheel no longer touches the boom: the boom moves
//!   (to a hard stop if nobody stops it), the counts stop.
//! * [`DeployerFault::EncoderDead`]: the encoder gives no counts at all.
//! * [`DeployerFault::EncoderChannel`]: one channel dead: half the counts, all reported in the
//!   given direction whatever the motion.
//!
//! Deterministic: the rolling-radius error and the current-measurement noise come from the seed.

use crate::error::{check_positive, check_range, invalid, Result};
use crate::limits::{check, check_at};
use crate::spacecraft::drag_device::D3_BOOM_LENGTH_M;
use crate::spacecraft::rng::Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Full battery voltage at which the paper quotes the motor power, V.
pub const D3_SUPPLY_VOLTAGE_V: f64 = 8.2;
/// Motor power while deploying a boom at 8.2 V (prototype test), W.
pub const D3_DEPLOY_POWER_W: f64 = 1.0;
/// Motor power when stalled at 8.2 V (prototype test), W.
pub const D3_STALL_POWER_W: f64 = 4.1;
/// Spur gearbox reduction of the Faulhaber drive.
pub const D3_GEAR_RATIO: f64 = 262.0;
/// Counts per wheel revolution of the Pololu encoder (both edges of both channels).
pub const D3_ENCODER_COUNTS_PER_REV: u32 = 12;
/// Boom tape thickness (0.003 in stainless steel), m.
pub const D3_TAPE_THICKNESS_M: f64 = 0.0762e-3;
/// Boom speed at half deployment that fixes the motor constant (our assumption), m/s.
pub const D3_BOOM_SPEED_M_S: f64 = 0.01;
/// Spool hub radius (our assumption), m.
pub const D3_HUB_RADIUS_M: f64 = 0.008;
/// Encoder wheel radius (our assumption), m.
pub const D3_WHEEL_RADIUS_M: f64 = 0.00635;

/// Longest step `Deployer::step` accepts, s (the spool radius is held over a step).
pub const MAX_STEP_S: f64 = 1.0;
/// Random stream of the rolling-radius draw.
const STREAM_ROLLING: u64 = 1;
/// Random stream of the current-measurement noise.
const STREAM_CURRENT: u64 = 2;

/// Direction of boom motion (deploy = lengthen).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    Deploy,
    Retract,
}

impl Direction {
    /// +1 for deploy, −1 for retract.
    pub fn sign(self) -> i8 {
        match self {
            Direction::Deploy => 1,
            Direction::Retract => -1,
        }
    }
}

/// What the H-bridge applies to the motor: nothing (coast) or the supply in one direction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MotorCommand {
    Off,
    Deploy,
    Retract,
}

impl MotorCommand {
    fn sign(self) -> f64 {
        match self {
            MotorCommand::Off => 0.0,
            MotorCommand::Deploy => 1.0,
            MotorCommand::Retract => -1.0,
        }
    }
}

/// The `kind` tags of [`DeployerFault`] (its serde form), for the vocabulary; a test checks that
/// they are the enum's.
pub const DEPLOYER_FAULT_KINDS: [&str; 4] = [
    "jam",
    "encoder_contact_lost",
    "encoder_dead",
    "encoder_channel",
];

/// An injectable deployer fault (the software-visible rows of D3 paper Table 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum DeployerFault {
    /// The boom cannot move (jammed deployer or seized motor): stall current when driven.
    Jam,
    /// The boom lost contact with the encoder wheel: it moves, the counts stop.
    EncoderContactLost,
    /// The encoder gives no counts.
    EncoderDead,
    /// One encoder channel dead: half the counts, each reported with direction `reported`.
    EncoderChannel { reported: Direction },
}

/// One deployer, SI units (docs/models.md#d3-deployer).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DeployerConfig {
    /// Supply voltage across the H-bridge, V.
    pub supply_voltage_V: f64,
    /// Winding resistance, Ω.
    pub winding_resistance_ohm: f64,
    /// Torque constant = back-EMF constant, N m/A = V s/rad.
    pub motor_constant_V_s_rad: f64,
    /// Friction torque at the motor shaft (gearbox, spool, tape), N m.
    pub load_torque_N_m: f64,
    /// Rotor inertia (plus the reflected gearbox and spool), kg m².
    pub rotor_inertia_kg_m2: f64,
    /// Gearbox reduction (motor turns per spool turn).
    pub gear_ratio: f64,
    /// Spool hub radius, m.
    pub hub_radius_m: f64,
    /// Boom tape thickness, m.
    pub tape_thickness_m: f64,
    /// Boom length at the outer hard stop, m (at most the 3.7 m strip).
    pub boom_length_max_m: f64,
    /// Boom length at the start, m.
    pub initial_length_m: f64,
    /// Encoder wheel radius, m.
    pub wheel_radius_m: f64,
    /// Encoder counts per wheel revolution (both edges of both channels).
    pub counts_per_rev: u32,
    /// Bound of the per-deployer rolling-radius error of the wheel (a fraction, uniform in ±).
    pub rolling_radius_tolerance: f64,
    /// Standard deviation of the motor-current measurement noise, A.
    pub current_noise_A: f64,
}

impl Default for DeployerConfig {
    /// The D3 deployer: constants derived from the paper's power figures at 8.2 V (module docs).
    fn default() -> Self {
        DeployerConfig::from_power_figures(
            D3_SUPPLY_VOLTAGE_V,
            D3_DEPLOY_POWER_W,
            D3_STALL_POWER_W,
            D3_BOOM_SPEED_M_S,
        )
        .expect("the D3 figures are valid")
    }
}

impl DeployerConfig {
    /// The motor constants that make a deployer draw `deploy_power_W` while running free and
    /// `stall_power_W` stalled at `voltage_V`, with boom speed `boom_speed_m_s` at half deployment
    /// (module docs); every other value is the D3 default.
    pub fn from_power_figures(
        voltage_V: f64,
        deploy_power_W: f64,
        stall_power_W: f64,
        boom_speed_m_s: f64,
    ) -> Result<Self> {
        check("deployer.supply_voltage_V", voltage_V)?;
        check_positive("deployer.deploy_power_W", deploy_power_W)?;
        check_positive("deployer.stall_power_W", stall_power_W)?;
        check_positive("deployer.boom_speed_m_s", boom_speed_m_s)?;
        if deploy_power_W >= stall_power_W {
            return Err(invalid(
                "deployer.deploy_power_W",
                format!(
                    "must be below deployer.stall_power_W = {stall_power_W} W (a running motor \
                     draws less than a stalled one); got {deploy_power_W} W"
                ),
            ));
        }
        let resistance = voltage_V * voltage_V / stall_power_W;
        let back_emf = voltage_V * (1.0 - deploy_power_W / stall_power_W);
        let mut cfg = DeployerConfig {
            supply_voltage_V: voltage_V,
            winding_resistance_ohm: resistance,
            motor_constant_V_s_rad: 1.0,
            load_torque_N_m: 0.0,
            rotor_inertia_kg_m2: 1.0e-7,
            gear_ratio: D3_GEAR_RATIO,
            hub_radius_m: D3_HUB_RADIUS_M,
            tape_thickness_m: D3_TAPE_THICKNESS_M,
            boom_length_max_m: D3_BOOM_LENGTH_M,
            initial_length_m: 0.0,
            wheel_radius_m: D3_WHEEL_RADIUS_M,
            counts_per_rev: D3_ENCODER_COUNTS_PER_REV,
            rolling_radius_tolerance: 0.004,
            current_noise_A: 0.002,
        };
        let motor_speed =
            cfg.gear_ratio * boom_speed_m_s / cfg.spool_radius_m(0.5 * cfg.boom_length_max_m);
        cfg.motor_constant_V_s_rad = back_emf / motor_speed;
        cfg.load_torque_N_m = cfg.motor_constant_V_s_rad * deploy_power_W / voltage_V;
        Ok(cfg)
    }

    /// Checks every value; the error names the field (`deployer.<name>`).
    pub fn validate(&self) -> Result<()> {
        check("deployer.supply_voltage_V", self.supply_voltage_V)?;
        check_positive(
            "deployer.winding_resistance_ohm",
            self.winding_resistance_ohm,
        )?;
        check_positive(
            "deployer.motor_constant_V_s_rad",
            self.motor_constant_V_s_rad,
        )?;
        check("deployer.load_torque_N_m", self.load_torque_N_m)?;
        check_positive("deployer.rotor_inertia_kg_m2", self.rotor_inertia_kg_m2)?;
        check("deployer.gear_ratio", self.gear_ratio)?;
        check_positive("deployer.hub_radius_m", self.hub_radius_m)?;
        check_positive("deployer.tape_thickness_m", self.tape_thickness_m)?;
        check_at(
            "deployer.boom_length_max_m",
            "drag_device.boom_length_max_m",
            self.boom_length_max_m,
        )?;
        check_at(
            "deployer.initial_length_m",
            "drag_device.boom_length_m",
            self.initial_length_m,
        )?;
        if self.initial_length_m > self.boom_length_max_m {
            return Err(invalid(
                "deployer.initial_length_m",
                format!(
                    "must be <= deployer.boom_length_max_m = {} m; got {} m",
                    self.boom_length_max_m, self.initial_length_m
                ),
            ));
        }
        check_positive("deployer.wheel_radius_m", self.wheel_radius_m)?;
        if self.counts_per_rev == 0 {
            return Err(invalid(
                "deployer.counts_per_rev",
                "must be at least 1, got 0",
            ));
        }
        check(
            "deployer.rolling_radius_tolerance",
            self.rolling_radius_tolerance,
        )?;
        check("deployer.current_noise_A", self.current_noise_A)?;
        let start_torque = self.motor_constant_V_s_rad * self.stall_current_A();
        if start_torque <= self.load_torque_N_m {
            return Err(invalid(
                "deployer.load_torque_N_m",
                format!(
                    "must be below the stall torque k V / R = {start_torque} N m (else the motor \
                     never starts); got {} N m",
                    self.load_torque_N_m
                ),
            ));
        }
        Ok(())
    }

    /// Spool radius with `length_m` of boom paid out (clamped to the stroke), m.
    pub fn spool_radius_m(&self, length_m: f64) -> f64 {
        let left = (self.boom_length_max_m - length_m.clamp(0.0, self.boom_length_max_m)).max(0.0);
        (self.hub_radius_m * self.hub_radius_m + self.tape_thickness_m * left / PI).sqrt()
    }

    /// Current of a stalled motor, V/R, A.
    pub fn stall_current_A(&self) -> f64 {
        self.supply_voltage_V / self.winding_resistance_ohm
    }

    /// Current of a freely running motor (load torque over k), A.
    pub fn running_current_A(&self) -> f64 {
        self.load_torque_N_m / self.motor_constant_V_s_rad
    }

    /// Steady motor speed when driven and free, rad/s.
    pub fn running_motor_speed_rad_s(&self) -> f64 {
        let k = self.motor_constant_V_s_rad;
        (self.supply_voltage_V - self.running_current_A() * self.winding_resistance_ohm) / k
    }

    /// Steady boom speed when driven and free at boom length `length_m`, m/s.
    pub fn boom_speed_m_s(&self, length_m: f64) -> f64 {
        self.running_motor_speed_rad_s() / self.gear_ratio * self.spool_radius_m(length_m)
    }

    /// Boom travel per encoder count with the nominal wheel radius, m.
    pub fn count_length_m(&self) -> f64 {
        2.0 * PI * self.wheel_radius_m / f64::from(self.counts_per_rev)
    }
}

/// What one step reports: the measured quantities a controller sees, and the truth beside them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct DeployerTelemetry {
    /// Time at the end of the step, s.
    pub time_s: f64,
    /// Measured motor current (with noise; sign of the drive), A.
    pub current_A: f64,
    /// Encoder count, signed (deploy counts up).
    pub counts: i64,
    /// Direction of the latest count (+1 deploy, −1 retract, 0 before the first count).
    pub direction: i8,
    /// True boom length, m.
    pub length_m: f64,
    /// True motor speed (signed), rad/s.
    pub motor_speed_rad_s: f64,
    /// True electrical power drawn, W.
    pub power_W: f64,
    /// The motor is driven but cannot turn (jam or hard stop).
    pub stalled: bool,
}

/// One deployer stepped in time (module docs).
#[derive(Clone, Debug)]
pub struct Deployer {
    cfg: DeployerConfig,
    noise: Rng,
    /// True rolling radius of the encoder wheel, m.
    rolling_radius_m: f64,
    time_s: f64,
    length_m: f64,
    omega_rad_s: f64,
    wheel_angle_rad: f64,
    counts: i64,
    direction: i8,
    fault: Option<(DeployerFault, f64)>,
}

impl Deployer {
    /// A deployer at `cfg.initial_length_m`; `seed` draws its wheel's rolling radius and the noise.
    pub fn new(cfg: DeployerConfig, seed: u64) -> Result<Self> {
        cfg.validate()?;
        let tol = cfg.rolling_radius_tolerance;
        let rolling =
            cfg.wheel_radius_m * (1.0 + Rng::derive(seed, STREAM_ROLLING).uniform_range(-tol, tol));
        Ok(Deployer {
            length_m: cfg.initial_length_m,
            noise: Rng::derive(seed, STREAM_CURRENT),
            rolling_radius_m: rolling,
            cfg,
            time_s: 0.0,
            omega_rad_s: 0.0,
            wheel_angle_rad: 0.0,
            counts: 0,
            direction: 0,
            fault: None,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &DeployerConfig {
        &self.cfg
    }

    /// Time since the start, s.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// True boom length, m.
    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// True rolling radius of the encoder wheel (drawn from the seed), m.
    pub fn rolling_radius_m(&self) -> f64 {
        self.rolling_radius_m
    }

    /// The injected fault and its onset time, if any.
    pub fn fault(&self) -> Option<(DeployerFault, f64)> {
        self.fault
    }

    /// The fault acting now (injected, and its onset reached).
    pub fn active_fault(&self) -> Option<DeployerFault> {
        self.fault
            .and_then(|(f, onset)| (self.time_s >= onset).then_some(f))
    }

    /// Injects `fault` from `onset_s` on (one fault at a time: a later call replaces it).
    pub fn inject_fault(&mut self, fault: DeployerFault, onset_s: f64) -> Result<()> {
        check_range("deployer.fault_onset_s", onset_s, 0.0, f64::MAX)?;
        self.fault = Some((fault, onset_s));
        Ok(())
    }

    /// Advances by `dt_s` (0 < dt ≤ 1 s) with `command` held; returns the telemetry at the end.
    pub fn step(&mut self, dt_s: f64, command: MotorCommand) -> Result<DeployerTelemetry> {
        if !(dt_s.is_finite() && dt_s > 0.0 && dt_s <= MAX_STEP_S) {
            return Err(invalid(
                "deployer.dt_s",
                format!("must be in (0, {MAX_STEP_S}] s, got {dt_s}"),
            ));
        }
        let fault = self.active_fault();
        let c = &self.cfg;
        let (k, r, j) = (
            c.motor_constant_V_s_rad,
            c.winding_resistance_ohm,
            c.rotor_inertia_kg_m2,
        );
        let drive = command.sign();
        let v_applied = drive * c.supply_voltage_V;
        let lmax = c.boom_length_max_m;
        let against_stop =
            (drive > 0.0 && self.length_m >= lmax) || (drive < 0.0 && self.length_m <= 0.0);
        let jammed = fault == Some(DeployerFault::Jam);

        // Motor shaft: angle turned over the step and the speed at its end.
        let (turned, omega_end) = if jammed || (drive != 0.0 && against_stop) {
            (0.0, 0.0)
        } else if drive == 0.0 {
            coast(self.omega_rad_s, c.load_torque_N_m / j, dt_s)
        } else {
            let omega_ss = drive * (c.supply_voltage_V - c.load_torque_N_m * r / k) / k;
            let tau = j * r / (k * k);
            let decay = (-dt_s / tau).exp();
            let turned = omega_ss * dt_s + (self.omega_rad_s - omega_ss) * tau * (1.0 - decay);
            (turned, omega_ss + (self.omega_rad_s - omega_ss) * decay)
        };
        let moved = turned / c.gear_ratio * c.spool_radius_m(self.length_m);
        let unclamped = self.length_m + moved;
        let new_length = unclamped.clamp(0.0, lmax);
        let hit_stop = new_length != unclamped;
        self.omega_rad_s = if hit_stop { 0.0 } else { omega_end };
        let travel = new_length - self.length_m;
        self.length_m = new_length;
        self.time_s += dt_s;

        self.count(travel, fault);

        let current = if drive == 0.0 {
            0.0
        } else {
            (v_applied - k * self.omega_rad_s) / r
        };
        let noise = self.noise.normal(0.0, self.cfg.current_noise_A);
        Ok(DeployerTelemetry {
            time_s: self.time_s,
            current_A: current + noise,
            counts: self.counts,
            direction: self.direction,
            length_m: self.length_m,
            motor_speed_rad_s: self.omega_rad_s,
            power_W: v_applied * current,
            stalled: drive != 0.0 && self.omega_rad_s == 0.0,
        })
    }

    /// Encoder edges crossed by a boom travel of `travel` m.
    fn count(&mut self, travel: f64, fault: Option<DeployerFault>) {
        if fault == Some(DeployerFault::EncoderContactLost) {
            return; // the wheel stands still
        }
        let old = self.wheel_angle_rad;
        self.wheel_angle_rad += travel / self.rolling_radius_m;
        let edge = 2.0 * PI / f64::from(self.cfg.counts_per_rev);
        let crossed =
            |spacing: f64| (self.wheel_angle_rad / spacing).floor() - (old / spacing).floor();
        match fault {
            Some(DeployerFault::EncoderDead) => {}
            Some(DeployerFault::EncoderChannel { reported }) => {
                // Only one channel's edges remain (every second edge), all read as `reported`.
                let n = crossed(2.0 * edge).abs() as i64;
                if n > 0 {
                    self.counts += i64::from(reported.sign()) * n;
                    self.direction = reported.sign();
                }
            }
            _ => {
                let n = crossed(edge) as i64;
                if n != 0 {
                    self.counts += n;
                    self.direction = n.signum() as i8;
                }
            }
        }
    }
}

/// Motor angle turned and final speed of an unpowered motor decelerated by friction
/// (`decel` = load torque / inertia) over `dt`.
fn coast(omega: f64, decel: f64, dt: f64) -> (f64, f64) {
    if omega == 0.0 {
        return (0.0, 0.0);
    }
    let t_stop = omega.abs() / decel;
    if t_stop >= dt {
        let omega_end = omega - omega.signum() * decel * dt;
        (0.5 * (omega + omega_end) * dt, omega_end)
    } else {
        (0.5 * omega * t_stop, 0.0)
    }
}

#[cfg(test)]
#[path = "deployer_tests.rs"]
mod tests;
