//! Forward kinematics: joint placements, spatial velocities and accelerations in the world, the
//! motion subspace of each joint, and frame placements, velocities and accelerations.

use nalgebra::{DVector, Matrix3, Quaternion, UnitQuaternion, Vector3};

use crate::model::{FrameId, Geometry, JointKind, Model};
use crate::spatial::{Motion, Se3};

use super::{Data, ReferenceFrame};

/// Rotation by `angle` about the unit `axis` (Rodrigues' formula).
#[inline]
pub(crate) fn axis_rotation(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    let (x, y, z) = (axis.x, axis.y, axis.z);
    Matrix3::new(
        c + t * x * x,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        c + t * y * y,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        c + t * z * z,
    )
}

/// The rotation of a free-flyer quaternion stored (x, y, z, w) in `q`, normalised.
#[inline]
pub(crate) fn quaternion_rotation(q: &[f64]) -> Matrix3<f64> {
    let quat = UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[0], q[1], q[2]));
    *quat.to_rotation_matrix().matrix()
}

/// `X_WJ` of every joint and the world motion subspace `S_W` of every velocity entry.
///
/// `X_WJ = X_WP X_PJ X_J(q)` (Featherstone, RBDA 2008, Sec. 4.2); the columns of `S_W` are
/// `Ad(X_WJ) S_J`.
#[inline]
pub(crate) fn positions_pass(model: &Model, data: &mut Data, q: &DVector<f64>) {
    debug_assert_eq!(q.len(), model.nq());
    let q = q.as_slice();
    for i in 1..model.njoints() {
        let joint = &model.joints()[i];
        let X_WP = data.oMi[joint.parent.0];
        let X_WPJ = X_WP.compose(&joint.placement);
        let iq = joint.idx_q;
        let iv = joint.idx_v;
        match joint.kind {
            JointKind::Revolute { axis } | JointKind::Continuous { axis } => {
                let R = X_WPJ.rotation * axis_rotation(&axis, q[iq]);
                let X_WJ = Se3::new(R, X_WPJ.translation);
                let a_W = X_WPJ.rotation * axis;
                data.J[iv] = Motion::new(X_WJ.translation.cross(&a_W), a_W);
                data.oMi[i] = X_WJ;
            }
            JointKind::Prismatic { axis } => {
                let a_W = X_WPJ.rotation * axis;
                let X_WJ = Se3::new(X_WPJ.rotation, X_WPJ.translation + a_W * q[iq]);
                data.J[iv] = Motion::new(a_W, Vector3::zeros());
                data.oMi[i] = X_WJ;
            }
            JointKind::FreeFlyer => {
                let p = Vector3::new(q[iq], q[iq + 1], q[iq + 2]);
                let X_J = Se3::new(quaternion_rotation(&q[iq + 3..iq + 7]), p);
                let X_WJ = X_WPJ.compose(&X_J);
                for k in 0..3 {
                    let e: Vector3<f64> = X_WJ.rotation.column(k).into();
                    data.J[iv + k] = Motion::new(e, Vector3::zeros());
                    data.J[iv + 3 + k] = Motion::new(X_WJ.translation.cross(&e), e);
                }
                data.oMi[i] = X_WJ;
            }
            JointKind::Universe => {}
        }
    }
}

/// The spatial velocity `S_W qd` that joint `i` adds to its parent's.
#[inline]
pub(crate) fn joint_motion(data: &Data, iv: usize, nv: usize, qd: &[f64]) -> Motion {
    let mut m = data.J[iv] * qd[iv];
    for k in 1..nv {
        m += data.J[iv + k] * qd[iv + k];
    }
    m
}

/// Forward kinematics of positions only: fills `oMi` and the joint Jacobian columns `J`.
pub fn forward_kinematics_positions(model: &Model, data: &mut Data, q: &DVector<f64>) {
    positions_pass(model, data, q);
}

/// Forward kinematics: fills `oMi`, `J`, the world velocities `ov` and the world spatial
/// accelerations `oa` (without gravity) for configuration q (nq), velocity v (nv) and
/// acceleration a (nv).
///
/// `V_i = V_p + S_i qd_i`, `A_i = A_p + S_i qdd_i + V_i x S_i qd_i` in W (Featherstone, RBDA
/// 2008, Eq. 5.7 and 5.8 with all quantities in the world frame).
pub fn forward_kinematics(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
    a: &DVector<f64>,
) {
    debug_assert_eq!(v.len(), model.nv());
    debug_assert_eq!(a.len(), model.nv());
    positions_pass(model, data, q);
    data.ov[0] = Motion::zero();
    data.oa[0] = Motion::zero();
    let (v, a) = (v.as_slice(), a.as_slice());
    for i in 1..model.njoints() {
        let joint = &model.joints()[i];
        let p = joint.parent.0;
        let vJ = joint_motion(data, joint.idx_v, joint.nv, v);
        let aJ = joint_motion(data, joint.idx_v, joint.nv, a);
        let ov = data.ov[p] + vJ;
        data.oa[i] = data.oa[p] + aJ + ov.cross(&vJ);
        data.ov[i] = ov;
    }
}

/// Fills `oMf`, the world placement of every frame, from `oMi`.
pub fn update_frame_placements(model: &Model, data: &mut Data) {
    for (X_WF, frame) in data.oMf.iter_mut().zip(model.frames()) {
        *X_WF = data.oMi[frame.joint.0].compose(&frame.placement);
    }
}

/// `X_WF`: the world placement of one frame, from `oMi` (after forward kinematics).
pub fn frame_placement(model: &Model, data: &Data, frame: FrameId) -> Se3 {
    let frame = &model.frames()[frame.0];
    data.oMi[frame.joint.0].compose(&frame.placement)
}

/// `X_WG`: the world placement of a collision or visual shape, from `oMi` (after forward
/// kinematics).
pub fn geometry_placement(data: &Data, geometry: &Geometry) -> Se3 {
    data.oMi[geometry.joint.0].compose(&geometry.placement)
}

/// The spatial velocity of a frame, expressed in `reference` (after `forward_kinematics`).
pub fn frame_velocity(
    model: &Model,
    data: &Data,
    frame: FrameId,
    reference: ReferenceFrame,
) -> Motion {
    let X_WF = frame_placement(model, data, frame);
    let V = data.ov[model.frames()[frame.0].joint.0];
    express(&X_WF, &V, reference)
}

/// A world motion at the world origin, expressed in `reference` for the frame at `X_WF`.
#[inline]
pub(crate) fn express(X_WF: &Se3, V: &Motion, reference: ReferenceFrame) -> Motion {
    match reference {
        ReferenceFrame::World => *V,
        ReferenceFrame::Local => X_WF.act_inv_motion(V),
        ReferenceFrame::LocalWorldAligned => Motion::new(V.linear_at(&X_WF.translation), V.angular),
    }
}

/// The classical acceleration of a frame: the linear acceleration of its origin and its angular
/// acceleration, expressed in `reference` (after `forward_kinematics(q, v, a)`).
///
/// `a_classical = a_spatial + w x v` (Featherstone, RBDA 2008, Eq. 2.46). With `World` it is the
/// classical acceleration of the body point at the world origin, as in Pinocchio.
pub fn frame_classical_acceleration(
    model: &Model,
    data: &Data,
    frame: FrameId,
    reference: ReferenceFrame,
) -> Motion {
    let X_WF = frame_placement(model, data, frame);
    let joint = model.frames()[frame.0].joint.0;
    let V = express(&X_WF, &data.ov[joint], reference);
    let mut A = express(&X_WF, &data.oa[joint], reference);
    A.linear += V.angular.cross(&V.linear);
    A
}

/// The drift `J̇ v` of a frame: its classical acceleration at zero joint acceleration.
/// It runs forward kinematics with `a = 0`, overwriting `oMi`, `ov` and `oa`.
pub fn frame_drift(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
    frame: FrameId,
    reference: ReferenceFrame,
) -> Motion {
    positions_pass(model, data, q);
    data.ov[0] = Motion::zero();
    data.oa[0] = Motion::zero();
    let v = v.as_slice();
    for i in 1..model.njoints() {
        let joint = &model.joints()[i];
        let p = joint.parent.0;
        let vJ = joint_motion(data, joint.idx_v, joint.nv, v);
        let ov = data.ov[p] + vJ;
        data.oa[i] = data.oa[p] + ov.cross(&vJ);
        data.ov[i] = ov;
    }
    frame_classical_acceleration(model, data, frame, reference)
}
