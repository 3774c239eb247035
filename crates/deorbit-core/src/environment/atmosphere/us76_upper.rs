//! U.S. Standard Atmosphere 1976 above 86 km: kinetic-temperature profile and the number
//! densities of N2, O, O2, Ar, He (diffusion with eddy mixing and vertical flux terms, integrated
//! upwards from the 86 km values) and H (flux equation above 150 km, anchored at 500 km).
//!
//! Equations and constants: NOAA-S/T 76-1562 (1976), section 1.3; equation numbers are not
//! repeated here. Per species i with molecular weight M_i, thermal-diffusion factor α_i, molecular
//! diffusion coefficient D_i = a_i (T/273.15)^b_i / n and eddy coefficient K(Z):
//!
//! ```text
//! n_i(Z) = n_i(86) (T(86)/T(Z)) exp(−∫ f_i dZ),
//! f_i = g/(R* T) · (D_i M_i + K M)/(D_i + K) + α_i D_i/(D_i + K) · T'/T + v_i/(D_i + K)
//! ```
//!
//! with the flux term `v_i/(D_i+K) = Q_i (Z−U_i)² exp(−W_i (Z−U_i)³)` (+ a second term for O
//! below 97 km). N2 is hydrostatic with M = M0 below 100 km and M(N2) above. M, and the n in
//! D_i, are those of the species below i in the model's order (N2 for O and O2; N2+O+O2 for Ar and
//! He; all five for H), with M = M0 below 100 km, as the 1976 tables were computed.

/// Molecular weights, kg/kmol: N2, O, O2, Ar, He, H.
pub const M_SPECIES: [f64; 6] = [28.0134, 15.9994, 31.9988, 39.948, 4.0026, 1.00797];
/// Universal gas constant as adopted by US76, J/(kmol K).
pub const R_STAR: f64 = 8314.32;
/// Avogadro's number (US76), 1/kmol.
pub const N_AVOGADRO: f64 = 6.022169e26;
/// Boltzmann constant (US76), J/K.
pub const K_BOLTZMANN: f64 = 1.380622e-23;
/// Sea-level mean molecular weight, kg/kmol.
pub const M0: f64 = 28.9644;
/// g0 (m/s^2) and the radius r0 (km) of the US76 gravity law g = g0 (r0/(r0+Z))^2.
pub const G0: f64 = 9.80665;
pub const R0_KM: f64 = 6356.766;

const Z7: f64 = 86.0;
const T7: f64 = 186.8673;
const N86: [f64; 5] = [1.129794e20, 8.6e16, 3.030898e19, 1.3514e18, 7.58173e14];
const N_H_500: f64 = 8.0e10;
const ALPHA: [f64; 6] = [0.0, 0.0, 0.0, 0.0, -0.40, -0.25];
/// a_i (1/(m s)) and b_i of D_i for O, O2, Ar, He, H.
const DIFF_A: [f64; 5] = [6.986e20, 4.863e20, 4.487e20, 1.700e21, 3.305e21];
const DIFF_B: [f64; 5] = [0.750, 0.750, 0.870, 0.691, 0.500];
/// Flux-term coefficients for O, O2, Ar, He: Q (km^-3), U (km), W (km^-3).
const FLUX_Q: [f64; 4] = [-5.809644e-4, 1.366212e-4, 9.434079e-5, -2.457369e-4];
const FLUX_U: [f64; 4] = [56.90311, 86.0, 86.0, 86.0];
const FLUX_W: [f64; 4] = [2.706240e-5, 8.333333e-5, 8.333333e-5, 6.666667e-4];
const FLUX_O_Q2: f64 = -3.416248e-3;
const FLUX_O_U2: f64 = 97.0;
const FLUX_O_W2: f64 = 5.008765e-4;
/// Upward flux of H, 1/(m^2 s).
const PHI_H: f64 = 7.2e11;

// Every altitude where a coefficient or its derivative changes form (86, 91, 95, 97, 100,
// 110, 115, 120, 150, 500 km) is a whole kilometre, so grids that divide 1 km have nodes on all.

/// Kinetic temperature (K) and its gradient (K/km) at geometric altitude `z` (km, >= 86).
pub fn temperature(z: f64) -> (f64, f64) {
    if z < 91.0 {
        (T7, 0.0)
    } else if z < 110.0 {
        let (tc, a, a_km) = (263.1905, -76.3232, -19.9429);
        let x = (z - 91.0) / a_km;
        let root = (1.0 - x * x).max(0.0).sqrt();
        let dt = if root > 0.0 {
            -a * x / (a_km * root)
        } else {
            0.0
        };
        (tc + a * root, dt)
    } else if z < 120.0 {
        (240.0 + 12.0 * (z - 110.0), 12.0)
    } else {
        let (t10, tinf, lambda) = (360.0, 1000.0, 0.01875);
        let xi = (z - 120.0) * (R0_KM + 120.0) / (R0_KM + z);
        let e = (tinf - t10) * (-lambda * xi).exp();
        let dxi = ((R0_KM + 120.0) / (R0_KM + z)).powi(2);
        (tinf - e, lambda * dxi * e)
    }
}

fn gravity(z: f64) -> f64 {
    G0 * (R0_KM / (R0_KM + z)).powi(2)
}

fn eddy_m2_s(z: f64) -> f64 {
    if z < 95.0 {
        120.0
    } else if z < 115.0 {
        120.0 * (1.0 - 400.0 / (400.0 - (z - 95.0).powi(2))).exp()
    } else {
        0.0
    }
}

fn flux_term_per_km(species: usize, z: f64) -> f64 {
    let j = species - 1;
    let d = z - FLUX_U[j];
    let mut v = FLUX_Q[j] * d * d * (-FLUX_W[j] * d * d * d).exp();
    if species == 1 && z < FLUX_O_U2 {
        let d2 = FLUX_O_U2 - z;
        v += FLUX_O_Q2 * d2 * d2 * (-FLUX_O_W2 * d2 * d2 * d2).exp();
    }
    v
}

/// Number density of the diffusing background below `species` and its mean molecular weight.
fn background(species: usize, n: &[f64; 6], z: f64) -> (f64, f64) {
    let upto = match species {
        1 | 2 => 1,
        3 | 4 => 3,
        _ => 5,
    };
    let sum_n: f64 = n[..upto].iter().sum();
    let mean_m = if z < 100.0 {
        M0
    } else {
        n[..upto]
            .iter()
            .zip(M_SPECIES.iter())
            .map(|(a, b)| a * b)
            .sum::<f64>()
            / sum_n
    };
    (sum_n, mean_m)
}

/// Molecular diffusion coefficient (m^2/s) of species 1..=5 at temperature t in background n_bg.
fn diffusion_m2_s(species: usize, t: f64, n_bg: f64) -> f64 {
    DIFF_A[species - 1] * (t / 273.15).powf(DIFF_B[species - 1]) / n_bg
}

/// The integrands f_i (1/km) of N2..He at altitude z for number densities n.
fn f_heavy(z: f64, n: &[f64; 6]) -> [f64; 5] {
    let (t, dt) = temperature(z);
    let gk = gravity(z) * 1e3 / (R_STAR * t); // (1/km) per (kg/kmol)
    let k = eddy_m2_s(z);
    let mut f = [0.0; 5];
    f[0] = gk * if z < 100.0 { M0 } else { M_SPECIES[0] };
    for i in 1..5 {
        let mi = M_SPECIES[i];
        let base = if k > 0.0 {
            let (n_bg, mean_m) = background(i, n, z);
            let d = diffusion_m2_s(i, t, n_bg);
            gk * (d * mi + k * mean_m) / (d + k) + ALPHA[i] * d / (d + k) * dt / t
        } else {
            gk * mi + ALPHA[i] * dt / t
        };
        f[i] = base + flux_term_per_km(i, z);
    }
    f
}

fn densities_from(y: &[f64; 5], z: f64) -> [f64; 6] {
    let (t, _) = temperature(z);
    let mut n = [0.0; 6];
    for i in 0..5 {
        n[i] = N86[i] * (T7 / t) * (-y[i]).exp();
    }
    n
}

/// Which side of a breakpoint a quantity is evaluated on.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Side {
    Below,
    Above,
}

const EPS_KM: f64 = 1e-9;

/// One altitude of the solved profile: number densities (1/m^3) and their z-derivatives
/// (1/(m^3 km)) on each side of the node (they differ only on breakpoints).
#[derive(Clone, Copy, Debug)]
pub struct Node {
    pub z_km: f64,
    pub n: [f64; 6],
    pub dn_below: [f64; 6],
    pub dn_above: [f64; 6],
}

/// The solved upper-atmosphere profile at nodes every `node_step_km` from 86 to 1000 km,
/// integrated with classical RK4 at `fine_step_km` (which must divide `node_step_km`, and both
/// must divide 1 km so that every breakpoint is a node).
pub fn solve(node_step_km: f64, fine_step_km: f64) -> Vec<Node> {
    let per_node = (node_step_km / fine_step_km).round() as usize;
    let n_fine = ((1000.0 - Z7) / fine_step_km).round() as usize;
    let h = fine_step_km;
    let mut y = [0.0f64; 5];
    // H integrals (trapezoid on the fine grid): tau(z) = ∫150^z g M_H/(R* T) dz (dimensionless)
    // and J(z) = ∫150^z (phi/D_H)(T/T11)^(1+α) e^tau dz (1/m^3), T11 = T(500 km).
    let t11 = temperature(500.0).0;
    let mut tau = 0.0;
    let mut jint = 0.0;
    let mut prev: Option<(f64, f64)> = None; // (tau integrand, J integrand) at the previous point
    let mut raw: Vec<(f64, [f64; 6], f64, f64)> = Vec::new(); // (z, n without H, tau, J) at nodes
    for k in 0..=n_fine {
        let z = Z7 + k as f64 * h;
        let n = densities_from(&y, z);
        if z >= 150.0 - 1e-9 {
            let (t, _) = temperature(z);
            let n_bg: f64 = n[..5].iter().sum();
            let d_h = diffusion_m2_s(5, t, n_bg);
            let a_tau = gravity(z) * M_SPECIES[5] * 1e3 / (R_STAR * t);
            let a_j_base = PHI_H / d_h * (t / t11).powf(1.0 + ALPHA[5]) * 1e3;
            if let Some((pa, pj)) = prev {
                tau += 0.5 * h * (pa + a_tau);
                jint += 0.5 * h * (pj + a_j_base * tau.exp());
            }
            prev = Some((a_tau, a_j_base * tau.exp()));
        }
        if k % per_node == 0 {
            raw.push((z, n, tau, jint));
        }
        if k == n_fine {
            break;
        }
        // RK4 step [z, z+h]; stage points are kept strictly inside so that one-sided
        // coefficients at the breakpoints are the ones of this step's piece.
        let (za, zb) = (z + EPS_KM, z + h - EPS_KM);
        let rate = |zz: f64, yy: &[f64; 5]| f_heavy(zz, &densities_from(yy, zz));
        let k1 = rate(za, &y);
        let y2: [f64; 5] = std::array::from_fn(|i| y[i] + 0.5 * h * k1[i]);
        let k2 = rate(z + 0.5 * h, &y2);
        let y3: [f64; 5] = std::array::from_fn(|i| y[i] + 0.5 * h * k2[i]);
        let k3 = rate(z + 0.5 * h, &y3);
        let y4: [f64; 5] = std::array::from_fn(|i| y[i] + h * k3[i]);
        let k4 = rate(zb, &y4);
        for i in 0..5 {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    let (tau500, j500) = raw
        .iter()
        .find(|r| (r.0 - 500.0).abs() < 1e-6)
        .map(|r| (r.2, r.3))
        .unwrap_or((0.0, 0.0));
    raw.into_iter()
        .map(|(z, mut n, tau_z, j_z)| {
            if z >= 150.0 - 1e-9 {
                let (t, _) = temperature(z);
                let p = (t11 / t).powf(1.0 + ALPHA[5]);
                n[5] = p * (N_H_500 * (tau500 - tau_z).exp() + (-tau_z).exp() * (j500 - j_z));
            }
            Node {
                z_km: z,
                n,
                dn_below: derivative(z, &n, Side::Below),
                dn_above: derivative(z, &n, Side::Above),
            }
        })
        .collect()
}

/// dn_i/dz (1/(m^3 km)) at a node, one-sided. H is absent below 150 km.
fn derivative(z: f64, n: &[f64; 6], side: Side) -> [f64; 6] {
    let ze = match side {
        Side::Below => (z - EPS_KM).max(Z7),
        Side::Above => (z + EPS_KM).min(1000.0),
    };
    let (t, dt) = temperature(ze);
    let f = f_heavy(ze, n);
    let mut d = [0.0; 6];
    for i in 0..5 {
        d[i] = n[i] * (-dt / t - f[i]);
    }
    if ze > 150.0 {
        let n_bg: f64 = n[..5].iter().sum();
        let d_h = diffusion_m2_s(5, t, n_bg);
        let gk = gravity(ze) * 1e3 / (R_STAR * t);
        d[5] = -PHI_H / d_h * 1e3 - n[5] * ((1.0 + ALPHA[5]) * dt / t + gk * M_SPECIES[5]);
    }
    d
}

/// Mass density (kg/m^3) of a set of number densities.
pub fn mass_density(n: &[f64; 6]) -> f64 {
    n.iter()
        .zip(M_SPECIES.iter())
        .map(|(a, b)| a * b)
        .sum::<f64>()
        / N_AVOGADRO
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temperature_profile_is_continuous_at_the_joins() {
        for z in [91.0, 110.0, 120.0] {
            let below = temperature(z - 1e-9).0;
            let above = temperature(z + 1e-9).0;
            assert!(
                (below - above).abs() < 1e-3,
                "T jumps at {z}: {below} vs {above}"
            );
        }
        assert!((temperature(110.0).0 - 240.0).abs() < 1e-3);
        assert!((temperature(120.0).0 - 360.0).abs() < 1e-9);
        assert!((temperature(500.0).0 - 999.2356).abs() < 1e-3);
        assert!((temperature(1000.0).0 - 1000.0).abs() < 0.01);
    }

    #[test]
    fn integration_has_converged() {
        let a = solve(1.0, 0.05);
        let b = solve(1.0, 0.025);
        for (x, y) in a.iter().zip(&b) {
            let (ra, rb) = (mass_density(&x.n), mass_density(&y.n));
            assert!(
                ((ra - rb) / rb).abs() < 1e-6,
                "at {} km: {ra} vs {rb}",
                x.z_km
            );
        }
    }
}
