//! Levelling a free-flyer base on its soles: the base orientation, with no yaw, that puts the
//! plane contacts' soles flat (the least-squares best when they disagree). The runtime's start
//! state and the compiler's nominal stance both use it, so they agree on where the robot stands.

use nalgebra::{DVector, UnitQuaternion, Vector3};

use super::{forward_kinematics_positions, frame_placement, Data};
use crate::model::{BaseKind, FrameId, Model};

/// Levels a free-flyer base: sets the base orientation of `q` (nq) to the rotation without yaw
/// that takes the mean of the z axes of `flat` (computed at the identity base orientation) to
/// the vertical. With one sole it is then exactly flat; with several, this maximises
/// `Σ z_Wi · e_z`, the least-squares best (`Σ |z_Wi - e_z|²` is least). Returns the residual
/// tilt (rad), the largest angle of a sole's z axis from the vertical after levelling; 0 when
/// there is no free-flyer base or no flat sole. `data` holds the kinematics of the levelled `q`
/// on return.
pub fn level_base(model: &Model, data: &mut Data, q: &mut DVector<f64>, flat: &[FrameId]) -> f64 {
    level_base_with(model, data, q, &|data: &Data| {
        flat.iter()
            .map(|&frame| {
                frame_placement(model, data, frame)
                    .rotation
                    .column(2)
                    .into_owned()
            })
            .collect()
    })
}

/// [`level_base`] on the z axes in W of the soles that `axes` reads off the kinematics (for
/// callers whose soles are not all frames of the model).
pub fn level_base_with(
    model: &Model,
    data: &mut Data,
    q: &mut DVector<f64>,
    axes: &dyn Fn(&Data) -> Vec<Vector3<f64>>,
) -> f64 {
    if model.base() != BaseKind::FreeFlyer {
        forward_kinematics_positions(model, data, q);
        return 0.0;
    }
    let iq = model.joints()[1].idx_q;
    q.fixed_rows_mut::<4>(iq + 3)
        .copy_from_slice(&[0.0, 0.0, 0.0, 1.0]);
    forward_kinematics_positions(model, data, q);
    let axes = axes(data);
    if axes.is_empty() {
        return 0.0;
    }
    let sum: Vector3<f64> = axes.iter().sum();
    let rotation = UnitQuaternion::rotation_between(&sum, &Vector3::z())
        .unwrap_or_else(UnitQuaternion::identity);
    let base = rotation.quaternion().coords;
    // Pinocchio's order: (x, y, z, w).
    q.fixed_rows_mut::<4>(iq + 3)
        .copy_from_slice(&[base.x, base.y, base.z, base.w]);
    forward_kinematics_positions(model, data, q);
    axes.iter()
        .map(|z| (rotation * z).z.clamp(-1.0, 1.0).acos())
        .fold(0.0, f64::max)
}
