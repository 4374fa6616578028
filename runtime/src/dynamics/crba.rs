//! The joint-space mass matrix by the composite rigid-body algorithm, in the world frame.

use nalgebra::{DMatrix, DVector};

use crate::model::Model;

use super::kinematics::positions_pass;
use super::Data;

/// Composite inertias `oYcrb` and the momenta `Ag_W[k] = Ic S_k` of every velocity entry.
///
/// `Ic_i = I_i + sum of Ic_c over the children c` (Featherstone, RBDA 2008, Eq. 6.16), additive
/// because every inertia is expressed in W.
pub(crate) fn composite_pass(model: &Model, data: &mut Data, q: &DVector<f64>) {
    positions_pass(model, data, q);
    let n = model.njoints();
    data.oYcrb[0] = crate::spatial::SpatialInertia::zero();
    for i in 1..n {
        let Y = model.joints[i].inertia.spatial_in(&data.oMi[i]);
        data.oY[i] = Y;
        data.oYcrb[i] = Y;
    }
    for i in (1..n).rev() {
        let joint = &model.joints[i];
        let Yc = data.oYcrb[i];
        for k in joint.idx_v..joint.idx_v + joint.nv {
            data.Ag_W[k] = Yc.mul_motion(&data.J[k]);
        }
        let p = joint.parent.0;
        data.oYcrb[p] += Yc;
    }
}

/// The joint-space mass matrix M(q) (nv x nv, full symmetric); also in `data.M`.
///
/// `M_kl = S_k^T Ic_j(l) S_l` for k supporting l (Featherstone, RBDA 2008, Table 6.2).
pub fn crba<'d>(model: &Model, data: &'d mut Data, q: &DVector<f64>) -> &'d DMatrix<f64> {
    composite_pass(model, data, q);
    let nv = model.nv;
    let M = data.M.as_mut_slice();
    M.fill(0.0);
    for i in 1..model.njoints() {
        let joint = &model.joints[i];
        let start = joint.idx_v;
        let end = start + model.nv_subtree[i];
        for r in start..start + joint.nv {
            let S_r = data.J[r];
            // Column r and row r, entries r..end: the subtree of the joint of r.
            for c in r..end {
                let m = S_r.dot(&data.Ag_W[c]);
                M[r * nv + c] = m;
                M[c * nv + r] = m;
            }
        }
    }
    &data.M
}
