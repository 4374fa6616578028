//! Seeded sensor noise: a xoshiro256** generator and Gaussian samples.
//!
//! The generator is written here rather than taken from a crate so that a seed gives the same
//! noise on every platform and for every dependency version: logs and tests stay reproducible.

/// A xoshiro256** pseudo-random generator (Blackman and Vigna, 2018), seeded by SplitMix64.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Rng {
    s: [u64; 4],
    /// A second normal sample kept from the last Box–Muller draw.
    spare: Option<u64>,
}

impl Rng {
    /// A generator whose whole stream is fixed by `seed`.
    pub fn new(seed: u64) -> Self {
        let mut x = seed;
        let mut next = || {
            // SplitMix64 (Steele, Lea and Flood, 2014) expands the seed into the state.
            x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = x;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        };
        Self {
            s: [next(), next(), next(), next()],
            spare: None,
        }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let result = self.s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = self.s[1] << 17;
        self.s[2] ^= self.s[0];
        self.s[3] ^= self.s[1];
        self.s[1] ^= self.s[2];
        self.s[0] ^= self.s[3];
        self.s[2] ^= t;
        self.s[3] = self.s[3].rotate_left(45);
        result
    }

    /// A uniform sample in the half-open interval (0, 1].
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 1.0) * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal sample (mean 0, standard deviation 1), by the Box–Muller transform.
    pub fn normal(&mut self) -> f64 {
        if let Some(bits) = self.spare.take() {
            return f64::from_bits(bits);
        }
        let r = (-2.0 * self.uniform().ln()).sqrt();
        let angle = std::f64::consts::TAU * self.uniform();
        self.spare = Some((r * angle.sin()).to_bits());
        r * angle.cos()
    }

    /// A normal sample with standard deviation `sigma`; exactly 0 when `sigma` is 0, without
    /// drawing, so that noise-free channels do not shift the stream of the others.
    pub fn gaussian(&mut self, sigma: f64) -> f64 {
        if sigma == 0.0 {
            0.0
        } else {
            sigma * self.normal()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_stream_other_seed_other_stream() {
        let mut a = Rng::new(7);
        let mut b = Rng::new(7);
        let mut c = Rng::new(8);
        let xa: Vec<u64> = (0..16).map(|_| a.next_u64()).collect();
        let xb: Vec<u64> = (0..16).map(|_| b.next_u64()).collect();
        let xc: Vec<u64> = (0..16).map(|_| c.next_u64()).collect();
        assert_eq!(xa, xb);
        assert_ne!(xa, xc);
    }

    #[test]
    fn normal_samples_have_unit_moments() {
        const SAMPLES: usize = 200_000;
        // Standard error of the mean is 1/sqrt(N) ≈ 0.0022; of the variance ≈ sqrt(2/N) ≈ 0.0032.
        const TOLERANCE: f64 = 0.015;
        let mut rng = Rng::new(42);
        let xs: Vec<f64> = (0..SAMPLES).map(|_| rng.normal()).collect();
        let mean = xs.iter().sum::<f64>() / SAMPLES as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / SAMPLES as f64;
        assert!(mean.abs() < TOLERANCE, "mean {mean}");
        assert!((var - 1.0).abs() < TOLERANCE, "variance {var}");
        let within_one = xs.iter().filter(|x| x.abs() < 1.0).count() as f64 / SAMPLES as f64;
        assert!(
            (within_one - 0.6827).abs() < TOLERANCE,
            "P(|x|<1) = {within_one}"
        );
    }

    #[test]
    fn uniform_stays_in_half_open_unit_interval() {
        let mut rng = Rng::new(1);
        for _ in 0..10_000 {
            let u = rng.uniform();
            assert!(u > 0.0 && u <= 1.0, "{u}");
        }
    }

    #[test]
    fn zero_sigma_draws_nothing() {
        let mut a = Rng::new(3);
        let mut b = Rng::new(3);
        assert_eq!(a.gaussian(0.0), 0.0);
        assert_eq!(a.next_u64(), b.next_u64());
    }
}
