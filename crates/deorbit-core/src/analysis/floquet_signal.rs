//! A real T-periodic scalar signal given by equally spaced samples over one period, evaluated by
//! trigonometric (band-limited Fourier) interpolation. Used for the periodic field magnitude
//! b_x(t) of the Floquet analysis (docs/models.md#p1-periodic-field-input).
//!
//! The coefficients come from a direct (FFT-free) discrete Fourier transform with exact twiddle
//! factors taken from a table indexed by `(j k) mod N`, so the O(N²) set-up is accurate to a few
//! ulps. Harmonics whose amplitude is below `1e-15` of the largest are dropped, which makes the
//! evaluation of a smooth signal (a dipole field along a circular orbit needs ~30 harmonics)
//! cheap. The interpolant reproduces the samples exactly (up to rounding) and is exact for any
//! trigonometric polynomial of degree < N/2.

use crate::error::{check_positive, invalid, Result};
use std::f64::consts::TAU;

/// Smallest and largest number of samples accepted.
pub const MIN_SAMPLES: usize = 8;
pub const MAX_SAMPLES: usize = 1 << 16;

/// Relative amplitude below which a harmonic is dropped.
const HARMONIC_CUTOFF: f64 = 1e-15;

/// A T-periodic real signal s(t) = c0 + Σ_k (a_k cos kωt + b_k sin kωt), ω = 2π/T.
#[derive(Clone, Debug, PartialEq)]
pub struct PeriodicSignal {
    period_s: f64,
    mean: f64,
    /// (a_k, b_k) for k = 1..=len.
    harmonics: Vec<(f64, f64)>,
    min_sample: f64,
    max_sample: f64,
}

impl PeriodicSignal {
    /// From `samples[j] = s(j T / N)`, j = 0..N (the point t = T is not repeated).
    pub fn from_samples(period_s: f64, samples: &[f64]) -> Result<PeriodicSignal> {
        check_positive("period_s", period_s)?;
        let n = samples.len();
        if !(MIN_SAMPLES..=MAX_SAMPLES).contains(&n) {
            return Err(invalid(
                "samples",
                format!("need between {MIN_SAMPLES} and {MAX_SAMPLES} samples, got {n}"),
            ));
        }
        if let Some(j) = samples.iter().position(|v| !v.is_finite()) {
            return Err(invalid("samples", format!("sample {j} is not finite")));
        }
        let (cos_tab, sin_tab): (Vec<f64>, Vec<f64>) = (0..n)
            .map(|m| {
                let th = TAU * m as f64 / n as f64;
                (th.cos(), th.sin())
            })
            .unzip();
        let nf = n as f64;
        let mean = samples.iter().sum::<f64>() / nf;
        let kmax = n / 2;
        let mut harmonics = Vec::with_capacity(kmax);
        for k in 1..=kmax {
            let (mut re, mut im) = (0.0, 0.0);
            for (j, &s) in samples.iter().enumerate() {
                let m = (j * k) % n;
                re += s * cos_tab[m];
                im += s * sin_tab[m];
            }
            // Nyquist term (even N): only the cosine part, counted once.
            let w = if 2 * k == n { 1.0 / nf } else { 2.0 / nf };
            let b_k = if 2 * k == n { 0.0 } else { w * im };
            harmonics.push((w * re, b_k));
        }
        let largest = harmonics
            .iter()
            .map(|(a, b)| a.hypot(*b))
            .fold(mean.abs(), f64::max);
        let keep = harmonics
            .iter()
            .rposition(|(a, b)| a.hypot(*b) > HARMONIC_CUTOFF * largest)
            .map_or(0, |p| p + 1);
        harmonics.truncate(keep);
        let min_sample = samples.iter().copied().fold(f64::INFINITY, f64::min);
        let max_sample = samples.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Ok(PeriodicSignal {
            period_s,
            mean,
            harmonics,
            min_sample,
            max_sample,
        })
    }

    /// Samples `f` at N equally spaced times over [0, T) and interpolates them.
    pub fn from_fn(
        period_s: f64,
        n_samples: usize,
        f: impl Fn(f64) -> f64,
    ) -> Result<PeriodicSignal> {
        check_positive("period_s", period_s)?;
        let samples: Vec<f64> = (0..n_samples)
            .map(|j| f(period_s * j as f64 / n_samples as f64))
            .collect();
        PeriodicSignal::from_samples(period_s, &samples)
    }

    /// A constant signal.
    pub fn constant(period_s: f64, value: f64) -> Result<PeriodicSignal> {
        PeriodicSignal::from_samples(period_s, &[value; MIN_SAMPLES])
    }

    /// The signal at time `t_s` (any real t; periodic).
    pub fn eval(&self, t_s: f64) -> f64 {
        let th = TAU * (t_s / self.period_s).rem_euclid(1.0);
        let (s1, c1) = th.sin_cos();
        // cos kθ, sin kθ by the rotation recurrence (error grows ~k ulp; k is small after the
        // cut-off, and re-seeding every 32 harmonics keeps it bounded).
        let (mut c, mut s) = (1.0, 0.0);
        let mut acc = self.mean;
        for (idx, &(a, b)) in self.harmonics.iter().enumerate() {
            let k = idx + 1;
            if k % 32 == 0 {
                let (sk, ck) = (k as f64 * th).sin_cos();
                c = ck;
                s = sk;
            } else {
                let c_next = c * c1 - s * s1;
                s = s * c1 + c * s1;
                c = c_next;
            }
            acc += a * c + b * s;
        }
        acc
    }

    /// The period, s.
    pub fn period_s(&self) -> f64 {
        self.period_s
    }
    /// The mean over one period (exact for the interpolant).
    pub fn mean(&self) -> f64 {
        self.mean
    }
    /// Number of harmonics kept after the cut-off.
    pub fn harmonics_kept(&self) -> usize {
        self.harmonics.len()
    }
    /// Smallest and largest input sample.
    pub fn sample_range(&self) -> (f64, f64) {
        (self.min_sample, self.max_sample)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproduces_samples_and_trig_polynomials() {
        let t_per = 100.0;
        let f = |t: f64| {
            let w = TAU / t_per;
            3.0 + 0.5 * (w * t).cos() - 0.25 * (3.0 * w * t).sin() + 0.1 * (7.0 * w * t + 0.3).cos()
        };
        for n in [16usize, 17, 64] {
            let sig = PeriodicSignal::from_fn(t_per, n, f).unwrap();
            for k in 0..200 {
                let t = -150.0 + 1.37 * k as f64;
                assert!((sig.eval(t) - f(t)).abs() < 1e-13, "n={n} t={t}");
            }
            assert!((sig.mean() - 3.0).abs() < 1e-14);
        }
    }

    #[test]
    fn interpolates_samples_of_a_non_smooth_signal() {
        let samples: Vec<f64> = (0..40)
            .map(|j| if j < 13 { 1.0 } else { -2.0 + 0.1 * j as f64 })
            .collect();
        let sig = PeriodicSignal::from_samples(8.0, &samples).unwrap();
        for (j, s) in samples.iter().enumerate() {
            assert!((sig.eval(8.0 * j as f64 / 40.0) - s).abs() < 1e-12);
            assert!((sig.eval(8.0 * (j as f64 / 40.0 + 3.0)) - s).abs() < 1e-12);
        }
    }

    #[test]
    fn smooth_signal_is_spectrally_accurate_and_truncated() {
        let f = |t: f64| (1.0 + 2.4 * (TAU * t / 50.0).sin().powi(2)).sqrt();
        let sig = PeriodicSignal::from_fn(50.0, 512, f).unwrap();
        assert!(sig.harmonics_kept() < 60, "kept {}", sig.harmonics_kept());
        for k in 0..300 {
            let t = 0.1731 * k as f64;
            assert!((sig.eval(t) - f(t)).abs() < 1e-14);
        }
    }

    #[test]
    fn rejects_bad_input() {
        assert!(PeriodicSignal::from_samples(0.0, &[1.0; 16]).is_err());
        assert!(PeriodicSignal::from_samples(1.0, &[1.0; 4]).is_err());
        let mut s = vec![1.0; 16];
        s[3] = f64::NAN;
        assert!(PeriodicSignal::from_samples(1.0, &s)
            .unwrap_err()
            .to_string()
            .contains("samples"));
        assert_eq!(PeriodicSignal::constant(5.0, 2.5).unwrap().eval(1.234), 2.5);
    }
}
