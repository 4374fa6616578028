//! Forward dynamics by the articulated-body algorithm, in the world frame.

use nalgebra::{DVector, Matrix6, Vector6};

use crate::model::Model;
use crate::spatial::{Force, Motion};

use super::kinematics::{joint_motion, positions_pass};
use super::Data;

/// The joint accelerations `qdd = M(q)^-1 (tau - b(q, v))` for q (nq), v (nv), tau (nv); also in
/// `data.ddq`. A joint whose articulated inertia is singular gets zero acceleration and is
/// counted in `data.singular_count`.
///
/// Featherstone, RBDA 2008, Table 7.1, with every quantity in the world frame so that the
/// articulated inertias add without transforms.
pub fn aba<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
    tau: &DVector<f64>,
) -> &'d DVector<f64> {
    aba_with_forces(model, data, q, v, tau, &[])
}

/// ABA with external wrenches: `f_ext[i]` acts on the body of joint i, in W at the world origin
/// (njoints, or empty for none). The result (nv) is also in `data.ddq`.
///
/// External forces enter the bias force, `pA_i = V_i x* I_i V_i - f_ext_i` (Featherstone, RBDA
/// 2008, Table 7.1).
pub fn aba_with_forces<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
    tau: &DVector<f64>,
    f_ext: &[Force],
) -> &'d DVector<f64> {
    debug_assert!(f_ext.is_empty() || f_ext.len() == model.njoints());
    debug_assert_eq!(v.len(), model.nv());
    debug_assert_eq!(tau.len(), model.nv());
    positions_pass(model, data, q);
    let n = model.njoints();
    let (v, tau) = (v.as_slice(), tau.as_slice());
    data.ov[0] = Motion::zero();
    // Pass 1: V_i = V_p + S qd, c_i = V_i x S qd, IA_i = I_i, pA_i = V_i x* I_i V_i
    // (Featherstone, RBDA 2008, Table 7.1, first loop).
    for i in 1..n {
        let joint = &model.joints()[i];
        let p = joint.parent.0;
        let vJ = joint_motion(data, joint.idx_v, joint.nv, v);
        let ov = data.ov[p] + vJ;
        data.ov[i] = ov;
        data.c[i] = ov.cross(&vJ);
        let Y = joint.inertia.spatial_in(&data.oMi[i]);
        data.oY[i] = Y;
        data.Yaba[i] = Y.to_matrix();
        let mut pA = ov.cross_force(&Y.mul_motion(&ov));
        if let Some(f) = f_ext.get(i) {
            pA -= *f;
        }
        data.pA[i] = pA.to_vector();
    }
    // Pass 2: U = IA S, D = S^T U, u = tau - S^T pA, and the articulated inertia and bias
    // passed to the parent: IA_p += IA - U D^-1 U^T, pA_p += pA + Ia c + U D^-1 u
    // (Featherstone, RBDA 2008, Table 7.1, second loop).
    for i in (1..n).rev() {
        let joint = &model.joints()[i];
        let p = joint.parent.0;
        let (iv, nvj) = (joint.idx_v, joint.nv);
        let IA = data.Yaba[i];
        let c = data.c[i].to_vector();
        let pA = data.pA[i];
        if nvj == 1 {
            let S = data.J[iv].to_vector();
            let U = IA * S;
            let D = S.dot(&U);
            let u = tau[iv] - S.dot(&pA);
            data.U[iv] = U;
            data.u[iv] = u;
            let Dinv = if D > 0.0 && D.is_finite() {
                1.0 / D
            } else {
                data.singular_count += 1;
                0.0
            };
            data.Dinv[i][(0, 0)] = Dinv;
            if p > 0 {
                let Ia = IA - U * U.transpose() * Dinv;
                let pa = pA + Ia * c + U * (u * Dinv);
                data.Yaba[p] += Ia;
                data.pA[p] += pa;
            }
        } else {
            let mut S = Matrix6::zeros();
            for k in 0..nvj {
                S.set_column(k, &data.J[iv + k].to_vector());
            }
            let U = IA * S;
            let D = S.transpose() * U;
            let mut u = Vector6::zeros();
            for k in 0..nvj {
                u[k] = tau[iv + k] - S.column(k).dot(&pA);
            }
            let Dinv = match D.cholesky() {
                Some(chol) => chol.inverse(),
                None => {
                    data.singular_count += 1;
                    Matrix6::zeros()
                }
            };
            for k in 0..nvj {
                data.U[iv + k] = U.column(k).into();
                data.u[iv + k] = u[k];
            }
            data.Dinv[i] = Dinv;
            if p > 0 {
                let UDinv = U * Dinv;
                let Ia = IA - UDinv * U.transpose();
                let pa = pA + Ia * c + UDinv * u;
                data.Yaba[p] += Ia;
                data.pA[p] += pa;
            }
        }
    }
    // Pass 3: A_i = A_p + c_i, qdd = D^-1 (u - U^T A_i), A_i += S qdd, with A_0 = -g
    // (Featherstone, RBDA 2008, Table 7.1, third loop).
    data.oa[0] = Motion::new(-model.gravity(), nalgebra::Vector3::zeros());
    for i in 1..n {
        let joint = &model.joints()[i];
        let p = joint.parent.0;
        let (iv, nvj) = (joint.idx_v, joint.nv);
        let a = data.oa[p] + data.c[i];
        let a6 = a.to_vector();
        if nvj == 1 {
            let qdd = (data.u[iv] - data.U[iv].dot(&a6)) * data.Dinv[i][(0, 0)];
            data.ddq[iv] = qdd;
            data.oa[i] = a + data.J[iv] * qdd;
        } else {
            let mut r = Vector6::zeros();
            for k in 0..nvj {
                r[k] = data.u[iv + k] - data.U[iv + k].dot(&a6);
            }
            let qdd = data.Dinv[i] * r;
            let mut oa = a;
            for k in 0..nvj {
                data.ddq[iv + k] = qdd[k];
                oa += data.J[iv + k] * qdd[k];
            }
            data.oa[i] = oa;
        }
    }
    &data.ddq
}
