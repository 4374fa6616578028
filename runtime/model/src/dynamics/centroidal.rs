//! Centre of mass, its Jacobian and drift, and the centroidal momentum map with its drift.

use nalgebra::{DVector, Matrix3xX, Matrix6xX, Vector3};

use crate::model::Model;
use crate::spatial::{Force, Motion};

use super::crba::composite_pass;
use super::kinematics::{joint_motion, positions_pass};
use super::Data;

/// The centre of mass `p_WoCcm_W` for q (nq); also in `data.com`.
///
/// `c = sum(m_i c_i) / sum(m_i)`.
pub fn com<'d>(model: &Model, data: &'d mut Data, q: &DVector<f64>) -> &'d Vector3<f64> {
    positions_pass(model, data, q);
    let (mut m, mut h) = (0.0, Vector3::zeros());
    for i in 1..model.njoints() {
        let inertia = &model.joints()[i].inertia;
        m += inertia.mass;
        h += data.oMi[i].act_point(&inertia.com) * inertia.mass;
    }
    data.com = if m > 0.0 { h / m } else { Vector3::zeros() };
    &data.com
}

/// The velocity of the centre of mass in W for q (nq) and v (nv); also in `data.vcom`.
pub fn com_velocity<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> &'d Vector3<f64> {
    centroidal_momentum(model, data, q, v);
    let m = data.oYcrb[0].mass;
    data.vcom = if m > 0.0 {
        data.hg.linear / m
    } else {
        Vector3::zeros()
    };
    &data.vcom
}

/// Fills `Ag` (6 x nv) and `Jcom` (3 x nv) from the composite momenta, and `com`.
fn fill_centroidal_map(model: &Model, data: &mut Data) {
    let Y = data.oYcrb[0];
    let c = Y.com();
    data.com = c;
    let inv_m = if Y.mass > 0.0 { 1.0 / Y.mass } else { 0.0 };
    for k in 0..model.nv() {
        let h = &data.Ag_W[k];
        // Shift the moment from the world origin to the CoM: n_G = n_O - c x f.
        let n = h.angular_at(&c);
        let mut col = data.Ag.column_mut(k);
        col[0] = h.linear.x;
        col[1] = h.linear.y;
        col[2] = h.linear.z;
        col[3] = n.x;
        col[4] = n.y;
        col[5] = n.z;
        let mut jc = data.Jcom.column_mut(k);
        jc[0] = h.linear.x * inv_m;
        jc[1] = h.linear.y * inv_m;
        jc[2] = h.linear.z * inv_m;
    }
}

/// The Jacobian of the centre of mass in W for q (nq), (3 x nv); also in `data.Jcom`, with the
/// CoM in `data.com`.
///
/// `J_com = (1/m) [I 0] A_W`: the linear momentum of each composite body per unit joint velocity,
/// `m_c v_k + w_k x h_c` for the subtree mass `m_c` and first moment `h_c` (Orin, Goswami and
/// Lee 2013, Eq. 8). Only masses and first moments are accumulated, not rotational inertias.
pub fn com_jacobian<'d>(model: &Model, data: &'d mut Data, q: &DVector<f64>) -> &'d Matrix3xX<f64> {
    positions_pass(model, data, q);
    let n = model.njoints();
    for i in 1..n {
        let inertia = &model.joints()[i].inertia;
        let Y = &mut data.oYcrb[i];
        Y.mass = inertia.mass;
        Y.first_moment = data.oMi[i].act_point(&inertia.com) * inertia.mass;
    }
    data.oYcrb[0].mass = 0.0;
    data.oYcrb[0].first_moment = Vector3::zeros();
    for i in (1..n).rev() {
        let joint = &model.joints()[i];
        let (m, h) = (data.oYcrb[i].mass, data.oYcrb[i].first_moment);
        for k in joint.idx_v..joint.idx_v + joint.nv {
            let S = &data.J[k];
            let p = S.linear * m + S.angular.cross(&h);
            data.Jcom.set_column(k, &p);
        }
        let parent = &mut data.oYcrb[joint.parent.0];
        parent.mass += m;
        parent.first_moment += h;
    }
    let m = data.oYcrb[0].mass;
    let inv_m = if m > 0.0 { 1.0 / m } else { 0.0 };
    data.Jcom *= inv_m;
    data.com = data.oYcrb[0].first_moment * inv_m;
    &data.Jcom
}

/// The centroidal momentum map A_g for q (nq): momentum about the CoM, world axes,
/// [linear; angular], (6 x nv); also in `data.Ag`. `data.Jcom` and `data.com` are filled too.
///
/// `A_g = X_G^T Ic_j S` column by column (Orin, Goswami and Lee 2013, Eq. 20).
pub fn centroidal_map<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &DVector<f64>,
) -> &'d Matrix6xX<f64> {
    composite_pass(model, data, q);
    fill_centroidal_map(model, data);
    &data.Ag
}

/// The centroidal momentum `h_G = A_g v` about the CoM for q (nq) and v (nv); also in
/// `data.hg`, with the CoM in `data.com`.
pub fn centroidal_momentum(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> Force {
    momentum_pass(model, data, q, v);
    data.hg
}

/// Sums body momenta and their rates at zero joint acceleration without gravity, in W at the
/// world origin, then shifts both to the CoM.
fn momentum_pass(model: &Model, data: &mut Data, q: &DVector<f64>, v: &DVector<f64>) {
    debug_assert_eq!(v.len(), model.nv());
    positions_pass(model, data, q);
    let v = v.as_slice();
    data.ov[0] = Motion::zero();
    data.oa[0] = Motion::zero();
    let mut Y_total = crate::spatial::SpatialInertia::zero();
    let (mut h, mut dh) = (Force::zero(), Force::zero());
    // h = sum I_i V_i, dh = sum (I_i A_i + V_i x* I_i V_i) with A_i at qdd = 0
    // (Featherstone, RBDA 2008, Eq. 2.67 and 2.72).
    for i in 1..model.njoints() {
        let joint = &model.joints()[i];
        let p = joint.parent.0;
        let vJ = joint_motion(data, joint.idx_v, joint.nv, v);
        let ov = data.ov[p] + vJ;
        let oa = data.oa[p] + ov.cross(&vJ);
        let Y = joint.inertia.spatial_in(&data.oMi[i]);
        let hi = Y.mul_motion(&ov);
        h += hi;
        dh += Y.mul_motion(&oa) + ov.cross_force(&hi);
        Y_total += Y;
        data.ov[i] = ov;
        data.oa[i] = oa;
    }
    data.oYcrb[0] = Y_total;
    let c = Y_total.com();
    data.com = c;
    data.hg = Force::new(h.linear, h.angular_at(&c));
    // d/dt (n_O - c x f) = dn_O - c x df - cdot x f, and cdot x f = 0 since f = m cdot.
    data.dhg = Force::new(dh.linear, dh.angular_at(&c));
}

/// The drift `Ȧ_g v` of the centroidal momentum about the CoM for q (nq) and v (nv); also in
/// `data.dhg`, with `data.hg` and `data.com`.
pub fn centroidal_drift(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> Force {
    momentum_pass(model, data, q, v);
    data.dhg
}

/// The drift `J̇_com v` of the centre of mass (its acceleration at zero joint acceleration) in W
/// for q (nq) and v (nv).
pub fn com_drift(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> Vector3<f64> {
    momentum_pass(model, data, q, v);
    let m = data.oYcrb[0].mass;
    if m > 0.0 {
        data.dhg.linear / m
    } else {
        Vector3::zeros()
    }
}
