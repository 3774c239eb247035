//! Small, seeded, dependency-free random number generator for sensor noise and Monte Carlo draws.
//!
//! * Seeding: SplitMix64 (Steele, Lea, Flood 2014) expands one `u64` into the 256-bit state.
//! * Generator: xoshiro256** (Blackman & Vigna 2018), period 2^256 − 1.
//! * Uniform `f64` in [0, 1) from the top 53 bits; standard normal by the Marsaglia polar method
//!   (the second variate of each pair is cached).
//!
//! Deterministic: the same seed gives the same sequence on every platform. `Rng::derive(seed,
//! stream_id)` gives independent-looking streams (one per sensor, one per Monte Carlo run) from a
//! single campaign seed.

/// One SplitMix64 step: advances `state` and returns the next output.
#[inline]
pub fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// xoshiro256** generator with a cached second normal variate.
#[derive(Clone, Debug, PartialEq)]
pub struct Rng {
    s: [u64; 4],
    spare_normal: Option<f64>,
}

impl Rng {
    /// Generator seeded from one `u64` through SplitMix64.
    pub fn new(seed: u64) -> Self {
        let mut sm = seed;
        let mut s = [0u64; 4];
        for word in s.iter_mut() {
            *word = splitmix64(&mut sm);
        }
        // SplitMix64 outputs are a bijection of distinct counters, so four consecutive outputs are
        // never all zero; keep the guard anyway (the all-zero state is a fixed point).
        if s == [0; 4] {
            s[0] = 1;
        }
        Self {
            s,
            spare_normal: None,
        }
    }

    /// Generator with an explicit 256-bit state (must not be all zero; an all-zero state is
    /// replaced by `[1, 0, 0, 0]`). Mainly for reference-vector tests.
    pub fn from_state(mut s: [u64; 4]) -> Self {
        if s == [0; 4] {
            s[0] = 1;
        }
        Self {
            s,
            spare_normal: None,
        }
    }

    /// Stream `stream_id` of campaign seed `seed`: the two are mixed through SplitMix64 so nearby
    /// seeds and stream ids give unrelated states.
    pub fn derive(seed: u64, stream_id: u64) -> Self {
        let mut sm = stream_id ^ 0xD1B5_4A32_D192_ED03;
        let mixed_stream = splitmix64(&mut sm);
        let mut sm2 = seed;
        let mixed_seed = splitmix64(&mut sm2);
        Self::new(mixed_seed ^ mixed_stream.rotate_left(17))
    }

    /// Next raw 64-bit output.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in [0, 1) with 53 random bits.
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi) (returns `lo` when `hi == lo`).
    #[inline]
    pub fn uniform_range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Standard normal N(0, 1) by the Marsaglia polar method.
    pub fn standard_normal(&mut self) -> f64 {
        if let Some(z) = self.spare_normal.take() {
            return z;
        }
        loop {
            let u = 2.0 * self.uniform() - 1.0;
            let v = 2.0 * self.uniform() - 1.0;
            let s = u * u + v * v;
            if s > 0.0 && s < 1.0 {
                let f = (-2.0 * s.ln() / s).sqrt();
                self.spare_normal = Some(v * f);
                return u * f;
            }
        }
    }

    /// Normal N(mean, sigma²). `sigma = 0` returns `mean` exactly and draws nothing.
    #[inline]
    pub fn normal(&mut self, mean: f64, sigma: f64) -> f64 {
        if sigma == 0.0 {
            mean
        } else {
            mean + sigma * self.standard_normal()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_reference_output() {
        // First output of SplitMix64 from state 0 (reference value of the published algorithm).
        let mut s = 0u64;
        assert_eq!(splitmix64(&mut s), 0xE220_A839_7B1D_CDAF);
    }

    #[test]
    fn xoshiro_reference_outputs() {
        // xoshiro256** from state [1, 2, 3, 4]: first output is rotl(2*5, 7)*9 = 11520; the next
        // values follow from the published state update (checked by hand / independent script).
        let mut r = Rng::from_state([1, 2, 3, 4]);
        assert_eq!(r.next_u64(), 11520);
        assert_eq!(r.next_u64(), 0);
        assert_eq!(r.next_u64(), 1_509_978_240);
        assert_eq!(r.next_u64(), 1_215_971_899_390_074_240);
    }

    #[test]
    fn same_seed_same_sequence_and_streams_differ() {
        let mut a = Rng::new(42);
        let mut b = Rng::new(42);
        for _ in 0..100 {
            assert_eq!(a.next_u64(), b.next_u64());
        }
        let mut c = Rng::derive(42, 0);
        let mut d = Rng::derive(42, 1);
        let mut e = Rng::derive(43, 0);
        let (x, y, z) = (c.next_u64(), d.next_u64(), e.next_u64());
        assert!(x != y && x != z && y != z);
        assert_eq!(Rng::derive(7, 3), Rng::derive(7, 3));
    }

    #[test]
    fn uniform_moments_and_range() {
        let mut r = Rng::new(1);
        let n = 200_000;
        let (mut sum, mut sum2) = (0.0, 0.0);
        for _ in 0..n {
            let u = r.uniform();
            assert!((0.0..1.0).contains(&u));
            sum += u;
            sum2 += u * u;
        }
        let mean = sum / n as f64;
        let var = sum2 / n as f64 - mean * mean;
        assert!((mean - 0.5).abs() < 3e-3, "mean {mean}");
        assert!((var - 1.0 / 12.0).abs() < 2e-3, "var {var}");
        let x = r.uniform_range(-2.0, -1.0);
        assert!((-2.0..-1.0).contains(&x));
    }

    #[test]
    fn normal_moments() {
        let mut r = Rng::new(2);
        let n = 200_000;
        let (mut sum, mut sum2, mut sum4, mut beyond2) = (0.0, 0.0, 0.0, 0usize);
        for _ in 0..n {
            let z = r.standard_normal();
            sum += z;
            sum2 += z * z;
            sum4 += z.powi(4);
            if z.abs() > 2.0 {
                beyond2 += 1;
            }
        }
        let nf = n as f64;
        assert!((sum / nf).abs() < 0.01);
        assert!((sum2 / nf - 1.0).abs() < 0.015);
        assert!((sum4 / nf - 3.0).abs() < 0.1, "kurtosis {}", sum4 / nf);
        // P(|Z| > 2) = 0.0455
        assert!((beyond2 as f64 / nf - 0.0455).abs() < 0.003);
        assert_eq!(r.normal(3.0, 0.0), 3.0);
        let before = r.clone();
        let _ = r.normal(3.0, 0.0);
        assert_eq!(r, before, "sigma = 0 must not consume random numbers");
    }
}
