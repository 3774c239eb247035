//! The force-model seam: every translational force and body torque of every simulation is one
//! [`ForceModel`] (docs/architecture.md#forces). A dynamics evaluates the instant once into a
//! [`ForceInput`] — position, velocity, Earth orientation, attitude, the held actuator commands —
//! and sums the [`Wrench`]es of its models.
//!
//! * [`GravityForce`]: point-mass/zonal gravity about the true pole, optionally the
//!   gravity-gradient torque;
//! * [`DragForce`]: drag in the co-rotating atmosphere, with its ballistic coefficient from a
//!   [`BallisticSource`] (constant or scheduled, commanded and held over a step, or from the
//!   attitude-dependent geometry with its aerodynamic torque);
//! * [`ThrustForce`]: the commanded thrust along the body or against the velocity;
//! * [`MagneticTorque`]: the commanded dipole crossed with the field, m × b;
//! * [`ThirdBodyForce`]: the Moon's and the Sun's tidal pull (the lifetime propagators, beyond LEO).

use crate::dynamics::ballistic::BallisticSchedule;
use crate::frames::geodetic::geodetic_altitude_fast_m;
use crate::frames::TerrestrialFrame;
use crate::gnc::attitude::gravity_gradient_torque_body_N_m;
use crate::sim::environment::Environment;
use crate::spacecraft::{thrust_force_gcrf_N, Geometry, ThrustModel};
use crate::time::Epoch;
use crate::{Matrix3, Vector3};

/// Geodetic (WGS-84) height from the position's distance to the pole axis and along it.
#[inline]
pub fn geodetic_altitude_m(r_m: &Vector3, pole: &Vector3) -> f64 {
    let z = r_m.dot(pole);
    let p = (r_m.norm_squared() - z * z).max(0.0).sqrt();
    geodetic_altitude_fast_m(p, z)
}

/// Unit vector of the Earth's rotation axis (the ITRF z axis) in GCRF: the third row of
/// `dcm_itrf_gcrf`.
#[inline]
pub fn pole_gcrf(dcm_itrf_gcrf: &Matrix3) -> Vector3 {
    Vector3::new(
        dcm_itrf_gcrf[(2, 0)],
        dcm_itrf_gcrf[(2, 1)],
        dcm_itrf_gcrf[(2, 2)],
    )
}

/// Geodetic altitude of a GCRF position at an epoch, with `frame`'s Earth orientation.
#[inline]
pub fn geodetic_altitude_at_m(
    frame: &mut TerrestrialFrame,
    epoch: &Epoch,
    r_gcrf_m: &Vector3,
) -> f64 {
    geodetic_altitude_m(r_gcrf_m, &pole_gcrf(&frame.dcm_itrf_gcrf(epoch)))
}

/// Actuator commands held (zero-order hold) over an integration step.
#[allow(non_snake_case)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Actuation {
    /// Magnetorquer dipole (body axes).
    pub dipole_body_A_m2: Vector3,
    /// Thrust magnitude while the engine is on (0 = off).
    pub thrust_N: f64,
    /// Propellant mass flow while the engine is on.
    pub mass_flow_kg_s: f64,
    /// Commanded ballistic coefficient C_b = C_d A / (2 m) (m²/kg), for [`BallisticSource::Commanded`].
    pub cb_m2_kg: f64,
}

/// Everything a force model may read at one instant.
#[allow(non_snake_case)]
pub struct ForceInput<'a> {
    pub t_s: f64,
    pub epoch: Epoch,
    pub r_gcrf_m: Vector3,
    pub v_gcrf_m_s: Vector3,
    /// The position in ITRF (only filled when the environment has an atmosphere).
    pub r_itrf_m: Vector3,
    /// Unit vector of the Earth's rotation axis in GCRF.
    pub pole_gcrf: Vector3,
    /// Earth rotation vector in GCRF (rad/s), for the co-rotating atmosphere.
    pub omega_earth_gcrf: Vector3,
    pub mass_kg: f64,
    /// Attitude matrix (GCRF → body), when the simulation has an attitude.
    pub dcm_body_gcrf: Option<&'a Matrix3>,
    pub inertia_kg_m2: Option<&'a Matrix3>,
    /// Geomagnetic field (GCRF), when the simulation evaluates one.
    pub b_gcrf_T: Option<Vector3>,
    pub actuation: &'a Actuation,
    pub env: &'a Environment,
}

impl ForceInput<'_> {
    /// Velocity relative to the atmosphere co-rotating with the Earth, v − ω⊕ × r (GCRF): the one
    /// air-relative velocity of every drag force and every record of it.
    #[inline]
    pub fn v_air_gcrf_m_s(&self) -> Vector3 {
        self.v_gcrf_m_s - self.omega_earth_gcrf.cross(&self.r_gcrf_m)
    }
}

/// What one force model contributes.
#[allow(non_snake_case)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Wrench {
    pub accel_gcrf_m_s2: Vector3,
    pub torque_body_N_m: Vector3,
    /// Power of the drag force per unit mass, a_drag · v (W/kg; ≤ 0): the rate of the drag work.
    pub drag_power_W_kg: f64,
    /// Atmospheric density used (kg/m³; 0 without drag).
    pub density_kg_m3: f64,
}

impl std::ops::AddAssign for Wrench {
    #[inline]
    fn add_assign(&mut self, o: Wrench) {
        self.accel_gcrf_m_s2 += o.accel_gcrf_m_s2;
        self.torque_body_N_m += o.torque_body_N_m;
        self.drag_power_W_kg += o.drag_power_W_kg;
        if o.density_kg_m3 != 0.0 {
            self.density_kg_m3 = o.density_kg_m3;
        }
    }
}

/// A translational force and/or body torque.
pub trait ForceModel: Send + Sync {
    /// Short name (for diagnostics).
    fn name(&self) -> &'static str;
    fn evaluate(&self, x: &ForceInput) -> Wrench;
}

/// A tuple of force models is a force model: the sum in order, composed without dynamic dispatch
/// (the hot loops use this; [`ForceSet`] is the run-time list).
macro_rules! tuple_force_model {
    ($($name:ident . $idx:tt),+) => {
        impl<$($name: ForceModel),+> ForceModel for ($($name,)+) {
            fn name(&self) -> &'static str {
                "sum"
            }

            #[inline]
            fn evaluate(&self, x: &ForceInput) -> Wrench {
                let mut w = Wrench::default();
                $( w += self.$idx.evaluate(x); )+
                w
            }
        }
    };
}

tuple_force_model!(A.0, B.1);
tuple_force_model!(A.0, B.1, C.2);
tuple_force_model!(A.0, B.1, C.2, D.3);
tuple_force_model!(A.0, B.1, C.2, D.3, E.4);

/// The force models of a dynamics, summed in order (a run-time list).
#[derive(Default)]
pub struct ForceSet(pub Vec<Box<dyn ForceModel>>);

impl ForceModel for ForceSet {
    fn name(&self) -> &'static str {
        "set"
    }

    #[inline]
    fn evaluate(&self, x: &ForceInput) -> Wrench {
        self.total(x)
    }
}

impl ForceSet {
    pub fn new() -> ForceSet {
        ForceSet(Vec::new())
    }

    pub fn with(mut self, f: impl ForceModel + 'static) -> ForceSet {
        self.0.push(Box::new(f));
        self
    }

    #[inline]
    pub fn total(&self, x: &ForceInput) -> Wrench {
        let mut w = Wrench::default();
        for f in &self.0 {
            w += f.evaluate(x);
        }
        w
    }

    pub fn names(&self) -> Vec<&'static str> {
        self.0.iter().map(|f| f.name()).collect()
    }
}

/// Gravity of the environment's model, and optionally the gravity-gradient torque
/// (docs/models.md#torques).
#[derive(Clone, Copy, Debug, Default)]
pub struct GravityForce {
    pub gradient_torque: bool,
}

impl ForceModel for GravityForce {
    fn name(&self) -> &'static str {
        "gravity"
    }

    #[inline]
    fn evaluate(&self, x: &ForceInput) -> Wrench {
        let mut w = Wrench {
            accel_gcrf_m_s2: x.env.gravity.acceleration(&x.r_gcrf_m, &x.pole_gcrf),
            ..Default::default()
        };
        if self.gradient_torque {
            if let (Some(a), Some(j)) = (x.dcm_body_gcrf, x.inertia_kg_m2) {
                w.torque_body_N_m = gravity_gradient_torque_body_N_m(&(a * x.r_gcrf_m), j);
            }
        }
        w
    }
}

/// The Moon's and the Sun's gravity (their tidal pull: the pull on the satellite less the pull on
/// the Earth), or nothing where off. The Sun comes from the almanac series in the mean equator
/// of date turned to GCRF by the precession of the run's start (`dcm_gcrf_mod`: the equinox moves
/// 0.014° a year, nothing for a perturbation), the Moon from
/// [`crate::environment::moon::moon_position_gcrf_m`]
/// (docs/models.md, "Lunisolar perturbations").
#[derive(Clone, Copy, Debug)]
pub struct ThirdBodyForce {
    /// GCRF ← mean of date at the start; None: off.
    pub dcm_gcrf_mod: Option<Matrix3>,
}

impl ThirdBodyForce {
    /// No third bodies.
    pub fn off() -> ThirdBodyForce {
        ThirdBodyForce { dcm_gcrf_mod: None }
    }

    /// The Moon and the Sun, the Sun's frame fixed at `epoch`.
    pub fn lunisolar(epoch: &Epoch) -> ThirdBodyForce {
        ThirdBodyForce {
            dcm_gcrf_mod: Some(crate::environment::sun::dcm_mod_gcrf(epoch).transpose()),
        }
    }

    /// The tidal acceleration of the Moon and the Sun at `r_gcrf_m` (m/s²).
    pub fn acceleration(dcm_gcrf_mod: &Matrix3, epoch: &Epoch, r_gcrf_m: &Vector3) -> Vector3 {
        use crate::environment::moon::{
            moon_position_gcrf_m, third_body_acceleration, MU_MOON_M3_S2, MU_SUN_M3_S2,
        };
        let sun = dcm_gcrf_mod * crate::environment::sun::sun_position_mod_m(epoch);
        third_body_acceleration(r_gcrf_m, &moon_position_gcrf_m(epoch), MU_MOON_M3_S2)
            + third_body_acceleration(r_gcrf_m, &sun, MU_SUN_M3_S2)
    }
}

impl ForceModel for ThirdBodyForce {
    fn name(&self) -> &'static str {
        "third bodies"
    }

    #[inline]
    fn evaluate(&self, x: &ForceInput) -> Wrench {
        match &self.dcm_gcrf_mod {
            None => Wrench::default(),
            Some(dcm) => Wrench {
                accel_gcrf_m_s2: Self::acceleration(dcm, &x.epoch, &x.r_gcrf_m),
                ..Default::default()
            },
        }
    }
}

/// Where the drag force takes its ballistic coefficient from.
#[derive(Clone, Debug, PartialEq)]
pub enum BallisticSource {
    /// Constant or piecewise constant in time (no drag for `BallisticSchedule::None`).
    Schedule(BallisticSchedule),
    /// The commanded value in [`Actuation::cb_m2_kg`], held over each step.
    Commanded,
    /// The attitude-dependent projected area of the geometry, with its drag coefficient
    /// (docs/models.md#aerodynamics); `torque` adds the aerodynamic torque about the CoM.
    Geometry {
        geometry: Geometry,
        cd: f64,
        torque: bool,
    },
}

/// Drag in the atmosphere co-rotating with the Earth: a = −C_b ρ |v∞| v∞, v∞ = v − ω⊕ × r
/// (docs/models.md#drag).
#[derive(Clone, Debug, PartialEq)]
pub struct DragForce {
    pub source: BallisticSource,
}

impl DragForce {
    pub fn new(source: BallisticSource) -> DragForce {
        DragForce { source }
    }

    /// The density the drag force uses at an instant (kg/m³; 0 without an atmosphere): the
    /// environment's atmosphere at the geodetic altitude about the input's pole and at its ITRF
    /// position, with the space weather at its epoch, times the density scale. A simulation that
    /// holds the density over a step (the D3 dart) evaluates it here at the step's start.
    #[inline]
    pub fn density_at(x: &ForceInput) -> f64 {
        match x.env.atmosphere.as_deref() {
            Some(atm) => Self::density(x, atm),
            None => 0.0,
        }
    }

    #[inline]
    fn density(x: &ForceInput, atm: &dyn crate::environment::atmosphere::Atmosphere) -> f64 {
        let alt = geodetic_altitude_m(&x.r_gcrf_m, &x.pole_gcrf);
        let sw = if atm.uses_space_weather() {
            x.env.space_weather.at(&x.epoch)
        } else {
            Default::default()
        };
        atm.density_kg_m3(&x.epoch, &x.r_itrf_m, alt, &sw) * x.env.density_scale
    }
}

impl ForceModel for DragForce {
    fn name(&self) -> &'static str {
        "drag"
    }

    #[inline]
    fn evaluate(&self, x: &ForceInput) -> Wrench {
        let Some(atm) = x.env.atmosphere.as_deref() else {
            return Wrench::default();
        };
        let cb = match &self.source {
            BallisticSource::Schedule(s) => s.at(x.t_s),
            BallisticSource::Commanded => x.actuation.cb_m2_kg,
            BallisticSource::Geometry {
                geometry,
                cd,
                torque,
            } => {
                let Some(a_bg) = x.dcm_body_gcrf else {
                    return Wrench::default();
                };
                let rho = Self::density(x, atm);
                let v_rel = x.v_air_gcrf_m_s();
                let (f_body, tq) = geometry.aero_force_torque_body(&(a_bg * v_rel), rho, *cd);
                let accel = a_bg.transpose() * f_body / x.mass_kg;
                return Wrench {
                    accel_gcrf_m_s2: accel,
                    torque_body_N_m: if *torque { tq } else { Vector3::zeros() },
                    drag_power_W_kg: accel.dot(&x.v_gcrf_m_s),
                    density_kg_m3: rho,
                };
            }
        };
        if cb <= 0.0 {
            return Wrench::default();
        }
        let rho = Self::density(x, atm);
        let v_rel = x.v_air_gcrf_m_s();
        let accel = v_rel * (-cb * rho * v_rel.norm());
        Wrench {
            accel_gcrf_m_s2: accel,
            torque_body_N_m: Vector3::zeros(),
            drag_power_W_kg: accel.dot(&x.v_gcrf_m_s),
            density_kg_m3: rho,
        }
    }
}

/// The commanded thrust (`Actuation::thrust_N`, 0 = off) in the direction of its model
/// (docs/models.md#thrust-models).
#[derive(Clone, Copy, Debug, Default)]
pub struct ThrustForce {
    pub model: ThrustModel,
}

impl ForceModel for ThrustForce {
    fn name(&self) -> &'static str {
        "thrust"
    }

    #[inline]
    fn evaluate(&self, x: &ForceInput) -> Wrench {
        let t = x.actuation.thrust_N;
        if t <= 0.0 {
            return Wrench::default();
        }
        let identity = Matrix3::identity();
        let a_bg = x.dcm_body_gcrf.unwrap_or(&identity);
        Wrench {
            accel_gcrf_m_s2: thrust_force_gcrf_N(self.model, t, a_bg, &x.v_gcrf_m_s) / x.mass_kg,
            ..Default::default()
        }
    }
}

/// Torque of the commanded magnetorquer dipole in the field, τ = m × b (body axes).
#[derive(Clone, Copy, Debug, Default)]
pub struct MagneticTorque;

impl ForceModel for MagneticTorque {
    fn name(&self) -> &'static str {
        "magnetic_torque"
    }

    #[inline]
    fn evaluate(&self, x: &ForceInput) -> Wrench {
        match (x.dcm_body_gcrf, x.b_gcrf_T) {
            (Some(a), Some(b)) => Wrench {
                torque_body_N_m: x.actuation.dipole_body_A_m2.cross(&(a * b)),
                ..Default::default()
            },
            _ => Wrench::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::atmosphere::AtmosphereModel;
    use crate::sim::environment::{Environment, EnvironmentConfig};

    fn env(atmosphere: AtmosphereModel) -> Environment {
        let e = Epoch::from_iso("2018-01-01").unwrap();
        let cfg = EnvironmentConfig {
            atmosphere,
            ..Default::default()
        };
        Environment::build(&cfg, &e, &e).unwrap()
    }

    fn input<'a>(
        env: &'a Environment,
        act: &'a Actuation,
        a_bg: Option<&'a Matrix3>,
    ) -> ForceInput<'a> {
        let r = Vector3::new(6.778e6, 0.0, 0.0);
        ForceInput {
            t_s: 0.0,
            epoch: Epoch::from_iso("2018-01-01").unwrap(),
            r_gcrf_m: r,
            v_gcrf_m_s: Vector3::new(0.0, 7.67e3, 0.0),
            r_itrf_m: r,
            pole_gcrf: Vector3::z(),
            omega_earth_gcrf: Vector3::new(0.0, 0.0, crate::constants::OMEGA_EARTH_RAD_S),
            mass_kg: 2.0,
            dcm_body_gcrf: a_bg,
            inertia_kg_m2: None,
            b_gcrf_T: Some(Vector3::new(0.0, 0.0, 2.0e-5)),
            actuation: act,
            env,
        }
    }

    #[test]
    fn drag_opposes_the_air_relative_velocity_and_its_power_is_negative() {
        let env = env(AtmosphereModel::Us76);
        let act = Actuation {
            cb_m2_kg: 0.01,
            ..Default::default()
        };
        let x = input(&env, &act, None);
        for source in [
            BallisticSource::Commanded,
            BallisticSource::Schedule(BallisticSchedule::Constant(0.01)),
        ] {
            let w = DragForce::new(source).evaluate(&x);
            let v_rel = x.v_air_gcrf_m_s();
            assert!(w.accel_gcrf_m_s2.normalize().dot(&v_rel.normalize()) < -1.0 + 1e-14);
            assert!(w.drag_power_W_kg < 0.0 && w.density_kg_m3 > 0.0);
            // |a| = C_b ρ v∞²
            let expect = 0.01 * w.density_kg_m3 * v_rel.norm_squared();
            assert!((w.accel_gcrf_m_s2.norm() - expect).abs() < 1e-12 * expect);
        }
        // no atmosphere, or zero C_b: nothing
        let none = env_none();
        assert_eq!(
            DragForce::new(BallisticSource::Commanded).evaluate(&input(&none, &act, None)),
            Wrench::default()
        );
        let zero = Actuation::default();
        assert_eq!(
            DragForce::new(BallisticSource::Commanded).evaluate(&input(&env, &zero, None)),
            Wrench::default()
        );
    }

    fn env_none() -> Environment {
        env(AtmosphereModel::None)
    }

    #[test]
    fn geometry_drag_equals_the_ballistic_form_for_a_constant_area() {
        let env = env(AtmosphereModel::Us76);
        let act = Actuation::default();
        let a_bg = Matrix3::identity();
        let x = input(&env, &act, Some(&a_bg));
        let geometry = Geometry::constant_area(0.05).unwrap();
        let w = DragForce::new(BallisticSource::Geometry {
            geometry,
            cd: 2.2,
            torque: true,
        })
        .evaluate(&x);
        let cb = 2.2 * 0.05 / (2.0 * x.mass_kg);
        let act_cb = Actuation {
            cb_m2_kg: cb,
            ..Default::default()
        };
        let w2 = DragForce::new(BallisticSource::Commanded).evaluate(&input(&env, &act_cb, None));
        assert!(
            (w.accel_gcrf_m_s2 - w2.accel_gcrf_m_s2).norm() < 1e-12 * w2.accel_gcrf_m_s2.norm()
        );
    }

    #[test]
    fn magnetic_torque_is_m_cross_b_and_thrust_needs_a_command() {
        let env = env_none();
        let act = Actuation {
            dipole_body_A_m2: Vector3::new(0.1, 0.0, 0.0),
            ..Default::default()
        };
        let a_bg = Matrix3::identity();
        let x = input(&env, &act, Some(&a_bg));
        let w = MagneticTorque.evaluate(&x);
        assert_eq!(
            w.torque_body_N_m,
            Vector3::new(0.1, 0.0, 0.0).cross(&Vector3::new(0.0, 0.0, 2.0e-5))
        );
        assert_eq!(ThrustForce::default().evaluate(&x), Wrench::default());
        let on = Actuation {
            thrust_N: 1.0e-3,
            ..Default::default()
        };
        let x = input(&env, &on, Some(&a_bg));
        // physical model: force −T x̂_B; identity attitude → −x in GCRF
        let w = ThrustForce::default().evaluate(&x);
        assert_eq!(w.accel_gcrf_m_s2, Vector3::new(-1.0e-3 / 2.0, 0.0, 0.0));
    }

    #[test]
    fn a_tuple_of_models_sums_like_the_run_time_list() {
        let env = env(AtmosphereModel::Us76);
        let act = Actuation {
            cb_m2_kg: 0.01,
            thrust_N: 1e-3,
            ..Default::default()
        };
        let a_bg = Matrix3::identity();
        let x = input(&env, &act, Some(&a_bg));
        let tuple = (
            GravityForce::default(),
            DragForce::new(BallisticSource::Commanded),
            ThrustForce::default(),
        );
        let set = ForceSet::new()
            .with(GravityForce::default())
            .with(DragForce::new(BallisticSource::Commanded))
            .with(ThrustForce::default());
        assert_eq!(tuple.evaluate(&x), set.evaluate(&x));
    }

    #[test]
    fn force_set_sums_in_order() {
        let env = env(AtmosphereModel::Us76);
        let act = Actuation {
            cb_m2_kg: 0.01,
            ..Default::default()
        };
        let x = input(&env, &act, None);
        let set = ForceSet::new()
            .with(GravityForce::default())
            .with(DragForce::new(BallisticSource::Commanded));
        assert_eq!(set.names(), vec!["gravity", "drag"]);
        let g = GravityForce::default().evaluate(&x);
        let d = DragForce::new(BallisticSource::Commanded).evaluate(&x);
        let w = set.total(&x);
        assert_eq!(w.accel_gcrf_m_s2, g.accel_gcrf_m_s2 + d.accel_gcrf_m_s2);
        assert_eq!(w.drag_power_W_kg, d.drag_power_W_kg);
    }
}
