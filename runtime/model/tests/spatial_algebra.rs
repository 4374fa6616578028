//! The spatial algebra: the exponential and logarithm of SE(3) and SO(3) round-trip at every
//! angle, and frame changes preserve the power pairing of motions and forces.

#![allow(non_snake_case)]

use nalgebra::Vector3;
use sot_model::dynamics::StateSampler;
use sot_model::spatial::{log3, Force, Motion, Se3};

/// Tolerance of identities that hold to rounding.
const EXACT: f64 = 1e-10;

fn random_motion(s: &mut StateSampler, angle: f64) -> Motion {
    let axis = Vector3::new(s.range(-1.0, 1.0), s.range(-1.0, 1.0), s.range(-1.0, 1.0)).normalize();
    Motion::new(
        Vector3::new(s.range(-1.0, 1.0), s.range(-1.0, 1.0), s.range(-1.0, 1.0)),
        axis * angle,
    )
}

#[test]
fn exp_and_log_round_trip_from_tiny_angles_to_nearly_pi() {
    let mut s = StateSampler::new(5);
    for angle in [
        0.0,
        1e-12,
        1e-7,
        1e-4,
        0.3,
        1.5,
        3.0,
        std::f64::consts::PI - 1e-6,
    ] {
        for _ in 0..10 {
            let V = random_motion(&mut s, angle);
            let back = Se3::exp(&V).log();
            let err = (back.to_vector() - V.to_vector()).abs().max();
            assert!(err < 1e-8, "angle {angle}: error {err:e}");
            let w = log3(&Se3::exp(&V).rotation);
            assert!((w - V.angular).abs().max() < 1e-8, "log3 at angle {angle}");
        }
    }
}

#[test]
fn frame_changes_preserve_power() {
    let mut s = StateSampler::new(6);
    for _ in 0..20 {
        let X = Se3::exp(&random_motion(&mut s, 1.0));
        let V = random_motion(&mut s, 0.7);
        let F = Force::new(
            Vector3::new(s.range(-1.0, 1.0), 0.5, -0.2),
            Vector3::new(0.1, s.range(-1.0, 1.0), 0.3),
        );
        let p0 = V.dot(&F);
        let p1 = X.act_motion(&V).dot(&X.act_force(&F));
        assert!((p0 - p1).abs() < EXACT);
        let back = X.act_inv_motion(&X.act_motion(&V));
        assert!((back.to_vector() - V.to_vector()).abs().max() < EXACT);
        let back = X.act_inv_force(&X.act_force(&F));
        assert!((back.to_vector() - F.to_vector()).abs().max() < EXACT);
    }
}
