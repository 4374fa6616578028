//! Joint and frame Jacobians in the local, world and local-world-aligned frames.

use nalgebra::{DVector, Matrix6xX};

use crate::model::{FrameId, JointId, Model};

use super::kinematics::{express, frame_placement, positions_pass};
use super::{Data, ReferenceFrame};

/// Computes `oMi` and the joint Jacobian columns `J` (in W) for configuration q (nq).
pub fn compute_joint_jacobians(model: &Model, data: &mut Data, q: &DVector<f64>) {
    positions_pass(model, data, q);
}

/// Writes into `out` (6 x nv) the Jacobian of a frame in `reference`, from the columns computed
/// by `compute_joint_jacobians` or `forward_kinematics`. Columns of joints that do not support
/// the frame are zero.
pub fn frame_jacobian(
    model: &Model,
    data: &Data,
    frame: FrameId,
    reference: ReferenceFrame,
    out: &mut Matrix6xX<f64>,
) {
    let X_WF = frame_placement(model, data, frame);
    jacobian_of_joint_at(
        model,
        data,
        model.frames()[frame.0].joint,
        &X_WF,
        reference,
        out,
    );
}

/// Writes into `out` (6 x nv) the Jacobian of a joint frame in `reference`.
pub fn joint_jacobian(
    model: &Model,
    data: &Data,
    joint: JointId,
    reference: ReferenceFrame,
    out: &mut Matrix6xX<f64>,
) {
    let X_WJ = data.oMi[joint.0];
    jacobian_of_joint_at(model, data, joint, &X_WJ, reference, out);
}

fn jacobian_of_joint_at(
    model: &Model,
    data: &Data,
    joint: JointId,
    X_WF: &crate::spatial::Se3,
    reference: ReferenceFrame,
    out: &mut Matrix6xX<f64>,
) {
    debug_assert_eq!(out.ncols(), model.nv());
    out.fill(0.0);
    let mut j = joint.0;
    while j > 0 {
        let jm = &model.joints()[j];
        for k in jm.idx_v..jm.idx_v + jm.nv {
            let col = express(X_WF, &data.J[k], reference);
            let mut c = out.column_mut(k);
            c[0] = col.linear.x;
            c[1] = col.linear.y;
            c[2] = col.linear.z;
            c[3] = col.angular.x;
            c[4] = col.angular.y;
            c[5] = col.angular.z;
        }
        j = jm.parent.0;
    }
}
