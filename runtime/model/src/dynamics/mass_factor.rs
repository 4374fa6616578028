//! The tree-sparse `L^T D L` factorisation of the mass matrix and solves with it.

use nalgebra::DVector;

use crate::model::Model;

use super::Data;

/// Factorises `data.M` (from `crba`) as `M = L^T D L` into `data.M_factor`, exploiting the tree
/// sparsity (Featherstone, RBDA 2008, Table 6.3, LTDL). Returns `false` and counts in
/// `data.singular_count` when a pivot is not positive.
pub fn mass_factor(model: &Model, data: &mut Data) -> bool {
    let nv = model.nv();
    data.M_factor
        .as_mut_slice()
        .copy_from_slice(data.M.as_slice());
    let H = data.M_factor.as_mut_slice();
    let mut ok = true;
    for k in (0..nv).rev() {
        let pivot = H[k * nv + k];
        if pivot.is_nan() || pivot <= 0.0 {
            ok = false;
            H[k * nv + k] = f64::MIN_POSITIVE;
            continue;
        }
        // The ancestors of k, nearest first; those of its ancestor anc[m] are anc[m + 1..].
        let anc = &model.v_ancestors[model.v_ancestors_start[k]..model.v_ancestors_start[k + 1]];
        for (m, &i) in anc.iter().enumerate() {
            let a = H[i * nv + k] / pivot;
            for &j in &anc[m..] {
                // H(i, j) -= H(k, j) a, lower triangle stored column-major at (row, col) = j * nv + row.
                H[j * nv + i] -= H[j * nv + k] * a;
            }
            H[i * nv + k] = a;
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
    let nv = model.nv();
    debug_assert_eq!(x.len(), nv);
    let H = data.M_factor.as_slice();
    let ancestors =
        |k: usize| &model.v_ancestors[model.v_ancestors_start[k]..model.v_ancestors_start[k + 1]];
    for i in (0..nv).rev() {
        let xi = x[i];
        for &j in ancestors(i) {
            x[j] -= H[j * nv + i] * xi;
        }
    }
    for i in 0..nv {
        x[i] /= H[i * nv + i];
    }
    for i in 0..nv {
        let mut xi = x[i];
        for &j in ancestors(i) {
            xi -= H[j * nv + i] * x[j];
        }
        x[i] = xi;
    }
}
