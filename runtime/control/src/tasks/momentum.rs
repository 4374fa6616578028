//! The centroidal angular-momentum task on selected world axes.

use nalgebra::DVector;

use sot_model::dynamics::{centroidal_drift, centroidal_map, Data};
use sot_model::model::Model;

use super::{FeatureOrder, TaskSpace};

/// The angular momentum about the CoM `k = A_g,ω q̇` (Orin, Goswami and Lee 2013). It is a
/// first-order feature: the law is `k̇* = k̇_ref − kp (k − k_ref)` on the rows
/// `A_g,ω q̈ = k̇* − Ȧ_g,ω q̇`.
#[derive(Debug, Clone)]
pub struct AngularMomentumTask {
    /// The selected world axes (0 = x, 1 = y, 2 = z), in reference order.
    pub axes: Vec<usize>,
}

impl AngularMomentumTask {
    /// An angular-momentum task on `axes`.
    pub fn new(axes: Vec<usize>) -> AngularMomentumTask {
        AngularMomentumTask { axes }
    }

    pub(super) fn value(
        &self,
        model: &Model,
        data: &mut Data,
        q: &DVector<f64>,
        v: &DVector<f64>,
        out: &mut [f64],
    ) {
        centroidal_map(model, data, q);
        for (row, &axis) in self.axes.iter().enumerate() {
            out[row] = data.Ag.row(3 + axis).dot(&v.transpose());
        }
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) fn evaluate(
        &self,
        model: &Model,
        data: &mut Data,
        q: &DVector<f64>,
        v: &DVector<f64>,
        reference: &[f64],
        reference_rate: &[f64],
        space: &mut TaskSpace,
    ) {
        let drift = centroidal_drift(model, data, q, v);
        centroidal_map(model, data, q);
        space.order = FeatureOrder::Rate;
        for (row, &axis) in self.axes.iter().enumerate() {
            let mut k = 0.0;
            for (col, vj) in v.iter().enumerate() {
                let a = data.Ag[(3 + axis, col)];
                space.jacobian[(row, col)] = a;
                k += a * vj;
            }
            space.drift[row] = drift.angular[axis];
            space.error[row] = k - reference[row];
            space.error_rate[row] = -reference_rate[row];
        }
    }
}
