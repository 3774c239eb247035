//! Classical fixed-step Runge–Kutta 4.

use super::OdeSystem;
use nalgebra::SVector;

/// One RK4 step of size `h` from (t, y).
#[inline]
pub fn rk4_step<const N: usize, S: OdeSystem<N>>(
    sys: &mut S,
    t: f64,
    y: &SVector<f64, N>,
    h: f64,
) -> SVector<f64, N> {
    let k1 = sys.derivative(t, y);
    let k2 = sys.derivative(t + 0.5 * h, &(y + k1 * (0.5 * h)));
    let k3 = sys.derivative(t + 0.5 * h, &(y + k2 * (0.5 * h)));
    let k4 = sys.derivative(t + h, &(y + k3 * h));
    y + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    struct Oscillator;
    impl OdeSystem<2> for Oscillator {
        fn derivative(&mut self, _t: f64, y: &Vector2<f64>) -> Vector2<f64> {
            Vector2::new(y[1], -y[0])
        }
    }

    #[test]
    fn fourth_order_convergence_on_harmonic_oscillator() {
        let err = |n: usize| {
            let h = std::f64::consts::TAU / n as f64;
            let mut y = Vector2::new(1.0, 0.0);
            for k in 0..n {
                y = rk4_step(&mut Oscillator, k as f64 * h, &y, h);
            }
            (y - Vector2::new(1.0, 0.0)).norm()
        };
        let (e1, e2) = (err(100), err(200));
        let order = (e1 / e2).log2();
        assert!((order - 4.0).abs() < 0.1, "order {order}");
    }
}
