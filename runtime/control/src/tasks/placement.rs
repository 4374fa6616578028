//! The placement task of a frame: position, orientation (SO(3) log error), or both.

use nalgebra::{DVector, Matrix6xX, Rotation3, Vector3};

use sot_model::dynamics::Data;
use sot_model::model::{FrameId, Model};
use sot_model::spatial::log3;

use super::TaskSpace;

/// The placement `X_WF` of a frame on selected world axes. Positions are the origin `p_WF` in
/// W; orientations are rotation vectors of `R_WF` in W, with the error `log(R_WF R_refᵀ)`.
/// Jacobian and drift are the local-world-aligned ones (linear: origin velocity in W; angular:
/// angular velocity in W).
#[derive(Debug, Clone)]
pub struct PlacementTask {
    /// The controlled frame.
    pub frame: FrameId,
    /// The selected position axes (0 = x, 1 = y, 2 = z), in reference order.
    pub linear: Vec<usize>,
    /// The selected rotation axes (0 = rx, 1 = ry, 2 = rz), in reference order.
    pub angular: Vec<usize>,
    /// For each reference component, whether it is a rotation axis, in reference order.
    pub order: Vec<bool>,
}

impl PlacementTask {
    /// A task on `frame`; `order` interleaves `linear` and `angular` as the reference does.
    pub fn new(
        frame: FrameId,
        linear: Vec<usize>,
        angular: Vec<usize>,
        order: Vec<bool>,
    ) -> PlacementTask {
        PlacementTask {
            frame,
            linear,
            angular,
            order,
        }
    }

    /// The reference orientation: the rotation vector of components `angular` of `reference`,
    /// components not selected held at the frame's current rotation vector.
    fn reference_rotation(&self, reference: &[f64], current: &Vector3<f64>) -> Rotation3<f64> {
        let mut r = *current;
        let (mut lin, mut ang) = (0, 0);
        for (component, &is_rotation) in self.order.iter().enumerate() {
            if is_rotation {
                r[self.angular[ang]] = reference[component];
                ang += 1;
            } else {
                lin += 1;
            }
        }
        debug_assert_eq!(lin, self.linear.len());
        Rotation3::new(r)
    }

    pub(super) fn value(&self, model: &Model, data: &mut Data, q: &DVector<f64>, out: &mut [f64]) {
        sot_model::dynamics::forward_kinematics_positions(model, data, q);
        let X_WF = sot_model::dynamics::frame_placement(model, data, self.frame);
        let r = log3(&X_WF.rotation);
        let (mut lin, mut ang) = (0, 0);
        for (component, &is_rotation) in self.order.iter().enumerate() {
            if is_rotation {
                out[component] = r[self.angular[ang]];
                ang += 1;
            } else {
                out[component] = X_WF.translation[self.linear[lin]];
                lin += 1;
            }
        }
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
        let (X_WF, V, A) = super::frame_motion(model, data, self.frame, jacobian);
        let current = log3(&X_WF.rotation);
        let R_ref = self.reference_rotation(reference, &current);
        // e_R = log(R R_refᵀ) in W (Bullo and Murray 1995, proportional-derivative on SO(3)).
        let e_R = log3(&(X_WF.rotation * R_ref.matrix().transpose()));
        let (mut lin, mut ang) = (0, 0);
        for (row, &is_rotation) in self.order.iter().enumerate() {
            let (j_row, value, rate, drift) = if is_rotation {
                let axis = self.angular[ang];
                ang += 1;
                (3 + axis, e_R[axis], V.angular[axis], A.angular[axis])
            } else {
                let axis = self.linear[lin];
                lin += 1;
                (
                    axis,
                    X_WF.translation[axis] - reference[row],
                    V.linear[axis],
                    A.linear[axis],
                )
            };
            for col in 0..jacobian.ncols() {
                space.jacobian[(row, col)] = jacobian[(j_row, col)];
            }
            space.error[row] = value;
            space.error_rate[row] = rate - reference_rate[row];
            space.drift[row] = drift;
        }
    }
}
