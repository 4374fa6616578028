//! Seeded random states for tests, fixtures and benchmarks.

use nalgebra::DVector;

use crate::model::{JointKind, Model};

/// A seeded generator of random configurations, velocities and accelerations (SplitMix64).
#[derive(Clone, Debug)]
pub struct StateSampler {
    state: u64,
}

impl StateSampler {
    /// A sampler with this seed.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// A uniform number in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A uniform number in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// A random configuration (nq): joint positions within their limits (or in [-pi, pi] when
    /// unbounded), base position in [-1, 1]^3 and a uniformly random unit quaternion.
    pub fn configuration(&mut self, model: &Model) -> DVector<f64> {
        let mut q = DVector::zeros(model.nq());
        for joint in model.joints().iter().skip(1) {
            let iq = joint.idx_q;
            match joint.kind {
                JointKind::FreeFlyer => {
                    for k in 0..3 {
                        q[iq + k] = self.range(-1.0, 1.0);
                    }
                    // Shoemake's uniform random rotation.
                    let (u1, u2, u3) = (self.uniform(), self.uniform(), self.uniform());
                    let tau = std::f64::consts::TAU;
                    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
                    q[iq + 3] = a * (tau * u2).sin();
                    q[iq + 4] = a * (tau * u2).cos();
                    q[iq + 5] = b * (tau * u3).sin();
                    q[iq + 6] = b * (tau * u3).cos();
                }
                JointKind::Universe => {}
                _ => {
                    let (lo, hi) = (
                        model.lower_position_limit()[iq],
                        model.upper_position_limit()[iq],
                    );
                    let (lo, hi) = if lo.is_finite() && hi.is_finite() && lo < hi {
                        (lo, hi)
                    } else {
                        (-std::f64::consts::PI, std::f64::consts::PI)
                    };
                    q[iq] = self.range(lo, hi);
                }
            }
        }
        q
    }

    /// A random vector (n) with entries in [-scale, scale).
    pub fn vector(&mut self, n: usize, scale: f64) -> DVector<f64> {
        DVector::from_fn(n, |_, _| self.range(-scale, scale))
    }
}
