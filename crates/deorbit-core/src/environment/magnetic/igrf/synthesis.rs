//! Cartesian synthesis of an internal spherical-harmonic field.
//!
//! With `V_nm = (a/r)^(n+1) P_nm(sin φ) cos mλ` and `W_nm = (a/r)^(n+1) P_nm(sin φ) sin mλ`
//! (unnormalised associated Legendre functions without the Condon–Shortley phase), the potential
//! is `Φ = a Σ (C_nm V_nm + S_nm W_nm)` where `C_nm = g_nm k_nm`, `S_nm = h_nm k_nm`, and
//! `k_nm = sqrt(2 (n−m)!/(n+m)!)` for m > 0 (1 for m = 0) converts Schmidt semi-normalised
//! coefficients to unnormalised ones. `V_nm`, `W_nm` obey recursions in the Cartesian
//! coordinates alone, and so does the gradient (the same identities that give the gravity
//! acceleration in Montenbruck & Gill, *Satellite Orbits*, §3.2.4), so `B = −∇Φ` needs neither
//! trigonometric functions nor a pole special case.

use super::coeffs::{GaussSet, N_MAX};
use crate::Vector3;

const NV: usize = N_MAX + 2;

/// Recursion constants `(2n−1)/(n−m)` and `(n+m−1)/(n−m)` for n >= m + 2, evaluated at compile
/// time so that a synthesis has no division.
const RECURSION: ([[f64; NV]; NV], [[f64; NV]; NV]) = {
    let mut a = [[0.0; NV]; NV];
    let mut b = [[0.0; NV]; NV];
    let mut n = 2;
    while n < NV {
        let mut m = 0;
        while m + 2 <= n {
            a[n][m] = (2 * n - 1) as f64 / (n - m) as f64;
            b[n][m] = (n + m - 1) as f64 / (n - m) as f64;
            m += 1;
        }
        n += 1;
    }
    (a, b)
};

/// Per-(n, m) multipliers of the gradient sums, with the sign of B = −∇Φ folded in:
/// `a = (C, S)/2` (terms in V,W_{n+1,m+1}), `b = −(n−m+2)(n−m+1)/2 · (C, S)` (in V,W_{n+1,m−1}),
/// `z = (n−m+1) (C, S)` (in V,W_{n+1,m}); for m = 0 the `a` pair is `(C, 0)` and `b` is unused.
#[derive(Clone, Copy, Debug, Default)]
struct Term {
    ca: f64,
    sa: f64,
    cb: f64,
    sb: f64,
    cz: f64,
    sz: f64,
}

/// Unnormalised coefficients, ready for [`Synthesis::field`].
#[derive(Clone, Copy, Debug)]
pub struct Synthesis {
    terms: [[Term; N_MAX + 1]; N_MAX + 1],
}

fn schmidt_to_unnormalised(n: usize, m: usize) -> f64 {
    if m == 0 {
        return 1.0;
    }
    // (n−m)!/(n+m)! = 1 / ((n−m+1)(n−m+2)…(n+m))
    let mut ratio = 1.0;
    for k in (n - m + 1)..=(n + m) {
        ratio /= k as f64;
    }
    (2.0 * ratio).sqrt()
}

impl Synthesis {
    // n and m are the degree and order of the formulas, not just indices.
    #[allow(clippy::needless_range_loop)]
    pub fn new(gauss: &GaussSet) -> Synthesis {
        let mut terms = [[Term::default(); N_MAX + 1]; N_MAX + 1];
        for n in 1..=N_MAX {
            for m in 0..=n {
                let k = schmidt_to_unnormalised(n, m);
                let (c, s) = (gauss.g[n][m] * k, gauss.h[n][m] * k);
                let half = if m == 0 { 1.0 } else { 0.5 };
                let f = half * ((n - m + 2) * (n - m + 1)) as f64;
                let z = (n - m + 1) as f64;
                terms[n][m] = Term {
                    ca: half * c,
                    sa: half * s,
                    cb: -f * c,
                    sb: -f * s,
                    cz: z * c,
                    sz: z * s,
                };
            }
        }
        Synthesis { terms }
    }

    /// Field (nT) at Cartesian coordinates in units of the reference radius (not at the origin).
    #[inline]
    pub fn field(&self, x: f64, y: f64, z: f64) -> Vector3 {
        let r2 = x * x + y * y + z * z;
        let rho = 1.0 / r2;
        let (x0, y0, z0) = (x * rho, y * rho, z * rho);
        let mut v = [[0.0f64; NV]; NV];
        let mut w = [[0.0f64; NV]; NV];
        v[0][0] = rho.sqrt();
        for m in 0..NV {
            if m > 0 {
                let f = (2 * m - 1) as f64;
                let (vp, wp) = (v[m - 1][m - 1], w[m - 1][m - 1]);
                v[m][m] = f * (x0 * vp - y0 * wp);
                w[m][m] = f * (x0 * wp + y0 * vp);
            }
            if m + 1 < NV {
                let f = (2 * m + 1) as f64;
                v[m + 1][m] = f * z0 * v[m][m];
                w[m + 1][m] = f * z0 * w[m][m];
            }
            for n in (m + 2)..NV {
                let a = RECURSION.0[n][m] * z0;
                let b = RECURSION.1[n][m] * rho;
                v[n][m] = a * v[n - 1][m] - b * v[n - 2][m];
                w[n][m] = a * w[n - 1][m] - b * w[n - 2][m];
            }
        }
        let (mut bx, mut by, mut bz) = (0.0, 0.0, 0.0);
        for n in 1..=N_MAX {
            let (vn, wn, tn) = (&v[n + 1], &w[n + 1], &self.terms[n]);
            let t = &tn[0];
            bx += t.ca * vn[1];
            by += t.ca * wn[1];
            bz += t.cz * vn[0];
            for m in 1..=n {
                let t = &tn[m];
                bx += t.ca * vn[m + 1] + t.sa * wn[m + 1] + t.cb * vn[m - 1] + t.sb * wn[m - 1];
                by += t.ca * wn[m + 1] - t.sa * vn[m + 1] - t.cb * wn[m - 1] + t.sb * vn[m - 1];
                bz += t.cz * vn[m] + t.sz * wn[m];
            }
        }
        Vector3::new(bx, by, bz)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Axial dipole g10: B at the equator (x = 1) is −g10 ẑ (north for g10 < 0), at the pole 2 g10 ẑ.
    #[test]
    fn axial_dipole_limits() {
        let mut gs = GaussSet::ZERO;
        gs.g[1][0] = -30000.0;
        let s = Synthesis::new(&gs);
        let b = s.field(1.0, 0.0, 0.0);
        assert!((b - Vector3::new(0.0, 0.0, 30000.0)).norm() < 1e-9);
        let b = s.field(0.0, 0.0, 2.0);
        assert!((b - Vector3::new(0.0, 0.0, -60000.0 / 8.0)).norm() < 1e-9);
    }

    /// The field is minus the gradient of the potential: compare with finite differences of a
    /// direct (trigonometric) evaluation of Φ for a random-ish full coefficient set.
    #[test]
    fn gradient_matches_finite_difference_of_potential() {
        let mut gs = GaussSet::ZERO;
        for n in 1..=N_MAX {
            for m in 0..=n {
                gs.g[n][m] = ((n * 7 + m * 3) % 11) as f64 - 5.0;
                gs.h[n][m] = if m == 0 {
                    0.0
                } else {
                    ((n * 5 + m * 13) % 7) as f64 - 3.0
                };
            }
        }
        let s = Synthesis::new(&gs);
        let pot = |x: f64, y: f64, z: f64| potential(&gs, x, y, z);
        for &(x, y, z) in &[(1.05, 0.2, -0.3), (0.1, -0.2, 1.1), (-0.7, 0.6, 0.5)] {
            let b = s.field(x, y, z);
            let h = 1e-5;
            let gx = (pot(x + h, y, z) - pot(x - h, y, z)) / (2.0 * h);
            let gy = (pot(x, y + h, z) - pot(x, y - h, z)) / (2.0 * h);
            let gz = (pot(x, y, z + h) - pot(x, y, z - h)) / (2.0 * h);
            let d = b + Vector3::new(gx, gy, gz);
            assert!(d.norm() < 1e-5 * b.norm().max(1.0), "{b} vs {gx} {gy} {gz}");
        }
    }

    /// Φ/a by the textbook formula with Schmidt functions from the standard recursion in θ.
    #[allow(clippy::needless_range_loop)]
    fn potential(gs: &GaussSet, x: f64, y: f64, z: f64) -> f64 {
        let r = (x * x + y * y + z * z).sqrt();
        let ct = z / r;
        let st = (1.0 - ct * ct).sqrt();
        let lon = y.atan2(x);
        // Unnormalised P_nm(cos θ) by the classical recursions, then Schmidt factor.
        let mut p = [[0.0f64; N_MAX + 1]; N_MAX + 1];
        p[0][0] = 1.0;
        for m in 0..=N_MAX {
            if m > 0 {
                p[m][m] = (2 * m - 1) as f64 * st * p[m - 1][m - 1];
            }
            for n in (m + 1)..=N_MAX {
                let prev2 = if n >= m + 2 { p[n - 2][m] } else { 0.0 };
                p[n][m] = ((2 * n - 1) as f64 * ct * p[n - 1][m] - (n + m - 1) as f64 * prev2)
                    / (n - m) as f64;
            }
        }
        let mut phi = 0.0;
        for n in 1..=N_MAX {
            for m in 0..=n {
                let k = schmidt_to_unnormalised(n, m);
                let (sm, cm) = (m as f64 * lon).sin_cos();
                phi += (1.0 / r).powi(n as i32 + 1)
                    * k
                    * p[n][m]
                    * (gs.g[n][m] * cm + gs.h[n][m] * sm);
            }
        }
        phi
    }
}
