//! Inverse dynamics by the recursive Newton-Euler algorithm, the non-linear effects and the
//! gravity torques.

use nalgebra::DVector;

use crate::model::Model;
use crate::spatial::{Force, Motion};

use super::kinematics::{joint_motion, positions_pass};
use super::Data;

/// Which accelerations the RNEA passes use.
#[derive(Clone, Copy)]
enum Input<'a> {
    /// Velocities and accelerations given.
    Full(&'a [f64], &'a [f64]),
    /// Velocities given, zero accelerations.
    Velocity(&'a [f64]),
    /// Zero velocities and accelerations.
    Rest,
}

/// The RNEA recursion in the world frame, writing the joint torques into `out`
/// (Featherstone, RBDA 2008, Table 5.1, with gravity as the base acceleration `-g`).
fn rnea_pass(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    input: Input,
    f_ext: &[Force],
    out: Out,
) {
    positions_pass(model, data, q);
    data.ov[0] = Motion::zero();
    data.oa[0] = Motion::new(-model.gravity(), nalgebra::Vector3::zeros());
    // Forward pass: V_i = V_p + S qd, A_i = A_p + S qdd + V_i x S qd,
    // f_i = I_i A_i + V_i x* I_i V_i (Featherstone, RBDA 2008, Eq. 5.9-5.11).
    for i in 1..model.njoints() {
        let joint = &model.joints()[i];
        let p = joint.parent.0;
        let Y = model.joints()[i].inertia.spatial_in(&data.oMi[i]);
        data.oY[i] = Y;
        match input {
            Input::Full(v, a) => {
                let vJ = joint_motion(data, joint.idx_v, joint.nv, v);
                let aJ = joint_motion(data, joint.idx_v, joint.nv, a);
                let ov = data.ov[p] + vJ;
                let oa = data.oa[p] + aJ + ov.cross(&vJ);
                data.of[i] = Y.mul_motion(&oa) + ov.cross_force(&Y.mul_motion(&ov));
                data.ov[i] = ov;
                data.oa[i] = oa;
            }
            Input::Velocity(v) => {
                let vJ = joint_motion(data, joint.idx_v, joint.nv, v);
                let ov = data.ov[p] + vJ;
                let oa = data.oa[p] + ov.cross(&vJ);
                data.of[i] = Y.mul_motion(&oa) + ov.cross_force(&Y.mul_motion(&ov));
                data.ov[i] = ov;
                data.oa[i] = oa;
            }
            Input::Rest => {
                data.ov[i] = Motion::zero();
                data.oa[i] = data.oa[0];
                data.of[i] = Y.mul_motion(&data.oa[0]);
            }
        }
    }
    // External forces: f_i -= f_ext_i (Featherstone, RBDA 2008, Eq. 5.20).
    for (f, fe) in data.of.iter_mut().zip(f_ext).skip(1) {
        *f -= *fe;
    }
    // Backward pass: tau_i = S_i^T f_i, f_p += f_i (Featherstone, RBDA 2008, Eq. 5.12-5.13).
    let tau = match out {
        Out::Tau => &mut data.tau,
        Out::Nle => &mut data.nle,
        Out::Gravity => &mut data.g,
    };
    for i in (1..model.njoints()).rev() {
        let joint = &model.joints()[i];
        let f = data.of[i];
        for k in joint.idx_v..joint.idx_v + joint.nv {
            tau[k] = data.J[k].dot(&f);
        }
        let p = joint.parent.0;
        if p > 0 {
            data.of[p] += f;
        }
    }
}

#[derive(Clone, Copy)]
enum Out {
    Tau,
    Nle,
    Gravity,
}

/// Inverse dynamics `tau = M(q) a + b(q, v)` for q (nq), v (nv), a (nv); the result (nv) is
/// also in `data.tau`.
pub fn rnea<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
    a: &DVector<f64>,
) -> &'d DVector<f64> {
    rnea_with_forces(model, data, q, v, a, &[])
}

/// RNEA with external wrenches: `f_ext[i]` acts on the body of joint i, in W at the world origin
/// (njoints, or empty for none). The result (nv) is also in `data.tau`.
pub fn rnea_with_forces<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
    a: &DVector<f64>,
    f_ext: &[Force],
) -> &'d DVector<f64> {
    debug_assert_eq!(v.len(), model.nv());
    debug_assert_eq!(a.len(), model.nv());
    debug_assert!(f_ext.is_empty() || f_ext.len() == model.njoints());
    let input = Input::Full(v.as_slice(), a.as_slice());
    rnea_pass(model, data, q, input, f_ext, Out::Tau);
    &data.tau
}

/// The non-linear effects `b(q, v)` (Coriolis, centrifugal and gravity torques), (nv); also in
/// `data.nle`.
pub fn nle<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> &'d DVector<f64> {
    debug_assert_eq!(v.len(), model.nv());
    rnea_pass(model, data, q, Input::Velocity(v.as_slice()), &[], Out::Nle);
    &data.nle
}

/// The gravity torques `g(q)`, (nv); also in `data.g`.
pub fn gravity<'d>(model: &Model, data: &'d mut Data, q: &DVector<f64>) -> &'d DVector<f64> {
    rnea_pass(model, data, q, Input::Rest, &[], Out::Gravity);
    &data.g
}
