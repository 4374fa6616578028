//! Integration and difference on the configuration space: SE(3) for a free-flyer, the line for
//! the other joints.

use nalgebra::{DVector, Quaternion, UnitQuaternion, Vector3};

use crate::model::{JointKind, Model};
use crate::spatial::{Motion, Se3};

use super::kinematics::quaternion_rotation;

fn free_flyer(q: &[f64]) -> Se3 {
    Se3::new(
        quaternion_rotation(&q[3..7]),
        Vector3::new(q[0], q[1], q[2]),
    )
}

/// `q_out = q ⊕ v dt`: integrates the constant velocity v (nv) for `dt` seconds from q (nq).
///
/// A free-flyer moves as `X(q_out) = X(q) exp(v dt)` on SE(3) (Murray, Li and Sastry 1994,
/// Prop. 2.9), the other joints as `q + v dt`.
pub fn integrate(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
    dt: f64,
    q_out: &mut DVector<f64>,
) {
    debug_assert_eq!(q.len(), model.nq());
    debug_assert_eq!(v.len(), model.nv());
    debug_assert_eq!(q_out.len(), model.nq());
    for joint in model.joints().iter().skip(1) {
        let (iq, iv) = (joint.idx_q, joint.idx_v);
        match joint.kind {
            JointKind::FreeFlyer => {
                let qs = &q.as_slice()[iq..iq + 7];
                let X = free_flyer(qs);
                let V = Motion::new(
                    Vector3::new(v[iv], v[iv + 1], v[iv + 2]) * dt,
                    Vector3::new(v[iv + 3], v[iv + 4], v[iv + 5]) * dt,
                );
                let X_next = X.compose(&Se3::exp(&V));
                let quat0 =
                    UnitQuaternion::from_quaternion(Quaternion::new(qs[6], qs[3], qs[4], qs[5]));
                let quat = quat0 * UnitQuaternion::from_scaled_axis(V.angular);
                q_out[iq] = X_next.translation.x;
                q_out[iq + 1] = X_next.translation.y;
                q_out[iq + 2] = X_next.translation.z;
                q_out[iq + 3] = quat.i;
                q_out[iq + 4] = quat.j;
                q_out[iq + 5] = quat.k;
                q_out[iq + 6] = quat.w;
            }
            JointKind::Universe => {}
            _ => q_out[iq] = q[iq] + v[iv] * dt,
        }
    }
}

/// `v_out = q1 ⊖ q0`: the velocity (nv) that integrates q0 into q1 in unit time.
///
/// For a free-flyer `v = log(X(q0)^-1 X(q1))`; a continuous joint takes the shortest angle.
pub fn difference(model: &Model, q0: &DVector<f64>, q1: &DVector<f64>, v_out: &mut DVector<f64>) {
    debug_assert_eq!(q0.len(), model.nq());
    debug_assert_eq!(q1.len(), model.nq());
    debug_assert_eq!(v_out.len(), model.nv());
    for joint in model.joints().iter().skip(1) {
        let (iq, iv) = (joint.idx_q, joint.idx_v);
        match joint.kind {
            JointKind::FreeFlyer => {
                let X0 = free_flyer(&q0.as_slice()[iq..iq + 7]);
                let X1 = free_flyer(&q1.as_slice()[iq..iq + 7]);
                let V = X0.inverse().compose(&X1).log();
                for k in 0..3 {
                    v_out[iv + k] = V.linear[k];
                    v_out[iv + 3 + k] = V.angular[k];
                }
            }
            JointKind::Continuous { .. } => {
                let d = q1[iq] - q0[iq];
                v_out[iv] = d.sin().atan2(d.cos());
            }
            JointKind::Universe => {}
            _ => v_out[iv] = q1[iq] - q0[iq],
        }
    }
}

/// Normalises the quaternion of every free-flyer in q (nq) in place.
pub fn normalize(model: &Model, q: &mut DVector<f64>) {
    for joint in model.joints() {
        if joint.kind == JointKind::FreeFlyer {
            let s = joint.idx_q + 3;
            let n = q.rows(s, 4).norm();
            if n > 0.0 {
                for k in 0..4 {
                    q[s + k] /= n;
                }
            }
        }
    }
}
