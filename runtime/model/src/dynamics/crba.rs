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
    for i in 1..model.njoints() {
        data.oY[i] = model.joints()[i].inertia.spatial_in(&data.oMi[i]);
    }
    composites(model, data);
}

/// The composite part of [`composite_pass`], from the world inertias `oY` and the world motion
/// subspaces `J` already in `data`.
fn composites(model: &Model, data: &mut Data) {
    let n = model.njoints();
    data.oYcrb[0] = crate::spatial::SpatialInertia::zero();
    for i in 1..n {
        data.oYcrb[i] = data.oY[i];
    }
    for i in (1..n).rev() {
        let joint = &model.joints()[i];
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
    assemble(model, data)
}

/// The mass matrix at the configuration of the last [`rnea`](super::rnea) or
/// [`nle`](super::nle) call on `data`, reusing the placements, motion subspaces and world
/// inertias that pass left, so that a step needing both b(q, v) and M(q) runs the kinematics
/// once. Bit-identical to [`crba`] at that configuration.
pub fn crba_after_rnea<'d>(model: &Model, data: &'d mut Data) -> &'d mut DMatrix<f64> {
    composites(model, data);
    assemble(model, data);
    &mut data.M
}

/// Fills `data.M` from the momenta `Ag_W` of the composite pass.
fn assemble<'d>(model: &Model, data: &'d mut Data) -> &'d DMatrix<f64> {
    let nv = model.nv();
    let M = data.M.as_mut_slice();
    M.fill(0.0);
    for i in 1..model.njoints() {
        let joint = &model.joints()[i];
        let start = joint.idx_v;
        let end = start + model.nv_subtree()[i];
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
