//! The 2-link planar arm against its hand-derived mass matrix and gravity-free dynamics
//! (Spong, Hutchinson and Vidyasagar, Robot Modeling and Control, 2006, Sec. 7.4.1).

#![allow(non_snake_case)]

use sot_testkit as common_models;

use nalgebra::{DVector, Matrix2, Vector2};
use sot_model::dynamics::{self, Data, StateSampler};
use sot_model::model::BaseKind;

/// Tolerance of the closed form, which holds to rounding.
const EXACT: f64 = 1e-12;

// The parameters written in models/planar2/planar2.urdf.
const M1: f64 = 1.0;
const M2: f64 = 0.8;
const L1: f64 = 0.5;
const LC1: f64 = 0.25;
const LC2: f64 = 0.2;
const I1: f64 = 0.020_933_333_333_333_3;
const I2: f64 = 0.010_746_666_666_666_67;

/// `M(q)` of the planar arm with joints about z:
/// `M11 = I1 + I2 + m1 lc1^2 + m2 (l1^2 + lc2^2 + 2 l1 lc2 cos q2)`,
/// `M12 = I2 + m2 (lc2^2 + l1 lc2 cos q2)`, `M22 = I2 + m2 lc2^2`.
fn closed_form_mass(q2: f64) -> Matrix2<f64> {
    let c2 = q2.cos();
    let m11 = I1 + I2 + M1 * LC1 * LC1 + M2 * (L1 * L1 + LC2 * LC2 + 2.0 * L1 * LC2 * c2);
    let m12 = I2 + M2 * (LC2 * LC2 + L1 * LC2 * c2);
    let m22 = I2 + M2 * LC2 * LC2;
    Matrix2::new(m11, m12, m12, m22)
}

/// Coriolis and centrifugal torques `h = m2 l1 lc2 sin q2`, `b = [-h (2 v1 v2 + v2^2); h v1^2]`.
fn closed_form_coriolis(q2: f64, v: &Vector2<f64>) -> Vector2<f64> {
    let h = M2 * L1 * LC2 * q2.sin();
    Vector2::new(-h * (2.0 * v[0] * v[1] + v[1] * v[1]), h * v[0] * v[0])
}

#[test]
fn mass_matrix_matches_the_closed_form() {
    let model = common_models::load("models/planar2/planar2.urdf", BaseKind::Fixed);
    let mut data = Data::new(&model);
    let mut s = StateSampler::new(11);
    for _ in 0..20 {
        let q = s.configuration(&model);
        let M = dynamics::crba(&model, &mut data, &q);
        let expected = closed_form_mass(q[1]);
        for r in 0..2 {
            for c in 0..2 {
                assert!(
                    (M[(r, c)] - expected[(r, c)]).abs() < EXACT,
                    "M({r},{c}) at q = {q}"
                );
            }
        }
    }
}

#[test]
fn non_linear_effects_match_the_closed_form() {
    // The joints turn about z and gravity is along -z, so gravity does no work.
    let model = common_models::load("models/planar2/planar2.urdf", BaseKind::Fixed);
    let mut data = Data::new(&model);
    let mut s = StateSampler::new(12);
    for _ in 0..20 {
        let q = s.configuration(&model);
        let v = s.vector(2, 3.0);
        let b = dynamics::nle(&model, &mut data, &q, &v);
        let expected = closed_form_coriolis(q[1], &Vector2::new(v[0], v[1]));
        assert!((b[0] - expected[0]).abs() < EXACT && (b[1] - expected[1]).abs() < EXACT);
        let g = dynamics::gravity(&model, &mut data, &q);
        assert!(g.iter().all(|x| x.abs() < EXACT));
    }
}

#[test]
fn tip_position_is_the_forward_kinematics_of_the_closed_form() {
    let model = common_models::load("models/planar2/planar2.urdf", BaseKind::Fixed);
    let mut data = Data::new(&model);
    let q = DVector::from_vec(vec![0.3, -0.7]);
    dynamics::forward_kinematics_positions(&model, &mut data, &q);
    let tip = dynamics::frame_placement(&model, &data, model.frame_id("tip").unwrap());
    let x = L1 * 0.3f64.cos() + 0.4 * (0.3f64 - 0.7).cos();
    let y = L1 * 0.3f64.sin() + 0.4 * (0.3f64 - 0.7).sin();
    assert!((tip.translation.x - x).abs() < EXACT && (tip.translation.y - y).abs() < EXACT);
}
