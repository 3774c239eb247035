//! Events: sign changes of a scalar g(t, y), located on the dense output (Brent's method to
//! max(1e-12·|h|, 4 ulp(t)), far below the ~1e-9 s the callers need), terminal or not, with a
//! crossing direction.
//!
//! Detection compares g at the two ends of every accepted step, so two roots of the same event
//! inside one step cancel and are missed (keep `h_max` below the event's time scale if that
//! matters). An event whose g is exactly zero at the start of the integration (or at the end of
//! the step where it last fired) does not fire there.

use super::dense::DenseSegment;
use crate::error::{DeorbitError, Result};
use nalgebra::SVector;

/// Crossing direction, in physical time t (also when integrating backwards): `Rising` means g
/// goes from negative to positive as t increases.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    Rising,
    Falling,
    Either,
}

/// An event function.
pub trait Event<const N: usize> {
    fn value(&mut self, t: f64, y: &SVector<f64, N>) -> f64;
    fn direction(&self) -> Direction {
        Direction::Either
    }
    fn terminal(&self) -> bool {
        false
    }
}

/// One located event.
#[derive(Clone, Debug)]
pub struct EventHit<const N: usize> {
    /// Index of the event in the slice passed to `integrate`.
    pub index: usize,
    pub t: f64,
    pub y: SVector<f64, N>,
}

/// True when g going from `ga` (step start) to `gb` (step end) is a crossing that `direction`
/// asks for; `forward` tells whether the step runs forward in time.
fn is_crossing(ga: f64, gb: f64, direction: Direction, forward: bool) -> bool {
    if ga == 0.0 || !(gb == 0.0 || (ga < 0.0) != (gb < 0.0)) {
        return false;
    }
    let rising = (ga < 0.0) == forward;
    match direction {
        Direction::Either => true,
        Direction::Rising => rising,
        Direction::Falling => !rising,
    }
}

/// Brent's root finder on [a, b] given f(a) and f(b) of opposite signs (neither zero).
/// Returns the best estimate, within `xtol` (plus rounding) of a root.
pub(super) fn brent(
    f: &mut dyn FnMut(f64) -> f64,
    (mut a, mut fa): (f64, f64),
    (mut b, mut fb): (f64, f64),
    xtol: f64,
) -> f64 {
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..200 {
        if (fb > 0.0) == (fc > 0.0) {
            // Keep the root bracketed between b and c.
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * xtol;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return b;
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            // Secant (a == c) or inverse quadratic interpolation.
            let s = fb / fa;
            let (mut p, mut q) = if a == c {
                (2.0 * m * s, 1.0 - s)
            } else {
                let q = fa / fc;
                let r = fb / fc;
                (
                    s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0)),
                    (q - 1.0) * (r - 1.0) * (s - 1.0),
                )
            };
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b);
        if !fb.is_finite() {
            return b;
        }
    }
    b
}

/// Per-integration event bookkeeping: g at the current step start, and scratch space reused
/// from step to step (no allocation per step).
pub(super) struct EventTracker {
    g_prev: Vec<f64>,
    /// (time, index) of the crossings found in the current step.
    found: Vec<(f64, usize)>,
}

fn non_finite(index: usize, t: f64) -> DeorbitError {
    DeorbitError::Integration(format!(
        "event {index} returned a non-finite value at t = {t}"
    ))
}

impl EventTracker {
    pub(super) fn new<const N: usize>(
        events: &mut [&mut dyn Event<N>],
        t0: f64,
        y0: &SVector<f64, N>,
    ) -> Result<Self> {
        let mut g_prev = Vec::with_capacity(events.len());
        for (i, ev) in events.iter_mut().enumerate() {
            let g = ev.value(t0, y0);
            if !g.is_finite() {
                return Err(non_finite(i, t0));
            }
            g_prev.push(g);
        }
        Ok(EventTracker {
            g_prev,
            found: Vec::with_capacity(events.len()),
        })
    }

    /// Whether some event changes sign as asked over a step from `ta` to `tb` ending at `y1`
    /// (without recording anything): the caller then builds the full dense output to locate it.
    pub(super) fn crosses<const N: usize>(
        &self,
        events: &mut [&mut dyn Event<N>],
        ta: f64,
        tb: f64,
        y1: &SVector<f64, N>,
    ) -> bool {
        let forward = tb > ta;
        events.iter_mut().enumerate().any(|(i, ev)| {
            let gb = ev.value(tb, y1);
            !gb.is_finite() || is_crossing(self.g_prev[i], gb, ev.direction(), forward)
        })
    }

    /// Looks for crossings in the accepted step `seg` (ending at state `y1`); appends the hits in
    /// time order to `hits`. Returns the hit of the terminal event that stops the integration
    /// (also the last one appended), or None.
    pub(super) fn check_step<const N: usize>(
        &mut self,
        events: &mut [&mut dyn Event<N>],
        seg: &DenseSegment<N>,
        y1: &SVector<f64, N>,
        hits: &mut Vec<EventHit<N>>,
    ) -> Result<Option<EventHit<N>>> {
        let (ta, tb) = (seg.t0, seg.t1);
        let forward = tb > ta;
        let xtol = (1e-12 * (tb - ta).abs()).max(4.0 * f64::EPSILON * ta.abs().max(tb.abs()));
        self.found.clear();
        for (i, ev) in events.iter_mut().enumerate() {
            let gb = ev.value(tb, y1);
            if !gb.is_finite() {
                return Err(non_finite(i, tb));
            }
            let ga = self.g_prev[i];
            self.g_prev[i] = gb;
            if !is_crossing(ga, gb, ev.direction(), forward) {
                continue;
            }
            let t_root = if gb == 0.0 {
                tb
            } else {
                let mut g = |t: f64| ev.value(t, &seg.eval(t));
                brent(&mut g, (ta, ga), (tb, gb), xtol)
            };
            self.found.push((t_root, i));
        }
        if self.found.is_empty() {
            return Ok(None);
        }
        // Order along the integration; ties keep the event order.
        let key = |t: f64| if forward { t } else { -t };
        self.found
            .sort_by(|x, y| key(x.0).total_cmp(&key(y.0)).then(x.1.cmp(&y.1)));
        let terminal = self
            .found
            .iter()
            .find(|(_, i)| events[*i].terminal())
            .copied();
        for &(t, i) in &self.found {
            if let Some((t_stop, _)) = terminal {
                if key(t) > key(t_stop) {
                    break;
                }
            }
            if terminal.is_some_and(|(_, it)| it == i) {
                continue;
            }
            let y = if t == tb { *y1 } else { seg.eval(t) };
            hits.push(EventHit { index: i, t, y });
        }
        Ok(terminal.map(|(t, i)| {
            let y = if t == tb { *y1 } else { seg.eval(t) };
            let hit = EventHit { index: i, t, y };
            hits.push(hit.clone());
            hit
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brent_finds_cubic_root() {
        let mut n = 0;
        let mut f = |x: f64| {
            n += 1;
            x * x * x - 2.0
        };
        let r = brent(&mut f, (0.0, -2.0), (2.0, 6.0), 1e-14);
        assert!((r - 2f64.cbrt()).abs() < 1e-13, "{r}");
        assert!(n < 20, "{n} evaluations");
    }

    #[test]
    fn crossing_directions() {
        use Direction::*;
        // Forward, g from -1 to +1: rising.
        assert!(is_crossing(-1.0, 1.0, Rising, true));
        assert!(!is_crossing(-1.0, 1.0, Falling, true));
        assert!(is_crossing(-1.0, 0.0, Either, true));
        // Backward, g from -1 (later time) to +1 (earlier time): falling in physical time.
        assert!(is_crossing(-1.0, 1.0, Falling, false));
        assert!(!is_crossing(-1.0, 1.0, Rising, false));
        // Starting at zero never fires; no sign change never fires.
        assert!(!is_crossing(0.0, 1.0, Either, true));
        assert!(!is_crossing(1.0, 2.0, Either, true));
    }
}
