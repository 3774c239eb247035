//! Dense output of one accepted step (continuous extension of DP5 or DOP853).
//!
//! Both extensions share Hairer's nested form in θ = (t - t_base)/h and θ' = 1 - θ:
//! y(θ) = r0 + θ(r1 + θ'(r2 + θ(r3 + θ'(r4 + θ(r5 + θ'(r6 + θ r7)))))),
//! with r0 = y_n, r1 = y_{n+1} - y_n, r2 = h f_n - r1, r3 = r1 - h f_{n+1} - r2. DOPRI5 adds r4
//! (order 4), DOP853 adds r4..r7 (order 7); r0..r3 alone is the cubic Hermite interpolant.

use nalgebra::SVector;

/// Most coefficients any extension uses (DOP853).
pub(super) const MAX_COEFS: usize = 8;

/// Interpolant valid on [t0, t1].
#[derive(Clone, Debug)]
pub struct DenseSegment<const N: usize> {
    pub t0: f64,
    pub t1: f64,
    /// Start of the step the interpolant was built on (= t0; t1 may be cut at an event).
    t_base: f64,
    /// Step size the stages used (signed).
    h: f64,
    /// Number of used coefficients (4 cubic Hermite, 5 DOPRI5, 8 DOP853).
    n_coefs: usize,
    r: [SVector<f64, N>; MAX_COEFS],
}

impl<const N: usize> DenseSegment<N> {
    /// State at t in [t0, t1] (slightly outside is allowed for root finding).
    pub fn eval(&self, t: f64) -> SVector<f64, N> {
        let s = (t - self.t_base) / self.h;
        let s1 = 1.0 - s;
        let n = self.n_coefs;
        let mut acc = self.r[n - 1];
        for i in (1..n - 1).rev() {
            let w = if i % 2 == 1 { s1 } else { s };
            acc = self.r[i] + acc * w;
        }
        self.r[0] + acc * s
    }

    /// Polynomial degree of the interpolant (3, 4 or 7).
    pub fn degree(&self) -> usize {
        self.n_coefs - 1
    }

    /// An empty segment at t (placeholder before the first step).
    pub(super) fn empty(t: f64, y: SVector<f64, N>) -> Self {
        let mut r = [SVector::zeros(); MAX_COEFS];
        r[0] = y;
        DenseSegment {
            t0: t,
            t1: t,
            t_base: t,
            h: 1.0,
            n_coefs: 2,
            r,
        }
    }

    /// Sets the Hermite part r0..r3 from the step end points and derivatives; the caller fills
    /// `higher_mut()` for higher-order extensions.
    pub(super) fn set_hermite(
        &mut self,
        t: f64,
        h: f64,
        t_end: f64,
        (y0, f0): (&SVector<f64, N>, &SVector<f64, N>),
        (y1, f1): (&SVector<f64, N>, &SVector<f64, N>),
        n_coefs: usize,
    ) {
        debug_assert!((4..=MAX_COEFS).contains(&n_coefs));
        let dy = y1 - y0;
        let bspl = f0 * h - dy;
        self.t0 = t;
        self.t1 = t_end;
        self.t_base = t;
        self.h = h;
        self.n_coefs = n_coefs;
        self.r[0] = *y0;
        self.r[1] = dy;
        self.r[2] = bspl;
        self.r[3] = dy - f1 * h - bspl;
    }

    /// Coefficients r4.. of the higher-order part.
    pub(super) fn higher_mut(&mut self) -> &mut [SVector<f64, N>] {
        &mut self.r[4..]
    }

    /// True when every coefficient is finite.
    pub(super) fn is_finite(&self) -> bool {
        self.r[..self.n_coefs]
            .iter()
            .all(|v| v.iter().all(|x| x.is_finite()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector1;

    #[test]
    fn hermite_reproduces_cubic() {
        // y = t^3 on [1, 3]: Hermite data at both ends reproduce it exactly.
        let (t0, t1) = (1.0, 3.0);
        let y = |t: f64| Vector1::new(t * t * t);
        let f = |t: f64| Vector1::new(3.0 * t * t);
        let mut seg = DenseSegment::empty(t0, y(t0));
        seg.set_hermite(t0, t1 - t0, t1, (&y(t0), &f(t0)), (&y(t1), &f(t1)), 4);
        for k in 0..=10 {
            let t = t0 + 0.2 * k as f64;
            assert!((seg.eval(t)[0] - y(t)[0]).abs() < 1e-12, "t = {t}");
        }
        assert_eq!(seg.degree(), 3);
        assert!(seg.is_finite());
    }

    #[test]
    fn backward_segment() {
        let (t0, t1) = (2.0, -1.0);
        let y = |t: f64| Vector1::new(t * t - t);
        let f = |t: f64| Vector1::new(2.0 * t - 1.0);
        let mut seg = DenseSegment::empty(t0, y(t0));
        seg.set_hermite(t0, t1 - t0, t1, (&y(t0), &f(t0)), (&y(t1), &f(t1)), 4);
        assert!((seg.eval(0.5)[0] - y(0.5)[0]).abs() < 1e-13);
    }
}
