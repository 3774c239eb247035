//! One step of BS3, DOPRI5 and DOP853: stages, embedded error estimate, FSAL and dense output.
//! The step-size driver in `dopri.rs` is generic over [`Scheme`].

use super::tableau::{bs3, dp5, dp853};
use crate::integrate::dense::DenseSegment;
use crate::integrate::OdeSystem;
use nalgebra::SVector;

/// The right-hand side with an evaluation counter.
pub(super) struct Counted<'a, S> {
    pub sys: &'a mut S,
    pub n: usize,
}

impl<S> Counted<'_, S> {
    #[inline]
    pub fn f<const N: usize>(&mut self, t: f64, y: &SVector<f64, N>) -> SVector<f64, N>
    where
        S: OdeSystem<N>,
    {
        self.n += 1;
        self.sys.derivative(t, y)
    }
}

/// Mixed tolerance: component scale sc_i = atol + rtol·max(|y_i|, |y_new,i|).
#[derive(Clone, Copy)]
pub(super) struct Tol {
    pub rtol: f64,
    pub atol: f64,
}

impl Tol {
    #[inline]
    pub fn scale(&self, a: f64, b: f64) -> f64 {
        self.atol + self.rtol * a.abs().max(b.abs())
    }
}

/// A trial step: proposed state and scaled error norm (accept when <= 1).
pub(super) struct Trial<const N: usize> {
    pub y_new: SVector<f64, N>,
    pub err: f64,
}

/// Where one step is taken: start (t, y), signed step h, and the time used for the stages with
/// c = 1 (t + h, or the float just before a breakpoint so the right-hand side is sampled on the
/// step's side of a discontinuity).
#[derive(Clone, Copy)]
pub(super) struct StepAt<'a, const N: usize> {
    pub t: f64,
    pub y: &'a SVector<f64, N>,
    pub h: f64,
    pub t_one: f64,
}

impl<const N: usize> StepAt<'_, N> {
    #[inline]
    fn time(&self, c: f64) -> f64 {
        if c == 1.0 {
            self.t_one
        } else {
            self.t + c * self.h
        }
    }

    /// y + h Σ_{j<upto} row_j k_j.
    #[inline]
    fn stage_state(&self, row: &[f64], k: &[SVector<f64, N>], upto: usize) -> SVector<f64, N> {
        self.y + combine(&row[..upto], &k[..upto]) * self.h
    }
}

/// Σ_j w_j k_j over the common length, skipping zero weights.
#[inline]
fn combine<const N: usize>(w: &[f64], k: &[SVector<f64, N>]) -> SVector<f64, N> {
    let mut acc = SVector::<f64, N>::zeros();
    for (&wj, kj) in w.iter().zip(k) {
        if wj != 0.0 {
            acc.axpy(wj, kj, 1.0);
        }
    }
    acc
}

fn all_finite<const N: usize>(v: &SVector<f64, N>) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// An embedded Runge–Kutta pair with FSAL and dense output.
pub(super) trait Scheme<const N: usize>: Sized {
    /// Order of the propagated solution (starting-step heuristic).
    const ORDER: i32;
    /// Controller: h_new = h / clamp(err^EXPONENT / err_old^BETA / 0.9, 1/FAC_MAX, 1/FAC_MIN).
    const EXPONENT: f64;
    const BETA: f64;
    const FAC_MIN: f64;
    const FAC_MAX: f64;

    /// Scheme whose next step starts with derivative `f0`.
    fn new(f0: SVector<f64, N>) -> Self;
    /// Replaces the start derivative (restart after a breakpoint).
    fn set_f0(&mut self, f0: SVector<f64, N>);
    /// Computes a trial step; None when a stage or the result is not finite.
    fn trial<S: OdeSystem<N>>(
        &mut self,
        rhs: &mut Counted<S>,
        at: StepAt<N>,
        tol: Tol,
    ) -> Option<Trial<N>>;
    /// Completes an accepted trial: FSAL derivative for the next step and the dense output on
    /// [at.t, t_new] into `seg` (`dense` = full-order extension, else cubic Hermite). Returns
    /// false (and leaves the scheme unchanged) if something is not finite.
    fn accept<S: OdeSystem<N>>(
        &mut self,
        rhs: &mut Counted<S>,
        at: StepAt<N>,
        y_new: &SVector<f64, N>,
        t_new: f64,
        dense: bool,
        seg: &mut DenseSegment<N>,
    ) -> bool;
    /// After `accept` without the full-order dense output: builds it now for the same step (an
    /// event changed sign in it and must be located on it). Returns false if not finite.
    fn upgrade_dense<S: OdeSystem<N>>(
        &mut self,
        _rhs: &mut Counted<S>,
        _at: StepAt<N>,
        _y_new: &SVector<f64, N>,
        _t_new: f64,
        _seg: &mut DenseSegment<N>,
    ) -> bool {
        true
    }
}

/// An embedded FSAL pair whose last stage is the derivative at the new solution (its row of `A`
/// is the solution's weights `B`), with the cubic Hermite interpolant plus `DENSE_EXTRA` higher
/// terms (each `h Σ d_j k_j`) as dense output: what [`Fsal`] needs to know of a tableau.
pub(super) trait FsalPair<const M: usize> {
    const ORDER: i32;
    const EXPONENT: f64;
    const BETA: f64;
    const FAC_MIN: f64;
    const FAC_MAX: f64;
    const A: [[f64; M]; M];
    const C: [f64; M];
    const B: [f64; M];
    /// B minus the embedded solution's weights.
    const E: [f64; M];
    /// Weights of the dense output's terms beyond the cubic Hermite part.
    const DENSE_EXTRA: &'static [[f64; M]];
}

/// One step of an [`FsalPair`] (DOPRI5, BS3).
pub(super) struct Fsal<const N: usize, const M: usize, P> {
    k: [SVector<f64, N>; M],
    pair: std::marker::PhantomData<P>,
}

impl<const N: usize, const M: usize, P: FsalPair<M>> Scheme<N> for Fsal<N, M, P> {
    const ORDER: i32 = P::ORDER;
    const EXPONENT: f64 = P::EXPONENT;
    const BETA: f64 = P::BETA;
    const FAC_MIN: f64 = P::FAC_MIN;
    const FAC_MAX: f64 = P::FAC_MAX;

    fn new(f0: SVector<f64, N>) -> Self {
        let mut k = [SVector::zeros(); M];
        k[0] = f0;
        Fsal {
            k,
            pair: std::marker::PhantomData,
        }
    }

    fn set_f0(&mut self, f0: SVector<f64, N>) {
        self.k[0] = f0;
    }

    fn trial<S: OdeSystem<N>>(
        &mut self,
        rhs: &mut Counted<S>,
        at: StepAt<N>,
        tol: Tol,
    ) -> Option<Trial<N>> {
        let k = &mut self.k;
        for i in 1..M {
            let yi = at.stage_state(&P::A[i], k, i);
            k[i] = rhs.f(at.time(P::C[i]), &yi);
        }
        // the last stage evaluated at the solution (its row of A is B)
        let y_new = at.stage_state(&P::B, k, M - 1);
        let e = combine(&P::E, k) * at.h;
        let mut sum = 0.0;
        for i in 0..N {
            let r = e[i] / tol.scale(at.y[i], y_new[i]);
            sum += r * r;
        }
        let err = (sum / N.max(1) as f64).sqrt();
        (err.is_finite() && all_finite(&y_new)).then_some(Trial { y_new, err })
    }

    fn accept<S: OdeSystem<N>>(
        &mut self,
        _rhs: &mut Counted<S>,
        at: StepAt<N>,
        y_new: &SVector<f64, N>,
        t_new: f64,
        _dense: bool,
        seg: &mut DenseSegment<N>,
    ) -> bool {
        let k = &self.k;
        let f_new = k[M - 1];
        let coefs = 4 + P::DENSE_EXTRA.len();
        seg.set_hermite(at.t, at.h, t_new, (at.y, &k[0]), (y_new, &f_new), coefs);
        for (r, d) in seg.higher_mut().iter_mut().zip(P::DENSE_EXTRA) {
            *r = combine(d, k) * at.h;
        }
        if !seg.is_finite() {
            return false;
        }
        self.k[0] = f_new;
        true
    }
}

/// Bogacki–Shampine 3(2) with FSAL and the cubic Hermite interpolant as dense output (3
/// evaluations per step): for right-hand sides so costly, and steps held so short by other
/// limits, that a higher order buys nothing. Its embedded error estimate of y' = λy is
/// −z³(1 + z)/48 (z = λh): blind at z = −1, so on a strongly damped linear mode it can accept
/// a step near λh = −1 with an error it does not see. The averaged propagator's decay has
/// λ > 0 (the density grows as the orbit sinks) and |λh| ≪ 1 in its other elements.
pub(super) struct Bs3Pair;

impl FsalPair<{ bs3::STAGES }> for Bs3Pair {
    const ORDER: i32 = 3;
    const EXPONENT: f64 = 1.0 / 3.0 - 0.75 * 0.08;
    const BETA: f64 = 0.08;
    const FAC_MIN: f64 = 0.2;
    const FAC_MAX: f64 = 5.0;
    const A: [[f64; bs3::STAGES]; bs3::STAGES] = bs3::A;
    const C: [f64; bs3::STAGES] = bs3::C;
    const B: [f64; bs3::STAGES] = bs3::B;
    const E: [f64; bs3::STAGES] = bs3::E;
    const DENSE_EXTRA: &'static [[f64; bs3::STAGES]] = &[];
}

pub(super) type Bs3<const N: usize> = Fsal<N, { bs3::STAGES }, Bs3Pair>;

/// Dormand–Prince 5(4) with FSAL and Hairer's 4th-order dense output (6 evaluations per step).
pub(super) struct Dp5Pair;

impl FsalPair<{ dp5::STAGES }> for Dp5Pair {
    const ORDER: i32 = 5;
    const EXPONENT: f64 = 0.2 - 0.04 * 0.75;
    const BETA: f64 = 0.04;
    const FAC_MIN: f64 = 0.2;
    const FAC_MAX: f64 = 10.0;
    const A: [[f64; dp5::STAGES]; dp5::STAGES] = dp5::A;
    const C: [f64; dp5::STAGES] = dp5::C;
    const B: [f64; dp5::STAGES] = dp5::B;
    const E: [f64; dp5::STAGES] = dp5::E;
    const DENSE_EXTRA: &'static [[f64; dp5::STAGES]] = &[dp5::D];
}

pub(super) type Dp5<const N: usize> = Fsal<N, { dp5::STAGES }, Dp5Pair>;

/// DOP853 with FSAL, the combined 5th/3rd-order error estimate and the 7th-order dense output
/// (12 evaluations per step, plus 3 when the dense output is wanted).
pub(super) struct Dp853<const N: usize> {
    k: [SVector<f64, N>; dp853::STAGES_DENSE],
    /// The last accepted step's start derivative (k[0] before the FSAL shift), kept so that its
    /// dense output can still be built afterwards.
    f_prev: SVector<f64, N>,
}

impl<const N: usize> Scheme<N> for Dp853<N> {
    const ORDER: i32 = 8;
    const EXPONENT: f64 = 1.0 / 8.0;
    const BETA: f64 = 0.0;
    const FAC_MIN: f64 = 0.333;
    const FAC_MAX: f64 = 6.0;

    fn new(f0: SVector<f64, N>) -> Self {
        let mut k = [SVector::zeros(); dp853::STAGES_DENSE];
        k[0] = f0;
        Dp853 {
            k,
            f_prev: SVector::zeros(),
        }
    }

    fn set_f0(&mut self, f0: SVector<f64, N>) {
        self.k[0] = f0;
    }

    fn trial<S: OdeSystem<N>>(
        &mut self,
        rhs: &mut Counted<S>,
        at: StepAt<N>,
        tol: Tol,
    ) -> Option<Trial<N>> {
        let k = &mut self.k;
        for i in 1..dp853::STAGES {
            let yi = at.stage_state(&dp853::A[i], k, i);
            k[i] = rhs.f(at.time(dp853::C[i]), &yi);
        }
        let incr = combine(&dp853::B, k);
        let y_new = at.y + incr * at.h;
        let e5 = combine(&dp853::E5, k);
        let e3 = incr - combine(&dp853::BHH, k);
        let (mut s5, mut s3) = (0.0, 0.0);
        for i in 0..N {
            let sc = tol.scale(at.y[i], y_new[i]);
            s5 += (e5[i] / sc).powi(2);
            s3 += (e3[i] / sc).powi(2);
        }
        let deno = s5 + 0.01 * s3;
        let err = if deno > 0.0 {
            at.h.abs() * s5 / (N as f64 * deno).sqrt()
        } else {
            0.0
        };
        (err.is_finite() && all_finite(&y_new)).then_some(Trial { y_new, err })
    }

    fn accept<S: OdeSystem<N>>(
        &mut self,
        rhs: &mut Counted<S>,
        at: StepAt<N>,
        y_new: &SVector<f64, N>,
        t_new: f64,
        dense: bool,
        seg: &mut DenseSegment<N>,
    ) -> bool {
        let k = &mut self.k;
        let fsal = dp853::STAGES; // index of stage 13
        k[fsal] = rhs.f(at.t_one, y_new);
        if !all_finite(&k[fsal]) {
            return false;
        }
        if dense {
            for i in fsal + 1..dp853::STAGES_DENSE {
                let yi = at.stage_state(&dp853::A[i], k, i);
                k[i] = rhs.f(at.time(dp853::C[i]), &yi);
            }
            seg.set_hermite(at.t, at.h, t_new, (at.y, &k[0]), (y_new, &k[fsal]), 8);
            for (r, d) in seg.higher_mut().iter_mut().zip(&dp853::D) {
                *r = combine(d, k) * at.h;
            }
        } else {
            seg.set_hermite(at.t, at.h, t_new, (at.y, &k[0]), (y_new, &k[fsal]), 4);
        }
        if !seg.is_finite() {
            return false;
        }
        self.f_prev = k[0];
        k[0] = k[fsal];
        true
    }

    fn upgrade_dense<S: OdeSystem<N>>(
        &mut self,
        rhs: &mut Counted<S>,
        at: StepAt<N>,
        y_new: &SVector<f64, N>,
        t_new: f64,
        seg: &mut DenseSegment<N>,
    ) -> bool {
        let fsal = dp853::STAGES;
        let k = &mut self.k;
        // Stages 1..13 of the step are still in place; put its start derivative back meanwhile.
        let next_f0 = k[0];
        k[0] = self.f_prev;
        for i in fsal + 1..dp853::STAGES_DENSE {
            let yi = at.stage_state(&dp853::A[i], k, i);
            k[i] = rhs.f(at.time(dp853::C[i]), &yi);
        }
        seg.set_hermite(at.t, at.h, t_new, (at.y, &k[0]), (y_new, &k[fsal]), 8);
        for (r, d) in seg.higher_mut().iter_mut().zip(&dp853::D) {
            *r = combine(d, k) * at.h;
        }
        k[0] = next_f0;
        seg.is_finite()
    }
}
