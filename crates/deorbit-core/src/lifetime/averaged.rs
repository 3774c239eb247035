//! The orbit-averaged equations (ISO 27852 method 2): the secular rates of the mean elements
//! `[a, e_x, e_y, i, Ω]` under J2 (first-order secular terms) and drag, the drag rates averaged
//! over one revolution by quadrature of NRLMSISE-00 around the mean ring
//! (docs/models.md#orbit-averaged-propagator).
//!
//! * Nodes: N points equally spaced in eccentric anomaly E (the trapezoidal rule, exponentially
//!   convergent for a smooth periodic integrand), weighted by dt/dE ∝ 1 − e cos E. N grows with
//!   the perigee–apogee height difference a·e (the density varies as exp(−Δh/H) around the orbit).
//! * Each node: position and velocity on the mean ellipse, the position moved radially by the
//!   J2 short-period offset fitted at the start ([`RadialOffset`]), the density at its geodetic
//!   height, latitude, longitude and local time (the ring is taken at one instant: all nodes use
//!   the Earth orientation and indices of the evaluation time), drag in the co-rotating
//!   atmosphere `a = −C_b ρ |v∞| v∞` in the radial / along-track / normal components R, S, W.
//! * Gauss's equations: da/dt = (2a²/h)(e sin ν R + (p/r) S);
//!   de_x/dt = (p sin u R + ((p + r) cos u + r e_x) S)/h;
//!   de_y/dt = (−p cos u R + ((p + r) sin u + r e_y) S)/h; di/dt = r cos u W / h. (The W terms of
//!   Ω, e_x, e_y, of order ω⊕/n times the change of i, are left out.)
//! * J2 secular: dΩ/dt = −(3/2) n J2 (R/p)² cos i; dω/dt = (3/4) n J2 (R/p)² (5 cos² i − 1),
//!   turning the eccentricity vector; J3 long period ([`j3_long_period_rates`]), which moves the
//!   centre of that turning to the frozen eccentricity.
//! * Beyond LEO, the Moon's and the Sun's secular rates ([`third_body_rates`]: their quadrupole
//!   tidal potential averaged over the revolution).

use crate::constants::{DAY_S, J2, J3, MU_EARTH_M3_S2, OMEGA_EARTH_RAD_S, R_EARTH_EQ_M};
use crate::dynamics::forces::{geodetic_altitude_m, pole_gcrf};
use crate::environment::atmosphere::Atmosphere;
use crate::environment::space_weather::SpaceWeather;
use crate::frames::EarthOrientation;
use crate::integrate::OdeSystem;
use crate::lifetime::mean::{MeanElements, RadialOffset};
use crate::time::{Epoch, TimeScale};
use crate::Matrix3;
use nalgebra::SVector;
use std::sync::Arc;

/// Dimension of the averaged state `[a, ξ, η, i, Ω, θ]`: the eccentricity vector is carried in a
/// frame turned by θ, the argument of perigee J2 has added since the start, about the frozen
/// eccentricity e_f: e_x + i e_y = i e_f + (ξ + i η) e^{iθ} (see [`to_state_turned`]).
pub const AVERAGED_DIM: usize = 6;
pub type AveragedState = SVector<f64, AVERAGED_DIM>;

/// Scale of each component of the integrator's state `[a/R_eq, ξ, η, i, Ω, θ]`: the error
/// control applies one tolerance to the scaled state, so these set what it means per element.
/// The semi-major axis decides the lifetime; ξ, η, i, Ω and θ only set where the ring is, and a
/// looser tolerance there (10× on e and i: 3e-6, ≈ 20 m of perigee height at the default
/// tolerance 3e-7; 100× on Ω and θ: 3e-5 rad of local time or of perigee direction) lets the
/// steps grow.
pub const STATE_SCALE: [f64; AVERAGED_DIM] = [1.0 / R_EARTH_EQ_M, 0.1, 0.1, 0.1, 0.01, 0.01];

/// The frozen eccentricity of J2 and J3, e_f = −(J3/2J2)(R/a) sin i, as the component e_y
/// (it lies at ω = 90°; e_x = 0): the point the eccentricity vector circles under J2's turning and
/// J3's push ([`j3_long_period_rates`]; the small-e limit, in which the factor 1 − (5/4) sin² i of
/// both cancels, so it stays finite at the critical inclination).
pub fn frozen_eccentricity(a_m: f64, i_rad: f64) -> f64 {
    -(J3 / (2.0 * J2)) * (R_EARTH_EQ_M / a_m) * i_rad.sin()
}

/// −(J3/2J2)·R: the frozen eccentricity times a / sin i (m).
const FROZEN_SCALE_M: f64 = -(J3 / (2.0 * J2)) * R_EARTH_EQ_M;

/// The rate of [`frozen_eccentricity`] as a and i change at `a_dot` (m/s) and `i_dot` (rad/s).
pub fn frozen_eccentricity_rate(a_m: f64, i_rad: f64, a_dot: f64, i_dot: f64) -> f64 {
    let (si, ci) = i_rad.sin_cos();
    FROZEN_SCALE_M * (ci * i_dot - si * a_dot / a_m) / a_m
}

/// The integrator's state of `el` with the perigee turned by `theta` so far (θ = 0 at the start):
/// ξ + i η = (e_x + i (e_y − e_f)) e^{−iθ}, the eccentricity vector measured from the frozen one
/// ([`frozen_eccentricity`]) in a frame turned by θ. J2 turns the eccentricity vector by degrees a
/// day about e_f; in this frame only drag (and the slow drift of e_f with a and i) changes
/// (ξ, η), and θ grows at the slowly varying rate ω̇, so the steps are not held to a fraction of
/// the apsidal period by that turning (a change of variables, not an approximation).
pub fn to_state_turned(el: &MeanElements, theta: f64) -> AveragedState {
    let (s, c) = theta.sin_cos();
    let ey = el.ey - frozen_eccentricity(el.a_m, el.i_rad);
    let (xi, eta) = (c * el.ex + s * ey, -s * el.ex + c * ey);
    let v = [el.a_m, xi, eta, el.i_rad, el.raan_rad, theta];
    AveragedState::from_fn(|k, _| v[k] * STATE_SCALE[k])
}

/// The state at the start (θ = 0).
pub fn to_state(el: &MeanElements) -> AveragedState {
    to_state_turned(el, 0.0)
}

/// The mean elements of a state (the eccentricity vector turned back by θ, from the frozen one).
pub fn from_state(y: &AveragedState) -> MeanElements {
    let (xi, eta) = (y[1] / STATE_SCALE[1], y[2] / STATE_SCALE[2]);
    let (s, c) = (y[5] / STATE_SCALE[5]).sin_cos();
    let (a_m, i_rad) = (y[0] / STATE_SCALE[0], y[3] / STATE_SCALE[3]);
    MeanElements {
        a_m,
        ex: c * xi - s * eta,
        ey: s * xi + c * eta + frozen_eccentricity(a_m, i_rad),
        i_rad,
        raan_rad: y[4] / STATE_SCALE[4],
    }
}

/// Quadrature nodes for an orbit of semi-major axis `a_m` and eccentricity `e`: 12 for a
/// near-circular orbit (the density then varies around it with the day–night bulge and the
/// latitude, a few harmonics of the argument of latitude), 4 more per 25 km of a·e (the density
/// falls as exp(−Δh/H) with H = 25–70 km in LEO, so the perigee peak needs harmonics up to about
/// a·e/H · 2), at most 96. The nodes also carry the Earth-rotation lattice ([`lattice_step`]):
/// fewer (12 or 16 instead of 20 on the Delfi-n3Xt case, a·e = 63 km) leave more of the daily
/// wave aliased (benchmarks/BENCHMARKS.md).
pub fn node_count(a_m: f64, e: f64) -> usize {
    let extra = (a_m * e / 25.0e3).floor().max(0.0) as usize;
    (12 + 4 * extra).min(96)
}

/// Steps per period of the fastest long-period angle of the ring ([`long_period_s`]).
pub const STEPS_PER_LONG_PERIOD: f64 = 4.0;

/// The shortest period (s) with which the drag rates of mean elements `el` vary through the
/// J2 secular motion: the turning of the perigee (2π/|ω̇|: the perigee's latitude and local time,
/// and so its density, go round) and of the orbit plane against the Sun (2π/|Ω̇ − n_⊙|: the
/// day–night bulge seen by the ring). The averaged steps are held to a quarter of it
/// ([`STEPS_PER_LONG_PERIOD`]): longer steps sample that wave too coarsely for the embedded error
/// estimate to see it (steps of 50–70 days, half the 112-day apsidal period of Delfi-n3Xt, were
/// taken at rtol 1e-7 and lost up to 1.5 % of the lifetime).
pub fn long_period_s(el: &MeanElements) -> f64 {
    let a = el.a_m;
    if !(a.is_finite() && a > 0.0) {
        return f64::INFINITY;
    }
    let (raan_dot, argp_dot) = j2_secular_rates(a, el.e().min(0.9), el.i_rad);
    // the mean motion of the Sun (rad/s): one turn a tropical year
    let sun = std::f64::consts::TAU / (365.2422 * DAY_S);
    let fastest = argp_dot.abs().max((raan_dot - sun).abs());
    if fastest > 0.0 {
        std::f64::consts::TAU / fastest
    } else {
        f64::INFINITY
    }
}

/// The J2 secular rates (dΩ/dt, dω/dt) (rad/s) of mean elements with semi-major axis `a_m`,
/// eccentricity `e` < 1 and inclination `i_rad`.
fn j2_secular_rates(a_m: f64, e: f64, i_rad: f64) -> (f64, f64) {
    let n = (MU_EARTH_M3_S2 / (a_m * a_m * a_m)).sqrt();
    let p = a_m * (1.0 - e * e);
    let ci = i_rad.cos();
    let k = 1.5 * n * J2 * (R_EARTH_EQ_M / p).powi(2);
    (-k * ci, 0.5 * k * (5.0 * ci * ci - 1.0))
}

/// sin i held at |sin i| ≥ 1e-3 (sign kept), for the rates divided by it: near the equator the node,
/// and with it ω and Ω, is undefined.
fn sin_i_held(si: f64) -> f64 {
    if si.abs() < 1e-3 {
        1e-3f64.copysign(si)
    } else {
        si
    }
}

/// The J3 long-period rates d[e_x, e_y, i, Ω]/dt (SI) of mean elements `el`: Lagrange's equations
/// on J3's potential averaged over the mean anomaly,
/// R̄₃ = (3/2) n² J3 R³/a · sin i (1 − (5/4) sin² i) · e sin ω / (1 − e²)^{5/2}
/// (the sin 3u part of P3 averages to zero), which gives, with C = (3/2) n J3 (R/a)³,
/// s = sin i, k = 1 − (5/4) s², k' = 1 − (15/4) s²:
///
/// * de/dt = −C s k cos ω / (1 − e²)²;
/// * e dω/dt = C s k (1 + 4e²) sin ω / (1 − e²)³ − C (cos² i / s) k' e² sin ω / (1 − e²)³;
/// * di/dt = C cos i k e cos ω / (1 − e²)³; dΩ/dt = C (cos i / s) k' e sin ω / (1 − e²)³.
///
/// For small e the eccentricity vector is pushed at the constant rate (−C s k, 0) (along the
/// node line, whatever ω); against J2's turning this makes it circle the frozen eccentricity
/// e_f = −(J3/2J2)(R/a) sin i at ω = 90° (≈ 0.001 in LEO) instead of the origin, so the perigee
/// height of an orbit of e ≈ 0.01 swings by ±a·e_f ≈ ±7 km over the apsidal period, which a
/// J2-only model misses (docs/models.md#orbit-averaged-propagator). J4 and the J2² terms, of
/// relative order 10⁻³ in the rates of Ω and ω, are left out.
pub fn j3_long_period_rates(el: &MeanElements) -> [f64; 4] {
    let a = el.a_m;
    let e = el.e();
    if !(a.is_finite() && a > 0.0 && e < 1.0) {
        return [0.0; 4];
    }
    let n = (MU_EARTH_M3_S2 / (a * a * a)).sqrt();
    let c = 1.5 * n * J3 * (R_EARTH_EQ_M / a).powi(3);
    let (si, ci) = el.i_rad.sin_cos();
    let k = 1.0 - 1.25 * si * si;
    let k2 = 1.0 - 3.75 * si * si;
    let (sw, cw) = if e > 0.0 {
        (el.ey / e, el.ex / e)
    } else {
        (0.0, 1.0)
    };
    let q = 1.0 - e * e;
    let (q2, q3) = (q * q, q * q * q);
    // near the equator the node (and with it ω) is undefined; the terms in 1/sin i are of
    // order e² (in e dω/dt) and e (in dΩ/dt)
    let si_guard = sin_i_held(si);
    let e_dot = -c * si * k * cw / q2;
    let e_w_dot = c * si * k * (1.0 + 4.0 * e * e) * sw / q3
        - c * (ci * ci / si_guard) * k2 * e * e * sw / q3;
    [
        e_dot * cw - e_w_dot * sw,
        e_dot * sw + e_w_dot * cw,
        c * ci * k * e * cw / q3,
        c * (ci / si_guard) * k2 * e * sw / q3,
    ]
}

/// The rates d[e_x, e_y, i, Ω]/dt (nodal components of e as in [`j3_long_period_rates`]) of a
/// third body of gravitational parameter `mu3` at `s_f` (frame F of the mean elements, m): its
/// quadrupole tidal potential averaged over the satellite's mean anomaly with the body held at
/// its place (it moves 13° a day, the satellite goes round in hours), in vector form (Milankovitch
/// elements: j = √(1 − e²) ĥ and the eccentricity vector e; n̂ the body's direction,
/// K = μ₃/(n r₃³)):
///   dj/dt = (3K/2) [5 (e·n̂)(e × n̂) − (j·n̂)(j × n̂)],
///   de/dt = (3K/2) [5 (e·n̂)(j × n̂) − 2 (j × e) − (j·n̂)(e × n̂)].
/// Averaged once more over the body's own orbit (n̂n̂ → (I − n̂ₚn̂ₚ)/2) they are the known
/// secular (Kozai–Lidov) equations (docs/models.md, "Lunisolar perturbations"). The semi-major
/// axis does not change (the averaged potential is free of the mean anomaly).
pub fn third_body_rates(el: &MeanElements, s_f: &crate::Vector3, mu3: f64) -> [f64; 4] {
    let a = el.a_m;
    let e = el.e();
    let r3 = s_f.norm();
    if !(a.is_finite() && a > 0.0 && e < 1.0 && r3 > 0.0) {
        return [0.0; 4];
    }
    let n = (MU_EARTH_M3_S2 / (a * a * a)).sqrt();
    let k = 1.5 * mu3 / (n * r3 * r3 * r3);
    let u = s_f / r3;
    let (n_hat, q_hat, h_hat) = el.plane();
    let ev = n_hat * el.ex + q_hat * el.ey;
    let jn = (1.0 - e * e).sqrt();
    let j = h_hat * jn;
    let (eu, ju) = (ev.dot(&u), j.dot(&u));
    let j_dot = (ev.cross(&u) * (5.0 * eu) - j.cross(&u) * ju) * k;
    let e_dot = (j.cross(&u) * (5.0 * eu) - j.cross(&ev) * 2.0 - ev.cross(&u) * ju) * k;
    // the unit normal's rate: j = √(1 − e²) ĥ, d√(1 − e²)/dt = −e·ė/√(1 − e²)
    let h_dot = j_dot / jn + h_hat * (ev.dot(&e_dot) / (jn * jn));
    // i and Ω from ĥ = (sin i sin Ω, −sin i cos Ω, cos i)
    let si_guard = sin_i_held(el.i_rad.sin());
    let i_dot = -h_dot.z / si_guard;
    let raan_dot = (h_hat.x * h_dot.y - h_hat.y * h_dot.x) / (si_guard * si_guard);
    // nodal components: d(e·n̂)/dt = ė·n̂ + e·dn̂/dt, the node line turning at Ω̇ about z
    let n_dot = crate::Vector3::new(-n_hat.y, n_hat.x, 0.0) * raan_dot;
    let q_dot = h_dot.cross(&n_hat) + h_hat.cross(&n_dot);
    [
        e_dot.dot(&n_hat) + ev.dot(&n_dot),
        e_dot.dot(&q_hat) + ev.dot(&q_dot),
        i_dot,
        raan_dot,
    ]
}

/// The Moon's and the Sun's positions (frame F) at `epoch`, with the Sun's mean-of-date frame
/// fixed by `dcm_gcrf_mod` (see [`crate::dynamics::forces::ThirdBodyForce`]).
pub fn third_bodies_f(
    dcm_gcrf_f: &Matrix3,
    dcm_gcrf_mod: &Matrix3,
    epoch: &Epoch,
) -> [(crate::Vector3, f64); 2] {
    use crate::environment::moon::{moon_position_gcrf_m, MU_MOON_M3_S2, MU_SUN_M3_S2};
    let to_f = dcm_gcrf_f.transpose();
    let sun = dcm_gcrf_mod * crate::environment::sun::sun_position_mod_m(epoch);
    [
        (to_f * moon_position_gcrf_m(epoch), MU_MOON_M3_S2),
        (to_f * sun, MU_SUN_M3_S2),
    ]
}

/// Spacing of the Earth-orientation nodes of the averaged propagator (s).
pub const SLOW_FRAME_SPACING_S: f64 = 10.0 * DAY_S;

/// ITRF <- GCRF for steps of days: the full rotation at nodes [`SLOW_FRAME_SPACING_S`] apart,
/// turned in between by the Earth rotation angle's change. Precession–nutation and polar motion
/// are then held for up to 10 days (< 3e-6 rad, under 20 m at the orbit: nothing for a density),
/// where the cached frame of the numerical propagator would evaluate two nutation nodes at
/// every averaged evaluation.
///
/// The nodes lie at fixed instants (multiples of the spacing in TAI seconds since J2000), so their
/// values depend on nothing else: they are kept in a process-wide table ([`slow_frame_node`]) that
/// every prediction shares (the stages of one adaptive step of weeks straddle several nodes, and
/// the runs of a campaign visit the same ones), besides the node the frame last used.
#[derive(Clone, Debug)]
pub struct SlowFrame {
    node: Option<(i64, Matrix3, f64)>,
}

/// Most nodes kept by [`slow_frame_node`] (10 days apart: 2700 years; under 10 MB).
const SLOW_FRAME_NODES_MAX: usize = 100_000;

/// The rotation ITRF <- GCRF and the Earth rotation angle at node `k` (TAI k·spacing after J2000),
/// computed once per process (IAU 2000B nutation).
fn slow_frame_node(k: i64) -> (Matrix3, f64) {
    use std::collections::HashMap;
    use std::sync::{Mutex, OnceLock};
    static NODES: OnceLock<Mutex<HashMap<i64, (Matrix3, f64)>>> = OnceLock::new();
    let table = NODES.get_or_init(|| Mutex::new(HashMap::new()));
    if let Ok(nodes) = table.lock() {
        if let Some(v) = nodes.get(&k) {
            return *v;
        }
    }
    let e0 = Epoch::from_tai_seconds_j2000(k as f64 * SLOW_FRAME_SPACING_S);
    let values = EarthOrientation::shipped().at_mjd_utc(e0.mjd_utc());
    let era = SlowFrame::era(&e0, values.ut1_minus_utc_s);
    // W R3(ERA) Q with the IAU 2000B nutation (77 terms, within 1 mas of 2006/2000A: 5e-9 rad,
    // nothing beside the 3e-6 rad of holding the node), a twentieth of the cost of the full series
    let (tt1, tt2) = e0.jd(TimeScale::Tt);
    let (x, y, s) = sofars::pnp::xys00b(tt1, tt2);
    let rc2i = sofars::pnp::c2ixys(x, y, s);
    let rpom = sofars::pnp::pom00(values.xp_rad, values.yp_rad, sofars::pnp::sp00(tt1, tt2));
    let a = sofars::pnp::c2tcio(&rc2i, era, &rpom);
    let m = Matrix3::new(
        a[0][0], a[0][1], a[0][2], a[1][0], a[1][1], a[1][2], a[2][0], a[2][1], a[2][2],
    );
    if let Ok(mut nodes) = table.lock() {
        if nodes.len() < SLOW_FRAME_NODES_MAX {
            nodes.insert(k, (m, era));
        }
    }
    (m, era)
}

impl SlowFrame {
    pub fn new() -> SlowFrame {
        SlowFrame { node: None }
    }

    fn era(epoch: &Epoch, dut1_s: f64) -> f64 {
        let (u1, u2) = epoch.jd(TimeScale::Utc);
        sofars::erst::era00(u1, u2 + dut1_s / DAY_S)
    }

    /// ITRF <- GCRF at `epoch`.
    pub fn dcm_itrf_gcrf(&mut self, epoch: &Epoch) -> Matrix3 {
        let t = epoch.tai_seconds_j2000();
        let k = (t / SLOW_FRAME_SPACING_S).floor() as i64;
        let eop = EarthOrientation::shipped();
        let (m0, era0) = match self.node {
            Some((held, m, era)) if held == k => (m, era),
            _ => {
                let (m, era) = slow_frame_node(k);
                self.node = Some((k, m, era));
                (m, era)
            }
        };
        let dut1 = eop.at_mjd_utc(epoch.mjd_utc()).ut1_minus_utc_s;
        let (s, c) = (Self::era(epoch, dut1) - era0).sin_cos();
        let mut out = m0;
        for j in 0..3 {
            out[(0, j)] = c * m0[(0, j)] + s * m0[(1, j)];
            out[(1, j)] = -s * m0[(0, j)] + c * m0[(1, j)];
        }
        out
    }
}

impl Default for SlowFrame {
    fn default() -> Self {
        SlowFrame::new()
    }
}

/// The averaged system.
pub struct AveragedDynamics {
    pub epoch0: Epoch,
    pub atmosphere: Arc<dyn Atmosphere>,
    pub space_weather: Arc<dyn SpaceWeather>,
    pub frame: SlowFrame,
    /// GCRF <- F (the frame of the mean elements).
    pub dcm_gcrf_f: Matrix3,
    /// Drag C_b as the force model uses it, C_d A / (2m), times the density scale.
    pub cb_m2_kg: f64,
    pub radial_offset: RadialOffset,
    /// Density evaluations made (for the benchmark).
    pub n_density_evals: usize,
    /// Node count override (tests of the quadrature).
    pub nodes: Option<usize>,
    /// The current nodes (empty: built on first use).
    pub ring: Vec<RingNode>,
    /// The Moon's and the Sun's secular rates ([`third_body_rates`]), with the GCRF ← mean of
    /// date rotation of the start for the Sun; None: off.
    pub third_bodies: Option<Matrix3>,
}

/// One quadrature node: its eccentric anomaly (sin E, cos E) and its place in the Earth's day,
/// a time offset `dt_s` within one solar day with the Earth turned on by the matching angle
/// (cos, sin) (see [`lattice_step`]).
#[derive(Clone, Copy, Debug)]
pub struct RingNode {
    pub sin_e: f64,
    pub cos_e: f64,
    pub dt_s: f64,
    pub cos_turn: f64,
    pub sin_turn: f64,
}

/// The step g of the rank-1 lattice of N nodes on the torus (eccentric anomaly E, Earth rotation
/// angle λ): node j at E_j = 2π(j + ½)/N, λ_j = 2π (j g mod N)/N. The rule integrates a harmonic
/// e^{i(pE + qλ)} exactly unless p + q g ≡ 0 (mod N): the ring at fixed λ (q = 0) keeps the
/// trapezoidal rule's exactness for |p| < N, and a harmonic of the Earth's rotation (q ≠ 0, the
/// daily wave of the ring's density from NRLMSISE-00's terms in longitude and UT) is aliased only
/// with the harmonic p ≡ −q g of E. g minimises the aliased amplitude as measured for LEO rings
/// (examples/ring_spectrum.rs): |c(p, q)| falls about e-fold per 1.5 in |p| and tenfold per
/// order q, so g keeps |q g mod N| large for q = 1 first, then q = 2, 3.
pub fn lattice_step(n: usize) -> usize {
    let dist = |x: usize| {
        let r = x % n;
        r.min(n - r) as f64
    };
    let cost = |g: usize| -> f64 {
        (1..=3)
            .map(|q| 10f64.powi(1 - q as i32) * (-dist(q * g) / 1.5).exp())
            .sum()
    };
    (1..n.max(2))
        .min_by(|&a, &b| cost(a).total_cmp(&cost(b)))
        .unwrap_or(1)
}

/// The nodes of an N-point ring (see [`lattice_step`]).
pub fn ring_nodes(n: usize) -> Vec<RingNode> {
    let g = lattice_step(n);
    (0..n)
        .map(|j| {
            let (sin_e, cos_e) = (std::f64::consts::TAU * (j as f64 + 0.5) / n as f64).sin_cos();
            // centred on the ring's instant: offsets in [−½, ½) day
            let frac = ((j * g) % n) as f64 / n as f64;
            let frac = if frac >= 0.5 { frac - 1.0 } else { frac };
            let (sin_turn, cos_turn) = (std::f64::consts::TAU * frac).sin_cos();
            RingNode {
                sin_e,
                cos_e,
                dt_s: frac * DAY_S,
                cos_turn,
                sin_turn,
            }
        })
        .collect()
}

impl AveragedDynamics {
    /// The averaged rates d[a, e_x, e_y, i, Ω]/dt (SI) at time `t` (s since the epoch).
    pub fn rates(&mut self, t: f64, el: &MeanElements) -> [f64; 5] {
        let (mut r, argp_dot) = self.rates_but_turning(t, el);
        r[1] -= el.ey * argp_dot;
        r[2] += el.ex * argp_dot;
        r
    }

    /// The rates d[a, e_x, e_y]/dt, di/dt, dΩ/dt (in that order) of drag, J3 and (dΩ/dt) J2,
    /// and apart from them the J2 rate of the argument of perigee dω/dt, which turns (e_x, e_y).
    pub fn rates_but_turning(&mut self, t: f64, el: &MeanElements) -> ([f64; 5], f64) {
        let mu = MU_EARTH_M3_S2;
        let a = el.a_m;
        let e = el.e();
        if !(a.is_finite() && a > 0.0 && e < 1.0) {
            return ([0.0; 5], 0.0);
        }
        let n = (mu / (a * a * a)).sqrt();
        let p = a * (1.0 - e * e);
        let h = (mu * p).sqrt();
        let (raan_dot, argp_dot) = j2_secular_rates(a, e, el.i_rad);
        let j3 = j3_long_period_rates(el);
        let mut rates = [0.0, j3[0], j3[1], j3[2], raan_dot + j3[3]];
        let epoch = self.epoch0.plus_seconds(t);
        if let Some(dcm_gcrf_mod) = &self.third_bodies {
            for (s_f, mu3) in third_bodies_f(&self.dcm_gcrf_f, dcm_gcrf_mod, &epoch) {
                let tb = third_body_rates(el, &s_f, mu3);
                for k in 0..4 {
                    rates[k + 1] += tb[k];
                }
            }
        }
        if self.cb_m2_kg <= 0.0 {
            return (rates, argp_dot);
        }
        let dcm_itrf_gcrf = self.frame.dcm_itrf_gcrf(&epoch);
        let pole = pole_gcrf(&dcm_itrf_gcrf);
        let omega = pole * OMEGA_EARTH_RAD_S;
        let sw = self.space_weather.at(&epoch);
        let (n_hat, q_hat, h_hat) = el.plane();
        // perifocal axes: P toward perigee, Q 90° ahead
        let (s_w, c_w) = if e > 0.0 {
            (el.ey / e, el.ex / e)
        } else {
            (0.0, 1.0)
        };
        let p_hat = n_hat * c_w + q_hat * s_w;
        let qq_hat = q_hat * c_w - n_hat * s_w;
        let b = (1.0 - e * e).sqrt();
        let nodes = self.nodes.unwrap_or_else(|| node_count(a, e)).max(4);
        if self.ring.len() != nodes {
            self.ring = ring_nodes(nodes);
        }
        // GCRF and ITRF images of the perifocal axes and of the orbit normal
        let (p_g, q_g, h_g) = (
            self.dcm_gcrf_f * p_hat,
            self.dcm_gcrf_f * qq_hat,
            self.dcm_gcrf_f * h_hat,
        );
        let (n_g, qn_g) = (self.dcm_gcrf_f * n_hat, self.dcm_gcrf_f * q_hat);
        let mut acc = [0.0; 4];
        let mut wsum = 0.0;
        for node in &self.ring {
            let (se, ce) = (node.sin_e, node.cos_e);
            let weight = 1.0 - e * ce;
            // position and velocity on the ring (GCRF)
            let r_g = p_g * (a * (ce - e)) + q_g * (a * b * se);
            let speed = n * a / weight;
            let v_g = (p_g * (-se) + q_g * (b * ce)) * speed;
            let r_ring = a * weight;
            let (xn, yn) = (r_g.dot(&n_g), r_g.dot(&qn_g));
            let (cu, su) = (xn / r_ring, yn / r_ring);
            let offset = self
                .radial_offset
                .at_cos_sin_2u(cu * cu - su * su, 2.0 * su * cu, a);
            let r_true = r_g * (1.0 + offset / r_ring);
            let alt = geodetic_altitude_m(&r_true, &pole);
            // the node's place in the Earth's day: the Earth turned on by 2π dt/day and the UT on by
            // dt (the local solar time, the latitude and the height stay those of the ring)
            let x = dcm_itrf_gcrf * r_true;
            let (c, s) = (node.cos_turn, node.sin_turn);
            let x_turned = crate::Vector3::new(c * x.x + s * x.y, -s * x.x + c * x.y, x.z);
            let rho =
                self.atmosphere
                    .density_kg_m3(&epoch.plus_seconds(node.dt_s), &x_turned, alt, &sw);
            self.n_density_evals += 1;
            wsum += weight;
            if rho <= 0.0 {
                continue;
            }
            let v_rel = v_g - omega.cross(&r_true);
            let acc_g = v_rel * (-self.cb_m2_kg * rho * v_rel.norm());
            let r_hat = r_g / r_ring;
            let s_hat = h_g.cross(&r_hat);
            let (rr, ss, ww) = (acc_g.dot(&r_hat), acc_g.dot(&s_hat), acc_g.dot(&h_g));
            let e_sin_nu = el.ex * su - el.ey * cu;
            acc[0] += weight * (2.0 * a * a / h) * (e_sin_nu * rr + p / r_ring * ss);
            acc[1] += weight * (p * su * rr + ((p + r_ring) * cu + r_ring * el.ex) * ss) / h;
            acc[2] += weight * (-p * cu * rr + ((p + r_ring) * su + r_ring * el.ey) * ss) / h;
            acc[3] += weight * r_ring * cu * ww / h;
        }
        if wsum > 0.0 {
            for (rate, sum) in rates.iter_mut().zip(acc) {
                *rate += sum / wsum;
            }
        }
        (rates, argp_dot)
    }
}

impl OdeSystem<AVERAGED_DIM> for AveragedDynamics {
    fn derivative(&mut self, t: f64, y: &AveragedState) -> AveragedState {
        let el = from_state(y);
        let (r, argp_dot) = self.rates_but_turning(t, &el);
        // d/dt of e − e_f less J2's turning of it (which θ carries): the drag and J3 rates, J2's
        // turning of e_f itself (i ω̇ e_f = (−ω̇ e_f, 0), which cancels J3's push to O(e²)), and
        // the drift of e_f with a and i
        // (the value of frozen_eccentricity, in the order of operations the decays were validated with)
        let e_f = FROZEN_SCALE_M * el.i_rad.sin() / el.a_m;
        let e_f_dot = frozen_eccentricity_rate(el.a_m, el.i_rad, r[0], r[3]);
        let (gx, gy) = (r[1] - argp_dot * e_f, r[2] - e_f_dot);
        // turned into the frame of (ξ, η)
        let (s, c) = (y[5] / STATE_SCALE[5]).sin_cos();
        let turned = [
            r[0],
            c * gx + s * gy,
            -s * gx + c * gy,
            r[3],
            r[4],
            argp_dot,
        ];
        AveragedState::from_fn(|k, _| turned[k] * STATE_SCALE[k])
    }
}

/// The mean apogee radius falling to a level (the hand-over to the numerical propagator), or
/// the mean perigee radius falling to another.
pub struct HandoverEvent {
    pub radius_m: f64,
    pub perigee: bool,
}

impl crate::integrate::Event<AVERAGED_DIM> for HandoverEvent {
    fn value(&mut self, _t: f64, y: &AveragedState) -> f64 {
        let el = from_state(y);
        let r = if self.perigee {
            el.perigee_radius_m()
        } else {
            el.apogee_radius_m()
        };
        r - self.radius_m
    }
    fn direction(&self) -> crate::integrate::Direction {
        crate::integrate::Direction::Falling
    }
    fn terminal(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::atmosphere::Nrlmsise00;
    use crate::environment::space_weather::{Interpolation, TableSpaceWeather};
    use proptest::prelude::*;

    fn dynamics(cb: f64) -> AveragedDynamics {
        AveragedDynamics {
            epoch0: Epoch::from_iso("2019-06-01T00:00:00Z").unwrap(),
            atmosphere: Arc::new(Nrlmsise00::new().with_continuous_doy(true)),
            space_weather: Arc::new(TableSpaceWeather::shipped(Interpolation::Cubic, false)),
            frame: SlowFrame::new(),
            dcm_gcrf_f: Matrix3::identity(),
            cb_m2_kg: cb,
            radial_offset: RadialOffset::default(),
            n_density_evals: 0,
            nodes: None,
            ring: Vec::new(),
            third_bodies: None,
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Drag alone never raises the mean semi-major axis (the orbit's energy): da/dt ≤ 0, and
        /// without drag a, e and i have no secular rate.
        #[test]
        fn drag_never_raises_the_semi_major_axis(
            alt_km in 150.0..900.0f64, e in 0.0..0.05f64, w in 0.0..std::f64::consts::TAU, i in 0.0..3.1f64,
            raan in 0.0..std::f64::consts::TAU, t_days in 0.0..3000.0f64, cb in 1e-4..0.1f64,
        ) {
            let a = R_EARTH_EQ_M + alt_km * 1e3;
            prop_assume!(a * (1.0 - e) > R_EARTH_EQ_M + 100e3);
            let el = MeanElements { a_m: a, ex: e * w.cos(), ey: e * w.sin(), i_rad: i, raan_rad: raan };
            let mut d = dynamics(cb);
            let r = d.rates(t_days * 86_400.0, &el);
            prop_assert!(r.iter().all(|x| x.is_finite()));
            prop_assert!(r[0] <= 0.0, "da/dt = {}", r[0]);
            let mut free = dynamics(0.0);
            let r0 = free.rates(t_days * 86_400.0, &el);
            let j3 = j3_long_period_rates(&el);
            prop_assert!(r0[0] == 0.0 && r0[3] == j3[2]);
            // J2 turns the eccentricity vector without changing its length; J3 alone changes it
            prop_assert!((el.ex * (r0[1] - j3[0]) + el.ey * (r0[2] - j3[1])).abs() < 1e-18);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(32))]
        /// The turned state is a change of variables: it gives back the elements, and its
        /// derivative, turned back, is the rate of the elements in the fixed frame.
        #[test]
        fn the_turned_state_gives_back_the_elements_and_their_rates(
            alt_km in 200.0..900.0f64, e in 0.0..0.05f64, w in 0.0..std::f64::consts::TAU,
            i in 0.0..3.1f64, raan in 0.0..std::f64::consts::TAU, theta in -300.0..300.0f64,
            t_days in 0.0..3000.0f64,
        ) {
            let a = R_EARTH_EQ_M + alt_km * 1e3;
            prop_assume!(a * (1.0 - e) > R_EARTH_EQ_M + 150e3);
            let el = MeanElements { a_m: a, ex: e * w.cos(), ey: e * w.sin(), i_rad: i, raan_rad: raan };
            let y = to_state_turned(&el, theta);
            let back = from_state(&y);
            prop_assert!((back.a_m - el.a_m).abs() < 1e-6);
            prop_assert!((back.ex - el.ex).abs() < 1e-14 && (back.ey - el.ey).abs() < 1e-14);
            prop_assert!((back.i_rad - el.i_rad).abs() < 1e-15 && (back.raan_rad - el.raan_rad).abs() < 1e-14);
            let mut d = dynamics(0.01);
            let fixed = d.rates(t_days * 86_400.0, &el);
            let dy = d.derivative(t_days * 86_400.0, &y);
            let (xi_dot, eta_dot) = (dy[1] / STATE_SCALE[1], dy[2] / STATE_SCALE[2]);
            let theta_dot = dy[5] / STATE_SCALE[5];
            let (xi, eta) = (y[1] / STATE_SCALE[1], y[2] / STATE_SCALE[2]);
            let (s, c) = theta.sin_cos();
            // e_x + i e_y = i e_f(a, i) + (ξ + i η) e^{iθ}: its derivative by the product rule
            let e_f_dot = frozen_eccentricity_rate(a, i, fixed[0], fixed[3]);
            let ex_dot = c * xi_dot - s * eta_dot - theta_dot * (s * xi + c * eta);
            let ey_dot = s * xi_dot + c * eta_dot + theta_dot * (c * xi - s * eta) + e_f_dot;
            let scale = fixed[1].abs().max(fixed[2].abs()).max(1e-16);
            prop_assert!((ex_dot - fixed[1]).abs() < 1e-9 * scale, "{ex_dot:e} {:e}", fixed[1]);
            prop_assert!((ey_dot - fixed[2]).abs() < 1e-9 * scale, "{ey_dot:e} {:e}", fixed[2]);
            prop_assert!((dy[0] / STATE_SCALE[0] - fixed[0]).abs() <= 1e-12 * fixed[0].abs());
            prop_assert!((dy[4] / STATE_SCALE[4] - fixed[4]).abs() <= 1e-12 * fixed[4].abs());
        }
    }

    #[test]
    fn the_quadrature_has_converged_at_the_default_node_count() {
        // the drag rate of a with the default nodes against 4× as many (e = 0 to 0.05): the
        // lattice aims at the rate averaged over the Earth's day, so its aliased remainder is a
        // daily wave: the day's mean within 2e-3, every instant within 1.5e-2
        for (alt_km, e) in [(400.0, 0.0), (450.0, 0.01), (640.0, 0.008), (700.0, 0.05)] {
            let a = R_EARTH_EQ_M + alt_km * 1e3;
            let el = MeanElements {
                a_m: a,
                ex: e,
                ey: 0.0,
                i_rad: 0.9,
                raan_rad: 0.3,
            };
            let n = node_count(a, e);
            let mut coarse = dynamics(0.01);
            let mut fine = dynamics(0.01);
            fine.nodes = Some(4 * n);
            let (mut sum_c, mut sum_f) = (0.0, 0.0);
            for k in 0..24 {
                let t = 1e6 + k as f64 * 3600.0;
                let (c, f) = (coarse.rates(t, &el)[0], fine.rates(t, &el)[0]);
                assert!(
                    (c / f - 1.0).abs() < 1.5e-2,
                    "{alt_km} km, e {e}, hour {k}: {n} nodes {c:e}, {} nodes {f:e}",
                    4 * n
                );
                sum_c += c;
                sum_f += f;
            }
            let rel = (sum_c / sum_f - 1.0).abs();
            assert!(
                rel < 2e-3,
                "{alt_km} km, e {e}: day means {n} nodes against {}: {rel:e}",
                4 * n
            );
        }
    }

    #[test]
    fn the_lattice_averages_the_daily_wave() {
        // the ring at one Earth orientation (every node at the ring's instant) varies through
        // the day with NRLMSISE-00's longitude and UT terms; the lattice's rate varies less
        let a = R_EARTH_EQ_M + 630e3;
        let el = MeanElements {
            a_m: a,
            ex: 0.009,
            ey: 0.0,
            i_rad: 97.8f64.to_radians(),
            raan_rad: 0.5,
        };
        let range = |d: &mut AveragedDynamics| {
            let v: Vec<f64> = (0..24)
                .map(|k| d.rates(1e6 + k as f64 * 3600.0, &el)[0])
                .collect();
            let (lo, hi) = v
                .iter()
                .fold((f64::MAX, f64::MIN), |(l, h), x| (l.min(*x), h.max(*x)));
            (hi - lo) / (v.iter().sum::<f64>() / 24.0).abs()
        };
        let n = node_count(a, 0.009);
        // constant indices: the day's variation is the Earth's rotation alone
        let constant = || {
            let mut d = dynamics(0.01);
            d.space_weather = Arc::new(crate::environment::space_weather::ConstantSpaceWeather(
                crate::environment::space_weather::SpaceWeatherAt {
                    f107: 150.0,
                    f107a: 150.0,
                    ap_daily: 15.0,
                    ap_history: None,
                },
            ));
            d
        };
        let mut lattice = constant();
        let mut plain = constant();
        plain.nodes = Some(n);
        plain.ring = ring_nodes(n)
            .into_iter()
            .map(|node| RingNode {
                dt_s: 0.0,
                cos_turn: 1.0,
                sin_turn: 0.0,
                ..node
            })
            .collect();
        let (wave_lattice, wave_plain) = (range(&mut lattice), range(&mut plain));
        assert!(
            wave_lattice < 0.5 * wave_plain,
            "daily range {wave_lattice:e} with the lattice, {wave_plain:e} without"
        );
    }

    #[test]
    fn shared_nodes_give_the_same_rotation_in_any_order() {
        // the process-wide nodes: a frame that visits other nodes in between (as a step's stages
        // and other predictions do) returns bit-identical rotations
        let e0 = Epoch::from_iso("2031-07-08T09:10:11Z").unwrap();
        let times: Vec<Epoch> = (0..12)
            .map(|k| e0.plus_seconds(k as f64 * 3.7 * DAY_S))
            .collect();
        let mut first = SlowFrame::new();
        let forward: Vec<Matrix3> = times.iter().map(|e| first.dcm_itrf_gcrf(e)).collect();
        let mut second = SlowFrame::new();
        for (k, e) in times.iter().enumerate().rev() {
            assert_eq!(second.dcm_itrf_gcrf(e), forward[k]);
            assert_eq!(second.dcm_itrf_gcrf(&times[0]), forward[0]);
        }
    }

    #[test]
    fn the_slow_frame_follows_the_full_rotation() {
        let e0 = Epoch::from_iso("2021-02-03T04:05:06Z").unwrap();
        let mut slow = SlowFrame::new();
        let mut worst: f64 = 0.0;
        for k in 0..200 {
            let e = e0.plus_seconds(k as f64 * 4321.7);
            let full = crate::frames::dcm_itrf_gcrf(&e, Some(EarthOrientation::shipped()));
            let angle = crate::frames::rotation_angle_between(&slow.dcm_itrf_gcrf(&e), &full);
            worst = worst.max(angle);
        }
        assert!(worst < 5e-6, "{worst:e} rad");
    }
}
