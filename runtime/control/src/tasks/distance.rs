//! The distance between the origins of two frames, for tasks and limits.

use nalgebra::{DVector, Matrix6xX, Vector3};

use sot_model::dynamics::{
    frame_classical_acceleration, frame_jacobian, frame_placement, frame_velocity, Data,
    ReferenceFrame,
};
use sot_model::model::{FrameId, Model};

use super::TaskSpace;

/// Below this distance (m) the direction between the frames is undefined: the rows use the
/// world z axis as the direction, drop the curvature term, and the evaluation is counted
/// singular.
pub const DISTANCE_MIN: f64 = 1e-6;

/// `d = ‖p_WA − p_WB‖`, the distance between the origins of frames A and B. With
/// `r = p_WA − p_WB` and `n = r / d`: `ḋ = nᵀ ṙ`, `J_d = nᵀ (J_A − J_B)` on the linear rows
/// (local-world-aligned), and `d̈ = J_d q̈ + nᵀ (α_A − α_B) + (‖ṙ‖² − ḋ²) / d`, where the last
/// term is the curvature of the norm.
#[derive(Debug, Clone)]
pub struct DistanceTask {
    /// Frame A.
    pub a: FrameId,
    /// Frame B.
    pub b: FrameId,
}

impl DistanceTask {
    /// The distance between `a` and `b`.
    pub fn new(a: FrameId, b: FrameId) -> DistanceTask {
        DistanceTask { a, b }
    }

    pub(super) fn value(&self, model: &Model, data: &mut Data, q: &DVector<f64>, out: &mut [f64]) {
        sot_model::dynamics::forward_kinematics_positions(model, data, q);
        let r = frame_placement(model, data, self.a).translation
            - frame_placement(model, data, self.b).translation;
        out[0] = r.norm();
    }

    pub(super) fn evaluate(
        &self,
        model: &Model,
        data: &mut Data,
        reference: &[f64],
        reference_rate: &[f64],
        jacobian: &mut Matrix6xX<f64>,
        space: &mut TaskSpace,
    ) {
        let world = ReferenceFrame::LocalWorldAligned;
        let r = frame_placement(model, data, self.a).translation
            - frame_placement(model, data, self.b).translation;
        let r_dot = frame_velocity(model, data, self.a, world).linear
            - frame_velocity(model, data, self.b, world).linear;
        let alpha = frame_classical_acceleration(model, data, self.a, world).linear
            - frame_classical_acceleration(model, data, self.b, world).linear;
        let d = r.norm();
        let singular = d.is_nan() || d < DISTANCE_MIN;
        let n = if singular {
            space.singular_evaluations += 1;
            Vector3::z()
        } else {
            r / d
        };
        // J_d = nᵀ (J_A − J_B), linear rows.
        frame_jacobian(model, data, self.a, world, jacobian);
        for col in 0..jacobian.ncols() {
            space.jacobian[(0, col)] =
                n.x * jacobian[(0, col)] + n.y * jacobian[(1, col)] + n.z * jacobian[(2, col)];
        }
        frame_jacobian(model, data, self.b, world, jacobian);
        for col in 0..jacobian.ncols() {
            space.jacobian[(0, col)] -=
                n.x * jacobian[(0, col)] + n.y * jacobian[(1, col)] + n.z * jacobian[(2, col)];
        }
        let d_dot = n.dot(&r_dot);
        // d̈ − J_d q̈ = nᵀ (α_A − α_B) + (‖ṙ‖² − ḋ²) / d (ṅ = (ṙ − n ḋ) / d).
        let curvature = if singular {
            0.0
        } else {
            (r_dot.norm_squared() - d_dot * d_dot) / d
        };
        space.drift[0] = n.dot(&alpha) + curvature;
        space.error[0] = d - reference[0];
        space.error_rate[0] = d_dot - reference_rate[0];
    }
}
