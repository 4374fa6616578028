//! The centre of pressure (equal to the ZMP) of contact wrenches on flat ground.

use nalgebra::Vector3;

use crate::spatial::Force;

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
