//! The centre of pressure of contact wrenches on flat ground, and the zero-moment point that a
//! motion requires (equal to the centre of pressure on flat ground).

use nalgebra::{DVector, Vector3};

use crate::model::{JointKind, Model};
use crate::spatial::Force;

use super::rnea::rnea;
use super::Data;

/// A contact wrench in W at the world origin, [force; moment].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactWrench {
    /// The wrench the ground applies to the robot, in W at the world origin.
    pub wrench: Force,
}

/// The centre of pressure on the horizontal ground plane `z = ground_height` of the summed
/// contact wrenches, or `None` when the total normal force is not positive.
///
/// With the moment moved to the point `(0, 0, z)` of the plane,
/// `p_x = -n_y / f_z`, `p_y = n_x / f_z` (Kajita et al. 2014, Introduction to Humanoid
/// Robotics, Eq. 3.26).
pub fn center_of_pressure(contacts: &[ContactWrench], ground_height: f64) -> Option<Vector3<f64>> {
    let mut total = Force::zero();
    for c in contacts {
        total += c.wrench;
    }
    let fz = total.linear.z;
    if fz <= 0.0 || !fz.is_finite() {
        return None;
    }
    let n = total.angular_at(&Vector3::new(0.0, 0.0, ground_height));
    Some(Vector3::new(-n.y / fz, n.x / fz, ground_height))
}

/// The zero-moment point on the plane `z = ground_height` that the motion (q, v, a) of a
/// free-flyer robot requires, when the ground is the only external force; `None` for a model
/// whose first joint is not a free-flyer, or when the required normal force is not positive.
///
/// The required ground wrench is the total rate of momentum minus gravity, which is the wrench
/// that RNEA transmits through the free-flyer in the world frame (Featherstone, RBDA 2008,
/// Sec. 5.3; Sardain and Bessonnet 2004, Eq. 10).
pub fn zmp(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
    a: &DVector<f64>,
    ground_height: f64,
) -> Option<Vector3<f64>> {
    if model.joints.get(1).map(|j| j.kind) != Some(JointKind::FreeFlyer) {
        return None;
    }
    rnea(model, data, q, v, a);
    let wrench = data.of[1];
    center_of_pressure(&[ContactWrench { wrench }], ground_height)
}
