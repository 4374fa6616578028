//! The tree-sparse `L^T D L` factorisation of the mass matrix and solves with it.

use nalgebra::DVector;

use crate::model::Model;

use super::Data;

/// Factorises `data.M` (from `crba`) as `M = L^T D L` into `data.M_factor`, exploiting the tree
/// sparsity (Featherstone, RBDA 2008, Table 6.3, LTDL). Returns `false` and counts in
/// `data.singular_count` when a pivot is not positive.
pub fn mass_factor(model: &Model, data: &mut Data) -> bool {
    let nv = model.nv;
    data.M_factor
        .as_mut_slice()
        .copy_from_slice(data.M.as_slice());
    let H = data.M_factor.as_mut_slice();
    let at = |r: usize, c: usize| c * nv + r;
    let mut ok = true;
    for k in (0..nv).rev() {
        let pivot = H[at(k, k)];
        if pivot.is_nan() || pivot <= 0.0 {
            ok = false;
            H[at(k, k)] = f64::MIN_POSITIVE;
            continue;
        }
        let mut i = model.v_parent[k];
        while let Some(ii) = i {
            let a = H[at(k, ii)] / pivot;
            let mut j = Some(ii);
            while let Some(jj) = j {
                H[at(ii, jj)] -= H[at(k, jj)] * a;
                j = model.v_parent[jj];
            }
            H[at(k, ii)] = a;
            i = model.v_parent[ii];
        }
    }
    if !ok {
        data.singular_count += 1;
    }
    ok
}

/// Solves `M x = b` in place with the factor from `mass_factor`; `x` (nv) holds b on entry.
///
/// `x = L^-1 D^-1 L^-T b` (Featherstone, RBDA 2008, Table 6.4).
pub fn mass_solve(model: &Model, data: &Data, x: &mut DVector<f64>) {
    let nv = model.nv;
    debug_assert_eq!(x.len(), nv);
    let H = data.M_factor.as_slice();
    let at = |r: usize, c: usize| c * nv + r;
    for i in (0..nv).rev() {
        let xi = x[i];
        let mut j = model.v_parent[i];
        while let Some(jj) = j {
            x[jj] -= H[at(i, jj)] * xi;
            j = model.v_parent[jj];
        }
    }
    for i in 0..nv {
        x[i] /= H[at(i, i)];
    }
    for i in 0..nv {
        let mut j = model.v_parent[i];
        let mut xi = x[i];
        while let Some(jj) = j {
            xi -= H[at(i, jj)] * x[jj];
            j = model.v_parent[jj];
        }
        x[i] = xi;
    }
}
